"""The sampled loop (thesis section 5.4.2): exact partial-fraction ZOH against the real
state-space loop and python-control, and exact peak location against a 40 000-point grid."""

from __future__ import annotations

import numpy as np
import pytest

import control
from flexpkm.control import (
    IRCController,
    SampledLoop,
    bessel_filter,
    discrete_loop,
    discretise,
    sample_plants,
)
from flexpkm.control.sampled import (
    band_limits,
    closed_loop_spectral_radius,
    controller_frf,
    refine_extrema,
)
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

FAM = ModalFamily(
    [[222.63, 1787.1, 5188.0], [129.46, 1533.5, 3803.0]],
    [[2206.0, 13645.0, 996162.0], [754.7, 3916.2, 243929.0]],
    [[0.01, 0.005, 0.02], [0.015, 0.01, 0.005]],
    feedthrough=[0.13, 0.0],
)
CTRL = [
    IRCController("standard-irc", 2100.0, 22.0, -0.25),
    IRCController("modified-irc", 1281.0, 122.0, -0.165, 0.3),
    IRCController("resonance-shifted-irc", 1281.0, 122.0, -0.165, 0.3),
]


@pytest.mark.parametrize("nd", [0, 1, 2])
@pytest.mark.parametrize("aa", [2500.0, None])
@pytest.mark.parametrize("ctrl", CTRL, ids=[c.scheme for c in CTRL])
def test_partial_fractions_equal_the_state_space_loop(
    ctrl: IRCController, aa: float | None, nd: int
) -> None:
    """y/d and the spectral radius of the partial-fraction loop equal those of the
    cont2discrete state-space loop (both state orderings), with a feed-through and
    per-plant damping."""
    lp = SampledLoop(delay_samples=nd, aa_cutoff_hz=aa)
    sp = sample_plants(FAM, lp)
    d = discretise(ctrl, 4000.0, "tustin")
    w = np.linspace(10.0, 0.99 * lp.nyquist, 300)
    pm, py = sp.frf(w)
    ycl = py / (1.0 - controller_frf(d, w, nd) * pm)
    rho = closed_loop_spectral_radius(sp, d)
    for i in range(2):
        for states in ("blocks", "stacked"):
            ref = discrete_loop(d, FAM, i, delay_samples=nd, aa_cutoff_hz=aa, states=states)
            np.testing.assert_allclose(ycl[i], ref.frf(w), rtol=1e-9)
            assert rho[i] == pytest.approx(ref.spectral_radius, abs=1e-12)


def test_against_python_control() -> None:
    """Plant + Bessel filter discretised by python-control (c2d, zoh), one-sample delay and
    the discrete controller in negative feedback: same poles and y/d."""
    c = CTRL[1]
    lp = SampledLoop()
    d = discretise(c, lp.fs_hz, "prewarp")
    sp = sample_plants(FAM, lp)
    T = lp.T
    for i in range(2):
        ss = FAM.state_space(i).to_control()
        bf, af = bessel_filter(4, 2500.0)
        aa = control.ss(control.tf(bf, af))
        plant_m = control.c2d(control.series(ss, aa), T, "zoh")
        plant_y = control.c2d(ss, T, "zoh")
        kz = control.ss(
            control.tf(np.asarray(d.b), np.asarray(d.a), T) * control.tf([1.0], [1.0, 0.0], T)
        )
        # u = d + z^-1 C y_m: the loop from d to y_m is Pm / (1 - z^-1 C Pm) (state space
        # throughout: polynomial roots of the 12th-order loop lose ~1e-6 near |z| = 1)
        loop = control.feedback(plant_m, kz, sign=+1)
        poles = control.poles(loop)
        assert np.max(np.abs(poles)) == pytest.approx(
            closed_loop_spectral_radius(sp, d, [i])[0], rel=1e-9
        )
        w = np.array([100.0, 1000.0, 5000.0])
        pm, py = sp.frf(w, [i])
        ycl = py[0] / (1.0 - controller_frf(d, w, 1) * pm[0])
        z = np.exp(1j * w * T)
        ref = np.array(plant_y(z)).ravel() / (
            1.0 - np.array(kz(z)).ravel() * np.array(plant_m(z)).ravel()
        )
        np.testing.assert_allclose(ycl, ref, rtol=1e-8)


def test_refined_peaks_against_a_40000_point_grid() -> None:
    """Acceptance: every closed-loop peak is located exactly: the refined maximum of each
    band is never below the maximum of a 40 000-point grid of that band and exceeds it by
    less than the grid's resolution allows (sampled and continuous loops, all modes)."""
    lp = SampledLoop()
    c = CTRL[0]
    d = discretise(c, lp.fs_hz)
    sp = sample_plants(FAM, lp)
    lo, hi = band_limits(FAM.omega, (1, 2, 3), upper=0.999 * lp.nyquist)

    def cl_db(rows: np.ndarray, w: np.ndarray) -> np.ndarray:
        pm, py = sp.frf(w, rows // 3)
        return 20 * np.log10(np.abs(py / (1.0 - controller_frf(d, w, 1) * pm)))

    n = FAM.n_plants * 3
    coarse = np.stack([np.geomspace(lo[i // 3, i % 3], hi[i // 3, i % 3], 25) for i in range(n)])
    rows = np.arange(n)
    peak, where = refine_extrema(cl_db, coarse, cl_db(rows, coarse))
    for i in range(n):
        dense = np.linspace(lo[i // 3, i % 3], hi[i // 3, i % 3], 40_000)[None, :]
        ref = cl_db(np.array([i]), dense)[0]
        assert peak[i] >= ref.max() - 1e-9
        assert peak[i] - ref.max() < 1e-3
        assert lo[i // 3, i % 3] <= where[i] <= hi[i // 3, i % 3]

    # and minima (the modulus margin) the same way
    def mm(rows_: np.ndarray, w: np.ndarray) -> np.ndarray:
        return np.abs(1.0 - controller_frf(d, w, 1) * sp.frf(w, rows_)[0])

    grid = np.stack([np.geomspace(10.0, 0.999 * lp.nyquist, 60)] * 2)
    m, _ = refine_extrema(mm, grid, mm(np.arange(2), grid), kind="min")
    dense = np.linspace(10.0, 0.999 * lp.nyquist, 40_000)
    ref_m = mm(np.arange(2), np.stack([dense] * 2)).min(axis=1)
    assert np.all(m <= ref_m + 1e-9)


def test_loop_validation() -> None:
    with pytest.raises(InputError, match="delay_samples"):
        SampledLoop(delay_samples=-1)
    with pytest.raises(InputError, match="aa_cutoff_hz"):
        SampledLoop(aa_cutoff_hz=0.0)
    with pytest.raises(InputError, match="0 < zeta"):
        sample_plants(ModalFamily([[100.0]], [[1.0]], 0.0))
    assert SampledLoop().to_dict()["aa_filter"] == {
        "type": "bessel",
        "order": 4,
        "cutoff_hz": 2500.0,
    }
