"""Coupled rigid–flexible dynamics of a 3×PPRS machine by the assumed-mode method.

Generalised coordinates (thesis section 2.1): ``q = [q_a, q_p, x, eta]`` — the actuated
joints (``theta_i`` rail, ``q_i`` slide), the passive revolutes ``phi_i``, the tool-frame
pose ``x = (x, y, z, a, b, c)`` of the platform and the modal coordinates of every link
(out-of-plane first, then in-plane, link by link).  The bodies are

* per chain, the rail carriage and its column (body 1, after ``theta_i``): point masses
  at the column foot and at mid-column [E];
* the slide carriage / joint housing (body 2, after ``q_i``): a point mass at the revolute;
* the link (body 3, after ``phi_i``): an Euler–Bernoulli beam whose points are
  ``r(x) = B + x e1 + w_out(x) e2 + w_in(x) e3`` (``e1`` along the link, ``e2`` the
  revolute axis, ``e3 = e1 × e2``);
* the platform + spindle: a rigid body with its inertia.

The equations of motion are written in Kane's form, ``M(q) q'' + h(q, q') = Q``,
``h = sum_bodies J^T m (J' q')`` (the Coriolis/centrifugal terms of eq. 2.20/2.24).  The
link's inertia enters through the Gram matrix of its basis ``[1, x, phi_1, ...]``
(:class:`~flexpkm.dynamics.basis.LinkBasis`): with the partial-velocity vectors
``P_j`` and bias accelerations ``beta_j`` of the basis, ``M = sum G_jl P_j^T P_l`` and
``h = sum G_jl P_j^T beta_l`` exactly (every rigid–elastic coupling term).  Hand-derived;
verified against Lagrange's equations by finite differences (tests).  The loop closures
(eq. 2.25) are ``S_i(q) = t + R s_i`` with the elastic link end
``S_i = B + L e1 + w_out(L) e2 + w_in(L) e3``.

References
----------
Thesis eq. (2.1)–(2.8), (2.17)–(2.26), section 2.2.1; T. R. Kane, D. A. Levinson,
*Dynamics: Theory and Applications* (1985) ch. 6 (generalised inertia forces);
A. A. Shabana, *Dynamics of Multibody Systems*, 3rd ed. (2005) ch. 5 (floating frame
of reference, shape integrals).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_nonnegative, describe, readonly
from flexpkm.beams import LinkProperties
from flexpkm.dynamics.basis import LinkBasis, ShapeSpec, link_basis
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.kinematics import (
    ParallelMachine,
    ResolvedConfiguration,
    configuration_or_first,
    machine_from_model,
    rotation,
)
from flexpkm.models.pkm import PKMModel

Array = NDArray[np.float64]

#: Standard gravity [m/s^2].
STANDARD_GRAVITY = 9.80665

#: Thesis defaults (section 2.2.3, Table 2.3): first two fixed-mass / pinned-pinned modes.
DEFAULT_OUT_OF_PLANE: tuple[tuple[str, int], ...] = (("fixed-mass", 1), ("fixed-mass", 2))
DEFAULT_IN_PLANE: tuple[tuple[str, int], ...] = (("pinned-pinned", 1), ("pinned-pinned", 2))


#: Largest loop-closure residual of the forward kinematics of the elastic machine [m].
CLOSURE_TOL = 1e-14

#: Most Newton iterations of that closure.
CLOSURE_MAX_ITER = 30


def closure_singular() -> ConfigurationError:
    """The error of a singular closure Jacobian (internal, shared with the kernel)."""
    return ConfigurationError("closure of the elastic machine is singular (parallel singularity)")


def closure_failed(max_iter: int, residual: float) -> ConvergenceError:
    """The error of a closure that did not converge (internal, shared with the kernel)."""
    return ConvergenceError(
        f"closure of the elastic machine did not converge in {max_iter} Newton steps "
        f"(residual {residual:.3g} m)"
    )


def _cross(a: Array, b: Array) -> Array:
    """Cross product over the last axis (broadcasting), faster than ``np.cross`` here."""
    a2 = np.concatenate((a, a), axis=-1)
    b2 = np.concatenate((b, b), axis=-1)
    out: Array = a2[..., 1:4] * b2[..., 2:5] - a2[..., 2:5] * b2[..., 1:4]
    return out


def _rodrigues(axis: Array, angle: Array) -> Array:
    """Rotations about the fixed unit ``axis`` (3,) by ``angle`` (n,), shape (n, 3, 3)."""
    x, y, z = axis
    c, s = np.cos(angle), np.sin(angle)
    t = 1.0 - c
    return np.stack(
        (
            np.stack((c + t * x * x, t * x * y - s * z, t * x * z + s * y), -1),
            np.stack((t * x * y + s * z, c + t * y * y, t * y * z - s * x), -1),
            np.stack((t * x * z - s * y, t * y * z + s * x, c + t * z * z), -1),
        ),
        -2,
    )


@dataclass(frozen=True)
class PointBody:
    """A point mass fixed in one body of every chain.

    Attributes
    ----------
    body : int
        Index of the chain body (0 = after the first joint).
    mass : float
        [kg].
    offset : (3,) array
        Position in that body's frame, relative to its joint point [m].
    name : str
    """

    body: int
    mass: float
    offset: Array
    name: str


@dataclass(frozen=True, eq=False)
class Terms:
    """The dynamic terms at one state ``(q, q')`` (arrays read-only).

    Attributes
    ----------
    M : (n, n) array
        Mass matrix [kg, kg m, kg m^2].
    h : (n,) array
        Velocity-dependent inertia terms ``J^T m J' q'`` (Coriolis, centrifugal).
    Q : (n,) array
        Generalised applied forces: gravity, elastic, damping (no external input).
    phi : (n_c,) array
        Loop-closure residuals ``S_i - (t + R s_i)`` [m].
    phi_q : (n_c, n) array
        Their Jacobian.
    gamma : (n_c,) array
        ``-(d/dt phi_q) q'``: the acceleration-level right-hand side.
    tcp : (3,) array
        Tool-tip position [m].
    energy : (3,) array
        Kinetic, gravitational and elastic energy [J].
    """

    M: Array
    h: Array
    Q: Array
    phi: Array
    phi_q: Array
    gamma: Array
    tcp: Array
    energy: Array


@dataclass(eq=False)
class _Geometry:
    """Positions and partial velocities at one ``q`` (internal, per evaluation)."""

    q: Array
    offs: list[Array | None]
    axes: list[Array]
    disps: list[Array | None]
    bodies: list[tuple[Array, Array, Array, Array]]
    x: Array
    Rp: Array
    W: Array
    Rs: Array
    e1: Array
    d: Array
    eta: Array
    P: Array
    phi: Array
    phi_q: Array


@dataclass(frozen=True, eq=False)
class PKMDynamics:
    """Assumed-mode model of a 3×PPRS machine with flexible links (thesis section 2.1).

    Build it with :func:`pkm_dynamics`.  Coordinates ``q = [q_a, q_p, x, eta]``
    (:attr:`coordinate_names`); every method takes and returns SI values (m, rad).

    Attributes
    ----------
    model : PKMModel
        The machine.
    configuration : ResolvedConfiguration
        The configuration the model starts from (rigid kinematics, ``eta = 0``).
    machine : ParallelMachine
        Its kinematics.
    links : tuple of LinkBasis
        Per chain, the assumed-mode basis of the link.
    platform_mass : float
        Platform + spindle [kg] (``n r m_link`` when a mass ratio is given).
    platform_inertia : (3, 3) array
        About its centre, in the tool frame [kg m^2].
    bodies : tuple of PointBody
        The rigid bodies of every chain (carriage, column, housing).
    gravity : float
        Gravitational acceleration along -z [m/s^2] (0: off).
    zeta : float
        Modal damping ratio of the links' elastic coordinates [-].
    actuator_damping, revolute_damping : float
        Viscous joint damping [N s/m or N m s/rad].
    """

    model: PKMModel
    configuration: ResolvedConfiguration
    machine: ParallelMachine
    links: tuple[LinkBasis, ...]
    platform_mass: float
    platform_inertia: Array
    bodies: tuple[PointBody, ...]
    gravity: float
    zeta: float
    actuator_damping: float
    revolute_damping: float
    _kinds: tuple[str, ...] = field(repr=False)
    _axes: Array = field(repr=False)  # (n_j, 3) joint axes (local)
    _origins: Array = field(repr=False)  # (n_ch, n_j, 3) joint origins (local)
    _has_origin: tuple[bool, ...] = field(repr=False)
    _base: Array = field(repr=False)  # (n_ch, 3, 3) base rotations
    _tip_dir: Array = field(repr=False)  # (3,) link direction in the last joint frame
    _cidx: NDArray[np.int64] = field(repr=False)  # (n_ch, n_j) chain joints in q
    _eidx: NDArray[np.int64] = field(repr=False)  # (n_ch, ne) eta in q (pad: n)
    _lidx: NDArray[np.int64] = field(repr=False)  # (n_ch, n_j + ne) link coordinates
    _emask: Array = field(repr=False)  # (n_ch, ne) 1 for a real shape, 0 for a pad
    _dir_out: NDArray[np.bool_] = field(repr=False)  # (n_ch, ne) out-of-plane shape
    _arange_e: NDArray[np.int64] = field(repr=False)
    _gram: Array = field(repr=False)  # (n_ch, ne + 2, ne + 2)
    _first: Array = field(repr=False)  # (n_ch, ne + 2)
    _tip_values: Array = field(repr=False)  # (n_ch, ne)
    _bL: Array = field(repr=False)  # (n_ch, ne + 2) basis at x = L
    _length: Array = field(repr=False)  # (n_ch,)
    _crow: NDArray[np.int64] = field(repr=False)  # (n_ch, 3) closure rows
    _ix: NDArray[np.int64] = field(repr=False)
    _ie: NDArray[np.int64] = field(repr=False)
    _K: Array = field(repr=False)
    _D: Array = field(repr=False)
    _c_joint: Array = field(repr=False)

    # ------------------------------------------------------------------ sizes and names
    @property
    def n_chains(self) -> int:
        """Number of chains."""
        return self.machine.n_chains

    @property
    def n_actuated(self) -> int:
        """Number of actuated joints."""
        return self.machine.n_actuated

    @property
    def n_passive(self) -> int:
        """Number of passive joints."""
        return len(self.machine.passive_names)

    @property
    def n_elastic(self) -> int:
        """Number of modal coordinates (all links)."""
        return sum(b.n_shapes for b in self.links)

    @property
    def n_coordinates(self) -> int:
        """Size of ``q``."""
        return self.n_actuated + self.n_passive + 6 + self.n_elastic

    @property
    def n_constraints(self) -> int:
        """Number of loop-closure equations."""
        return 3 * self.n_chains

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        """Names of the entries of ``q``."""
        eta = tuple(f"eta{i + 1}[{c}]" for i, b in enumerate(self.links) for c in b.choices)
        return (*self.machine.actuated_names, *self.machine.passive_names, *"xyzabc", *eta)

    @property
    def index_actuated(self) -> NDArray[np.int64]:
        """Positions of ``q_a`` in ``q``."""
        return np.arange(self.n_actuated)

    @property
    def index_passive(self) -> NDArray[np.int64]:
        """Positions of ``q_p`` in ``q``."""
        return self.n_actuated + np.arange(self.n_passive)

    @property
    def index_pose(self) -> NDArray[np.int64]:
        """Positions of the pose ``x`` in ``q``."""
        return self.n_actuated + self.n_passive + np.arange(6)

    @property
    def index_elastic(self) -> NDArray[np.int64]:
        """Positions of ``eta`` in ``q``."""
        return self.n_actuated + self.n_passive + 6 + np.arange(self.n_elastic)

    @property
    def link_mass(self) -> float:
        """Mass of one link [kg]."""
        return self.links[0].mass

    @property
    def stiffness(self) -> Array:
        """Elastic stiffness of ``eta`` (block diagonal by link) [N/m]."""
        return self._K

    @property
    def damping(self) -> Array:
        """Damping matrix of the whole ``q`` (links' modal damping, joint dampers)."""
        n = self.n_coordinates
        D = np.zeros((n, n))
        ie = self.index_elastic
        D[np.ix_(ie, ie)] = self._D
        D[: self.n_actuated + self.n_passive, : self.n_actuated + self.n_passive] = np.diag(
            self._c_joint
        )
        return readonly(D)

    @property
    def is_damped(self) -> bool:
        """Whether any damping is present."""
        return bool(np.any(self._D) or np.any(self._c_joint))

    def q0(self) -> Array:
        """Coordinates of the start configuration (``eta = 0``)."""
        st = self.configuration.state
        q = np.zeros(self.n_coordinates)
        q[self.index_actuated] = st.actuated
        q[self.index_passive] = st.passive
        q[self.index_pose] = st.pose
        return readonly(q)

    # ------------------------------------------------------------------ kinematics
    def _split(self, q: Array) -> Array:
        """Joint values per chain, (n_ch, n_j)."""
        return np.asarray(q[self._cidx], dtype=float)

    def _geometry(self, q: Array) -> _Geometry:
        """Positions, partial velocities and loop closures at ``q`` (no velocities)."""
        qc = self._split(q)
        n_ch, n_j = qc.shape
        R = self._base
        p = np.zeros((n_ch, 3))
        Jp = np.zeros((n_ch, n_j, 3))
        Jw = np.zeros((n_ch, n_j, 3))
        offs, axes, disps, bodies = [], [], [], []
        for k, kind in enumerate(self._kinds):
            if self._has_origin[k]:
                off = np.einsum("cij,cj->ci", R, self._origins[:, k])
                Jp = Jp + _cross(Jw, off[:, None, :])
                p = p + off
            else:
                off = None
            axis = np.einsum("cij,j->ci", R, self._axes[k])
            disp = None
            if kind == "R":
                Jw = Jw.copy()
                Jw[:, k] = axis
                R = np.matmul(R, _rodrigues(self._axes[k], qc[:, k]))
            else:
                disp = axis * qc[:, k, None]
                Jp = Jp + _cross(Jw, disp[:, None, :])
                Jp[:, k] = axis
                p = p + disp
            offs.append(off)
            axes.append(axis)
            disps.append(disp)
            bodies.append((p, R, Jp, Jw))
        x = q[self._ix]
        Rp = rotation(x[3], x[4], x[5])
        ca, sa, cb, sb = math.cos(x[3]), math.sin(x[3]), math.cos(x[4]), math.sin(x[4])
        W = np.array([[1.0, 0.0, sb], [0.0, ca, -sa * cb], [0.0, sa, ca * cb]])
        Rs = (Rp @ self.machine.platform_points).T  # (n_ch, 3)
        # links: basis partial velocities P (n_ch, n_b, n_loc, 3)
        pB, _, JpB, JwL = bodies[-1]
        e1 = np.einsum("cij,j->ci", R, self._tip_dir)
        e2 = axes[-1]
        e3 = _cross(e1, e2)
        d = np.where(self._dir_out[:, :, None], e2[:, None, :], e3[:, None, :])  # (c, ne, 3)
        eta = q[self._eidx] * self._emask  # (c, ne)
        ne = eta.shape[1]
        P = np.zeros((n_ch, ne + 2, n_j + ne, 3))
        P[:, 0, :n_j] = JpB
        P[:, 1, :n_j] = _cross(JwL, e1[:, None, :])
        if ne:
            P[:, 2:, :n_j] = eta[:, :, None, None] * _cross(JwL[:, None, :, :], d[:, :, None, :])
            P[:, 2 + self._arange_e, n_j + self._arange_e] = d * self._emask[:, :, None]
        tipv = self._tip_values
        S = pB + self._length[:, None] * e1 + np.einsum("ce,cex->cx", tipv * eta, d)
        phi = (S - (x[:3] + Rs)).ravel()
        n = self.n_coordinates
        phi_q = np.zeros((3 * n_ch, n + 1))
        blk = np.einsum("cj,cjsx->cxs", self._bL, P)  # (c, 3, n_loc)
        rows = self._crow
        phi_q[rows[:, :, None], self._lidx[:, None, :]] = blk
        skewW = _cross(W.T[None, :, :], Rs[:, None, :])  # (c, 3 angles, 3)
        for i in range(n_ch):
            phi_q[3 * i : 3 * i + 3, self._ix[:3]] = -np.eye(3)
            phi_q[3 * i : 3 * i + 3, self._ix[3:]] = -skewW[i].T
        return _Geometry(
            q=q,
            offs=offs,
            axes=axes,
            disps=disps,
            bodies=bodies,
            x=x,
            Rp=Rp,
            W=W,
            Rs=Rs,
            e1=e1,
            d=d,
            eta=eta,
            P=P,
            phi=phi,
            phi_q=phi_q[:, :n],
        )

    def _inertia(self, geo: _Geometry, qd: Array, *, bodies: bool = True) -> Terms:
        """Mass matrix, inertia terms, applied forces and gamma at ``geo`` with ``q'``.

        ``bodies=False`` leaves out the carriages, columns and housings: their terms lie
        in the actuated rows and columns only, which held or prescribed actuators project
        out of the reduced equations.
        """
        n = self.n_coordinates
        g = self.gravity
        qdc = self._split(qd)
        n_ch = qdc.shape[0]
        w = np.zeros((n_ch, 3))
        ab = np.zeros((n_ch, 3))
        alb = np.zeros((n_ch, 3))
        vel = []
        for k, kind in enumerate(self._kinds):
            off = geo.offs[k]
            if off is not None:
                ab = ab + _cross(alb, off) + _cross(w, _cross(w, off))
            axis = geo.axes[k]
            if kind == "R":
                alb = alb + _cross(w, axis) * qdc[:, k, None]
                w = w + axis * qdc[:, k, None]
            else:
                disp = geo.disps[k]
                assert disp is not None
                wa = _cross(w, axis)
                ab = (
                    ab + _cross(alb, disp) + _cross(w, _cross(w, disp)) + 2.0 * wa * qdc[:, k, None]
                )
            vel.append((w, ab, alb))
        M = np.zeros((n + 1, n + 1))
        h = np.zeros(n + 1)
        Q = np.zeros(n + 1)
        V_g = 0.0
        cidx = self._cidx
        # chain point bodies
        for b in self.bodies if bodies else ():
            p1, R1, Jp1, Jw1 = geo.bodies[b.body]
            w1, ab1, alb1 = vel[b.body]
            r = np.einsum("cij,j->ci", R1, b.offset)
            Jv = Jp1 + _cross(Jw1, r[:, None, :])  # (c, n_j, 3)
            beta = ab1 + _cross(alb1, r) + _cross(w1, _cross(w1, r))
            M[cidx[:, :, None], cidx[:, None, :]] += b.mass * np.matmul(Jv, np.swapaxes(Jv, 1, 2))
            h[cidx] += b.mass * np.einsum("csx,cx->cs", Jv, beta)
            Q[cidx] -= b.mass * g * Jv[:, :, 2]
            V_g += b.mass * g * float(np.sum(p1[:, 2] + r[:, 2]))
        # links
        wL, abB, albL = vel[-1]
        e1, d, eta, P = geo.e1, geo.d, geo.eta, geo.P
        etad = qd[self._eidx] * self._emask
        ne = eta.shape[1]
        beta = np.empty((n_ch, ne + 2, 3))
        beta[:, 0] = abB
        beta[:, 1] = _cross(albL, e1) + _cross(wL, _cross(wL, e1))
        if ne:
            wd = _cross(wL[:, None, :], d)
            beta[:, 2:] = (
                eta[:, :, None] * (_cross(albL[:, None, :], d) + _cross(wL[:, None, :], wd))
                + 2.0 * etad[:, :, None] * wd
            )
        GP = np.einsum("cjl,clsx->cjsx", self._gram, P)
        lidx = self._lidx
        M[lidx[:, :, None], lidx[:, None, :]] += np.einsum("cjsx,cjtx->cst", GP, P)
        h[lidx] += np.einsum("cjsx,cjx->cs", GP, beta)
        Q[lidx] -= g * np.einsum("cj,cjs->cs", self._first, P[..., 2])
        pB = geo.bodies[-1][0]
        V_g += g * float(
            np.sum(
                self._first[:, 0] * pB[:, 2]
                + self._first[:, 1] * e1[:, 2]
                + np.sum(self._first[:, 2:] * eta * d[:, :, 2], axis=1)
            )
        )
        gamma = -np.einsum("cj,cjx->cx", self._bL, beta)
        # platform
        ix = self._ix
        x, xd = geo.x, qd[ix]
        W, Rp, Rs = geo.W, geo.Rp, geo.Rs
        ca, sa, cb, sb = math.cos(x[3]), math.sin(x[3]), math.cos(x[4]), math.sin(x[4])
        ad = xd[3:]
        om = W @ ad
        wdot_b = np.array(
            [
                cb * ad[1] * ad[2],
                -sa * ad[0] * ad[1] + (sa * sb * ad[1] - ca * cb * ad[0]) * ad[2],
                ca * ad[0] * ad[1] + (-sa * cb * ad[0] - ca * sb * ad[1]) * ad[2],
            ]
        )
        gamma += _cross(wdot_b, Rs) + _cross(om, _cross(om, Rs))
        m = self.platform_mass
        Rc = Rp @ self.machine.platform_centre
        GC = np.zeros((3, 6))
        GC[:, :3] = np.eye(3)
        GC[:, 3:] = _cross(W.T, Rc[None, :]).T
        betaC = _cross(wdot_b, Rc) + _cross(om, _cross(om, Rc))
        Iw = Rp @ self.platform_inertia @ Rp.T
        Mx = m * (GC.T @ GC)
        Mx[3:, 3:] += W.T @ Iw @ W
        M[ix[:, None], ix[None, :]] += Mx
        hx = m * (GC.T @ betaC)
        hx[3:] += W.T @ (Iw @ wdot_b + _cross(om, Iw @ om))
        h[ix] += hx
        Q[ix] -= m * g * GC[2]
        V_g += m * g * float(x[2] + Rc[2])
        ie = self._ie
        eta_all, etad_all = geo.q[ie], qd[ie]
        Q[ie] -= self._K @ eta_all + self._D @ etad_all
        nj = self.n_actuated + self.n_passive
        Q[:nj] -= self._c_joint * qd[:nj]
        M = M[:n, :n]
        M = 0.5 * (M + M.T)
        E_kin = 0.5 * float(qd[:n] @ M @ qd[:n])
        E_el = 0.5 * float(eta_all @ self._K @ eta_all)
        return Terms(
            M=M,
            h=h[:n],
            Q=Q[:n],
            phi=geo.phi,
            phi_q=geo.phi_q,
            gamma=gamma.ravel(),
            tcp=x[:3].copy(),
            energy=np.array([E_kin, V_g, E_el]),
        )

    def evaluate(
        self, q: ArrayLike, qdot: ArrayLike | None = None, *, dynamics: bool = True
    ) -> Terms:
        """All dynamic terms at ``(q, q')`` (``q'`` = 0 when omitted).

        Parameters
        ----------
        q, qdot : (n,) array_like
            Coordinates and velocities (need not satisfy the constraints).
        dynamics : bool
            Also the mass matrix, inertia and applied forces (False: constraints only;
            ``M``, ``h``, ``Q``, ``gamma`` are then empty).

        Returns
        -------
        Terms

        References
        ----------
        Thesis eq. (2.20), (2.24)–(2.26).
        """
        qa = np.asarray(q, dtype=float)
        qd = np.zeros_like(qa) if qdot is None else np.asarray(qdot, dtype=float)
        n = self.n_coordinates
        if qa.shape != (n,) or qd.shape != (n,):
            raise InputError(f"q and qdot must have {n} entries, got {qa.shape}, {qd.shape}")
        qe = np.append(qa, 0.0)
        geo = self._geometry(qe)
        if not dynamics:
            empty = np.zeros(0)
            return Terms(
                M=readonly(np.zeros((0, 0))),
                h=readonly(empty),
                Q=readonly(empty),
                phi=readonly(geo.phi),
                phi_q=readonly(geo.phi_q),
                gamma=readonly(empty),
                tcp=readonly(geo.x[:3].copy()),
                energy=readonly(np.zeros(3)),
            )
        t = self._inertia(geo, np.append(qd, 0.0))
        return Terms(
            *(
                readonly(np.asarray(v))
                for v in (t.M, t.h, t.Q, t.phi, t.phi_q, t.gamma, t.tcp, t.energy)
            )
        )

    # ------------------------------------------------------------------ closure (FK)
    def solve_closure(
        self,
        q: ArrayLike,
        *,
        tol: float = CLOSURE_TOL,
        max_iter: int = CLOSURE_MAX_ITER,
    ) -> Array:
        """Passive joints and pose for given actuated joints and modal coordinates.

        The forward kinematics of the elastic machine: Newton on the loop closures
        ``S_i(q_a, phi_i, eta_i) = t + R s_i`` for ``(q_p, x)``, starting from the values in
        ``q`` (thesis: "the constraint equations are solved for passive coordinates ... at
        each time step").  With ``eta = 0`` it is the rigid forward kinematics of
        :func:`flexpkm.kinematics.forward_kinematics` (a test checks this).

        Parameters
        ----------
        q : (n,) array_like
            Coordinates; ``q_a`` and ``eta`` are kept, ``q_p`` and ``x`` are the start.
        tol : float
            Largest closure residual [m].
        max_iter : int
            Most Newton iterations.

        Returns
        -------
        (n,) array
            ``q`` with the solved ``q_p`` and ``x``.

        Raises
        ------
        ConfigurationError
            Singular closure Jacobian (a parallel singularity).
        ConvergenceError
            No convergence.

        References
        ----------
        Thesis eq. (2.25), (2.30) and the solution procedure after eq. (2.36).
        """
        qa = np.asarray(q, dtype=float)
        if qa.shape != (self.n_coordinates,):
            raise InputError(f"q must have {self.n_coordinates} entries, got {qa.shape}")
        out, _ = self._closure(np.append(qa, 0.0), tol=tol, max_iter=max_iter)
        return readonly(out[:-1].copy())

    def _closure(
        self, qe: Array, *, tol: float = CLOSURE_TOL, max_iter: int = CLOSURE_MAX_ITER
    ) -> tuple[Array, _Geometry]:
        """Newton on the closures for (q_p, x) in the extended ``qe``; returns it and its
        geometry (whose ``phi_q`` the caller reuses).

        Converged when the residual is below ``tol`` [m] or, below 1e-12 m, stops
        decreasing (rounding: the closure sums lengths of ~0.1 m).  1e-14 m keeps the
        gravitational energy of the closure error below 1e-13 J.
        """
        out = np.array(qe, dtype=float)
        dep = self._dep
        last = math.inf
        for _ in range(max_iter):
            geo = self._geometry(out)
            res = float(np.max(np.abs(geo.phi)))
            if res < tol or (res < 1e-12 and res > 0.5 * last):
                return out, geo
            if not np.isfinite(res):
                break
            try:
                step = np.linalg.solve(geo.phi_q[:, dep], geo.phi)
            except np.linalg.LinAlgError:
                raise closure_singular() from None
            out[dep] -= step
            last = res
        raise closure_failed(max_iter, res)

    @property
    def _dep(self) -> NDArray[np.int64]:
        return np.concatenate((self.index_passive, self.index_pose))

    def tool_tip(self, q: ArrayLike) -> Array:
        """Tool-tip position ``t`` of the pose in ``q`` [m]."""
        qa = np.asarray(q, dtype=float)
        return readonly(qa[self.index_pose][:3].copy())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "model": self.model.name,
            "configuration": self.configuration.to_dict(),
            "coordinates": list(self.coordinate_names),
            "links": [b.to_dict() for b in self.links],
            "platform_mass_kg": self.platform_mass,
            "link_mass_kg": self.link_mass,
            "gravity_m_s2": self.gravity,
            "zeta": self.zeta,
        }


def _per_link(name: str, specs: Any, n: int) -> list[Sequence[ShapeSpec]]:
    """A shape list shared by all links, or one list per link."""
    if isinstance(specs, (str, bytes)) or not isinstance(specs, Sequence):
        raise InputError(f"{name} must be a sequence of (family, mode) pairs, got {specs!r}")
    first = specs[0] if len(specs) else None
    shared = (
        first is None
        or not (isinstance(first, Sequence) and not isinstance(first, (str, bytes)))
        or (isinstance(first, tuple) and len(first) == 2 and isinstance(first[0], str))
    )
    if shared:
        return [specs] * n
    if len(specs) != n:
        raise InputError(f"{name}: per-link lists must give {n} lists, got {len(specs)}")
    return list(specs)


def pkm_dynamics(
    model: PKMModel,
    config: str | ResolvedConfiguration | None = None,
    *,
    joints: ArrayLike | None = None,
    pose: ArrayLike | None = None,
    out_of_plane: Sequence[Any] = DEFAULT_OUT_OF_PLANE,
    in_plane: Sequence[Any] = DEFAULT_IN_PLANE,
    mass_ratio: float | None = None,
    rotary_inertia_ratio: float = 0.0,
    gravity: bool = True,
    zeta: float = 0.0,
    actuator_damping: float = 0.0,
    revolute_damping: float = 0.0,
) -> PKMDynamics:
    """The assumed-mode model of a 3×PPRS machine in a start configuration.

    Parameters
    ----------
    model : PKMModel
        A PKM model with ``[kinematics]`` (``mmt``, ``prototype2``, ``prototype3``).
    config, joints, pose
        The start configuration: a name or solved configuration, actuated joints
        ``(theta_1 [rad], q_1 [m], ...)`` or a tool-tip pose (see
        :func:`flexpkm.kinematics.resolve_configuration`); default the model's first.
    out_of_plane, in_plane : sequence of (family, mode) or ShapeChoice
        Shape functions of every link per plane, or one such list per link.
    mass_ratio : float, optional
        r = m_platform / (n m_link) [-], >= 0: sets the platform + spindle mass to
        ``n r m_link`` and the ``-mass`` families' ratio (default: the model's).
    rotary_inertia_ratio : float
        j of the ``-mass`` families [-].
    gravity : bool
        Gravity along -z (9.80665 m/s^2).
    zeta : float
        Modal damping ratio of the links' modal coordinates [-] (0: undamped).
    actuator_damping, revolute_damping : float
        Viscous damping of the actuated and passive joints [N s/m, N m s/rad].

    Returns
    -------
    PKMDynamics

    Raises
    ------
    InputError
        Bad shape functions, a negative mass ratio, a chain that is not R-P-R.
    ConfigurationError
        An unreachable or singular configuration.

    References
    ----------
    Thesis section 2.1 (eq. 2.17–2.26), section 2.2.1 (mMT, Tables 2.1–2.2).
    """
    if not isinstance(model, PKMModel):
        raise InputError(f"model must be a PKMModel, got {type(model).__name__}")
    if not isinstance(gravity, bool):
        raise InputError(f"gravity must be True or False, got {gravity!r}")
    if mass_ratio is not None:
        r = check_nonnegative("mass_ratio", mass_ratio)
        mp = r * model.n_chains * model.link_mass
    else:
        r, mp = model.mass_ratio, model.masses.platform_spindle
    z = check_nonnegative("zeta", zeta)
    if z >= 1.0:
        raise InputError(f"zeta must be < 1, got {describe(zeta)}")
    ca = check_nonnegative("actuator_damping", actuator_damping)
    cr = check_nonnegative("revolute_damping", revolute_damping)
    cfg = configuration_or_first(model, config, joints=joints, pose=pose)
    machine = machine_from_model(model, revolute_radii=cfg.revolute_radii)
    kinds = tuple(j.kind for j in machine.chains[0].joints)
    for ch in machine.chains:
        if tuple(j.kind for j in ch.joints) != kinds or kinds[-1] != "R":
            raise InputError("every chain must have the same joints, ending in a revolute")
        if ch.joints[-1].actuated:
            raise InputError("the link's revolute joint must be passive")
    n = model.n_chains
    link = LinkProperties.from_model(model)
    outs = _per_link("out_of_plane", out_of_plane, n)
    ins = _per_link("in_plane", in_plane, n)
    links = tuple(
        link_basis(link, o, i_, mass_ratio=r, rotary_inertia_ratio=rotary_inertia_ratio)
        for o, i_ in zip(outs, ins, strict=True)
    )
    st = model.structure
    J = np.diag(model.platform_principal_inertia(mp))
    # chain bodies [E]: carriage at the column foot, column at mid-height, housing at B
    ch0 = machine.chains[0]
    foot = ch0.joints[1].origin + ch0.joints[2].origin
    foot = np.array([foot[0], foot[1], 0.0])
    col_h = 0.0
    if st is not None:
        col_h = st.columns[0].height
    carriage = model.masses.circular_actuator
    housing = model.masses.vertical_actuator
    if st is not None:
        carriage = carriage if st.carriage_mass is None else st.carriage_mass
        housing = housing if st.housing_mass is None else st.housing_mass
    bodies = []
    if carriage:
        bodies.append(PointBody(0, carriage, readonly(foot.copy()), "carriage"))
    if model.masses.column:
        bodies.append(
            PointBody(
                0, model.masses.column, readonly(foot + np.array([0.0, 0.0, col_h / 2])), "column"
            )
        )
    if housing:
        bodies.append(PointBody(1, housing, readonly(np.zeros(3)), "housing"))
    # housing sits at the revolute: the joint point of body 2 is its P-joint point; the
    # revolute's origin offset (fixed in body 2) is added to it
    if housing:
        bodies[-1] = PointBody(1, housing, readonly(ch0.joints[2].origin.copy()), "housing")
    n_a = machine.n_actuated
    n_p = len(machine.passive_names)
    n_j = len(kinds)
    ne_tot = sum(b.n_shapes for b in links)
    n_q = n_a + n_p + 6 + ne_tot
    ne = max(b.n_shapes for b in links)
    cidx = np.empty((n, n_j), dtype=np.int64)
    eidx = np.full((n, ne), n_q, dtype=np.int64)
    emask = np.zeros((n, ne))
    dir_out = np.zeros((n, ne), dtype=bool)
    gram = np.zeros((n, ne + 2, ne + 2))
    first = np.zeros((n, ne + 2))
    tipv = np.zeros((n, ne))
    bL = np.zeros((n, ne + 2))
    pos_a, pos_p = 0, 0
    start = n_a + n_p + 6
    for i, chn in enumerate(machine.chains):
        for k in range(chn.n_joints):
            if k in machine.actuated_index[i]:
                cidx[i, k] = pos_a
                pos_a += 1
            else:
                cidx[i, k] = n_a + pos_p
                pos_p += 1
        lb = links[i]
        m_i = lb.n_shapes
        eidx[i, :m_i] = np.arange(start, start + m_i)
        start += m_i
        emask[i, :m_i] = 1.0
        dir_out[i, :m_i] = lb.direction == 1
        gram[i, : m_i + 2, : m_i + 2] = lb.gram
        first[i, : m_i + 2] = lb.first_moments
        tipv[i, :m_i] = lb.tip_values
        bL[i, :2] = (1.0, lb.length)
        bL[i, 2 : m_i + 2] = lb.tip_values
    K = np.zeros((ne_tot, ne_tot))
    D = np.zeros((ne_tot, ne_tot))
    off = 0
    for b in links:
        s = slice(off, off + b.n_shapes)
        K[s, s] = b.stiffness
        D[s, s] = b.modal_damping(z)
        off += b.n_shapes
    c_joint = np.concatenate((np.full(n_a, ca), np.full(n_p, cr)))
    axes0 = np.array([j.axis for j in ch0.joints])
    origins = np.array([[j.origin for j in ch.joints] for ch in machine.chains])
    for ch in machine.chains:
        if not np.allclose(np.array([j.axis for j in ch.joints]), axes0):
            raise InputError("every chain must have the same joint axes (3xPPRS family)")
        if not np.allclose(ch.tip / np.linalg.norm(ch.tip), ch0.tip / np.linalg.norm(ch0.tip)):
            raise InputError("every chain's link must point the same way in its joint frame")
    return PKMDynamics(
        model=model,
        configuration=cfg,
        machine=machine,
        links=links,
        platform_mass=mp,
        platform_inertia=readonly(J),
        bodies=tuple(bodies),
        gravity=STANDARD_GRAVITY if gravity else 0.0,
        zeta=z,
        actuator_damping=ca,
        revolute_damping=cr,
        _kinds=kinds,
        _axes=readonly(axes0),
        _origins=readonly(origins),
        _has_origin=tuple(bool(np.any(origins[:, k] != 0.0)) for k in range(n_j)),
        _base=readonly(
            np.array(
                [
                    [
                        [math.cos(ch.base_angle), -math.sin(ch.base_angle), 0.0],
                        [math.sin(ch.base_angle), math.cos(ch.base_angle), 0.0],
                        [0.0, 0.0, 1.0],
                    ]
                    for ch in machine.chains
                ]
            )
        ),
        _tip_dir=readonly(ch0.tip / np.linalg.norm(ch0.tip)),
        _cidx=readonly(cidx),
        _eidx=readonly(eidx),
        _lidx=readonly(np.concatenate((cidx, eidx), axis=1)),
        _emask=readonly(emask),
        _dir_out=readonly(dir_out),
        _arange_e=readonly(np.arange(ne, dtype=np.int64)),
        _gram=readonly(gram),
        _first=readonly(first),
        _tip_values=readonly(tipv),
        _bL=readonly(bL),
        _length=readonly(np.array([b.length for b in links])),
        _crow=readonly(np.arange(3 * n, dtype=np.int64).reshape(n, 3)),
        _ix=readonly(np.arange(n_a + n_p, n_a + n_p + 6, dtype=np.int64)),
        _ie=readonly(np.arange(n_a + n_p + 6, n_q, dtype=np.int64)),
        _K=readonly(K),
        _D=readonly(D),
        _c_joint=readonly(c_joint),
    )


__all__ = [
    "DEFAULT_IN_PLANE",
    "DEFAULT_OUT_OF_PLANE",
    "STANDARD_GRAVITY",
    "PKMDynamics",
    "PointBody",
    "Terms",
    "pkm_dynamics",
]
