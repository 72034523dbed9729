"""Schema of a milling model file (``kind = "milling"``): the cut and the tool-tip modes.

A milling file describes one operation (``[cutting]``) and, optionally, the tool-tip
dynamics as a list of modes, each along x (feed) or y (normal to the feed); the stability
lobes follow from :func:`flexpkm.analysis.chatter.milling_from_model`.  A file without
``[[mode]]`` tables holds the cut only, for a tool-tip structure that comes from elsewhere:
a machine model in a configuration (``flexpkm lobes --model prototype3 --config AA``,
:func:`flexpkm.analysis.chatter.tool_tip_system_from_fe`) or a measured FRF (``--frf``);
:func:`flexpkm.analysis.chatter.process_from_model` reads its ``[cutting]`` table (the
embedded ``milling_pkm``).  Example (``flexpkm model show milling_1dof``)::

    kind = "milling"
    name = "milling_1dof"
    [cutting]
    teeth = 2
    tangential_coefficient = 6e8     # K_t [N/m^2]
    normal_coefficient = 2e8         # K_n [N/m^2]
    radial_immersion = 0.05          # a_e / D
    direction = "down"
    [[mode]]
    freq_hz = 922.0
    zeta = 0.011
    modal_mass = 0.03993             # [kg]
    direction = "x"

References
----------
T. Insperger and G. Stépán, Int. J. Numer. Meth. Eng. 61, 2004, 117–141 (the one-mode
milling benchmark); Y. Altintas, *Manufacturing Automation*, 2nd ed., 2012, section 3.3.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from flexpkm.models.base import ModelBase, Positive, Real


class Cutting(ModelBase):
    """The cutter, the cutting-force coefficients and the radial engagement."""

    teeth: Annotated[int, Field(ge=1, le=1000)]
    """Number of teeth N (uniform pitch) [-]."""
    tangential_coefficient: Positive
    """Tangential cutting-force coefficient K_t [N/m^2]."""
    normal_coefficient: Positive
    """Normal (radial) cutting-force coefficient K_n [N/m^2]."""
    radial_immersion: Annotated[Real, Field(gt=0, le=1)]
    """Radial depth of cut over tool diameter a_e / D, in (0, 1] [-]."""
    direction: Literal["down", "up"] = "down"
    """Down-milling (climb) or up-milling (conventional)."""
    helix_angle_deg: Annotated[Real, Field(ge=0, lt=90)] = 0.0
    """Helix angle of the flutes [deg] (0: straight teeth)."""
    diameter: Positive | None = None
    """Tool diameter D [m]; required with a helix."""


class Mode(ModelBase):
    """One tool-tip mode along x or y."""

    freq_hz: Positive
    """Natural frequency [Hz]."""
    zeta: Annotated[Real, Field(gt=0, lt=1)]
    """Damping ratio [-], in (0, 1) (an undamped mode chatters at any depth)."""
    modal_mass: Positive
    """Modal mass [kg] (the mode's stiffness is modal_mass (2 pi freq_hz)^2)."""
    direction: Literal["x", "y"]
    """Direction of the mode: x (feed) or y."""


class MillingModel(ModelBase):
    """A milling operation and the tool-tip modes."""

    kind: Literal["milling"]
    name: str
    description: str = ""
    cutting: Cutting
    mode: list[Mode] = Field(default_factory=list)
    """Tool-tip modes (one ``[[mode]]`` table each); none when the tool-tip structure comes
    from a machine model or a measured FRF."""

    @model_validator(mode="after")
    def _diameter_with_helix(self) -> MillingModel:
        c = self.cutting
        if c.helix_angle_deg > 0 and c.diameter is None:
            raise ValueError(
                "cutting.diameter is required when cutting.helix_angle_deg > 0 "
                f"(got helix_angle_deg = {c.helix_angle_deg:g} and no diameter)"
            )
        return self
