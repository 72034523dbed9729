"""The one link from a milling model file to the stability analysis."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from flexpkm.analysis.chatter._dynamics import tool_tip_system
from flexpkm.analysis.chatter._process import MillingProcess
from flexpkm.errors import InputError
from flexpkm.systems import ModalSystem

if TYPE_CHECKING:
    from flexpkm.models.milling import MillingModel


def _milling_model(model: Any) -> MillingModel:
    from flexpkm.models.milling import MillingModel

    if not isinstance(model, MillingModel):
        raise InputError(f"model must be a MillingModel, got {type(model).__name__}")
    return model


def process_from_model(model: MillingModel) -> MillingProcess:
    """The milling process of a ``kind = "milling"`` model (its ``[cutting]`` table).

    Converts the file's degrees to radians.  The file's ``[[mode]]`` tables, if any, are
    not read: use this when the tool-tip structure comes from a machine model
    (:func:`~flexpkm.analysis.chatter.tool_tip_system_from_fe`) or a measured FRF.

    Parameters
    ----------
    model : MillingModel
        A validated milling model (``flexpkm.models.load_model(..., kind="milling")``).

    Returns
    -------
    MillingProcess

    References
    ----------
    Altintas (2012), section 3.3 (the cutter, the cutting-force coefficients, the
    engagement).
    """
    c = _milling_model(model).cutting
    return MillingProcess(
        teeth=c.teeth,
        tangential_coefficient=c.tangential_coefficient,
        normal_coefficient=c.normal_coefficient,
        radial_immersion=c.radial_immersion,
        direction=c.direction,
        helix_angle=math.radians(c.helix_angle_deg),
        diameter=c.diameter,
    )


def milling_from_model(model: MillingModel) -> tuple[MillingProcess, ModalSystem]:
    """The milling process and the tool-tip modal system of a ``kind = "milling"`` model.

    Converts the file's units (Hz, degrees) to the library's (rad/s, radians).

    Parameters
    ----------
    model : MillingModel
        A validated milling model (``flexpkm.models.load_model(..., kind="milling")``)
        with at least one ``[[mode]]`` table.

    Returns
    -------
    process : MillingProcess
    system : ModalSystem
        Inputs (F_x, F_y), displacement outputs (x, y); one mode per ``[[mode]]``.

    Raises
    ------
    InputError
        If the model has no ``[[mode]]`` table (a file of the cut only: see
        :func:`process_from_model`).

    References
    ----------
    Insperger and Stépán (2004) (the milling example); Altintas (2012), section 3.3.
    """
    m = _milling_model(model)
    if not m.mode:
        raise InputError(
            f"milling model {m.name!r} has no tool-tip modes: at least one [[mode]] table "
            "(freq_hz, zeta, modal_mass, direction) is required, or take the tool-tip "
            "structure from a machine model or a measured FRF"
        )
    system = tool_tip_system(
        [2 * math.pi * mode.freq_hz for mode in m.mode],
        [mode.zeta for mode in m.mode],
        [mode.modal_mass for mode in m.mode],
        [mode.direction for mode in m.mode],
        name=m.name,
    )
    return process_from_model(m), system
