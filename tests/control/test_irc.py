"""IRC schemes: block-diagram identities, stable gain ranges, python-control cross-check."""

from __future__ import annotations

import numpy as np
import pytest

import control
from flexpkm.control import (
    SCHEMES,
    IRCController,
    closed_loop_frf,
    closed_loop_matrices,
    closed_loop_poles,
    equivalent_plant_modal,
    stable_gain_range,
    table51_box,
    table51_family,
)
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily


def _max_re(c: IRCController, fam: ModalFamily) -> float:
    return float(np.max(closed_loop_poles(c, fam).real))


def test_equivalent_compensator_eq_5_5() -> None:
    # C/(1 + C delta) with C = -k/(s+p) equals -k/(s + p - k delta)  (Fig. 5.1b)
    c = IRCController("standard-irc", 1500.0, 30.0, -0.12)
    w = np.geomspace(1, 1e4, 50)
    C = c.compensator_frf(w)
    np.testing.assert_allclose(c.equivalent_compensator_frf(w), C / (1 + C * c.delta), rtol=1e-12)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_closed_loop_agrees_with_python_control(scheme: str) -> None:
    fam = table51_family()
    c = IRCController(scheme, 2000.0, 20.0, -0.1, 0.0 if scheme == "standard-irc" else 0.4)
    _ss = fam.state_space(1)
    A, B, C = _ss.A, _ss.B, _ss.C
    G = control.ss(A, B, C, 0)
    num, den = c.feedback_tf()
    K = control.tf(num, den)
    T = control.feedback(G, K)  # negative feedback: y/d = G/(1 + K G)
    w = np.geomspace(50, 8000, 200)
    ref = np.asarray(T(1j * w)).reshape(-1)
    got = closed_loop_frf(c, fam, w).closed_loop[1]
    np.testing.assert_allclose(got, ref, rtol=1e-8)
    np.testing.assert_allclose(
        np.sort_complex(closed_loop_poles(c, fam)[1]),
        np.sort_complex(control.poles(T)),
        rtol=1e-7,
    )


def _box_plants() -> ModalFamily:
    """Nine vertices of Table 5.1's box, the one with the largest G(0) among them."""
    v = table51_box().vertices()
    return v.subset(sorted({*range(1, v.n_plants, 64), int(np.argmax(v.dc_gain()))}))


def test_state_space_output_rows_are_y_and_control() -> None:
    fam = table51_family()
    c = IRCController("modified-irc", 2000.0, 20.0, -0.1, 0.4)
    A, B, Cout, Dout = closed_loop_matrices(c, fam, 0)
    w = np.array([200.0, 3000.0])
    H = np.array([Cout @ np.linalg.solve(1j * x * np.eye(A.shape[0]) - A, B) + Dout for x in w])[
        ..., 0
    ]
    cl = closed_loop_frf(c, fam, w)
    np.testing.assert_allclose(H[:, 0], cl.closed_loop[0], rtol=1e-9)
    np.testing.assert_allclose(H[:, 1], cl.control[0], rtol=1e-9)


def test_shifted_plant_eq_5_6_5_7_for_separated_modes() -> None:
    # Uncoupled approximation: poles of G/(1+KG) near sqrt(omega_r^2 + K F_r)
    fam = table51_family()
    K = 0.5
    w_approx, f_rs = equivalent_plant_modal(fam, K, "resonance-shifted-irc")
    _ss = fam.state_space(0)
    A, B, C = _ss.A, _ss.B, _ss.C
    ev = np.linalg.eigvals(A - K * B @ C)
    w_exact = np.sort(np.abs(ev[ev.imag > 0]))
    np.testing.assert_allclose(w_exact, w_approx[0], rtol=2e-3)
    assert np.all(f_rs == K * fam.residues)
    _, f_mod = equivalent_plant_modal(fam, K, "modified-irc")
    np.testing.assert_array_equal(f_mod, fam.residues)


def test_finite_k_range_matches_routh_closed_form() -> None:
    # One undamped-ish mode with a feed-through that violates eq. (5.4):
    # (s + p + k d)(s^2 + 2 z w s + w^2) - k F = 0; for zeta -> 0 Routh gives the constant
    # term p w^2 + k (d w^2 - F) > 0, i.e. k < p w^2 / (F - d w^2).
    w, F, d, p = 300.0, 9000.0, 0.05, 40.0
    fam = ModalFamily([[w]], [[F]], 1e-9)
    c = IRCController("standard-irc", 10.0, p, -d)
    rng = stable_gain_range(c, fam)
    k_routh = p * w**2 / (F - d * w**2)
    assert rng.hi == pytest.approx(k_routh, rel=1e-6)
    assert rng.crossing_omega == pytest.approx(0.0, abs=1e-3)  # real pole through s = 0


@pytest.mark.parametrize("scheme", ["resonance-shifted-irc", "standard-irc"])
def test_every_gain_inside_range_is_stable_and_end_is_a_crossing(scheme: str) -> None:
    fam = _box_plants()
    if scheme == "standard-irc":
        # Δ violating the pattern for some plants -> finite k range
        c = IRCController("standard-irc", 100.0, 50.0, -0.15)
        gain = "k"
    else:
        c = IRCController("resonance-shifted-irc", 2000.0, 20.0, -0.25, 0.1)
        gain = "shift_gain"
    rng = stable_gain_range(c, fam)
    assert rng.reference_stable
    assert np.isfinite(rng.hi)
    for g in np.linspace(rng.lo, rng.hi, 41)[1:-1]:
        assert _max_re(c.with_(**{gain: float(g)}), fam) < 0
    # at the end a pole sits on the imaginary axis, just beyond it one is in the RHP
    at = _max_re(c.with_(**{gain: rng.hi}), fam)
    scale = float(np.max(np.abs(closed_loop_poles(c.with_(**{gain: rng.hi}), fam))))
    assert abs(at) < 1e-6 * scale
    assert _max_re(c.with_(**{gain: rng.hi * (1 + 1e-4)}), fam) > 0


def test_range_with_positive_lower_end_starts_at_a_crossing() -> None:
    # modified IRC with a feed-through violating eq. (5.4): small K are unstable, the
    # stable K range (lo, inf) starts where a pole crosses the imaginary axis
    fam = _box_plants()
    c = IRCController("modified-irc", 2000.0, 20.0, -0.05, 20.0)
    rng = stable_gain_range(c, fam)
    assert rng.reference_stable and rng.lo > 0 and np.isinf(rng.hi)
    for g in np.geomspace(rng.lo, 1e3 * rng.lo, 25)[1:]:
        assert _max_re(c.with_(shift_gain=float(g)), fam) < 0
    at = c.with_(shift_gain=rng.lo)
    scale = float(np.max(np.abs(closed_loop_poles(at, fam))))
    assert abs(_max_re(at, fam)) < 1e-6 * scale
    assert _max_re(c.with_(shift_gain=rng.lo * (1 - 1e-4)), fam) > 0
    below = stable_gain_range(c.with_(shift_gain=0.1), fam)
    assert not below.reference_stable and not below.contains(0.1)


def test_rs_range_closed_form_for_pure_integrator() -> None:
    # p = 0: the DC condition 1 + K_fb(0) G(0) = 0 with K_fb(0) = K (1 - 1/|delta|)
    # gives K_max = |delta| / (G0 (1 - |delta|)) -- parameters.md [D]: ~1.3 at delta = -0.1
    fam = table51_family().subset([0])
    c = IRCController("resonance-shifted-irc", 2400.0, 0.0, -0.1, 0.5)
    g0 = float(fam.dc_gain()[0])
    rng = stable_gain_range(c, fam)
    assert rng.hi == pytest.approx(0.1 / (g0 * 0.9), rel=1e-6)
    assert rng.hi == pytest.approx(1.3, abs=0.01)


def test_gain_outside_range_is_reported() -> None:
    fam = table51_family()
    c = IRCController("resonance-shifted-irc", 2400.0, 0.0, -0.1, 5.0)
    rng = stable_gain_range(c, fam)
    assert not rng.reference_stable
    assert not rng.contains(5.0)


def test_controller_validation() -> None:
    with pytest.raises(InputError, match="scheme"):
        IRCController("irc", 1.0, 1.0, -0.1)
    with pytest.raises(InputError, match="shift_gain"):
        IRCController("standard-irc", 1.0, 1.0, -0.1, 0.3)
    with pytest.raises(InputError, match="k must be"):
        IRCController("standard-irc", -1.0, 1.0, -0.1)
    fam = ModalFamily([[100.0, 900.0]], [[1.0, -2.0]], 0.01)
    with pytest.raises(InputError, match="collocated"):
        stable_gain_range(IRCController("standard-irc", 1.0, 1.0, -0.1), fam)
    with pytest.raises(InputError, match="collocated"):
        closed_loop_frf(IRCController("standard-irc", 1.0, 1.0, -0.1), fam)


@pytest.mark.parametrize(
    ("args", "match"),
    [((1e300, 20.0, -0.1, 0.0), "k must be within"), ((2000.0, 1e13, -0.1, 0.0), "p must be"),
     ((2000.0, 20.0, 1e300, 0.0), "delta must be within"),
     ((2000.0, 20.0, -1e11, 0.0), "coefficients exceed"),
     ((2000.0, 20.0, -0.1, 1e300), "shift_gain must be within")],
)  # fmt: skip
def test_controller_parameters_that_overflow_the_loop_are_rejected(
    args: tuple[float, float, float, float], match: str
) -> None:
    # delta = 1e300 with k = 2000 raised LinAlgError (infs) in the closed-loop matrices
    from flexpkm.control.irc import MAX_PARAMETER

    assert MAX_PARAMETER == 1e12
    scheme = "standard-irc" if args[3] == 0.0 else "modified-irc"
    with pytest.raises(InputError, match=match):
        IRCController(scheme, *args)
    # realistic gains (thesis Table 5.2 order) stay accepted
    IRCController("modified-irc", 2000.0, 20.0, -0.1, 0.4)
