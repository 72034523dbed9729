"""flexpkm.beams: exact free vibration of multi-segment Euler–Bernoulli beams.

The one beam solver of flexpkm (shared by the PKM link and the smart link), the thesis's
admissible shape functions and assumed-mode matrices.

References
----------
Thesis ch. 2.1.4 (admissible shape functions, eq. 2.37–2.42) and ch. 4.1 (stepped beam).
"""

from flexpkm.beams.beam import Beam, EndCondition, Segment
from flexpkm.beams.solver import BeamModes, count_below, dynamic_stiffness, solve_modes

__all__ = [
    "Beam",
    "BeamModes",
    "EndCondition",
    "Segment",
    "count_below",
    "dynamic_stiffness",
    "solve_modes",
]
