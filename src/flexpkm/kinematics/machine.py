"""Parallel machines of serial chains closing on a rigid platform: IK, FK, Jacobians.

Pose convention: the pose is the tool-tip frame {T} (thesis ch. 2.2.1: "a moving reference
frame is defined at the tooltip"), ``x = (x, y, z, a, b, c)`` with the TCP position
``(x, y, z)`` [m] in the base frame {B} and the orientation ``R = Rx(a) Ry(b) Rz(c)``
[rad] (intrinsic x–y′–z″ Cardan angles).  The tool axis is the platform z-axis, so
``a, b`` tilt the tool and ``c`` is the roll about the tool axis — the redundant
coordinate of a 6-dof machine used for 5-axis machining (thesis section 3.3.3).

Loop closure of chain i: ``tip_i(q_i) = t + R s_i`` with ``s_i`` the platform-joint
centre in {T}.  Inverse kinematics is closed-form for PPRS chains (circular rail,
linear slide, revolute joint, link, spherical joint) and Newton per chain otherwise;
forward kinematics is Newton on all loop closures with the passive joints as extra
unknowns, with convergence, branch and singularity checks.

References
----------
Thesis ch. 2.2.1 (mMT, Fig. 2.3), ch. 3.2.1 and section 3.3.3 (prototype III and its
redundant roll angle); Merlet, *Parallel Robots*, 2nd ed. (2006), ch. 4–6 (inverse and
direct kinematics, Jacobians, singularities); Gosselin & Angeles, IEEE Trans. Robot.
Autom. 6(3), 1990 (serial/parallel singularities).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_options, readonly
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.kinematics.chain import Chain, Joint, _cross, rot_z

Array = NDArray[np.float64]

POSE_NAMES = ("x", "y", "z", "a", "b", "c")


def rotation(a: float, b: float, c: float) -> Array:
    """Orientation ``Rx(a) Ry(b) Rz(c)`` of the tool frame [rad]."""
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    cc, sc = math.cos(c), math.sin(c)
    rx = np.array([[1.0, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1.0, 0], [-sb, 0, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1.0]])
    out: Array = rx @ ry @ rz
    return out


def _rotation_derivatives(a: float, b: float, c: float) -> tuple[Array, Array, Array]:
    """World axes about which the three Cardan angles rotate (d(R s)/da = w_a x R s)."""
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    w_a = np.array([1.0, 0.0, 0.0])
    w_b = np.array([0.0, ca, sa])
    w_c = np.array([sb, -sa * cb, ca * cb])
    return w_a, w_b, w_c


def float_array(name: str, value: ArrayLike, expected: str) -> Array:
    """``value`` as a new float array, or an :class:`InputError` naming ``name``."""
    try:
        return np.array(value, dtype=float, copy=True)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {expected}, got {value!r}") from None


def as_pose(name: str, pose: ArrayLike) -> Array:
    """Validate a pose vector ``(x, y, z, a, b, c)`` [m, rad]; read-only copy."""
    x = float_array(name, pose, "6 finite numbers (x, y, z [m], a, b, c [rad])")
    if x.shape != (6,) or not np.all(np.isfinite(x)):
        raise InputError(
            f"{name} must be 6 finite numbers (x, y, z [m], a, b, c [rad]), got {pose!r}"
        )
    if np.any(np.abs(x[:3]) > 1e3) or np.any(np.abs(x[3:]) > 1e3):
        got = ", ".join(f"{v:.6g}" for v in x)
        raise InputError(f"{name} must be within +-1000 m and +-1000 rad, got ({got})")
    return readonly(x)


@dataclass(frozen=True)
class ParallelMachine:
    """A parallel machine: chains from the base that close on one rigid platform.

    Parameters
    ----------
    name : str
        Machine name.
    chains : tuple of Chain
        Kinematic chains, each ending at its platform-joint centre.
    platform_points : (3, n_chains) array
        Platform-joint centres ``s_i`` in the tool frame {T} [m].
    platform_centre : (3,) array
        Platform centre in {T} [m] (``-tool_offset``).
    branch : tuple of int
        Working-mode sign per chain (+1 or -1) for the closed-form inverse kinematics:
        +1 puts the revolute joint further along the slide axis than the foot of the
        link end.
    home : (6,) array
        A reference pose (start of the forward-kinematics Newton iteration) [m, rad].
    independent : tuple of str
        Pose coordinates the machine is used with (e.g. ``("x", "y", "z")`` for a
        3-axis machine, all six for a 6-dof one); the others are held at ``home``.
    redundant : tuple of str
        Pose coordinates that are redundant for the task (``("c",)``, the roll about
        the tool axis for 5-axis machining with a 6-dof machine).
    """

    name: str
    chains: tuple[Chain, ...]
    platform_points: Array
    platform_centre: Array
    branch: tuple[int, ...]
    home: Array
    independent: tuple[str, ...] = POSE_NAMES
    redundant: tuple[str, ...] = ()
    _actuated_index: tuple[tuple[int, ...], ...] = field(default=(), repr=False)
    _pprs: tuple[bool, ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        n = len(self.chains)
        pts = np.array(self.platform_points, dtype=float, copy=True)
        if pts.shape != (3, n):
            raise InputError(f"platform_points must have shape (3, {n}), got {pts.shape}")
        object.__setattr__(self, "platform_points", readonly(pts))
        object.__setattr__(
            self, "platform_centre", readonly(np.array(self.platform_centre, dtype=float))
        )
        object.__setattr__(self, "home", as_pose("home", self.home))
        if len(self.branch) != n or any(b not in (1, -1) for b in self.branch):
            raise InputError(f"branch must be {n} values of +1/-1, got {self.branch!r}")
        for name in (*self.independent, *self.redundant):
            if name not in POSE_NAMES:
                raise InputError(f"pose coordinate must be one of {POSE_NAMES}, got {name!r}")
        idx = tuple(tuple(k for k, j in enumerate(ch.joints) if j.actuated) for ch in self.chains)
        object.__setattr__(self, "_actuated_index", idx)
        object.__setattr__(self, "_pprs", tuple(_is_pprs(ch) for ch in self.chains))

    @property
    def n_chains(self) -> int:
        """Number of chains."""
        return len(self.chains)

    @property
    def actuated_names(self) -> tuple[str, ...]:
        """Names ``"<joint><chain>"`` of the actuated joints, chain by chain."""
        return tuple(
            f"{ch.joints[k].name}{i + 1}"
            for i, ch in enumerate(self.chains)
            for k in self._actuated_index[i]
        )

    @property
    def passive_names(self) -> tuple[str, ...]:
        """Names of the passive single-dof joints, chain by chain."""
        return tuple(
            f"{j.name}{i + 1}"
            for i, ch in enumerate(self.chains)
            for j in ch.joints
            if not j.actuated
        )

    @property
    def n_actuated(self) -> int:
        """Number of actuated joints."""
        return sum(len(i) for i in self._actuated_index)

    def platform_joint_positions(self, pose: ArrayLike) -> Array:
        """World positions of the platform-joint centres ``t + R s_i``, shape (3, n_chains)."""
        x = as_pose("pose", pose)
        R = rotation(x[3], x[4], x[5])
        out: Array = x[:3, None] + R @ self.platform_points
        return out

    def tool_frame(self, pose: ArrayLike) -> tuple[Array, Array]:
        """Return ``(tcp, R)``: tool-tip position [m] and orientation of the tool frame."""
        x = as_pose("pose", pose)
        return x[:3].copy(), rotation(x[3], x[4], x[5])


@dataclass(frozen=True)
class JointState:
    """A solved configuration: pose, all joint values and joint positions.

    Attributes
    ----------
    pose : (6,) array
        Tool-frame pose ``(x, y, z, a, b, c)`` [m, rad].
    joints : tuple of (n_joints_i,) arrays
        Joint values per chain [rad or m], in chain order.
    actuated : (n_actuated,) array
        Actuated joint values in :attr:`ParallelMachine.actuated_names` order.
    passive : (n_passive,) array
        Passive single-dof joint values in :attr:`ParallelMachine.passive_names` order.
    joint_points : tuple of (3, n_joints_i + 1) arrays
        World positions of each chain's joint frames and, last, its tip [m].
    """

    pose: Array
    joints: tuple[Array, ...]
    actuated: Array
    passive: Array
    joint_points: tuple[Array, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "pose": dict(zip(POSE_NAMES, self.pose.tolist(), strict=True)),
            "actuated": self.actuated.tolist(),
            "passive": self.passive.tolist(),
            "joints": [j.tolist() for j in self.joints],
        }


def _state(machine: ParallelMachine, pose: Array, joints: list[Array]) -> JointState:
    act: list[float] = []
    pas: list[float] = []
    pts: list[Array] = []
    for ch, q, ia in zip(machine.chains, joints, machine._actuated_index, strict=True):
        act.extend(float(q[k]) for k in ia)
        pas.extend(float(q[k]) for k in range(ch.n_joints) if k not in ia)
        points, _, tip = ch.frames(q)
        pts.append(readonly(np.column_stack([*points, tip])))
    return JointState(
        pose=readonly(np.array(pose, dtype=float)),
        joints=tuple(readonly(np.array(q, dtype=float)) for q in joints),
        actuated=readonly(np.array(act)),
        passive=readonly(np.array(pas)),
        joint_points=tuple(pts),
    )


def _is_pprs(ch: Chain) -> bool:
    """Closed-form pattern: R about base z through origin, P in the xz-plane, R about y."""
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


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _joint_value(j: Joint, v: float, lo: float, hi: float) -> str:
    """``"<v> is outside its range [lo, hi]"`` in deg for revolute, m for prismatic joints."""
    if j.kind == "R":
        v, lo, hi = (math.degrees(x) for x in (v, lo, hi))
        return f"{v:.6g} deg is outside its range [{lo:.6g}, {hi:.6g}] deg"
    return f"{v:.6g} m is outside its range [{lo:.6g}, {hi:.6g}] m"


def _check_limits(ch: Chain, q: Array, where: str) -> None:
    for j, v in zip(ch.joints, q, strict=True):
        if j.limits is not None:
            lo, hi = j.limits
            tol = 1e-12 * max(1.0, abs(lo), abs(hi))
            if not lo - tol <= v <= hi + tol:
                raise ConfigurationError(
                    f"{where}: {ch.name} joint {j.name!r} = {_joint_value(j, v, lo, hi)}"
                )


def _ik_pprs(ch: Chain, target: Array, sigma: int) -> Array:
    _, j2, j3 = ch.joints
    s0 = rot_z(-ch.base_angle) @ target
    rho = math.hypot(s0[0], s0[1])
    if rho < 1e-9:
        raise ConfigurationError(
            f"{ch.name}: the platform joint lies on the rail axis (singular, rail angle undefined)"
        )
    theta = math.atan2(s0[1], s0[0])
    sp = rot_z(-theta) @ s0  # carriage frame, sp[1] = 0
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
    q = wu + sigma * math.sqrt(disc)
    d = (w - q * u) / L  # unit link direction (x, z) in the carriage frame
    r = ch.tip[[0, 2]] / L
    # rotation about the revolute axis (±y): angle from r to d
    sign = 1.0 if j3.axis[1] > 0 else -1.0
    sin_phi = sign * (r[1] * d[0] - r[0] * d[1])
    cos_phi = float(r @ d)
    phi = math.atan2(sin_phi, cos_phi)
    return np.array([theta, q, phi])


def _svals(M: Array, what: str) -> Array:
    """Singular values of ``M``; a non-finite matrix is a degenerate geometry, not a crash.

    Raises
    ------
    ConfigurationError
        If ``M`` holds inf/NaN (e.g. a link of 1e300 m whose squared length overflows) or
        LAPACK's SVD does not converge.
    """
    if not np.all(np.isfinite(M)):
        raise ConfigurationError(
            f"{what}: the Jacobian is not finite (degenerate or unreachable geometry: check "
            "the model's lengths and positions)"
        )
    try:
        return np.asarray(np.linalg.svd(M, compute_uv=False), dtype=float)
    except np.linalg.LinAlgError:
        raise ConfigurationError(f"{what}: the Jacobian's SVD did not converge") from None


def _lstsq(J: Array, r: Array, what: str) -> Array:
    """Least-squares step ``J dq = r``; non-finite data raise a ConfigurationError."""
    if not (np.all(np.isfinite(J)) and np.all(np.isfinite(r))):
        raise ConfigurationError(
            f"{what}: the Jacobian or residual is not finite (degenerate or unreachable "
            "geometry: check the model's lengths and positions)"
        )
    try:
        return np.asarray(np.linalg.lstsq(J, r, rcond=None)[0], dtype=float)
    except np.linalg.LinAlgError:
        raise ConfigurationError(f"{what}: the least-squares step did not converge") from None


def _ik_newton(ch: Chain, target: Array, q0: Array, tol: float, max_iter: int) -> Array:
    """Newton (least-squares steps, limited to 0.5 rad / 0.1 m) on one chain's closure."""
    q = np.array(q0, dtype=float)
    for _ in range(max_iter):
        tip, J = ch.tip_jacobian(q)
        r = tip - target
        if float(np.linalg.norm(r)) < tol:
            for k, j in enumerate(ch.joints):
                if j.kind == "R" and (j.limits is None or not j.limits[0] <= q[k] <= j.limits[1]):
                    q[k] = _wrap(float(q[k]))
            return q
        dq = _lstsq(J, -r, f"{ch.name}: inverse kinematics")
        scale = max(1.0, float(np.max(np.abs(dq))) / 0.5)
        q = q + dq / scale
    raise ConvergenceError(f"{ch.name}: inverse kinematics did not converge in {max_iter} steps")


def _seed(ch: Chain) -> Array:
    """Start of the per-chain Newton: mid-range of limited joints, 0 otherwise."""
    return np.array([0.5 * (j.limits[0] + j.limits[1]) if j.limits else 0.0 for j in ch.joints])


_IK_OPTIONS = {"tol": 1e-13, "max_iter": 50, "check_limits": True, "singular_cond": 1e9}


def inverse_kinematics(
    machine: ParallelMachine, pose: ArrayLike, *, options: dict[str, Any] | None = None
) -> JointState:
    """Joint values for a tool-frame pose.

    Parameters
    ----------
    machine : ParallelMachine
    pose : (6,) array_like
        ``(x, y, z, a, b, c)`` [m, rad]; ``c`` is the roll about the tool axis, an
        explicit input (the redundant coordinate of a 6-dof 5-axis machine).
    options : dict, optional
        ``tol`` (Newton residual [m], non-PPRS chains), ``max_iter``, ``check_limits``
        (raise for joints outside their range), ``singular_cond`` (condition number of
        a chain Jacobian above which the configuration is singular).

    Returns
    -------
    JointState

    Raises
    ------
    ConfigurationError
        Unreachable pose, joint out of range, or a serial (inverse-kinematic) singularity.

    References
    ----------
    Thesis ch. 2.2.1 (mMT IK); parameters.md (closed form θ_i, ρ_i, z_i); Merlet (2006) ch. 4.
    """
    opts = check_options("inverse_kinematics options", options, _IK_OPTIONS)
    x = as_pose("pose", pose)
    targets = machine.platform_joint_positions(x)
    joints = []
    for i, ch in enumerate(machine.chains):
        # a degenerate geometry (e.g. a 1e300 m link) overflows here: no warnings, the
        # non-finite Jacobian is then reported as a ConfigurationError by _svals
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            if machine._pprs[i]:
                q = _ik_pprs(ch, targets[:, i], machine.branch[i])
            else:
                q = _ik_newton(ch, targets[:, i], _seed(ch), opts["tol"], opts["max_iter"])
            _, J = ch.tip_jacobian(q)
        sv = _svals(J, f"{ch.name}: inverse kinematics")
        if sv[-1] <= sv[0] / opts["singular_cond"]:
            cond = sv[0] / sv[-1] if sv[-1] > sv[0] / 1e300 else math.inf
            raise ConfigurationError(
                f"{ch.name}: serial singularity at this pose (chain Jacobian condition "
                f"number {cond:.3g})"
            )
        if opts["check_limits"]:
            _check_limits(ch, q, "inverse kinematics")
        joints.append(q)
    return _state(machine, x, joints)


@dataclass(frozen=True)
class Jacobians:
    """Velocity maps at a configuration (pose coordinates ``x = (x, y, z, a, b, c)``).

    Attributes
    ----------
    active : (n_actuated, 6) array
        ``d q_a / d x``, the inverse-kinematic Jacobian of the actuated joints.
    passive : (n_passive, 6) array
        ``d q_p / d x`` of the passive single-dof joints.
    forward : (6, n_actuated) array
        ``d x / d q_a`` (inverse of ``active``; NaN-free only away from parallel
        singularities).
    active_condition : float
        Condition number of ``active`` (∞ at a parallel singularity).
    """

    active: Array
    passive: Array
    forward: Array
    active_condition: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "active": self.active.tolist(),
            "passive": self.passive.tolist(),
            "forward": self.forward.tolist(),
            "active_condition": self.active_condition,
        }


def _platform_point_jacobian(x: Array, s: Array) -> Array:
    """d(t + R s)/dx, shape (3, 6)."""
    R = rotation(x[3], x[4], x[5])
    Rs = R @ s
    G = np.zeros((3, 6))
    G[:, :3] = np.eye(3)
    for k, w in enumerate(_rotation_derivatives(x[3], x[4], x[5])):
        G[:, 3 + k] = _cross(w, Rs)
    return G


def jacobians(
    machine: ParallelMachine,
    state: JointState | ArrayLike,
    *,
    options: dict[str, Any] | None = None,
) -> Jacobians:
    """Active and passive Jacobians at a configuration.

    Parameters
    ----------
    machine : ParallelMachine
    state : JointState or (6,) pose
        A solved configuration or a pose (then solved by :func:`inverse_kinematics`).
    options : dict, optional
        ``singular_cond``: condition number of the active Jacobian above which
        :class:`ConfigurationError` is raised (default 1e9).

    Returns
    -------
    Jacobians

    Raises
    ------
    ConfigurationError
        At a serial or a parallel singularity.

    References
    ----------
    Gosselin & Angeles (1990); Merlet (2006) ch. 5–6; thesis section 3.3.3.
    """
    opts = check_options("jacobians options", options, {"singular_cond": 1e9})
    st = state if isinstance(state, JointState) else inverse_kinematics(machine, state)
    x = st.pose
    act_rows: list[Array] = []
    pas_rows: list[Array] = []
    for i, (ch, q) in enumerate(zip(machine.chains, st.joints, strict=True)):
        _, Jc = ch.tip_jacobian(q)
        G = _platform_point_jacobian(x, machine.platform_points[:, i])
        if Jc.shape[0] != Jc.shape[1]:
            dq = _lstsq(Jc, G, f"{ch.name}: jacobians")
        else:
            sv = _svals(Jc, f"{ch.name}: jacobians")
            if sv[-1] <= sv[0] / opts["singular_cond"]:
                raise ConfigurationError(f"{ch.name}: serial singularity")
            dq = np.asarray(np.linalg.solve(Jc, G), dtype=float)
        ia = machine._actuated_index[i]
        for k in range(ch.n_joints):
            (act_rows if k in ia else pas_rows).append(dq[k])
    A = np.array(act_rows)
    P = np.array(pas_rows) if pas_rows else np.zeros((0, 6))
    if A.shape[0] == 6:
        sv = _svals(A, "jacobians (active Jacobian)")
        cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
        if cond > opts["singular_cond"]:
            raise ConfigurationError(
                f"parallel (forward-kinematic) singularity: active Jacobian condition number "
                f"{cond:.3g}"
            )
        F = np.linalg.inv(A)
    else:
        cond = math.inf
        F = np.linalg.pinv(A)
    return Jacobians(readonly(A), readonly(P), readonly(F), cond)


_FK_OPTIONS = {
    "tol": 1e-13,
    "max_iter": 60,
    "singular_cond": 1e9,
    "check_limits": True,
    "continuation_steps": (1, 8, 32),
}


def forward_kinematics(
    machine: ParallelMachine,
    actuated: ArrayLike,
    *,
    guess: ArrayLike | None = None,
    options: dict[str, Any] | None = None,
) -> JointState:
    """Pose for given actuated joint values, by Newton on the loop closures.

    Unknowns are the six pose coordinates and the passive joints; equations are the
    three loop-closure components of every chain.  The iteration starts from ``guess``
    (default ``machine.home``), stops when the closure residual is below ``tol`` and
    checks that the result lies on the machine's working mode (the inverse kinematics of
    the result reproduces ``actuated``) and is not singular.  When Newton from the guess
    fails or lands on another assembly branch, the joints are moved from those of the
    guess to ``actuated`` in ``n`` steps (continuation), for each ``n`` of
    ``continuation_steps``.

    Parameters
    ----------
    machine : ParallelMachine
    actuated : (n_actuated,) array_like
        Actuated joint values [rad or m] in ``machine.actuated_names`` order.
    guess : (6,) array_like, optional
        Start pose [m, rad].
    options : dict, optional
        ``tol`` [m], ``max_iter``, ``singular_cond``, ``check_limits``,
        ``continuation_steps`` (tuple of step counts tried in turn).

    Returns
    -------
    JointState

    Raises
    ------
    ConvergenceError
        Newton did not converge (no assembly near the guess).
    ConfigurationError
        Joint values out of range, a singular configuration, or a solution on another
        working mode / assembly branch.

    References
    ----------
    Merlet (2006) ch. 4.3 (direct kinematics by Newton–Raphson); thesis ch. 3.2.
    """
    opts = check_options("forward_kinematics options", options, _FK_OPTIONS)
    qa = float_array("actuated", actuated, f"{machine.n_actuated} finite joint values")
    if qa.shape != (machine.n_actuated,) or not np.all(np.isfinite(qa)):
        raise InputError(
            f"actuated must be {machine.n_actuated} finite joint values "
            f"({', '.join(machine.actuated_names)}), got {actuated!r}"
        )
    x0 = as_pose("guess", machine.home if guess is None else guess)
    last: Exception | None = None
    for n_steps in opts["continuation_steps"]:
        try:
            if n_steps <= 1:
                return _fk_newton(machine, qa, x0, opts)
            q0 = inverse_kinematics(machine, x0, options={"check_limits": False}).actuated
            x = x0
            for t in np.linspace(0.0, 1.0, int(n_steps) + 1)[1:]:
                inner = dict(opts, check_limits=bool(opts["check_limits"] and t == 1.0))
                x = _fk_newton(machine, (1.0 - t) * q0 + t * qa, x, inner).pose
            return _fk_newton(machine, qa, x, opts)
        except (ConvergenceError, ConfigurationError) as exc:
            if "outside its range" in str(exc) and "forward kinematics: chain" in str(exc):
                raise
            last = exc
    if last is None:  # pragma: no cover - continuation_steps is never empty by default
        raise InputError("options['continuation_steps'] must list at least one step count")
    raise last


def _fk_newton(
    machine: ParallelMachine, qa: Array, guess: Array, opts: dict[str, Any]
) -> JointState:
    """One Newton solve of the loop closures from ``guess`` (see forward_kinematics)."""
    x = np.array(guess, dtype=float)
    # split actuated values per chain, seed passive joints from the IK of the guess
    per_chain: list[Array] = []
    pos = 0
    try:
        seed = inverse_kinematics(machine, x, options={"check_limits": False})
        seeds = [np.array(q) for q in seed.joints]
    except ConfigurationError:
        seeds = [np.zeros(ch.n_joints) for ch in machine.chains]
    for i in range(machine.n_chains):
        q = seeds[i].copy()
        for k in machine._actuated_index[i]:
            q[k] = qa[pos]
            pos += 1
        per_chain.append(q)
    if opts["check_limits"]:
        for ch, q in zip(machine.chains, per_chain, strict=True):
            for j, v in zip(ch.joints, q, strict=True):
                if j.actuated and j.limits is not None:
                    lo, hi = j.limits
                    if not lo - 1e-12 <= v <= hi + 1e-12:
                        raise ConfigurationError(
                            f"forward kinematics: {ch.name} joint {j.name!r} = "
                            f"{_joint_value(j, v, lo, hi)}"
                        )
    passive_idx = [
        [k for k in range(ch.n_joints) if k not in machine._actuated_index[i]]
        for i, ch in enumerate(machine.chains)
    ]
    n_pas = sum(len(p) for p in passive_idx)
    n_eq = 3 * machine.n_chains
    if 6 + n_pas != n_eq:
        raise InputError(
            f"forward kinematics needs a square loop-closure system: 6 + {n_pas} passive "
            f"unknowns vs {n_eq} equations"
        )
    converged = False
    for _ in range(opts["max_iter"]):
        res = np.empty(n_eq)
        Jm = np.zeros((n_eq, 6 + n_pas))
        col = 6
        for i, ch in enumerate(machine.chains):
            tip, Jc = ch.tip_jacobian(per_chain[i])
            s = machine.platform_points[:, i]
            R = rotation(x[3], x[4], x[5])
            res[3 * i : 3 * i + 3] = tip - (x[:3] + R @ s)
            Jm[3 * i : 3 * i + 3, :6] = -_platform_point_jacobian(x, s)
            for k in passive_idx[i]:
                Jm[3 * i : 3 * i + 3, col] = Jc[:, k]
                col += 1
        if float(np.max(np.abs(res))) < opts["tol"]:
            converged = True
            break
        if not (np.all(np.isfinite(Jm)) and np.all(np.isfinite(res))):
            raise ConfigurationError(
                "forward kinematics: the loop-closure equations are not finite (degenerate "
                "or unreachable geometry: check the model's lengths and positions)"
            )
        try:
            step = np.linalg.solve(Jm, -res)
        except np.linalg.LinAlgError:
            raise ConfigurationError(
                "forward kinematics: singular loop-closure Jacobian (parallel singularity)"
            ) from None
        if not np.all(np.isfinite(step)):
            raise ConfigurationError("forward kinematics: singular loop-closure Jacobian")
        x = x + step[:6]
        col = 6
        for i in range(machine.n_chains):
            for k in passive_idx[i]:
                per_chain[i][k] += step[col]
                col += 1
    if not converged:
        raise ConvergenceError(
            f"forward kinematics did not converge in {opts['max_iter']} Newton steps "
            "(no assembly near the start pose?)"
        )
    x[3:] = [_wrap(float(v)) for v in x[3:]]
    sv = _svals(Jm, "forward kinematics")
    if sv[-1] <= sv[0] / opts["singular_cond"]:
        raise ConfigurationError(
            f"forward kinematics: singular configuration (loop-closure condition number "
            f"{sv[0] / max(sv[-1], 1e-300):.3g})"
        )
    try:
        check = inverse_kinematics(machine, x, options={"check_limits": opts["check_limits"]})
    except ConfigurationError as exc:
        raise ConfigurationError(f"forward kinematics: solution is not valid: {exc}") from None
    if not np.allclose(check.actuated, qa, rtol=0.0, atol=1e-8):
        raise ConfigurationError(
            "forward kinematics converged to another working mode/assembly branch "
            "(try a start pose closer to the configuration)"
        )
    return check
