"""Automatic modal identification against a known truth (issue 11 acceptance).

The truth is :mod:`tests.ema._truth` (beam shapes, unit modal masses): its frequencies,
damping ratios and mass-normalised shapes must come back from virtual hammer tests with
no input but the band.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.analysis.modal import mac
from flexpkm.ema import (
    Channel,
    FRFData,
    estimate_frf,
    identify_modes,
    lsfd,
    mode_complexity,
    simulate_hammer_test,
)
from flexpkm.errors import InputError
from flexpkm.systems import ModalSystem
from tests.ema._truth import CLOSE_F, CLOSE_Z, FIVE_F, FIVE_Z, beam_shapes, system

BAND = (2 * np.pi * 10.0, 2 * np.pi * 400.0)


def _check(fit, freq: np.ndarray, zeta: np.ndarray) -> None:  # type: ignore[no-untyped-def]
    m = fit.modes
    assert m.n_modes == freq.size, f"found {m.freq_hz} Hz, expected {freq} Hz"
    np.testing.assert_allclose(m.freq_hz, freq, rtol=1e-3)  # within 0.1 %
    np.testing.assert_allclose(m.zeta, zeta, rtol=0.10)  # within 10 %
    macs = np.diag(np.asarray(mac(m.shapes, beam_shapes(freq.size))))
    assert np.all(macs > 0.99), macs


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("exp_end", [None, 0.05])
def test_five_modes_two_percent_noise_five_averages(seed: int, exp_end: float | None) -> None:
    """Issue 11: every frequency within 0.1 %, damping within 10 %, MAC > 0.99, no extra mode."""
    hits = simulate_hammer_test(system(FIVE_F, FIVE_Z), n_hits=5, noise=0.02, seed=seed)
    frf = estimate_frf(hits, exp_window_end=exp_end)
    fit = identify_modes(frf, BAND)
    _check(fit, FIVE_F, FIVE_Z)
    m = fit.modes
    # a driving point was measured: shapes are mass normalised (= the truth's phi)
    assert m.scaled
    np.testing.assert_allclose(m.shapes.real, beam_shapes(5), atol=0.03)
    assert np.all(m.complexity < 0.01)
    assert m.n_averages == 5
    assert np.all((m.quality >= 0) & (m.quality <= 1))
    d = fit.to_dict()
    assert d["n_averages"] == 5
    assert [e["natural_freq_hz"] for e in d["modes"]] == sorted(
        e["natural_freq_hz"] for e in d["modes"]
    )
    assert {"natural_freq_hz", "zeta", "quality"} <= set(d["modes"][0])


@pytest.mark.parametrize("seed", [0, 1])
def test_two_modes_one_and_a_half_percent_apart(seed: int) -> None:
    hits = simulate_hammer_test(system(CLOSE_F, CLOSE_Z), n_hits=5, noise=0.02, seed=seed)
    fit = identify_modes(estimate_frf(hits, exp_window_end=0.05), BAND)
    _check(fit, CLOSE_F, CLOSE_Z)
    assert CLOSE_F[2] / CLOSE_F[1] - 1 == pytest.approx(0.015)


def test_poly_reference_two_hammer_positions() -> None:
    sysm = system(CLOSE_F, CLOSE_Z, refs=(0, 2))
    hits = simulate_hammer_test(sysm, reference=0, noise=0.02, seed=1) + simulate_hammer_test(
        sysm, reference=1, noise=0.02, seed=2, force_channel=Channel(3, 3, "force")
    )
    frf = estimate_frf(hits, exp_window_end=0.05)
    assert frf.n_in == 2
    fit = identify_modes(frf, BAND)
    _check(fit, CLOSE_F, CLOSE_Z)
    # modal constants of both references: A_r = phi_o phi_ref
    phi = beam_shapes(4)
    expected = np.einsum("or,ir->oir", phi, phi[[0, 2]])
    np.testing.assert_allclose(fit.modes.modal_constants.real, expected, atol=0.05)


def test_agrees_with_sdypy_ema_given_the_frequencies() -> None:
    """An independent implementation (sdypy-EMA's LSCF, poles picked next to the true
    frequencies by hand) finds the same poles."""
    import warnings

    from sdypy import EMA

    hits = simulate_hammer_test(system(FIVE_F, FIVE_Z), n_hits=5, noise=0.02, seed=4)
    frf = estimate_frf(hits)
    ours = identify_modes(frf, BAND).modes
    sel = frf.freq_hz <= 400
    model = EMA.Model(
        frf=frf.H[:, 0, sel],
        freq=frf.freq_hz[sel],
        lower=10,
        upper=400,
        pol_order_high=60,
        frf_form="accelerance",
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model.get_poles(show_progress=False)
        model.select_closest_poles(list(FIVE_F))
    np.testing.assert_allclose(ours.freq_hz, model.nat_freq, rtol=2e-4)
    np.testing.assert_allclose(ours.zeta, model.nat_xi, rtol=0.05)


def test_lsfd_exact_on_noise_free_modal_sum() -> None:
    """With the true poles, LSFD returns the true residues phi_o phi_i / (2 i omega_d)."""
    sysm = system(FIVE_F, FIVE_Z)
    w = np.linspace(*BAND, 2000)
    frf = FRFData(
        sysm.frf(w),
        w,
        [Channel(o + 1, 3, "displacement") for o in range(4)],
        [Channel(1, 3, "force")],
        "receptance",
    )
    wn = 2 * np.pi * FIVE_F
    wd = wn * np.sqrt(1 - FIVE_Z**2)
    lam = -FIVE_Z * wn + 1j * wd
    res, lower, upper = lsfd(frf, lam)
    phi = beam_shapes(5)
    exact = np.einsum("or,ir->oir", phi, phi[[0]]) / (2j * wd)
    np.testing.assert_allclose(res, exact, rtol=1e-8, atol=1e-12 * np.abs(exact).max())
    assert np.abs(lower).max() < 1e-6 and np.abs(upper).max() < 1e-12


def test_mode_complexity() -> None:
    real = np.array([[1.0], [-2.0], [0.5]]) * np.exp(0.7j)
    assert mode_complexity(real)[0] == pytest.approx(0.0, abs=1e-15)
    circular = np.array([[1.0], [1j], [-1.0], [-1j]])
    assert mode_complexity(circular)[0] == pytest.approx(1.0)


def test_chart_and_errors() -> None:
    hits = simulate_hammer_test(system(FIVE_F, FIVE_Z), n_hits=2, noise=0.02, duration=2.0)
    frf = estimate_frf(hits)
    fit = identify_modes(frf, BAND)
    chart = fit.chart
    assert chart.order.size == chart.omega.size == chart.status.size == chart.cluster.size
    assert set(np.unique(chart.cluster)) == set(range(-1, fit.modes.n_modes))
    assert np.all(chart.status[chart.cluster >= 0] == 4)  # selected poles are fully stable
    synth = fit.synthesised()
    assert synth.shape == fit.frf.H.shape
    with pytest.raises(InputError, match="outside the data"):
        identify_modes(frf, (2 * np.pi * 10, 2 * np.pi * 6000))
    with pytest.raises(InputError, match="at least 3 model orders"):
        identify_modes(frf, BAND, orders=[4, 6])
    rng = np.random.default_rng(0)
    noise = FRFData(
        rng.standard_normal((2, 1, 400)) + 1j * rng.standard_normal((2, 1, 400)),
        np.linspace(1, 400, 400),
        [Channel(1, 1, "acceleration"), Channel(2, 1, "acceleration")],
        [Channel(1, 1, "force")],
        "accelerance",
    )
    with pytest.raises(InputError, match="no mode was stable"):
        identify_modes(noise, (10.0, 390.0))


def _subspace_mac(a: np.ndarray, basis: np.ndarray) -> float:
    """``|Q^H a|^2 / |a|^2`` with ``Q`` an orthonormal basis of the columns of ``basis``."""
    q, _ = np.linalg.qr(basis)
    return float(np.sum(np.abs(q.conj().T @ a) ** 2) / np.real(np.vdot(a, a)))


#: a symmetric structure's repeated mode: beam shapes 2 and 3 at one frequency
REP_F = np.array([35.0, 92.0, 92.0, 250.0])
REP_Z = np.array([0.02, 0.012, 0.012, 0.015])


def test_repeated_mode_with_two_references_is_two_modes() -> None:
    """Two poles at one frequency (multiplicity 2) need two references to be seen as two;
    their shapes are any basis of the pair's subspace, so that is what is checked."""
    sysm = system(REP_F, REP_Z, refs=(0, 1))
    hits = simulate_hammer_test(sysm, reference=0, noise=0.02, seed=1) + simulate_hammer_test(
        sysm, reference=1, noise=0.02, seed=2, force_channel=Channel(2, 3, "force")
    )
    m = identify_modes(estimate_frf(hits), BAND).modes
    assert m.n_modes == 4, m.freq_hz
    np.testing.assert_allclose(m.freq_hz, REP_F, rtol=1e-3)
    np.testing.assert_allclose(m.zeta, REP_Z, rtol=0.1)
    phi = beam_shapes(4)
    pair = m.shapes[:, 1:3]
    for r in (1, 2):  # each true shape of the pair lies in the identified pair's span
        assert _subspace_mac(phi[:, r], pair) > 0.99
    for r in (0, 3):
        assert float(np.asarray(mac(m.shapes[:, [r]], phi[:, [r]]))[0, 0]) > 0.99


def test_repeated_mode_with_one_reference_is_one_mode_in_its_subspace() -> None:
    """One hammer position sees one combination of a repeated pair: one mode, whose shape
    lies in the pair's subspace (a mass-normalised member of it)."""
    hits = simulate_hammer_test(system(REP_F, REP_Z), n_hits=5, noise=0.02, seed=3)
    m = identify_modes(estimate_frf(hits), BAND).modes
    assert m.n_modes == 3, m.freq_hz
    np.testing.assert_allclose(m.freq_hz, REP_F[[0, 1, 3]], rtol=1e-3)
    assert _subspace_mac(m.shapes[:, 1], beam_shapes(4)[:, 1:3]) > 0.99


def test_a_channel_that_sees_only_noise_does_not_spoil_the_poles() -> None:
    """Unit weighting of the outputs: a fifth accelerometer on a node of every mode (only
    its noise floor) leaves the issue-11 accuracy of the five modes intact."""
    base = system(FIVE_F, FIVE_Z)
    sysm = ModalSystem(
        base.omega, base.zeta, base.B_modal, np.vstack([base.C_modal, np.zeros((1, 5))])
    )
    hits = simulate_hammer_test(sysm, n_hits=5, noise=0.02, noise_floor=1e-3, seed=0)
    assert np.std(hits[0].data[-1]) > 0  # the fifth channel holds noise only
    m = identify_modes(estimate_frf(hits), BAND).modes
    assert m.n_modes == 5, m.freq_hz
    np.testing.assert_allclose(m.freq_hz, FIVE_F, rtol=1e-3)
    np.testing.assert_allclose(m.zeta, FIVE_Z, rtol=0.1)
