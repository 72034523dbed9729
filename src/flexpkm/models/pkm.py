"""Schema of a PKM model file (``kind = "pkm"``): the 3×PPRS family.

References
----------
Thesis ch. 2.2.1, Tables 2.1–2.2 (mMT); ch. 3.2.1 (prototypes II and III).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from flexpkm.models.base import DampingRatio, Material, ModelBase, NonNegative, Positive


class TubeSection(ModelBase):
    """A link: straight tube of one material."""

    length: Positive
    """Link length L between joint centres [m]."""
    outer_diameter: Positive
    """Outer diameter [m]."""
    inner_diameter: NonNegative = 0.0
    """Inner diameter [m] (0 for a solid rod)."""
    material: str = "steel"
    """Key into ``[materials]``."""

    @model_validator(mode="after")
    def _check_diameters(self) -> TubeSection:
        if self.inner_diameter >= self.outer_diameter:
            raise ValueError(
                f"link.inner_diameter must be < link.outer_diameter ({self.outer_diameter!r}), "
                f"got {self.inner_diameter!r}"
            )
        return self

    @property
    def area(self) -> float:
        """Cross-section area A [m^2]."""
        import math

        return math.pi / 4.0 * (self.outer_diameter**2 - self.inner_diameter**2)

    @property
    def second_moment(self) -> float:
        """Second moment of area I [m^4] (same about both principal axes)."""
        import math

        return math.pi / 64.0 * (self.outer_diameter**4 - self.inner_diameter**4)


class Geometry(ModelBase):
    """Base and platform geometry (thesis Table 2.1)."""

    base_radius: Positive
    """Radius of the base circle R_b [m]."""
    platform_radius: Positive
    """Radius of the spherical-joint circle on the platform r_p [m]."""
    platform_thickness: Positive
    """Thickness of the platform disc [m]."""
    tool_length: NonNegative
    """Distance from the platform centre to the tool tip [m]."""


class Masses(ModelBase):
    """Lumped masses (thesis Table 2.2) [kg]."""

    circular_actuator: NonNegative = 0.0
    """Mass of each circular prismatic actuator [kg]."""
    vertical_actuator: NonNegative = 0.0
    """Mass of each vertical actuator / joint housing [kg]."""
    column: NonNegative = 0.0
    """Mass of each vertical column [kg]."""
    platform_spindle: NonNegative
    """Mass of the moving platform plus spindle/tool [kg]."""


class Damping(ModelBase):
    """Modal damping of the structure."""

    zeta: Annotated[list[DampingRatio], Field(min_length=1)] | DampingRatio = 0.02
    """Modal damping ratio(s) [-]: one value for all modes, or one per mode."""


class PKMModel(ModelBase):
    """A parallel kinematic machine of the 3×PPRS family with flexible links."""

    kind: Literal["pkm"]
    name: str
    description: str = ""
    architecture: Literal["3-PPRS", "3xPPRS"] = "3-PPRS"
    n_chains: Annotated[int, Field(ge=1, le=12)] = 3
    materials: dict[str, Material]
    link: TubeSection
    geometry: Geometry
    masses: Masses
    damping: Damping = Damping()

    @model_validator(mode="after")
    def _check_material(self) -> PKMModel:
        if self.link.material not in self.materials:
            raise ValueError(
                f"link.material must name a table in [materials] "
                f"({', '.join(self.materials) or 'none defined'}), "
                f"got {self.link.material!r}"
            )
        return self

    @property
    def link_material(self) -> Material:
        """Material of the links."""
        return self.materials[self.link.material]

    @property
    def link_mass(self) -> float:
        """Mass of one link m_link = rho A L [kg]."""
        return self.link_material.density * self.link.area * self.link.length

    @property
    def mass_ratio(self) -> float:
        """Mass ratio r = m_platform_spindle / (n m_link) (thesis section 2.1.4)."""
        return self.masses.platform_spindle / (self.n_chains * self.link_mass)
