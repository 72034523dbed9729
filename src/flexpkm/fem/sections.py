"""Materials and beam cross-sections of the 3D frame elements.

A :class:`Section` holds the section constants the 12-dof element needs: area, the two
principal second moments, the torsion constant and the two shear areas (``kappa A``).
The factories :func:`circular_tube`, :func:`solid_circle` and :func:`rectangle` compute
them, with Cowper's shear coefficients (which depend on Poisson's ratio, so the shear
areas are evaluated against the element's material by :meth:`Section.shear_areas`).

References
----------
G. R. Cowper, "The shear coefficient in Timoshenko's beam theory", J. Appl. Mech. 33
(1966) 335-340, Table 1 (solid/hollow circle, rectangle).
Thesis ch. 2.2.1, Table 2.1 (the mMT link is a circular tube 16/12 mm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from flexpkm._validation import check_choice, check_positive, check_real, describe
from flexpkm.errors import InputError

__all__ = [
    "Material",
    "Section",
    "circular_tube",
    "generic_section",
    "rectangle",
    "solid_circle",
]


@dataclass(frozen=True)
class Material:
    """An isotropic linear-elastic material.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E [Pa].
    density : float
        Mass density rho [kg/m^3].
    poisson_ratio : float, optional
        Poisson's ratio nu [-] (default 0.3); ignored for G when ``shear_modulus`` is given.
    shear_modulus : float, optional
        Shear modulus G [Pa]; default ``E / (2 (1 + nu))``.
    name : str
        Label used in error messages.
    """

    youngs_modulus: float
    density: float
    poisson_ratio: float = 0.3
    shear_modulus: float | None = None
    name: str = ""

    def __post_init__(self) -> None:
        label = f"material {self.name!r}" if self.name else "material"
        object.__setattr__(
            self, "youngs_modulus", check_positive(f"{label} youngs_modulus", self.youngs_modulus)
        )
        object.__setattr__(self, "density", check_positive(f"{label} density", self.density))
        object.__setattr__(
            self,
            "poisson_ratio",
            check_real(
                f"{label} poisson_ratio",
                self.poisson_ratio,
                lo=-1.0,
                hi=0.5,
                lo_open=True,
                hi_open=True,
            ),
        )
        if self.shear_modulus is None:
            g = self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
        else:
            g = check_positive(f"{label} shear_modulus", self.shear_modulus)
        object.__setattr__(self, "shear_modulus", g)

    @property
    def G(self) -> float:
        """Shear modulus G [Pa]."""
        assert self.shear_modulus is not None  # set in __post_init__
        return self.shear_modulus


_KINDS = ("generic", "circular_tube", "solid_circle", "rectangle")


@dataclass(frozen=True)
class Section:
    """Cross-section constants of a prismatic beam in its local axes (x along the beam).

    Parameters
    ----------
    area : float
        Area A [m^2].
    iy, iz : float
        Second moments of area about local y and z [m^4]; ``iz`` governs bending in the
        local x-y plane (deflection v), ``iy`` bending in the x-z plane (deflection w).
    j : float
        Saint-Venant torsion constant J [m^4] (stiffness G J).
    shear_area_y, shear_area_z : float, optional
        Effective shear areas kappa A for shear in y and z [m^2]; ``inf`` = shear-rigid.
        When ``None`` they follow from ``kind`` and Poisson's ratio (Cowper 1966); for a
        ``generic`` section ``None`` means shear-rigid (Euler-Bernoulli bending).
    kind : str
        ``generic``, ``circular_tube``, ``solid_circle`` or ``rectangle``.
    dims : tuple of float
        Defining dimensions (tube: outer, inner diameter; circle: diameter;
        rectangle: width along local y, height along local z) [m].
    """

    area: float
    iy: float
    iz: float
    j: float
    shear_area_y: float | None = None
    shear_area_z: float | None = None
    kind: str = "generic"
    dims: tuple[float, ...] = field(default=())

    def __post_init__(self) -> None:
        check_choice("section kind", self.kind, _KINDS)
        for name in ("area", "iy", "iz", "j"):
            object.__setattr__(self, name, check_positive(f"section {name}", getattr(self, name)))
        for name in ("shear_area_y", "shear_area_z"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(
                    self, name, check_positive(f"section {name}", value, allow_inf=True)
                )

    @property
    def polar_moment(self) -> float:
        """Polar second moment Iy + Iz [m^4] (torsional rotary inertia per rho)."""
        return self.iy + self.iz

    def shear_coefficient(self, poisson_ratio: float) -> float:
        """Cowper's shear coefficient kappa [-] of this section kind (1 for ``generic``).

        References
        ----------
        Cowper (1966), Table 1.
        """
        nu = poisson_ratio
        if self.kind == "solid_circle":
            return 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)
        if self.kind == "circular_tube":
            m = self.dims[1] / self.dims[0]
            m2 = m * m
            return (
                6.0
                * (1.0 + nu)
                * (1.0 + m2) ** 2
                / ((7.0 + 6.0 * nu) * (1.0 + m2) ** 2 + (20.0 + 12.0 * nu) * m2)
            )
        if self.kind == "rectangle":
            return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)
        return 1.0

    def shear_areas(self, poisson_ratio: float) -> tuple[float, float]:
        """Effective shear areas (kappa_y A, kappa_z A) [m^2] for Poisson's ratio ``nu``."""
        if self.kind == "generic":
            default = math.inf
        else:
            default = self.shear_coefficient(poisson_ratio) * self.area
        ay = default if self.shear_area_y is None else self.shear_area_y
        az = default if self.shear_area_z is None else self.shear_area_z
        return ay, az


def circular_tube(outer_diameter: float, inner_diameter: float) -> Section:
    """Thin or thick circular tube.

    Parameters
    ----------
    outer_diameter, inner_diameter : float
        Diameters [m]; ``0 <= inner < outer`` (``inner = 0`` gives a solid rod).

    References
    ----------
    Young & Budynas, Roark's Formulas for Stress and Strain, 7th ed., Table A.1 and
    Table 10.1 (J = Ip for a circular section); Cowper (1966) for kappa.
    """
    do = check_positive("outer_diameter", outer_diameter)
    di = check_real("inner_diameter", inner_diameter, lo=0.0)
    if di >= do:
        raise InputError(
            f"inner_diameter must be < outer_diameter ({describe(do)}), got {describe(di)}"
        )
    if di == 0.0:
        return solid_circle(do)
    area = math.pi / 4.0 * (do**2 - di**2)
    i = math.pi / 64.0 * (do**4 - di**4)
    return Section(area, i, i, 2.0 * i, kind="circular_tube", dims=(do, di))


def solid_circle(diameter: float) -> Section:
    """Solid circular rod of diameter ``diameter`` [m] (J = pi d^4 / 32)."""
    d = check_positive("diameter", diameter)
    i = math.pi * d**4 / 64.0
    return Section(math.pi * d**2 / 4.0, i, i, 2.0 * i, kind="solid_circle", dims=(d,))


def rectangle(width: float, height: float) -> Section:
    """Solid rectangle, ``width`` along local y and ``height`` along local z [m].

    The torsion constant is Roark's series approximation
    ``J = a b^3 (1/3 - 0.21 (b/a) (1 - b^4 / (12 a^4)))`` with ``a >= b`` the full side
    lengths (accurate to ~0.5 %).

    References
    ----------
    Young & Budynas, Roark's Formulas for Stress and Strain, 7th ed., Table 10.7 case 4.
    """
    b = check_positive("width", width)
    h = check_positive("height", height)
    a, c = max(b, h), min(b, h)
    j = a * c**3 * (1.0 / 3.0 - 0.21 * (c / a) * (1.0 - c**4 / (12.0 * a**4)))
    return Section(b * h, b * h**3 / 12.0, h * b**3 / 12.0, j, kind="rectangle", dims=(b, h))


def generic_section(
    area: float,
    iy: float,
    iz: float,
    j: float,
    *,
    shear_area_y: float | None = None,
    shear_area_z: float | None = None,
) -> Section:
    """A section given by its constants (see :class:`Section`; shear-rigid by default)."""
    return Section(area, iy, iz, j, shear_area_y, shear_area_z, kind="generic")
