"""PZT transducers and the smart link (thesis ch. 4): stepped beam, electromechanics, plants.

Public API
----------
``build_smartlink(model, *, tip_mass_scale, n_modes, uniform)`` -> :class:`SmartLink`
    modes and the voltage-to-voltage :class:`flexpkm.systems.ModalSystem` (eqs. 4.14–4.17).
``smartlink_beam(model, ...)`` -> :class:`flexpkm.beams.Beam` (2N+1 segments).
``tip_mass_family(model, tip_mass_scales, *, n_modes, uniform)`` -> tuple of SmartLink
    the one builder of tip-mass families.
``collocated_family(model, tip_mass_scales, *, pair=1, n_modes=3)`` ->
    :class:`flexpkm.systems.ModalFamily`, the plant family of eqs. (5.2)–(5.3) / Table 5.1.
``static_gains(beam, ...)``: exact static voltage gains of a clamped link (all modes).
``actuator_coefficient``, ``sensor_coefficient``, ``laminate_section`` (eqs. 4.11, 4.13).

Every function takes a :class:`flexpkm.models.smartlink.SmartLinkModel` object.
"""

from flexpkm.piezo.coefficients import actuator_coefficient, laminate_section, sensor_coefficient
from flexpkm.piezo.smartlink import (
    MAX_TIP_MASS_SCALE,
    SmartLink,
    build_smartlink,
    check_tip_mass_scales,
    collocated_family,
    modal_zeta,
    smartlink_beam,
    static_gains,
    static_tip_deflection,
    tip_mass_family,
    tip_properties,
)

__all__ = [
    "MAX_TIP_MASS_SCALE",
    "SmartLink",
    "actuator_coefficient",
    "build_smartlink",
    "check_tip_mass_scales",
    "collocated_family",
    "laminate_section",
    "modal_zeta",
    "sensor_coefficient",
    "smartlink_beam",
    "static_gains",
    "static_tip_deflection",
    "tip_mass_family",
    "tip_properties",
]
