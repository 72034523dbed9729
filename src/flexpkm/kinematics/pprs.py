"""The 3×PPRS family as data: build a :class:`ParallelMachine` from a PKM model file.

Chain i (thesis Fig. 2.3 for the mMT, Figs 3.5–3.6 for prototypes II/III):

1. ``theta`` — actuated revolute about the base z-axis: the carriage on the circular rail
   at the nominal angle ``chain_angles_deg[i]`` (θ_i is the offset from it);
2. ``q`` — actuated linear slide, vertical (mMT, prototype II: the revolute height above
   the base) or radial (prototype III: offset from the home radius);
3. ``phi`` — passive revolute, axis tangent to the rail (+y of the carriage frame); φ is
   the elevation of the link above the inward horizontal;
4. the link (length L) to the spherical-joint centre on the platform.

References
----------
Thesis ch. 2.2.1 (Fig. 2.3, Tables 2.1–2.2), ch. 3.2.1 (Figs 3.5–3.6, Tables 3.1–3.2);
``shared/parameters.md`` (mMT inverse kinematics).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import readonly
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.kinematics.chain import Chain, Joint
from flexpkm.kinematics.machine import (
    POSE_NAMES,
    JointState,
    ParallelMachine,
    float_array,
    forward_kinematics,
    inverse_kinematics,
)
from flexpkm.models.pkm import PKMModel

Array = NDArray[np.float64]


#: Largest |length| [m] of a PPRS machine's geometry accepted by :func:`machine_from_model`.
#: The loop-closure and inverse-kinematics Newton solves stop at an absolute residual of
#: 1e-13 m, which double precision resolves only for lengths up to ~1e3 m; far beyond it the
#: squared lengths overflow (a 1e300 m link made the SVD fail).  Machine tools are metres.
MAX_LENGTH = 1.0e3


def _kin(model: PKMModel) -> Any:
    if model.kinematics is None:
        raise ConfigurationError(
            f"model {model.name!r} has no [kinematics] table (needed for configurations)"
        )
    return model.kinematics


def pose_from_degrees(values: ArrayLike) -> Array:
    """``(x, y, z [m], a, b, c [deg])`` → pose vector ``(x, y, z [m], a, b, c [rad])``."""
    v = float_array("pose", values, "6 finite numbers (x, y, z [m], a, b, c [deg])")
    if v.shape != (6,) or not np.all(np.isfinite(v)):
        raise InputError(
            f"pose must be 6 finite numbers (x, y, z [m], a, b, c [deg]), got {values!r}"
        )
    v[3:] = np.deg2rad(v[3:])
    return v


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
    radii = (
        np.full(model.n_chains, rb) if revolute_radii is None else np.asarray(revolute_radii, float)
    )
    if radii.shape != (model.n_chains,) or not np.all(np.isfinite(radii)) or np.any(radii <= 0):
        raise InputError(
            f"revolute_radii must be {model.n_chains} positive radii, got {revolute_radii!r}"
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
        joints = (
            Joint("theta", "R", np.array([0.0, 0.0, 1.0]), j1_origin, True, th_lim),
            Joint("q", "P", np.array(u), np.zeros(3), True, tuple(kin.slide_range)),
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
    """Actuated joint vector ``(theta1, q1, theta2, q2, ...)`` [rad, m] from per-chain lists."""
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
        Pose, joint values and joint positions.
    """

    name: str
    state: JointState
    revolute_radii: Array

    @property
    def machine_overrides(self) -> dict[str, Any]:
        """Keyword arguments for :func:`machine_from_model` that reproduce this configuration."""
        return {"revolute_radii": self.revolute_radii}

    @property
    def theta_deg(self) -> Array:
        """Rail offsets θ_i [deg]."""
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
            "pose": {
                **dict(zip(POSE_NAMES[:3], pose[:3].tolist(), strict=True)),
                **{f"{k}_deg": float(np.rad2deg(v)) for k, v in zip("abc", pose[3:], strict=True)},
            },
            "link_elevation_deg": np.rad2deg(self.state.passive).tolist(),
            "revolute_radii_m": self.revolute_radii.tolist(),
        }


def resolve_configuration(
    model: PKMModel,
    config: str | None = None,
    *,
    joints: ArrayLike | None = None,
    pose: ArrayLike | None = None,
) -> ResolvedConfiguration:
    """Solve a configuration given by name, by joint values or by a pose.

    Parameters
    ----------
    model : PKMModel
    config : str, optional
        A named configuration of the model (thesis Tables 3.1, 3.2).
    joints : array_like, optional
        Actuated joints per chain as ``(theta1 [deg], q1 [m], theta2, q2, ...)``.
    pose : array_like, optional
        Tool-tip pose ``(x, y, z [m], a, b, c [deg])``; coordinates the model does not
        list as independent must still be given (``c`` is the explicit roll angle).

    Exactly one of the three must be given.

    Returns
    -------
    ResolvedConfiguration

    Raises
    ------
    ConfigurationError
        Unknown name, unreachable pose, joint out of range, singular configuration.
    """
    given = sum(v is not None for v in (config, joints, pose))
    if given != 1:
        raise InputError("give exactly one of config, joints, pose")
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
        j = float_array("joints", joints, f"{2 * model.n_chains} finite numbers")
        if j.shape != (2 * model.n_chains,) or not np.all(np.isfinite(j)):
            raise InputError(
                f"joints must be {2 * model.n_chains} finite values theta1 [deg], q1 [m], theta2, "
                f"q2, ..., got {joints!r}"
            )
        qa = joints_vector(j[0::2], j[1::2])
        name = "joints"
    else:
        assert pose is not None  # exactly one of the three is given (checked above)
        st = inverse_kinematics(machine, pose_from_degrees(pose))
        return ResolvedConfiguration("pose", st, readonly(radii))
    if _kin(model).adjustable_radius:
        radii, x = _level_platform(model, machine, qa)
        machine = machine_from_model(model, revolute_radii=radii)
        st = inverse_kinematics(machine, x)
        if not np.allclose(st.actuated, qa, atol=1e-9):
            raise ConfigurationError(f"configuration {name!r}: no level-platform assembly found")
        return ResolvedConfiguration(name, st, readonly(radii))
    return ResolvedConfiguration(name, forward_kinematics(machine, qa), readonly(radii))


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
    q_home = inverse_kinematics(machine, home, options={"check_limits": False}).actuated[1::2]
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
    x = np.array([v[0], v[1], z, 0.0, 0.0, _wrap_angle(float(v[2]))])
    return v[3:].copy(), x


def _wrap_angle(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi
