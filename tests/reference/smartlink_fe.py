"""Independent reference for the smart-link tests: a Hermite-cubic beam FE model.

Kept deliberately simple and separate from :mod:`flexpkm.beams` (exact dynamic stiffness):
consistent-mass Euler–Bernoulli elements, clamped at x = 0, point mass and rotary inertia
at x = L, meshed with elements of about equal size.  Converges as h^4 in the
frequencies; used to check the stepped solver, slopes and residues independently.

References
----------
R. D. Cook et al., *Concepts and Applications of Finite Element Analysis*, 4th ed., Wiley
2002, sec. 16.3 (beam element consistent mass matrix).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg


def fe_modes(
    segments: list[tuple[float, float, float]],
    tip_mass: float,
    tip_inertia: float,
    n_modes: int,
    n_elements: int = 200,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (omega, x_nodes, phi) with phi (2 n_nodes, n_modes) = [w, w'] per node.

    ``segments``: (length [m], EI [N m^2], m [kg/m]) from the clamp.  About ``n_elements``
    elements of equal size overall (each segment gets at least one; very short segments
    would otherwise make the stiffness matrix ill conditioned).  Modes are mass-normalised
    (tip inertias included) with a positive tip displacement.
    """
    total = sum(s[0] for s in segments)
    lens, eis, ms = [], [], []
    for length, ei, m in segments:
        count = max(1, round(n_elements * length / total))
        for _ in range(count):
            lens.append(length / count)
            eis.append(ei)
            ms.append(m)
    ne = len(lens)
    ndof = 2 * (ne + 1)
    k = np.zeros((ndof, ndof))
    mm = np.zeros((ndof, ndof))
    for e, (h, ei, m) in enumerate(zip(lens, eis, ms, strict=True)):
        ke = (ei / h**3) * np.array(
            [
                [12, 6 * h, -12, 6 * h],
                [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                [-12, -6 * h, 12, -6 * h],
                [6 * h, 2 * h * h, -6 * h, 4 * h * h],
            ]
        )
        me = (m * h / 420) * np.array(
            [
                [156, 22 * h, 54, -13 * h],
                [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                [54, 13 * h, 156, -22 * h],
                [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
            ]
        )
        idx = slice(2 * e, 2 * e + 4)
        k[idx, idx] += ke
        mm[idx, idx] += me
    mm[-2, -2] += tip_mass
    mm[-1, -1] += tip_inertia
    free = np.arange(2, ndof)
    w2, v = scipy.linalg.eigh(k[np.ix_(free, free)], mm[np.ix_(free, free)])
    phi = np.zeros((ndof, n_modes))
    phi[free] = v[:, :n_modes]
    phi *= np.sign(phi[-2])  # positive tip displacement
    x = np.concatenate([[0.0], np.cumsum(lens)])
    return np.sqrt(w2[:n_modes]), x, phi


def fe_collocated_residues(
    segments: list[tuple[float, float, float]],
    tip_mass: float,
    tip_inertia: float,
    span: tuple[float, float] | np.ndarray,
    coefficient: float,
    n_modes: int,
    n_elements: int = 100,
) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and residues of a truly collocated PZT pair from the FE modes.

    The pair's actuator and sensor cover the same ``span = (x1, x2)``, so the residue of
    mode r is ``coefficient * (theta_r(x2) - theta_r(x1))^2`` with ``theta`` the nodal
    rotations of the mass-normalised FE modes (``coefficient = g C_s C_a``).  ``x1`` and
    ``x2`` must be segment ends (they are FE nodes).  About 100 elements: finer meshes
    lose accuracy to the conditioning of the generalised eigenproblem (h^-4 stiffness
    against the tip mass), e.g. mode 1 of the smart link is off by 5e-6 at 400 elements.
    """
    om, x, phi = fe_modes(segments, tip_mass, tip_inertia, n_modes, n_elements)
    i1 = int(np.argmin(np.abs(x - span[0])))
    i2 = int(np.argmin(np.abs(x - span[1])))
    if max(abs(x[i1] - span[0]), abs(x[i2] - span[1])) > 1e-12:
        raise ValueError("the span ends must be FE nodes (segment ends)")
    d_theta = phi[2 * i2 + 1] - phi[2 * i1 + 1]
    return om, coefficient * d_theta**2
