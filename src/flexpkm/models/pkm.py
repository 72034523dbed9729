"""Schema of a PKM model file (``kind = "pkm"``): the 3×PPRS family.

References
----------
Thesis ch. 2.2.1, Tables 2.1–2.2 (mMT); ch. 3.2.1 (prototypes II and III).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, SerializerFunctionWrapHandler, model_serializer, model_validator

from flexpkm.models.base import DampingRatio, MaterialSpec, ModelBase, NonNegative, Positive, Real

#: Largest cross-section dimension accepted [m]: a member section over 1 km is a typo, and
#: the section properties (d**4, b h**3) overflow a float for sizes past ~1e77 m
#: (link.outer_diameter = 1e300 was an OverflowError in the FE section).
MAX_SECTION_SIZE = 1.0e3


def _omit_defaults(data: dict[str, Any], defaults: dict[str, Any]) -> dict[str, Any]:
    """``data`` without the keys whose value is the given default.

    For schema fields added after model files were published: a model that does not use
    them dumps (``flexpkm model show``) exactly as before they existed.
    """
    return {k: v for k, v in data.items() if not (k in defaults and v == defaults[k])}


def _check_section_size(prefix: str, **sizes: float | None) -> None:
    for key, value in sizes.items():
        if value is not None and value > MAX_SECTION_SIZE:
            raise ValueError(
                f"{prefix}{key} must be <= {MAX_SECTION_SIZE:g} m (a cross-section), got {value!r}"
            )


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
        _check_section_size(
            "link.", outer_diameter=self.outer_diameter, inner_diameter=self.inner_diameter
        )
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


class SectionSpec(ModelBase):
    """Cross-section of a structural member (column, post, rail carriage arm)."""

    shape: Literal["rectangle", "tube", "solid"] = "rectangle"
    """``rectangle`` (width × depth), ``tube`` (outer/inner diameter) or ``solid`` round."""
    width: Positive | None = None
    """Rectangle width along the chain's tangent direction [m]."""
    depth: Positive | None = None
    """Rectangle depth along the chain's radial direction [m]."""
    outer_diameter: Positive | None = None
    """Tube / solid diameter [m]."""
    inner_diameter: NonNegative = 0.0
    """Tube inner diameter [m]."""

    @model_validator(mode="after")
    def _check(self) -> SectionSpec:
        _check_section_size(
            "",
            width=self.width,
            depth=self.depth,
            outer_diameter=self.outer_diameter,
            inner_diameter=self.inner_diameter,
        )
        if self.shape == "rectangle" and (self.width is None or self.depth is None):
            raise ValueError("a rectangle section needs width and depth")
        if self.shape in ("tube", "solid") and self.outer_diameter is None:
            raise ValueError(f"a {self.shape} section needs outer_diameter")
        if (
            self.shape == "tube"
            and self.outer_diameter is not None
            and self.inner_diameter >= self.outer_diameter
        ):
            raise ValueError("tube inner_diameter must be < outer_diameter")
        return self


class Column(SectionSpec):
    """The member carrying one chain's revolute joint (column, post or radial stage).

    Its cross-section is given by the :class:`SectionSpec` fields (``shape``, ``width``,
    ``depth`` or ``outer_diameter``, ``inner_diameter``).
    """

    material: str = "steel"
    """Key into ``[materials]``."""
    height: Positive
    """Length of the member from its foot [m]: the height of its top for a ``vertical``
    member, its radial length for a ``radial`` arm."""
    orientation: Literal["vertical", "radial"] = "vertical"
    """``vertical``: a column/post/pedestal standing on its rail carriage under the revolute;
    ``radial``: a horizontal arm at the revolute's height, from a hub at ``foot_radius``
    from the base axis (default 0: on the axis) outwards, carrying the revolute's slide
    (the first member of an arm-type chain, thesis section 3.3.2)."""
    foot_radius: NonNegative | None = None
    """Radius of the foot of a ``radial`` arm (its hub bearing) [m] (default 0); not used by
    a ``vertical`` member, whose foot is under the revolute."""
    mass: NonNegative = 0.0
    """Extra lumped mass at the top (actuator, motor) [kg]."""

    @model_serializer(mode="wrap")
    def _dump(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        return _omit_defaults(handler(self), {"orientation": "vertical"})


class Kinematics(ModelBase):
    """Chain geometry of a 3×PPRS machine (thesis ch. 2.2.1, ch. 3.2.1).

    Chain i: a carriage on a circular rail at angle ``chain_angles_deg[i] + θ_i`` (θ_i the
    first actuated joint), a linear slide (``vertical`` or ``radial``, value q_i), a
    revolute joint with its axis tangent to the rail, a link of length L, and a spherical
    joint at the platform point ``platform_radius (cos γ_i, sin γ_i, 0)``.
    """

    slide: Literal["vertical", "radial", "strut"]
    """The second actuated joint: a prismatic slide ``vertical`` or ``radial`` in the
    carriage frame (carrying the revolute, then a link of fixed length), or ``strut``: the
    revolute sits on the carriage and the link itself is an actuated telescopic strut of
    length ``link.length + q`` (a prismatic coupling from the base to the platform)."""
    rail: Literal["circular", "swivel"] = "circular"
    """First joint: carriage on a circular rail about the base centre, or a swivel of the
    column/post about its own vertical axis (turning the revolute axis by θ_i)."""
    link_elevation_range_deg: tuple[Real, Real] = (-89.0, 89.0)
    """Allowed link elevation φ_i above the inward horizontal [deg] (working-mode check)."""
    chain_angles_deg: list[Real]
    """Nominal rail angle of each chain [deg]."""
    platform_angles_deg: list[Real]
    """Angle γ_i of each spherical joint on the platform [deg]."""
    revolute_radius: Positive | None = None
    """Radial position of the revolute centre at q = 0 [m] (default base_radius)."""
    revolute_height: Real = 0.0
    """Height of the revolute centre at q = 0 [m]."""
    branch: Literal[1, -1] = 1
    """Working mode: +1 puts the revolute further along the slide than the link's far end."""
    tool_direction: Literal["up", "down"] = "down"
    """Tool axis along +z or -z of the platform; the tool tip is ``tool_length`` away."""
    theta_range_deg: tuple[Real, Real] = (-60.0, 60.0)
    """Range of the circular-rail joints [deg]."""
    slide_range: tuple[Real, Real]
    """Range of the linear-slide joints [m]."""
    home_pose: list[Real]
    """Reference tool-tip pose (x, y, z [m], a, b, c [deg]) for the FK iteration."""
    independent_pose: list[Literal["x", "y", "z", "a", "b", "c"]]
    """Pose coordinates the machine is used with."""
    redundant_pose: list[Literal["x", "y", "z", "a", "b", "c"]] = Field(default_factory=list)
    """Redundant pose coordinates (the roll c about the tool axis for 5-axis use)."""
    adjustable_radius: bool = False
    """Joint-value configurations also set the radial position of each revolute so that
    the platform stays level (prototype II: "the radial position of the posts can be
    adjusted in order to obtain a specific configuration", thesis ch. 3.2.1)."""

    @model_validator(mode="after")
    def _check(self) -> Kinematics:
        if len(self.home_pose) != 6:
            raise ValueError(f"kinematics.home_pose must have 6 values, got {len(self.home_pose)}")
        for name, rng in (
            ("theta_range_deg", self.theta_range_deg),
            ("slide_range", self.slide_range),
        ):
            if not rng[0] < rng[1]:
                raise ValueError(f"kinematics.{name} must be (lo, hi) with lo < hi, got {rng!r}")
        return self


class Configuration(ModelBase):
    """A named configuration: actuated joint values, or a tool-tip pose."""

    name: str
    slide: list[Real] | None = None
    """Linear-slide values q_i [m]."""
    theta_deg: list[Real] | None = None
    """Circular-rail offsets θ_i [deg]."""
    pose: list[Real] | None = None
    """Tool-tip pose (x, y, z [m], a, b, c [deg]) instead of joint values."""
    note: str = ""

    @model_validator(mode="after")
    def _check(self) -> Configuration:
        joints = self.slide is not None or self.theta_deg is not None
        if joints == (self.pose is not None):
            raise ValueError(f"configuration {self.name!r} needs either slide + theta_deg or pose")
        if joints and (self.slide is None or self.theta_deg is None):
            raise ValueError(f"configuration {self.name!r} needs both slide and theta_deg")
        if self.pose is not None and len(self.pose) != 6:
            raise ValueError(f"configuration {self.name!r}: pose must have 6 values")
        return self


class Structure(ModelBase):
    """Members, lumped bodies and joint stiffnesses for the machine FE model."""

    columns: Annotated[list[Column], Field(min_length=1)]
    """One member per chain (or one for all)."""
    carriage_mass: NonNegative | None = None
    """Mass of each rail carriage (circular actuator) [kg] (default masses.circular_actuator)."""
    housing_mass: NonNegative | None = None
    """Mass of each slide carriage / revolute housing [kg] (default masses.vertical_actuator)."""
    rail_stiffness: Positive = 5.0e7
    """Translational stiffness of each rail carriage to the base, every direction [N/m];
    finite (``inf`` is rejected: the FE supports are springs, a rigid rail is not modelled;
    use a large value)."""
    rail_rotational_stiffness: Positive = 1.0e5
    """Rotational stiffness of each rail carriage to the base [N m/rad]; finite."""
    rail_stiffness_end_ratio: Positive = 1.0
    """Support stiffness of a rail carriage at the ends of its travel relative to mid-travel
    [-]: both rail stiffnesses are scaled by ``1 + (ratio - 1) (θ_i / θ_max)²`` with
    ``θ_max`` the larger |bound| of ``theta_range_deg``.  1 (default): a rail of uniform
    stiffness, whose machine is rotationally symmetric about the base axis.  A value below
    1 models a curvilinear rail segment that is stiffest where it is bolted (mid-arc) and
    softer towards its ends — a base-fixed asymmetry that makes the natural frequencies
    depend on the roll (thesis section 3.3.3)."""
    servo_stiffness: Positive | None = None
    """Stiffness of the actuated linear slide along its axis [N/m], finite; None = locked
    (``inf`` is rejected: None already means rigid)."""
    revolute_stiffness: Positive | None = None
    """Stiffness of the revolute and spherical bearings, translations [N/m], finite;
    None = rigid (``inf`` is rejected: None already means rigid)."""
    platform_inertia: tuple[NonNegative, NonNegative, NonNegative] | None = None
    """Inertia of platform + spindle about its centre in the platform frame [kg m^2]
    (default: a disc of ``platform_radius`` and ``platform_thickness``)."""
    link_elements: Annotated[int, Field(ge=1, le=64)] = 8
    """Beam elements per link."""
    column_elements: Annotated[int, Field(ge=1, le=64)] = 6
    """Beam elements per column."""

    @model_serializer(mode="wrap")
    def _dump(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        return _omit_defaults(handler(self), {"rail_stiffness_end_ratio": 1.0})


class PKMModel(ModelBase):
    """A parallel kinematic machine of the 3×PPRS family with flexible links."""

    kind: Literal["pkm"]
    name: str
    description: str = ""
    architecture: Literal["3-PPRS", "3xPPRS", "Eclipse", "Alizade", "Glozman-Shoham"] = "3-PPRS"
    """Architecture name (thesis section 3.3.2: the proposed 3xPPRS and three 6-dof
    machines compared with it); the chain layout itself is ``[kinematics]``."""
    n_chains: Annotated[int, Field(ge=1, le=12)] = 3
    materials: dict[str, MaterialSpec]
    link: TubeSection
    geometry: Geometry
    masses: Masses
    damping: Damping = Damping()
    kinematics: Kinematics | None = None
    structure: Structure | None = None
    configurations: list[Configuration] = Field(default_factory=list)

    @model_validator(mode="after")
    def _check_material(self) -> PKMModel:
        if self.link.material not in self.materials:
            raise ValueError(
                f"link.material must name a table in [materials] "
                f"({', '.join(self.materials) or 'none defined'}), "
                f"got {self.link.material!r}"
            )
        n = self.n_chains
        if self.kinematics is not None:
            for key in ("chain_angles_deg", "platform_angles_deg"):
                if len(getattr(self.kinematics, key)) != n:
                    raise ValueError(f"kinematics.{key} must have n_chains = {n} values")
        if self.structure is not None:
            if len(self.structure.columns) not in (1, n):
                raise ValueError(f"structure.columns must have 1 or n_chains = {n} entries")
            for col in self.structure.columns:
                if col.material not in self.materials:
                    raise ValueError(
                        f"structure.columns material must name a table in [materials], "
                        f"got {col.material!r}"
                    )
        names = [c.name for c in self.configurations]
        if len(set(names)) != len(names):
            raise ValueError("configuration names must be unique")
        for c in self.configurations:
            for key in ("slide", "theta_deg"):
                v = getattr(c, key)
                if v is not None and len(v) != n:
                    raise ValueError(
                        f"configuration {c.name!r}: {key} must have n_chains = {n} values"
                    )
        return self

    def configuration(self, name: str) -> Configuration:
        """The named configuration (case-insensitive)."""
        for c in self.configurations:
            if c.name.lower() == name.lower():
                return c
        from flexpkm.errors import ConfigurationError

        raise ConfigurationError(
            f"unknown configuration {name!r}; model {self.name!r} has "
            f"{', '.join(c.name for c in self.configurations) or 'none'}"
        )

    @property
    def link_material(self) -> MaterialSpec:
        """Material (model-file entry) of the links."""
        return self.materials[self.link.material]

    @property
    def link_mass(self) -> float:
        """Mass of one link m_link = rho A L [kg]."""
        return self.link_material.density * self.link.area * self.link.length

    def platform_principal_inertia(self, mass: float | None = None) -> tuple[float, float, float]:
        """Principal inertia of platform + spindle about its centre, platform frame [kg m^2].

        ``structure.platform_inertia`` when the model gives it; else a solid disc of
        ``geometry.platform_radius`` r and ``geometry.platform_thickness`` t with ``mass``
        m [kg] (default ``masses.platform_spindle``): m (3 r^2 + t^2) / 12 about x and y,
        m r^2 / 2 about z (Hibbeler, *Engineering Mechanics: Dynamics*, 14th ed., inside
        back cover: thin disc and cylinder).
        """
        st = self.structure
        if st is not None and st.platform_inertia is not None:
            jx, jy, jz = st.platform_inertia
            return float(jx), float(jy), float(jz)
        m = self.masses.platform_spindle if mass is None else float(mass)
        r, t = self.geometry.platform_radius, self.geometry.platform_thickness
        j = m * (3 * r * r + t * t) / 12.0
        return j, j, m * r * r / 2.0

    @property
    def mass_ratio(self) -> float:
        """Mass ratio r = m_platform_spindle / (n m_link) (thesis section 2.1.4)."""
        return self.masses.platform_spindle / (self.n_chains * self.link_mass)
