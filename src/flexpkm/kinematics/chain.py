"""Serial chains as data: joints with axes and fixed offsets, tip point and its Jacobian.

A kinematic chain of a parallel machine runs from the base to the centre of the joint
that attaches it to the moving platform (the spherical joint of a 3×PPRS machine).  It
is described as data — a tuple of :class:`Joint` (type, axis, fixed offset, actuated or
passive, limits) and a tip offset — so that other architectures (Eclipse, Alizade,
Glozman, thesis ch. 3.3.2) can be added as data plus a small kinematics module.

References
----------
Thesis ch. 2.2.1 (Fig. 2.3, the 3-PPRS mMT), ch. 3.2.1 (Figs 3.5–3.6, prototypes II/III);
J.-P. Merlet, *Parallel Robots*, 2nd ed., Springer 2006, ch. 3–4 (loop-closure kinematics).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import describe, readonly
from flexpkm.errors import InputError

Array = NDArray[np.float64]


def rot_axis(axis: Array, angle: float) -> Array:
    """Rotation matrix about the unit vector ``axis`` by ``angle`` [rad] (Rodrigues)."""
    x, y, z = (float(v) for v in axis)
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    out: Array = np.array(
        [
            [c + t * x * x, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, c + t * y * y, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, c + t * z * z],
        ]
    )
    return out


def rot_z(angle: float) -> Array:
    """Rotation about the z-axis by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _cross(a: Array, b: Array) -> Array:
    """Cross product of two 3-vectors (much faster than ``np.cross`` for single vectors)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def _unit(name: str, v: Any) -> Array:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be 3 finite numbers, got {describe(v)}")
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        raise InputError(f"{name} must be a non-zero vector, got {describe(v)}")
    return a / n


def _vec3(name: str, v: Any) -> Array:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be 3 finite numbers, got {describe(v)}")
    return a


@dataclass(frozen=True)
class Joint:
    """One single-dof joint of a serial chain.

    Parameters
    ----------
    name : str
        Joint name (e.g. ``"theta"``, ``"q"``, ``"phi"``).
    kind : {"R", "P"}
        Revolute (rotation about ``axis``) or prismatic (translation along ``axis``).
        A circular-rail carriage is a revolute joint about the rail centre.
    axis : (3,) array
        Joint axis in the frame of the previous joint [unit vector].
    origin : (3,) array
        Fixed offset from the previous joint frame to this joint, in the previous
        frame [m], applied before the joint motion.
    actuated : bool
        Whether the joint is driven (active) or passive.
    limits : (float, float), optional
        Joint range [rad] or [m]; ``None`` for unlimited.
    """

    name: str
    kind: Literal["R", "P"]
    axis: Array
    origin: Array
    actuated: bool = False
    limits: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("R", "P"):
            raise InputError(f"joint {self.name!r}: kind must be 'R' or 'P', got {self.kind!r}")
        object.__setattr__(self, "axis", readonly(_unit(f"joint {self.name!r} axis", self.axis)))
        object.__setattr__(
            self, "origin", readonly(_vec3(f"joint {self.name!r} origin", self.origin))
        )
        if self.limits is not None:
            lo, hi = (float(v) for v in self.limits)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise InputError(
                    f"joint {self.name!r}: limits must be finite with lo < hi, got {self.limits!r}"
                )
            object.__setattr__(self, "limits", (lo, hi))


@dataclass(frozen=True)
class Chain:
    """A serial chain from the base to the platform-joint centre.

    Parameters
    ----------
    name : str
        Chain name (``"chain 1"``).
    base_angle : float
        Rotation of the chain's base frame about the world z-axis [rad] (the nominal
        angular position of its rail on the base circle).
    joints : tuple of Joint
        Joints in order from the base.
    tip : (3,) array
        Offset of the chain tip (platform-joint centre) in the frame of the last joint [m].
    """

    name: str
    base_angle: float
    joints: tuple[Joint, ...]
    tip: Array

    def __post_init__(self) -> None:
        if not self.joints:
            raise InputError(f"chain {self.name!r} must have at least one joint")
        object.__setattr__(self, "tip", readonly(_vec3(f"chain {self.name!r} tip", self.tip)))
        object.__setattr__(self, "base_angle", float(self.base_angle))

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return len(self.joints)

    def frames(self, q: Array) -> tuple[list[Array], list[Array], Array]:
        """Joint positions, world joint axes and the tip for joint values ``q``.

        Returns
        -------
        points : list of (3,) arrays
            World position of each joint frame origin (after its fixed offset) [m].
        axes : list of (3,) arrays
            World direction of each joint axis.
        tip : (3,) array
            World position of the chain tip [m].
        """
        R = rot_z(self.base_angle)
        p = np.zeros(3)
        points, axes = [], []
        for j, qj in zip(self.joints, q, strict=True):
            p = p + R @ j.origin
            a = R @ j.axis
            points.append(p.copy())
            axes.append(a)
            if j.kind == "R":
                R = R @ rot_axis(j.axis, float(qj))
            else:
                p = p + a * float(qj)
        return points, axes, p + R @ self.tip

    def tip_position(self, q: Array) -> Array:
        """World position of the chain tip [m] for joint values ``q``."""
        return self.frames(q)[2]

    def tip_jacobian(self, q: Array) -> tuple[Array, Array]:
        """Tip position and its derivative with respect to the joint values.

        Returns
        -------
        tip : (3,) array [m]
        J : (3, n_joints) array — column k is d tip / d q_k [m/rad or m/m].
        """
        points, axes, tip = self.frames(q)
        J = np.empty((3, self.n_joints))
        for k, (j, pk, ak) in enumerate(zip(self.joints, points, axes, strict=True)):
            J[:, k] = _cross(ak, tip - pk) if j.kind == "R" else ak
        return tip, J
