"""Modal identification without a human: poly-reference LSCF over model orders, an
automatic stabilisation chart with clustering, LSFD residues and mode shapes, and a
quality figure per mode.

Pipeline (:func:`identify_modes`)
---------------------------------
1. **pLSCF** (PolyMAX).  In the band ``[omega_lo, omega_hi]`` the FRFs are modelled as a
   right matrix fraction ``H_o(omega) = B_o(z) A(z)^-1`` with ``z = exp(i omega dt)``,
   ``dt = pi / omega_hi``, real matrix coefficients ``A_j`` (``n_in x n_in``) and the
   highest one fixed to ``I``.  Eliminating the numerators gives the reduced normal
   equations ``M = sum_o (T_o - S_o^T R_o^-1 S_o)`` (unit weighting: every output in the
   FRF's physical unit, so that a channel which sees little, mostly noise, has little
   say); the poles are ``s = ln(z) / dt`` of the eigenvalues of the block companion matrix
   of ``A^T`` and its eigenvectors hold the participation factors.  ``R, S, T`` are built
   once for the highest order; each lower order uses their leading blocks (one Cholesky
   factor of ``R`` serves all orders).  The shape of a pole whose vector the
   stabilisation compares comes from an LSFD fit with the poles of its order on the
   lines near it (the numerators ``B_o(z_r)`` are not reliable where a mode is weak);
   poles of one order closer than a
   quarter of their decay rate ``zeta omega`` are one group (one pole with one reference;
   a repeated mode with several, each pole taking its shape through its participation).
2. **Stabilisation.**  A pole is compared with the nearest pole of the previous order:
   stable in frequency (``|df| / f < freq_tol``), damping (``|dzeta| / zeta < zeta_tol``)
   and vector (``MAC >= 1 - mac_tol`` of its shape, and, with several references, of its
   participation factor, with the span of the previous pole's group: a repeated mode's
   vectors are any basis of its subspace).
3. **Automatic selection.**  The fully stable poles of all orders are clustered
   (average linkage on ``|omega_a - omega_b| / max(omega) + (1 - MAC)``, the MAC of one's
   shape with the span of the other's group, cut at ``cluster_tol``); a cluster is a
   physical mode when it holds poles of at least ``min_stable_fraction`` of the orders;
   its representative is the pole nearest to the cluster's median frequency and damping,
   and a cluster holding ``m`` poles per order (``m <= n_in``) gives ``m`` modes, a
   repeated mode (the pairs of a symmetric machine).  Poles outside ``(0, zeta_max)`` or
   outside the band are never candidates: spurious and computational poles are unstable
   across orders, have negative or large damping, or fall into small clusters.
4. **LSFD.**  With the selected poles fixed, the residues of every output/reference pair
   and lower/upper residuals are one linear least-squares problem (all pairs at once); the
   poles of a repeated mode are one pole there, whose residue matrix is split by their
   participation factors.  A mode's shape is scaled at the driving point of the reference
   that excites it most.
5. **Window correction.**  An exponential window of decay ``sigma`` made the data
   ``H(i omega + sigma)``: the poles are shifted back (``lambda = lambda_fit + sigma``)
   and LSFD evaluates the model at ``s = i omega + sigma``, so residues, shapes and
   damping are those of the structure.

References
----------
B. Peeters, H. Van der Auweraer, P. Guillaume, J. Leuridan, "The PolyMAX frequency-domain
method: a new standard for modal parameter estimation?", Shock and Vibration 11 (2004)
395–409 (eqs. 4–11); P. Guillaume, P. Verboven, S. Vanlanduit, H. Van der Auweraer,
B. Peeters, "A poly-reference implementation of the least-squares complex frequency-domain
estimator", IMAC XXI (2003); E. Reynders, J. Houbrechts, G. De Roeck, "Fully automated
(operational) modal analysis", MSSP 29 (2012) 228–250 (clustering of stable poles);
Ewins 2000, section 4.4 (residuals); Thesis section 3.2.3 (multimode fit, modal damping).
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_int, check_real, describe, readonly
from flexpkm.ema._adapters import mac
from flexpkm.ema.records import FRF_FORMS, Channel, FRFData, ModalTable
from flexpkm.errors import InputError

__all__ = [
    "ModalIdentification",
    "StabilisationChart",
    "identify_modes",
    "lsfd",
    "mode_complexity",
]

#: Pole status codes of the stabilisation chart.
STATUS_NEW, STATUS_FREQ, STATUS_DAMP, STATUS_VEC, STATUS_STABLE = 0, 1, 2, 3, 4
STATUS_LABELS = ("new", "frequency", "frequency+damping", "frequency+vector", "stable")


@dataclass(frozen=True, eq=False)
class StabilisationChart:
    """Poles of every model order and their stability; the automatic selection.

    Attributes
    ----------
    orders : ndarray, shape (n_orders,), int
        Model orders that were fitted.
    order : ndarray, shape (n_poles,), int
        Model order of each pole.
    omega : ndarray, shape (n_poles,)
        Natural frequency ``|lambda|`` of each pole [rad/s] (window corrected).
    zeta : ndarray, shape (n_poles,)
        Damping ratio of each pole [-] (window corrected).
    status : ndarray, shape (n_poles,), int
        0 new, 1 stable frequency, 2 + damping, 3 + vector (no damping), 4 stable.
    cluster : ndarray, shape (n_poles,), int
        Index of the selected mode the pole belongs to, -1 if none.
    """

    orders: NDArray[np.int64]
    order: NDArray[np.int64]
    omega: NDArray[np.float64]
    zeta: NDArray[np.float64]
    status: NDArray[np.int64]
    cluster: NDArray[np.int64]

    def plot(self, ax: Any = None) -> Any:
        """The chart (see :func:`flexpkm.plotting.ema.plot_stabilisation`)."""
        from flexpkm.plotting.ema import plot_stabilisation

        return plot_stabilisation(self, ax)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (one entry per pole)."""
        return {
            "orders": self.orders.tolist(),
            "poles": [
                {
                    "order": int(o),
                    "freq_hz": float(w / (2 * np.pi)),
                    "zeta": float(z),
                    "status": STATUS_LABELS[int(s)],
                    "mode": None if c < 0 else int(c) + 1,
                }
                for o, w, z, s, c in zip(
                    self.order, self.omega, self.zeta, self.status, self.cluster, strict=True
                )
            ],
        }


@dataclass(frozen=True, eq=False)
class ModalIdentification:
    """Result of :func:`identify_modes`.

    Attributes
    ----------
    modes : ModalTable
        The identified modes, sorted by frequency, with quality figures.
    chart : StabilisationChart
        All poles and the automatic selection.
    frf : FRFData
        The FRFs that were fitted (the band), for comparison with ``modes.frf``.
    band : tuple of float
        ``(omega_lo, omega_hi)`` [rad/s].
    """

    modes: ModalTable
    chart: StabilisationChart
    frf: FRFData
    band: tuple[float, float]

    def synthesised(self) -> NDArray[Any]:
        """The fitted model on the data's lines, as measured (window included).

        Returns
        -------
        ndarray, shape (n_out, n_in, n_freq), complex
        """
        return _synthesise(self.modes, self.frf.omega, self.frf.window_decay)

    def plot(self) -> Any:
        """FRF with fit, coherence and chart (see :func:`flexpkm.plotting.ema.fit_figure`)."""
        from flexpkm.plotting.ema import fit_figure

        return fit_figure(self)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data: the modal table plus the band and the number of poles."""
        d = self.modes.to_dict()
        d["band_hz"] = [self.band[0] / (2 * np.pi), self.band[1] / (2 * np.pi)]
        d["n_poles"] = int(self.chart.order.size)
        d["orders"] = self.chart.orders.tolist()
        return d


# ------------------------------------------------------------------------------ pLSCF


@dataclass
class _OrderPoles:
    order: int
    s: NDArray[Any]  # poles (upper half plane, in band, as fitted)
    shape: NDArray[Any]  # (n_out, n_poles)
    part: NDArray[Any]  # (n_in, n_poles)
    group: NDArray[np.int64]  # poles of one repeated mode share a label (_merge_close)


def _plscf(
    H: NDArray[Any],
    omega: NDArray[np.float64],
    orders: Sequence[int],
    band: tuple[float, float],
    zeta_max: float,
) -> list[_OrderPoles]:
    """Poles and participation factors of each model order (poles as fitted, window not
    removed); the shapes are left to :func:`_order_shapes`."""
    n_o, n_i, _ = H.shape
    w_hi = band[1]
    dt = np.pi / w_hi
    p_max = max(orders)
    q_max = p_max + 1
    # unit weighting (Peeters et al. 2004): every output in the FRF's physical unit, so
    # that a channel which sees little (and is mostly noise) has little say in the poles
    scale = float(np.sqrt(np.mean(np.abs(H) ** 2))) or 1.0
    Hn = H / scale
    # The normal-equation blocks are Toeplitz in the basis z^j: with theta_k = omega_k dt,
    #   R[j, l]                = Re sum_k e^{i theta_k (l - j)}
    #   S_o[j, l n_i + i]      = -Re sum_k H_oi(k) e^{i theta_k (l - j)}
    #   T_o[j n_i + i, l n_i + i'] = Re sum_k conj(H_oi) H_oi' e^{i theta_k (l - j)}
    # so only the sums for the lags l - j = -p .. p are formed (O(n_f p), not O(n_f p^2)).
    # e^{i theta l} for the lags by repeated multiplication (a complex exp per entry is
    # the costliest step otherwise; 64 products lose < 1e-13)
    base = np.exp(1j * omega * dt)
    pos = np.cumprod(np.broadcast_to(base[:, None], (base.size, q_max - 1)), axis=1)
    E = np.concatenate([pos[:, ::-1].conj(), np.ones((base.size, 1)), pos], axis=1)
    D = np.arange(q_max)[None, :] - np.arange(q_max)[:, None] + (q_max - 1)  # l - j, shifted
    R = np.sum(E, axis=0).real[D]  # (q, q)
    s_lag = -(Hn @ E).real  # (n_o, n_i, lags)
    t_lag = (np.einsum("oaf,obf->oabf", Hn.conj(), Hn) @ E).real  # (n_o, n_i, n_i, lags)
    S = np.transpose(s_lag[:, :, D], (0, 2, 3, 1)).reshape(n_o, q_max, q_max * n_i)
    T = np.transpose(t_lag[:, :, :, D], (0, 3, 1, 4, 2)).reshape(n_o, q_max * n_i, q_max * n_i)
    Tsum = T.sum(axis=0)
    # sum_o S_o^T R^-1 S_o of the leading blocks: with R = L L^T (Cholesky), the leading q
    # rows of W_o = L^-1 S_o are L_q^-1 S_o[:q] (L is lower triangular), so the sums for
    # increasing orders accumulate sum_{i<q} sum_o W_o[i]^T W_o[i]: one triangular solve
    try:
        L = np.linalg.cholesky(R)
    except np.linalg.LinAlgError:
        L = None
    if L is not None:
        from scipy.linalg import solve_triangular

        rhs = np.transpose(S, (1, 0, 2)).reshape(q_max, n_o * q_max * n_i)
        W = solve_triangular(L, rhs, lower=True).reshape(q_max, n_o, q_max * n_i)
    cum = np.zeros((q_max * n_i, q_max * n_i))
    done = 0
    out = []
    for p in sorted(orders):
        q, m = p + 1, (p + 1) * n_i
        if L is not None:
            if q > done:
                block = W[done:q].reshape(-1, q_max * n_i)
                cum += block.T @ block
                done = q
            M = Tsum[:m, :m] - cum[:m, :m]
        else:
            Sq = S[:, :q, :m]
            RinvS = np.linalg.solve(R[:q, :q][None], Sq)  # (n_o, q, m)
            M = Tsum[:m, :m] - np.tensordot(Sq, RinvS, axes=([0, 1], [0, 1]))
        pn = p * n_i
        try:
            alpha = np.linalg.solve(M[:pn, :pn], -M[:pn, pn:])  # (p n_i, n_i)
        except np.linalg.LinAlgError:
            alpha = np.linalg.lstsq(M[:pn, :pn], -M[:pn, pn:], rcond=None)[0]
        A = np.concatenate([alpha, np.eye(n_i)], axis=0).reshape(q, n_i, n_i)  # A_j
        comp = np.zeros((pn, pn))
        if p > 1:
            comp[: pn - n_i, n_i:] = np.eye(pn - n_i)
        comp[pn - n_i :, :] = -np.concatenate([A[j].T for j in range(p)], axis=1)
        if n_i == 1:  # participation factors are 1: eigenvalues only
            z = np.linalg.eigvals(comp)
            V = np.ones((1, z.size), complex)
        else:
            z, V = np.linalg.eig(comp)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.log(z.astype(complex)) / dt
        wn = np.abs(s)
        with np.errstate(divide="ignore", invalid="ignore"):
            zeta = -s.real / wn
        keep = (
            np.isfinite(s)
            & (s.imag > 0)
            & (wn >= band[0])
            & (wn <= band[1])
            & (zeta > 0)
            & (zeta < zeta_max)
        )
        s, V = s[keep], V[:, keep]
        part = V[:n_i]
        # Poles closer than a fraction of their half-power bandwidth (one mode split in two
        # by an over-fitted order) are one group: with one reference one pole (the mean),
        # with several a repeated mode whose poles share one LSFD residue.
        if s.size:
            group, reps = _merge_close(s)
            if n_i == 1:
                s, part, group = reps, np.ones((1, reps.size), complex), np.arange(reps.size)
        else:
            group = np.zeros(0, dtype=np.int64)
        order_ = np.argsort(s.imag)
        shape = np.zeros((n_o, s.size), complex)  # filled by _order_shapes
        out.append(_OrderPoles(int(p), s[order_], shape, part[:, order_], group[order_]))
    return out


#: Poles of one model order closer than this fraction of their decay rate ``zeta omega``
#: are one pole for LSFD (see :func:`_merge_close`).
MERGE_TOL = 0.25


def _merge_close(s: NDArray[Any]) -> tuple[NDArray[np.int64], NDArray[Any]]:
    """Group poles with ``|s_a - s_b| < MERGE_TOL * min(|Re s|)`` (chained in frequency
    order); return each pole's group and the groups' mean poles."""
    order = np.argsort(s.imag)
    ss = s[order]
    tol = MERGE_TOL * np.minimum(np.abs(ss[1:].real), np.abs(ss[:-1].real))
    new_group = np.concatenate([[True], np.abs(np.diff(ss)) >= tol])
    label = np.cumsum(new_group) - 1
    group = np.empty(s.size, dtype=np.int64)
    group[order] = label
    counts = np.bincount(label)
    reps = (np.bincount(label, ss.real) + 1j * np.bincount(label, ss.imag)) / counts
    return group, reps


def _near_previous(prev: _OrderPoles, cur: _OrderPoles) -> NDArray[np.int64]:
    """Index of the nearest (in frequency) pole of ``prev`` for each pole of ``cur``."""
    near: NDArray[np.int64] = np.argmin(
        np.abs(np.abs(prev.s)[None, :] - np.abs(cur.s)[:, None]), axis=1
    )
    return near


def _fd_stable(
    prev: _OrderPoles, cur: _OrderPoles, freq_tol: float, zeta_tol: float
) -> tuple[NDArray[np.int64], NDArray[np.bool_], NDArray[np.bool_]]:
    """Nearest previous pole, and whether frequency / frequency and damping are stable."""
    near = _near_previous(prev, cur)
    wp, w = np.abs(prev.s), np.abs(cur.s)
    zp, z = -prev.s.real / wp, -cur.s.real / w
    ok_f = np.abs(wp[near] - w) / w < freq_tol
    ok_z = np.abs(zp[near] - z) / z < zeta_tol
    return near, ok_f, ok_f & ok_z


def _order_shapes(frf: FRFData, poles: list[_OrderPoles], freq_tol: float, zeta_tol: float) -> None:
    """LSFD shapes of the poles whose vectors the stabilisation compares.

    Only a pole that is stable in frequency and damping against its nearest neighbour of
    the previous order (or is such a neighbour) has its vector compared, and its shape is
    what the data say near it: LSFD (normal equations) on the lines within two half-power
    bandwidths of those poles (at least 4 lines, at most 5 % of the frequency), with every
    pole of the order whose own window reaches them, and the lower/upper residuals.  (The
    fraction's numerators ``B_o(z_r)`` are the residue directions only where the rational
    model fits exactly; where a mode is weak they are dominated by the fit of the other
    modes: MAC 0.1 with the true shape on a machine FE model with 12 outputs, noise
    free.)  A repeated mode's poles share one residue, from which each takes its shape
    through its participation factor.
    """
    n_i = frf.n_in
    k = FRF_FORMS[frf.form]
    omega = np.asarray(frf.omega)
    s_eval = 1j * omega + frf.window_decay
    d_omega = float(np.max(np.diff(omega)))
    H = np.asarray(frf.H)
    wanted = [np.zeros(op.s.size, dtype=bool) for op in poles]
    for idx in range(1, len(poles)):
        prev, cur = poles[idx - 1], poles[idx]
        if prev.s.size and cur.s.size:
            near, _, ok = _fd_stable(prev, cur, freq_tol, zeta_tol)
            wanted[idx] |= ok
            wanted[idx - 1][near[ok]] = True
    for op, want in zip(poles, wanted, strict=True):
        if not np.any(want):
            continue
        group = op.group
        labels, g_index, counts = np.unique(group, return_inverse=True, return_counts=True)
        reps = (np.bincount(g_index, op.s.real) + 1j * np.bincount(g_index, op.s.imag)) / counts
        # two half-power bandwidths of each (windowed) pole in the data, at least 4 lines and
        # at most 5 % of its frequency (the resonance region of a heavily damped pole)
        centre = reps.imag
        bw = 2.0 * np.abs(reps.real - frf.window_decay)
        half = np.maximum(np.minimum(2.0 * bw, 0.05 * centre), 4.0 * d_omega)
        want_g = np.zeros(labels.size, dtype=bool)
        want_g[g_index[want]] = True
        # the lines of the union of the windows (difference array over line indices)
        mark = np.zeros(omega.size + 1, dtype=np.int64)
        np.add.at(mark, np.searchsorted(omega, centre[want_g] - half[want_g]), 1)
        np.add.at(mark, np.searchsorted(omega, centre[want_g] + half[want_g], side="right"), -1)
        rows = np.cumsum(mark[:-1]) > 0
        w_rows = omega[rows]
        # every pole whose own window reaches the rows is in the basis
        pos = np.searchsorted(w_rows, centre)
        left = np.abs(centre - w_rows[np.clip(pos - 1, 0, w_rows.size - 1)])
        right = np.abs(w_rows[np.clip(pos, 0, w_rows.size - 1)] - centre)
        basis = np.minimum(left, right) <= half
        res = _lsfd_solve(H[:, :, rows], s_eval[rows], reps[basis], k, True, normal=True)[0]
        full = np.zeros((frf.n_out, n_i, labels.size), complex)
        full[:, :, basis] = res
        if n_i == 1:
            op.shape = full[:, 0, g_index]
        else:
            op.shape = np.einsum("oir,ir->or", full[:, :, g_index], op.part.conj())


def _orthonormal(b: NDArray[Any]) -> NDArray[Any]:
    """Orthonormal basis of the columns of ``b`` (rank to 1e-8 of the largest singular value)."""
    u, sv, _ = np.linalg.svd(b, full_matrices=False)
    if sv.size == 0 or sv[0] == 0:
        return u[:, :0]
    return u[:, sv > 1e-8 * sv[0]]


def _subspace_mac(
    cur: NDArray[Any], prev: NDArray[Any], prev_group: NDArray[np.int64], near: NDArray[Any]
) -> NDArray[np.float64]:
    """``|Q^H a|^2 / |a|^2`` of each column ``a`` of ``cur`` with the span ``Q`` of the
    columns of ``prev`` in the group of its nearest previous pole ``near``."""
    out = np.zeros(cur.shape[1])
    if np.unique(prev_group).size == prev_group.size:  # isolated poles: the plain MAC
        b = prev[:, near]
        num = np.abs(np.einsum("ij,ij->j", cur.conj(), b)) ** 2
        den = np.real(np.einsum("ij,ij->j", cur.conj(), cur) * np.einsum("ij,ij->j", b.conj(), b))
        with np.errstate(divide="ignore", invalid="ignore"):
            out[:] = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
        return out
    bases: dict[int, NDArray[Any]] = {}
    for i, j in enumerate(near):
        g = int(prev_group[j])
        if g not in bases:
            bases[g] = _orthonormal(prev[:, prev_group == g])
        a = cur[:, i]
        na = float(np.real(np.vdot(a, a)))
        out[i] = float(np.sum(np.abs(bases[g].conj().T @ a) ** 2)) / na if na > 0 else 0.0
    return out


def _stability(
    poles: list[_OrderPoles], freq_tol: float, zeta_tol: float, mac_tol: float, n_in: int
) -> list[NDArray[np.int64]]:
    status = [np.zeros(poles[0].s.size, dtype=np.int64)]
    for prev, cur in itertools.pairwise(poles):
        st = np.zeros(cur.s.size, dtype=np.int64)
        if prev.s.size and cur.s.size:
            near, ok_f, ok_fz = _fd_stable(prev, cur, freq_tol, zeta_tol)
            # a repeated mode's vectors are any basis of its subspace: compare a vector with
            # the span of the previous order's group (one vector for an isolated pole)
            ok_v = _subspace_mac(cur.shape, prev.shape, prev.group, near) >= 1 - mac_tol
            if n_in > 1:
                ok_v &= _subspace_mac(cur.part, prev.part, prev.group, near) >= 1 - mac_tol
            st[ok_f] = STATUS_FREQ
            st[ok_fz] = STATUS_DAMP
            st[ok_f & ok_v] = STATUS_VEC
            st[ok_fz & ok_v] = STATUS_STABLE
        status.append(st)
    return status


def _select(
    poles: list[_OrderPoles],
    status: list[NDArray[np.int64]],
    cluster_tol: float,
    min_fraction: float,
    n_in: int,
) -> tuple[list[tuple[int, int]], list[list[tuple[int, int]]], list[float]]:
    """Representatives ``(order index, pole index)`` of the accepted clusters.

    The distance of two candidate poles is their relative frequency difference plus ``1 -
    MAC``, the MAC of one's shape with the span of the other's group (the shapes of a
    repeated mode at one order; one shape for an isolated pole), the larger of the two ways.
    A cluster holding ``m`` poles at most orders (``m <= n_in``) is a repeated mode: it
    gives ``m`` representatives, the ``m`` poles of the order nearest to its median.
    """
    from scipy.cluster.hierarchy import fcluster, linkage

    cand = [(k, int(r)) for k, st in enumerate(status) for r in np.flatnonzero(st == STATUS_STABLE)]
    if not cand:
        return [], [], []
    w = np.array([abs(poles[k].s[r]) for k, r in cand])
    z = np.array([-poles[k].s[r].real / abs(poles[k].s[r]) for k, r in cand])
    if len(cand) == 1:
        labels = np.array([1])
    else:
        shapes = np.stack([poles[k].shape[:, r] for k, r in cand], axis=1)
        norms = np.real(np.einsum("ij,ij->j", shapes.conj(), shapes))
        norms[norms == 0] = 1.0
        proj = np.zeros((len(cand), len(cand)))
        bases: dict[tuple[int, int], NDArray[Any]] = {}
        for j, (k, r) in enumerate(cand):
            g = int(poles[k].group[r])
            if (k, g) not in bases:
                bases[(k, g)] = _orthonormal(poles[k].shape[:, poles[k].group == g])
            q = bases[(k, g)]
            proj[:, j] = np.sum(np.abs(q.conj().T @ shapes) ** 2, axis=0) / norms
        macs = np.clip(np.maximum(proj, proj.T), 0.0, 1.0)
        dist = np.abs(w[:, None] - w[None, :]) / np.maximum(w[:, None], w[None, :])
        dist = dist + (1.0 - macs)
        iu = np.triu_indices(len(cand), 1)
        link = linkage(np.clip(dist[iu], 0.0, None), method="average")
        labels = fcluster(link, t=cluster_tol, criterion="distance")
    n_orders = len(poles)
    reps: list[tuple[int, int]] = []
    members: list[list[tuple[int, int]]] = []
    fractions: list[float] = []
    for lab in np.unique(labels):
        idx = np.flatnonzero(labels == lab)
        w_med, z_med = np.median(w[idx]), np.median(z[idx])
        dev = np.abs(w - w_med) / w_med + 0.1 * np.abs(z - z_med) / max(z_med, 1e-12)
        per_order: dict[int, list[int]] = {}
        for i in idx:
            per_order.setdefault(cand[i][0], []).append(int(i))
        frac = len(per_order) / n_orders
        if frac < min_fraction:
            continue
        m = int(min(max(round(float(np.median([len(v) for v in per_order.values()]))), 1), n_in))
        chosen: list[int] = []
        best_order, best_d = -1, np.inf
        for order_k, ii in per_order.items():
            ii.sort(key=lambda i: dev[i])
            chosen.extend(ii[:m])
            if len(ii) >= m and float(np.sum(dev[ii[:m]])) < best_d:
                best_order, best_d = order_k, float(np.sum(dev[ii[:m]]))
        for rep_i in per_order[best_order][:m]:
            reps.append(cand[rep_i])
            members.append([cand[c] for c in chosen])
            fractions.append(frac)
    return reps, members, fractions


# ------------------------------------------------------------------------------- LSFD


def _ipow(s: NDArray[Any], k: int) -> NDArray[Any]:
    """``s**k`` for a small integer ``k`` by products (numpy's complex power is a pow)."""
    out = np.ones_like(s)
    for _ in range(abs(k)):
        out = out * s
    return out if k >= 0 else 1.0 / out


def _basis(s_eval: NDArray[Any], lam: NDArray[Any], k: int, residuals: bool) -> NDArray[Any]:
    """Complex columns whose real coefficients are [Re R, Im R, Re LR, Im LR, Re UR, Im UR]."""
    # 1/(s - lam) + 1/(s - conj lam) = 2 (s - Re lam) / d and
    # i (1/(s - lam) - 1/(s - conj lam)) = -2 Im lam / d, d = (s - lam)(s - conj lam)
    s_ = s_eval[:, None]
    d = s_ - lam.real[None, :]
    q = _ipow(s_eval, k)[:, None] / (d * d + (lam.imag**2)[None, :])
    cols = [2.0 * q * (s_ - lam.real[None, :]), (-2.0 * lam.imag)[None, :] * q]
    if residuals:
        lo = _ipow(s_eval, k - 2)
        up = _ipow(s_eval, k)
        cols.append(np.stack([lo, 1j * lo, up, 1j * up], axis=1))
    return np.concatenate(cols, axis=1)


def lsfd(
    frf: FRFData,
    poles: Sequence[complex] | NDArray[Any],
    *,
    residuals: bool = True,
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any]]:
    """Residues and residuals of given poles by linear least squares (LSFD).

    Parameters
    ----------
    frf : FRFData
        FRFs (any form; an exponential window's decay is taken into account).
    poles : array_like of complex, shape (n_modes,)
        Poles of the structure in the upper half plane [rad/s] (window corrected).
    residuals : bool
        Fit lower (``s^(k-2)``) and upper (``s^k``) residual terms, ``k`` the form's order.

    Returns
    -------
    residues : ndarray, shape (n_out, n_in, n_modes), complex
        Receptance residues ``R_r`` of ``R_r / (s - lambda_r) + c.c.``.
    lower, upper : ndarray, shape (n_out, n_in), complex
        Residual coefficients in the FRF's form (zeros when ``residuals`` is False).

    References
    ----------
    Peeters et al. 2004, section 2.3; Ewins 2000, section 4.4.
    """
    lam = np.asarray(poles, dtype=complex).reshape(-1)
    if lam.size == 0:
        raise InputError("lsfd needs at least one pole")
    k = FRF_FORMS[frf.form]
    s_eval = 1j * frf.omega + frf.window_decay
    return _lsfd_solve(np.asarray(frf.H), s_eval, lam, k, residuals)


def _lsfd_solve(
    H: NDArray[Any],
    s_eval: NDArray[Any],
    lam: NDArray[Any],
    k: int,
    residuals: bool,
    *,
    normal: bool = False,
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any]]:
    """LSFD on arrays: ``H`` (n_out, n_in, n_freq) at ``s_eval``; see :func:`lsfd`.

    ``normal``: solve the normal equations (Cholesky, 4x fewer operations than the SVD of
    ``lstsq``; the columns are normalised), falling back to ``lstsq`` if they are not
    positive definite."""
    n_out, n_in, n_freq = H.shape
    Phi = _basis(s_eval, lam, k, residuals)
    rhs = H.reshape(-1, n_freq).T  # (n_f, n_pairs)
    theta = None
    if normal:  # real coefficients: Re(Phi^H Phi) theta = Re(Phi^H h), columns scaled
        from scipy.linalg import LinAlgError, cho_factor, cho_solve

        ph = Phi.conj().T
        G = (ph @ Phi).real
        d = np.sqrt(np.diag(G))
        d[d == 0] = 1.0
        try:
            theta = cho_solve(cho_factor(G / np.outer(d, d)), (ph @ rhs).real / d[:, None])
            theta = theta / d[:, None]
        except LinAlgError:
            theta = None
    if theta is None:
        norms = np.sqrt(
            np.einsum("ij,ij->j", Phi.real, Phi.real) + np.einsum("ij,ij->j", Phi.imag, Phi.imag)
        )
        norms[norms == 0] = 1.0
        Phi = Phi / norms
        A = np.concatenate([Phi.real, Phi.imag], axis=0)
        b = np.concatenate([rhs.real, rhs.imag], axis=0)
        theta = np.linalg.lstsq(A, b, rcond=None)[0] / norms[:, None]  # (n_par, n_pairs)
    n = lam.size
    res = (theta[:n] + 1j * theta[n : 2 * n]).T.reshape(n_out, n_in, n)
    if residuals:
        lower = (theta[2 * n] + 1j * theta[2 * n + 1]).reshape(n_out, n_in)
        upper = (theta[2 * n + 2] + 1j * theta[2 * n + 3]).reshape(n_out, n_in)
    else:
        lower = np.zeros((n_out, n_in), complex)
        upper = np.zeros((n_out, n_in), complex)
    return res, lower, upper


def _lsfd_repeated(
    frf: FRFData,
    lam: NDArray[Any],
    part: NDArray[Any],
    fraction: NDArray[Any],
    residuals: bool,
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[np.bool_], NDArray[Any]]:
    """LSFD of the selected poles where some coincide (a repeated mode of a symmetric
    structure, or one mode split in two): such a group is one pole of LSFD, its residue
    matrix ``R = sum_k psi_k l_k^T`` is split by the participation factors ``l_k`` (the
    least-squares ``Psi = R (L^T)^+``).  A group of more poles than references keeps the
    ``n_in`` most stable; ``keep`` says which poles remain, and the last array gives the
    poles LSFD used (a group's mean for its members)."""
    group, reps = _merge_close(lam)
    if reps.size == lam.size:
        return (*lsfd(frf, lam, residuals=residuals), np.ones(lam.size, dtype=bool), lam)
    res_g, lower, upper = lsfd(frf, reps, residuals=residuals)
    n_i = frf.n_in
    keep = np.ones(lam.size, dtype=bool)
    for g in range(reps.size):
        idx = np.flatnonzero(group == g)
        if idx.size > n_i:
            best = idx[np.argsort(-fraction[idx], kind="stable")[:n_i]]
            keep[np.setdiff1d(idx, best)] = False
    res = np.zeros((frf.n_out, n_i, lam.size), complex)
    for g in range(reps.size):
        idx = np.flatnonzero((group == g) & keep)
        if idx.size == 1:
            res[:, :, idx[0]] = res_g[:, :, g]
            continue
        L = part[:, idx]  # (n_i, m)
        psi = res_g[:, :, g] @ np.linalg.pinv(L.T)  # (n_out, m)
        for c, r in enumerate(idx):
            res[:, :, r] = np.outer(psi[:, c], L[:, c])
    return res[:, :, keep], lower, upper, keep, reps[group]


def _synthesise(modes: ModalTable, omega: NDArray[np.float64], decay: float) -> NDArray[Any]:
    """The model at ``s = i omega + decay`` in the table's form (as a windowed measurement)."""
    res = modes.residues
    assert res is not None
    k = FRF_FORMS[modes.form]
    s_eval = 1j * np.asarray(omega, dtype=float) + decay
    lam = modes.poles
    p1 = 1.0 / (s_eval[None, :] - lam[:, None])
    p2 = 1.0 / (s_eval[None, :] - lam.conj()[:, None])
    h = (np.einsum("oir,rf->oif", res, p1) + np.einsum("oir,rf->oif", res.conj(), p2)) * s_eval**k
    if modes.lower_residual is not None:
        h = h + modes.lower_residual[:, :, None] * s_eval ** (k - 2)
    if modes.upper_residual is not None:
        h = h + modes.upper_residual[:, :, None] * s_eval**k
    return np.asarray(h)


def mode_complexity(shapes: NDArray[Any]) -> NDArray[np.float64]:
    """``1 - MPC`` of each column: 0 for a real (normal) mode, up to 1.

    Parameters
    ----------
    shapes : ndarray, shape (n_dof, n_modes), complex

    Returns
    -------
    ndarray, shape (n_modes,)

    References
    ----------
    Pappa, Elliott & Schenk 1993 (mode phase collinearity, MPC, as
    ``((l1 - l2) / (l1 + l2))^2`` of the eigenvalues of the real/imaginary covariance).
    """
    phi = np.asarray(shapes, dtype=complex)
    x, y = phi.real, phi.imag
    sxx = np.einsum("ij,ij->j", x, x)
    syy = np.einsum("ij,ij->j", y, y)
    sxy = np.einsum("ij,ij->j", x, y)
    tr = sxx + syy
    disc = np.sqrt((sxx - syy) ** 2 + 4 * sxy**2)
    with np.errstate(divide="ignore", invalid="ignore"):
        mpc = np.where(tr > 0, (disc / tr) ** 2, 1.0)
    return readonly(np.clip(1.0 - mpc, 0.0, 1.0))


def _driving_points(
    outputs: Sequence[Channel], inputs: Sequence[Channel]
) -> dict[int, tuple[int, int]]:
    """reference index -> (output index, sign) of its driving point."""
    out = {}
    for j, ci in enumerate(inputs):
        for o, co in enumerate(outputs):
            if co.dof == ci.dof and ci.direction != 0:
                out[j] = (o, int(np.sign(co.direction) * np.sign(ci.direction)))
                break
    return out


def _shapes(
    A: NDArray[Any], outputs: Sequence[Channel], inputs: Sequence[Channel]
) -> tuple[NDArray[Any], bool]:
    """Mode shapes (n_out, n_modes) from modal constants (n_out, n_in, n_modes)."""
    n_o, _, n = A.shape
    dps = _driving_points(outputs, inputs)
    phi = np.zeros((n_o, n), complex)
    if dps:
        # per mode, the reference whose driving-point constant is largest (a roving hammer:
        # a mode that one hit direction does not excite is scaled from another)
        for r in range(n):
            j = max(dps, key=lambda jj: float(np.abs(A[dps[jj][0], jj, r])))
            o, sign = dps[j]
            root = np.sqrt(complex(sign * A[o, j, r]))
            phi[:, r] = A[:, j, r] / (root if root != 0 else 1.0)
        return phi, True
    j = int(np.argmax(np.sum(np.abs(A), axis=(0, 2))))
    phi = A[:, j, :].copy()
    for r in range(n):
        i = int(np.argmax(np.abs(phi[:, r])))
        if phi[i, r] != 0:
            phi[:, r] /= phi[i, r]
    return phi, False


def identify_modes(
    frf: FRFData,
    band: tuple[float, float],
    *,
    orders: Sequence[int] | None = None,
    freq_tol: float = 0.01,
    zeta_tol: float = 0.05,
    mac_tol: float = 0.02,
    cluster_tol: float = 0.01,
    min_stable_fraction: float = 0.3,
    zeta_max: float = 0.3,
    residuals: bool = True,
) -> ModalIdentification:
    """Identify the modes in a band automatically (pLSCF + stabilisation + LSFD).

    Parameters
    ----------
    frf : FRFData
        Measured FRFs (several references make it poly-reference).
    band : tuple of float
        ``(omega_lo, omega_hi)`` [rad/s]; must lie inside the data.
    orders : sequence of int, optional
        Model orders (degree of the denominator matrix polynomial; each gives up to
        ``order * n_in / 2`` modes); default 2, 4, ..., 64 for one reference and
        ``2 .. 64 // n_in`` for several.
    freq_tol, zeta_tol, mac_tol : float
        Stability tolerances between consecutive orders: relative frequency, relative
        damping and ``1 - MAC`` [-].
    cluster_tol : float
        Distance at which pole clusters are cut [-].
    min_stable_fraction : float
        Smallest fraction of the orders at which a mode must be stable [-].
    zeta_max : float
        Largest damping ratio of a physical pole [-].
    residuals : bool
        Fit lower and upper residuals in LSFD.

    Returns
    -------
    ModalIdentification

    Raises
    ------
    InputError
        A band outside the data or too narrow, bad options, or no stable mode in the band.

    References
    ----------
    Peeters et al. 2004; Reynders et al. 2012; Thesis section 3.2.3.
    """
    if not isinstance(frf, FRFData):
        raise InputError(f"frf must be FRFData, got {type(frf).__name__}")
    if not (isinstance(band, (tuple, list)) and len(band) == 2):
        raise InputError(f"band must be (omega_lo, omega_hi) [rad/s], got {describe(band)}")
    lo = check_real("band[0]", band[0], lo=0.0)
    hi = check_real("band[1]", band[1], lo=0.0, lo_open=True)
    data = frf.band(lo, hi)
    n_i = data.n_in
    if orders is None:
        # one reference: even orders (an odd one only adds a real pole)
        orders = list(range(2, 65, 2)) if n_i == 1 else list(range(2, 64 // n_i + 1))
    ords = sorted({check_int("orders entry", p, lo=1, hi=400) for p in orders})
    if len(ords) < 3:
        raise InputError(f"orders must hold at least 3 model orders, got {ords}")
    if (max(ords) + 1) * n_i > data.n_freq:
        raise InputError(
            f"model order {max(ords)} with {n_i} references needs more than "
            f"{data.n_freq} frequency lines in the band"
        )
    ftol = check_real("freq_tol", freq_tol, lo=0.0, lo_open=True, hi=0.5)
    ztol = check_real("zeta_tol", zeta_tol, lo=0.0, lo_open=True, hi=5.0)
    mtol = check_real("mac_tol", mac_tol, lo=0.0, lo_open=True, hi=1.0)
    ctol = check_real("cluster_tol", cluster_tol, lo=0.0, lo_open=True, hi=1.0)
    frac = check_real("min_stable_fraction", min_stable_fraction, lo=0.0, lo_open=True, hi=1.0)
    zmax = check_real("zeta_max", zeta_max, lo=0.0, lo_open=True, hi=1.0, hi_open=True)
    sigma = data.window_decay
    # the poles of the windowed data lie sigma to the left; widen the band's damping limit
    fitted = _plscf(np.asarray(data.H), np.asarray(data.omega), ords, (lo, hi), 1.0)
    # window correction: lambda = lambda_fit + sigma, then the damping limits apply
    for op in fitted:
        s = op.s + sigma
        wn = np.abs(s)
        z = -s.real / wn
        ok = (z > 0) & (z < zmax) & (wn >= lo) & (wn <= hi)
        op.s, op.shape, op.part, op.group = s[ok], op.shape[:, ok], op.part[:, ok], op.group[ok]
    _order_shapes(data, fitted, ftol, ztol)
    status = _stability(fitted, ftol, ztol, mtol, n_i)
    reps, members, fractions = _select(fitted, status, ctol, frac, n_i)
    if not reps:
        raise InputError(
            f"{data.source + ': ' if data.source else ''}no mode was stable over "
            f"{frac:.0%} of the orders in {lo / (2 * np.pi):g}..{hi / (2 * np.pi):g} Hz"
        )
    lam = np.array([fitted[k].s[r] for k, r in reps])
    order_ = np.argsort(np.abs(lam))
    lam = lam[order_]
    members = [members[i] for i in order_]
    fractions_arr = np.asarray(fractions)[order_]
    parts = np.stack([fitted[k].part[:, r] for k, r in reps], axis=1)[:, order_]
    res, lower, upper, keep, lam = _lsfd_repeated(data, lam, parts, fractions_arr, residuals)
    lam, fractions_arr = lam[keep], fractions_arr[keep]
    members = [members[i] for i in np.flatnonzero(keep)]
    wn = np.abs(lam)
    zeta = -lam.real / wn
    wd = lam.imag
    A = res * (2j * wd)[None, None, :]
    shapes, scaled = _shapes(A, data.outputs, data.inputs)
    table = ModalTable(
        wn,
        zeta,
        shapes,
        data.outputs,
        scaled=scaled,
        modal_constants=A,
        references=data.inputs,
        lower_residual=lower if residuals else None,
        upper_residual=upper if residuals else None,
        form=data.form,
        n_averages=data.n_averages,
        source=data.source,
    )
    # quality figures
    synth = _synthesise(table, data.omega, sigma)
    err = np.empty(lam.size)
    for r in range(lam.size):
        half = max(3.0 * zeta[r] * wn[r], 3.0 * (data.omega[1] - data.omega[0]))
        sel = np.abs(data.omega - wn[r]) <= half
        if not np.any(sel):
            sel = np.argmin(np.abs(data.omega - wn[r])) == np.arange(data.n_freq)
        num = np.linalg.norm(synth[:, :, sel] - data.H[:, :, sel])
        den = np.linalg.norm(data.H[:, :, sel])
        err[r] = num / den if den > 0 else 1.0
    if lam.size > 1:
        mm = np.array(mac(shapes, shapes), dtype=float)
        np.fill_diagonal(mm, 0.0)
        mac_nb = mm.max(axis=1)
    else:
        mac_nb = np.zeros(1)
    cx = np.asarray(mode_complexity(shapes))
    quality = (
        (1 - np.clip(err, 0, 1))
        * (1 - cx)
        * (1 - np.clip(mac_nb, 0, 1))
        * np.clip(fractions_arr, 0, 1)
    )
    table = dataclasses.replace(
        table,
        quality=quality,
        reconstruction_error=err,
        mac_neighbour=mac_nb,
        complexity=cx,
        stability=fractions_arr,
    )
    # the chart
    cluster_of: dict[tuple[int, int], int] = {}
    for m, mem in enumerate(members):
        for kr in mem:
            cluster_of[kr] = m
    order_col, w_col, z_col, st_col, cl_col = [], [], [], [], []
    for k, op in enumerate(fitted):
        for r in range(op.s.size):
            order_col.append(op.order)
            w_col.append(abs(op.s[r]))
            z_col.append(-op.s[r].real / abs(op.s[r]))
            st_col.append(int(status[k][r]))
            cl_col.append(cluster_of.get((k, r), -1))
    chart = StabilisationChart(
        orders=readonly(np.asarray(ords, dtype=np.int64)),
        order=readonly(np.asarray(order_col, dtype=np.int64)),
        omega=readonly(np.asarray(w_col, dtype=float)),
        zeta=readonly(np.asarray(z_col, dtype=float)),
        status=readonly(np.asarray(st_col, dtype=np.int64)),
        cluster=readonly(np.asarray(cl_col, dtype=np.int64)),
    )
    return ModalIdentification(modes=table, chart=chart, frf=data, band=(lo, hi))
