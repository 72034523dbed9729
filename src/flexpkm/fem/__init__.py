"""flexpkm.fem: 3D frame finite elements, joints and per-configuration assembly.

Build a :class:`Frame` (nodes, :class:`Element` members, :class:`PointMass` bodies,
:class:`Joint` releases, :class:`RigidLink`, :class:`Support`, :class:`OutputPoint`), then
:func:`assemble` it into an :class:`FEModel` (sparse M, K, C in constrained coordinates).
Modal and harmonic analysis live in :mod:`flexpkm.analysis.modal` and
:mod:`flexpkm.analysis.dynamic_stiffness`.

References
----------
Thesis ch. 3.2.2 (whole-machine FE models), ch. 6.2 (joint compliance).
"""

from flexpkm.fem.assembly import FEModel, assemble
from flexpkm.fem.frame import (
    DEFAULT_N_SUB,
    DOF_NAMES,
    JOINT_KINDS,
    Element,
    Frame,
    Joint,
    OutputPoint,
    PointMass,
    RigidLink,
    Support,
)
from flexpkm.fem.from_model import frame_from_model, load_frame
from flexpkm.fem.sections import (
    Material,
    Section,
    circular_tube,
    generic_section,
    rectangle,
    solid_circle,
)

__all__ = [
    "DEFAULT_N_SUB",
    "DOF_NAMES",
    "JOINT_KINDS",
    "Element",
    "FEModel",
    "Frame",
    "Joint",
    "Material",
    "OutputPoint",
    "PointMass",
    "RigidLink",
    "Section",
    "Support",
    "assemble",
    "circular_tube",
    "frame_from_model",
    "generic_section",
    "load_frame",
    "rectangle",
    "solid_circle",
]
