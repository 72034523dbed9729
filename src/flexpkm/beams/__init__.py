"""flexpkm.beams: exact free vibration of multi-segment Euler–Bernoulli beams.

The one beam solver of flexpkm (shared by the PKM link and the smart link), the thesis's
admissible shape functions and assumed-mode matrices.

* :class:`Segment`, :class:`EndCondition`, :class:`Beam` — the description;
* :func:`solve_modes` -> :class:`BeamModes` — natural frequencies [rad/s] and
  mass-normalised mode shapes with three derivatives (Wittrick–Williams checked);
* :func:`count_below`, :func:`dynamic_stiffness` — the Wittrick–Williams count and the
  dynamic stiffness matrix it is taken on;
* :mod:`flexpkm.beams.shapes` — the eight named families (:data:`SHAPES`,
  :func:`get_shape`, :func:`shape_modes`, :func:`shape_sweep`, :class:`LinkProperties`);
* :func:`assumed_mode_matrices` — modal matrices and shape integrals by quadrature;
  :func:`geometric_stiffness` — the stiffness of an axial force ``int N phi_i' phi_j'``.

References
----------
Thesis ch. 2.1.4 (admissible shape functions, eq. 2.37–2.42) and ch. 4.1 (stepped beam).
"""

from flexpkm.beams.assumed import AssumedModeMatrices, assumed_mode_matrices, geometric_stiffness
from flexpkm.beams.beam import Beam, EndCondition, Segment
from flexpkm.beams.counting import count_below, dynamic_stiffness
from flexpkm.beams.modes import BeamModes
from flexpkm.beams.shapes import (
    SHAPES,
    LinkProperties,
    ShapeFunction,
    ShapeSweep,
    get_shape,
    shape_modes,
    shape_sweep,
)
from flexpkm.beams.solver import solve_modes

__all__ = [
    "SHAPES",
    "AssumedModeMatrices",
    "Beam",
    "BeamModes",
    "EndCondition",
    "LinkProperties",
    "Segment",
    "ShapeFunction",
    "ShapeSweep",
    "assumed_mode_matrices",
    "count_below",
    "dynamic_stiffness",
    "geometric_stiffness",
    "get_shape",
    "shape_modes",
    "shape_sweep",
    "solve_modes",
]
