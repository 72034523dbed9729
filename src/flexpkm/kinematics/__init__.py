"""Kinematics of parallel machines: chains as data, IK, FK, Jacobians (3×PPRS family).

References
----------
Thesis ch. 2.2.1, ch. 3.2.1, section 3.3.3; Merlet, *Parallel Robots* (2006).
"""

from flexpkm.kinematics.chain import Chain, Joint, rot_axis, rot_z
from flexpkm.kinematics.machine import (
    POSE_NAMES,
    Jacobians,
    JointState,
    ParallelMachine,
    as_pose,
    forward_kinematics,
    inverse_kinematics,
    jacobians,
    rotation,
)
from flexpkm.kinematics.pprs import (
    ResolvedConfiguration,
    joints_vector,
    machine_from_model,
    pose_from_degrees,
    resolve_configuration,
)

__all__ = [
    "POSE_NAMES",
    "Chain",
    "Jacobians",
    "Joint",
    "JointState",
    "ParallelMachine",
    "ResolvedConfiguration",
    "as_pose",
    "forward_kinematics",
    "inverse_kinematics",
    "jacobians",
    "joints_vector",
    "machine_from_model",
    "pose_from_degrees",
    "resolve_configuration",
    "rot_axis",
    "rot_z",
    "rotation",
]
