"""Schema of a smart-link model file (``kind = "smartlink"``).

A clamped beam with bonded PZT actuator/sensor pairs (bimorph, parallel operation) and a
tip mass standing for the platform.

The whole-model validator checks the PZT layout: every pair lies on the beam, pairs do not
overlap, and each sensing electrode lies inside its transducer.  Messages name the pair
(1-based, as the thesis numbers them) and the key, e.g. ``pzt.2.center``.

References
----------
Thesis ch. 4.1 and 4.3, Tables 4.1–4.2, Fig. 4.3; ``shared/parameters.md``.
"""

from __future__ import annotations

import itertools
import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from flexpkm.models.base import DampingRatio, ModelBase, NonNegative, Positive, Real

#: Relative tolerance of the layout checks (touching patches are allowed).
_LAYOUT_TOL = 1e-12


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


class Base(ModelBase):
    """Support at x = 0 (the thesis clamps it)."""

    condition: Literal["fixed", "pinned", "sliding", "free"] = "fixed"
    """End condition at the base: fixed (clamped), pinned, sliding or free."""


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
    """Length of the sensing electrode [m] (centred on the patch)."""
    capacitance: Positive
    """Capacitance of the sensing electrode [F]."""
    actuating_patches: Literal[1, 2] = 2
    """How many of the pair's two patches the actuator voltage drives: 2 (bimorph, both
    patches in parallel; the sensing electrode is a region of the patch) or 1 (the first
    patch actuates, the second one senses over ``sensor_length``: with ``sensor_length =
    length`` the pair is truly collocated)."""


class Tip(ModelBase):
    """Tip mass standing for the platform, and how its rotary inertia follows the mass.

    ``inertia_rule`` says how the rotary inertia J is obtained for a tip mass M (the
    nominal mass or a scaled one, ``M = scale * mass``):

    * ``"fixed"``: J = ``rotary_inertia`` whatever the mass;
    * ``"proportional"`` (default): J = ``rotary_inertia * M / mass`` (same block shape,
      denser material);
    * ``"polynomial"``: J = sum_k ``inertia_coefficients[k] * M**k`` [kg m^2, M in kg]; then
      ``rotary_inertia`` must be omitted (it would be ambiguous).
    """

    mass: NonNegative = 0.0
    """Tip mass M_t [kg]."""
    rotary_inertia: NonNegative | None = None
    """Rotary inertia of the tip mass about the beam's neutral axis J_t [kg m^2]."""
    inertia_rule: Literal["fixed", "proportional", "polynomial"] = "proportional"
    """Rule giving J for a (scaled) tip mass; see the class docstring."""
    inertia_coefficients: Annotated[list[Real], Field(min_length=1)] | None = None
    """Polynomial coefficients c_0, c_1, ... of J(M) = sum c_k M^k [kg m^2 / kg^k]."""

    @model_validator(mode="after")
    def _check_rule(self) -> Tip:
        if self.inertia_rule == "polynomial":
            if self.inertia_coefficients is None:
                raise ValueError(
                    "tip.inertia_coefficients is required when tip.inertia_rule = 'polynomial'"
                )
            if self.rotary_inertia is not None:
                raise ValueError(
                    "tip.rotary_inertia must be omitted when tip.inertia_rule = 'polynomial' "
                    "(J follows tip.inertia_coefficients)"
                )
            if self.inertia_at(self.mass) < 0:
                raise ValueError(
                    f"tip.inertia_coefficients give a negative rotary inertia "
                    f"{self.inertia_at(self.mass):g} kg m^2 at tip.mass = {self.mass:g} kg"
                )
        elif self.inertia_coefficients is not None:
            raise ValueError(
                "tip.inertia_coefficients is only used with tip.inertia_rule = 'polynomial', "
                f"got inertia_rule = {self.inertia_rule!r}"
            )
        return self

    def inertia_at(self, mass: float) -> float:
        """Rotary inertia J [kg m^2] for a tip mass ``mass`` [kg] under ``inertia_rule``.

        Raises
        ------
        InputError
            If ``mass`` is not a finite number >= 0, or J for it is not a finite number
            (e.g. the polynomial rule overflows for a huge mass).
        """
        from flexpkm._validation import check_nonnegative
        from flexpkm.errors import InputError

        m = check_nonnegative("tip mass", mass)
        try:
            if self.inertia_rule == "polynomial":
                coeffs = self.inertia_coefficients or [0.0]
                j = math.fsum(c * m**k for k, c in enumerate(coeffs))
            else:
                j0 = 0.0 if self.rotary_inertia is None else self.rotary_inertia
                j = j0 if self.inertia_rule == "fixed" or self.mass <= 0 else j0 * m / self.mass
        except OverflowError:
            j = math.inf
        if not math.isfinite(j):
            raise InputError(
                f"tip rotary inertia for a tip mass of {m:g} kg is not a finite number "
                f"(tip.inertia_rule = {self.inertia_rule!r} overflows); use a smaller tip mass"
            )
        return float(j)


class Sensor(ModelBase):
    """Sensor conditioning."""

    gain: Positive = 1.0
    """Gain of the sensor conditioning/amplifier applied to every sensor voltage [V/V]."""


class Controllability(ModelBase):
    """Settings of the controllability analysis (thesis section 4.2).

    The thesis's values are lost.  The embedded ``smartlink`` model's horizon (0.05 s)
    and output point (L/4) are tuned estimates [E], chosen so that Fig. 4.8's trends
    appear; its model file says over which range of settings they hold.
    """

    horizon: Annotated[float, Field(gt=0)] = math.inf
    """Gramian horizon t of eqs. (4.18)/(4.21) [s]; ``inf`` for the infinite horizon."""
    output_position: NonNegative | None = None
    """Point of interest x of the output vector, eq. (4.20) [m] (default: the tip)."""


class SmartLinkDamping(ModelBase):
    """Modal damping."""

    zeta: Annotated[list[DampingRatio], Field(min_length=1)] | DampingRatio = 0.01
    """Modal damping ratio(s) [-]: one value, or one per mode (the last repeats)."""


class SmartLinkModel(ModelBase):
    """A smart link: clamped beam, PZT pairs and a tip mass."""

    kind: Literal["smartlink"]
    name: str
    description: str = ""
    beam: Beam
    base: Base = Base()
    pzt: Annotated[list[PZTPair], Field(min_length=1)]
    tip: Tip = Tip()
    sensor: Sensor = Sensor()
    damping: SmartLinkDamping = SmartLinkDamping()
    controllability: Controllability = Controllability()

    @model_validator(mode="after")
    def _check_layout(self) -> SmartLinkModel:
        length = self.beam.length
        tol = _LAYOUT_TOL * length
        pos = self.controllability.output_position
        if pos is not None and pos > length + tol:
            raise ValueError(
                f"controllability.output_position = {pos:g} m lies beyond "
                f"beam.length = {length:g} m"
            )
        spans = []
        for i, p in enumerate(self.pzt, start=1):
            lo, hi = p.center - p.length / 2, p.center + p.length / 2
            if lo < -tol or hi > length + tol:
                raise ValueError(
                    f"pzt.{i}: pair {i} leaves the beam: pzt.{i}.center = {p.center:g} m with "
                    f"pzt.{i}.length = {p.length:g} m spans [{lo:g}, {hi:g}] m, outside "
                    f"[0, beam.length = {length:g}] m"
                )
            if p.sensor_length > p.length + tol:
                raise ValueError(
                    f"pzt.{i}.sensor_length = {p.sensor_length:g} m exceeds "
                    f"pzt.{i}.length = {p.length:g} m (the electrode lies on the patch)"
                )
            if p.width is not None and p.width > self.beam.width * (1 + 1e-9):
                raise ValueError(
                    f"pzt.{i}.width = {p.width:g} m exceeds beam.width = {self.beam.width:g} m"
                )
            spans.append((lo, hi, i))
        spans.sort()
        for (lo1, hi1, i1), (lo2, _hi2, i2) in itertools.pairwise(spans):
            if lo2 < hi1 - tol:
                raise ValueError(
                    f"pzt.{i1} and pzt.{i2} overlap: pair {i1} spans [{lo1:g}, {hi1:g}] m and "
                    f"pair {i2} starts at {lo2:g} m (check pzt.{i2}.center and .length)"
                )
        return self
