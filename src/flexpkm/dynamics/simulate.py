"""Time integration of the PKM: independent coordinates (thesis eq. 2.33) or the DAE.

* ``formulation="independent"`` — the thesis's route: the actuated and modal coordinates
  are integrated, the passive joints and the pose come from the forward kinematics of
  the elastic machine at every evaluation (no constraint drift).  With
  ``IntegrationOptions(modal_frame=True)`` (default) the state is expressed in the frame
  of the linearised modes (variation of constants: ``p(t) = cos(w t) a + sin(w t)/w b``
  per mode, the integrator carries the slowly varying ``a, b`` driven by the full
  nonlinear remainder).  This is an exact change of variables — the linear part is
  integrated in closed form — so an integrator (any of ``solve_ivp``'s: Radau, BDF as the
  thesis's ode15s, DOP853) takes steps set by the nonlinearity, not by the highest link
  mode.  ``modal_frame=False`` integrates ``[z, z']`` directly.
* ``formulation="dae"`` — the index-3 DAE (eq. 2.25–2.26) in all coordinates, reduced
  to index 1 with Baumgarte stabilisation (``phi'' + 2 w_b phi' + w_b^2 phi = 0``) and
  integrated directly: the independent cross-check.

The independent formulation evaluates its right-hand side in a compiled kernel when a C
compiler is available (``IntegrationOptions(kernel=...)``, :mod:`flexpkm.dynamics._native`):
a C port of the numpy code, built at first use, about 20 times faster per evaluation and the
same to rounding.

References
----------
Thesis eq. (2.25)–(2.36) and the solution procedure after eq. (2.36); J. Baumgarte,
Comput. Methods Appl. Mech. Eng. 1 (1972) 1–16; E. Hairer, G. Wanner, *Solving Ordinary
Differential Equations II* (1996) sec. VII.2; M. Hochbruck, A. Ostermann, "Exponential
integrators", Acta Numerica 19 (2010) 209–286 (integrating the linear part exactly).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from flexpkm._validation import check_choice, check_int, check_positive, describe, readonly
from flexpkm.dynamics._native import KERNELS
from flexpkm.dynamics._reduced import Reduced
from flexpkm.dynamics.inputs import ActuatorForces, ActuatorTrajectory, ToolForce, ToolImpulse
from flexpkm.dynamics.linear import linearize, linearized_matrices
from flexpkm.dynamics.pkm import PKMDynamics
from flexpkm.dynamics.response import PKMResponse, time_grid
from flexpkm.errors import ConfigurationError, ConvergenceError, FlexpkmError, InputError
from flexpkm.kinematics import forward_kinematics

Array = NDArray[np.float64]

METHODS = ("Radau", "BDF", "LSODA", "DOP853", "RK45")


@dataclass(frozen=True)
class IntegrationOptions:
    """Options of :func:`simulate`.

    Parameters
    ----------
    method : {"DOP853", "Radau", "BDF", "LSODA", "RK45"}
        ``scipy.integrate.solve_ivp`` method.
    rtol : float
        Relative tolerance (1e-8: the energy of a free vibration drifts by ~1e-7 over
        0.1 s; 1e-9 for ~1e-8).
    atol : float, optional
        Absolute tolerance (default: ``rtol`` times the amplitude scale of the start).
    modal_frame : bool
        Integrate in the frame of the linearised modes (independent formulation).
    max_step : float
        Largest step [s].
    baumgarte : float
        Baumgarte frequency ``w_b`` of the DAE formulation [rad/s].
    max_evaluations : int
        Most right-hand-side evaluations before the integration is abandoned (a step
        size collapse).
    kernel : {"auto", "compiled", "numpy"}
        Evaluation of the independent-coordinate equations: ``"compiled"`` — the C port of
        the numpy code, built with the system C compiler at first use and cached (about 20
        times faster per evaluation; :class:`~flexpkm.errors.DependencyMissingError`
        without a compiler); ``"numpy"`` — the reference implementation; ``"auto"`` —
        compiled when a compiler is available (not with ``FLEXPKM_KERNEL=numpy`` in the
        environment), else numpy.  Both give the same numbers to rounding.  The DAE
        formulation always uses numpy.
    """

    method: str = "DOP853"
    rtol: float = 1e-8
    atol: float | None = None
    modal_frame: bool = True
    max_step: float = math.inf
    baumgarte: float = 200.0
    max_evaluations: int = 2_000_000
    kernel: str = "auto"

    def __post_init__(self) -> None:
        check_choice("method", self.method, METHODS)
        r = check_positive("rtol", self.rtol)
        if r >= 1e-2 or r < 1e-14:
            raise InputError(f"rtol must lie in [1e-14, 1e-2), got {describe(self.rtol)}")
        if self.atol is not None:
            check_positive("atol", self.atol)
        if not isinstance(self.modal_frame, bool):
            raise InputError(f"modal_frame must be True or False, got {self.modal_frame!r}")
        check_positive("max_step", self.max_step, allow_inf=True)
        check_positive("baumgarte", self.baumgarte)
        check_int("max_evaluations", self.max_evaluations, lo=1)
        check_choice("kernel", self.kernel, KERNELS)


def _check_trajectory(dyn: PKMDynamics, traj: ActuatorTrajectory) -> Array:
    """Rigid forward kinematics along the trajectory (samples and midpoints); the pose at
    t = 0.  A failure names the time."""
    if traj.q.shape[0] != dyn.n_actuated:
        raise InputError(
            f"trajectory must give {dyn.n_actuated} actuated joints "
            f"({', '.join(dyn.machine.actuated_names)}), got {traj.q.shape[0]}"
        )
    ts = np.union1d(traj.t, 0.5 * (traj.t[1:] + traj.t[:-1]))
    ts = ts[ts >= 0.0]
    if ts.size == 0 or ts[0] > 0:
        ts = np.concatenate(([0.0], ts))
    guess = dyn.configuration.state.pose
    pose0 = None
    for t in ts:
        qa = traj.at(float(t))[0]
        try:
            st = forward_kinematics(dyn.machine, qa, guess=guess)
        except FlexpkmError as exc:
            raise ConfigurationError(
                f"trajectory: no valid configuration at t = {t:.6g} s: {exc}"
            ) from None
        guess = st.pose
        if pose0 is None:
            pose0 = st
    assert pose0 is not None
    q = np.array(dyn.q0())
    q[dyn.index_actuated] = pose0.actuated
    q[dyn.index_passive] = pose0.passive
    q[dyn.index_pose] = pose0.pose
    return q


class _Failure(Exception):
    """Carries the time of a failed right-hand-side evaluation."""

    def __init__(self, t: float, exc: BaseException) -> None:
        super().__init__(str(exc))
        self.t = t
        self.exc = exc


def _run(fun: Any, t_end: float, y0: Array, opts: IntegrationOptions, atol: Any) -> Any:
    def wrapped(t: float, y: Array) -> Array:
        try:
            out: Array = fun(t, y)
        except (FlexpkmError, np.linalg.LinAlgError, FloatingPointError) as exc:
            raise _Failure(t, exc) from None
        if not np.all(np.isfinite(out)):
            raise _Failure(t, ConvergenceError("non-finite accelerations"))
        return out

    try:
        sol = solve_ivp(
            wrapped,
            (0.0, t_end),
            y0,
            method=opts.method,
            rtol=opts.rtol,
            atol=atol,
            dense_output=True,
            max_step=opts.max_step,
        )
    except _Failure as f:
        kind = ConfigurationError if isinstance(f.exc, ConfigurationError) else ConvergenceError
        why = "singular mass matrix" if isinstance(f.exc, np.linalg.LinAlgError) else str(f.exc)
        raise kind(f"integration failed at t = {f.t:.6g} s: {why}") from None
    if sol.status != 0:
        raise ConvergenceError(f"integration failed at t = {sol.t[-1]:.6g} s: {sol.message}")
    return sol


def simulate(
    dyn: PKMDynamics,
    *,
    t_end: float,
    dt: float,
    impulse: ToolImpulse | None = None,
    tool_force: ToolForce | None = None,
    actuator_forces: ActuatorForces | None = None,
    trajectory: ActuatorTrajectory | None = None,
    formulation: str = "independent",
    start: str = "undeformed",
    options: IntegrationOptions | None = None,
) -> PKMResponse:
    """Nonlinear time response of the PKM from its start configuration.

    Parameters
    ----------
    dyn : PKMDynamics
        The model (:func:`~flexpkm.dynamics.pkm_dynamics`).
    t_end, dt : float
        End time and output step [s].
    impulse : ToolImpulse, optional
        Tool-tip impulse at t = 0 [N s].
    tool_force : ToolForce, optional
        Tool-tip force history [N].
    actuator_forces : ActuatorForces, optional
        Actuator force histories: the actuated joints are then free.
    trajectory : ActuatorTrajectory, optional
        Prescribed actuated joints (the elastic deviation during a motion); without it
        and without ``actuator_forces`` the actuated joints are held.
    formulation : {"independent", "dae"}
        Independent coordinates with forward kinematics at every step (thesis), or the
        Baumgarte-stabilised DAE in all coordinates (cross-check).
    start : {"undeformed", "static"}
        Links undeformed at t = 0, or at their static sag under gravity.
    options : IntegrationOptions, optional

    Returns
    -------
    PKMResponse

    Raises
    ------
    ConfigurationError
        A trajectory through an unreachable or singular configuration (the message gives
        the time).
    ConvergenceError
        The integration failed (the message gives the time and the reason); nothing is
        returned half-done.

    References
    ----------
    Thesis eq. (2.33) and its solution procedure, section 2.2.3.
    """
    if not isinstance(dyn, PKMDynamics):
        raise InputError(f"dyn must be a PKMDynamics, got {type(dyn).__name__}")
    opts = IntegrationOptions() if options is None else options
    if not isinstance(opts, IntegrationOptions):
        raise InputError(f"options must be IntegrationOptions, got {type(opts).__name__}")
    formulation = check_choice("formulation", formulation, ("independent", "dae"))
    start = check_choice("start", start, ("undeformed", "static"))
    t_out = time_grid(t_end, dt)
    for name, v, cls in (
        ("impulse", impulse, ToolImpulse),
        ("tool_force", tool_force, ToolForce),
        ("actuator_forces", actuator_forces, ActuatorForces),
        ("trajectory", trajectory, ActuatorTrajectory),
    ):
        if v is not None and not isinstance(v, cls):
            raise InputError(f"{name} must be a {cls.__name__}, got {type(v).__name__}")
    if trajectory is not None and actuator_forces is not None:
        raise InputError("give either trajectory (prescribed joints) or actuator_forces")
    if actuator_forces is not None and actuator_forces.forces.shape[0] != dyn.n_actuated:
        raise InputError(
            f"actuator_forces must give {dyn.n_actuated} rows "
            f"({', '.join(dyn.machine.actuated_names)}), got {actuator_forces.forces.shape[0]}"
        )
    mode = "prescribed" if trajectory is not None else "free" if actuator_forces else "locked"
    q_start = np.array(dyn.q0())
    if trajectory is not None:
        q_start = _check_trajectory(dyn, trajectory)
    lin = linearize(dyn, q=q_start, equilibrium=True)
    if start == "static":
        q_start[dyn.index_elastic] = lin.q[dyn.index_elastic]
    red = Reduced(
        dyn,
        actuators=mode,
        trajectory=trajectory,
        tool_force=tool_force,
        actuator_forces=actuator_forces,
        q_start=q_start,
        kernel=opts.kernel,
    )
    red.max_eval = opts.max_evaluations
    zf0 = np.array(q_start[red.zi[red.free]])
    zfd0 = np.zeros(red.n_free)
    if trajectory is not None:
        pass  # the clamped spline starts at rest; prescribed velocities enter through G
    M0, _, Gf0, _ = red.reduced_matrices(0.0, zf0)
    if impulse is not None:
        zfd0 = zfd0 + np.linalg.solve(M0, Gf0[dyn.index_pose[:3]].T @ impulse.impulse)
    if red.n_free == 0:  # a rigid machine on a prescribed trajectory: kinematics only
        sol, reconstruct = _kinematic(red)
    elif formulation == "independent":
        sol, reconstruct = _independent(dyn, red, lin, zf0, zfd0, t_end, opts, mode)
    else:
        sol, reconstruct = _dae(dyn, red, zf0, zfd0, t_end, opts)
    n = dyn.n_coordinates
    nt = t_out.size
    q = np.empty((n, nt))
    qd = np.empty((n, nt))
    energy = np.empty((3, nt))
    tcp_rigid = np.empty((3, nt))
    tau = np.empty((dyn.n_actuated, nt)) if mode == "prescribed" else None
    rigid = Reduced(dyn, actuators="locked", q_start=q_start, kernel=opts.kernel)
    ie = dyn.index_elastic
    for k, t in enumerate(t_out):
        qk, qdk, ek, tauk = reconstruct(float(t), sol.sol(float(t)))
        q[:, k], qd[:, k], energy[:, k] = qk, qdk, ek
        if tau is not None and tauk is not None:
            tau[:, k] = tauk
        if mode == "locked":
            tcp_rigid[:, k] = q_start[dyn.index_pose[:3]]
        else:
            z0 = np.concatenate((qk[dyn.index_actuated], np.zeros(ie.size)))
            tcp_rigid[:, k] = rigid.position(z0)[dyn.index_pose[:3]]
    conservative = (
        not dyn.is_damped
        and mode == "locked"
        and (tool_force is None or not np.any(tool_force.force))
    )
    return PKMResponse(
        t=t_out,
        tcp=readonly(q[dyn.index_pose[:3]].copy()),
        tcp_rigid=readonly(tcp_rigid),
        q=readonly(q),
        qdot=readonly(qd),
        energy=readonly(energy),
        conservative=conservative,
        linear_freq_hz=lin.freq_hz,
        formulation=formulation,
        coordinate_names=dyn.coordinate_names,
        n_evaluations=int(sol.nfev),
        actuator_forces=None if tau is None else readonly(tau),
    )


class _NoState:
    """Stands in for a solve_ivp solution when there is nothing to integrate."""

    nfev = 0

    @staticmethod
    def sol(t: float) -> Array:
        return np.zeros(0)


def _kinematic(red: Reduced) -> tuple[Any, Any]:
    def reconstruct(t: float, y: Array) -> tuple[Array, Array, Array, Array | None]:
        ev = red.evaluate(t, y, y, accel=True)
        return ev.q, ev.qd, ev.terms.energy, red.actuator_forces_of(t, ev)

    return _NoState(), reconstruct


def _amplitude(zfd0: Array, omega: Array, M: Array) -> float:
    """Amplitude scale [m] of the free coordinates for the default absolute tolerance."""
    w = np.where(omega > 0, omega, np.inf)
    a = float(np.max(np.abs(zfd0) / np.min(w))) if zfd0.size and np.isfinite(np.min(w)) else 0.0
    return max(a, 1e-9)


def _independent(
    dyn: PKMDynamics,
    red: Reduced,
    lin: Any,
    zf0: Array,
    zfd0: Array,
    t_end: float,
    opts: IntegrationOptions,
    mode: str,
) -> tuple[Any, Any]:
    nf = red.n_free
    if opts.modal_frame:
        M, K = linearized_matrices(
            dyn, "free" if red.actuators == "free" else "locked", red.q_ref[:-1]
        )
        lam, Phi = sla.eigh(K, M)  # mass-normalised: Phi^T M Phi = I
        omega = np.sqrt(np.maximum(lam, 0.0))
        Phi_inv = Phi.T @ M
        b0 = Phi_inv @ zfd0
        amp = max(_amplitude(zfd0, omega, M), 1e-12) * math.sqrt(float(np.trace(M)) / nf)
        om_floor = np.maximum(omega, 1.0)
        atol: Any = (
            opts.atol
            if opts.atol is not None
            else np.concatenate((np.full(nf, amp), amp * om_floor)) * opts.rtol
        )

        # p(t) = cos(w t) a + sin(w t)/w b (t for w = 0), with 1/w precomputed
        inv_w = np.divide(1.0, omega, out=np.zeros_like(omega), where=omega > 0)
        rigid_w = (omega <= 0).astype(float)
        omega2 = omega**2

        def modal(t: float, u: Array) -> tuple[Array, Array, Array, Array]:
            a, b = u[:nf], u[nf:]
            c, s = np.cos(omega * t), np.sin(omega * t)
            sw = s * inv_w + t * rigid_w
            return c, sw, c * a + sw * b, c * b - (omega * s) * a

        def fun(t: float, u: Array) -> Array:
            c, sw, p, pd = modal(t, u)
            acc = red.accelerations(t, zf0 + Phi @ p, Phi @ pd)
            r = Phi_inv @ acc + omega2 * p
            return np.concatenate((-sw * r, c * r))

        sol = _run(fun, t_end, np.concatenate((np.zeros(nf), b0)), opts, atol)

        def state(t: float, u: Array) -> tuple[Array, Array]:
            _, _, p, pd = modal(t, u)
            return zf0 + Phi @ p, Phi @ pd

    else:
        amp = _amplitude(zfd0, np.asarray(lin.omega), np.eye(1))
        wmax = max(float(np.max(lin.omega)) if lin.omega.size else 1.0, 1.0)
        atol = (
            opts.atol
            if opts.atol is not None
            else np.concatenate((np.full(nf, amp), np.full(nf, amp * wmax))) * opts.rtol
        )

        def fun(t: float, u: Array) -> Array:
            return np.concatenate((u[nf:], red.accelerations(t, u[:nf], u[nf:])))

        sol = _run(fun, t_end, np.concatenate((zf0, zfd0)), opts, atol)

        def state(t: float, u: Array) -> tuple[Array, Array]:
            return u[:nf], u[nf:]

    def reconstruct(t: float, y: Array) -> tuple[Array, Array, Array, Array | None]:
        zf, zfd = state(t, y)
        ev = red.evaluate(t, zf, zfd, accel=mode == "prescribed")
        tau = None
        if mode == "prescribed":
            tau = red.actuator_forces_of(t, ev)
        return ev.q, ev.qd, ev.terms.energy, tau

    return sol, reconstruct


def _dae(
    dyn: PKMDynamics,
    red: Reduced,
    zf0: Array,
    zfd0: Array,
    t_end: float,
    opts: IntegrationOptions,
) -> tuple[Any, Any]:
    n = dyn.n_coordinates
    na = dyn.n_actuated
    ia = dyn.index_actuated
    ev0 = red.evaluate(0.0, zf0, zfd0, accel=False)
    q0, qd0 = ev0.q, ev0.qd
    held = red.actuators != "free"
    wb = opts.baumgarte
    nc = dyn.n_constraints + (na if held else 0)

    def fun(t: float, y: Array) -> Array:
        qe = np.append(y[:n], 0.0)
        qde = np.append(y[n:], 0.0)
        geo = dyn._geometry(qe)
        terms = dyn._inertia(geo, qde)
        red.n_eval += 1
        Cq = np.zeros((nc, n))
        Cq[: dyn.n_constraints] = geo.phi_q
        phi = np.zeros(nc)
        phi[: dyn.n_constraints] = geo.phi
        gam = np.zeros(nc)
        gam[: dyn.n_constraints] = terms.gamma
        phid = Cq @ y[n:]
        if held:
            p, pd, pdd = red.prescribed(t)
            rows = dyn.n_constraints + np.arange(na)
            Cq[rows, ia] = 1.0
            phi[rows] = y[ia] - p
            phid[rows] = y[n + ia] - pd
            gam[rows] = pdd
        f = np.array(terms.Q - terms.h)
        if red.tool_force is not None:
            f[dyn.index_pose[:3]] += red.tool_force.at(t)
        if red.actuator_forces is not None:
            f[ia] += red.actuator_forces.at(t)
        kkt = np.zeros((n + nc, n + nc))
        kkt[:n, :n] = terms.M
        kkt[:n, n:] = Cq.T
        kkt[n:, :n] = Cq
        rhs = np.concatenate((f, gam - 2.0 * wb * phid - wb * wb * phi))
        qdd = np.linalg.solve(kkt, rhs)[:n]
        if red.n_eval > opts.max_evaluations:
            raise ConvergenceError(
                f"more than {opts.max_evaluations} evaluations (the step size collapsed)"
            )
        return np.concatenate((y[n:], qdd))

    scale = max(float(np.max(np.abs(qd0))) / 1e3, 1e-9)
    atol = (
        opts.atol
        if opts.atol is not None
        else opts.rtol * np.concatenate((np.full(n, scale), np.full(n, scale * 1e3)))
    )
    sol = _run(fun, t_end, np.concatenate((q0, qd0)), opts, atol)

    def reconstruct(t: float, y: Array) -> tuple[Array, Array, Array, Array | None]:
        t_ = dyn.evaluate(y[:n], y[n:])
        return y[:n].copy(), y[n:].copy(), np.array(t_.energy), None

    return sol, reconstruct


__all__ = ["METHODS", "IntegrationOptions", "simulate"]
