"""The 3×PPRS family as data: build a :class:`ParallelMachine` from a PKM model file.

Chain i (thesis Fig. 2.3 for the mMT, Figs 3.5–3.6 for prototypes II/III):

1. ``theta`` — actuated revolute about the base z-axis: the carriage on the circular rail
   at the nominal angle ``chain_angles_deg[i]`` (θ_i is the offset from it);
2. ``q`` — actuated linear slide, vertical (mMT, prototype II: the revolute height above
   the base) or radial (prototype III: offset from the home radius);
3. ``phi`` — passive revolute, axis tangent to the rail (+y of the carriage frame); φ is
   the elevation of the link above the inward horizontal;
4. the link (length L) to the spherical-joint centre on the platform.

The inverse kinematics of such a chain is closed-form (:func:`pprs_chain_ik`, registered
for every chain :func:`is_pprs_chain` accepts).  Degrees appear only where the model file
gives them (``*_deg`` fields, the ``pose`` of a configuration and ``home_pose``); they are
converted here, once, and every signature takes radians.

References
----------
Thesis ch. 2.2.1 (Fig. 2.3, Tables 2.1–2.2), ch. 3.2.1 (Figs 3.5–3.6, Tables 3.1–3.2);
``shared/parameters.md`` (mMT inverse kinematics).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import describe, readonly
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.kinematics.chain import Chain, Joint, rot_z
from flexpkm.kinematics.closed_form import ClosedFormIK, register_closed_form
from flexpkm.kinematics.forward import forward_kinematics
from flexpkm.kinematics.inverse import inverse_kinematics
from flexpkm.kinematics.machine import JointState, ParallelMachine
from flexpkm.kinematics.pose import (
    float_array,
    pose_from_degrees,
    pose_to_dict,
    wrap_angle,
)
from flexpkm.models.pkm import Kinematics, PKMModel

Array = NDArray[np.float64]


#: Largest |length| [m] of a PPRS machine's geometry accepted by :func:`machine_from_model`.
#: The loop-closure and inverse-kinematics Newton solves stop at an absolute residual of
#: 1e-13 m, which double precision resolves only for lengths up to ~1e3 m; far beyond it the
#: squared lengths overflow and the Jacobians are not finite.  Machine tools are metres.
MAX_LENGTH = 1.0e3


def is_pprs_chain(ch: Chain) -> bool:
    """Whether ``ch`` is a PPRS chain of the closed form :func:`pprs_chain_ik` solves.

    The pattern: a revolute about the base z-axis through the origin, a prismatic joint
    in the carriage's xz-plane, a revolute about ±y and a tip in the xz-plane.

    References
    ----------
    Thesis Fig. 2.3 (mMT chain), Figs 3.5–3.6 (prototype III).
    """
    if ch.n_joints != 3:
        return False
    j1, j2, j3 = ch.joints
    return (
        j1.kind == "R"
        and np.allclose(j1.axis, [0, 0, 1])
        and np.allclose(j1.origin, 0.0)
        and j2.kind == "P"
        and abs(j2.axis[1]) < 1e-12
        and abs(j2.origin[1]) < 1e-12
        and j3.kind == "R"
        and np.allclose(np.abs(j3.axis), [0, 1, 0])
        and abs(j3.origin[1]) < 1e-12
        and abs(ch.tip[1]) < 1e-12
    )


def _carriage_plane(ch: Chain, target: Array) -> tuple[float, Array]:
    """Rail angle θ that turns the carriage frame to the vertical plane through ``target``,
    and ``target`` in that frame (its y-coordinate is 0).

    Raises
    ------
    ConfigurationError
        ``target`` on the rail axis (θ undefined).
    """
    s0 = rot_z(-ch.base_angle) @ target
    rho = math.hypot(s0[0], s0[1])
    if rho < 1e-9:
        raise ConfigurationError(
            f"{ch.name}: the platform joint lies on the rail axis (singular, rail angle undefined)"
        )
    theta = math.atan2(s0[1], s0[0])
    return theta, rot_z(-theta) @ s0  # carriage frame, y = 0


def pprs_chain_ik(ch: Chain, target: Array, branch: int) -> Array:
    """Closed-form joints ``(θ, q, φ)`` [rad, m, rad] that put the tip of ``ch`` at ``target``.

    θ turns the carriage frame to the vertical plane through ``target``; in that plane the
    link end lies at distance ``w⊥`` from the slide line, so ``q = w·u + branch √(L² − w⊥²)``
    along the slide direction ``u``; φ is the angle from the link's rest direction to
    the link.

    Parameters
    ----------
    ch : Chain
        A chain :func:`is_pprs_chain` accepts.
    target : (3,) array
        World position of the chain tip [m].
    branch : {1, -1}
        Working mode (:attr:`ParallelMachine.branch`).

    Raises
    ------
    ConfigurationError
        ``target`` on the rail axis (θ undefined) or farther than the link reaches.

    References
    ----------
    ``shared/parameters.md`` (mMT closed form θ_i, ρ_i, z_i); thesis ch. 2.2.1.
    """
    _, j2, j3 = ch.joints
    theta, sp = _carriage_plane(ch, target)
    u = j2.axis[[0, 2]]
    b0 = (j2.origin + j3.origin)[[0, 2]]
    w = sp[[0, 2]] - b0
    # the tip in the link frame: L along a direction in the xz-plane
    L = float(np.linalg.norm(ch.tip))
    wu = float(w @ u)
    w_perp = float(np.linalg.norm(w - wu * u))  # distance of the link end from the slide line
    if not w_perp <= L:
        raise ConfigurationError(
            f"{ch.name}: pose unreachable (link length {L:.6g} m too short by {w_perp - L:.3g} m)"
        )
    disc = (L - w_perp) * (L + w_perp)
    q = wu + branch * math.sqrt(disc)
    d = (w - q * u) / L  # unit link direction (x, z) in the carriage frame
    r = ch.tip[[0, 2]] / L
    # rotation about the revolute axis (±y): angle from r to d
    sign = 1.0 if j3.axis[1] > 0 else -1.0
    sin_phi = sign * (r[1] * d[0] - r[0] * d[1])
    cos_phi = float(r @ d)
    phi = math.atan2(sin_phi, cos_phi)
    return np.array([theta, q, phi])


PPRS = register_closed_form(ClosedFormIK("PPRS", is_pprs_chain, pprs_chain_ik))


def is_rrps_chain(ch: Chain) -> bool:
    """Whether ``ch`` is a strut chain of the closed form :func:`rrps_chain_ik` solves.

    The pattern: a revolute about the base z-axis through the origin, a revolute about ±y
    in the carriage's xz-plane, a prismatic joint at that revolute along the rest
    direction of the tip, and a tip in the xz-plane (an actuated telescopic strut).

    References
    ----------
    Thesis section 3.3.2 (the Alizade chains: a prismatic coupling from base to platform).
    """
    if ch.n_joints != 3:
        return False
    j1, j2, j3 = ch.joints
    if not (
        j1.kind == "R"
        and np.allclose(j1.axis, [0, 0, 1])
        and np.allclose(j1.origin, 0.0)
        and j2.kind == "R"
        and np.allclose(np.abs(j2.axis), [0, 1, 0])
        and abs(j2.origin[1]) < 1e-12
        and j3.kind == "P"
        and np.allclose(j3.origin, 0.0)
        and abs(ch.tip[1]) < 1e-12
    ):
        return False
    L = float(np.linalg.norm(ch.tip))
    return L > 0 and bool(np.allclose(j3.axis, ch.tip / L))


def rrps_chain_ik(ch: Chain, target: Array, branch: int) -> Array:
    """Closed-form joints ``(θ, φ, q)`` [rad, rad, m] of a strut chain reaching ``target``.

    θ turns the carriage to the vertical plane through ``target``; the strut then runs
    from the revolute to ``target``: ``q = branch |w| - L0`` with ``w`` the revolute-to-target
    vector and ``L0 = |tip|`` the strut length at ``q = 0``; φ turns the rest direction onto
    ``branch w``.

    Raises
    ------
    ConfigurationError
        ``target`` on the rail axis or on the revolute.

    References
    ----------
    Thesis section 3.3.2; Merlet (2006) ch. 4 (a prismatic leg's length is the distance of
    its joints).
    """
    _, j2, _ = ch.joints
    theta, sp = _carriage_plane(ch, target)
    w = sp[[0, 2]] - j2.origin[[0, 2]]
    n = float(np.linalg.norm(w))
    if n < 1e-12:
        raise ConfigurationError(f"{ch.name}: the platform joint lies on the strut's revolute")
    L0 = float(np.linalg.norm(ch.tip))
    q = branch * n - L0
    d = branch * w / n
    r = ch.tip[[0, 2]] / L0
    sign = 1.0 if j2.axis[1] > 0 else -1.0
    phi = math.atan2(sign * (r[1] * d[0] - r[0] * d[1]), float(r @ d))
    return np.array([theta, phi, q])


RRPS = register_closed_form(ClosedFormIK("RRPS strut", is_rrps_chain, rrps_chain_ik))


def _kin(model: PKMModel) -> Kinematics:
    if model.kinematics is None:
        raise ConfigurationError(
            f"model {model.name!r} has no [kinematics] table (needed for configurations)"
        )
    return model.kinematics


def machine_from_model(
    model: PKMModel, *, revolute_radii: ArrayLike | None = None
) -> ParallelMachine:
    """The kinematic description of a 3×PPRS model (chains, platform points, branch).

    Parameters
    ----------
    model : PKMModel
        A model with a ``[kinematics]`` table.
    revolute_radii : (n_chains,) array_like, optional
        Radial position of each revolute at q = 0 [m] (default ``revolute_radius``);
        set per configuration for machines with adjustable posts (prototype II).

    Returns
    -------
    ParallelMachine
        Actuated joints ``theta1, q1, theta2, q2, ...``; passive ``phi1, phi2, ...``.

    References
    ----------
    Thesis ch. 2.2.1 and 3.2.1.
    """
    kin = _kin(model)
    rb = kin.revolute_radius if kin.revolute_radius is not None else model.geometry.base_radius
    L = model.link.length
    for key, value in (
        ("link.length", L),
        ("kinematics.revolute_radius (or geometry.base_radius)", rb),
        ("kinematics.revolute_height", kin.revolute_height),
        ("geometry.platform_radius", model.geometry.platform_radius),
        ("geometry.tool_length", model.geometry.tool_length),
        ("kinematics.slide_range", max(abs(v) for v in kin.slide_range)),
    ):
        if not abs(value) <= MAX_LENGTH:
            raise InputError(
                f"{key} must be within +-{MAX_LENGTH:g} m for the kinematics (the Newton "
                f"tolerances are absolute, 1e-13 m; a larger machine is a typo), got {value:g}"
            )
    u = [0.0, 0.0, 1.0] if kin.slide == "vertical" else [1.0, 0.0, 0.0]
    th_lim = (math.radians(kin.theta_range_deg[0]), math.radians(kin.theta_range_deg[1]))
    slide_lim = (float(kin.slide_range[0]), float(kin.slide_range[1]))
    radii = (
        np.full(model.n_chains, rb) if revolute_radii is None else np.asarray(revolute_radii, float)
    )
    if radii.shape != (model.n_chains,) or not np.all(np.isfinite(radii)) or np.any(radii <= 0):
        raise InputError(
            f"revolute_radii must be {model.n_chains} positive radii, "
            f"got {describe(revolute_radii)}"
        )
    phi_lim = (
        math.radians(kin.link_elevation_range_deg[0]),
        math.radians(kin.link_elevation_range_deg[1]),
    )
    chains = []
    for i, ang in enumerate(kin.chain_angles_deg):
        rb = float(radii[i])
        if kin.rail == "circular":  # carriage on a rail about the base centre
            j1_origin, j3_origin = np.zeros(3), np.array([rb, 0.0, kin.revolute_height])
        else:  # swivel of the post about its own axis at radius rb
            j1_origin, j3_origin = (
                np.array([rb, 0.0, 0.0]),
                np.array([0.0, 0.0, kin.revolute_height]),
            )
        if kin.slide == "strut":  # revolute on the carriage, the link is the actuated strut
            joints = (
                Joint("theta", "R", np.array([0.0, 0.0, 1.0]), j1_origin, True, th_lim),
                Joint("phi", "R", np.array([0.0, 1.0, 0.0]), j3_origin, False, phi_lim),
                Joint("q", "P", np.array([-1.0, 0.0, 0.0]), np.zeros(3), True, slide_lim),
            )
        else:
            joints = (
                Joint("theta", "R", np.array([0.0, 0.0, 1.0]), j1_origin, True, th_lim),
                Joint("q", "P", np.array(u), np.zeros(3), True, slide_lim),
                Joint("phi", "R", np.array([0.0, 1.0, 0.0]), j3_origin, False, phi_lim),
            )
        chains.append(Chain(f"chain {i + 1}", math.radians(ang), joints, np.array([-L, 0.0, 0.0])))
    g = np.deg2rad(np.array(kin.platform_angles_deg))
    rp = model.geometry.platform_radius
    sign = -1.0 if kin.tool_direction == "down" else 1.0
    tool = np.array([0.0, 0.0, sign * model.geometry.tool_length])  # tool tip from centre
    pts = np.vstack([rp * np.cos(g), rp * np.sin(g), np.zeros_like(g)]) - tool[:, None]
    return ParallelMachine(
        name=model.name,
        chains=tuple(chains),
        platform_points=pts,
        platform_centre=-tool,
        branch=tuple(kin.branch for _ in chains),
        home=pose_from_degrees(kin.home_pose),
        independent=tuple(kin.independent_pose),
        redundant=tuple(kin.redundant_pose),
    )


def joints_vector(theta_deg: ArrayLike, slide: ArrayLike) -> Array:
    """Actuated joint vector ``(θ_1, q_1, θ_2, q_2, ...)`` [rad, m] from model-file lists.

    Parameters
    ----------
    theta_deg : (n_chains,) array_like
        Rail offsets θ_i [deg], as a configuration of a model file gives them.
    slide : (n_chains,) array_like
        Slide values q_i [m].
    """
    th = np.deg2rad(np.asarray(theta_deg, dtype=float))
    q = np.asarray(slide, dtype=float)
    if th.shape != q.shape or th.ndim != 1:
        raise InputError(
            f"theta_deg and slide must be lists of the same length, got {th.shape} and {q.shape}"
        )
    return np.column_stack([th, q]).ravel()


@dataclass(frozen=True)
class ResolvedConfiguration:
    """A configuration of a PKM model with its kinematic solution.

    Attributes
    ----------
    name : str
        Configuration name (``"Home"``, ``"AA"``, ``"joints"``, ``"pose"``).
    state : JointState
        Pose [m, rad], joint values [rad, m] and joint positions [m].
    revolute_radii : (n_chains,) array
        Radial position of each revolute at q = 0 [m]; the machine of this configuration
        is ``machine_from_model(model, revolute_radii=revolute_radii)``.
    """

    name: str
    state: JointState
    revolute_radii: Array

    @property
    def theta(self) -> Array:
        """Rail offsets θ_i [rad]."""
        return readonly(np.array(self.state.actuated[0::2]))

    @property
    def theta_deg(self) -> Array:
        """Rail offsets θ_i [deg] (for display)."""
        return readonly(np.rad2deg(self.state.actuated[0::2]))

    @property
    def slide(self) -> Array:
        """Slide values q_i [m]."""
        return readonly(np.array(self.state.actuated[1::2]))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (angles in degrees where named ``_deg``)."""
        pose = self.state.pose
        return {
            "name": self.name,
            "theta_deg": self.theta_deg.tolist(),
            "slide_m": self.slide.tolist(),
            "pose": pose_to_dict(pose),
            "link_elevation_deg": np.rad2deg(self.state.passive).tolist(),
            "revolute_radii_m": self.revolute_radii.tolist(),
        }


def resolve_configuration(
    model: PKMModel,
    config: str | None = None,
    *,
    joints: ArrayLike | None = None,
    pose: ArrayLike | None = None,
    branch: Sequence[int] | None = None,
) -> ResolvedConfiguration:
    """Solve a configuration given by name, by joint values or by a pose.

    Parameters
    ----------
    model : PKMModel
    config : str, optional
        A named configuration of the model (thesis Tables 3.1, 3.2).
    joints : (2 n_chains,) array_like, optional
        Actuated joints ``(θ_1 [rad], q_1 [m], θ_2, q_2, ...)``, in the order of
        ``machine_from_model(model).actuated_names``.
    pose : array_like, optional
        Tool-tip pose ``(x, y, z [m], a, b, c [rad])``; a 3-axis machine also takes
        ``(x, y, z)`` with the orientation of its home pose
        (:meth:`ParallelMachine.complete_pose`).  Coordinates the model does not list as
        independent must still be given (``c`` is the explicit roll angle).

    Exactly one of the three must be given.
    branch : sequence of int, optional
        Working mode per chain (+1/-1) for a ``pose`` (default the model's
        ``kinematics.branch``); see :func:`~flexpkm.kinematics.redundancy.ik_branches`.

    Returns
    -------
    ResolvedConfiguration

    Raises
    ------
    ConfigurationError
        Unknown name, unreachable pose, joint out of range, singular configuration.

    References
    ----------
    Thesis ch. 2.2.1 (mMT), ch. 3.2.1 (Tables 3.1–3.2, prototypes II and III).
    """
    given = sum(v is not None for v in (config, joints, pose))
    if given != 1:
        raise InputError("give exactly one of config, joints, pose")
    if branch is not None and pose is None:
        raise InputError("branch applies to a pose only (joints and named configurations fix it)")
    if config is not None and not isinstance(config, str):
        raise InputError(f"config must be a configuration name (str), got {config!r}")
    machine = machine_from_model(model)
    radii = np.array(
        [float(np.linalg.norm(ch.frames(np.zeros(3))[0][2][:2])) for ch in machine.chains]
    )
    if config is not None:
        c = model.configuration(config)
        if c.pose is not None:
            st = inverse_kinematics(machine, pose_from_degrees(c.pose))
            return ResolvedConfiguration(c.name, st, readonly(radii))
        qa = joints_vector(c.theta_deg or [], c.slide or [])
        name = c.name
    elif joints is not None:
        n = machine.n_actuated
        qa = float_array("joints", joints, f"{n} finite numbers")
        if qa.shape != (n,) or not np.all(np.isfinite(qa)):
            got = f"{qa.size} values" if qa.ndim == 1 else f"shape {qa.shape}"
            if qa.shape == (n,):
                got = "a value that is not finite"
            raise InputError(
                f"joints must be {n} finite values "
                f"({', '.join(machine.actuated_names[:4])}, ... [rad, m]), got {got}"
            )
        name = "joints"
    else:
        assert pose is not None  # exactly one of the three is given (checked above)
        if branch is not None:
            from flexpkm.kinematics.redundancy import with_branch

            machine = with_branch(machine, branch)
        st = inverse_kinematics(machine, machine.complete_pose(pose))
        return ResolvedConfiguration("pose", st, readonly(radii))
    if _kin(model).adjustable_radius:
        radii, x = _level_platform(model, machine, qa)
        machine = machine_from_model(model, revolute_radii=radii)
        st = inverse_kinematics(machine, x)
        if not np.allclose(st.actuated, qa, atol=1e-9):
            raise ConfigurationError(f"configuration {name!r}: no level-platform assembly found")
        return ResolvedConfiguration(name, st, readonly(radii))
    return ResolvedConfiguration(name, forward_kinematics(machine, qa), readonly(radii))


def configuration_or_first(
    model: PKMModel,
    config: str | ResolvedConfiguration | None = None,
    *,
    joints: ArrayLike | None = None,
    pose: ArrayLike | None = None,
) -> ResolvedConfiguration:
    """The configuration a model-level builder starts from.

    A solved configuration is returned as it is; a name, actuated joints or a pose are
    solved by :func:`resolve_configuration`; with none of them, the model's first named
    configuration.

    Parameters
    ----------
    model : PKMModel
    config : str or ResolvedConfiguration, optional
        A named configuration of the model, or one already solved.
    joints : (2 n_chains,) array_like, optional
        Actuated joints ``(θ_1 [rad], q_1 [m], ...)``.
    pose : array_like, optional
        Tool-tip pose ``(x, y, z [m], a, b, c [rad])`` (see :func:`resolve_configuration`).

    Returns
    -------
    ResolvedConfiguration

    Raises
    ------
    InputError
        More than one of ``config``, ``joints``, ``pose``.
    ConfigurationError
        A model without configurations; an unknown name, unreachable pose or singular
        configuration.

    References
    ----------
    Thesis ch. 2.2.1 (mMT), ch. 3.2.1 (Tables 3.1–3.2).
    """
    if sum(v is not None for v in (config, joints, pose)) > 1:
        raise InputError("give at most one of config, joints, pose")
    if isinstance(config, ResolvedConfiguration):
        return config
    if config is None and joints is None and pose is None:
        if not model.configurations:
            raise ConfigurationError(f"model {model.name!r} defines no configurations")
        return resolve_configuration(model, model.configurations[0].name)
    return resolve_configuration(model, config, joints=joints, pose=pose)


def _level_platform(model: PKMModel, machine: ParallelMachine, qa: Array) -> tuple[Array, Array]:
    """Revolute radii and level pose for given actuated joints (adjustable posts).

    The platform is kept level (a = b = 0) and rises with the mean slide value from home;
    the unknowns are x, y, the yaw c and the radial position r_i of every post, found by
    Newton on the two closure conditions of each chain (platform joint in the link plane,
    link length).  [E] reading of thesis ch. 3.2.1 for prototype II ("the radial position
    of the posts can be adjusted in order to obtain a specific configuration").
    """
    n = model.n_chains
    L = model.link.length
    home = machine.home
    q_home = inverse_kinematics(machine, home, check_limits=False).actuated[1::2]
    z = home[2] + float(np.mean(qa[1::2] - q_home))
    r0 = np.array(
        [float(np.linalg.norm(ch.frames(np.zeros(3))[0][2][:2])) for ch in machine.chains]
    )

    def residual(v: Array) -> Array:
        m = machine_from_model(model, revolute_radii=v[3:])
        x = np.array([v[0], v[1], z, 0.0, 0.0, v[2]])
        S = m.platform_joint_positions(x)
        out = np.empty(2 * n)
        for i, ch in enumerate(m.chains):
            pts, axes, _ = ch.frames(np.array([qa[2 * i], qa[2 * i + 1], 0.0]))
            d = S[:, i] - pts[2]
            out[2 * i] = float(d @ axes[2])
            out[2 * i + 1] = (float(d @ d) - L * L) / (2.0 * L)
        return out

    v = np.concatenate([[home[0], home[1], home[5]], r0])
    for _ in range(60):
        f = residual(v)
        if float(np.max(np.abs(f))) < 1e-13:
            break
        J = np.empty((2 * n, 3 + n))
        for k in range(3 + n):
            dv = np.zeros(3 + n)
            dv[k] = 1e-7
            J[:, k] = (residual(v + dv) - residual(v - dv)) / 2e-7
        try:
            step = np.linalg.solve(J, -f)
        except np.linalg.LinAlgError:
            raise ConfigurationError("level-platform configuration is singular") from None
        v = v + step
        if np.any(v[3:] <= 0):
            raise ConfigurationError("level-platform configuration needs a negative post radius")
    else:
        raise ConvergenceError("level-platform configuration did not converge")
    x = np.array([v[0], v[1], z, 0.0, 0.0, wrap_angle(float(v[2]))])
    return v[3:].copy(), x


__all__ = [
    "MAX_LENGTH",
    "PPRS",
    "RRPS",
    "ResolvedConfiguration",
    "configuration_or_first",
    "is_pprs_chain",
    "is_rrps_chain",
    "joints_vector",
    "machine_from_model",
    "pprs_chain_ik",
    "resolve_configuration",
    "rrps_chain_ik",
]
