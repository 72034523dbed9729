"""The stiffest roll angle at a pose and along a tool path (thesis section 3.3.3, 6.2).

References and invariants:

* dynamic programming against brute force (every roll sequence of a short path);
* symmetry: with circular rails of uniform stiffness the centred, level pose at roll c is the
  pose at roll 0 turned rigidly about the base axis, so its natural frequencies are the same
  and its receptance is ``Rz(c) H(0) Rz(c)ᵀ`` (to solver precision);
* away from the axis the roll changes the frequencies only at second order in the tilt
  (C3 symmetry: the split of the first mode pair depends on the roll through
  ``|v|² cos 3c``) while the pair's directions turn 1.5 times as fast as the roll
  (first order) — why the issue saw the amplitude change ~3x and the frequency ±0.1 %;
* a rail whose support stiffness depends on the carriage position (a base-fixed asymmetry)
  makes the frequencies change with the roll at the centred pose too.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from flexpkm.analysis.dynamic_stiffness import frf_modal
from flexpkm.analysis.modal import modal_analysis
from flexpkm.analysis.redundancy import (
    max_min_path,
    mode_azimuths,
    pose_stiffness,
    roll_feasibility,
    roll_path,
    roll_study,
)
from flexpkm.errors import ConfigurationError, InputError
from flexpkm.fem import assemble
from flexpkm.fem.pkm import machine_frame
from flexpkm.models import load_model, with_overrides

CENTRED = [0.0, 0.0, 0.30, 0.0, 0.0, 0.0]
TILTED = [0.005, 0.0, 0.30, math.radians(5.0), 0.0, 0.0]


def _brute(T: np.ndarray, g: np.ndarray, step: float) -> tuple[float, float]:
    best = (-math.inf, -math.inf)
    for seq in itertools.product(range(g.size), repeat=T.shape[0]):
        if any(abs(g[a] - g[b]) > step + 1e-12 for a, b in itertools.pairwise(seq)):
            continue
        vals = T[np.arange(T.shape[0]), list(seq)]
        best = max(best, (float(vals.min()), float(vals.sum())))
    return best


def test_max_min_path_equals_brute_force() -> None:
    rng = np.random.default_rng(12)
    g = np.linspace(-0.3, 0.3, 6)
    for trial in range(40):
        T = rng.uniform(1.0, 10.0, size=(4, g.size)).round(1)  # ties happen
        T[rng.random(T.shape) < 0.2] = -np.inf
        step = [0.12, 0.24, 10.0][trial % 3]
        want = _brute(T, g, step)
        if not math.isfinite(want[0]):
            with pytest.raises(ConfigurationError, match="no roll sequence"):
                max_min_path(T, g, step)
            continue
        idx = max_min_path(T, g, step)
        vals = T[np.arange(4), idx]
        assert np.all(np.abs(np.diff(g[idx])) <= step + 1e-12)
        assert (float(vals.min()), float(vals.sum())) == pytest.approx(want)
    with pytest.raises(InputError, match="table must have shape"):
        max_min_path(np.zeros((2, 3)), g, 0.1)
    with pytest.raises(InputError, match="ascending"):
        max_min_path(np.zeros((2, 2)), [0.1, 0.0], 0.1)


def test_roll_path_fe_against_brute_force_on_a_short_path() -> None:
    model = load_model("prototype3")
    poses = np.array([TILTED, [0.0, 0.005, 0.30, 0.0, math.radians(4.0), 0.0], CENTRED])
    g = np.deg2rad([-20.0, -10.0, 0.0, 10.0, 20.0])
    step = math.radians(10.0)
    res = roll_path(model, poses, roll_grid=g, max_roll_step=step, n_modes=12)
    # the table, cell by cell, is pose_stiffness (or infeasible)
    ok = roll_feasibility(model, poses, g)
    T = np.full(ok.shape, -np.inf)
    for k, j in np.argwhere(ok):
        T[k, j] = pose_stiffness(model, [*poses[k, :5], g[j]], n_modes=12).objective
    np.testing.assert_allclose(res.table, T, rtol=1e-12)
    want = _brute(T, g, step)
    assert (res.bottleneck, float(res.objective.sum())) == pytest.approx(want, rel=1e-12)
    assert np.all(np.abs(np.diff(res.rolls)) <= step + 1e-12)
    np.testing.assert_allclose(res.poses[:, :5], poses[:, :5])
    assert res.source == "fe" and res.to_dict()["fe_objective_N_per_m"] is None


def test_roll_is_a_rigid_rotation_at_the_centred_pose() -> None:
    model = load_model("prototype3")
    w = 2 * np.pi * np.array([40.0, 83.0, 150.0, 400.0])
    out = []
    for c in (0.0, math.radians(20.0)):
        mf = machine_frame(model, pose=[*CENTRED[:5], c])
        modal = modal_analysis(assemble(mf.frame), 12)
        out.append((modal.freq_hz, frf_modal(modal, w).H))
    np.testing.assert_allclose(out[1][0], out[0][0], rtol=1e-9)
    c = math.radians(20.0)
    R = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
    rotated = np.einsum("ia,abf,jb->ijf", R, out[0][1], R)
    np.testing.assert_allclose(out[1][1], rotated, atol=1e-9 * np.abs(rotated).max())


def _first_pair(model, tilt_deg: float, roll_deg: float):  # type: ignore[no-untyped-def]
    f, az = mode_azimuths(
        model, [0.0, 0.0, 0.30, math.radians(tilt_deg), 0.0, math.radians(roll_deg)], 2
    )
    return f, math.degrees(az[0])


def test_roll_changes_frequencies_at_second_order_and_turns_the_modes_at_first() -> None:
    model = load_model("prototype3")
    spread = {}
    for tilt in (4.0, 8.0):
        f = np.array([_first_pair(model, tilt, c)[0][0] for c in (-10.0, 0.0, 10.0)])
        spread[tilt] = float(f.max() / f.min() - 1.0)
    assert 0.0 < spread[4.0] < 5e-3
    assert 3.2 < spread[8.0] / spread[4.0] < 6.0  # quadratic in the tilt (4), not linear (2)
    # the first mode's direction at the tool tip turns 1.5 x the roll (small tilt)
    a0 = _first_pair(model, 2.0, -10.0)[1]
    a1 = _first_pair(model, 2.0, 10.0)[1]
    turn = (a1 - a0 + 90.0) % 180.0 - 90.0  # a mode's direction is defined modulo 180 deg
    assert turn / 20.0 == pytest.approx(1.5, abs=0.05)
    # the azimuth is the tool-tip direction of the mode, modulo 180 deg
    mf = machine_frame(model, pose=[0.0, 0.0, 0.30, math.radians(2.0), 0.0, 0.0])
    fe = assemble(mf.frame)
    v = np.asarray(fe.point_matrix("tcp", dofs=3) @ modal_analysis(fe, 2).shapes[:, 0])
    az = math.radians(_first_pair(model, 2.0, 0.0)[1])
    assert (
        abs(abs(v[0] * math.cos(az) + v[1] * math.sin(az)) - math.hypot(v[0], v[1]))
        < 1e-9 * abs(v).max()
    )


def test_roll_study_tilted_pose_amplitude_not_frequency() -> None:
    """The issue's observation, reproduced: over the feasible roll range at a slightly
    tilted pose the minimum dynamic stiffness in x changes several-fold, the first
    natural frequency by under 1 %; the refined optimum beats every grid point."""
    model = load_model("prototype3")
    rs = roll_study(model, TILTED, n_rolls=11, n_modes=12)
    assert len(rs.branches) == 8 and rs.feasible[1:].sum() == 0  # one feasible branch
    v = rs.variation(0)
    assert v["k_x"] > 2.0 and v["f1"] < 0.01
    assert rs.best is not None
    assert rs.best.objective >= np.nanmax(rs.objective[0])
    ((lo, hi),) = rs.intervals[0]
    assert lo <= rs.best.pose[5] <= hi
    d = rs.to_dict()
    assert d["best"]["roll_deg"] == pytest.approx(math.degrees(rs.best.pose[5]))
    assert len(d["branches"]) == 8 and d["branches"][1]["feasible_intervals_deg"] == []


def test_a_position_dependent_rail_breaks_the_symmetry() -> None:
    model = load_model("prototype3")
    uniform = roll_study(model, CENTRED, n_rolls=5, n_modes=8, branches="model", refine=False)
    assert uniform.variation()["f1"] < 1e-9
    soft_ends = with_overrides(model, {"structure.rail_stiffness_end_ratio": 0.5})
    rs = roll_study(soft_ends, CENTRED, n_rolls=5, n_modes=8, branches="model", refine=False)
    assert rs.variation()["f1"] > 0.01
    with pytest.raises(InputError, match="branches must be"):
        roll_study(model, CENTRED, branches="some")
    with pytest.raises(InputError, match="directions"):
        pose_stiffness(model, CENTRED, directions=("q",))
