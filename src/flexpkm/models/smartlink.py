"""Schema of a smart-link model file (``kind = "smartlink"``).

A clamped beam with bonded PZT actuator/sensor pairs (bimorph, parallel operation) and a
tip mass standing for the platform.

References
----------
Thesis ch. 4.1 and 4.3, Tables 4.1–4.2; ``shared/parameters.md``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from flexpkm.models.base import DampingRatio, ModelBase, NonNegative, Positive, Real


class Beam(ModelBase):
    """The host beam."""

    length: Positive
    """Length L from the clamp to the tip [m]."""
    width: Positive
    """Width b [m]."""
    thickness: Positive
    """Thickness t_b [m]."""
    youngs_modulus: Positive
    """Young's modulus E_b [Pa]."""
    density: Positive
    """Density rho_b [kg/m^3]."""


class PZTPair(ModelBase):
    """One pair of identical PZT patches bonded top and bottom."""

    center: Positive
    """Distance of the patch centre from the clamp [m]."""
    length: Positive
    """Patch length along the beam [m]."""
    thickness: Positive
    """Thickness of one patch t_p [m]."""
    width: Positive | None = None
    """Patch width [m] (default: the beam width)."""
    youngs_modulus: Positive
    """Young's modulus of the PZT E_p [Pa]."""
    density: Positive
    """Density of the PZT [kg/m^3]."""
    d31: Real
    """Piezoelectric strain constant d31 [m/V]."""
    sensor_length: Positive
    """Length of the sensing electrode [m]."""
    capacitance: Positive
    """Capacitance of the sensing electrode [F]."""


class Tip(ModelBase):
    """Tip mass standing for the platform."""

    mass: NonNegative = 0.0
    """Tip mass M_t [kg]."""
    rotary_inertia: NonNegative = 0.0
    """Rotary inertia of the tip mass about the beam's neutral axis J_t [kg m^2]."""


class SmartLinkDamping(ModelBase):
    """Modal damping."""

    zeta: Annotated[list[DampingRatio], Field(min_length=1)] | DampingRatio = 0.01
    """Modal damping ratio(s) [-]: one value, or one per mode."""


class SmartLinkModel(ModelBase):
    """A smart link: clamped beam, PZT pairs and a tip mass."""

    kind: Literal["smartlink"]
    name: str
    description: str = ""
    beam: Beam
    pzt: Annotated[list[PZTPair], Field(min_length=1)]
    tip: Tip = Tip()
    damping: SmartLinkDamping = SmartLinkDamping()
