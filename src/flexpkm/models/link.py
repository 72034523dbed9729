"""Schema of a single-link model file (``kind = "link"``): a flexible link under
prescribed motion (the spin-up beam of Kane, Ryan & Banerjee 1987).

References
----------
T. R. Kane, R. R. Ryan, A. K. Banerjee, J. Guidance Control Dyn. 10(2) (1987) 139–151;
J. C. Simo, L. Vu-Quoc, J. Appl. Mech. 53 (1986) 855–863.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from flexpkm.models.base import ModelBase, NonNegative, Positive


class LinkBeam(ModelBase):
    """A uniform Euler–Bernoulli link."""

    length: Positive
    """Length L [m]."""
    youngs_modulus: Positive
    """Young's modulus E [Pa]."""
    area: Positive
    """Cross-section area A [m^2] (EA is the axial stiffness)."""
    second_moment: Positive
    """Second moment of area I [m^4] (EI is the bending stiffness)."""
    density: Positive
    """Density rho [kg/m^3] (rho A is the mass per length)."""


class SpinupMotion(ModelBase):
    """The spin-up manoeuvre: a smooth ramp of the hub rate to ``omega_rad_s`` over
    ``ramp_time_s``, then constant."""

    type: Literal["spinup"]
    """The motion law (only ``"spinup"``)."""
    omega_rad_s: NonNegative
    """Final spin rate Omega [rad/s]."""
    ramp_time_s: Positive
    """Ramp time T [s]."""
    hub_radius: NonNegative = 0.0
    """Distance of the clamp from the spin axis [m]."""


class LinkModel(ModelBase):
    """A single flexible link under prescribed motion."""

    kind: Literal["link"]
    name: str
    description: str = ""
    beam: LinkBeam
    motion: SpinupMotion
    stiffening: bool = True
    """Keep the geometric (centrifugal) stiffening of the axial foreshortening."""
    n_modes: Annotated[int, Field(ge=1, le=20)] = 4
    """Clamped–free modes of the assumed-mode expansion."""


__all__ = ["LinkBeam", "LinkModel", "SpinupMotion"]
