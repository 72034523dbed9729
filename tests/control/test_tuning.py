"""IRC tuning: closed-form single-mode optimum (vs brute force), feed-through rule, optimiser."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from flexpkm.control import (
    IRCController,
    closed_loop_poles,
    feedthrough_limit,
    irc_zero,
    single_mode_optimum,
    table51_family,
)
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily


def _min_damping(poles: np.ndarray) -> float:
    return float(np.min(-poles.real / np.abs(poles)))


@pytest.mark.parametrize(
    ("w", "F", "delta"),
    [(222.63, 2206.0, -0.1), (500.0, 1e4, -0.06), (1000.0, 1e6, -1.15)],  # z/w 0.75, 0.58, 0.36
)
def test_single_mode_optimum_vs_brute_force(w: float, F: float, delta: float) -> None:
    opt = single_mode_optimum(w, F, delta)
    # zero of F/(w^2 - z^2) + delta = 0 (eq. 5.4)
    assert opt.z == pytest.approx(w * np.sqrt(1 + F / (delta * w**2)), rel=1e-10)
    # Brute force over k with the real closed loop of flexpkm (undamped plant, p = 0), on
    # a grid that does not contain the closed-form k (off-centre, even number of points)
    fam = ModalFamily([[w]], [[F]], 0.0)

    def damping(k: float) -> float:
        return _min_damping(closed_loop_poles(IRCController("standard-irc", k, 0.0, delta), fam))

    ks = np.geomspace(opt.k / 4.7, opt.k * 5.3, 4000)
    step = ks[1] / ks[0] - 1
    damp = [damping(float(k)) for k in ks]
    j = int(np.argmax(damp))
    assert 0 < j < ks.size - 1  # an interior maximum
    # Preumont (2011) sec. 6.3: zeta_max = (w - z)/(2 z) at k |delta| = w sqrt(w/z)
    assert abs(ks[j] / opt.k - 1) <= step
    assert damp[j] <= opt.zeta_max * (1 + 1e-12)  # nothing on the grid beats the optimum
    assert damp[j] == pytest.approx(opt.zeta_max, rel=1e-5)  # quadratic peak, step ~ 6e-4
    # polish the brute-force maximum (bounded 1-D search, independent of the closed form)
    pol = minimize_scalar(
        lambda x: -damping(float(np.exp(x))),
        bounds=(np.log(ks[j - 1]), np.log(ks[j + 1])),
        method="bounded",
        options={"xatol": 1e-10},
    )
    assert -pol.fun == pytest.approx(opt.zeta_max, rel=1e-9)
    assert np.exp(pol.x) == pytest.approx(opt.k, rel=1e-4)


def test_single_mode_optimum_outside_its_range() -> None:
    # z <= w/3: (w - z)/(2 z) >= 1 is not a reachable damping ratio (brute force: the
    # complex pair becomes critically damped, max damping 1, not 7/6 at z = 0.3 w)
    w, F, delta = 1.0, 0.091, -0.1  # z = 0.3 w
    with pytest.raises(InputError, match="omega/3"):
        single_mode_optimum(w, F, delta)
    fam = ModalFamily([[w]], [[F]], 0.0)
    best = max(
        _min_damping(closed_loop_poles(IRCController("standard-irc", float(k), 0.0, delta), fam))
        for k in np.geomspace(1.0, 100.0, 2000)
    )
    assert best == pytest.approx(1.0, abs=1e-3) and best < (1 - 0.3) / (2 * 0.3)


def test_irc_zero_multi_mode_and_bad_delta() -> None:
    fam = table51_family()
    w, f = fam.omega[0], fam.residues[0]
    z = irc_zero(w, f, -0.1)
    assert 0 < z < w[0]
    assert float(np.sum(f / (w**2 - z**2))) == pytest.approx(0.1, rel=1e-9)
    with pytest.raises(InputError, match="delta must be <"):
        irc_zero(w, f, -0.05)  # G(0) = 0.0858 > 0.05: no zero below mode 1


@given(st.floats(min_value=0.01, max_value=5.0))
def test_feedthrough_limit_orders(K: float) -> None:
    fam = table51_family()
    std = feedthrough_limit(fam)
    mod = feedthrough_limit(fam, "modified-irc", K)
    rs = feedthrough_limit(fam, "resonance-shifted-irc", K)
    assert std == pytest.approx(-fam.dc_gain().max())
    assert mod > std  # G/(1+KG) has a smaller static gain
    assert rs == pytest.approx(K * mod)


@pytest.mark.parametrize(
    ("targets", "match"),
    [((1, 1), "distinct"), ((3, 1, 3), "distinct"), ((), "at least one"), ((0,), ">= 1"),
     ((4,), "<= 3"), ((1.5,), "integer"), ("13", "sequence")],
)  # fmt: skip
def test_target_modes_checked_everywhere(targets: tuple[int, ...], match: str) -> None:
    # --target-modes 1,1 used to weight mode 1 twice and report it twice (silently)
    from flexpkm.control import check_target_modes, evaluate_design, table51_box, tune_robust

    box = table51_box()
    with pytest.raises(InputError, match=match):
        check_target_modes(targets, box.n_modes)
    with pytest.raises(InputError, match=match):
        tune_robust(box, "standard-irc", targets)
    c = IRCController("standard-irc", 200.0, 0.0, -0.25)
    with pytest.raises(InputError, match=match):
        evaluate_design(c, box, targets)
    assert check_target_modes([3, 1], 3) == (3, 1)
