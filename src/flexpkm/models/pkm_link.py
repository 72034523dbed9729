"""Schema of a PKM-link model file (``kind = "pkmlink"``): a machine with one smart link.

The thesis's final demonstration (section 5.4.2, Fig. 5.11): prototype III with one of its
links replaced by a smart link carrying PZT pairs.  One file holds the whole set-up:

* ``[machine]`` — a complete ``kind = "pkm"`` model (its ``[link]`` is the section of the
  ordinary links, its ``[[configurations]]`` the named configurations);
* ``[link]`` — a complete ``kind = "smartlink"`` model of the smart link (its beam length
  is the machine's link length; ``base`` and ``tip`` are not used inside the machine, whose
  joints and platform are the link's ends);
* ``chain`` — the chain whose link is the smart one (1-based, as the thesis numbers links);
* ``bending_plane`` — the plane of the bending the PZT pairs actuate and sense;
* ``revolute_rotational_stiffness`` — the stiffness of every revolute joint about its
  axis (pre-sliding friction of a preloaded bearing, see the docstring of the field);
* ``[[mode_sets]]`` — the sets of modes of the measured FRF (Fig. 5.13) the model is
  fitted to, with the band each is looked for in.

References
----------
Thesis section 5.4.2, Figs 5.11-5.13, Table 5.2; ``shared/parameters.md``.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from flexpkm._validation import describe
from flexpkm.models.base import ModelBase, NonNegative, Positive
from flexpkm.models.pkm import PKMModel
from flexpkm.models.smartlink import SmartLinkModel


class ModeSet(ModelBase):
    """A set of modes of the measured FRF: the band it is looked for in and its range.

    The mode of a set in one configuration is the mode of the collocated plant with the
    largest resonance peak ``F_r / (2 zeta_r omega_r^2)`` inside ``search_hz``.
    """

    name: str
    """Label (``"joint 1"``, ``"bending"``)."""
    search_hz: tuple[Positive, Positive]
    """Band searched for the set's mode [Hz] (lo < hi)."""
    thesis_hz: tuple[Positive, Positive] | None = None
    """Range of the set over the measured configurations [Hz] (Fig. 5.13), if known."""

    @model_validator(mode="after")
    def _check(self) -> ModeSet:
        for key in ("search_hz", "thesis_hz"):
            rng = getattr(self, key)
            if rng is not None and not rng[0] < rng[1]:
                raise ValueError(f"mode set {self.name!r}: {key} must be (lo, hi) with lo < hi")
        return self


class PKMLinkModel(ModelBase):
    """A PKM with one smart link (thesis section 5.4.2)."""

    kind: Literal["pkmlink"]
    name: str
    description: str = ""
    machine: PKMModel
    """The whole machine (a ``kind = "pkm"`` model)."""
    link: SmartLinkModel
    """The smart link (a ``kind = "smartlink"`` model)."""
    chain: Annotated[int, Field(ge=1)] = 1
    """Chain (1-based) whose link is the smart link."""
    bending_plane: Literal["in-plane", "out-of-plane"] = "in-plane"
    """Plane of the bending the PZT pairs actuate and sense: ``in-plane`` = the plane of the
    link and its column (bending about the revolute axis, the PZT faces normal to the
    in-plane transverse direction), ``out-of-plane`` = normal to it (about the in-plane
    transverse direction).  The beam's ``thickness`` is its depth in that plane, its
    ``width`` (the PZT width) the depth in the other."""
    revolute_rotational_stiffness: NonNegative = 0.0
    """Stiffness of every revolute joint about its own axis [N m/rad].  A preloaded bearing
    at vibration amplitudes of micro-radians stays in its pre-sliding (stick) regime, where
    its friction acts as a spring (Dahl 1968; Al-Bender, Lampaert, Swevers 2004); 0 = an
    ideal hinge (the ``kind = "pkm"`` model's)."""
    link_poisson_ratio: Annotated[float, Field(gt=-1.0, lt=0.5, allow_inf_nan=False)] = 0.33
    """Poisson's ratio of the smart link's beam material [-] (its shear and torsion; the
    smart-link schema has none)."""
    element_length: Positive = 0.005
    """Largest FE element length along the smart link [m]."""
    mode_sets: list[ModeSet] = Field(default_factory=list)
    """The sets of modes the model is fitted to (Fig. 5.13), lowest first."""

    @model_validator(mode="after")
    def _check(self) -> PKMLinkModel:
        mach = self.machine
        if self.chain > mach.n_chains:
            raise ValueError(
                f"chain must be a chain of the machine (1..{mach.n_chains}), got {self.chain}"
            )
        if mach.structure is None or mach.kinematics is None:
            raise ValueError("machine needs [machine.kinematics] and [machine.structure] tables")
        lm, ll = mach.link.length, self.link.beam.length
        if not math.isclose(lm, ll, rel_tol=1e-9):
            raise ValueError(
                f"link.beam.length must equal machine.link.length = {lm:g} m (the smart link "
                f"joins the same joint centres), got {ll:g}"
            )
        for key, zeta in (
            ("machine.damping.zeta", mach.damping.zeta),
            ("link.damping.zeta", self.link.damping.zeta),
        ):
            if isinstance(zeta, list) and len(set(zeta)) > 1:
                raise ValueError(
                    f"{key} must be one value (the modal strain-energy rule weights one "
                    f"damping ratio per part), got {describe(zeta)}"
                )
        if self.element_length > ll:
            raise ValueError(
                f"element_length must be <= the link length {ll:g} m, got {self.element_length:g}"
            )
        lows = [s.search_hz[0] for s in self.mode_sets]
        if lows != sorted(lows):
            raise ValueError("mode_sets must be ordered by frequency (lowest search band first)")
        return self

    @property
    def zeta_machine(self) -> float:
        """Modal damping of the machine's parts [-] (``machine.damping.zeta``)."""
        z = self.machine.damping.zeta
        return float(z[0] if isinstance(z, list) else z)

    @property
    def zeta_link(self) -> float:
        """Modal damping of the smart link [-] (``link.damping.zeta``)."""
        z = self.link.damping.zeta
        return float(z[0] if isinstance(z, list) else z)
