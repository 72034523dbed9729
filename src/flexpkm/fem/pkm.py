"""Whole-machine frame model of a 3×PPRS PKM in one configuration.

:func:`machine_frame` turns a PKM model file and a configuration into a
:class:`flexpkm.fem.Frame`: per chain a rail carriage on springs to the base (lumped
carriage mass), a column/post/pedestal beam, the slide carriage and revolute housing as a
lumped mass, the revolute joint (one rotation released about the rail tangent), the link
as a subdivided tube beam, and the spherical joint (three rotations released) onto the
platform, a rigid body (platform + spindle) with the tool tip as output point ``"tcp"``.
Actuated slides are locked or carry a servo stiffness; bearings are rigid or carry a
translational stiffness.

Element groups (for modal energy bookkeeping): ``link1..n``, ``column1..n``,
``carriage``, ``housing``, ``platform``, ``joints``, ``supports``.

References
----------
Thesis ch. 2.2.1 (Fig. 2.3, Table 2.2 masses), ch. 3.2.2 (ANSYS whole-machine models:
rolling and bolted interfaces), ch. 6.2 (joint compliance).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_choice, check_int, describe, readonly
from flexpkm.errors import ConfigurationError, InputError
from flexpkm.fem.frame import Element, Frame, Joint, OutputPoint, PointMass, RigidLink, Support
from flexpkm.fem.sections import Material, Section, circular_tube, rectangle, solid_circle
from flexpkm.kinematics.pose import rotation
from flexpkm.kinematics.pprs import (
    ResolvedConfiguration,
    configuration_or_first,
    machine_from_model,
)
from flexpkm.models.pkm import Column, PKMModel, SectionSpec, Structure

Array = NDArray[np.float64]

__all__ = ["MachineFrame", "link_mass_ratio_model", "machine_frame"]


@dataclass(frozen=True)
class MachineFrame:
    """A PKM frame model with its configuration.

    Attributes
    ----------
    frame : Frame
        The frame (node names ``F<i>`` column foot, ``H<i>`` housing, ``B<i>`` link start at
        the revolute, ``S<i>`` link end at the spherical joint, ``C`` platform centre,
        ``tcp`` tool tip).
    configuration : ResolvedConfiguration
        Pose and joint values.
    model : PKMModel
        The model it came from.
    link_groups : tuple of str
        Element groups of the links (``link1``...).
    in_plane : (3, n_chains) array
        Unit in-plane transverse direction of each link (in the plane of link and
        column, normal to the link).
    out_of_plane : (3, n_chains) array
        Unit out-of-plane direction of each link (the revolute axis).
    """

    frame: Frame
    configuration: ResolvedConfiguration
    model: PKMModel
    link_groups: tuple[str, ...]
    in_plane: Array
    out_of_plane: Array

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "model": self.model.name,
            "configuration": self.configuration.to_dict(),
            "n_nodes": self.frame.n_nodes,
            "n_elements": len(self.frame.elements),
            "total_mass_kg": self.frame.total_mass,
        }


def _material(model: PKMModel, key: str) -> Material:
    m = model.materials[key]
    return Material(m.youngs_modulus, m.density, m.poisson_ratio, name=key)


def _section(spec: SectionSpec) -> Section:
    if spec.shape == "rectangle":
        assert spec.width is not None and spec.depth is not None  # schema-validated
        return rectangle(spec.depth, spec.width)  # local y = radial (depth), z = tangent
    assert spec.outer_diameter is not None  # schema-validated
    if spec.shape == "tube":
        return circular_tube(spec.outer_diameter, spec.inner_diameter)
    return solid_circle(spec.outer_diameter)


def _rail_springs(st: Structure, model: PKMModel, q: Array) -> dict[str, float]:
    """Springs of a rail carriage (or hub bearing) to the base at rail offset ``q[0]``."""
    k_t, k_r = st.rail_stiffness, st.rail_rotational_stiffness
    if st.rail_stiffness_end_ratio != 1.0:  # position-dependent rail support
        kin = model.kinematics
        assert kin is not None  # machine_from_model needed it
        th_max = math.radians(max(abs(v) for v in kin.theta_range_deg))
        scale = 1.0 + (st.rail_stiffness_end_ratio - 1.0) * (float(q[0]) / th_max) ** 2
        k_t, k_r = k_t * scale, k_r * scale
    return {"ux": k_t, "uy": k_t, "uz": k_t, "rx": k_r, "ry": k_r, "rz": k_r}


def _servo(
    st: Structure,
    H: str,
    i: int,
    Bp: Array,
    axis: Array,
    node: Callable[[str, Array], str],
    joints_: list[Joint],
) -> str:
    """The housing node: ``H`` itself (locked slide) or a node on a servo spring along ``axis``."""
    if st.servo_stiffness is None:
        return H
    hnode = node(f"Hs{i + 1}", Bp)
    slide_axis = axis / np.linalg.norm(axis)
    joints_.append(
        Joint(
            H, hnode, "prismatic", slide_axis, stiffness=st.servo_stiffness, name=f"slide {i + 1}"
        )
    )
    return hnode


def _radial_arm(
    i: int,
    col: Column,
    Bp: Array,
    H: str,
    n_col: int,
    theory: str,
    model: PKMModel,
    node: Callable[[str, Array], str],
    elements: list[Element],
) -> tuple[str, str]:
    """A horizontal radial arm from its hub through the revolute slide at ``Bp`` (node ``H``)
    to its tip; appends its beam elements and returns the hub and the tip node."""
    rho = float(np.hypot(Bp[0], Bp[1]))
    r0 = col.foot_radius or 0.0
    if not r0 - 1e-9 <= rho <= r0 + col.height + 1e-9:
        raise ConfigurationError(
            f"chain {i + 1}: revolute at radius {rho:.4g} m lies outside its arm "
            f"({r0:.4g}..{r0 + col.height:.4g} m)"
        )
    u = np.array([Bp[0] / rho, Bp[1] / rho, 0.0])
    F = node(f"F{i + 1}", np.array([r0 * u[0], r0 * u[1], Bp[2]]))
    cmat = _material(model, col.material)
    csec = _section(col)
    up = np.array([0.0, 0.0, 1.0])  # local y of the arm: vertical (the section's depth)
    inner = max(1, round(n_col * (rho - r0) / col.height))
    elements.append(
        Element((F, H), csec, cmat, up, inner, f"column{i + 1}", theory, f"arm {i + 1}")
    )
    T = H
    if r0 + col.height - rho > 1e-9:
        tip = (r0 + col.height) * u
        T = node(f"T{i + 1}", np.array([tip[0], tip[1], Bp[2]]))
        elements.append(
            Element(
                (H, T),
                csec,
                cmat,
                up,
                max(1, n_col - inner),
                f"column{i + 1}",
                theory,
                f"arm {i + 1} tip",
            )
        )
    return F, T


def machine_frame(
    model: PKMModel,
    config: str | ResolvedConfiguration | None = None,
    *,
    joints: ArrayLike | None = None,
    pose: ArrayLike | None = None,
    theory: str = "timoshenko",
    tcp_dofs: int = 3,
    link_elements: int | None = None,
    column_elements: int | None = None,
    rigid_columns: bool = False,
) -> MachineFrame:
    """Frame model of a PKM in a configuration.

    Parameters
    ----------
    model : PKMModel
        A PKM model with ``[kinematics]`` and ``[structure]`` tables.
    config : str or ResolvedConfiguration, optional
        Named configuration (thesis Tables 3.1, 3.2) or an already solved one.  With none
        of ``config``, ``joints``, ``pose``: the first configuration of the model.
    joints : (2 n_chains,) array_like, optional
        Actuated joints ``(θ_1 [rad], q_1 [m], θ_2, q_2, ...)`` instead of ``config``.
    pose : array_like, optional
        Tool-tip pose ``(x, y, z [m], a, b, c [rad])`` instead of ``config``; ``(x, y, z)``
        [m] for a 3-axis machine (orientation of the home pose), see
        :func:`~flexpkm.kinematics.resolve_configuration`.
    theory : {"timoshenko", "euler-bernoulli"}
        Beam theory of the links and columns.
    tcp_dofs : {3, 6}
        Degrees of freedom of the tool-tip output point (translations, or with rotations).
    link_elements, column_elements : int, optional
        Beam elements per link / column (default the model's ``[structure]`` mesh).
    rigid_columns : bool
        Clamp every revolute housing to the ground: links + platform only, the boundary
        conditions the shape functions of ch. 2.2.2 assume.

    Returns
    -------
    MachineFrame

    Raises
    ------
    InputError
        More than one of ``config``, ``joints``, ``pose``; a bad mesh or theory.
    ConfigurationError
        Unreachable or singular configuration; revolute above its column top.

    References
    ----------
    Thesis ch. 2.2.1 (Fig. 2.3, Table 2.2), ch. 3.2.2.
    """
    if not isinstance(model, PKMModel):
        raise InputError(f"model must be a PKMModel, got {type(model).__name__}")
    st = model.structure
    if st is None:
        raise ConfigurationError(f"model {model.name!r} has no [structure] table")
    theory = check_choice("theory", theory, ("timoshenko", "euler-bernoulli"))
    if tcp_dofs not in (3, 6) or isinstance(tcp_dofs, bool):
        raise InputError(f"tcp_dofs must be 3 or 6, got {tcp_dofs!r}")
    n_link = check_int("link_elements", link_elements or st.link_elements, lo=1)
    n_col = check_int("column_elements", column_elements or st.column_elements, lo=1)
    cfg = configuration_or_first(model, config, joints=joints, pose=pose)
    machine = machine_from_model(model, revolute_radii=cfg.revolute_radii)
    state = cfg.state
    n = model.n_chains

    names: list[str] = []
    coords: list[Array] = []

    def node(name: str, x: Array) -> str:
        names.append(name)
        coords.append(np.asarray(x, float))
        return name

    link_mat = _material(model, model.link.material)
    link_sec = circular_tube(model.link.outer_diameter, model.link.inner_diameter)
    carriage_mass = model.masses.circular_actuator if st.carriage_mass is None else st.carriage_mass
    housing_mass = model.masses.vertical_actuator if st.housing_mass is None else st.housing_mass
    elements: list[Element] = []
    masses: list[PointMass] = []
    joints_: list[Joint] = []
    supports: list[Support] = []
    links: list[RigidLink] = []
    inp = np.empty((3, n))
    outp = np.empty((3, n))
    bearing = (
        None
        if st.revolute_stiffness is None
        else {"ux": st.revolute_stiffness, "uy": st.revolute_stiffness, "uz": st.revolute_stiffness}
    )

    C = state.pose[:3] + rotation(*state.pose[3:]) @ machine.platform_centre
    node("C", C)
    node("tcp", state.pose[:3])
    for i, (ch, q) in enumerate(zip(machine.chains, state.joints, strict=True)):
        pts, axes, tip = ch.frames(q)
        # the passive revolute and the actuated slide (joints 2 and 1 of a PPRS chain;
        # 1 and 2 of a strut chain, whose slide is the link itself)
        k_rev = next(k for k, j in enumerate(ch.joints) if j.kind == "R" and not j.actuated)
        k_slide = next(k for k, j in enumerate(ch.joints) if j.kind == "P" and j.actuated)
        Bp = pts[k_rev]  # revolute centre
        a_rev = axes[k_rev] / np.linalg.norm(axes[k_rev])
        col = st.columns[i] if len(st.columns) == n else st.columns[0]
        if col.orientation == "vertical" and (Bp[2] > col.height + 1e-9 or Bp[2] < -1e-9):
            raise ConfigurationError(
                f"chain {i + 1}: revolute height {Bp[2]:.4g} m lies outside its column "
                f"(0..{col.height:.4g} m)"
            )
        H = node(f"H{i + 1}", Bp)
        B = node(f"B{i + 1}", Bp)
        S = node(f"S{i + 1}", tip)
        hnode = H
        if rigid_columns:
            supports.append(Support(H, "all"))
        elif col.orientation == "radial":
            F, top = _radial_arm(i, col, Bp, H, n_col, theory, model, node, elements)
            if col.mass:
                masses.append(PointMass(top, col.mass, group="housing", name=f"arm {i + 1}"))
            supports.append(Support(F, "all", stiffness=_rail_springs(st, model, q)))
            if carriage_mass:
                masses.append(PointMass(F, carriage_mass, group="carriage", name=f"hub {i + 1}"))
            hnode = _servo(st, H, i, Bp, axes[k_slide], node, joints_)
        else:
            foot = np.array([Bp[0], Bp[1], 0.0])
            radial = foot / max(float(np.linalg.norm(foot)), 1e-300)
            F = node(f"F{i + 1}", foot)
            cmat = _material(model, col.material)
            csec = _section(col)
            hb = float(Bp[2])
            lower = max(1, round(n_col * hb / col.height)) if hb > 1e-9 else 0
            if lower:  # column: foot -> housing (-> top)
                elements.append(
                    Element(
                        (F, H),
                        csec,
                        cmat,
                        radial,
                        lower,
                        f"column{i + 1}",
                        theory,
                        f"column {i + 1}",
                    )
                )
            else:
                links.append(RigidLink(F, H, f"column {i + 1} foot"))
            top = H
            if col.height - hb > 1e-9:
                top = node(f"T{i + 1}", np.array([foot[0], foot[1], col.height]))
                elements.append(
                    Element(
                        (H, top),
                        csec,
                        cmat,
                        radial,
                        max(1, n_col - lower),
                        f"column{i + 1}",
                        theory,
                        f"column {i + 1} top",
                    )
                )
            if col.mass:
                masses.append(PointMass(top, col.mass, group="housing", name=f"column {i + 1}"))
            supports.append(Support(F, "all", stiffness=_rail_springs(st, model, q)))
            if carriage_mass:
                masses.append(
                    PointMass(F, carriage_mass, group="carriage", name=f"carriage {i + 1}")
                )
            hnode = _servo(st, H, i, Bp, axes[k_slide], node, joints_)
        if housing_mass:
            masses.append(PointMass(hnode, housing_mass, group="housing", name=f"housing {i + 1}"))
        e_link = (tip - Bp) / np.linalg.norm(tip - Bp)
        joints_.append(
            Joint(
                hnode,
                B,
                "revolute",
                a_rev,
                e_link,
                stiffness=None if bearing is None else {**bearing, "rx": 0.0},
                released=("ux", "uy", "uz", "rx") if bearing else None,
                name=f"revolute {i + 1}",
            )
        )
        elements.append(
            Element(
                (B, S), link_sec, link_mat, a_rev, n_link, f"link{i + 1}", theory, f"link {i + 1}"
            )
        )
        joints_.append(
            Joint(
                "C",
                S,
                "spherical",
                e_link,
                a_rev,
                stiffness=None if bearing is None else {**bearing, "rx": 0.0, "ry": 0.0, "rz": 0.0},
                released=("ux", "uy", "uz", "rx", "ry", "rz") if bearing else None,
                name=f"spherical {i + 1}",
            )
        )
        outp[:, i] = a_rev
        v = np.cross(a_rev, e_link)
        inp[:, i] = v / np.linalg.norm(v)
    # platform + spindle rigid body
    R = rotation(*state.pose[3:])
    mp = model.masses.platform_spindle
    Jl = np.diag(model.platform_principal_inertia(mp))
    masses.append(PointMass("C", mp, R @ Jl @ R.T, group="platform", name="platform + spindle"))
    links.append(RigidLink("C", "tcp", "tool"))
    frame = Frame(
        nodes=np.column_stack(coords),
        elements=tuple(elements),
        point_masses=tuple(masses),
        rigid_links=tuple(links),
        joints=tuple(joints_),
        supports=tuple(supports),
        outputs=(OutputPoint("tcp", "tcp", int(tcp_dofs)),),
        node_names=tuple(names),
        zeta=model.damping.zeta
        if isinstance(model.damping.zeta, float)
        else tuple(model.damping.zeta),
        name=f"{model.name} {cfg.name}",
    )
    return MachineFrame(
        frame=frame,
        configuration=cfg,
        model=model,
        link_groups=tuple(f"link{i + 1}" for i in range(n)),
        in_plane=readonly(inp),
        out_of_plane=readonly(outp),
    )


def link_mass_ratio_model(model: PKMModel, mass_ratio: float) -> PKMModel:
    """A copy of ``model`` whose platform + spindle mass gives ``mass_ratio``.

    ``m_platform = r n m_link`` (thesis section 2.1.4, eq. 2.42).
    """
    r = float(mass_ratio)
    if not math.isfinite(r) or r < 0:
        raise InputError(f"mass_ratio must be >= 0, got {describe(mass_ratio)}")
    masses = model.masses.model_copy(
        update={"platform_spindle": r * model.n_chains * model.link_mass}
    )
    return model.model_copy(update={"masses": masses})
