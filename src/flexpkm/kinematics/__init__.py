"""Kinematics of parallel machines: chains as data, IK, FK, Jacobians (3×PPRS family).

Every signature is SI: poses ``(x, y, z [m], a, b, c [rad])``, revolute joints [rad],
slides [m].  Degrees enter only from model files and the CLI, through
:func:`pose_from_degrees` and :func:`joints_vector`.

Modules: :mod:`.chain` (serial chains as data), :mod:`.pose` (pose vector, orientation
and its derivatives), :mod:`.machine` (:class:`ParallelMachine`, :class:`JointState`),
:mod:`.closed_form` (registry of closed-form chain IK), :mod:`.inverse`, :mod:`.forward`,
:mod:`.jacobian` (the solvers), :mod:`.pprs` (the 3×PPRS family from a model file).

References
----------
Thesis ch. 2.2.1, ch. 3.2.1, section 3.3.3; Merlet, *Parallel Robots* (2006).
"""

from flexpkm.kinematics.chain import Chain, Joint, rot_axis, rot_z
from flexpkm.kinematics.closed_form import ClosedFormIK, closed_form_for, register_closed_form
from flexpkm.kinematics.forward import forward_kinematics
from flexpkm.kinematics.inverse import inverse_kinematics
from flexpkm.kinematics.jacobian import Jacobians, jacobians
from flexpkm.kinematics.machine import JointState, ParallelMachine
from flexpkm.kinematics.pose import POSE_NAMES, as_pose, pose_from_degrees, pose_to_dict, rotation
from flexpkm.kinematics.pprs import (
    ResolvedConfiguration,
    configuration_or_first,
    joints_vector,
    machine_from_model,
    resolve_configuration,
)
from flexpkm.kinematics.redundancy import (
    BranchSolution,
    all_branches,
    feasible_roll_intervals,
    ik_branches,
    with_branch,
)

__all__ = [
    "POSE_NAMES",
    "BranchSolution",
    "Chain",
    "ClosedFormIK",
    "Jacobians",
    "Joint",
    "JointState",
    "ParallelMachine",
    "ResolvedConfiguration",
    "all_branches",
    "as_pose",
    "closed_form_for",
    "configuration_or_first",
    "feasible_roll_intervals",
    "forward_kinematics",
    "ik_branches",
    "inverse_kinematics",
    "jacobians",
    "joints_vector",
    "machine_from_model",
    "pose_from_degrees",
    "pose_to_dict",
    "register_closed_form",
    "resolve_configuration",
    "rot_axis",
    "rot_z",
    "rotation",
    "with_branch",
]
