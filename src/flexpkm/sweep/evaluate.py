"""Evaluation of sweep points: one configuration, or one block (a stored chunk) of them.

A point whose configuration cannot be built — outside the workspace, singular, a joint
beyond its limits — or whose analysis fails gets a status code (:data:`STATUS`) and NaN
results; the sweep goes on.  Any other exception is a bug and propagates.

References
----------
Thesis ch. 3.2–3.3 (the configurations of prototypes II and III); Merlet, *Parallel
Robots*, 2nd ed. (2006), ch. 6 (singularities).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm.errors import ConfigurationError, ConvergenceError, FlexpkmError, ModelFileError
from flexpkm.kinematics import POSE_NAMES
from flexpkm.sweep.spec import SweepSpec

__all__ = [
    "PENDING",
    "STATUS",
    "Block",
    "PointResult",
    "compute_block",
    "evaluate_point",
    "infeasibility_reason",
]

Array = NDArray[np.float64]

#: Status of a point not computed yet (the fill value of the stored status).
PENDING = -1
#: Status codes of a point: 0 computed; > 0 why not (recorded, never fatal).
STATUS: dict[int, str] = {
    PENDING: "pending",
    0: "ok",
    1: "outside_workspace",
    2: "singular",
    3: "joint_limits",
    4: "no_convergence",
    5: "analysis_failed",
    6: "invalid_model",
    7: "worker_failed",
}
_CODE = {v: k for k, v in STATUS.items()}


def infeasibility_reason(exc: BaseException) -> int:
    """The status code of a configuration that could not be built or analysed.

    ``joint_limits`` for a joint outside its range, ``singular`` for a serial or parallel
    singularity, ``outside_workspace`` for an unreachable pose (or a revolute above its
    column), ``no_convergence`` when the kinematics did not converge, ``invalid_model``
    for parameter values the model file rejects.  The kinematics raises one
    :class:`~flexpkm.errors.ConfigurationError` for all of them; its message names the
    cause and is read here.

    Parameters
    ----------
    exc : BaseException
        What :func:`flexpkm.fem.pkm.machine_frame` raised.
    """
    if isinstance(exc, ModelFileError):
        return _CODE["invalid_model"]
    if isinstance(exc, ConvergenceError):
        return _CODE["no_convergence"]
    msg = str(exc).lower()
    if "outside its range" in msg:
        return _CODE["joint_limits"]
    if "singular" in msg:
        return _CODE["singular"]
    return _CODE["outside_workspace"]


@dataclass(frozen=True)
class PointResult:
    """The results at one point.

    Attributes
    ----------
    status : int
        :data:`STATUS` code.
    values : dict of str to ndarray
        The analysis variables (NaN unless ``status == 0``), the resolved ``pose``
        (6,) [m, rad] and actuated ``joints`` [rad, m] (NaN when not solved).
    message : str
        Why the point is infeasible ("" when computed).
    """

    status: int
    values: dict[str, Array]
    message: str = ""


def _nan_values(spec: SweepSpec) -> dict[str, Array]:
    coords = spec.analysis.extra_coordinates()
    out = {
        v.name: np.full(tuple(coords[d][0].size for d in v.dims), np.nan)
        for v in spec.analysis.variables()
    }
    out["pose"] = np.full(len(POSE_NAMES), np.nan)
    out["joints"] = np.full(len(spec.actuated_names), np.nan)
    return out


def evaluate_point(spec: SweepSpec, index: Any) -> PointResult:
    """Evaluate the point at ``index`` of ``spec`` (one integer per dimension).

    The configuration is built by :func:`flexpkm.fem.pkm.machine_frame` from the point's
    joints or pose, exactly as ``flexpkm frf --joints/--pose`` builds it, then the
    analysis runs on it.

    Returns
    -------
    PointResult
    """
    from flexpkm.fem.pkm import machine_frame

    values = _nan_values(spec)
    try:
        point = spec.point(index)  # the parameter combination's model and home
        model = spec.model_at(point.index)
        mf = machine_frame(model, joints=point.joints, pose=point.pose)
    except (ConfigurationError, ConvergenceError, ModelFileError) as exc:
        return PointResult(infeasibility_reason(exc), values, str(exc))
    values["pose"] = np.array(mf.configuration.state.pose, dtype=float)
    values["joints"] = np.array(mf.configuration.state.actuated, dtype=float)
    try:
        out = spec.analysis.evaluate(mf)
    except FlexpkmError as exc:
        return PointResult(_CODE["analysis_failed"], values, str(exc))
    for k, v in out.items():
        values[k] = np.asarray(v, dtype=float).reshape(values[k].shape)
    return PointResult(0, values)


@dataclass(frozen=True)
class Block:
    """A rectangular block of points (one stored chunk).

    Attributes
    ----------
    start, stop : tuple of int
        Corners of the block in the point dimensions (``stop`` exclusive).
    """

    start: tuple[int, ...]
    stop: tuple[int, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        """Points per dimension."""
        return tuple(b - a for a, b in zip(self.start, self.stop, strict=True))

    @property
    def size(self) -> int:
        """Number of points."""
        return math.prod(self.shape)

    @property
    def slices(self) -> tuple[slice, ...]:
        """The block as slices of the point dimensions."""
        return tuple(slice(a, b) for a, b in zip(self.start, self.stop, strict=True))


def compute_block(spec: SweepSpec, block: Block) -> dict[str, NDArray[Any]]:
    """Evaluate every point of ``block`` (C order): ``status`` and each variable.

    Returns
    -------
    dict of str to ndarray
        ``status`` (block shape, int8) and every variable (block shape + its extra
        dimensions), ready to be written into the store.
    """
    shape = block.shape
    status = np.empty(shape, dtype=np.int8)
    arrays: dict[str, NDArray[Any]] = {}
    for local in np.ndindex(*shape):
        index = tuple(a + i for a, i in zip(block.start, local, strict=True))
        res = evaluate_point(spec, index)
        status[local] = res.status
        for k, v in res.values.items():
            if k not in arrays:
                arrays[k] = np.empty((*shape, *v.shape))
            arrays[k][local] = v
    arrays["status"] = status
    return arrays
