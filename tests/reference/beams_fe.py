"""Independent reference for the beam solver: a plain Hermite-cubic Euler–Bernoulli FE model.

Consistent mass matrices, many elements per segment, end springs (``math.inf`` = the DOF is
removed), point masses and rotary inertias.  Frequencies converge like h^4 (the FE
eigenvalues lie above the exact ones), so with ~100 elements per segment the first few
frequencies agree with the exact solution to ~1e-9 relative.  Written only from the
textbook element matrices (Przemieniecki, *Theory of Matrix Structural Analysis*, 1968,
eq. 5.90 and 11.23); it shares no code with :mod:`flexpkm.beams`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import scipy.linalg

EndSpec = tuple[float, float, float, float]  # (k_t, k_r, M, J)


def element_matrices(L: float, EI: float, m: float) -> tuple[np.ndarray, np.ndarray]:
    k = (
        EI
        / L**3
        * np.array(
            [
                [12, 6 * L, -12, 6 * L],
                [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                [-12, -6 * L, 12, -6 * L],
                [6 * L, 2 * L**2, -6 * L, 4 * L**2],
            ]
        )
    )
    mm = (
        m
        * L
        / 420
        * np.array(
            [
                [156, 22 * L, 54, -13 * L],
                [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                [54, 13 * L, 156, -22 * L],
                [-13 * L, -3 * L**2, -22 * L, 4 * L**2],
            ]
        )
    )
    return k, mm


def fe_frequencies(
    segments: Sequence[tuple[float, float, float]],
    left: EndSpec,
    right: EndSpec,
    n_modes: int,
    n_rigid: int = 0,
    elements_per_segment: int = 100,
) -> np.ndarray:
    """Natural frequencies [rad/s] ``n_rigid .. n_rigid + n_modes - 1`` (rigid ones dropped)."""
    elems = []
    for L, EI, m in segments:
        n = elements_per_segment
        elems += [(L / n, EI, m)] * n
    ndof = 2 * (len(elems) + 1)
    K = np.zeros((ndof, ndof))
    M = np.zeros((ndof, ndof))
    for e, (le, EI, m) in enumerate(elems):
        k, mm = element_matrices(le, EI, m)
        K[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += k
        M[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += mm
    removed = []
    for node, (kt, kr, Mp, J) in ((0, left), (ndof - 2, right)):
        for dof, (kk, inertia) in ((node, (kt, Mp)), (node + 1, (kr, J))):
            if math.isinf(kk):
                removed.append(dof)
            else:
                K[dof, dof] += kk
                M[dof, dof] += inertia
    keep = [i for i in range(ndof) if i not in removed]
    K, M = K[np.ix_(keep, keep)], M[np.ix_(keep, keep)]
    # The smallest eigenvalues of (K, M) lose relative accuracy (cond(K) ~ n^4); the
    # largest of (M, K + sigma M) do not: mu = 1 / (omega^2 + sigma).
    Ltot = sum(s[0] for s in segments)
    sigma = 0.1 * (math.pi / Ltot) ** 4 * min(s[1] for s in segments) / max(s[2] for s in segments)
    n = K.shape[0]
    mu = scipy.linalg.eigh(
        M, K + sigma * M, eigvals_only=True, subset_by_index=[n - n_rigid - n_modes, n - 1]
    )[::-1]
    w2 = 1.0 / mu - sigma
    return np.sqrt(np.maximum(w2[n_rigid:], 0.0))


def transfer_matrix_characteristic(
    segments: Sequence[tuple[float, float, float]],
    left: EndSpec,
    right: EndSpec,
    omega: float,
    dps: int = 50,
) -> object:
    """Characteristic function of the exact transfer-matrix method in extended precision.

    The state ``(w, w', EI w'', EI w''')`` is carried from x = 0 to x = L through the
    classical field transfer matrix of each uniform segment (Krylov–Duncan functions
    ``(cosh u ± cos u)/2``, ``(sinh u ± sin u)/2``; Pestel & Leckie, *Matrix Methods in
    Elastomechanics*, 1963, ch. 5) in ``mpmath`` at ``dps`` digits, starting from the two
    states that satisfy the left-end conditions; the 2 x 2 determinant of the right-end
    conditions vanishes exactly at the natural frequencies.  It is an entire function of
    ``omega`` (no poles), shares no code with :mod:`flexpkm.beams`, and its sign changes
    at every simple root.  End conditions as in :func:`fe_frequencies` (with the same
    sign convention: ``EI w''' + (k_t - omega^2 M) w = 0`` at x = 0).
    """
    import mpmath as mp

    with mp.workdps(dps):
        w = mp.mpf(omega)

        def conv(v: float) -> object:
            return mp.inf if math.isinf(v) else mp.mpf(v)

        kt, kr, M, J = (conv(v) for v in left)
        if kt == mp.inf and kr == mp.inf:
            states = [[0, 0, 1, 0], [0, 0, 0, 1]]
        elif kt == mp.inf:
            states = [[0, 1, kr - w * w * J, 0], [0, 0, 0, 1]]
        elif kr == mp.inf:
            states = [[1, 0, 0, -(kt - w * w * M)], [0, 0, 1, 0]]
        else:
            states = [[1, 0, 0, -(kt - w * w * M)], [0, 1, kr - w * w * J, 0]]
        Y = [[mp.mpf(x) for x in s] for s in states]
        for L, EI, m in segments:
            L, EI, m = mp.mpf(L), mp.mpf(EI), mp.mpf(m)
            b = (w * w * m / EI) ** mp.mpf(0.25)
            u = b * L
            s1 = (mp.cosh(u) + mp.cos(u)) / 2
            s2 = (mp.sinh(u) + mp.sin(u)) / 2
            s3 = (mp.cosh(u) - mp.cos(u)) / 2
            s4 = (mp.sinh(u) - mp.sin(u)) / 2
            T = [
                [s1, s2 / b, s3 / (EI * b**2), s4 / (EI * b**3)],
                [b * s4, s1, s2 / (EI * b), s3 / (EI * b**2)],
                [EI * b**2 * s3, EI * b * s4, s1, s2 / b],
                [EI * b**3 * s2, EI * b**2 * s3, b * s4, s1],
            ]
            Y = [[sum(T[i][j] * y[j] for j in range(4)) for i in range(4)] for y in Y]
        kt, kr, M, J = (conv(v) for v in right)

        def rows(y: list) -> list:  # type: ignore[type-arg]
            return [
                y[0] if kt == mp.inf else -y[3] + (kt - w * w * M) * y[0],
                y[1] if kr == mp.inf else y[2] + (kr - w * w * J) * y[1],
            ]

        a, c = rows(Y[0]), rows(Y[1])
        return a[0] * c[1] - a[1] * c[0]
