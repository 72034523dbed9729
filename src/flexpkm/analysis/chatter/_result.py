"""Results of the stability analysis (frozen, read-only arrays, ``to_dict`` and ``plot``)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import readonly
from flexpkm.analysis.chatter._process import MillingProcess
from flexpkm.kinematics import pose_to_dict

if TYPE_CHECKING:
    from flexpkm.kinematics import ResolvedConfiguration

#: Kinds of the stability loss at the critical depth.
KINDS = ("hopf", "flip", "fold", "none")


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


@dataclass(frozen=True)
class StabilityLobes:
    """Critical axial depth of cut at each spindle speed: the stability lobe diagram.

    The process is stable for every axial depth below ``critical_depth`` at that speed
    (up to the depth scanned, see ``depth_max``); at ``critical_depth`` a Floquet
    multiplier leaves the unit circle.

    Attributes
    ----------
    rpm : ndarray, shape (n_speed,)
        Spindle speeds [rev/min], strictly increasing.
    critical_depth : ndarray, shape (n_speed,)
        Critical axial depth of cut [m]; ``inf`` where no instability was found up to
        ``depth_max`` (or, for the zero-order method, no lobe covers the speed).
    kind : tuple of str, length n_speed
        How stability is lost: ``"hopf"`` (a complex pair of multipliers, quasi-periodic
        chatter; the only kind the zero-order method knows), ``"flip"`` (multiplier -1,
        period doubling), ``"fold"`` (multiplier +1) or ``"none"``.
    chatter_frequency : ndarray, shape (n_speed,)
        Chatter frequency at the critical depth [rad/s] (zero-order method; NaN for the
        semi-discretisation, whose multiplier gives it only modulo the tooth frequency).
    multiplier : ndarray, shape (n_speed,), complex
        Critical Floquet multiplier (semi-discretisation; NaN for the zero-order method).
    method : str
        ``"zoa"`` or ``"sdm"``.
    process : MillingProcess
        The milling operation analysed.
    steps : ndarray of int, shape (n_speed,), or None
        Discretisation number of the semi-discretisation at each speed (steps per tooth
        pass in the cut); None for the zero-order method.
    depth_max : float or None
        Largest depth scanned by the semi-discretisation [m].
    refined_minimum : (depth [m], rpm [rev/min], kind) or None
        The lowest critical depth between the speeds, located by a bounded Brent search
        about every local minimum of ``critical_depth`` (each lobe bottom) with the same
        method (:func:`~flexpkm.analysis.chatter.refine_lobe_minimum`); None when not
        refined.  :attr:`min_critical_depth` is then the smaller of it and the grid's.

    References
    ----------
    Altintas and Budak (1995); Insperger and Stépán (2004).
    """

    rpm: NDArray[np.float64]
    critical_depth: NDArray[np.float64]
    kind: tuple[str, ...]
    chatter_frequency: NDArray[np.float64]
    multiplier: NDArray[np.complex128]
    method: str
    process: MillingProcess
    steps: NDArray[np.int64] | None = None
    depth_max: float | None = None
    refined_minimum: tuple[float, float, str] | None = None

    def __post_init__(self) -> None:
        if self.steps is not None:
            object.__setattr__(self, "steps", readonly(np.array(self.steps, dtype=np.int64)))
        for name in ("rpm", "critical_depth", "chatter_frequency"):
            object.__setattr__(self, name, readonly(np.array(getattr(self, name), dtype=float)))
        object.__setattr__(self, "multiplier", readonly(np.array(self.multiplier, dtype=complex)))
        object.__setattr__(self, "kind", tuple(str(k) for k in self.kind))

    @property
    def spindle_speed(self) -> NDArray[np.float64]:
        """Spindle speeds [rad/s]."""
        return readonly(self.rpm * (2.0 * math.pi / 60.0))

    def _minimum(self) -> tuple[float, float, str]:
        """(depth [m], rpm, kind) of the lowest point: the grid's, or the refined one."""
        i = int(np.argmin(self.critical_depth))
        grid = (float(self.critical_depth[i]), float(self.rpm[i]), self.kind[i])
        ref = self.refined_minimum
        return ref if ref is not None and ref[0] < grid[0] else grid

    @property
    def min_critical_depth(self) -> float:
        """Smallest critical depth over the speed range [m] (``inf`` if none): between the
        speeds when :attr:`refined_minimum` is set, else over the speeds analysed."""
        return self._minimum()[0] if self.critical_depth.size else math.inf

    @property
    def rpm_of_min(self) -> float:
        """Spindle speed of :attr:`min_critical_depth` [rev/min]."""
        return self._minimum()[1]

    @property
    def kind_of_min(self) -> str:
        """How stability is lost at :attr:`min_critical_depth` (see :attr:`kind`)."""
        return self._minimum()[2]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (what ``flexpkm lobes --json`` prints); ``inf`` depths as null."""
        angle = np.abs(np.angle(self.multiplier))
        return {
            "method": self.method,
            "rpm": self.rpm.tolist(),
            "critical_depth_m": [_finite_or_none(v) for v in self.critical_depth],
            "min_critical_depth_m": _finite_or_none(self.min_critical_depth),
            "min_depth_at_rpm": self.rpm_of_min if self.critical_depth.size else None,
            "min_refined_between_speeds": self.refined_minimum is not None,
            "kind": list(self.kind),
            "chatter_frequency_hz": [
                _finite_or_none(v) for v in self.chatter_frequency / (2 * math.pi)
            ],
            "multiplier_angle_rad": [_finite_or_none(v) for v in angle],
            "steps": None if self.steps is None else self.steps.tolist(),
            "depth_max_m": self.depth_max,
            "process": self.process.to_dict(),
        }

    def plot(
        self,
        ax: Any = None,
        *,
        label: str | None = None,
        color: str | None = None,
        shade: bool = True,
    ) -> Any:
        """Stability lobe diagram (depth in mm over rpm; flip and Hopf parts distinguished).

        Delegates to :func:`flexpkm.plotting.chatter.plot_lobes`; returns the axes.
        """
        from flexpkm.plotting.chatter import plot_lobes

        return plot_lobes(self, ax, label=label, color=color, shade=shade)


@dataclass(frozen=True)
class ZOALobeCurves:
    """The lobes of the zero-order solution, each parametrised by the chatter frequency.

    Lobe ``k`` of eigenvalue branch ``j`` is the curve ``(rpm[c], depth[c])`` over
    ``omega`` for ``c`` with ``lobe[c] = k``, ``branch[c] = j``; NaN where that branch
    gives no positive depth.

    Attributes
    ----------
    omega : ndarray, shape (n_freq,)
        Chatter frequencies [rad/s].
    rpm : ndarray, shape (n_curves, n_freq)
        Spindle speed of each point [rev/min].
    depth : ndarray, shape (n_curves, n_freq)
        Critical depth of each point [m].
    lobe : ndarray of int, shape (n_curves,)
        Lobe number ``k`` (integer number of vibration waves per tooth pass).
    branch : ndarray of int, shape (n_curves,)
        Eigenvalue branch (0 or 1).

    References
    ----------
    Altintas and Budak (1995) (critical depth and spindle speed of each lobe); Altintas
    (2012), section 3.3.
    """

    omega: NDArray[np.float64]
    rpm: NDArray[np.float64]
    depth: NDArray[np.float64]
    lobe: NDArray[np.int64]
    branch: NDArray[np.int64]

    def __post_init__(self) -> None:
        for name in ("omega", "rpm", "depth"):
            object.__setattr__(self, name, readonly(np.array(getattr(self, name), dtype=float)))
        for name in ("lobe", "branch"):
            object.__setattr__(self, name, readonly(np.array(getattr(self, name), dtype=np.int64)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (NaN as null)."""

        def clean(a: NDArray[np.float64]) -> list[list[float | None]]:
            return [[_finite_or_none(v) for v in row] for row in a]

        return {
            "freq_hz": (self.omega / (2 * math.pi)).tolist(),
            "rpm": clean(self.rpm),
            "depth_m": clean(self.depth),
            "lobe": self.lobe.tolist(),
            "branch": self.branch.tolist(),
        }

    def plot(
        self,
        ax: Any = None,
        *,
        rpm_range: tuple[float, float] | None = None,
        depth_max: float | None = None,
    ) -> Any:
        """Draw every lobe; delegates to :func:`flexpkm.plotting.chatter.plot_lobe_curves`."""
        from flexpkm.plotting.chatter import plot_lobe_curves

        return plot_lobe_curves(self, ax, rpm_range=rpm_range, depth_max=depth_max)


@dataclass(frozen=True)
class AbsoluteStabilityLimit:
    """Depth below which the zero-order solution is stable at every spindle speed.

    Attributes
    ----------
    depth : float
        Absolute (speed-independent) critical depth [m].
    chatter_frequency : float
        Chatter frequency at which it occurs [rad/s].

    References
    ----------
    Altintas and Budak (1995) (the critical depth with the most negative real part of
    the eigenvalue); Altintas (2012), section 3.3.
    """

    depth: float
    chatter_frequency: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {
            "depth_m": self.depth,
            "chatter_frequency_hz": self.chatter_frequency / (2 * math.pi),
        }


def _deg(rad: NDArray[np.float64]) -> list[float | None]:
    return [_finite_or_none(math.degrees(v)) for v in rad]


@dataclass(frozen=True, eq=False)
class ConfigurationStability:
    """Milling stability of a machine in one configuration (one point of a sweep).

    Attributes
    ----------
    configuration : ResolvedConfiguration
        The configuration: pose [m, rad] and joint values.
    method : str
        ``"zoa"`` or ``"sdm"``.
    min_critical_depth : float
        Smallest critical axial depth over the speed range [m] (``inf`` if stable),
        located between the speeds analysed (:func:`refine_lobe_minimum`).
    rpm_of_min : float
        Spindle speed of that minimum [rev/min].
    kind_of_min : str
        How stability is lost there (``"hopf"``, ``"flip"``, ``"fold"``, ``"none"``).
    zoa_absolute_limit : float
        Speed-independent critical depth of the zero-order solution on the same tool-tip
        model [m].
    modes_hz : ndarray, shape (n_modes,)
        Natural frequencies of the FE modes of the tool-tip model [Hz].
    residual : bool
        Whether the tool-tip model carried the residual compliance of the truncated modes
        (the zero-order method).
    feed_angle : float
        Feed direction in the base x-y plane [rad].
    lobes : StabilityLobes
        The whole lobe diagram (not part of :meth:`to_dict`).

    References
    ----------
    Thesis section 3.3 (configuration dependence); Altintas and Budak (1995); Insperger and
    Stépán (2004).
    """

    configuration: ResolvedConfiguration
    method: str
    min_critical_depth: float
    rpm_of_min: float
    kind_of_min: str
    zoa_absolute_limit: float
    modes_hz: NDArray[np.float64]
    residual: bool
    feed_angle: float
    lobes: StabilityLobes

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready scalars (an unbounded depth as null; the lobes left out)."""
        return {
            "configuration": self.configuration.to_dict(),
            "method": self.method,
            "min_critical_depth_m": _finite_or_none(self.min_critical_depth),
            "min_depth_at_rpm": self.rpm_of_min,
            "kind_of_min": self.kind_of_min,
            "zoa_absolute_limit_m": _finite_or_none(self.zoa_absolute_limit),
            "natural_freq_hz": self.modes_hz.tolist(),
            "residual_compliance": self.residual,
            "feed_angle_deg": math.degrees(self.feed_angle),
        }


@dataclass(frozen=True, eq=False)
class StabilityMap:
    """Minimum critical depth over an x-y grid of tool positions at one height.

    Attributes
    ----------
    x : ndarray, shape (n_x,)
        Tool positions [m].
    y : ndarray, shape (n_y,)
        Tool positions [m].
    z : float
        Height of the grid [m].
    orientation : ndarray, shape (3,)
        ``(a, b, c)`` of every pose [rad].
    min_critical_depth : ndarray, shape (n_y, n_x)
        [m]; NaN where the pose is infeasible, ``inf`` where no instability was found.
    rpm_of_min : ndarray, shape (n_y, n_x)
        Spindle speed of each minimum [rev/min] (NaN infeasible).
    kind : tuple of tuple of str, (n_y, n_x)
        Kind of the stability loss at each minimum.
    reason : tuple of tuple of str, (n_y, n_x)
        Why a pose is infeasible ("" where feasible).
    method : str
    process : MillingProcess

    References
    ----------
    Thesis section 3.3 (the tool-tip dynamics over the workspace).
    """

    x: NDArray[np.float64]
    y: NDArray[np.float64]
    z: float
    orientation: NDArray[np.float64]
    min_critical_depth: NDArray[np.float64]
    rpm_of_min: NDArray[np.float64]
    kind: tuple[tuple[str, ...], ...]
    reason: tuple[tuple[str, ...], ...]
    method: str
    process: MillingProcess

    def __post_init__(self) -> None:
        for name in ("x", "y", "orientation", "min_critical_depth", "rpm_of_min"):
            object.__setattr__(self, name, readonly(np.array(getattr(self, name), dtype=float)))

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """Whether each grid pose is reachable within the joint limits, (n_y, n_x)."""
        return readonly(~np.isnan(self.min_critical_depth))

    @property
    def shallowest(self) -> float:
        """Smallest minimum depth over the feasible grid [m] (NaN if none is feasible)."""
        ok = self.feasible
        return float(np.min(self.min_critical_depth[ok])) if ok.any() else math.nan

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (NaN and inf as null)."""
        return {
            "method": self.method,
            "x_m": self.x.tolist(),
            "y_m": self.y.tolist(),
            "z_m": self.z,
            "orientation_deg": [math.degrees(v) for v in self.orientation],
            "min_critical_depth_m": [
                [_finite_or_none(v) for v in row] for row in self.min_critical_depth
            ],
            "min_depth_at_rpm": [[_finite_or_none(v) for v in row] for row in self.rpm_of_min],
            "kind": [list(row) for row in self.kind],
            "reason": [list(row) for row in self.reason],
            "process": self.process.to_dict(),
        }

    def plot(self, ax: Any = None) -> Any:
        """Minimum depth map [mm]; see :func:`flexpkm.plotting.chatter.plot_stability_map`."""
        from flexpkm.plotting.chatter import plot_stability_map

        return plot_stability_map(self, ax)


@dataclass(frozen=True, eq=False)
class StabilityRollStudy:
    """The minimum critical depth over the redundant roll at one tool pose.

    Attributes
    ----------
    pose : ndarray, shape (6,)
        Tool pose [m, rad] (its ``c`` is not used).
    rolls : ndarray, shape (n_roll,)
        Rolls [rad].
    min_critical_depth : ndarray, shape (n_roll,)
        [m]; NaN where the roll is infeasible.
    rpm_of_min : ndarray, shape (n_roll,)
        Spindle speed of each minimum [rev/min].
    kind : tuple of str, length n_roll
    intervals : tuple of (float, float)
        Feasible roll intervals of the model's branch [rad].
    method : str

    References
    ----------
    Thesis section 3.3.3.
    """

    pose: NDArray[np.float64]
    rolls: NDArray[np.float64]
    min_critical_depth: NDArray[np.float64]
    rpm_of_min: NDArray[np.float64]
    kind: tuple[str, ...]
    intervals: tuple[tuple[float, float], ...]
    method: str

    def __post_init__(self) -> None:
        for name in ("pose", "rolls", "min_critical_depth", "rpm_of_min"):
            object.__setattr__(self, name, readonly(np.array(getattr(self, name), dtype=float)))

    @property
    def best_roll(self) -> float:
        """The feasible grid roll with the deepest minimum [rad] (NaN if none is feasible)."""
        d = self.min_critical_depth
        if np.all(np.isnan(d)):
            return math.nan
        return float(self.rolls[int(np.nanargmax(d))])

    @property
    def best_depth(self) -> float:
        """The deepest minimum over the feasible rolls [m] (NaN if none is feasible)."""
        d = self.min_critical_depth
        return float(np.nanmax(d)) if not np.all(np.isnan(d)) else math.nan

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (rolls in degrees, NaN and inf as null)."""
        return {
            "method": self.method,
            "pose": pose_to_dict(self.pose),
            "rolls_deg": _deg(self.rolls),
            "min_critical_depth_m": [_finite_or_none(v) for v in self.min_critical_depth],
            "min_depth_at_rpm": [_finite_or_none(v) for v in self.rpm_of_min],
            "kind": list(self.kind),
            "feasible_intervals_deg": [
                [math.degrees(lo), math.degrees(hi)] for lo, hi in self.intervals
            ],
            "best_roll_deg": _finite_or_none(math.degrees(self.best_roll)),
            "best_depth_m": _finite_or_none(self.best_depth),
        }

    def plot(self, ax: Any = None) -> Any:
        """Minimum depth against roll; see :func:`flexpkm.plotting.chatter.plot_roll_stability`."""
        from flexpkm.plotting.chatter import plot_roll_stability

        return plot_roll_stability(self, ax)


@dataclass(frozen=True, eq=False)
class StabilityRollPath:
    """The roll per tool-path point that lets the whole path be cut deepest.

    Attributes
    ----------
    poses : ndarray, shape (n_points, 6)
        Tool poses with the chosen roll [m, rad].
    rolls : ndarray, shape (n_points,)
        Chosen roll per point [rad].
    min_critical_depth : ndarray, shape (n_points,)
        Minimum critical depth at the chosen roll [m].
    roll_grid : ndarray, shape (n_roll,)
        Rolls considered [rad].
    table : ndarray, shape (n_points, n_roll)
        Minimum critical depth per point and roll [m] (``-inf`` infeasible).
    max_roll_step : float
        Largest roll change between consecutive points [rad].
    method : str

    References
    ----------
    Thesis sections 3.3.3 and 6.2.
    """

    poses: NDArray[np.float64]
    rolls: NDArray[np.float64]
    min_critical_depth: NDArray[np.float64]
    roll_grid: NDArray[np.float64]
    table: NDArray[np.float64]
    max_roll_step: float
    method: str

    @property
    def bottleneck(self) -> float:
        """Deepest constant depth of cut stable along the whole path [m]."""
        return float(np.min(self.min_critical_depth))

    @property
    def best_fixed_roll(self) -> tuple[float, float]:
        """The best single roll for the whole path and its bottleneck ``(roll [rad], depth [m])``.

        ``(nan, -inf)`` when no grid roll is feasible at every point; a fixed roll needs no
        roll change, so it is always admissible for the roll-rate bound.
        """
        worst = np.min(self.table, axis=0)
        j = int(np.argmax(worst))
        if not np.isfinite(worst[j]) and not np.isposinf(worst[j]):
            return math.nan, -math.inf
        return float(self.roll_grid[j]), float(worst[j])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (rolls in degrees; infeasible cells and inf as null)."""
        roll, depth = self.best_fixed_roll
        return {
            "method": self.method,
            "rolls_deg": _deg(self.rolls),
            "min_critical_depth_m": [_finite_or_none(v) for v in self.min_critical_depth],
            "bottleneck_depth_m": _finite_or_none(self.bottleneck),
            "best_fixed_roll_deg": _finite_or_none(math.degrees(roll)),
            "best_fixed_roll_depth_m": _finite_or_none(depth),
            "max_roll_step_deg": math.degrees(self.max_roll_step),
            "roll_grid_deg": _deg(self.roll_grid),
            "table_m": [[_finite_or_none(v) for v in row] for row in self.table],
        }

    def plot(self, ax: Any = None) -> Any:
        """Depth over path point and roll with the chosen rolls; delegates to
        :func:`flexpkm.plotting.chatter.plot_roll_path_stability`."""
        from flexpkm.plotting.chatter import plot_roll_path_stability

        return plot_roll_path_stability(self, ax)
