"""Redundancy of a 6-dof PKM for 5-axis machining: the stiffest roll, at a pose and on a path.

For a tool position and axis, the roll ``c`` about the tool axis is redundant (thesis
section 3.3.3): every feasible roll, on every inverse-kinematics branch, is a different
joint-space configuration with its own tool-tip dynamic stiffness.

* :func:`pose_stiffness` — one configuration: FE model, modes, and the minimum dynamic
  stiffness per direction located exactly
  (:func:`~flexpkm.analysis.dynamic_stiffness.min_dynamic_stiffness_exact`);
* :func:`roll_study` — the roll swept over its feasible range on every branch, and the
  stiffest choice refined by a bounded Brent search on the continuous objective;
* :func:`max_min_path` — dynamic programming over a roll grid along a tool path: the
  roll sequence that maximises the smallest objective along the path (ties: the largest
  sum) with a bounded roll change per path point;
* :func:`roll_path` — the tool-path optimiser: kinematic feasibility (joint limits) from
  the inverse kinematics, the objective from the FE model or from a surrogate
  (:mod:`flexpkm.analysis.emulator`).

The objective is the smallest of the minimum dynamic stiffnesses over the chosen
directions (default x, y, z) [N/m].

References
----------
Thesis section 3.3.3 (Figs 3.19–3.20), section 6.2 (on-line optimisation of the redundant
configuration along the tool path); R. Bellman, *Dynamic Programming*, Princeton 1957
(the bottleneck recursion); R. P. Brent (1973) ch. 5.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_nonnegative, describe, readonly
from flexpkm.analysis.dynamic_stiffness import min_dynamic_stiffness_exact
from flexpkm.analysis.modal import modal_analysis
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.fem import assemble
from flexpkm.fem.pkm import machine_frame
from flexpkm.kinematics import (
    all_branches,
    feasible_roll_intervals,
    inverse_kinematics,
    machine_from_model,
    pose_to_dict,
    resolve_configuration,
    with_branch,
)
from flexpkm.models.pkm import PKMModel

Array = NDArray[np.float64]

__all__ = [
    "DEFAULT_BAND",
    "PoseStiffness",
    "RollPath",
    "RollStudy",
    "max_min_path",
    "mode_azimuths",
    "pose_stiffness",
    "roll_feasibility",
    "roll_path",
    "roll_study",
]

#: Default band of the minimum dynamic stiffness [rad/s]: the thesis's 1–1000 Hz.
DEFAULT_BAND = (2.0 * math.pi * 1.0, 2.0 * math.pi * 1000.0)
_DIRS = ("x", "y", "z")


def _model(model: Any) -> PKMModel:
    if not isinstance(model, PKMModel):
        raise InputError(f"model must be a PKMModel, got {type(model).__name__}")
    return model


def _directions(directions: Sequence[str]) -> tuple[int, ...]:
    if isinstance(directions, str) or not directions:
        raise InputError(f"directions must be a non-empty sequence of x, y, z, got {directions!r}")
    bad = [d for d in directions if d not in _DIRS]
    if bad:
        raise InputError(f"directions must be among x, y, z, got {directions!r}")
    return tuple(_DIRS.index(d) for d in directions)


@dataclass(frozen=True, eq=False)
class PoseStiffness:
    """Tool-tip dynamic stiffness of one configuration.

    Attributes
    ----------
    pose : (6,) array
        ``(x, y, z [m], a, b, c [rad])``.
    branch : tuple of int
        Working mode per chain.
    actuated : (n_actuated,) array
        Actuated joints [rad, m].
    k_min : (3,) array
        Minimum dynamic stiffness in x, y, z over the band [N/m] (located exactly).
    peak_hz : (3,) array
        Frequency of each direction's compliance peak [Hz].
    modes_hz : (n_modes,) array
        Natural frequencies [Hz].
    objective : float
        Smallest ``k_min`` over the chosen directions [N/m].
    dominant_hz : float
        Frequency of the compliance peak that sets ``objective`` [Hz].

    References
    ----------
    Thesis section 3.1 (minimum dynamic stiffness), section 3.3.3.
    """

    pose: Array
    branch: tuple[int, ...]
    actuated: Array
    k_min: Array
    peak_hz: Array
    modes_hz: Array
    objective: float
    dominant_hz: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (roll in degrees where named ``_deg``)."""
        return {
            "pose": pose_to_dict(self.pose),
            "roll_deg": math.degrees(float(self.pose[5])),
            "branch": list(self.branch),
            # actuated joints (theta_i [rad], q_i [m]) in the units of their keys
            "theta_deg": np.rad2deg(self.actuated[0::2]).tolist(),
            "slide_m": self.actuated[1::2].tolist(),
            "min_dynamic_stiffness_N_per_m": dict(zip(_DIRS, self.k_min.tolist(), strict=True)),
            "peak_freq_hz": dict(zip(_DIRS, self.peak_hz.tolist(), strict=True)),
            "natural_freq_hz": self.modes_hz.tolist(),
            "objective_N_per_m": self.objective,
            "dominant_freq_hz": self.dominant_hz,
        }


def pose_stiffness(
    model: PKMModel,
    pose: ArrayLike,
    *,
    branch: Sequence[int] | None = None,
    band: tuple[float, float] = DEFAULT_BAND,
    n_modes: int = 30,
    directions: Sequence[str] = _DIRS,
) -> PoseStiffness:
    """Minimum dynamic stiffness of ``model`` at a tool pose (one FE evaluation).

    Parameters
    ----------
    model : PKMModel
    pose : (6,) array_like
        ``(x, y, z [m], a, b, c [rad])``.
    branch : sequence of int, optional
        Working mode per chain (default the model's).
    band : (float, float)
        Frequency band [rad/s].
    n_modes : int
        Modes in the superposition (thesis eq. 3.2).
    directions : sequence of str
        Directions whose smallest minimum stiffness is the objective.

    Returns
    -------
    PoseStiffness

    Raises
    ------
    ConfigurationError
        Unreachable pose, joint out of range, singular configuration.

    References
    ----------
    Thesis sections 3.1, 3.2.2 and 3.3.3.
    """
    mdl = _model(model)
    idx = _directions(directions)
    nm = check_int("n_modes", n_modes, lo=1)
    cfg = resolve_configuration(mdl, pose=pose, branch=branch)
    mf = machine_frame(mdl, cfg)
    modal = modal_analysis(assemble(mf.frame), nm)
    res = min_dynamic_stiffness_exact(modal, band)
    k = np.asarray(res.k_min)
    j = idx[int(np.argmin(k[list(idx)]))]
    mach = machine_from_model(mdl)
    return PoseStiffness(
        pose=readonly(np.array(cfg.state.pose)),
        branch=tuple(int(b) for b in (branch if branch is not None else mach.branch)),
        actuated=readonly(np.array(cfg.state.actuated)),
        k_min=readonly(k.copy()),
        peak_hz=readonly(np.array(res.freq_hz)),
        modes_hz=readonly(np.array(modal.freq_hz)),
        objective=float(k[j]),
        dominant_hz=float(res.freq_hz[j]),
    )


def mode_azimuths(model: PKMModel, pose: ArrayLike, n_modes: int = 2) -> tuple[Array, Array]:
    """Natural frequencies and the azimuth of each mode's tool-tip translation.

    The azimuth is the angle of the mode's tool-tip motion in the base x–y plane, modulo
    π (a mode's sign is arbitrary); with the frequencies it shows how the roll turns the
    first mode pair (thesis section 3.3.3).

    Parameters
    ----------
    model : PKMModel
    pose : (6,) array_like
        ``(x, y, z [m], a, b, c [rad])``.
    n_modes : int
        Lowest flexible modes to report.

    Returns
    -------
    freq_hz : (n_modes,) array
        Natural frequencies [Hz].
    azimuth : (n_modes,) array
        Azimuths in ``[-π/2, π/2)`` [rad].

    References
    ----------
    Thesis section 3.3.3 and Fig. 3.15 (the first mode pair of prototype III).
    """
    mdl = _model(model)
    nm = check_int("n_modes", n_modes, lo=1)
    fe = assemble(machine_frame(mdl, pose=pose).frame)
    modal = modal_analysis(fe, nm)
    v = np.asarray(fe.point_matrix("tcp", dofs=3) @ modal.shapes[:, :nm])
    az = (np.arctan2(v[1], v[0]) + 0.5 * math.pi) % math.pi - 0.5 * math.pi
    return readonly(np.array(modal.freq_hz[:nm])), readonly(az)


@dataclass(frozen=True, eq=False)
class RollStudy:
    """The roll angle swept at one tool pose, on every inverse-kinematics branch.

    Attributes
    ----------
    pose : (6,) array
        The tool pose [m, rad] (its ``c`` is not used).
    rolls : (n_roll,) array
        Roll angles swept [rad].
    branches : tuple of tuple of int
        Working-mode combinations, the model's own first.
    feasible : (n_branch, n_roll) bool array
        Whether the configuration exists within the joint limits.
    k_min : (n_branch, 3, n_roll) array
        Minimum dynamic stiffness in x, y, z [N/m] (NaN where infeasible).
    peak_hz : (n_branch, 3, n_roll) array
        Frequency of each direction's compliance peak [Hz] (NaN where infeasible).
    modes_hz : (n_branch, n_report, n_roll) array
        Lowest natural frequencies [Hz] (NaN where infeasible).
    objective : (n_branch, n_roll) array
        Smallest ``k_min`` over the chosen directions [N/m] (NaN where infeasible).
    intervals : tuple of tuple of (float, float)
        Feasible roll intervals per branch [rad] (bisected boundaries).
    best : PoseStiffness or None
        The stiffest configuration, its roll refined by Brent's method between the grid
        neighbours of the best grid point; ``None`` if no branch is feasible.
    directions : tuple of str
        Directions of the objective.

    References
    ----------
    Thesis section 3.3.3, Figs 3.19–3.20.
    """

    pose: Array
    rolls: Array
    branches: tuple[tuple[int, ...], ...]
    feasible: NDArray[np.bool_]
    k_min: Array
    peak_hz: Array
    modes_hz: Array
    objective: Array
    intervals: tuple[tuple[tuple[float, float], ...], ...]
    best: PoseStiffness | None
    directions: tuple[str, ...]

    def variation(self, branch: int = 0) -> dict[str, float]:
        """Relative spread ``max/min - 1`` over the feasible rolls of one branch.

        Keys: ``k_x, k_y, k_z`` (minimum dynamic stiffness), ``f1, f2, ...`` (natural
        frequencies), ``objective``.
        """
        if not 0 <= branch < len(self.branches):
            raise InputError(
                f"branch must be in 0..{len(self.branches) - 1}, got {describe(branch)}"
            )
        ok = self.feasible[branch]
        if not ok.any():
            return {}

        def spread(v: Array) -> float:
            return float(np.max(v[ok]) / np.min(v[ok]) - 1.0)

        out = {f"k_{d}": spread(self.k_min[branch, i]) for i, d in enumerate(_DIRS)}
        out.update(
            {f"f{r + 1}": spread(self.modes_hz[branch, r]) for r in range(self.modes_hz.shape[1])}
        )
        out["objective"] = spread(self.objective[branch])
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (rolls in degrees)."""

        def clean(a: Array) -> list[Any]:
            return list(np.where(np.isfinite(a), a, np.nan).tolist())

        return {
            "pose": pose_to_dict(self.pose),
            "rolls_deg": np.rad2deg(self.rolls).tolist(),
            "directions": list(self.directions),
            "branches": [
                {
                    "branch": list(b),
                    "feasible_intervals_deg": [
                        [math.degrees(lo), math.degrees(hi)] for lo, hi in self.intervals[k]
                    ],
                    "feasible": self.feasible[k].tolist(),
                    "min_dynamic_stiffness_N_per_m": {
                        d: clean(self.k_min[k, i]) for i, d in enumerate(_DIRS)
                    },
                    "objective_N_per_m": clean(self.objective[k]),
                    "natural_freq_hz": clean(self.modes_hz[k]),
                    "variation": self.variation(k),
                }
                for k, b in enumerate(self.branches)
            ],
            "best": None if self.best is None else self.best.to_dict(),
        }

    def plot(self, ax: Any = None) -> Any:
        """Objective and directional stiffness against the roll (Fig. 3.20 style); see
        :func:`flexpkm.plotting.machine.plot_roll_study`."""
        from flexpkm.plotting.machine import plot_roll_study

        return plot_roll_study(self, ax)


def _evaluate(
    mdl: PKMModel,
    pose: Array,
    branch: tuple[int, ...],
    band: tuple[float, float],
    n_modes: int,
    directions: Sequence[str],
) -> PoseStiffness | None:
    try:
        return pose_stiffness(
            mdl, pose, branch=branch, band=band, n_modes=n_modes, directions=directions
        )
    except (ConfigurationError, ConvergenceError):
        return None


def roll_study(
    model: PKMModel,
    pose: ArrayLike,
    *,
    rolls: ArrayLike | None = None,
    n_rolls: int = 61,
    branches: str | Sequence[Sequence[int]] = "all",
    band: tuple[float, float] = DEFAULT_BAND,
    n_modes: int = 30,
    directions: Sequence[str] = _DIRS,
    n_report: int = 6,
    refine: bool = True,
    xtol: float = 1e-5,
) -> RollStudy:
    """Sweep the roll about the tool axis at one tool pose, every IK branch, and find the stiffest.

    Parameters
    ----------
    model : PKMModel
        A model whose ``[kinematics]`` lists ``c`` as redundant (or any 6-dof model).
    pose : (6,) array_like
        Tool pose ``(x, y, z [m], a, b, c [rad])``; ``c`` is replaced by each roll.
    rolls : (n_roll,) array_like, optional
        Roll angles [rad]; default ``n_rolls`` points over the union of the feasible
        intervals of all branches.
    n_rolls : int
        Points of the default roll grid.
    branches : "all", "model" or sequence of sequences of int
        Working-mode combinations to include.
    band : (float, float)
        Frequency band of the minimum dynamic stiffness [rad/s].
    n_modes : int
        Modes in the superposition.
    directions : sequence of str
        Directions of the objective.
    n_report : int
        Natural frequencies kept per configuration.
    refine : bool
        Refine the best roll by a bounded Brent search (``xtol`` [rad]) between the grid
        neighbours of the best grid point (inside its feasible interval).
    xtol : float
        Roll tolerance of the refinement [rad].

    Returns
    -------
    RollStudy

    Raises
    ------
    InputError
        Bad arguments.

    References
    ----------
    Thesis section 3.3.3 (Figs 3.19–3.20); Brent (1973) ch. 5.
    """
    from scipy.optimize import minimize_scalar

    mdl = _model(model)
    _directions(directions)
    p = np.array(check_array("pose", pose, shape=(6,)))
    nrep = check_int("n_report", n_report, lo=1)
    machine = machine_from_model(mdl)
    if isinstance(branches, str):
        if branches not in ("all", "model"):
            raise InputError(f"branches must be 'all', 'model' or a list, got {branches!r}")
        combos = all_branches(machine) if branches == "all" else (tuple(machine.branch),)
    else:
        combos = tuple(with_branch(machine, b).branch for b in branches)
        if not combos:
            raise InputError("branches must list at least one working-mode combination")
    intervals = tuple(feasible_roll_intervals(with_branch(machine, b), p) for b in combos)
    if rolls is None:
        n = check_int("n_rolls", n_rolls, lo=2)
        ends = [v for iv in intervals for lohi in iv for v in lohi]
        if not ends:
            raise ConfigurationError("no inverse-kinematics branch reaches this tool position/axis")
        c = np.linspace(min(ends), max(ends), n)
    else:
        c = np.array(check_array("rolls", rolls, ndim=1))
        if c.size == 0:
            raise InputError("rolls must contain at least one angle")
    nb = len(combos)
    feas = np.zeros((nb, c.size), dtype=bool)
    k = np.full((nb, 3, c.size), np.nan)
    fpk = np.full((nb, 3, c.size), np.nan)
    modes = np.full((nb, nrep, c.size), np.nan)
    obj = np.full((nb, c.size), np.nan)
    results: dict[tuple[int, int], PoseStiffness] = {}
    for ib, b in enumerate(combos):
        for ir, roll in enumerate(c):
            q = p.copy()
            q[5] = roll
            r = _evaluate(mdl, q, b, band, n_modes, directions)
            if r is None:
                continue
            results[(ib, ir)] = r
            feas[ib, ir] = True
            k[ib, :, ir] = r.k_min
            fpk[ib, :, ir] = r.peak_hz
            m = min(nrep, r.modes_hz.size)
            modes[ib, :m, ir] = r.modes_hz[:m]
            obj[ib, ir] = r.objective
    best: PoseStiffness | None = None
    if results:
        ib, ir = max(results, key=lambda key: results[key].objective)
        best = results[(ib, ir)]
        if refine and c.size > 1:
            lo = float(c[max(ir - 1, 0)])
            hi = float(c[min(ir + 1, c.size - 1)])
            for a, bnd in intervals[ib]:  # stay inside the feasible interval of the best
                if a - 1e-12 <= c[ir] <= bnd + 1e-12:
                    lo, hi = max(lo, a), min(hi, bnd)
            cache: dict[float, PoseStiffness | None] = {}

            def neg(x: float) -> float:
                q = p.copy()
                q[5] = x
                cache[x] = _evaluate(mdl, q, combos[ib], band, n_modes, directions)
                rr = cache[x]
                return -rr.objective if rr is not None else 0.0

            if hi > lo:
                opt = minimize_scalar(
                    neg, bounds=(lo, hi), method="bounded", options={"xatol": xtol}
                )
                cand = cache.get(float(opt.x))
                if cand is not None and cand.objective > best.objective:
                    best = cand
    return RollStudy(
        pose=readonly(p),
        rolls=readonly(c),
        branches=combos,
        feasible=readonly(feas),
        k_min=readonly(k),
        peak_hz=readonly(fpk),
        modes_hz=readonly(modes),
        objective=readonly(obj),
        intervals=intervals,
        best=best,
        directions=tuple(directions),
    )


def max_min_path(table: ArrayLike, roll_grid: ArrayLike, max_step: float) -> NDArray[np.int64]:
    """Roll-grid indices along a path that maximise the smallest objective (ties: the sum).

    Dynamic programming in two passes over ``table[k, j]`` (objective of path point ``k``
    at roll ``roll_grid[j]``; ``-inf`` or NaN where infeasible), with the roll change
    between consecutive points at most ``max_step``:

    1. the bottleneck recursion ``V_k(j) = min(table[k, j], max_i V_{k-1}(i))`` over the
       admissible predecessors ``i`` gives the largest attainable smallest objective ``V*``;
    2. over the cells with ``table >= V*`` the recursion ``S_k(j) = table[k, j] + max_i
       S_{k-1}(i)`` picks, among the optimal paths, the one with the largest sum.

    The result is exact on the grid (a brute-force search over all sequences gives the same
    bottleneck and sum).

    Parameters
    ----------
    table : (n_points, n_roll) array_like
        Objective per path point and roll [any unit; larger is better].
    roll_grid : (n_roll,) array_like
        Roll angles [rad], ascending.
    max_step : float
        Largest roll change between consecutive points [rad] (>= 0).

    Returns
    -------
    (n_points,) int array
        Chosen roll index per path point.

    Raises
    ------
    ConfigurationError
        No admissible sequence (a point infeasible at every roll, or the roll-rate bound
        cannot be met).

    References
    ----------
    Bellman (1957) (dynamic programming); thesis section 6.2 (on-line optimisation of the
    redundant configuration along the tool path).
    """
    T = np.array(table, dtype=float)
    g = np.array(check_array("roll_grid", roll_grid, ndim=1))
    if T.ndim != 2 or T.shape[1] != g.size or T.shape[0] < 1:
        raise InputError(
            f"table must have shape (n_points, {g.size}) for {g.size} rolls, got {T.shape}"
        )
    if g.size > 1 and np.any(np.diff(g) <= 0):
        raise InputError("roll_grid must be strictly ascending")
    step = check_nonnegative("max_step", max_step)
    T[~np.isfinite(T)] = -np.inf
    adm = np.abs(g[:, None] - g[None, :]) <= step * (1 + 1e-12) + 1e-15  # adm[i, j]: i -> j
    n = T.shape[0]

    def forward(
        values: Array, combine: Callable[[Array, Array], Array]
    ) -> tuple[Array, NDArray[np.int64]]:
        V = values[0].copy()
        back = np.zeros((n, g.size), dtype=np.int64)
        for k in range(1, n):
            cand = np.where(adm, V[:, None], -np.inf)  # (i, j)
            back[k] = np.argmax(cand, axis=0)
            V = combine(values[k], cand[back[k], np.arange(g.size)])
        return V, back

    V, _ = forward(T, np.minimum)
    vstar = float(np.max(V))
    if not np.isfinite(vstar):
        raise ConfigurationError(
            "no roll sequence satisfies the joint limits and the roll-rate bound along the path"
        )
    S_in = np.where(vstar <= T, T, -np.inf)
    S, back = forward(S_in, lambda a, b: a + b)
    path = np.empty(n, dtype=np.int64)
    path[-1] = int(np.argmax(S))
    for k in range(n - 1, 0, -1):
        path[k - 1] = back[k, path[k]]
    return path


def roll_feasibility(model: PKMModel, poses: ArrayLike, roll_grid: ArrayLike) -> NDArray[np.bool_]:
    """Whether the model's own branch reaches each pose at each roll (joint limits included).

    Parameters
    ----------
    model : PKMModel
    poses : (n_points, 6) array_like
        Tool poses [m, rad] (their ``c`` is replaced).
    roll_grid : (n_roll,) array_like
        Rolls [rad].

    Returns
    -------
    (n_points, n_roll) bool array

    References
    ----------
    Thesis section 3.3.3.
    """
    P = np.array(check_array("poses", poses, ndim=2))
    if P.shape[1] != 6:
        raise InputError(f"poses must have shape (n_points, 6), got {P.shape}")
    g = np.array(check_array("roll_grid", roll_grid, ndim=1))
    machine = machine_from_model(_model(model))
    out = np.zeros((P.shape[0], g.size), dtype=bool)
    for k, x in enumerate(P):
        for j, c in enumerate(g):
            q = x.copy()
            q[5] = c
            try:
                inverse_kinematics(machine, q)
                out[k, j] = True
            except (ConfigurationError, ConvergenceError):
                pass
    return readonly(out)


@dataclass(frozen=True, eq=False)
class RollPath:
    """The stiffest roll per point of a tool path.

    Attributes
    ----------
    poses : (n_points, 6) array
        Tool poses with the chosen roll [m, rad].
    rolls : (n_points,) array
        Chosen roll per point [rad].
    objective : (n_points,) array
        Objective at the chosen roll [N/m], from the evaluator used.
    roll_grid : (n_roll,) array
        Rolls considered [rad].
    table : (n_points, n_roll) array
        Objective per point and roll [N/m] (``-inf`` infeasible).
    max_roll_step : float
        Largest roll change between consecutive points [rad].
    source : str
        ``"fe"`` or the surrogate's name.
    fe_objective : (n_points,) array or None
        FE objective at the chosen rolls (a surrogate's choice checked by the FE model).

    References
    ----------
    Thesis section 6.2.
    """

    poses: Array
    rolls: Array
    objective: Array
    roll_grid: Array
    table: Array
    max_roll_step: float
    source: str
    fe_objective: Array | None = None

    @property
    def bottleneck(self) -> float:
        """Smallest objective along the path [N/m]."""
        return float(np.min(self.objective))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (rolls in degrees)."""
        return {
            "source": self.source,
            "rolls_deg": np.rad2deg(self.rolls).tolist(),
            "objective_N_per_m": self.objective.tolist(),
            "bottleneck_N_per_m": self.bottleneck,
            "max_roll_step_deg": math.degrees(self.max_roll_step),
            "roll_grid_deg": np.rad2deg(self.roll_grid).tolist(),
            "fe_objective_N_per_m": None
            if self.fe_objective is None
            else self.fe_objective.tolist(),
            "fe_bottleneck_N_per_m": None
            if self.fe_objective is None
            else float(np.min(self.fe_objective)),
        }

    def plot(self, ax: Any = None) -> Any:
        """Objective over path point × roll and the chosen rolls; see
        :func:`flexpkm.plotting.machine.plot_roll_path`."""
        from flexpkm.plotting.machine import plot_roll_path

        return plot_roll_path(self, ax)


def roll_path(
    model: PKMModel,
    poses: ArrayLike,
    *,
    roll_grid: ArrayLike,
    max_roll_step: float,
    surrogate: Any = None,
    band: tuple[float, float] = DEFAULT_BAND,
    n_modes: int = 30,
    directions: Sequence[str] = _DIRS,
    check_with_fe: bool = True,
) -> RollPath:
    """Optimise the roll along a tool path (joint limits, bounded roll rate).

    Parameters
    ----------
    model : PKMModel
    poses : (n_points, 6) array_like
        Tool poses ``(x, y, z [m], a, b, c [rad])`` in path order; ``c`` is chosen here.
    roll_grid : (n_roll,) array_like
        Candidate rolls [rad], ascending.
    max_roll_step : float
        Largest roll change between consecutive path points [rad].
    surrogate : object, optional
        An emulator with ``predict(X) -> (objective, dominant_hz)`` for ``X`` of shape
        ``(n, 6)`` (:class:`~flexpkm.analysis.emulator.StiffnessEmulator`); cells outside its
        training box (its ``contains(X)``, when it has one) are evaluated by the FE model.
        Default: every cell evaluated by the FE model.
    band, n_modes, directions
        As :func:`pose_stiffness` (FE evaluations).
    check_with_fe : bool
        With a surrogate, evaluate the chosen rolls with the FE model too.

    Returns
    -------
    RollPath

    Raises
    ------
    ConfigurationError
        No admissible roll sequence.

    References
    ----------
    Thesis sections 3.3.3 and 6.2.
    """
    mdl = _model(model)
    _directions(directions)
    P = np.array(check_array("poses", poses, ndim=2))
    if P.shape[1] != 6 or P.shape[0] < 1:
        raise InputError(f"poses must have shape (n_points, 6), got {P.shape}")
    g = np.array(check_array("roll_grid", roll_grid, ndim=1))
    ok = roll_feasibility(mdl, P, g)
    own = tuple(machine_from_model(mdl).branch)
    T = np.full(ok.shape, -np.inf)
    cells = np.argwhere(ok)
    X = np.repeat(P[cells[:, 0]], 1, axis=0)
    X[:, 5] = g[cells[:, 1]]
    if surrogate is None:
        source = "fe"
        for (k, j), x in zip(cells, X, strict=True):
            r = _evaluate(mdl, x, own, band, n_modes, directions)
            if r is not None:
                T[k, j] = r.objective
    else:
        source = str(getattr(surrogate, "name", type(surrogate).__name__))
        inside = (
            np.asarray(surrogate.contains(X), dtype=bool)
            if hasattr(surrogate, "contains") and len(X)
            else np.ones(len(X), dtype=bool)
        )
        if inside.any():
            pred, _ = surrogate.predict(X[inside])
            T[cells[inside, 0], cells[inside, 1]] = np.asarray(pred, dtype=float)
        for (k, j), x in zip(cells[~inside], X[~inside], strict=True):  # outside its box: FE
            r = _evaluate(mdl, x, own, band, n_modes, directions)
            if r is not None:
                T[k, j] = r.objective
        if not inside.all():
            source += f" + fe ({int((~inside).sum())} cells outside its box)"
    idx = max_min_path(T, g, max_roll_step)
    rolls = g[idx]
    chosen = P.copy()
    chosen[:, 5] = rolls
    fe_obj = None
    if surrogate is not None and check_with_fe:
        vals = []
        for x in chosen:
            r = _evaluate(mdl, x, own, band, n_modes, directions)
            vals.append(np.nan if r is None else r.objective)
        fe_obj = readonly(np.array(vals))
    return RollPath(
        poses=readonly(chosen),
        rolls=readonly(rolls.copy()),
        objective=readonly(T[np.arange(P.shape[0]), idx].copy()),
        roll_grid=readonly(g),
        table=readonly(T),
        max_roll_step=float(max_roll_step),
        source=source,
        fe_objective=fe_obj,
    )
