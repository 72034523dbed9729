"""All three pairs and the non-collocated tip output (issue 10 item 5, thesis section 6.2):
MIMO closed-loop stability against python-control, the MIMO DC condition, the tip
output's residues and non-minimum-phase zeros."""

from __future__ import annotations

import numpy as np
import pytest

import control
from flexpkm.control.discrete import bessel_filter
from flexpkm.control.mimo import (
    MimoIRC,
    MimoSet,
    ProjectedSet,
    _continuous_matrices,
    _sampled_matrices,
    evaluate_mimo,
    mimo_dc_stability,
    noncollocated_study,
)
from flexpkm.control.sampled import SampledLoop
from flexpkm.errors import InputError
from flexpkm.models import load_model

SMART = load_model("smartlink", kind="smartlink")
MSET = MimoSet(SMART)
DEC = MimoIRC(np.eye(3), np.array([0.0, 0.2, 0.0]), np.array([240.0, 470.0, 170.0]),
              np.array([62.0, 123.0, 45.0]), label="decentralised")  # fmt: skip
W = np.array([[0.8, 0.5, 0.33], [0.2, 0.74, 0.64]])
CEN = MimoIRC(
    W / np.linalg.norm(W, axis=1, keepdims=True),
    np.array([0.0, 0.0]),
    np.array([300.0, 3000.0]),
    np.array([140.0, 1400.0]),
    label="centralised",
)


def _control_plant(m):  # type: ignore[no-untyped-def]
    ss = m.to_state_space()
    return control.ss(ss.A, ss.B, ss.C[:3], ss.D[:3])


def _control_controller(c: MimoIRC):  # type: ignore[no-untyped-def]
    """u = +H(s) y with H = -sum_m w_m w_m^T (K_m - k_m/(s + p_m)) as a python-control system."""
    m = c.directions.shape[0]
    A = -np.diag(c.p)
    B = c.directions
    C = c.directions.T * c.k[None, :]
    D = -np.einsum("m,mi,mj->ij", c.K, c.directions, c.directions)
    return control.ss(A, B, C, D) if m else None


@pytest.mark.parametrize("ctrl", [DEC, CEN], ids=["decentralised", "centralised"])
@pytest.mark.parametrize("scale", [1.0, 4.0])
def test_continuous_mimo_loop_against_python_control(ctrl: MimoIRC, scale: float) -> None:
    m = MSET.member(scale, np.array([0.01, 0.005, 0.02]))
    mine = np.sort_complex(np.linalg.eigvals(_continuous_matrices(m, ctrl)))
    loop = control.feedback(_control_plant(m), _control_controller(ctrl), sign=+1)
    ref = np.sort_complex(control.poles(loop))
    np.testing.assert_allclose(mine, ref, rtol=1e-8, atol=1e-6)
    assert np.max(mine.real) < 0


@pytest.mark.parametrize("ctrl", [DEC, CEN], ids=["decentralised", "centralised"])
def test_sampled_mimo_loop_against_python_control(ctrl: MimoIRC) -> None:
    """The ZOH MIMO plant with a Bessel filter per sensor, one-sample delay and the
    prewarped-Tustin channels: same spectral radius as python-control's c2d + feedback."""
    from flexpkm.control.mimo import _discrete_channels

    lp = SampledLoop()
    m = MSET.member(2.0, np.array([0.01, 0.01, 0.01]))
    mine = float(np.max(np.abs(np.linalg.eigvals(_sampled_matrices(m, ctrl, lp)))))
    bf, af = bessel_filter(4, 2500.0)
    aa = control.append(*[control.ss(control.tf(bf, af))] * 3)
    plant = control.c2d(control.series(_control_plant(m), aa), lp.T, "zoh")
    b0, b1, a1 = _discrete_channels(ctrl, lp)
    chans = [control.ss(control.tf([b0[i], b1[i]], [1.0, a1[i]], lp.T)) for i in range(b0.size)]
    diag = control.append(*chans)
    w = ctrl.directions
    m_out = control.ss(np.zeros((0, 0)), np.zeros((0, w.shape[0])), np.zeros((3, 0)), w.T, lp.T)
    m_in = control.ss(np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((w.shape[0], 0)), w, lp.T)
    kz = m_out * diag * m_in
    delay = control.ss(np.zeros((3, 3)), np.eye(3), np.eye(3), np.zeros((3, 3)), lp.T)
    loop = control.feedback(plant, delay * kz, sign=+1)
    ref = float(np.max(np.abs(control.poles(loop))))
    assert mine == pytest.approx(ref, abs=1e-9)
    assert mine < 1


def test_mimo_dc_condition_is_exact_and_channels_decouple() -> None:
    """The static gain matrix of the pairs is diagonal (disjoint spans of a statically
    determinate cantilever), so the decentralised DC condition is the channels' own; at
    lambda = 1.001 every member is unstable."""
    g = MSET.static_gain()
    np.testing.assert_allclose(g, np.diag(np.diag(g)), atol=0)
    lam, ok = mimo_dc_stability(DEC, MSET)
    per = max(DEC.k[j] / DEC.p[j] * g[j, j] / (1 + DEC.K[j] * g[j, j]) for j in range(3))
    assert lam == pytest.approx(per, rel=1e-12) and ok
    g0 = float(g[0, 0])
    hot = MimoIRC(np.eye(3)[:1], np.zeros(1), np.array([1.001 * 100.0 / g0]), np.array([100.0]))
    assert not mimo_dc_stability(hot, MSET)[1]
    for s in (1.0, 2.5, 4.0):
        m = MSET.member(s, np.full(3, 0.01))
        assert np.max(np.linalg.eigvals(_continuous_matrices(m, hot)).real) > 0


def test_projected_channel_is_collocated_with_exact_static_gain() -> None:
    ps = ProjectedSet(MSET, CEN.directions[0])
    fam = ps.vertices()
    assert fam.is_collocated()
    np.testing.assert_allclose(fam.dc_gain(), ps.dc_gain_bound().value, rtol=1e-12)


def test_evaluate_mimo_reports_every_output() -> None:
    ev = evaluate_mimo(DEC, MSET, n_random=2)
    d = ev.to_dict()
    assert set(d["worst_case_attenuation_db"]) == {"sensor 1", "sensor 2", "sensor 3", "tip"}
    assert d["continuous"]["guaranteed"] and ev.continuous_max_real < 0
    assert ev.attenuation_db.shape == (6, 4, 3)
    with pytest.raises(InputError, match="directions must match"):
        evaluate_mimo(MimoIRC(np.eye(2), np.zeros(2), np.ones(2), np.ones(2)), MSET)


def test_tip_output_is_non_collocated() -> None:
    """Actuator 1 to the tip: the residues change sign between modes and mode 3's flips
    between 1x and 4x; the transfer has right-half-plane zeros (checked against
    python-control's transmission zeros); pair 1's collocated residues stay positive."""
    nc = noncollocated_study(SMART, [1.0, 4.0])
    assert nc.sign_changes == [3]
    assert np.all(nc.collocated_residues > 0)
    for k, s in enumerate((1.0, 4.0)):
        m = MSET.member(s, np.full(3, 1e-9))
        ss = m.to_state_space()
        tip = control.ss(ss.A, ss.B[:, :1], ss.C[-1:], ss.D[-1:, :1])
        z = control.zeros(tip)
        rhp = np.sort(np.abs(z[z.real > 1e-3 * np.abs(z)]))
        np.testing.assert_allclose(np.sort(np.abs(nc.rhp_zeros[k])), rhp, rtol=1e-6)
        assert rhp.size >= 1
    assert "non-collocated" in nc.statement()
