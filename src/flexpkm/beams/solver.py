"""Exact free vibration of multi-segment Euler–Bernoulli beams.

Natural frequencies are found with the Wittrick–Williams algorithm on the exact dynamic
stiffness matrix (DSM) of the assembled beam: the number of natural frequencies below a
trial frequency is ``J(omega) = sum_s J0_s(omega) + s{K(omega)}`` (clamped–clamped
frequencies of the segments below ``omega`` plus the number of negative eigenvalues of the
assembled DSM).  Bisection on ``J`` isolates every root in its own bracket, which is then
refined by a bracketed Illinois (modified regula falsi) iteration on the determinant of the
(pole-free, overflow-free) boundary and continuity matrix of the per-segment solution
coefficients, all brackets at once; every root is checked against the count on both
sides.  Mode shapes come from the null vector of that matrix.

References
----------
Thesis ch. 2.1.4 (exact frequency equations of a link with a platform mass, eq. 2.41–2.42)
and ch. 4.1 (stepped beam).  W. H. Wittrick and F. W. Williams, "A general algorithm for
computing natural frequencies of elastic structures", Q. J. Mech. Appl. Math. 24 (1971)
263–284.  R. D. Blevins, *Formulas for Natural Frequency and Mode Shape* (1979), Table 8-1.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_options, check_real, readonly
from flexpkm.beams._special import (
    _CYCLIC,
    basis_kind,
    clamped_count,
    end_bases,
    end_bases_masked,
    krylov,
    negative_count,
    segment_dsm_terms,
)
from flexpkm.beams.beam import Beam, EndCondition
from flexpkm.errors import ConvergenceError, InputError, RootCountError

Array = NDArray[np.float64]

_DEFAULT_OPTIONS: dict[str, Any] = {
    "rtol": 1e-15,
    "max_bisections": 200,
    "check_count": True,
}


# ---------------------------------------------------------------------------------------
# Dynamic stiffness and counting
# ---------------------------------------------------------------------------------------


def _betas(beam: Beam, omega: float) -> Array:
    """Wavenumbers beta_s = (omega^2 m_s / EI_s)^(1/4) [1/m] of every segment."""
    return np.array([math.sqrt(omega) * (s.mass_per_length / s.EI) ** 0.25 for s in beam.segments])


def _scales(beam: Beam) -> tuple[float, float]:
    """Reference length and stiffness used to non-dimensionalise the DSM."""
    return beam.length, max(s.EI for s in beam.segments)


def _assemble(beam: Beam, omega: float, subdivide: int) -> tuple[Array, int, float]:
    """DSM on the free DOFs, sum of J0 and the smallest |denominator| (pole proximity)."""
    Lr, EIr = _scales(beam)
    pieces = [s for s in beam.segments for _ in range(subdivide)]
    npc = len(pieces)
    lengths = np.array([s.length / subdivide for s in pieces])
    a = np.array([s.EI for s in pieces]) / EIr
    lam = (
        math.sqrt(omega) * np.array([(s.mass_per_length / s.EI) ** 0.25 for s in pieces]) * lengths
    )
    f1, f2, f3, f4, f5, f6, d = segment_dsm_terms(lam)
    rho = Lr / lengths
    c3, c2, c1 = a * rho**3 / d, a * rho**2 / d, a * rho / d
    n = 2 * (npc + 1)
    K = np.zeros((n, n))
    blocks = np.empty((npc, 4, 4))
    blocks[:, 0] = np.stack((c3 * f1, c2 * f2, c3 * f3, c2 * f4), axis=1)
    blocks[:, 1] = np.stack((c2 * f2, c1 * f5, -c2 * f4, c1 * f6), axis=1)
    blocks[:, 2] = np.stack((c3 * f3, -c2 * f4, c3 * f1, -c2 * f2), axis=1)
    blocks[:, 3] = np.stack((c2 * f4, c1 * f6, -c2 * f2, c1 * f5), axis=1)
    for i in range(npc):
        K[2 * i : 2 * i + 4, 2 * i : 2 * i + 4] += blocks[i]
    w2 = omega * omega
    locked = set()
    for node, end in ((0, beam.left), (n - 2, beam.right)):
        if end.w_locked:
            locked.add(node)
        else:
            K[node, node] += (end.translational_stiffness - w2 * end.mass) * Lr**3 / EIr
        if end.theta_locked:
            locked.add(node + 1)
        else:
            K[node + 1, node + 1] += (end.rotational_stiffness - w2 * end.rotary_inertia) * Lr / EIr
    free = [i for i in range(n) if i not in locked]
    j0 = int(np.sum(clamped_count(lam, d)))
    # distance to a pole: only pieces past the first clamped-clamped frequency (4.73) have
    # poles; below it d -> lam^4 / 6 is small without any pole
    near = np.abs(d[lam > 4.0])
    return K[np.ix_(free, free)], j0, float(np.min(near)) if near.size else math.inf


def dynamic_stiffness(beam: Beam, omega: float, *, subdivide: int = 1) -> tuple[Array, int]:
    """Assembled, non-dimensionalised DSM on the unlocked DOFs and ``sum J0``.

    DOFs are ``(w_i, L theta_i)`` at the segment boundaries (each segment optionally cut
    into ``subdivide`` equal pieces); the matrix is divided by ``EI_max / L**3``.  This is
    a congruence transformation of the physical DSM, so its inertia (number of negative
    eigenvalues) is unchanged.

    Returns
    -------
    K : ndarray, shape (n_free, n_free)
    j0 : int
        Number of clamped–clamped piece frequencies below ``omega``.
    """
    if not isinstance(beam, Beam):
        raise InputError(f"beam must be a Beam, got {type(beam).__name__}")
    omega = check_real("omega", omega, lo=0.0)
    subdivide = check_int("subdivide", subdivide, lo=1, hi=1000)
    K, j0, _ = _assemble(beam, omega, subdivide)
    return K, j0


#: Stiffness contrast above which counts are taken in extended precision (see count_below).
_MP_CONTRAST = 1e8
#: ``beta L`` (whole beam) below which counts are taken in extended precision: there the
#: inertia terms ~ (beta L)^4 < 1e-8 of the static stiffness (near-rigid modes on tiny springs).
_MP_LOW_LAMBDA = 1e-2


def _contrast(beam: Beam) -> float:
    """Largest non-dimensional segment stiffness ``(EI_s / EI_max) (L / L_s)^3``."""
    Lr, EIr = _scales(beam)
    return max((s.EI / EIr) * (Lr / s.length) ** 3 for s in beam.segments)


def _count_mp(beam: Beam, omega: float) -> int:
    """Wittrick–Williams count in extended precision (mpmath) with an LDL^T sign count.

    For beams with very short segments the DSM entries ~ EI / L_s^3 dwarf the physical
    small eigenvalues, which double precision then loses; the working precision here is
    raised by the number of digits lost.
    """
    import mpmath

    Lr, EIr = _scales(beam)
    lam_f = _betas(beam, omega) * np.array([s.length for s in beam.segments])
    lost = math.log10(max(_contrast(beam), 1.0)) + 4.0 * max(0.0, -math.log10(lam_f.min()))
    with mpmath.workdps(30 + int(lost)):
        mpf = mpmath.mpf
        w = mpf(omega)
        ns = beam.n_segments
        n = 2 * (ns + 1)
        K = [[mpf(0) for _ in range(n)] for _ in range(n)]
        j0 = 0
        for i, seg in enumerate(beam.segments):
            lam = (
                mpmath.sqrt(w)
                * (mpf(seg.mass_per_length) / mpf(seg.EI)) ** mpf(0.25)
                * mpf(seg.length)
            )
            C, S, Ch, Sh = mpmath.cos(lam), mpmath.sin(lam), mpmath.cosh(lam), mpmath.sinh(lam)
            d = 1 - C * Ch
            f1 = lam**3 * (C * Sh + S * Ch) / d
            f2 = lam**2 * S * Sh / d
            f3 = -(lam**3) * (S + Sh) / d
            f4 = lam**2 * (Ch - C) / d
            f5 = lam * (S * Ch - C * Sh) / d
            f6 = lam * (Sh - S) / d
            a = mpf(seg.EI) / mpf(EIr)
            rho = mpf(Lr) / mpf(seg.length)
            c3, c2, c1 = a * rho**3, a * rho**2, a * rho
            blk = [
                [c3 * f1, c2 * f2, c3 * f3, c2 * f4],
                [c2 * f2, c1 * f5, -c2 * f4, c1 * f6],
                [c3 * f3, -c2 * f4, c3 * f1, -c2 * f2],
                [c2 * f4, c1 * f6, -c2 * f2, c1 * f5],
            ]
            for r_ in range(4):
                for c_ in range(4):
                    K[2 * i + r_][2 * i + c_] += blk[r_][c_]
            ii = int(mpmath.floor(lam / mpmath.pi))
            sgn = 1 if d > 0 else (-1 if d < 0 else 0)
            j0 += ii - (1 - (1 - 2 * (ii % 2)) * sgn) // 2
        w2 = w * w
        locked = set()
        for node, end in ((0, beam.left), (n - 2, beam.right)):
            if end.w_locked:
                locked.add(node)
            else:
                K[node][node] += (
                    (mpf(end.translational_stiffness) - w2 * mpf(end.mass)) * mpf(Lr) ** 3 / EIr
                )
            if end.theta_locked:
                locked.add(node + 1)
            else:
                K[node + 1][node + 1] += (
                    (mpf(end.rotational_stiffness) - w2 * mpf(end.rotary_inertia)) * mpf(Lr) / EIr
                )
        free = [i for i in range(n) if i not in locked]
        A = [[K[i][j] for j in free] for i in free]
        # LDL^T without pivoting: the number of negative pivots is the number of negative
        # eigenvalues (Sylvester); the matrix is banded, so only nearby rows are updated
        m = len(A)
        neg = 0
        for k in range(m):
            p = A[k][k]
            if p < 0:
                neg += 1
            if p == 0:
                p = mpf(10) ** (-(mpmath.mp.dps - 5))
            for i in range(k + 1, min(m, k + 4)):
                f = A[i][k] / p
                if f == 0:
                    continue
                for j in range(k + 1, min(m, k + 4)):
                    A[i][j] -= f * A[k][j]
        return int(j0 + neg)


def count_below(beam: Beam, omega: float) -> int:
    """Wittrick–Williams count: number of natural frequencies below ``omega`` [rad/s].

    Rigid-body (zero-frequency) modes are included for ``omega > 0``.  Close to a
    clamped–clamped frequency of a segment the DSM entries are huge and its small
    eigenvalues inaccurate, so there the count is taken on the same beam with every
    segment cut into two or three pieces (the count is invariant under subdivision; the
    poles move).  Beams with very short, stiff segments (non-dimensional segment stiffness
    ``(EI_s / EI_max) (L / L_s)^3 > 1e8``) are counted in extended precision (mpmath),
    and so is every count at a frequency so low (whole-beam ``beta L < 1e-2``) that the
    inertia terms drown in the rounding of the static stiffness (near-rigid modes on
    very soft end springs).

    Parameters
    ----------
    beam : Beam
    omega : float
        Trial frequency [rad/s], finite; ``omega <= 0`` gives 0.

    Raises
    ------
    InputError
        If ``omega`` is not a finite real number.

    References
    ----------
    Wittrick & Williams (1971).
    """
    if not isinstance(beam, Beam):
        raise InputError(f"beam must be a Beam, got {type(beam).__name__}")
    omega = check_real("omega", omega)
    if omega <= 0.0:
        return 0
    if _contrast(beam) > _MP_CONTRAST:
        return _count_mp(beam, omega)
    if float(np.max(_betas(beam, omega) * beam.length)) < _MP_LOW_LAMBDA:
        # so low that the inertia terms (~ lam^4) drown in the rounding of the static
        # stiffness: only near-rigid modes (tiny end springs) live here
        return _count_mp(beam, omega)
    for sub in (1, 2, 3):
        K, j0, dmin = _assemble(beam, omega, sub)
        if dmin > 1e-4:
            break
    if K.size == 0:
        return j0
    return j0 + int(negative_count(K))


# ---------------------------------------------------------------------------------------
# Rigid-body modes
# ---------------------------------------------------------------------------------------


def _rigid_basis(beam: Beam) -> Array:
    """Coefficients ``(a, b)`` of rigid shapes ``a + b x``, shape (2, n_rigid), mass-normalised."""
    L = beam.length
    # constraints on (a, c) with c = b L (rigid shape a + c x / L): scale-free, so the rank
    # test needs no length scale (with rows [1, L] a tolerance ~ L counted a clamped end
    # of a 1e30 m beam as free)
    rows = []
    if beam.left.translational_stiffness > 0:
        rows.append([1.0, 0.0])
    if beam.left.rotational_stiffness > 0:
        rows.append([0.0, 1.0])
    if beam.right.translational_stiffness > 0:
        rows.append([1.0, 1.0])
    if beam.right.rotational_stiffness > 0:
        rows.append([0.0, 1.0])
    if rows:
        C = np.array(rows)
        _, sv, vt = np.linalg.svd(C)
        rank = int(np.sum(sv > 1e-12))
        N = vt[rank:].T / np.array([1.0, L])[:, None]  # back to (a, b)
    else:
        N = np.eye(2)
    if N.shape[1] == 0:
        return np.zeros((2, 0))
    # mass matrix of span{1, x}
    xn = beam.x_nodes
    m0 = m1 = m2 = 0.0
    for s, xa, xb in zip(beam.segments, xn[:-1], xn[1:], strict=True):
        m = s.mass_per_length
        m0 += m * (xb - xa)
        m1 += m * (xb**2 - xa**2) / 2.0
        m2 += m * (xb**3 - xa**3) / 3.0
    M = np.array([[m0, m1], [m1, m2]])
    for end, x in ((beam.left, 0.0), (beam.right, L)):
        M += end.mass * np.array([[1.0, x], [x, x * x]])
        M[1, 1] += end.rotary_inertia
    if N.shape[1] == 2:
        # translation, then rotation about the centre of mass (Gram–Schmidt on 1, x)
        N = np.eye(2)
    out = np.zeros((2, N.shape[1]))
    for j in range(N.shape[1]):
        v = N[:, j].copy()
        for i in range(j):
            v -= (out[:, i] @ M @ v) * out[:, i]
        v /= math.sqrt(v @ M @ v)
        # sign: positive slope if it has one, else positive value
        key = v[1] if abs(v[1]) * L > 1e-12 * abs(v[0]) else v[0]
        out[:, j] = v if key > 0 else -v
    return out


# ---------------------------------------------------------------------------------------
# Boundary / continuity matrix of the segment coefficients
# ---------------------------------------------------------------------------------------


def _coefficient_matrix(beam: Beam, omega: float, kinds: tuple[str, ...]) -> Array:
    """Square matrix A(omega) with A c = 0 for the 4 coefficients per segment.

    Rows: two left-end conditions, four continuity conditions per interior node (w, w',
    EI w'', EI w'''), two right-end conditions; each row divided by a positive factor
    (EI beta^d) so that the entries are O(1).  Its zeros are exactly the natural
    frequencies and it has no poles.
    """
    ns = beam.n_segments
    betas = _betas(beam, omega)
    A = np.zeros((4 * ns, 4 * ns))
    w2 = omega * omega
    B0, B1 = end_bases(kinds, betas * np.array([s.length for s in beam.segments]))
    row = 0
    # left end, segment 0 at xi = 0
    s0, b = beam.segments[0], betas[0]
    e = beam.left
    if e.w_locked:
        A[row, 0:4] = B0[0][0]
    else:
        A[row, 0:4] = (
            B0[0][3] + (e.translational_stiffness - w2 * e.mass) / (s0.EI * b**3) * B0[0][0]
        )
    row += 1
    if e.theta_locked:
        A[row, 0:4] = B0[0][1]
    else:
        A[row, 0:4] = (
            -B0[0][2] + (e.rotational_stiffness - w2 * e.rotary_inertia) / (s0.EI * b) * B0[0][1]
        )
    row += 1
    for i in range(ns - 1):
        sl, sr = beam.segments[i], beam.segments[i + 1]
        bl, br = betas[i], betas[i + 1]
        for dd in range(4):
            kl = sl.EI if dd >= 2 else 1.0
            kr = sr.EI if dd >= 2 else 1.0
            ratio = (kr * br**dd) / (kl * bl**dd)
            A[row, 4 * i : 4 * i + 4] = B1[i][dd]
            A[row, 4 * i + 4 : 4 * i + 8] = -ratio * B0[i + 1][dd]
            row += 1
    # right end, last segment at xi = L
    sn, b = beam.segments[-1], betas[-1]
    e = beam.right
    c = 4 * (ns - 1)
    if e.w_locked:
        A[row, c : c + 4] = B1[-1][0]
    else:
        A[row, c : c + 4] = (
            -B1[-1][3] + (e.translational_stiffness - w2 * e.mass) / (sn.EI * b**3) * B1[-1][0]
        )
    row += 1
    if e.theta_locked:
        A[row, c : c + 4] = B1[-1][1]
    else:
        A[row, c : c + 4] = (
            B1[-1][2] + (e.rotational_stiffness - w2 * e.rotary_inertia) / (sn.EI * b) * B1[-1][1]
        )
    return A


def _kinds_at(beam: Beam, omega: float) -> tuple[str, ...]:
    lam = _betas(beam, omega) * np.array([s.length for s in beam.segments])
    return tuple(basis_kind(float(v)) for v in lam)


# ---------------------------------------------------------------------------------------
# Fast evaluation (precomputed per beam): the same matrices with less Python per call
# ---------------------------------------------------------------------------------------


class _BeamData:
    """Per-beam constants and index arrays for :func:`_coefficient_matrix_fast`.

    Entry for entry the same arithmetic as :func:`_coefficient_matrix` (which stays the
    reference implementation, used for the null vectors), with the per-segment Python
    loops replaced by precomputed numpy index arrays.
    """

    def __init__(self, beam: Beam) -> None:
        segs = beam.segments
        ns = len(segs)
        self.beam = beam
        self.ns = ns
        self.q = np.array([(s.mass_per_length / s.EI) ** 0.25 for s in segs])
        self.lengths = np.array([s.length for s in segs])
        self.EI = np.array([s.EI for s in segs])
        n = 4 * ns
        self.n = n
        # continuity rows 2 + 4 i + dd, columns 4 i + j (left) and 4 (i + 1) + j (right)
        i, dd, j = np.meshgrid(np.arange(ns - 1), np.arange(4), np.arange(4), indexing="ij")
        rows = 2 + 4 * i + dd
        self.flat_left = (rows * n + 4 * i + j).ravel()
        self.flat_right = (rows * n + 4 * (i + 1) + j).ravel()
        # stiffness factor per derivative order: EI for dd >= 2, else 1
        kf = np.ones((ns, 4))
        kf[:, 2:] = self.EI[:, None]
        self.kf = kf
        self.length = beam.length
        self.Lr, self.EIr = _scales(beam)
        self.a = self.EI / self.EIr
        self.rho = self.Lr / self.lengths
        self.contrast = _contrast(beam)
        nd = 2 * (ns + 1)
        locked = set()
        for node, end in ((0, beam.left), (nd - 2, beam.right)):
            if end.w_locked:
                locked.add(node)
            if end.theta_locked:
                locked.add(node + 1)
        self.free_dofs = np.array([i for i in range(nd) if i not in locked], dtype=np.intp)


def _coefficient_matrices(data: _BeamData, omegas: Array, kry: NDArray[np.bool_]) -> Array:
    """:func:`_coefficient_matrix` at many frequencies at once, shape ``(n_w, n, n)``.

    ``kry[i, s]`` selects the Krylov basis for segment ``s`` at ``omegas[i]`` (else the
    exponential one).  Same entries as the per-segment loop of :func:`_coefficient_matrix`
    (to rounding), from precomputed index arrays.
    """
    beam = data.beam
    ns, n = data.ns, data.n
    nw = omegas.size
    betas = np.sqrt(omegas)[:, None] * data.q[None, :]  # (nw, ns)
    lam = betas * data.lengths[None, :]
    B0, B1 = end_bases_masked(kry, lam)
    A = np.zeros((nw, n, n))
    w2 = (omegas * omegas)[:, None]
    EI = data.EI
    e_ = beam.left
    b = betas[:, :1]
    if e_.w_locked:
        A[:, 0, 0:4] = B0[:, 0, 0]
    else:
        A[:, 0, 0:4] = (
            B0[:, 0, 3]
            + (e_.translational_stiffness - w2 * e_.mass) / (float(EI[0]) * b**3) * B0[:, 0, 0]
        )
    if e_.theta_locked:
        A[:, 1, 0:4] = B0[:, 0, 1]
    else:
        A[:, 1, 0:4] = (
            -B0[:, 0, 2]
            + (e_.rotational_stiffness - w2 * e_.rotary_inertia) / (float(EI[0]) * b) * B0[:, 0, 1]
        )
    if ns > 1:
        kb = data.kf[None, :, :] * betas[:, :, None] ** np.arange(4)  # (nw, ns, 4)
        ratio = kb[:, 1:] / kb[:, :-1]  # (nw, ns - 1, 4)
        flat = A.reshape(nw, -1)
        flat[:, data.flat_left] = B1[:, :-1].reshape(nw, -1)
        flat[:, data.flat_right] = (-ratio[:, :, :, None] * B0[:, 1:]).reshape(nw, -1)
    e_ = beam.right
    b = betas[:, -1:]
    c0 = 4 * (ns - 1)
    EIn = float(EI[-1])
    if e_.w_locked:
        A[:, n - 2, c0 : c0 + 4] = B1[:, -1, 0]
    else:
        A[:, n - 2, c0 : c0 + 4] = (
            -B1[:, -1, 3]
            + (e_.translational_stiffness - w2 * e_.mass) / (EIn * b**3) * B1[:, -1, 0]
        )
    if e_.theta_locked:
        A[:, n - 1, c0 : c0 + 4] = B1[:, -1, 1]
    else:
        A[:, n - 1, c0 : c0 + 4] = (
            B1[:, -1, 2]
            + (e_.rotational_stiffness - w2 * e_.rotary_inertia) / (EIn * b) * B1[:, -1, 1]
        )
    return A


def _coefficient_matrix_fast(data: _BeamData, omega: float, kinds: tuple[str, ...]) -> Array:
    """:func:`_coefficient_matrix` from precomputed per-beam data (same entries)."""
    kry = np.array([[k == "krylov" for k in kinds]])
    return np.asarray(_coefficient_matrices(data, np.array([float(omega)]), kry)[0], dtype=float)


def _polish(
    data: _BeamData,
    lo: Array,
    hi: Array,
    flo: Array,
    fhi: Array,
    kry: NDArray[np.bool_],
    rtol: float,
    max_iter: int = 500,
) -> Array:
    """Roots of the determinants in the brackets ``[lo, hi]`` (sign change), all at once.

    Illinois (modified regula falsi) on ``det A(omega)``, every bracket refined in one
    batched evaluation per step, with a bisection step whenever four steps did not halve
    the bracket.  Stops when the bracket is narrower than ``rtol |omega|`` (the
    tolerance of ``scipy.optimize.brentq`` with ``xtol = 0``) or ``det`` is exactly zero;
    returns the end with the smaller ``|det|``.

    References
    ----------
    M. Dowell and P. Jarratt, "A modified regula falsi method for computing the root of
    an equation", BIT 11 (1971) 168–174.
    """
    lo, hi = lo.astype(float), hi.astype(float)
    flo, fhi = flo.astype(float), fhi.astype(float)
    glo, ghi = flo.copy(), fhi.copy()  # Illinois weights (halved values)
    side = np.zeros(lo.size, dtype=np.int8)  # +1: lo moved last, -1: hi moved last
    bisect = np.zeros(lo.size, dtype=bool)
    w_ref = hi - lo  # width at the last checkpoint (every 4 steps)
    root = np.where(np.abs(flo) <= np.abs(fhi), lo, hi)
    active = (flo != 0.0) & (fhi != 0.0)
    root[flo == 0.0] = lo[flo == 0.0]
    root[(fhi == 0.0) & (flo != 0.0)] = hi[(fhi == 0.0) & (flo != 0.0)]
    for it in range(max_iter):
        width = hi - lo
        bisect[:] = False
        if it % 4 == 3:
            # safeguard: a bracket that did not halve in four steps is bisected once
            bisect = width > 0.5 * w_ref
            w_ref = width.copy()
        done = width <= rtol * np.maximum(np.abs(lo), np.abs(hi))
        finish = active & done
        root[finish] = np.where(np.abs(flo) <= np.abs(fhi), lo, hi)[finish]
        active &= ~done
        idx = np.flatnonzero(active)
        if idx.size == 0:
            return root
        a, b = lo[idx], hi[idx]
        ga, gb = glo[idx], ghi[idx]
        with np.errstate(all="ignore"):
            x = b - gb * (b - a) / (gb - ga)
        mid = 0.5 * (a + b)
        bad = ~((x > a) & (x < b)) | bisect[idx]
        x = np.where(bad, mid, x)
        stuck = ~((x > a) & (x < b))  # adjacent floats: the bracket cannot shrink
        if stuck.any():
            s_idx = idx[stuck]
            root[s_idx] = np.where(np.abs(flo) <= np.abs(fhi), lo, hi)[s_idx]
            active[s_idx] = False
            keep = ~stuck
            idx, x, a, b = idx[keep], x[keep], a[keep], b[keep]
            if idx.size == 0:
                continue
        fx = np.linalg.det(_coefficient_matrices(data, x, kry[idx]))
        zero = fx == 0.0
        if zero.any():
            root[idx[zero]] = x[zero]
            active[idx[zero]] = False
        same_lo = (np.sign(fx) == np.sign(flo[idx])) & ~zero
        same_hi = ~same_lo & ~zero
        i_lo, i_hi = idx[same_lo], idx[same_hi]
        # x replaces lo: if lo also moved last time, halve the weight kept at hi
        halve_hi = i_lo[side[i_lo] == 1]
        ghi[halve_hi] *= 0.5
        lo[i_lo], flo[i_lo], glo[i_lo], side[i_lo] = x[same_lo], fx[same_lo], fx[same_lo], 1
        halve_lo = i_hi[side[i_hi] == -1]
        glo[halve_lo] *= 0.5
        hi[i_hi], fhi[i_hi], ghi[i_hi], side[i_hi] = x[same_hi], fx[same_hi], fx[same_hi], -1
    raise ConvergenceError(  # pragma: no cover - bisection steps bound the iterations
        f"root polishing did not converge in {max_iter} steps"
    )


def _count_many(data: _BeamData, omegas: Array) -> NDArray[np.int64]:
    """:func:`count_below` at many frequencies (> 0) at once.

    The undivided DSMs of all frequencies are assembled and their inertia counted in one
    batched call; every frequency for which :func:`count_below` would not use that
    undivided double-precision DSM (a piece close to a clamped–clamped pole, a
    high-contrast beam, whole-beam ``beta L < 1e-2``) is handed to :func:`count_below`
    itself, so the result is the same count.
    """
    beam = data.beam
    omegas = np.asarray(omegas, dtype=float)
    out = np.zeros(omegas.size, dtype=np.int64)
    if omegas.size == 0:
        return out
    if data.contrast > _MP_CONTRAST:
        return np.array([count_below(beam, float(w)) for w in omegas], dtype=np.int64)
    sq = np.sqrt(omegas)
    lam = (sq[:, None] * data.q[None, :]) * data.lengths[None, :]  # (nw, ns)
    low = np.max(sq[:, None] * data.q[None, :], axis=1) * data.length < _MP_LOW_LAMBDA
    f1, f2, f3, f4, f5, f6, d = segment_dsm_terms(lam)
    a, rho = data.a, data.rho
    c3, c2, c1 = a * rho**3 / d, a * rho**2 / d, a * rho / d
    ns = data.ns
    nw = omegas.size
    n = 2 * (ns + 1)
    blocks = np.empty((nw, ns, 4, 4))
    blocks[:, :, 0] = np.stack((c3 * f1, c2 * f2, c3 * f3, c2 * f4), axis=-1)
    blocks[:, :, 1] = np.stack((c2 * f2, c1 * f5, -c2 * f4, c1 * f6), axis=-1)
    blocks[:, :, 2] = np.stack((c3 * f3, -c2 * f4, c3 * f1, -c2 * f2), axis=-1)
    blocks[:, :, 3] = np.stack((c2 * f4, c1 * f6, -c2 * f2, c1 * f5), axis=-1)
    K = np.zeros((nw, n, n))
    for i in range(ns):
        K[:, 2 * i : 2 * i + 4, 2 * i : 2 * i + 4] += blocks[:, i]
    w2 = omegas * omegas
    Lr, EIr = data.Lr, data.EIr
    for node, end in ((0, beam.left), (n - 2, beam.right)):
        if not end.w_locked:
            K[:, node, node] += (end.translational_stiffness - w2 * end.mass) * Lr**3 / EIr
        if not end.theta_locked:
            K[:, node + 1, node + 1] += (
                (end.rotational_stiffness - w2 * end.rotary_inertia) * Lr / EIr
            )
    j0 = np.sum(clamped_count(lam, d), axis=1)
    near = np.min(np.where(lam > 4.0, np.abs(d), math.inf), axis=1)
    free = data.free_dofs
    if free.size:
        Kf = K[:, free[:, None], free[None, :]]
        out[:] = j0 + negative_count(Kf)
    else:
        out[:] = j0
    for i in (int(v) for v in np.flatnonzero(low | ~(near > 1e-4))):
        out[i] = count_below(beam, float(omegas[i]))
    return out


# ---------------------------------------------------------------------------------------
# Result
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class BeamModes:
    """Natural frequencies and mass-normalised mode shapes of a :class:`Beam`.

    Attributes
    ----------
    omega : ndarray, shape (n_modes,)
        Flexible natural frequencies [rad/s], ascending (rigid-body modes excluded).
    rigid_modes : int
        Number of zero-frequency (rigid-body) modes; shapes via :meth:`rigid_shapes`.
    beam : Beam
        The beam solved.

    Notes
    -----
    Mode shapes are normalised so that
    ``int m phi_i phi_j dx + sum_ends (M phi_i phi_j + J phi_i' phi_j') = delta_ij``
    [phi in kg^-1/2].  Sign convention: the first of ``phi(L), L phi'(L), L^2 phi''(L),
    L^3 phi'''(L)`` whose magnitude exceeds 1e-8 of the largest of them is positive (for a
    cantilever: the tip displacement is positive).  Array contract: shapes evaluated at
    ``n_points`` points are ``(n_points, n_modes)``.

    References
    ----------
    Thesis eq. (2.37)–(2.42); Blevins (1979) Table 8-1.
    """

    omega: NDArray[np.float64]
    rigid_modes: int
    beam: Beam
    _coef: NDArray[np.float64] = field(repr=False)
    _beta: NDArray[np.float64] = field(repr=False)
    _kinds: tuple[tuple[str, ...], ...] = field(repr=False)
    _rigid: NDArray[np.float64] = field(repr=False)

    @property
    def n_modes(self) -> int:
        """Number of flexible modes."""
        return int(self.omega.size)

    @property
    def freq_hz(self) -> NDArray[np.float64]:
        """Flexible natural frequencies [Hz]."""
        return readonly(self.omega / (2.0 * math.pi))

    def _points(self, x: ArrayLike) -> Array:
        xa = check_array("x", x)
        xa = np.atleast_1d(xa).astype(float).ravel()
        L = self.beam.length
        tol = 1e-12 * L
        if np.any(xa < -tol) or np.any(xa > L + tol):
            raise InputError(f"x must lie in [0, {L:g}] m, got values in [{xa.min()}, {xa.max()}]")
        return np.asarray(np.clip(xa, 0.0, L), dtype=float)

    def derivatives(self, x: ArrayLike) -> NDArray[np.float64]:
        """Mode shapes and their first three x-derivatives at points ``x`` [m].

        Returns
        -------
        ndarray, shape (4, n_points, n_modes)
            ``[phi, phi', phi'', phi''']`` in kg^-1/2 m^-d.
        """
        xa = self._points(x)
        xn = self.beam.x_nodes
        ns = self.beam.n_segments
        idx = np.clip(np.searchsorted(xn, xa, side="right") - 1, 0, ns - 1)
        nm = self.n_modes
        out = np.zeros((4, xa.size, nm))
        for s in range(ns):
            mask = idx == s
            if not np.any(mask):
                continue
            xi = xa[mask] - xn[s]
            L_s = self.beam.segments[s].length
            b = self._beta[:, s]  # (n_modes,)
            u = b[:, None] * xi[None, :]  # (n_modes, n)
            coef = self._coef[:, s]  # (n_modes, 4)
            kry = np.array([self._kinds[k][s] == "krylov" for k in range(nm)], dtype=bool)
            vals = np.empty((4, nm, xi.size))
            if kry.any():
                # basis derivative d of Krylov function j is S_(j - d) (cyclic)
                S = krylov(u[kry])  # (4, n_k, n)
                vals[:, kry] = np.einsum("kj,djkn->dkn", coef[kry], S[_CYCLIC])
            ex = ~kry
            if ex.any():
                ue = u[ex]
                lam = (b * L_s)[ex][:, None]
                c, sn, e1, e2 = np.cos(ue), np.sin(ue), np.exp(-ue), np.exp(-(lam - ue))
                c0, c1, c2, c3 = (coef[ex, j][:, None] for j in range(4))
                vals[0, ex] = c0 * c + c1 * sn + c2 * e1 + c3 * e2
                vals[1, ex] = -c0 * sn + c1 * c - c2 * e1 + c3 * e2
                vals[2, ex] = -c0 * c - c1 * sn + c2 * e1 + c3 * e2
                vals[3, ex] = c0 * sn - c1 * c - c2 * e1 + c3 * e2
            vals *= (b[None, :] ** np.arange(4)[:, None])[:, :, None]
            out[:, mask, :] = np.swapaxes(vals, 1, 2)
        return readonly(out)

    def evaluate(self, x: ArrayLike, derivative: int = 0) -> NDArray[np.float64]:
        """Mode shapes (or derivative ``0..3``) at ``x`` [m], shape ``(n_points, n_modes)``."""
        d = check_int("derivative", derivative, lo=0, hi=3)
        return readonly(np.array(self.derivatives(x)[d]))

    def rigid_shapes(self, x: ArrayLike, derivative: int = 0) -> NDArray[np.float64]:
        """Mass-normalised rigid shapes ``a + b x`` at ``x``, shape ``(n_points, rigid_modes)``.

        With two rigid modes (free–free) the first is the translation and the second the
        rotation about the centre of mass.
        """
        d = check_int("derivative", derivative, lo=0, hi=3)
        xa = self._points(x)
        a, b = self._rigid
        if d == 0:
            out = a[None, :] + xa[:, None] * b[None, :]
        elif d == 1:
            out = np.broadcast_to(b[None, :], (xa.size, b.size)).copy()
        else:
            out = np.zeros((xa.size, b.size))
        return readonly(out)

    def count_below(self, omega: float) -> int:
        """Wittrick–Williams count of natural frequencies below ``omega`` [rad/s] (incl. rigid)."""
        return count_below(self.beam, float(omega))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (frequencies and the beam)."""
        return {
            "omega_rad_s": self.omega.tolist(),
            "freq_hz": self.freq_hz.tolist(),
            "rigid_modes": self.rigid_modes,
            "beam": self.beam.to_dict(),
        }

    def plot(self, ax: Any = None, *, n_points: int = 201) -> Any:
        """Plot the mode shapes along the beam (matplotlib, imported lazily)."""
        if ax is None:
            from flexpkm.plotting import new_figure

            _, ax = new_figure()
        x = np.linspace(0.0, self.beam.length, n_points)
        phi = self.evaluate(x)
        for k in range(self.n_modes):
            ax.plot(x, phi[:, k], label=f"mode {k + 1}: {self.freq_hz[k]:.4g} Hz")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("phi [kg^-1/2]")
        ax.legend()
        return ax


# ---------------------------------------------------------------------------------------
# Solver
# ---------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=64)
def _gauss(n: int) -> tuple[Array, Array]:
    x, w = np.polynomial.legendre.leggauss(n)
    return readonly(x), readonly(w)


#: Accepted range of the beam's length [m] and frequency scale sqrt(EI / (m L^4)) [rad/s]:
#: far beyond any physical beam, but inside it omega^2, L^3 and the DSM entries stay
#: representable in double precision.
_LENGTH_RANGE = (1e-30, 1e30)
_OMEGA_RANGE = (1e-60, 1e60)


def _check_scales(beam: Beam) -> None:
    L = beam.length
    w_ref = min(math.sqrt(s.EI / s.mass_per_length) for s in beam.segments) / L / L
    for name, v, unit, (lo, hi) in (
        ("length", L, "m", _LENGTH_RANGE),
        ("frequency scale sqrt(EI / (m L^4))", w_ref, "rad/s", _OMEGA_RANGE),
    ):
        if not lo <= v <= hi:
            raise InputError(
                f"beam {name} = {v:.3g} {unit} is outside [{lo:g}, {hi:g}]: rescale the "
                "units (the solver works in double precision)"
            )


def _null_vector(A: Array) -> Array:
    """Right null vector of ``A`` after Ruiz row/column equilibration.

    Segments of very different stiffness give rows and columns of very different size
    (EI ratios enter the moment and shear continuity rows); unscaled, the SVD's smallest
    singular vector is then polluted by rounding in the large entries.  Scaling ``D_r A
    D_c`` keeps the null space (mapped by ``D_c``) and makes it well determined.
    """
    dr = np.ones(A.shape[0])
    dc = np.ones(A.shape[1])
    B = A.copy()
    for _ in range(8):
        r = np.sqrt(np.max(np.abs(B), axis=1))
        c = np.sqrt(np.max(np.abs(B), axis=0))
        r[r == 0] = 1.0
        c[c == 0] = 1.0
        B = B / r[:, None] / c[None, :]
        dr /= r
        dc /= c
    _, _, vt = np.linalg.svd(B)
    v = dc * vt[-1]
    return np.asarray(v / np.linalg.norm(v), dtype=float)


def _null_vectors(A: Array) -> Array:
    """:func:`_null_vector` of stacked matrices ``A[i]`` (same equilibration), ``(n, n_cols)``."""
    n_mat = A.shape[0]
    dr = np.ones((n_mat, A.shape[1]))
    dc = np.ones((n_mat, A.shape[2]))
    B = A.copy()
    for _ in range(8):
        r = np.sqrt(np.max(np.abs(B), axis=2))
        c = np.sqrt(np.max(np.abs(B), axis=1))
        r[r == 0] = 1.0
        c[c == 0] = 1.0
        B = B / r[:, :, None] / c[:, None, :]
        dr /= r
        dc /= c
    _, _, vt = np.linalg.svd(B)
    v = dc * vt[:, -1, :]
    return np.asarray(v / np.linalg.norm(v, axis=1, keepdims=True), dtype=float)


def _check_solver_options(options: Mapping[str, Any] | None) -> dict[str, Any]:
    if options is not None and not isinstance(options, Mapping):
        raise InputError(f"options must be a mapping, got {type(options).__name__}")
    opts = check_options(
        "options", dict(options) if options is not None else None, _DEFAULT_OPTIONS
    )
    opts["rtol"] = check_real("options['rtol']", opts["rtol"], lo=1e-15, hi=1e-3)
    opts["max_bisections"] = check_int(
        "options['max_bisections']", opts["max_bisections"], lo=20, hi=10_000
    )
    if not isinstance(opts["check_count"], bool):
        raise InputError(
            f"options['check_count'] must be True or False, got {opts['check_count']!r}"
        )
    return opts


def solve_modes(
    beam: Beam, n_modes: int, *, options: Mapping[str, Any] | None = None, **kwargs: Any
) -> BeamModes:
    """Natural frequencies and mass-normalised mode shapes of a multi-segment beam.

    Parameters
    ----------
    beam : Beam
        The beam.
    n_modes : int
        Number of flexible modes wanted (>= 1); rigid-body modes are reported separately.
    options : mapping, optional
        ``rtol`` (relative width of the final root bracket, default 1e-15), ``max_bisections``
        (default 200), ``check_count`` (verify every root with the WW count just below
        and above it: at relative offsets of 1e-8, re-counted in extended precision if the
        double-precision count is noisy there, then up to 1e-4 inside its bracket;
        default True).

    Returns
    -------
    BeamModes

    Raises
    ------
    RootCountError
        If a root does not agree with the Wittrick–Williams count.
    ConvergenceError
        If two frequencies cannot be separated by bisection.

    References
    ----------
    Wittrick & Williams (1971); thesis ch. 2.1.4, eq. (2.41)–(2.42).
    """
    if kwargs:
        raise TypeError(f"solve_modes() got unexpected keyword argument(s): {', '.join(kwargs)}")
    if not isinstance(beam, Beam):
        raise InputError(f"beam must be a Beam, got {type(beam).__name__}")
    n_modes = check_int("n_modes", n_modes, lo=1, hi=1000)
    opts = _check_solver_options(options)
    _check_scales(beam)
    rigid = _rigid_basis(beam)
    n_rigid = rigid.shape[1]
    data = _BeamData(beam)
    target = n_rigid + n_modes

    def J(w: float) -> int:
        return count_below(beam, w)

    # an upper bound
    L = beam.length
    EIm = float(np.mean([s.EI for s in beam.segments]))
    mm = float(np.mean([s.mass_per_length for s in beam.segments]))
    w_hi = 1.0813 * ((target + 1) * math.pi / L) ** 2 * math.sqrt(EIm / mm)
    c_hi = J(w_hi)
    for _ in range(200):
        if c_hi >= target:
            break
        w_hi *= 2.0
        c_hi = J(w_hi)
    else:  # pragma: no cover - physically impossible for finite springs
        raise ConvergenceError(f"could not bracket {target} natural frequencies")
    # isolate every root with index n_rigid+1 .. target: bisection of every unresolved
    # interval, all midpoints of one level counted in one batched call (the intervals and
    # midpoints are those of a depth-first bisection; only the order of the counts differs)
    brackets: list[tuple[float, float, int]] = []  # (lo, hi, index k) with J(lo)=k-1, J(hi)=k
    level: list[tuple[float, int, float, int]] = [(0.0, n_rigid, w_hi, c_hi)]
    max_bis = int(opts["max_bisections"])
    depth = 0
    while level:
        todo = []
        for lo, clo, hi, chi in level:
            if clo >= target or chi == clo:
                continue
            if chi - clo == 1:
                brackets.append((lo, hi, chi))
                continue
            if depth > max_bis:
                raise ConvergenceError(
                    f"natural frequencies {clo + 1}..{chi} could not be separated near "
                    f"{hi:.17g} rad/s (repeated or nearly repeated roots)"
                )
            todo.append((lo, clo, hi, chi))
        if not todo:
            break
        mids = [0.5 * (lo + hi) for lo, _, hi, _ in todo]
        cmids = _count_many(data, np.array(mids))
        level = []
        for (lo, clo, hi, chi), mid, cmid in zip(todo, mids, cmids, strict=True):
            level.append((lo, clo, mid, int(cmid)))
            level.append((mid, int(cmid), hi, chi))
        depth += 1
    brackets.sort(key=lambda t: t[2])
    # shrink every bracket so that hi/lo <= 1.5 (one basis per segment suits the whole
    # bracket): the same bisection per bracket, all brackets counted in one batched call
    # per step
    shrunk = [[lo, hi, k] for lo, hi, k in brackets]
    for _ in range(max_bis):
        active = [b for b in shrunk if not (b[0] > 0 and b[1] <= 1.5 * b[0])]
        if not active:
            break
        mids = [0.5 * (b[0] + b[1]) for b in active]
        cmids = _count_many(data, np.array(mids))
        for b, mid, cmid in zip(active, mids, cmids, strict=True):
            if cmid >= b[2]:
                b[1] = mid
            else:
                b[0] = mid
    omegas = np.zeros(n_modes)
    coefs = np.zeros((n_modes, beam.n_segments, 4))
    betas = np.zeros((n_modes, beam.n_segments))
    kinds_all: list[tuple[str, ...]] = []
    rtol = float(opts["rtol"])
    polished: list[tuple[float, float, int, float, tuple[str, ...]]] = []
    pre: list[tuple[float, float, int, float, float, tuple[str, ...]]] = []
    for lo_, hi_, k_ in shrunk:
        lo, hi, k = float(lo_), float(hi_), int(k_)
        if lo <= 0.0:
            raise ConvergenceError(
                f"natural frequency {k} lies below {hi:.3g} rad/s, too close to zero to "
                "resolve in double precision (a near-rigid mode: an end spring this soft, "
                "or an end mass this heavy, is best modelled as absent / as a locked end)"
            )
        kinds = _kinds_at(beam, hi)
        pre.append((lo, hi, k, math.nan, math.nan, kinds))
    # determinants at every bracket end in one batched evaluation
    if pre:
        kry = np.array([[kd == "krylov" for kd in p[5]] for p in pre])
        ends = np.array([[p[0], p[1]] for p in pre]).ravel()
        fends = np.linalg.det(_coefficient_matrices(data, ends, np.repeat(kry, 2, axis=0)))
        pre = [
            (lo, hi, k, float(fends[2 * i]), float(fends[2 * i + 1]), kinds)
            for i, (lo, hi, k, _, _, kinds) in enumerate(pre)
        ]
    ready: list[tuple[float, float, int, float, float, tuple[str, ...]]] = []
    for lo, hi, k, flo, fhi, kinds in pre:

        def f(w: float, kinds: tuple[str, ...] = kinds) -> float:
            return float(np.linalg.det(_coefficient_matrix_fast(data, w, kinds)))

        if flo * fhi > 0:
            # the root may sit on a bracket end to rounding: widen by a hair if the count
            # allows it
            for _ in range(3):
                lo2, hi2 = lo * (1 - 1e-9), hi * (1 + 1e-9)
                if J(hi2) == k:
                    hi, fhi = hi2, f(hi2)
                if lo2 > 0 and J(lo2) == k - 1:
                    lo, flo = lo2, f(lo2)
                if flo * fhi <= 0:
                    break
        if flo * fhi > 0:
            raise RootCountError(
                f"mode {k}: the characteristic determinant does not change sign in "
                f"[{lo:.17g}, {hi:.17g}] rad/s although the Wittrick–Williams count says "
                "one root lies there"
            )
        ready.append((lo, hi, k, flo, fhi, kinds))
    if ready:
        kry = np.array([[kd == "krylov" for kd in p[5]] for p in ready])
        roots = _polish(
            data,
            np.array([p[0] for p in ready]),
            np.array([p[1] for p in ready]),
            np.array([p[3] for p in ready]),
            np.array([p[4] for p in ready]),
            kry,
            rtol,
        )
        polished = [
            (lo, hi, k, float(r), kinds)
            for (lo, hi, k, _, _, kinds), r in zip(ready, roots, strict=True)
        ]
    if opts["check_count"]:
        # Count just below and above every root, inside its isolating bracket.  Close to a
        # root the count is limited by rounding in the DSM (short, stiff segments give
        # entries ~ EI / L_s^3 whose differences carry the small eigenvalue), so the offset
        # grows from 1e-8 to 1e-4 until both counts are clear of that noise (or the count
        # is redone in extended precision, which resolves it at 1e-8).  The first offset
        # is counted for all roots in one batched call; a root that fails it goes through
        # the whole ladder.
        eps0 = 1e-8
        pts = np.array([[r * (1 - eps0), r * (1 + eps0)] for _, _, _, r, _ in polished])
        first = _count_many(data, pts.ravel()).reshape(-1, 2) if polished else pts
        for (lo, hi, k, root, _), (c_lo, c_hi) in zip(polished, first, strict=True):
            p_lo, p_hi = root * (1 - eps0), root * (1 + eps0)
            below = int(c_lo) if p_lo > lo else k - 1
            above = int(c_hi) if p_hi < hi else k
            if below == k - 1 and above == k:
                continue
            for eps in (1e-8, 1e-7, 1e-6, 1e-5, 1e-4):
                p_lo, p_hi = root * (1 - eps), root * (1 + eps)
                below = J(p_lo) if p_lo > lo else k - 1
                above = J(p_hi) if p_hi < hi else k
                if below == k - 1 and above == k:
                    break
                if eps == 1e-8:
                    below = _count_mp(beam, p_lo) if p_lo > lo else k - 1
                    above = _count_mp(beam, p_hi) if p_hi < hi else k
                    if below == k - 1 and above == k:
                        break
            else:
                raise RootCountError(
                    f"root {root:.17g} rad/s was meant to be natural frequency number {k} but "
                    f"the Wittrick–Williams count gives {below} below and {above} above it "
                    "(offsets 1e-8 ... 1e-4)"
                )
    if polished:
        w_roots = np.array([p[3] for p in polished])
        kry = np.array([[kd == "krylov" for kd in p[4]] for p in polished])
        nulls = _null_vectors(_coefficient_matrices(data, w_roots, kry))
    for j, (_, _, k, root, kinds) in enumerate(polished):
        i = k - n_rigid - 1
        omegas[i] = root
        coefs[i] = nulls[j].reshape(beam.n_segments, 4)
        betas[i] = _betas(beam, root)
        kinds_all.append(kinds)
    result = BeamModes(
        omega=readonly(omegas),
        rigid_modes=n_rigid,
        beam=beam,
        _coef=coefs,
        _beta=betas,
        _kinds=tuple(kinds_all),
        _rigid=readonly(rigid),
    )
    # mass normalisation and sign convention
    coefs = _normalise(result)
    coefs.setflags(write=False)
    betas.setflags(write=False)
    return BeamModes(
        omega=result.omega,
        rigid_modes=n_rigid,
        beam=beam,
        _coef=coefs,
        _beta=betas,
        _kinds=result._kinds,
        _rigid=result._rigid,
    )


def _normalise(modes: BeamModes) -> Array:
    beam = modes.beam
    xn = beam.x_nodes
    norm2 = np.zeros(modes.n_modes)
    # Gauss points of every segment and both ends, evaluated in one call
    xs, ws = [], []
    for s, seg in enumerate(beam.segments):
        lam_max = float(np.max(modes._beta[:, s])) * seg.length
        xg, wg = _gauss(24 + int(lam_max))
        x = xn[s] + (xg + 1.0) * 0.5 * seg.length
        xs.append(np.clip(x, xn[s], xn[s + 1]))
        ws.append(wg)
    allx = np.concatenate([*xs, np.array([0.0, beam.length])])
    vals = modes.derivatives(allx)
    start = 0
    for seg, x, wg in zip(beam.segments, xs, ws, strict=True):
        phi = vals[0, start : start + x.size]
        start += x.size
        norm2 += seg.mass_per_length * 0.5 * seg.length * (wg @ (phi * phi))
    ends = vals[:, start:]
    for j, end in enumerate((beam.left, beam.right)):
        norm2 += end.mass * ends[0, j] ** 2 + end.rotary_inertia * ends[1, j] ** 2
    scale = 1.0 / np.sqrt(norm2)
    L = beam.length
    tip = ends[:, 1, :] * (L ** np.arange(4))[:, None]  # (4, n_modes)
    for k in range(modes.n_modes):
        v = tip[:, k]
        big = np.abs(v) > 1e-8 * np.max(np.abs(v))
        first = int(np.argmax(big))
        if v[first] < 0:
            scale[k] = -scale[k]
    return np.array(modes._coef * scale[:, None, None])


__all__ = ["BeamModes", "EndCondition", "count_below", "dynamic_stiffness", "solve_modes"]
