"""Milling stability of a PKM per configuration, over the workspace and along a tool path.

* :func:`configuration_stability` — one configuration: FE model, modes, the tool-tip model
  in the plane of the cut, the lobes and their minimum (the deepest cut that is stable at
  every spindle speed analysed).  A pure function of the model and the configuration
  returning a small result with ``to_dict()``: the per-configuration analysis a sweep runs
  at each point.
* :func:`stability_map` — that minimum over an x-y grid of tool positions.
* :func:`stability_roll_study` — at one tool position and axis, the minimum over the
  feasible range of the redundant roll about the tool axis (thesis section 3.3.3).
* :func:`stability_roll_path` — along a tool path, the roll per point that maximises the
  smallest minimum depth along the path (the deepest constant depth the whole path can be
  cut at), with joint limits and a bounded roll change, by the bottleneck dynamic
  programming of :func:`flexpkm.analysis.redundancy.max_min_path`.

The cutting frame follows the tool: its z axis is the platform's z axis (the tool axis,
thesis ch. 2.2.1), its x axis the feed direction (at ``feed_angle`` from the base x axis,
projected normal to the tool axis).  The zero-order method uses the modal model with the
residual compliance of the truncated modes, the semi-discretisation the modal model alone
(:func:`~flexpkm.analysis.chatter.tool_tip_system_from_fe`).

References
----------
Thesis section 3.1 (tool-tip receptance), section 3.3 (configuration dependence), section
3.3.3 (redundant roll), section 6.2 (optimising the redundant configuration along the tool
path); Altintas and Budak (1995); Insperger and Stépán (2004).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_choice, check_int, check_real, readonly
from flexpkm.analysis.chatter._lobes import METHODS, stability_lobes
from flexpkm.analysis.chatter._machine import tool_tip_system_from_fe
from flexpkm.analysis.chatter._process import MillingProcess
from flexpkm.analysis.chatter._result import (
    ConfigurationStability,
    StabilityMap,
    StabilityRollPath,
    StabilityRollStudy,
)
from flexpkm.analysis.chatter.sdm import DEFAULT_STEPS_PER_CYCLE
from flexpkm.analysis.chatter.zoa import check_rpm, zoa_absolute_limit
from flexpkm.analysis.modal import modal_analysis
from flexpkm.analysis.redundancy import max_min_path, roll_feasibility
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.fem import assemble
from flexpkm.fem.pkm import machine_frame
from flexpkm.kinematics import (
    ResolvedConfiguration,
    feasible_roll_intervals,
    machine_from_model,
    resolve_configuration,
    rotation,
)
from flexpkm.models.pkm import PKMModel

__all__ = [
    "DEFAULT_N_MODES",
    "configuration_stability",
    "cutting_axes",
    "stability_map",
    "stability_roll_path",
    "stability_roll_study",
]

#: FE modes of the tool-tip model by default: prototype III's modes up to the support
#: modes near 600 Hz; the truncated ones change the zero-order minimum by < 1 % and enter it
#: as a residual compliance (tests/analysis/test_chatter_machine.py).
DEFAULT_N_MODES = 12

#: Failures of one configuration that a workspace study records instead of raising.
_INFEASIBLE = (ConfigurationError, ConvergenceError)


def _model(model: Any) -> PKMModel:
    if not isinstance(model, PKMModel):
        raise InputError(f"model must be a PKMModel, got {type(model).__name__}")
    return model


def _process(process: Any) -> MillingProcess:
    if not isinstance(process, MillingProcess):
        raise InputError(f"process must be a MillingProcess, got {type(process).__name__}")
    return process


def cutting_axes(pose: ArrayLike, feed_angle: float = 0.0) -> NDArray[np.float64]:
    """The cutting frame of a tool pose: columns feed x, normal y, tool axis z, (3, 3).

    The tool axis is the platform z axis ``Rx(a) Ry(b) e_z`` (the roll ``c`` turns the
    platform about it and leaves it); the feed is the base-frame direction at
    ``feed_angle`` [rad] from the x axis in the x-y plane, projected normal to the tool
    axis; ``y = z x x``.

    Parameters
    ----------
    pose : (6,) array_like
        ``(x, y, z [m], a, b, c [rad])``.
    feed_angle : float
        Feed direction in the base x-y plane [rad].

    Returns
    -------
    ndarray, shape (3, 3)
        A rotation matrix (base coordinates of the three axes in its columns).

    References
    ----------
    Thesis ch. 2.2.1 (the tool frame, the tool axis along the platform z axis).
    """
    p = np.asarray(check_array("pose", pose, shape=(6,)))
    psi = check_real("feed_angle", feed_angle)
    z = np.asarray(rotation(float(p[3]), float(p[4]), 0.0))[:, 2]
    f = np.array([math.cos(psi), math.sin(psi), 0.0])
    x = f - float(f @ z) * z
    norm = float(np.linalg.norm(x))
    if norm < 1e-6:
        raise InputError("the feed direction is along the tool axis (a tilt of 90 degrees)")
    x /= norm
    return np.column_stack([x, np.cross(z, x), z])


def _resolve(
    mdl: PKMModel,
    configuration: str | ResolvedConfiguration | None,
    joints: ArrayLike | None,
    pose: ArrayLike | None,
    branch: Sequence[int] | None,
) -> ResolvedConfiguration:
    if isinstance(configuration, ResolvedConfiguration):
        if joints is not None or pose is not None or branch is not None:
            raise InputError("a resolved configuration takes no joints, pose or branch")
        return configuration
    if configuration is None and joints is None and pose is None:
        names = [c.name for c in mdl.configurations]
        if not names:
            raise InputError(f"model {mdl.name!r} has no named configuration; give joints or pose")
        configuration = names[0]
    if configuration is not None and not isinstance(configuration, str):
        raise InputError(
            f"configuration must be a name or a ResolvedConfiguration, got {configuration!r}"
        )
    return resolve_configuration(mdl, configuration, joints=joints, pose=pose, branch=branch)


def configuration_stability(
    model: PKMModel,
    configuration: str | ResolvedConfiguration | None = None,
    *,
    process: MillingProcess,
    rpm: ArrayLike,
    joints: ArrayLike | None = None,
    pose: ArrayLike | None = None,
    branch: Sequence[int] | None = None,
    method: str = "zoa",
    n_modes: int = DEFAULT_N_MODES,
    feed_angle: float = 0.0,
    point: str = "tcp",
    steps_per_cycle: float = DEFAULT_STEPS_PER_CYCLE,
) -> ConfigurationStability:
    """Stability lobes of a PKM in one configuration and their minimum.

    Parameters
    ----------
    model : PKMModel
        A PKM model with ``[kinematics]`` and ``[structure]``.
    configuration : str or ResolvedConfiguration, optional
        Named configuration or an already solved one; with none of ``configuration``,
        ``joints``, ``pose``: the model's first.
    process : MillingProcess
        The cut.
    rpm : array_like, shape (n_speed,)
        Spindle speeds [rev/min], strictly increasing; the minimum is over these (one speed
        gives the critical depth at that speed).
    joints : (2 n_chains,) array_like, optional
        Actuated joints ``(theta_1 [rad], q_1 [m], ...)`` instead of ``configuration``.
    pose : (6,) array_like, optional
        Tool pose ``(x, y, z [m], a, b, c [rad])`` instead of ``configuration``.
    branch : sequence of int, optional
        Working mode per chain for a ``pose`` (default the model's).
    method : {"zoa", "sdm"}
        Zero-order approximation (with the residual compliance of the truncated modes) or
        semi-discretisation (the modal model of ``n_modes`` modes).
    n_modes : int
        FE modes of the tool-tip model (a repeated pair at the cut is completed).
    feed_angle : float
        Feed direction in the base x-y plane [rad] (:func:`cutting_axes`).
    point : str
        Tool-tip output point of the frame.
    steps_per_cycle : float
        Density of the semi-discretisation (``"sdm"`` only).

    Returns
    -------
    ConfigurationStability

    Raises
    ------
    ConfigurationError
        Unreachable pose, joint out of range, singular configuration.

    References
    ----------
    Thesis sections 3.1 and 3.3 (configuration-dependent tool-tip receptance); Altintas
    and Budak (1995); Insperger and Stépán (2004).
    """
    mdl = _model(model)
    proc = _process(process)
    n = check_rpm(rpm)
    meth = check_choice("method", method, METHODS)
    nm = check_int("n_modes", n_modes, lo=1, hi=2000)
    cfg = _resolve(mdl, configuration, joints, pose, branch)
    modal = modal_analysis(assemble(machine_frame(mdl, cfg).frame), nm)
    axes = cutting_axes(cfg.state.pose, feed_angle)
    residual = meth == "zoa"
    system = tool_tip_system_from_fe(modal, point=point, residual=residual, axes=axes)
    kwargs: dict[str, Any] = {} if meth == "zoa" else {"steps_per_cycle": steps_per_cycle}
    lobes = stability_lobes(system, proc, n, method=meth, **kwargs)
    limit = zoa_absolute_limit(system, proc)
    return ConfigurationStability(
        configuration=cfg,
        method=meth,
        min_critical_depth=lobes.min_critical_depth,  # located between the speeds
        rpm_of_min=lobes.rpm_of_min,
        kind_of_min=lobes.kind_of_min,
        zoa_absolute_limit=limit.depth,
        modes_hz=readonly(np.array(modal.freq_hz)),
        residual=residual,
        feed_angle=float(feed_angle),
        lobes=lobes,
    )


def _try(mdl: PKMModel, pose: NDArray[np.float64], **kw: Any) -> ConfigurationStability | str:
    """One configuration's result, or the reason it is infeasible."""
    try:
        return configuration_stability(mdl, pose=pose, **kw)
    except _INFEASIBLE as exc:
        return str(exc) or type(exc).__name__


def stability_map(
    model: PKMModel,
    x: ArrayLike,
    y: ArrayLike,
    *,
    process: MillingProcess,
    rpm: ArrayLike,
    z: float | None = None,
    orientation: ArrayLike | None = None,
    method: str = "zoa",
    n_modes: int = DEFAULT_N_MODES,
    feed_angle: float = 0.0,
    point: str = "tcp",
) -> StabilityMap:
    """Minimum critical depth over an x-y grid of tool positions at one height.

    Each grid point is the model's home pose with ``x``, ``y`` (and ``z``, and the
    orientation ``(a, b, c)``) replaced; a point the machine cannot reach within its joint
    limits is recorded with the reason, not raised.  Every point equals
    :func:`configuration_stability` at that pose.

    Parameters
    ----------
    model : PKMModel
    x, y : array_like, shape (n_x,), (n_y,)
        Tool positions [m].
    process : MillingProcess
    rpm : array_like, shape (n_speed,)
        Spindle speeds [rev/min].
    z : float, optional
        Height [m] (default the home pose's).
    orientation : (3,) array_like, optional
        ``(a, b, c)`` [rad] (default the home pose's).
    method, n_modes, feed_angle, point
        As :func:`configuration_stability`.

    Returns
    -------
    StabilityMap

    References
    ----------
    Thesis section 3.3 (configuration dependence of the tool-tip dynamics over the
    workspace).
    """
    mdl = _model(model)
    kin = mdl.kinematics
    if kin is None:
        raise InputError(f"model {mdl.name!r} has no [kinematics] table")
    xs = np.asarray(check_array("x", x, ndim=1))
    ys = np.asarray(check_array("y", y, ndim=1))
    if xs.size == 0 or ys.size == 0:
        raise InputError("x and y must each hold at least one position")
    home = np.array(kin.home_pose, dtype=float)
    if z is not None:
        home[2] = check_real("z", z)
    if orientation is not None:
        home[3:] = np.asarray(check_array("orientation", orientation, shape=(3,)))
    proc = _process(process)
    kw = {
        "process": proc,
        "rpm": check_rpm(rpm),
        "method": method,
        "n_modes": n_modes,
        "feed_angle": feed_angle,
        "point": point,
    }
    depth = np.full((ys.size, xs.size), np.nan)
    at = np.full((ys.size, xs.size), np.nan)
    kinds = [["none"] * xs.size for _ in ys]
    reasons = [[""] * xs.size for _ in ys]
    for iy, yy in enumerate(ys):
        for ix, xx in enumerate(xs):
            p = home.copy()
            p[0], p[1] = xx, yy
            r = _try(mdl, p, **kw)
            if isinstance(r, str):
                reasons[iy][ix] = r
                continue
            depth[iy, ix] = r.min_critical_depth
            at[iy, ix] = r.rpm_of_min
            kinds[iy][ix] = r.kind_of_min
    return StabilityMap(
        x=xs,
        y=ys,
        z=float(home[2]),
        orientation=readonly(home[3:].copy()),
        min_critical_depth=depth,
        rpm_of_min=at,
        kind=tuple(tuple(k) for k in kinds),
        reason=tuple(tuple(r) for r in reasons),
        method=str(method),
        process=proc,
    )


def stability_roll_study(
    model: PKMModel,
    pose: ArrayLike,
    *,
    process: MillingProcess,
    rpm: ArrayLike,
    rolls: ArrayLike | None = None,
    n_rolls: int = 13,
    method: str = "zoa",
    n_modes: int = DEFAULT_N_MODES,
    feed_angle: float = 0.0,
    point: str = "tcp",
) -> StabilityRollStudy:
    """The roll about the tool axis swept at one tool pose: which roll cuts deepest.

    Parameters
    ----------
    model : PKMModel
        A 6-dof model whose roll ``c`` is redundant for 5-axis machining.
    pose : (6,) array_like
        Tool pose ``(x, y, z [m], a, b, c [rad])``; ``c`` is replaced by each roll.
    process : MillingProcess
    rpm : array_like, shape (n_speed,)
        Spindle speeds [rev/min].
    rolls : (n_roll,) array_like, optional
        Rolls [rad]; default ``n_rolls`` points over the feasible intervals of the model's
        own inverse-kinematics branch
        (:func:`~flexpkm.kinematics.feasible_roll_intervals`).
    n_rolls : int
        Points of the default grid.
    method, n_modes, feed_angle, point
        As :func:`configuration_stability` (the feed stays fixed in the base frame while
        the platform rolls).

    Returns
    -------
    StabilityRollStudy

    Raises
    ------
    ConfigurationError
        If no roll reaches the tool position and axis.

    References
    ----------
    Thesis section 3.3.3 (the redundant roll changes the tool-tip dynamics).
    """
    mdl = _model(model)
    p = np.array(check_array("pose", pose, shape=(6,)))
    intervals = feasible_roll_intervals(machine_from_model(mdl), p)
    if rolls is None:
        nr = check_int("n_rolls", n_rolls, lo=2, hi=10_000)
        if not intervals:
            raise ConfigurationError("no roll reaches this tool position and axis")
        c = np.linspace(intervals[0][0], intervals[-1][1], nr)
    else:
        c = np.asarray(check_array("rolls", rolls, ndim=1))
        if c.size == 0:
            raise InputError("rolls must contain at least one angle")
    kw = {
        "process": _process(process),
        "rpm": check_rpm(rpm),
        "method": method,
        "n_modes": n_modes,
        "feed_angle": feed_angle,
        "point": point,
    }
    depth = np.full(c.size, np.nan)
    at = np.full(c.size, np.nan)
    kinds = ["none"] * c.size
    for k, roll in enumerate(c):
        q = p.copy()
        q[5] = roll
        r = _try(mdl, q, **kw)
        if isinstance(r, str):
            continue
        depth[k], at[k], kinds[k] = r.min_critical_depth, r.rpm_of_min, r.kind_of_min
    return StabilityRollStudy(
        pose=readonly(p),
        rolls=c,
        min_critical_depth=depth,
        rpm_of_min=at,
        kind=tuple(kinds),
        intervals=intervals,
        method=str(method),
    )


def stability_roll_path(
    model: PKMModel,
    poses: ArrayLike,
    *,
    process: MillingProcess,
    rpm: ArrayLike,
    roll_grid: ArrayLike,
    max_roll_step: float,
    feed_angles: ArrayLike | None = None,
    method: str = "zoa",
    n_modes: int = DEFAULT_N_MODES,
    point: str = "tcp",
) -> StabilityRollPath:
    """The roll per tool-path point that lets the whole path be cut deepest.

    At every path point and grid roll the model's own branch is checked for the joint
    limits (:func:`~flexpkm.analysis.redundancy.roll_feasibility`) and the minimum
    critical depth computed (:func:`configuration_stability`); the roll sequence that
    maximises the smallest of them along the path (ties: the largest sum), with the roll
    change between consecutive points at most ``max_roll_step``, is exact on the grid
    (:func:`~flexpkm.analysis.redundancy.max_min_path`).  The smallest depth along that
    sequence is the deepest constant depth of cut that stays stable along the path.

    Parameters
    ----------
    model : PKMModel
    poses : (n_points, 6) array_like
        Tool poses ``(x, y, z [m], a, b, c [rad])`` in path order; ``c`` is chosen here.
    process : MillingProcess
    rpm : array_like, shape (n_speed,)
        Spindle speeds [rev/min].
    roll_grid : (n_roll,) array_like
        Candidate rolls [rad], ascending.
    max_roll_step : float
        Largest roll change between consecutive points [rad].
    feed_angles : (n_points,) array_like, optional
        Feed direction at each point in the base x-y plane [rad] (default 0: along x).
    method, n_modes, point
        As :func:`configuration_stability`.

    Returns
    -------
    StabilityRollPath

    Raises
    ------
    ConfigurationError
        No roll sequence meets the joint limits and the roll-rate bound.

    References
    ----------
    Thesis sections 3.3.3 and 6.2; Bellman (1957) (the bottleneck recursion).
    """
    mdl = _model(model)
    P = np.array(check_array("poses", poses, ndim=2))
    if P.shape[1] != 6 or P.shape[0] < 1:
        raise InputError(f"poses must have shape (n_points, 6), got {P.shape}")
    g = np.asarray(check_array("roll_grid", roll_grid, ndim=1))
    if feed_angles is None:
        psi = np.zeros(P.shape[0])
    else:
        psi = np.asarray(check_array("feed_angles", feed_angles, shape=(P.shape[0],)))
    kw = {
        "process": _process(process),
        "rpm": check_rpm(rpm),
        "method": method,
        "n_modes": n_modes,
        "point": point,
    }
    ok = roll_feasibility(mdl, P, g)
    table = np.full(ok.shape, -np.inf)
    for k, j in np.argwhere(ok):
        q = P[k].copy()
        q[5] = g[j]
        r = _try(mdl, q, feed_angle=float(psi[k]), **kw)
        if not isinstance(r, str):
            table[k, j] = r.min_critical_depth
    # a depth without instability (inf) outranks every finite one; the bottleneck
    # recursion treats non-finite entries as infeasible, so give it the largest float
    finite_table = np.where(np.isposinf(table), np.finfo(float).max, table)
    idx = max_min_path(finite_table, g, max_roll_step)
    chosen = P.copy()
    chosen[:, 5] = g[idx]
    return StabilityRollPath(
        poses=readonly(chosen),
        rolls=readonly(g[idx].copy()),
        min_critical_depth=readonly(table[np.arange(P.shape[0]), idx].copy()),
        roll_grid=readonly(g.copy()),
        table=readonly(table),
        max_roll_step=float(max_roll_step),
        method=str(method),
    )
