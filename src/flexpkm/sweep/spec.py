"""What a sweep computes: a model × a set of configurations × parameter axes × analyses.

A :class:`SweepSpec` is a value (frozen): the PKM model object, the configurations — a
Cartesian :class:`JointGrid` of actuated-joint values, a :class:`PoseGrid` of tool poses
(the roll angle ``c`` about the tool axis is one of its axes), or a :class:`PoseList` of
poses with an optional roll axis — optional :class:`Axis` of model parameters (dotted
model-file keys, applied with :func:`flexpkm.models.with_overrides`) and the per-point
analysis (:class:`flexpkm.sweep.analyses.TCPResponse` by default).  Every value is SI:
metres, radians; model parameters in model-file units.

The points of a sweep are the C-ordered Cartesian product of its dimensions
(:attr:`SweepSpec.dims`): the parameter axes first, then the configuration dimensions.

References
----------
Thesis ch. 3.1–3.3 (dynamic stiffness over configurations and the redundant roll angle),
section 6.2 (a workspace-wide map of dynamic stiffness).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import readonly
from flexpkm.errors import InputError
from flexpkm.kinematics import (
    POSE_NAMES,
    joints_vector,
    machine_from_model,
    resolve_configuration,
)
from flexpkm.models import model_to_dict, with_overrides
from flexpkm.models.pkm import PKMModel
from flexpkm.sweep.analyses import PointAnalysis, TCPResponse

__all__ = [
    "FORMAT_VERSION",
    "MAX_POINTS",
    "Axis",
    "JointGrid",
    "PoseGrid",
    "PoseList",
    "SweepSpec",
]

Array = NDArray[np.float64]

#: Layout version of the stored sweep (bumped when the Zarr layout changes).
FORMAT_VERSION = 1
#: Most points one sweep may hold (a typo such as ``0:1:100000`` on three axes would
#: otherwise create a store of 10^15 points).
MAX_POINTS = 50_000_000
#: Units of the pose coordinates.
_POSE_UNITS = {"x": "m", "y": "m", "z": "m", "a": "rad", "b": "rad", "c": "rad"}


@dataclass(frozen=True, eq=False)
class Axis:
    """One dimension of a sweep: a name and its values.

    Parameters
    ----------
    name : str
        An actuated joint (``"theta1"``, ``"q1"``, ... — :attr:`ParallelMachine.actuated_names`),
        a pose coordinate (``"x"``, ``"y"``, ``"z"``, ``"a"``, ``"b"``, ``"c"``) or a dotted
        model-file key (a parameter axis, e.g. ``"link.outer_diameter"``).
    values : array_like (n,)
        The values, SI [m, rad] for joints and poses; model-file units for parameters.
    units : str
        Unit of the values (``"m"``, ``"rad"``, ``"1"`` ...), recorded in the results.
    """

    name: str
    values: Array
    units: str = "1"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise InputError(f"axis name must be a non-empty string, got {self.name!r}")
        v = np.array(self.values, dtype=float, copy=True)
        if v.ndim == 0:
            v = v[None]
        if v.ndim != 1 or v.size == 0:
            raise InputError(f"axis {self.name!r}: values must be a non-empty 1-D list")
        if not np.all(np.isfinite(v)):
            raise InputError(f"axis {self.name!r}: values must be finite, got {v.tolist()}")
        object.__setattr__(self, "values", readonly(v))

    @property
    def size(self) -> int:
        """Number of values."""
        return int(self.values.size)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"name": self.name, "values": self.values.tolist(), "units": self.units}


def _check_axes(axes: Sequence[Axis], what: str) -> tuple[Axis, ...]:
    out = tuple(axes)
    if not out:
        raise InputError(f"{what} needs at least one axis")
    for a in out:
        if not isinstance(a, Axis):
            raise InputError(f"{what} axes must be Axis objects, got {type(a).__name__}")
    names = [a.name for a in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"{what} names an axis twice: {', '.join(dup)}")
    return out


@dataclass(frozen=True, eq=False)
class _Grid:
    """A Cartesian product of axes (the common part of the joint and pose grids)."""

    axes: tuple[Axis, ...]

    kind = "grid"

    @property
    def dims(self) -> tuple[str, ...]:
        """Dimension names (the axis names)."""
        return tuple(a.name for a in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values per dimension."""
        return tuple(a.size for a in self.axes)

    def coordinates(self) -> dict[str, tuple[Array, str]]:
        """Coordinate values and units per dimension."""
        return {a.name: (a.values, a.units) for a in self.axes}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"kind": self.kind, "axes": [a.to_dict() for a in self.axes]}


@dataclass(frozen=True, eq=False)
class JointGrid(_Grid):
    """A Cartesian grid of actuated-joint values; joints not named keep their home value.

    Parameters
    ----------
    axes : sequence of Axis
        One axis per varied joint, named as :attr:`ParallelMachine.actuated_names`
        (``theta1`` [rad], ``q1`` [m], ...).
    """

    kind = "joints"

    def __post_init__(self) -> None:
        object.__setattr__(self, "axes", _check_axes(self.axes, "a joint grid"))


@dataclass(frozen=True, eq=False)
class PoseGrid(_Grid):
    """A Cartesian grid of tool poses; coordinates not named keep their home value.

    Parameters
    ----------
    axes : sequence of Axis
        Axes named ``x``, ``y``, ``z`` [m], ``a``, ``b``, ``c`` [rad] (``c``: the roll angle
        about the tool axis, redundant for 5-axis machining).
    """

    kind = "poses"

    def __post_init__(self) -> None:
        axes = _check_axes(self.axes, "a pose grid")
        for a in axes:
            if a.name not in POSE_NAMES:
                raise InputError(
                    f"pose grid axis must be one of {', '.join(POSE_NAMES)}, got {a.name!r}"
                )
        object.__setattr__(self, "axes", axes)


@dataclass(frozen=True, eq=False)
class PoseList:
    """A list of tool poses (e.g. from a file), optionally each at several roll angles.

    Parameters
    ----------
    poses : array_like (n_points, 6)
        Poses ``(x, y, z [m], a, b, c [rad])``.
    roll : Axis, optional
        Roll angles ``c`` [rad] (axis name ``"c"``) replacing each pose's own ``c``: the
        sweep then has the dimensions ``(point, c)``.
    """

    poses: Array
    roll: Axis | None = None

    def __post_init__(self) -> None:
        p = np.array(self.poses, dtype=float, copy=True)
        if p.ndim != 2 or p.shape[1] != 6 or p.shape[0] == 0:
            raise InputError(f"poses must have shape (n_points, 6), got {p.shape}")
        if not np.all(np.isfinite(p)):
            raise InputError("poses must be finite")
        object.__setattr__(self, "poses", readonly(p))
        if self.roll is not None and (not isinstance(self.roll, Axis) or self.roll.name != "c"):
            raise InputError("roll must be an Axis named 'c' (roll angles [rad])")

    kind = "pose_list"

    @property
    def dims(self) -> tuple[str, ...]:
        """``("point",)`` or ``("point", "c")``."""
        return ("point",) if self.roll is None else ("point", "c")

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values per dimension."""
        n = int(self.poses.shape[0])
        return (n,) if self.roll is None else (n, self.roll.size)

    def coordinates(self) -> dict[str, tuple[Array, str]]:
        """Coordinate values and units per dimension."""
        out: dict[str, tuple[Array, str]] = {
            "point": (np.arange(self.poses.shape[0], dtype=float), "1")
        }
        if self.roll is not None:
            out["c"] = (self.roll.values, "rad")
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "kind": self.kind,
            "poses": self.poses.tolist(),
            "roll": None if self.roll is None else self.roll.to_dict(),
        }


Configurations = JointGrid | PoseGrid | PoseList


@dataclass(frozen=True)
class Point:
    """One point of a sweep, ready for :func:`flexpkm.fem.pkm.machine_frame`.

    Attributes
    ----------
    index : tuple of int
        Position in the sweep's dimensions.
    overrides : dict
        Parameter values of this point (dotted key -> value).
    joints : (n_actuated,) array or None
        Actuated joints [rad, m] (a joint grid).
    pose : (6,) array or None
        Tool pose [m, rad] (a pose grid or list).
    """

    index: tuple[int, ...]
    overrides: dict[str, float]
    joints: Array | None = None
    pose: Array | None = None


@dataclass(frozen=True, eq=False)
class SweepSpec:
    """A sweep: model × configurations × parameter axes, and the analysis at each point.

    Parameters
    ----------
    model : PKMModel
        The machine (with ``[kinematics]`` and ``[structure]``).
    configurations : JointGrid, PoseGrid or PoseList
        Where the machine is analysed.
    parameters : sequence of Axis, optional
        Model parameters to vary (dotted model-file keys; values in model-file units).
    analysis : PointAnalysis
        What is computed at each point (default :class:`~flexpkm.sweep.analyses.TCPResponse`:
        modes and the tool-tip FRF peaks, as ``flexpkm frf``).

    Raises
    ------
    InputError
        Unknown joint names, a parameter value the model file rejects, more than
        :data:`MAX_POINTS` points.

    References
    ----------
    Thesis ch. 3.3 (configuration dependence, redundancy), section 6.2.
    """

    model: PKMModel
    configurations: Configurations
    parameters: tuple[Axis, ...] = ()
    analysis: PointAnalysis = field(default_factory=TCPResponse)
    _models: dict[tuple[int, ...], tuple[PKMModel, Array, Array]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        if not isinstance(self.model, PKMModel):
            raise InputError(f"model must be a PKMModel, got {type(self.model).__name__}")
        if not isinstance(self.configurations, (JointGrid, PoseGrid, PoseList)):
            raise InputError(
                "configurations must be a JointGrid, PoseGrid or PoseList, got "
                f"{type(self.configurations).__name__}"
            )
        if not isinstance(self.analysis, PointAnalysis):
            raise InputError(
                f"analysis must be a PointAnalysis, got {type(self.analysis).__name__}"
            )
        params = tuple(self.parameters)
        for p in params:
            if not isinstance(p, Axis):
                raise InputError(f"parameters must be Axis objects, got {type(p).__name__}")
        object.__setattr__(self, "parameters", params)
        machine = machine_from_model(self.model)
        if isinstance(self.configurations, JointGrid):
            known = machine.actuated_names
            for a in self.configurations.axes:
                if a.name not in known:
                    raise InputError(
                        f"unknown joint {a.name!r}; model {self.model.name!r} has "
                        f"{', '.join(known)}"
                    )
        taken = set(self.configurations.dims)
        for p in params:
            if p.name in taken or p.name in ("direction", "mode", "joint", "pose_coordinate"):
                raise InputError(f"parameter axis {p.name!r} clashes with a dimension name")
            taken.add(p.name)
            for v in p.values:  # every value must be one the model file accepts
                with_overrides(self.model, {p.name: float(v)})
        if self.n_points > MAX_POINTS:
            raise InputError(f"a sweep holds at most {MAX_POINTS} points, this one {self.n_points}")

    # ---- layout -------------------------------------------------------------------------

    @property
    def dims(self) -> tuple[str, ...]:
        """Dimensions of the points: parameter axes, then the configuration dimensions."""
        return (*(p.name for p in self.parameters), *self.configurations.dims)

    @property
    def shape(self) -> tuple[int, ...]:
        """Size of each dimension."""
        return (*(p.size for p in self.parameters), *self.configurations.shape)

    @property
    def n_points(self) -> int:
        """Number of points."""
        return math.prod(self.shape)

    def coordinates(self) -> dict[str, tuple[Array, str]]:
        """Coordinate values and units of every point dimension."""
        out = {p.name: (p.values, p.units) for p in self.parameters}
        out.update(self.configurations.coordinates())
        return out

    @cached_property
    def actuated_names(self) -> tuple[str, ...]:
        """Names of the machine's actuated joints."""
        return machine_from_model(self.model).actuated_names

    # ---- points -------------------------------------------------------------------------

    def _base(self, pidx: tuple[int, ...]) -> tuple[PKMModel, Array, Array]:
        """Model of a parameter combination, its home joints and home pose (cached)."""
        hit = self._models.get(pidx)
        if hit is not None:
            return hit
        overrides = {p.name: float(p.values[i]) for p, i in zip(self.parameters, pidx, strict=True)}
        model = with_overrides(self.model, overrides) if overrides else self.model
        joints, pose = _home(model)
        out = (model, readonly(joints), readonly(pose))
        if len(self._models) > 64:
            self._models.clear()
        self._models[pidx] = out
        return out

    def model_at(self, index: Sequence[int]) -> PKMModel:
        """The model (parameter overrides applied) of the point at ``index``."""
        return self._base(tuple(int(i) for i in index[: len(self.parameters)]))[0]

    def point(self, index: Sequence[int]) -> Point:
        """The point at ``index`` (one integer per dimension of :attr:`dims`)."""
        idx = tuple(int(i) for i in index)
        if len(idx) != len(self.shape) or any(
            not 0 <= i < n for i, n in zip(idx, self.shape, strict=True)
        ):
            raise InputError(f"index must be within {self.shape}, got {idx}")
        npar = len(self.parameters)
        pidx, cidx = idx[:npar], idx[npar:]
        overrides = {p.name: float(p.values[i]) for p, i in zip(self.parameters, pidx, strict=True)}
        _, home_joints, home_pose = self._base(pidx)
        cs = self.configurations
        if isinstance(cs, JointGrid):
            q = np.array(home_joints, dtype=float)
            names = self.actuated_names
            for a, i in zip(cs.axes, cidx, strict=True):
                q[names.index(a.name)] = a.values[i]
            return Point(idx, overrides, joints=readonly(q))
        if isinstance(cs, PoseGrid):
            x = np.array(home_pose, dtype=float)
            for a, i in zip(cs.axes, cidx, strict=True):
                x[POSE_NAMES.index(a.name)] = a.values[i]
            return Point(idx, overrides, pose=readonly(x))
        x = np.array(cs.poses[cidx[0]], dtype=float)
        if cs.roll is not None:
            x[5] = cs.roll.values[cidx[1]]
        return Point(idx, overrides, pose=readonly(x))

    # ---- identity -----------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (what the results record; the model fully resolved)."""
        return {
            "format": FORMAT_VERSION,
            "model": model_to_dict(self.model),
            "configurations": self.configurations.to_dict(),
            "parameters": [p.to_dict() for p in self.parameters],
            "analysis": self.analysis.to_dict(),
        }

    @cached_property
    def fingerprint(self) -> str:
        """SHA-256 of :meth:`to_dict` (canonical JSON) and the flexpkm version."""
        from flexpkm import __version__

        text = json.dumps({"spec": self.to_dict(), "flexpkm": __version__}, sort_keys=True)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _home(model: PKMModel) -> tuple[Array, Array]:
    """Home joints [rad, m] and home pose [m, rad] of a model, as its file gives them.

    The joints of the configuration named ``Home`` when the file lists them (else the
    inverse kinematics of the home pose), and the file's ``home_pose``: values as written,
    not recomputed, so that a joint or pose coordinate a grid does not name is exactly what
    a user types for it.
    """
    machine = machine_from_model(model)
    home_pose = np.array(machine.home, dtype=float)
    for c in model.configurations:
        if c.name.lower() == "home" and c.pose is None:
            return joints_vector(c.theta_deg or [], c.slide or []), home_pose
        if c.name.lower() == "home":
            cfg = resolve_configuration(model, c.name)
            return np.array(cfg.state.actuated, dtype=float), home_pose
    cfg = resolve_configuration(model, pose=home_pose)
    return np.array(cfg.state.actuated, dtype=float), home_pose


def pose_units() -> dict[str, str]:
    """Units of the pose coordinates ``x, y, z [m], a, b, c [rad]``."""
    return dict(_POSE_UNITS)
