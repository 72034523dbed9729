"""Overflow-free solution bases of the uniform Euler–Bernoulli segment equation.

Everything here is non-dimensional: a uniform segment of length 1 and bending stiffness 1
vibrating at frequency parameter ``lam = beta L`` with ``beta**4 = omega**2 m / EI``.

Two bases of the solution space of ``w'''' = beta**4 w`` are used (``u = beta xi``):

* ``"krylov"`` — the Krylov–Duncan functions ``S1 = (cosh u + cos u)/2``,
  ``S2 = (sinh u + sin u)/2``, ``S3 = (cosh u - cos u)/2``, ``S4 = (sinh u - sin u)/2``,
  evaluated from their power series ``S_i(u) = sum_k u**(4k+i-1)/(4k+i-1)!`` (all terms
  positive: no cancellation).  Well conditioned for small ``lam`` (they tend to
  ``1, u, u**2/2, u**3/6``); used for ``lam <= KRYLOV_MAX``.
* ``"exp"`` — ``cos u, sin u, exp(-u), exp(-(lam - u))``: all bounded by one for any
  ``lam``, so nothing overflows; used for ``lam > KRYLOV_MAX``.

The segment dynamic stiffness built from the same functions is in :mod:`flexpkm.beams._dsm`.

References
----------
F. W. Williams and W. H. Wittrick, "An automatic computational procedure for calculating
natural frequencies of skeletal structures", Int. J. Mech. Sci. 12 (1970) 781–791.
J. R. Banerjee, "Dynamic stiffness formulation for structural elements: a general
approach", Computers & Structures 63 (1997) 101–103 (Bernoulli–Euler matrix).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: Largest ``lam`` for which the Krylov (power-series) basis is used.
KRYLOV_MAX = 4.0
#: Number of series terms: ``4**(4*N)/(4N)!`` is below 1e-30 for N = 16.
_N_TERMS = 16
_INV_FACT = np.array([1.0 / math.factorial(k) for k in range(4 * _N_TERMS + 4)])
_SCALAR_INV_FACT = [float(v) for v in _INV_FACT]


def krylov(u: NDArray[Any]) -> Array:
    """Krylov–Duncan functions ``S1..S4`` at ``u`` (``0 <= u <= ~5``).

    Returns
    -------
    ndarray, shape (4, *u.shape)
        ``S1(u), S2(u), S3(u), S4(u)``.  Derivatives are cyclic: ``S1' = S4``,
        ``S2' = S1``, ``S3' = S2``, ``S4' = S3``.
    """
    u = np.asarray(u, dtype=float)
    u4 = u**4
    umax = float(np.max(u)) if u.size else 0.0
    # terms needed: u^(4N)/(4N)! < 1e-18 (all terms positive, so this bounds the error)
    n_terms = _N_TERMS
    for n in range(2, _N_TERMS):
        if umax ** (4 * n) * _SCALAR_INV_FACT[4 * n] < 1e-18:
            n_terms = n
            break
    # Horner in u**4 from the highest term down, all four functions at once (in place:
    # the same operations as acc = acc * u4 + c_k, without temporaries)
    shape = (4,) + (1,) * u.ndim
    coef = _INV_FACT[: 4 * n_terms].reshape(n_terms, *shape)
    acc = np.empty((4, *u.shape))
    acc[...] = coef[n_terms - 1]
    for k in range(n_terms - 2, -1, -1):
        np.multiply(acc, u4, out=acc)
        acc += coef[k]
    acc[1] *= u
    acc[2] *= u * u
    acc[3] *= u * u * u
    return acc


def one_minus_cos_cosh(lam: NDArray[Any]) -> Array:
    """``1 - cos(lam) cosh(lam)`` for small ``lam`` (``< 1``) without cancellation.

    Uses ``cos x cosh x = sum_k (-4)**k x**(4k) / (4k)!``.
    """
    lam = np.asarray(lam, dtype=float)
    x4 = lam**4
    acc = np.zeros_like(lam)
    for k in range(_N_TERMS - 1, 0, -1):
        acc = acc * x4 - (-4.0) ** k * _INV_FACT[4 * k]
    # acc now holds sum_{k>=1} c_k x^(4(k-1)); multiply by x^4.
    return np.asarray(acc * x4, dtype=float)


def basis(kind: str, u: NDArray[Any], lam: float) -> Array:
    """Basis functions and their first three ``u``-derivatives.

    Parameters
    ----------
    kind : {"krylov", "exp"}
        Basis (see module docstring).
    u : array_like
        ``beta * xi`` with ``0 <= xi <= L`` (so ``0 <= u <= lam``).
    lam : float
        ``beta L`` of the segment.

    Returns
    -------
    ndarray, shape (4, 4, n)
        ``out[d, j]`` is the ``d``-th ``u``-derivative of basis function ``j``.
    """
    u = np.atleast_1d(np.asarray(u, dtype=float))
    if u.size == 1:
        return _basis_scalar(kind, float(u.flat[0]), float(lam))
    if kind == "krylov":
        return np.asarray(krylov(u)[_CYCLIC], dtype=float)
    return exp_basis(u, lam)


def exp_basis(u: NDArray[Any], lam: ArrayLike) -> Array:
    """The ``"exp"`` basis and its first three ``u``-derivatives, shape ``(4, 4, n)``.

    ``lam`` (``beta L``) is a scalar or one value per point of ``u`` (shape ``(n,)``).
    """
    c, s = np.cos(u), np.sin(u)
    e1, e2 = np.exp(-u), np.exp(-(lam - u))
    return np.array(
        [[c, s, e1, e2], [-s, c, -e1, e2], [-c, -s, e1, e2], [s, -c, -e1, e2]], dtype=float
    )


def _basis_scalar(kind: str, u: float, lam: float) -> Array:
    """:func:`basis` at one point with plain floats (no numpy overhead)."""
    if kind == "krylov":
        u4 = u**4
        vals = []
        for i in range(4):
            acc = 0.0
            for k in range(_N_TERMS - 1, -1, -1):
                acc = acc * u4 + _SCALAR_INV_FACT[4 * k + i]
            vals.append(acc * u**i)
        rows = [[vals[(j - d) % 4] for j in range(4)] for d in range(4)]
    else:
        c, s = math.cos(u), math.sin(u)
        e1, e2 = math.exp(-u), math.exp(-(lam - u))
        rows = [[c, s, e1, e2], [-s, c, -e1, e2], [-c, -s, e1, e2], [s, -c, -e1, e2]]
    return np.array(rows, dtype=float)[:, :, None]


def end_bases(kry: NDArray[np.bool_], lam: NDArray[Any]) -> tuple[Array, Array]:
    """Bases at both ends of segments: ``B0 = basis(kind, 0)`` and ``B1`` at ``u = lam``.

    ``kry`` (bool, True selects the Krylov basis) and ``lam`` have the same shape
    ``(...)``; the bases have shape ``(..., 4, 4)`` (derivative, function), e.g.
    ``(n_freq, n_segments, 4, 4)`` for batched frequencies.
    """
    lam = np.asarray(lam, dtype=float)
    B0 = np.empty((*lam.shape, 4, 4))
    B1 = np.empty((*lam.shape, 4, 4))
    if kry.any():
        S = krylov(lam[kry])  # (4, n_k)
        B1[kry] = np.moveaxis(S[_CYCLIC], -1, 0)
        B0[kry] = _KRYLOV_AT_ZERO
    ex = ~kry
    if ex.any():
        le = lam[ex]
        c, s, e = np.cos(le), np.sin(le), np.exp(-le)
        b0 = np.empty((le.size, 4, 4))
        b0[:] = _EXP_AT_ZERO
        b0[:, :, 3] = e[:, None]
        B0[ex] = b0
        b1 = np.empty((le.size, 4, 4))
        b1[:, :, 3] = 1.0
        b1[:, 0, 0], b1[:, 0, 1], b1[:, 0, 2] = c, s, e
        b1[:, 1, 0], b1[:, 1, 1], b1[:, 1, 2] = -s, c, -e
        b1[:, 2, 0], b1[:, 2, 1], b1[:, 2, 2] = -c, -s, e
        b1[:, 3, 0], b1[:, 3, 1], b1[:, 3, 2] = s, -c, -e
        B1[ex] = b1
    return B0, B1


#: ``_CYCLIC[d, j] = (j - d) mod 4``: the d-th derivative of Krylov function j is S_(j-d).
_CYCLIC = np.array([[(j - d) % 4 for j in range(4)] for d in range(4)])
_KRYLOV_AT_ZERO = np.array([[float((j - d) % 4 == 0) for j in range(4)] for d in range(4)])
_EXP_AT_ZERO = np.array(
    [[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, -1.0, 0.0], [-1.0, 0.0, 1.0, 0.0], [0.0, -1.0, -1.0, 0.0]]
)
