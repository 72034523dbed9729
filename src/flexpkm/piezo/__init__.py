"""PZT transducers and the smart link (thesis ch. 4): stepped beam, electromechanics, plants.

Public API
----------
``smartlink(model, *, tip_mass_scale, n_modes, uniform)`` -> :class:`SmartLink`
    modes, modal input/output matrices, residues, FRF (eqs. 4.14–4.17).
``smartlink_beam(model, ...)`` -> :class:`flexpkm.beams.Beam` (2N+1 segments).
``collocated_plant_data(model, tip_mass_scales, *, pair=1, n_modes=3)`` -> :class:`PlantData`
    the plant family of eqs. (5.2)–(5.3) / Table 5.1 used by the control layer.
``actuator_coefficient``, ``sensor_coefficient``, ``laminate_section`` (eqs. 4.11, 4.13).

The state-space / python-control forms live one layer up, in
:func:`flexpkm.analysis.controllability.smartlink_modal_system` (``flexpkm.systems`` sits
above this layer).
"""

from flexpkm.piezo.coefficients import actuator_coefficient, laminate_section, sensor_coefficient
from flexpkm.piezo.smartlink import (
    PlantData,
    SmartLink,
    collocated_plant_data,
    modal_zeta,
    smartlink,
    smartlink_beam,
    tip_properties,
)

__all__ = [
    "PlantData",
    "SmartLink",
    "actuator_coefficient",
    "collocated_plant_data",
    "laminate_section",
    "modal_zeta",
    "sensor_coefficient",
    "smartlink",
    "smartlink_beam",
    "tip_properties",
]
