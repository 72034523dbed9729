"""The one dynamic stiffness formulation of uniform Euler–Bernoulli segments.

A chain of uniform pieces (DOFs ``w_i, L theta_i`` at the piece boundaries) is assembled
here, for two number backends that share every formula:

* double precision — numpy float arrays, the terms scaled by ``1 / cosh(lam)`` (bounded
  for any ``lam``) and taken from the Krylov power series below ``KRYLOV_MAX`` (no
  cancellation at small ``lam``);
* extended precision — numpy object arrays of ``mpmath`` numbers at the caller's working
  precision, the terms taken from ``cos, sin, tanh, sech`` directly.

The non-dimensional segment matrix (DOFs ``w1, theta1, w2, theta2``; unit length and
bending stiffness) is::

    [[ f1,  f2,  f3,  f4],
     [ f2,  f5, -f4,  f6],
     [ f3, -f4,  f1, -f2],
     [ f4,  f6, -f2,  f5]] / d

It tends to the static stiffness ``[[12, 6, -12, 6], ...]`` as ``lam -> 0``; ``d`` has the
sign of ``1 - cos(lam) cosh(lam)`` and vanishes at the clamped–clamped frequencies.

References
----------
J. R. Banerjee, "Dynamic stiffness formulation for structural elements: a general
approach", Computers & Structures 63 (1997) 101–103 (Bernoulli–Euler matrix).
F. W. Williams and W. H. Wittrick, "An automatic computational procedure for calculating
natural frequencies of skeletal structures", Int. J. Mech. Sci. 12 (1970) 781–791 (J0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm.beams._special import KRYLOV_MAX, krylov, one_minus_cos_cosh

Array = NDArray[np.float64]
#: ``(f1, f2, f3, f4, f5, f6, d)`` of every piece, each of shape ``(..., n_pieces)``.
Terms = tuple[NDArray[Any], ...]


def scaled_numerators(C: Any, S: Any, t: Any, e: Any) -> Terms:
    """Numerators ``n1..n6`` and denominator ``d`` of the segment matrix divided by
    ``cosh lam``, before the powers of ``lam``.

    From ``C = cos lam``, ``S = sin lam``, ``t = tanh lam`` and ``e = sech lam``, all
    bounded for any ``lam`` (the common factor ``1 / cosh lam`` cancels in ``n_i / d``)::

        n1 = C t + S,  n2 = S t,  n3 = S e + t,  n4 = 1 - C e,  n5 = S - C t,
        n6 = t - S e,  d = e - C
    """
    return (C * t + S, S * t, S * e + t, 1 - C * e, S - C * t, t - S * e, e - C)


def _with_powers(lam: Any, n: Terms) -> Terms:
    """``(f1..f6, d)``: the numerators times their powers of ``lam``."""
    n1, n2, n3, n4, n5, n6, d = n
    l2, l3 = lam * lam, lam * lam * lam
    return (l3 * n1, l2 * n2, -l3 * n3, l2 * n4, lam * n5, lam * n6, d)


def segment_dsm_terms(lam: NDArray[Any]) -> Terms:
    """``(f1..f6, d)`` of the segment matrix in double precision, all divided by ``cosh lam``.

    Below ``KRYLOV_MAX`` the numerators come from the Krylov–Duncan functions (``n3 = 2 S2``
    instead of ``sin + sinh`` and so on: no cancellation) and ``d`` below 1 from the series
    of ``1 - cos cosh``; above it from :func:`scaled_numerators`.  Bounded for any ``lam``.

    References
    ----------
    Banerjee (1997), Bernoulli–Euler beam dynamic stiffness matrix.
    """
    lam = np.asarray(lam, dtype=float)
    small = lam < KRYLOV_MAX
    any_small, any_large = bool(np.any(small)), not bool(np.all(small))
    one = np.ones_like(lam)
    ch: Any = one
    ns: Terms = (one,) * 7
    nl: Terms = (one,) * 7
    if any_small:
        # small lam: Krylov functions (unscaled), then divide by cosh
        ls = np.where(small, lam, 1.0)
        S1, S2, S3, S4 = krylov(ls)
        ch = S1 + S3
        ns = (
            2.0 * (S1 * S2 - S3 * S4),  # C Sh + S Ch
            S2 * S2 - S4 * S4,  # S Sh
            2.0 * S2,  # S + Sh
            2.0 * S3,  # Ch - C
            2.0 * (S2 * S3 - S1 * S4),  # S Ch - C Sh
            2.0 * S4,  # Sh - S
            np.where(ls < 1.0, one_minus_cos_cosh(np.minimum(ls, 1.0)), 1.0 - (S1 - S3) * ch),
        )
    if any_large:
        ll = np.where(small, KRYLOV_MAX + 1.0, lam)
        sech = np.exp(-ll) * 2.0 / (1.0 + np.exp(-2.0 * ll))  # without overflow
        nl = scaled_numerators(np.cos(ll), np.sin(ll), np.tanh(ll), sech)
    return _with_powers(lam, tuple(np.where(small, a / ch, b) for a, b in zip(ns, nl, strict=True)))


def segment_dsm_terms_mp(lam: NDArray[Any]) -> Terms:
    """``(f1..f6, d)`` of the segment matrix for an object array of ``mpmath`` numbers.

    Evaluated at the current ``mpmath`` working precision with :func:`scaled_numerators`
    (no Krylov series: the working precision covers the cancellation at small ``lam``).
    """
    import mpmath

    C, S, t, e = (
        np.frompyfunc(f, 1, 1)(lam) for f in (mpmath.cos, mpmath.sin, mpmath.tanh, mpmath.sech)
    )
    return _with_powers(lam, scaled_numerators(C, S, t, e))


def assemble(
    terms: Terms,
    a: Any,
    rho: Any,
    diagonal: Sequence[Any | None],
    free: NDArray[np.intp],
) -> NDArray[Any]:
    """Dynamic stiffness of a chain of pieces on its free DOFs, for any number backend.

    Parameters
    ----------
    terms : tuple of 7 arrays, shape (..., n_pieces)
        :func:`segment_dsm_terms` or :func:`segment_dsm_terms_mp` of every piece.
    a, rho : array_like, shape (n_pieces,) or scalar
        Bending stiffness and inverse length of every piece relative to the reference
        values used for the DOFs ``(w, L theta)`` (``EI_s / EI_r``, ``L_r / L_s``).
    diagonal : sequence of 4 arrays of shape (...) or None
        Added to the DOFs ``w, L theta`` at x = 0 and at x = L (end springs and inertias,
        non-dimensional); ``None`` adds nothing.
    free : ndarray of int
        The DOFs kept (the others are locked).

    Returns
    -------
    ndarray, shape (..., n_free, n_free)
        Same number type as ``terms``.
    """
    f1, f2, f3, f4, f5, f6, d = terms
    c3, c2, c1 = a * rho**3 / d, a * rho**2 / d, a * rho / d
    k11, k12, k13, k14, k22, k24 = c3 * f1, c2 * f2, c3 * f3, c2 * f4, c1 * f5, c1 * f6
    m12, m14 = -k12, -k14
    *lead, n_pieces = d.shape
    # the segment matrix of the module docstring: (..., n_pieces, 4, 4)
    blocks = np.stack(
        (k11, k12, k13, k14, k12, k22, m14, k24, k13, m14, k11, m12, k14, k24, m12, k22), axis=-1
    ).reshape(*lead, n_pieces, 4, 4)
    n = 2 * (n_pieces + 1)
    K = np.zeros((*lead, n, n), dtype=d.dtype)
    for i in range(n_pieces):
        K[..., 2 * i : 2 * i + 4, 2 * i : 2 * i + 4] += blocks[..., i, :, :]
    for dof, value in zip((0, 1, n - 2, n - 1), diagonal, strict=True):
        if value is not None:
            K[..., dof, dof] += value
    return K[..., free[:, None], free[None, :]]


def _clamped(i: NDArray[Any], sgn: NDArray[Any]) -> NDArray[np.int64]:
    """``J0 = i - (1 - (-1)**i sgn) / 2`` from ``i = floor(lam / pi)`` and ``sgn = sign(d)``."""
    parity = 1 - 2 * (i % 2)
    return np.asarray(i - (1 - parity * sgn) // 2, dtype=np.int64)


def clamped_count(lam: NDArray[Any], d: NDArray[Any] | None = None) -> NDArray[np.int64]:
    """Wittrick–Williams ``J0``: clamped–clamped natural frequencies of a segment below ``lam``.

    ``J0 = i - (1 - (-1)**i sgn(1 - cos lam cosh lam)) / 2`` with ``i = floor(lam / pi)``;
    ``d`` (the denominator of :func:`segment_dsm_terms`, same sign) is computed if not given.

    References
    ----------
    Williams & Wittrick (1970), eq. for the Bernoulli–Euler member.
    """
    lam = np.asarray(lam, dtype=float)
    if d is None:
        d = segment_dsm_terms(lam)[6]
    i = np.floor(lam / math.pi).astype(np.int64)
    return _clamped(i, np.sign(d).astype(np.int64))


def clamped_count_mp(lam: NDArray[Any], d: NDArray[Any]) -> NDArray[np.int64]:
    """:func:`clamped_count` for object arrays of ``mpmath`` numbers (``d`` required)."""
    import mpmath

    i = np.array([int(mpmath.floor(v / mpmath.pi)) for v in lam.flat], dtype=np.int64)
    sgn = np.array([(v > 0) - (v < 0) for v in d.flat], dtype=np.int64)
    return _clamped(i, sgn).reshape(lam.shape)


def negative_count(K: NDArray[Any]) -> NDArray[np.int64]:
    """Number of negative eigenvalues of (stacked) symmetric matrices ``K[..., n, n]``.

    The matrices are first equilibrated by the congruence ``D K D`` with
    ``D_i = 1 / sqrt(max_j |K_ij|)``, which keeps the inertia (Sylvester's law) but makes
    graded matrices (a huge end mass or spring next to O(1) entries) well scaled, so the
    sign of a small eigenvalue is not lost to rounding.
    """
    K = np.asarray(K, dtype=float)
    rowmax = np.max(np.abs(K), axis=-1)
    d = 1.0 / np.sqrt(np.where(rowmax > 0, rowmax, 1.0))
    Ks = K * d[..., :, None] * d[..., None, :]
    return np.asarray(np.sum(np.linalg.eigvalsh(Ks) < 0.0, axis=-1), dtype=np.int64)


def negative_count_mp(K: NDArray[Any], bandwidth: int = 3) -> int:
    """Negative eigenvalues of one symmetric banded object matrix of ``mpmath`` numbers.

    ``LDL^T`` without pivoting: the number of negative pivots is the number of negative
    eigenvalues (Sylvester); only the ``bandwidth`` rows below a pivot are updated.  An
    exact zero pivot is replaced by ``10**-(dps - 5)``.
    """
    import mpmath

    A = K.tolist()
    m = len(A)
    neg = 0
    for k in range(m):
        p = A[k][k]
        if p < 0:
            neg += 1
        if p == 0:
            p = mpmath.mpf(10) ** (-(mpmath.mp.dps - 5))
        for i in range(k + 1, min(m, k + bandwidth + 1)):
            f = A[i][k] / p
            if f == 0:
                continue
            for j in range(k + 1, min(m, k + bandwidth + 1)):
                A[i][j] -= f * A[k][j]
    return neg
