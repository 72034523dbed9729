"""QFT bounds vs brute-force |L/(1+L)| and |P/(1+L)| on fine gain grids (thesis eq. 5.8-5.11)."""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.control import IRCController, table51_box
from flexpkm.control.qft import (
    bounds_are_connected,
    disturbance_bounds,
    forbidden_intervals,
    margins_from_mu,
    nichols,
    robust_stability_bounds,
    template,
)
from flexpkm.errors import InputError


def _template(n: int = 12):  # type: ignore[no-untyped-def]
    fam = table51_box().sample(n - 1, seed=1)
    c = IRCController("modified-irc", 2000.0, 20.0, -0.25, 0.3)
    w = np.array([150.0, 230.0, 900.0, 1800.0, 5200.0])
    return template(c.qft_plant_frf(fam, w), w, 0)


def _brute(tpl, j: int, phi_deg: float, spec: float, kind: str) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    g = np.logspace(-3, 3, 60001)  # 0.002 dB steps
    L0 = g * np.exp(1j * np.radians(phi_deg))
    r = tpl.P[:, j] / tpl.P[tpl.nominal, j]
    L = L0[None, :] * r[:, None]
    if kind == "rs":
        bad = np.any(np.abs(L / (1 + L)) > spec, axis=0)
    else:
        bad = np.any(np.abs(tpl.P[:, j, None] / (1 + L)) > spec, axis=0)
    return g, bad


@pytest.mark.parametrize("mu", [1.2, 2.0, 0.8, 1.0])
def test_robust_stability_bounds_vs_brute_force(mu: float) -> None:
    tpl = _template()
    ph = np.array([-250.0, -180.0, -140.0, -90.0, -20.0])
    b = robust_stability_bounds(tpl, mu, ph)
    for j in range(tpl.omega.shape[0]):
        for k, phi in enumerate(ph):
            g, bad = _brute(tpl, j, phi, mu, "rs")
            if not bad.any():  # nothing forbidden inside the brute-force grid
                assert np.isnan(b.hi_db[j, k]) or b.lo_db[j, k] > 59.9
                continue
            lo_bf = 20 * np.log10(g[bad].min())
            hi_bf = 20 * np.log10(g[bad].max())
            assert b.lo_db[j, k] == pytest.approx(lo_bf, abs=2e-3)
            if hi_bf < 59.9:
                assert b.hi_db[j, k] == pytest.approx(hi_bf, abs=2e-3)
            else:
                assert b.hi_db[j, k] > 59.9


@pytest.mark.parametrize("delta_d", [0.02, 0.5, 5.0])
def test_disturbance_bounds_vs_brute_force(delta_d: float) -> None:
    tpl = _template()
    ph = np.array([-300.0, -180.0, -100.0, -10.0])
    b = disturbance_bounds(tpl, delta_d, ph)
    for j in range(tpl.omega.shape[0]):
        for k, phi in enumerate(ph):
            g, bad = _brute(tpl, j, phi, delta_d, "dist")
            if not bad.any():
                assert np.isnan(b.hi_db[j, k])
                continue
            hi_bf = 20 * np.log10(g[bad].max())
            assert b.hi_db[j, k] == pytest.approx(hi_bf, abs=2e-3)
            if g[bad].min() > g[0]:
                assert b.lo_db[j, k] == pytest.approx(20 * np.log10(g[bad].min()), abs=2e-3)
            else:
                assert b.lo_db[j, k] < -59.9


def test_violated_matches_direct_check() -> None:
    tpl = _template()
    b = robust_stability_bounds(tpl, 1.2)
    c = IRCController("modified-irc", 2000.0, 20.0, -0.25, 0.3)
    L0 = c.compensator_frf(tpl.omega) * tpl.P[0]
    L = L0[None, :] * tpl.P / tpl.P[0]
    direct = np.any(np.abs(L / (1 + L)) > 1.2, axis=0)
    np.testing.assert_array_equal(b.violated(L0), direct)


def test_margins_from_mu_brute_force() -> None:
    mu = 1.3
    gm, pm = margins_from_mu(mu)
    # GM: on the negative real axis |L|/(1-|L|) = mu
    x = np.linspace(0, 0.99, 200001)
    ok = x / (1 - x) <= mu
    assert 20 * np.log10(1 / x[ok].max()) == pytest.approx(gm, abs=1e-3)
    # PM: on |L| = 1, |L/(1+L)| = 1/|1+e^{i t}| <= mu
    t = np.radians(np.linspace(0, 180, 180001))
    ok = 1 / np.abs(1 + np.exp(1j * (np.pi - t))) <= mu
    assert np.degrees(t[ok].min()) == pytest.approx(pm, abs=1e-3)


def test_template_validation_and_nichols() -> None:
    with pytest.raises(InputError, match="shape"):
        template(np.ones((3, 4)), np.ones(5))
    with pytest.raises(InputError, match="non-zero"):
        template(np.zeros((2, 2)), np.ones(2))
    ph, mag = nichols(np.array([[-1.0 + 0j, 1j]]))
    assert mag[0, 0] == pytest.approx(0.0)
    assert -360 < ph[0, 0] <= 0


def test_threads_give_identical_bounds() -> None:
    tpl = _template()
    a = robust_stability_bounds(tpl, 1.2, threads=1)
    b = robust_stability_bounds(tpl, 1.2, threads=3)
    np.testing.assert_array_equal(a.hi_db, b.hi_db)
    c = disturbance_bounds(tpl, 0.3, threads=1)
    d = disturbance_bounds(tpl, 0.3, threads=2)
    np.testing.assert_array_equal(c.lo_db, d.lo_db)


@pytest.mark.parametrize(
    ("kind", "spec"),
    [("robust_stability", 1.2), ("robust_stability", 2.0), ("robust_stability", 0.8),
     ("disturbance", 0.5), ("disturbance", 5.0)],
)  # fmt: skip
def test_hull_and_connectivity_vs_brute_force(kind: str, spec: float) -> None:
    """The bound is the hull of the plants' forbidden intervals: the float64 per-plant
    intervals reproduce the (float32) bounds, and ``bounds_are_connected`` is False exactly
    where the brute-force forbidden set has a gap (the hull is conservative there)."""
    tpl = _template()
    ph = np.linspace(-357.0, 0.0, 12)
    lo, hi = forbidden_intervals(tpl, kind, spec, ph)
    fn = robust_stability_bounds if kind == "robust_stability" else disturbance_bounds
    b = fn(tpl, spec, ph)
    none = np.all(np.isnan(hi), axis=1)
    np.testing.assert_array_equal(np.isnan(b.hi_db), none)
    with np.errstate(divide="ignore", invalid="ignore"):
        h_lo = 20 * np.log10(np.nanmin(np.where(none[:, None, :], 1.0, lo), axis=1))
        h_hi = 20 * np.log10(np.nanmax(np.where(none[:, None, :], 1.0, hi), axis=1))
    some = ~none
    np.testing.assert_allclose(b.lo_db[some], h_lo[some], atol=2e-4)
    np.testing.assert_allclose(b.hi_db[some], h_hi[some], atol=2e-4)
    conn = bounds_are_connected(lo, hi)
    n_gaps = 0
    for j in range(tpl.omega.shape[0]):
        for k, phi in enumerate(ph):
            _, bad = _brute(tpl, j, phi, spec, "rs" if kind == "robust_stability" else "dist")
            idx = np.flatnonzero(bad)
            brute_connected = idx.size == 0 or idx[-1] - idx[0] + 1 == idx.size
            assert bool(conn[j, k]) == brute_connected, (j, phi)
            n_gaps += not brute_connected
    if kind == "robust_stability" and spec > 1:
        assert n_gaps > 0  # the case exists on this template: the test exercises it
    with pytest.raises(InputError, match="kind"):
        forbidden_intervals(tpl, "tracking", spec)
