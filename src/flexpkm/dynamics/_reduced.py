"""The independent-coordinate form of the PKM equations (thesis eq. 2.27–2.36), internal.

Independent coordinates ``z = [q_a, eta]``, dependent ``d = [q_p, x]``.  At every
evaluation the closures are solved for ``d`` (the forward kinematics of the elastic
machine, warm-started from the previous solution), then

    q' = G z',   G = [I; -Phi_d^-1 Phi_z],   q'' = G z'' + g0,   g0 = [0; Phi_d^-1 gamma],

and ``G_f^T M G_f z_f'' = G_f^T (Q + Q_ext - h - M g0 - M G_p z_p'')`` for the free part
``z_f`` of ``z`` (the actuated joints are free under actuator forces, prescribed under a
trajectory, held otherwise).

With ``kernel="compiled"`` (or ``"auto"`` and a C compiler) the same evaluation runs in the
compiled kernel of :mod:`flexpkm.dynamics._native`, a port of this module's numpy code
(``PKMDynamics._geometry``, ``_inertia``, ``_closure`` and :meth:`Reduced.evaluate`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flexpkm.dynamics._native import Kernel, library_for
from flexpkm.dynamics.inputs import ActuatorForces, ActuatorTrajectory, ToolForce
from flexpkm.dynamics.pkm import (
    CLOSURE_MAX_ITER,
    CLOSURE_TOL,
    PKMDynamics,
    Terms,
    closure_failed,
    closure_singular,
)
from flexpkm.errors import ConfigurationError, ConvergenceError

Array = NDArray[np.float64]

#: Largest entry of the inverse closure Jacobian (per metre of closure error) before a
#: configuration counts as singular.
SINGULAR = 1e8


def _singular_configuration() -> ConfigurationError:
    return ConfigurationError(
        "singular configuration: the passive joints and the pose no longer follow "
        "from the actuated joints (parallel singularity)"
    )


@dataclass
class Evaluation:
    """One evaluation of the reduced equations (internal)."""

    q: Array  # (n,) coordinates
    qd: Array  # (n,) velocities
    terms: Terms
    G: Array  # (n, n_z) velocity map of all independent coordinates
    accel: Array  # (n_f,) free accelerations


class Reduced:
    """The reduced equations of one simulation set-up (internal, holds the warm start)."""

    def __init__(
        self,
        dyn: PKMDynamics,
        *,
        actuators: str,
        trajectory: ActuatorTrajectory | None = None,
        tool_force: ToolForce | None = None,
        actuator_forces: ActuatorForces | None = None,
        q_start: Array | None = None,
        kernel: str = "numpy",
    ) -> None:
        self.dyn = dyn
        n = dyn.n_coordinates
        self.n = n
        ia, ie = dyn.index_actuated, dyn.index_elastic
        self.zi = np.concatenate((ia, ie))
        self.dep = np.concatenate((dyn.index_passive, dyn.index_pose))
        self.actuators = actuators  # "locked", "prescribed", "free"
        nz = self.zi.size
        na = ia.size
        if actuators == "free":
            self.free = np.arange(nz)  # positions in z
            self.presc = np.zeros(0, dtype=np.int64)
        else:
            self.free = np.arange(na, nz)
            self.presc = np.arange(na)
        self.trajectory = trajectory
        self.tool_force = tool_force
        self.actuator_forces = actuator_forces
        q0 = dyn.q0() if q_start is None else q_start
        self.q_ref = np.append(np.asarray(q0, dtype=float), 0.0)
        self._warm = self.q_ref.copy()
        self._z_prev: Array | None = None
        self._Gd_prev: Array | None = None
        self.n_eval = 0
        self.max_eval: int | None = None
        lib = library_for(kernel, dyn, self.zi.size, self.dep.size)
        self._kernel = (
            None
            if lib is None
            else Kernel(
                lib,
                dyn,
                zi=self.zi,
                dep=self.dep,
                free=self.free,
                presc=self.presc,
                warm=self.q_ref,
                tol=CLOSURE_TOL,
                max_iter=CLOSURE_MAX_ITER,
                singular=SINGULAR,
            )
        )
        # free and prescribed coordinates are contiguous ranges of z
        self._fs = slice(int(self.free[0]), int(self.free[-1]) + 1) if self.free.size else None
        self._ps = slice(0, int(self.presc.size))
        if self._kernel is not None and trajectory is None and self.presc.size:
            self._kernel.buf["z"][self._ps] = self.q_ref[dyn.index_actuated]  # held joints

    @property
    def compiled(self) -> bool:
        """Whether the compiled kernel evaluates this set-up."""
        return self._kernel is not None

    @property
    def n_free(self) -> int:
        """Number of free coordinates."""
        return int(self.free.size)

    def prescribed(self, t: float) -> tuple[Array, Array, Array]:
        """Prescribed actuated joints: values, velocities, accelerations at ``t``."""
        na = self.presc.size
        if self.trajectory is not None:
            return self.trajectory.at(t)
        qa = self.q_ref[self.dyn.index_actuated]
        return qa.copy(), np.zeros(na), np.zeros(na)

    def full_z(self, t: float, zf: Array, zfd: Array) -> tuple[Array, Array, Array]:
        """All independent coordinates, velocities and the prescribed accelerations."""
        nz = self.zi.size
        z = np.empty(nz)
        zd = np.empty(nz)
        zdd_p = np.zeros(self.presc.size)
        z[self.free] = zf
        zd[self.free] = zfd
        if self.presc.size:
            p, pd, pdd = self.prescribed(t)
            z[self.presc], zd[self.presc], zdd_p = p, pd, pdd
        return z, zd, zdd_p

    def position(self, z: Array) -> Array:
        """Coordinates ``q`` (extended by one slot) for independent coordinates ``z``."""
        k = self._kernel
        if k is not None:
            q = k.buf["q"]
            q[:] = k.buf["warm"]
            q[self.zi] = z
            self._raise(k.closure(), counted=False)
            k.buf["warm"][:] = q
            return np.array(q)
        qe = self._warm.copy()
        qe[self.zi] = z
        qe, _ = self.dyn._closure(qe)
        self._warm = qe
        return qe

    def _count(self) -> None:
        self.n_eval += 1
        if self.max_eval is not None and self.n_eval > self.max_eval:
            raise ConvergenceError(
                f"more than {self.max_eval} evaluations (the step size collapsed)"
            )

    def _raise(self, status: int, *, counted: bool = True) -> None:
        """The numpy path's errors, in its order, for a status of the compiled kernel."""
        if status == 1:
            raise closure_singular()
        if status == 2:
            assert self._kernel is not None
            raise closure_failed(CLOSURE_MAX_ITER, self._kernel.residual)
        if counted:
            self._count()
        if status == 3:
            raise _singular_configuration()
        if status == 4:
            raise np.linalg.LinAlgError("Singular matrix")

    def _compiled(self, t: float, zf: Array, zfd: Array, *, accel: bool) -> Kernel:
        """One evaluation in the compiled kernel (inputs written into its buffers)."""
        k = self._kernel
        assert k is not None
        b = k.buf
        if self._fs is not None:
            b["z"][self._fs] = zf
            b["zd"][self._fs] = zfd
        if self.trajectory is not None:
            p, pd, pdd = self.trajectory.at(t)
            b["z"][self._ps], b["zd"][self._ps], b["zdd_p"][self._ps] = p, pd, pdd
        if accel:
            if self.tool_force is not None:
                b["fext"][self.dyn.index_pose[:3]] = self.tool_force.at(t)
            if self.actuator_forces is not None:
                b["fext"][self.dyn.index_actuated] = self.actuator_forces.at(t)
        bodies = self.actuators == "free" or not accel
        self._raise(k.evaluate(accel=accel, bodies=bodies))
        return k

    def accelerations(self, t: float, zf: Array, zfd: Array) -> Array:
        """The free accelerations at ``t`` (the integrator's right-hand side), (n_f,)."""
        if self._kernel is None:
            return self.evaluate(t, zf, zfd).accel
        return np.array(self._compiled(t, zf, zfd, accel=True).buf["acc"][: self.n_free])

    def evaluate(self, t: float, zf: Array, zfd: Array, *, accel: bool = True) -> Evaluation:
        """Closure, velocities, terms and (optionally) the free accelerations at ``t``."""
        dyn = self.dyn
        if self._kernel is not None:
            b = self._compiled(t, zf, zfd, accel=accel).buf
            n = self.n
            q = np.array(b["q"][:n])
            terms = Terms(
                M=np.array(b["M"]),
                h=np.array(b["h"]),
                Q=np.array(b["Q"]),
                phi=np.array(b["phi"]),
                phi_q=np.array(b["phi_q"]),
                gamma=np.array(b["gamma"]),
                tcp=q[dyn.index_pose[:3]],
                energy=np.array(b["energy"]),
            )
            out = np.array(b["acc"][: self.n_free]) if accel else np.zeros(0)
            return Evaluation(q, np.array(b["qd"][:n]), terms, np.array(b["G"]), out)
        z, zd, zdd_p = self.full_z(t, zf, zfd)
        qe = self._warm.copy()
        qe[self.zi] = z
        if self._z_prev is not None and self._Gd_prev is not None:
            # tangent predictor: the closure then converges in one evaluation
            qe[self.dep] += self._Gd_prev @ (z - self._z_prev)
        qe, geo = dyn._closure(qe)
        self._warm = qe
        self._count()
        Pq = geo.phi_q
        Pd = Pq[:, self.dep]
        rhs = np.column_stack((Pq[:, self.zi], np.eye(Pd.shape[0])))
        lu: Array = np.asarray(np.linalg.solve(Pd, rhs), dtype=float)
        Gd = -lu[:, : self.zi.size]
        Pd_inv = lu[:, self.zi.size :]
        if not np.all(np.isfinite(lu)) or float(np.max(np.abs(Pd_inv))) > SINGULAR:
            raise _singular_configuration()
        self._z_prev, self._Gd_prev = z, Gd
        n = self.n
        G = np.zeros((n, self.zi.size))
        G[self.zi, np.arange(self.zi.size)] = 1.0
        G[self.dep] = Gd
        qd = np.zeros(n + 1)
        qd[:n] = G @ zd
        terms = dyn._inertia(geo, qd, bodies=self.actuators == "free" or not accel)
        if not accel:
            return Evaluation(qe[:n], qd[:n], terms, G, np.zeros(0))
        M = terms.M
        g0 = np.zeros(n)
        g0[self.dep] = Pd_inv @ terms.gamma
        f = terms.Q - terms.h - M @ g0
        if self.tool_force is not None:
            f[dyn.index_pose[:3]] += self.tool_force.at(t)
        if self.actuator_forces is not None:
            f[dyn.index_actuated] += self.actuator_forces.at(t)
        if self.presc.size:
            f -= M @ (G[:, self.presc] @ zdd_p)
        Gf = G[:, self.free]
        A = Gf.T @ M @ Gf
        acc: Array = np.asarray(np.linalg.solve(A, Gf.T @ f), dtype=float)
        return Evaluation(qe[:n], qd[:n], terms, G, acc)

    def actuator_forces_of(self, t: float, ev: Evaluation) -> Array:
        """Actuator forces that realise the prescribed motion at ``ev`` (inverse dynamics)."""
        dyn = self.dyn
        _, _, zdd_p = self.full_z(t, np.zeros(self.n_free), np.zeros(self.n_free))
        zdd = np.zeros(self.zi.size)
        zdd[self.free] = ev.accel
        zdd[self.presc] = zdd_p
        Pq = ev.terms.phi_q
        g0 = np.zeros(self.n)
        g0[self.dep] = np.linalg.solve(Pq[:, self.dep], ev.terms.gamma)
        M = ev.terms.M
        f = ev.terms.Q - ev.terms.h
        if self.tool_force is not None:
            f = f.copy()
            f[dyn.index_pose[:3]] += self.tool_force.at(t)
        res = ev.G.T @ (M @ (ev.G @ zdd + g0) - f)
        out: Array = res[self.presc]
        return out

    def reduced_matrices(self, t: float, zf: Array) -> tuple[Array, Array, Array, Evaluation]:
        """Reduced mass matrix, damping matrix and the free part of ``G`` at rest."""
        ev = self.evaluate(t, zf, np.zeros_like(zf), accel=False)
        Gf = ev.G[:, self.free]
        M = Gf.T @ ev.terms.M @ Gf
        C = Gf.T @ self.dyn.damping @ Gf
        return 0.5 * (M + M.T), C, Gf, ev

    def static_force(self, t: float, zf: Array) -> Array:
        """Reduced applied force ``G_f^T (Q + Q_ext - M G_p z_p'')`` at rest, (n_f,)."""
        ev = self.evaluate(t, zf, np.zeros_like(zf), accel=False)
        f = np.array(ev.terms.Q)
        if self.tool_force is not None:
            f[self.dyn.index_pose[:3]] += self.tool_force.at(t)
        if self.actuator_forces is not None:
            f[self.dyn.index_actuated] += self.actuator_forces.at(t)
        Gf = ev.G[:, self.free]
        out: Array = Gf.T @ f
        return out


def fd_jacobian(func: Callable[[Array], Array], x: Array, step: Array) -> Array:
    """Central-difference Jacobian of ``func`` at ``x`` with per-coordinate steps."""
    if x.size == 0:
        return np.zeros((func(x).size, 0))
    cols = []
    for k in range(x.size):
        dx = np.zeros_like(x)
        dx[k] = step[k]
        cols.append((func(x + dx) - func(x - dx)) / (2.0 * step[k]))
    return np.column_stack(cols)


__all__ = ["Evaluation", "Reduced", "fd_jacobian"]
