"""Reference beam solver written as plain per-frequency, per-segment loops.

The library (:mod:`flexpkm.beams`) builds the boundary and continuity matrix of the segment
coefficients for many frequencies at once from precomputed index arrays, takes its null
vectors in one stacked SVD, refines all roots in one batched iteration and counts with one
DSM assembly shared by its double and extended-precision paths.  This module does each of
those things the slow, obvious way, so that tests (and ``benchmarks/bench_beams.py``, as its
baseline) can compare the public solver with it:

* :func:`coefficient_matrix` — the matrix at one frequency, row by row (the same bases,
  :func:`flexpkm.beams._special.end_bases`, and the same row scaling as the library);
* :func:`null_vector` — the right null vector of one matrix by inverse iteration;
* :func:`isolating_brackets`, :func:`loop_roots` — depth-first bisection on the public
  :func:`flexpkm.beams.count_below`, then ``scipy.optimize.brentq`` per root;
* :func:`count_below_mp` — a Wittrick–Williams count in extended precision (``mpmath``)
  from the classical ``cos, sin, cosh, sinh`` form of the segment dynamic stiffness
  (Banerjee 1997), its inertia from the signs of the leading principal minors, one
  scalar at a time;
* :func:`plain_characteristic` — the unscaled frequency determinant of a shape family.

References
----------
W. H. Wittrick and F. W. Williams, Q. J. Mech. Appl. Math. 24 (1971) 263–284; J. R.
Banerjee, Computers & Structures 63 (1997) 101–103; thesis eq. (2.41)–(2.42); Jacobi's
rule for the inertia: F. R. Gantmacher, *The Theory of Matrices* vol. 1 (1959) ch. X §3.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.optimize import brentq

from flexpkm.beams import Beam, count_below, get_shape
from flexpkm.beams._special import KRYLOV_MAX, end_bases

Array = np.ndarray


def betas(beam: Beam, omega: float) -> Array:
    """Wavenumbers ``beta_s = (omega^2 m_s / EI_s)^(1/4)`` [1/m] of every segment."""
    return np.array([math.sqrt(omega) * (s.mass_per_length / s.EI) ** 0.25 for s in beam.segments])


def krylov_mask(beam: Beam, omega: float) -> Array:
    """Segments with ``beta L <= KRYLOV_MAX`` at ``omega`` (Krylov basis, else exponential)."""
    lam = betas(beam, omega) * np.array([s.length for s in beam.segments])
    return np.array([float(v) <= KRYLOV_MAX for v in lam])


def coefficient_matrix(beam: Beam, omega: float, krylov: Array) -> Array:
    """Square matrix A(omega) with A c = 0 for the 4 coefficients per segment.

    Rows: two left-end conditions, four continuity conditions per interior node (w, w',
    EI w'', EI w'''), two right-end conditions; each row divided by a positive factor
    (EI beta^d) so that the entries are O(1).  Its zeros are exactly the natural
    frequencies and it has no poles.
    """
    ns = beam.n_segments
    b_s = betas(beam, omega)
    A = np.zeros((4 * ns, 4 * ns))
    w2 = omega * omega
    B0, B1 = end_bases(np.asarray(krylov), b_s * np.array([s.length for s in beam.segments]))
    row = 0
    # left end, segment 0 at xi = 0
    s0, b = beam.segments[0], b_s[0]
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
        bl, br = b_s[i], b_s[i + 1]
        for dd in range(4):
            kl = sl.EI if dd >= 2 else 1.0
            kr = sr.EI if dd >= 2 else 1.0
            ratio = (kr * br**dd) / (kl * bl**dd)
            A[row, 4 * i : 4 * i + 4] = B1[i][dd]
            A[row, 4 * i + 4 : 4 * i + 8] = -ratio * B0[i + 1][dd]
            row += 1
    # right end, last segment at xi = L
    sn, b = beam.segments[-1], b_s[-1]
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


def null_vector(A: Array) -> Array:
    """Right null vector of a (numerically) singular ``A``, unit norm, by inverse iteration.

    Two solves ``(A + s I) x_{k+1} = x_k`` from a fixed start, with a shift ``s`` of 1e-14
    of the largest entry (``A`` may be singular to the last bit): the component along the
    null vector grows by ``1 / sigma_min`` per step, the others by at most
    ``1 / sigma_{n-1}``.
    """
    shifted = A + 1e-14 * np.max(np.abs(A)) * np.eye(A.shape[0])
    x = np.linspace(1.0, 2.0, A.shape[0])
    for _ in range(2):
        x = np.linalg.solve(shifted, x / np.linalg.norm(x))
    return np.asarray(x / np.linalg.norm(x), dtype=float)


def node_values(beam: Beam, omega: float, krylov: Array) -> Array:
    """``phi, phi', phi'', phi'''`` at the segment boundaries, shape (4, n_segments + 1),
    of the null vector of :func:`coefficient_matrix` (arbitrary scale and sign)."""
    c = null_vector(coefficient_matrix(beam, omega, krylov)).reshape(beam.n_segments, 4)
    b_s = betas(beam, omega)
    B0, B1 = end_bases(np.asarray(krylov), b_s * np.array([s.length for s in beam.segments]))
    cols = [B0[s] @ c[s] * b_s[s] ** np.arange(4) for s in range(beam.n_segments)]
    cols.append(B1[-1] @ c[-1] * b_s[-1] ** np.arange(4))
    return np.array(cols).T


def isolating_brackets(beam: Beam, n_modes: int, n_rigid: int) -> list[tuple[float, float, int]]:
    """``(lo, hi, k)`` with ``count_below(lo) = k - 1``, ``count_below(hi) = k`` and
    ``hi <= 1.5 lo`` for the flexible modes ``k = n_rigid + 1 .. n_rigid + n_modes``."""
    target = n_rigid + n_modes
    hi = 1.0
    while count_below(beam, hi) < target:
        hi *= 2.0
    out = []
    for k in range(n_rigid + 1, target + 1):
        lo, up = 0.0, hi
        for _ in range(400):
            narrow = lo > 0 and up <= 1.5 * lo
            if narrow and count_below(beam, lo) == k - 1 and count_below(beam, up) == k:
                break
            mid = 0.5 * (lo + up)
            if count_below(beam, mid) >= k:
                up = mid
            else:
                lo = mid
        else:
            raise RuntimeError(f"mode {k} could not be isolated")
        out.append((lo, up, k))
    return out


def loop_roots(beam: Beam, brackets: list[tuple[float, float, int]]) -> Array:
    """The root of ``det A`` in every bracket (``brentq``, basis chosen at ``hi``), each
    checked with the count 1e-8 below and above it."""
    out = np.empty(len(brackets))
    for i, (lo, hi, k) in enumerate(brackets):
        mask = krylov_mask(beam, hi)

        def f(x: float, mask: Array = mask) -> float:
            return float(np.linalg.det(coefficient_matrix(beam, x, mask)))

        r = float(brentq(f, lo, hi, xtol=1e-300, rtol=1e-15, maxiter=500))
        if count_below(beam, r * (1 - 1e-8)) != k - 1 or count_below(beam, r * (1 + 1e-8)) != k:
            raise RuntimeError("loop root failed the count")
        out[i] = r
    return out


def count_below_mp(beam: Beam, omega: float) -> int:
    """Wittrick–Williams count at ``omega`` [rad/s] in extended precision, one segment at a time.

    DSM of each segment from ``cos, sin, cosh, sinh`` of ``lam = beta L_s`` (Banerjee
    1997), non-dimensionalised by ``EI_max / L^3`` with DOFs ``(w, L theta)``; end springs
    and inertias on the diagonal, locked DOFs removed; ``J0`` of each segment plus the
    sign changes of the leading principal minors (Jacobi's rule).  Working precision: 30 digits plus
    those lost to the stiffness contrast and to ``(beta L)^4`` at low frequencies.
    """
    import mpmath

    if omega <= 0:
        return 0
    Lr, EIr = beam.length, max(s.EI for s in beam.segments)
    contrast = max((s.EI / EIr) * (Lr / s.length) ** 3 for s in beam.segments)
    lam_f = betas(beam, omega) * np.array([s.length for s in beam.segments])
    lost = math.log10(max(contrast, 1.0)) + 4.0 * max(0.0, -math.log10(lam_f.min()))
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
        A = mpmath.matrix([[K[i][j] for j in free] for i in free])
        # Jacobi: the number of negative eigenvalues is the number of sign changes in the
        # sequence of leading principal minors 1, D_1, ..., D_n (none of them zero)
        minors = [mpf(1)] + [mpmath.det(A[:k, :k]) for k in range(1, A.rows + 1)]
        if any(m == 0 for m in minors):
            raise ZeroDivisionError("a leading principal minor vanishes")
        neg = sum(1 for m0, m1 in itertools.pairwise(minors) if m0 * m1 < 0)
        return int(j0 + neg)


def plain_characteristic(name: str, lam: float, mass_ratio: float, j: float = 0.0) -> float:
    """The plain (unscaled) frequency determinant of a shape family in the classical basis.

    ``cos, sin, cosh, sinh`` basis, no scaling: overflows for ``lam`` above ~700 and
    loses accuracy long before; the naive reference of the shape-sweep tests and benchmark
    (thesis eq. 2.41–2.42).
    """
    shape = get_shape(name)
    c, s, ch, sh = math.cos(lam), math.sin(lam), math.cosh(lam), math.sinh(lam)
    # rows of derivatives 0..3 (per unit beta^d) at x = 0 and x = L for [cos, sin, cosh, sinh]
    d0: list[list[float]] = [[1, 0, 1, 0], [0, 1, 0, 1], [-1, 0, 1, 0], [0, -1, 0, 1]]
    d1: list[list[float]] = [[c, s, ch, sh], [-s, c, sh, ch], [-c, -s, ch, sh], [s, -c, sh, ch]]
    rows = [d0[0], d0[1] if shape.left == "fixed" else d0[2]]
    right = shape.right
    if right == "free":
        rows += [d1[2], d1[3]]
    elif right == "pinned":
        rows += [d1[0], d1[2]]
    elif right == "fixed":
        rows += [d1[0], d1[1]]
    else:
        r = mass_ratio
        rows += [
            [-a - r * lam * b for a, b in zip(d1[3], d1[0], strict=True)],
            [a - j * lam**3 * b for a, b in zip(d1[2], d1[1], strict=True)],
        ]
    return float(np.linalg.det(np.array(rows, dtype=float)))
