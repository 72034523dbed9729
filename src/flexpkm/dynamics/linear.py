"""Linearisation of the PKM about a configuration, and the exact small-motion fast path.

:func:`linearize` gives ``M z'' + C z' + K z = B f`` in the independent coordinates
(modal coordinates with the actuators held, or actuated joints and modal coordinates with
the actuators free) about the static equilibrium, as a
:class:`~flexpkm.systems.SecondOrderSystem` with the tool-tip force as input and the
tool-tip displacement as output, its modes as a :class:`~flexpkm.systems.ModalSystem`, and
the 3×3 tool-tip FRF.  :func:`linear_response` integrates it exactly (matrix exponential
with first-order hold of the inputs) — the fast path of a small motion.

References
----------
Thesis eq. (2.33)–(2.36) (independent coordinates), section 2.2.3 (tool-tip response);
C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE Trans.
Autom. Control 23(3), 1978 (the hold-equivalent discretisation).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_choice, check_positive, readonly
from flexpkm.dynamics._reduced import Reduced, fd_jacobian
from flexpkm.dynamics.inputs import ActuatorForces, ToolForce, ToolImpulse
from flexpkm.dynamics.pkm import PKMDynamics
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.systems import ModalSystem, SecondOrderSystem

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class LinearizedPKM:
    """The PKM linearised about a static equilibrium, in independent coordinates.

    Attributes
    ----------
    dynamics : PKMDynamics
        The nonlinear model.
    actuators : str
        ``"locked"`` (coordinates ``eta``) or ``"free"`` (``q_a`` and ``eta``).
    coordinates : tuple of str
        Names of the coordinates ``z``.
    q : (n,) array
        The equilibrium (all coordinates) [m, rad].
    M, C, K : (n_z, n_z) arrays
        Mass, damping and stiffness matrices in ``z``.
    G : (n, n_z) array
        ``dq/dz`` at the equilibrium (velocity map, thesis eq. 2.30–2.32).
    tcp_matrix : (3, n_z) array
        ``d tcp / dz``: the tool-tip displacement per unit ``z`` (output matrix).
    omega : (n_modes,) array
        Natural frequencies [rad/s] (``n_modes = n_z``).
    shapes : (n_z, n_modes) array
        Mass-normalised mode shapes (``shapes.T @ M @ shapes = I``).
    zeta : (n_modes,) array
        Modal damping ratios ``phi_r^T C phi_r / (2 omega_r)`` (diagonal projection).
    in_plane_share : (n_modes,) array
        Fraction of each mode's elastic energy in in-plane bending [-].
    holding_forces : (n_actuated,) array
        Actuator forces that hold the equilibrium against gravity [N m, N].
    """

    dynamics: PKMDynamics
    actuators: str
    coordinates: tuple[str, ...]
    q: Array
    M: Array
    C: Array
    K: Array
    G: Array
    tcp_matrix: Array
    omega: Array
    shapes: Array
    zeta: Array
    in_plane_share: Array
    holding_forces: Array

    @property
    def n_dof(self) -> int:
        """Number of independent coordinates."""
        return int(self.M.shape[0])

    @property
    def freq_hz(self) -> Array:
        """Natural frequencies [Hz]."""
        return readonly(self.omega / (2.0 * np.pi))

    @property
    def system(self) -> SecondOrderSystem:
        """``M z'' + C z' + K z = B f`` with tool-tip force ``f`` and displacement output."""
        return SecondOrderSystem(
            self.M,
            self.K,
            self.tcp_matrix.T,
            self.tcp_matrix,
            E=self.C,
            name=f"{self.dynamics.model.name} tool tip",
        )

    @property
    def modes(self) -> ModalSystem:
        """The modes with the tool-tip force as input and its displacement as output."""
        return ModalSystem.from_modes(
            self.omega,
            self.zeta,
            self.shapes,
            self.tcp_matrix.T,
            self.tcp_matrix,
            name=f"{self.dynamics.model.name} tool tip",
        )

    def frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Tool-tip compliance FRF [m/N], shape ``(3, 3, n_freq)`` (direct solution)."""
        return self.system.frf(check_array("omega", omega, ndim=1))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "actuators": self.actuators,
            "coordinates": list(self.coordinates),
            "freq_hz": self.freq_hz.tolist(),
            "zeta": self.zeta.tolist(),
            "in_plane_share": self.in_plane_share.tolist(),
            "holding_forces": self.holding_forces.tolist(),
        }

    def plot(self, ax: Any = None, *, fmax_hz: float | None = None) -> Any:
        """Tool-tip FRF magnitudes (``plotting.dynamics.plot_frf``)."""
        from flexpkm.plotting.dynamics import plot_frf

        return plot_frf(self, ax, fmax_hz=fmax_hz)


def _steps(red: Reduced) -> Array:
    """Finite-difference steps per free coordinate: 1e-7 rad/m for joints, 1e-9 m modal."""
    na = red.dyn.n_actuated
    out = np.full(red.n_free, 1e-9)
    if red.actuators == "free":
        out[:na] = 1e-7
    return out


def linearize(
    dyn: PKMDynamics,
    *,
    actuators: str = "locked",
    equilibrium: bool = True,
    q: ArrayLike | None = None,
) -> LinearizedPKM:
    """Linearise the PKM about its (static) configuration.

    Parameters
    ----------
    dyn : PKMDynamics
        The model (its start configuration).
    actuators : {"locked", "free"}
        Hold the actuated joints (coordinates ``eta``) or leave them free (``q_a`` and
        ``eta``; the holding forces then balance gravity).
    equilibrium : bool
        Linearise about the static equilibrium under gravity (the sagged links); False:
        about the undeformed configuration.
    q : (n,) array_like, optional
        Another start (coordinates; ``q_a`` and ``eta`` are used, the rest is solved).

    Returns
    -------
    LinearizedPKM

    Notes
    -----
    The mass matrix is ``G^T M G`` and the damping ``G^T D G`` at rest (the velocity terms
    are quadratic); the stiffness is the elastic one plus, under gravity, the geometric
    stiffness of the gravity and constraint forces by central differences.

    References
    ----------
    Thesis eq. (2.33)–(2.36).
    """
    actuators = check_choice("actuators", actuators, ("locked", "free"))
    if not isinstance(dyn, PKMDynamics):
        raise InputError(f"dyn must be a PKMDynamics, got {type(dyn).__name__}")
    qs = None if q is None else check_array("q", q, shape=(dyn.n_coordinates,))
    red = Reduced(dyn, actuators="locked", q_start=qs)
    n_a = dyn.n_actuated
    eta = np.array(red.q_ref[dyn.index_elastic])
    Ke = np.asarray(dyn.stiffness)
    if dyn.gravity and equilibrium and dyn.n_elastic:
        for _ in range(20):
            f = red.static_force(0.0, eta)
            step = np.linalg.solve(Ke + _geometric(red, eta), f)
            eta = eta + step
            if float(np.max(np.abs(step))) <= 1e-13 + 1e-10 * float(np.max(np.abs(eta))):
                break
        else:  # pragma: no cover - the gravity sag of a machine converges in a few steps
            raise ConvergenceError("static equilibrium under gravity did not converge")
    q_eq = red.position(np.concatenate((red.q_ref[dyn.index_actuated], eta)))[:-1]
    holding = np.zeros(n_a)
    if actuators == "free":
        red_f = Reduced(dyn, actuators="free", q_start=q_eq)
        zf = np.concatenate((q_eq[dyn.index_actuated], eta))
        holding = -red_f.static_force(0.0, zf)[:n_a]
        red_use = Reduced(
            dyn,
            actuators="free",
            q_start=q_eq,
            actuator_forces=ActuatorForces(np.array([0.0, 1.0]), np.column_stack((holding,) * 2)),
        )
    else:
        red_use = red
        zf = eta
    M, C, Gf, ev = red_use.reduced_matrices(0.0, zf)
    K = np.zeros_like(M)
    off = n_a if actuators == "free" else 0
    K[off:, off:] = Ke
    if dyn.gravity:
        K = K + _geometric(red_use, zf)
    K = 0.5 * (K + K.T)
    lam, V = sla.eigh(K, M)
    top = float(np.max(np.abs(lam))) if lam.size else 1.0
    lam = np.where(np.abs(lam) < 1e-9 * max(top, 1.0), 0.0, lam)
    if np.any(lam < 0):
        raise ConfigurationError(
            f"the linearised PKM is unstable at this configuration (negative stiffness "
            f"eigenvalue {float(lam.min()):.3g}): gravity exceeds the holding stiffness "
            "(free actuators under constant holding forces)"
        )
    omega = np.sqrt(lam)
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.where(omega > 0, np.einsum("ir,ij,jr->r", V, C, V) / (2.0 * omega), 0.0)
    zeta = np.clip(zeta, 0.0, 0.999)
    # in-plane share of the elastic energy of each mode
    Vel = V[off:]
    inplane = np.concatenate([b.direction == 2 for b in dyn.links])
    e_in = np.einsum("ir,ij,jr->r", Vel * inplane[:, None], Ke, Vel * inplane[:, None])
    e_all = np.einsum("ir,ij,jr->r", Vel, Ke, Vel)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(e_all > 0, e_in / e_all, 0.0)
    names = dyn.coordinate_names
    free_q = red_use.zi[red_use.free]
    return LinearizedPKM(
        dynamics=dyn,
        actuators=actuators,
        coordinates=tuple(names[k] for k in free_q),
        q=readonly(np.array(ev.q)),
        M=readonly(M),
        C=readonly(0.5 * (C + C.T)),
        K=readonly(K),
        G=readonly(np.array(Gf)),
        tcp_matrix=readonly(np.array(Gf[dyn.index_pose[:3]])),
        omega=readonly(omega),
        shapes=readonly(V),
        zeta=readonly(zeta),
        in_plane_share=readonly(share),
        holding_forces=readonly(holding),
    )


def linearized_matrices(dyn: PKMDynamics, actuators: str, q: Array) -> tuple[Array, Array]:
    """Reduced mass and stiffness at ``q`` (no equilibrium search, no stability check)."""
    red = Reduced(dyn, actuators=actuators, q_start=q)
    zf = np.array(red.q_ref[red.zi[red.free]])
    M, _, _, _ = red.reduced_matrices(0.0, zf)
    K = np.zeros_like(M)
    off = dyn.n_actuated if actuators == "free" else 0
    K[off:, off:] = dyn.stiffness
    if dyn.gravity:
        K = K + _geometric(red, zf)
    return M, 0.5 * (K + K.T)


def _geometric(red: Reduced, zf: Array) -> Array:
    """Stiffness of the gravity and constraint forces (no elastic part) by central
    differences of the reduced applied force."""
    dyn = red.dyn
    off = dyn.n_actuated if red.actuators == "free" else 0
    Ke = np.asarray(dyn.stiffness)

    def force(z: Array) -> Array:
        f = red.static_force(0.0, z)
        f[off:] += Ke @ z[off:]
        return f

    J = fd_jacobian(force, zf, _steps(red))
    return -0.5 * (J + J.T)


def linear_response(
    lin: LinearizedPKM,
    *,
    t_end: float,
    dt: float,
    impulse: ToolImpulse | None = None,
    tool_force: ToolForce | None = None,
    actuator_forces: ActuatorForces | None = None,
    start: str = "equilibrium",
) -> Any:
    """Exact response of the linearised PKM on a uniform time grid (the fast path).

    Parameters
    ----------
    lin : LinearizedPKM
        The linearised model.
    t_end, dt : float
        End time and output step [s].
    impulse : ToolImpulse, optional
        Tool-tip impulse at t = 0 [N s].
    tool_force : ToolForce, optional
        Tool-tip force history [N] (held linearly between samples: exact for it).
    actuator_forces : ActuatorForces, optional
        Actuator forces in addition to the holding forces (``actuators="free"`` only).
    start : {"equilibrium", "undeformed"}
        Start at the static equilibrium, or from the undeformed links (``eta = 0``: the
        gravity sag then rings).

    Returns
    -------
    PKMResponse
        ``formulation = "linear"``.

    References
    ----------
    Van Loan (1978) (first-order-hold discretisation); thesis section 2.2.3.
    """
    from flexpkm.dynamics.response import PKMResponse, time_grid

    if not isinstance(lin, LinearizedPKM):
        raise InputError(f"lin must be a LinearizedPKM, got {type(lin).__name__}")
    start = check_choice("start", start, ("equilibrium", "undeformed"))
    t = time_grid(t_end, dt)
    h = check_positive("dt", dt)
    dyn = lin.dynamics
    n = lin.n_dof
    na = dyn.n_actuated
    if actuator_forces is not None and lin.actuators != "free":
        raise InputError("actuator_forces need a model linearised with actuators='free'")
    Minv = np.linalg.inv(lin.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ lin.K, -Minv @ lin.C]])
    Bf = lin.tcp_matrix.T
    Bz = Bf
    if lin.actuators == "free":
        Sa = np.zeros((n, na))
        Sa[:na] = np.eye(na)
        Bz = np.hstack((Bf, Sa))
    nu = Bz.shape[1]
    Bs = np.vstack((np.zeros((n, nu)), Minv @ Bz))
    ns = 2 * n
    aug = np.zeros((ns + 2 * nu, ns + 2 * nu))
    aug[:ns, :ns] = A * h
    aug[:ns, ns : ns + nu] = Bs * h
    aug[ns : ns + nu, ns + nu :] = np.eye(nu)
    E = sla.expm(aug)
    Phi, G1, G2 = E[:ns, :ns], E[:ns, ns : ns + nu], E[:ns, ns + nu :]
    u = np.zeros((nu, t.size))
    if tool_force is not None:
        u[:3] = np.array([np.interp(t, tool_force.t, tool_force.force[k]) for k in range(3)])
    if actuator_forces is not None:
        u[3:] = np.array([np.interp(t, actuator_forces.t, row) for row in actuator_forces.forces])
    s = np.zeros((ns, t.size))
    z_eq = lin.q[np.concatenate((dyn.index_actuated, dyn.index_elastic))]
    off = na if lin.actuators == "free" else 0
    if start == "undeformed":
        s[off:n, 0] = -z_eq[na:]
    if impulse is not None:
        s[n:, 0] += Minv @ (Bf @ impulse.impulse)
    du = np.diff(u, axis=1)
    for k in range(t.size - 1):
        s[:, k + 1] = Phi @ s[:, k] + G1 @ u[:, k] + G2 @ du[:, k]
    z, zd = s[:n], s[n:]
    q = lin.q[:, None] + lin.G @ z
    qd = lin.G @ zd
    tcp_eq = lin.q[dyn.index_pose[:3]]
    tcp = tcp_eq[:, None] + lin.tcp_matrix @ z
    if lin.actuators == "free":
        # rigid kinematics of the moving actuators (linearised: eta held at zero)
        tcp_rigid = tcp - lin.tcp_matrix[:, off:] @ (z[off:] + z_eq[na:, None])
    else:
        tcp_rigid = np.repeat(_rigid_tcp(lin)[:, None], t.size, axis=1)
    kinetic = 0.5 * np.einsum("it,ij,jt->t", zd, lin.M, zd)
    potential = 0.5 * np.einsum("it,ij,jt->t", z, lin.K, z)
    energy = np.vstack((kinetic, np.zeros_like(kinetic), potential))
    conservative = (
        not np.any(lin.C)
        and (tool_force is None or not np.any(tool_force.force))
        and (actuator_forces is None or not np.any(actuator_forces.forces))
    )
    return PKMResponse(
        t=readonly(t),
        tcp=readonly(tcp),
        tcp_rigid=readonly(tcp_rigid),
        q=readonly(q),
        qdot=readonly(qd),
        energy=readonly(energy),
        conservative=conservative,
        linear_freq_hz=lin.freq_hz,
        formulation="linear",
        coordinate_names=dyn.coordinate_names,
        n_evaluations=0,
    )


def _rigid_tcp(lin: LinearizedPKM) -> Array:
    """Tool tip of the rigid machine at the linearisation's actuated joints."""
    return np.array(lin.dynamics.q0()[lin.dynamics.index_pose[:3]])


__all__ = ["LinearizedPKM", "linear_response", "linearize"]
