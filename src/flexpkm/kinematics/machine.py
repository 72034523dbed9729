"""Parallel machines of serial chains closing on a rigid platform, and their solved states.

Loop closure of chain i: ``tip_i(q_i) = t + R s_i`` with ``s_i`` the platform-joint
centre in the tool frame {T} and ``(t, R)`` the tool-frame pose (:mod:`.pose`).  The
solvers are functions of a machine: :func:`~flexpkm.kinematics.inverse_kinematics`,
:func:`~flexpkm.kinematics.forward_kinematics`, :func:`~flexpkm.kinematics.jacobians`.

References
----------
Thesis ch. 2.2.1 (mMT, Fig. 2.3), ch. 3.2.1 and section 3.3.3 (prototype III and its
redundant roll angle); Merlet, *Parallel Robots*, 2nd ed. (2006), ch. 4–6.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import describe, readonly
from flexpkm.errors import InputError
from flexpkm.kinematics.chain import Chain
from flexpkm.kinematics.closed_form import ClosedFormIK, closed_form_for
from flexpkm.kinematics.pose import POSE_NAMES, as_pose, float_array, pose_to_dict, rotation

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ParallelMachine:
    """A parallel machine: chains from the base that close on one rigid platform.

    Parameters
    ----------
    name : str
        Machine name.
    chains : tuple of Chain
        Kinematic chains, each ending at its platform-joint centre.
    platform_points : (3, n_chains) array
        Platform-joint centres ``s_i`` in the tool frame {T} [m].
    platform_centre : (3,) array
        Platform centre in {T} [m] (``-tool_offset``).
    branch : tuple of int
        Working-mode sign per chain (+1 or -1) for the closed-form inverse kinematics:
        +1 puts the revolute joint further along the slide axis than the foot of the
        link end.
    home : (6,) array
        A reference pose (start of the forward-kinematics Newton iteration) [m, rad].
    independent : tuple of str
        Pose coordinates the machine is used with (e.g. ``("x", "y", "z")`` for a
        3-axis machine, all six for a 6-dof one); the others are held at ``home``.
    redundant : tuple of str
        Pose coordinates that are redundant for the task (``("c",)``, the roll about
        the tool axis for 5-axis machining with a 6-dof machine).

    Notes
    -----
    The closed-form inverse kinematics of each chain is looked up in the registry of
    :mod:`flexpkm.kinematics.closed_form` when the machine is built
    (:attr:`closed_form_solvers`).
    """

    name: str
    chains: tuple[Chain, ...]
    platform_points: Array
    platform_centre: Array
    branch: tuple[int, ...]
    home: Array
    independent: tuple[str, ...] = POSE_NAMES
    redundant: tuple[str, ...] = ()
    _actuated: tuple[tuple[int, ...], ...] = field(default=(), repr=False)
    _closed_form: tuple[ClosedFormIK | None, ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        n = len(self.chains)
        pts = np.array(self.platform_points, dtype=float, copy=True)
        if pts.shape != (3, n):
            raise InputError(f"platform_points must have shape (3, {n}), got {pts.shape}")
        object.__setattr__(self, "platform_points", readonly(pts))
        object.__setattr__(
            self, "platform_centre", readonly(np.array(self.platform_centre, dtype=float))
        )
        object.__setattr__(self, "home", as_pose("home", self.home))
        if len(self.branch) != n or any(b not in (1, -1) for b in self.branch):
            raise InputError(f"branch must be {n} values of +1/-1, got {describe(self.branch)}")
        for name in (*self.independent, *self.redundant):
            if name not in POSE_NAMES:
                raise InputError(f"pose coordinate must be one of {POSE_NAMES}, got {name!r}")
        idx = tuple(tuple(k for k, j in enumerate(ch.joints) if j.actuated) for ch in self.chains)
        object.__setattr__(self, "_actuated", idx)
        object.__setattr__(self, "_closed_form", tuple(closed_form_for(ch) for ch in self.chains))

    @property
    def n_chains(self) -> int:
        """Number of chains."""
        return len(self.chains)

    @property
    def actuated_index(self) -> tuple[tuple[int, ...], ...]:
        """Per chain, the positions of its actuated joints in ``chain.joints``."""
        return self._actuated

    @property
    def closed_form_solvers(self) -> tuple[ClosedFormIK | None, ...]:
        """Per chain, its registered closed-form IK, or ``None`` (Newton)."""
        return self._closed_form

    @property
    def actuated_names(self) -> tuple[str, ...]:
        """Names ``"<joint><chain>"`` of the actuated joints, chain by chain."""
        return tuple(
            f"{ch.joints[k].name}{i + 1}"
            for i, ch in enumerate(self.chains)
            for k in self._actuated[i]
        )

    @property
    def passive_names(self) -> tuple[str, ...]:
        """Names of the passive single-dof joints, chain by chain."""
        return tuple(
            f"{j.name}{i + 1}"
            for i, ch in enumerate(self.chains)
            for j in ch.joints
            if not j.actuated
        )

    @property
    def n_actuated(self) -> int:
        """Number of actuated joints."""
        return sum(len(i) for i in self._actuated)

    def platform_joint_positions(self, pose: ArrayLike) -> Array:
        """World positions of the platform-joint centres ``t + R s_i``, shape (3, n_chains).

        ``pose`` is ``(x, y, z [m], a, b, c [rad])``.
        """
        x = as_pose("pose", pose)
        R = rotation(x[3], x[4], x[5])
        out: Array = x[:3, None] + R @ self.platform_points
        return out

    def tool_frame(self, pose: ArrayLike) -> tuple[Array, Array]:
        """Return ``(tcp, R)``: tool-tip position [m] and orientation of the tool frame."""
        x = as_pose("pose", pose)
        return x[:3].copy(), rotation(x[3], x[4], x[5])

    def complete_pose(self, pose: ArrayLike) -> Array:
        """A full pose from the coordinates the machine is used with.

        A 3-axis machine (``independent == ("x", "y", "z")``) takes a tool position
        ``(x, y, z)`` [m]; its orientation is held at :attr:`home`.  Every machine takes
        the six coordinates ``(x, y, z [m], a, b, c [rad])``; a redundant coordinate
        (the roll ``c`` of a 5-axis machine) is an explicit input.

        Returns
        -------
        (6,) array
            Read-only pose [m, rad].

        Raises
        ------
        InputError
            Another number of values, non-finite or out-of-range coordinates.

        References
        ----------
        Thesis ch. 2.2.1 (the mMT positions the tool in x, y, z), section 3.3.3.
        """
        v = float_array("pose", pose, "6 finite numbers (x, y, z, a, b, c)")
        three_axis = tuple(self.independent) == ("x", "y", "z")
        if three_axis and v.shape == (3,):
            v = np.concatenate([v, self.home[3:]])
        elif v.ndim != 1 or v.size != 6:
            raise InputError(
                f"pose needs 6 values x, y, z, a, b, c for {self.name!r} (3 values x, y, z "
                f"only for a 3-axis machine), got {v.size}"
            )
        return as_pose("pose", v.tolist())


@dataclass(frozen=True)
class JointState:
    """A solved configuration: pose, all joint values and joint positions.

    Attributes
    ----------
    pose : (6,) array
        Tool-frame pose ``(x, y, z, a, b, c)`` [m, rad].
    joints : tuple of (n_joints_i,) arrays
        Joint values per chain [rad or m], in chain order.
    actuated : (n_actuated,) array
        Actuated joint values in :attr:`ParallelMachine.actuated_names` order [rad or m].
    passive : (n_passive,) array
        Passive single-dof joint values in :attr:`ParallelMachine.passive_names` order
        [rad or m].
    joint_points : tuple of (3, n_joints_i + 1) arrays
        World positions of each chain's joint frames and, last, its tip [m].
    """

    pose: Array
    joints: tuple[Array, ...]
    actuated: Array
    passive: Array
    joint_points: tuple[Array, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (SI: m, rad)."""
        return {
            "pose": pose_to_dict(self.pose),
            "actuated": self.actuated.tolist(),
            "passive": self.passive.tolist(),
            "joints": [j.tolist() for j in self.joints],
        }


def joint_state(machine: ParallelMachine, pose: Array, joints: list[Array]) -> JointState:
    """The :class:`JointState` of ``machine`` at ``pose`` [m, rad] with chain joints ``joints``."""
    act: list[float] = []
    pas: list[float] = []
    pts: list[Array] = []
    for ch, q, ia in zip(machine.chains, joints, machine.actuated_index, strict=True):
        act.extend(float(q[k]) for k in ia)
        pas.extend(float(q[k]) for k in range(ch.n_joints) if k not in ia)
        points, _, tip = ch.frames(q)
        pts.append(readonly(np.column_stack([*points, tip])))
    return JointState(
        pose=readonly(np.array(pose, dtype=float)),
        joints=tuple(readonly(np.array(q, dtype=float)) for q in joints),
        actuated=readonly(np.array(act)),
        passive=readonly(np.array(pas)),
        joint_points=tuple(pts),
    )


__all__ = ["JointState", "ParallelMachine", "joint_state"]
