"""Pose of the tool frame: the pose vector, its orientation and their derivatives.

Pose convention: the pose is the tool-tip frame {T} (thesis ch. 2.2.1: "a moving reference
frame is defined at the tooltip"), ``x = (x, y, z, a, b, c)`` with the TCP position
``(x, y, z)`` [m] in the base frame {B} and the orientation ``R = Rx(a) Ry(b) Rz(c)``
[rad] (intrinsic x–y′–z″ Cardan angles).  The tool axis is the platform z-axis, so
``a, b`` tilt the tool and ``c`` is the roll about the tool axis — the redundant
coordinate of a 6-dof machine used for 5-axis machining (thesis section 3.3.3).

References
----------
Thesis ch. 2.2.1 (tool frame), section 3.3.3 (redundant roll angle); Merlet, *Parallel
Robots*, 2nd ed. (2006) (orientation representations).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import describe, readonly
from flexpkm.errors import InputError
from flexpkm.kinematics.chain import _cross

Array = NDArray[np.float64]

#: Names of the pose coordinates, in pose-vector order: position [m], Cardan angles [rad].
POSE_NAMES = ("x", "y", "z", "a", "b", "c")

#: Largest |coordinate| of a pose accepted by :func:`as_pose` [m] for x, y, z and [rad]
#: for a, b, c: far beyond any machine tool, and small enough that the trigonometry and
#: the squared lengths of the loop closures stay finite.
MAX_POSE_COORDINATE = 1.0e3


def rotation(a: float, b: float, c: float) -> Array:
    """Orientation ``Rx(a) Ry(b) Rz(c)`` of the tool frame.

    Parameters
    ----------
    a, b, c : float
        Intrinsic x–y′–z″ Cardan angles [rad].

    Returns
    -------
    (3, 3) array
        Rotation matrix from the tool frame {T} to the base frame {B}.

    References
    ----------
    Thesis ch. 2.2.1; Merlet (2006) ch. 3.
    """
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    cc, sc = math.cos(c), math.sin(c)
    rx = np.array([[1.0, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1.0, 0], [-sb, 0, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1.0]])
    out: Array = rx @ ry @ rz
    return out


def rotation_axes(a: float, b: float) -> tuple[Array, Array, Array]:
    """World axes about which the three Cardan angles rotate.

    ``d(R s)/da = w_a × R s`` and likewise for ``b`` and ``c``; the axes depend on ``a``
    and ``b`` only.

    Parameters
    ----------
    a, b : float
        First two Cardan angles [rad].

    Returns
    -------
    w_a, w_b, w_c : (3,) arrays
        Unit rotation axes in the base frame.

    References
    ----------
    Merlet (2006), velocity analysis of the platform (angular velocity of Cardan angles).
    """
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    w_a = np.array([1.0, 0.0, 0.0])
    w_b = np.array([0.0, ca, sa])
    w_c = np.array([sb, -sa * cb, ca * cb])
    return w_a, w_b, w_c


def point_jacobian(pose: Array, s: Array) -> Array:
    """Derivative of the world position ``t + R s`` of a platform point by the pose.

    Parameters
    ----------
    pose : (6,) array
        ``(x, y, z [m], a, b, c [rad])``.
    s : (3,) array
        The point in the tool frame {T} [m].

    Returns
    -------
    (3, 6) array
        ``d(t + R s)/d pose`` [m/m, m/rad].

    References
    ----------
    Merlet (2006), velocity analysis (derivative of the loop closure); thesis section 3.3.3.
    """
    Rs = rotation(pose[3], pose[4], pose[5]) @ s
    G = np.zeros((3, 6))
    G[:, :3] = np.eye(3)
    for k, w in enumerate(rotation_axes(pose[3], pose[4])):
        G[:, 3 + k] = _cross(w, Rs)
    return G


def wrap_angle(angle: float) -> float:
    """``angle`` [rad] wrapped into ``[-π, π)``."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def float_array(name: str, value: ArrayLike, expected: str) -> Array:
    """``value`` as a new float array, or an :class:`InputError` naming ``name``."""
    try:
        return np.array(value, dtype=float, copy=True)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {expected}, got {describe(value)}") from None


def as_pose(name: str, pose: ArrayLike) -> Array:
    """Validate a pose vector ``(x, y, z [m], a, b, c [rad])``; return a read-only copy.

    Raises
    ------
    InputError
        Not six finite numbers, or a coordinate beyond :data:`MAX_POSE_COORDINATE`.

    References
    ----------
    Thesis ch. 2.2.1 (tool frame at the tool tip), section 3.3.3 (roll ``c``).
    """
    x = float_array(name, pose, "6 finite numbers (x, y, z [m], a, b, c [rad])")
    if x.shape != (6,) or not np.all(np.isfinite(x)):
        raise InputError(
            f"{name} must be 6 finite numbers (x, y, z [m], a, b, c [rad]), got {describe(pose)}"
        )
    if np.any(np.abs(x) > MAX_POSE_COORDINATE):
        got = ", ".join(f"{v:.6g}" for v in x)
        raise InputError(f"{name} must be within +-1000 m and +-1000 rad, got ({got})")
    return readonly(x)


def pose_from_degrees(pose_deg: ArrayLike) -> Array:
    """Pose in model-file units to SI: ``(x, y, z [m], a, b, c [deg])`` → ``[m, rad]``.

    The one conversion of a pose given in degrees (model files, the CLI, the report) into
    the radians every library function takes.

    Raises
    ------
    InputError
        Not six finite numbers.

    References
    ----------
    Thesis ch. 3.2.1 (Tables 3.1–3.2 give poses and rail angles in degrees).
    """
    v = float_array("pose", pose_deg, "6 finite numbers (x, y, z [m], a, b, c [deg])")
    if v.shape != (6,) or not np.all(np.isfinite(v)):
        raise InputError(
            f"pose must be 6 finite numbers (x, y, z [m], a, b, c [deg]), got {describe(pose_deg)}"
        )
    v[3:] = np.deg2rad(v[3:])
    return v


def pose_to_dict(pose: ArrayLike) -> dict[str, float]:
    """A pose ``(x, y, z [m], a, b, c [rad])`` as JSON data with the unit in every key:
    ``{"x_m", "y_m", "z_m", "a_deg", "b_deg", "c_deg"}`` (3 values: the position only).

    The one JSON form of a pose (``--json`` of every command, issue 15 item 7).
    """
    v = np.asarray(pose, dtype=float).ravel()
    out = {f"{k}_m": float(x) for k, x in zip(POSE_NAMES[:3], v[:3], strict=False)}
    out.update({f"{k}_deg": float(np.rad2deg(x)) for k, x in zip("abc", v[3:6], strict=False)})
    return out


__all__ = [
    "MAX_POSE_COORDINATE",
    "POSE_NAMES",
    "as_pose",
    "float_array",
    "point_jacobian",
    "pose_from_degrees",
    "pose_to_dict",
    "rotation",
    "rotation_axes",
    "wrap_angle",
]
