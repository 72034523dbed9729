"""The boundary and continuity matrix of the segment coefficients, its roots and null vectors.

On every segment the deflection is ``w = sum_j c_j phi_j(beta xi)`` in the Krylov or the
exponential basis of :mod:`flexpkm.beams._special`; the ``4 n_segments`` conditions (two
per end, four continuity conditions per interior node) form a square matrix ``A(omega)``
with ``A c = 0``.  Each row is divided by a positive factor (``EI beta^d``), so the entries
are O(1); ``det A`` has no poles and vanishes exactly at the natural frequencies.

References
----------
Thesis ch. 2.1.4, eq. (2.41)–(2.42) (frequency equation of a link with a platform mass);
R. D. Blevins, *Formulas for Natural Frequency and Mode Shape* (1979), ch. 8.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flexpkm.beams._special import KRYLOV_MAX, end_bases
from flexpkm.beams.beam import Beam, EndCondition
from flexpkm.errors import ConvergenceError

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class CharData:
    """Per-beam constants and index arrays of :func:`coefficient_matrices`."""

    beam: Beam
    q: Array  # (m / EI)^(1/4) per segment [s^(1/2) / m]
    lengths: Array  # [m]
    EI: Array  # [N m^2]
    kf: Array  # (n_segments, 4): stiffness factor of derivative order d, EI for d >= 2
    flat_left: NDArray[np.intp]  # continuity entries of the left segment (flat index)
    flat_right: NDArray[np.intp]  # ... and of the right segment

    @classmethod
    def of(cls, beam: Beam) -> CharData:
        """The constants of ``beam``."""
        segs = beam.segments
        ns = len(segs)
        n = 4 * ns
        EI = np.array([s.EI for s in segs])
        # continuity rows 2 + 4 i + dd, columns 4 i + j (left) and 4 (i + 1) + j (right)
        i, dd, j = np.meshgrid(np.arange(ns - 1), np.arange(4), np.arange(4), indexing="ij")
        rows = 2 + 4 * i + dd
        kf = np.ones((ns, 4))
        kf[:, 2:] = EI[:, None]
        return cls(
            beam=beam,
            q=np.array([(s.mass_per_length / s.EI) ** 0.25 for s in segs]),
            lengths=np.array([s.length for s in segs]),
            EI=EI,
            kf=kf,
            flat_left=(rows * n + 4 * i + j).ravel(),
            flat_right=(rows * n + 4 * (i + 1) + j).ravel(),
        )

    def betas(self, omegas: Array) -> Array:
        """Wavenumbers ``beta_s = (omega^2 m_s / EI_s)^(1/4)`` [1/m], ``(n_w, n_segments)``."""
        return np.asarray(np.sqrt(omegas)[:, None] * self.q[None, :])

    def krylov_mask(self, omegas: Array) -> NDArray[np.bool_]:
        """Segments with ``beta L <= KRYLOV_MAX`` (Krylov basis) at ``omegas``, ``(n_w, n_s)``."""
        return np.asarray(self.betas(omegas) * self.lengths[None, :] <= KRYLOV_MAX)


def _end_rows(
    end: EndCondition, B: Array, EI: float, b: Array, w2: Array, at_left: bool
) -> tuple[Array, Array]:
    """The two rows of one end: shear and moment balance with the end's springs and
    inertias (or the locked displacement / slope), at x = 0 or at x = L.

    ``B`` (n_w, 4, 4) is the basis of the end's segment at that end and ``b`` (n_w, 1) its
    wavenumber; the balance rows are divided by ``EI b^3`` and ``EI b``.
    """
    if end.w_locked:
        shear = B[:, 0]
    else:
        k = end.translational_stiffness - w2 * end.mass
        shear = (B[:, 3] if at_left else -B[:, 3]) + k / (EI * b**3) * B[:, 0]
    if end.theta_locked:
        moment = B[:, 1]
    else:
        k = end.rotational_stiffness - w2 * end.rotary_inertia
        moment = (-B[:, 2] if at_left else B[:, 2]) + k / (EI * b) * B[:, 1]
    return shear, moment


def coefficient_matrices(data: CharData, omegas: Array, kry: NDArray[np.bool_]) -> Array:
    """The matrices ``A(omega)`` at many frequencies at once, shape ``(n_w, n, n)``.

    ``kry[i, s]`` selects the Krylov basis for segment ``s`` at ``omegas[i]`` (else the
    exponential one).  Rows: the two left-end conditions, four continuity conditions per
    interior node (of ``w``, its slope, ``EI`` times its second and third derivative), the
    two right-end conditions.
    """
    ns = data.lengths.size
    n = 4 * ns
    nw = omegas.size
    betas = np.sqrt(omegas)[:, None] * data.q[None, :]  # (nw, ns)
    B0, B1 = end_bases(kry, betas * data.lengths[None, :])
    A = np.zeros((nw, n, n))
    w2 = (omegas * omegas)[:, None]
    EI = data.EI
    A[:, 0, 0:4], A[:, 1, 0:4] = _end_rows(
        data.beam.left, B0[:, 0], float(EI[0]), betas[:, :1], w2, True
    )
    if ns > 1:
        kb = data.kf[None, :, :] * betas[:, :, None] ** np.arange(4)  # (nw, ns, 4)
        ratio = kb[:, 1:] / kb[:, :-1]  # (nw, ns - 1, 4)
        flat = A.reshape(nw, -1)
        flat[:, data.flat_left] = B1[:, :-1].reshape(nw, -1)
        flat[:, data.flat_right] = (-ratio[:, :, :, None] * B0[:, 1:]).reshape(nw, -1)
    c0 = 4 * (ns - 1)
    A[:, n - 2, c0 : c0 + 4], A[:, n - 1, c0 : c0 + 4] = _end_rows(
        data.beam.right, B1[:, -1], float(EI[-1]), betas[:, -1:], w2, False
    )
    return A


def polish(
    data: CharData,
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
        fx = np.linalg.det(coefficient_matrices(data, x, kry[idx]))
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


def null_vectors(A: Array) -> Array:
    """Right null vectors of stacked matrices ``A[i]`` after Ruiz equilibration, ``(n, n_cols)``.

    Segments of very different stiffness give rows and columns of very different size
    (EI ratios enter the moment and shear continuity rows); unscaled, the SVD's smallest
    singular vector is then polluted by rounding in the large entries.  Scaling ``D_r A
    D_c`` keeps the null space (mapped by ``D_c``) and makes it well determined.  Each
    vector has unit 2-norm (sign arbitrary).

    References
    ----------
    D. Ruiz, "A scaling algorithm to equilibrate both rows and columns norms in
    matrices", Rutherford Appleton Laboratory report RAL-TR-2001-034 (2001).
    """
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
