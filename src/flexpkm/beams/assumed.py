"""Assumed-mode matrices and shape integrals of a link from any set of shape functions.

For shape functions ``phi_i(x)`` on a :class:`~flexpkm.beams.Beam` this computes, by
Gauss–Legendre quadrature on every segment,

* the modal mass ``M_ij = int m phi_i phi_j dx + sum_ends (M phi_i phi_j + J phi_i' phi_j')``,
* the modal stiffness ``K_ij = int EI phi_i'' phi_j'' dx + sum_ends (k_t phi_i phi_j +
  k_r phi_i' phi_j')`` (finite springs only: a locked DOF is a geometric condition the
  shapes are assumed to satisfy),
* and the shape integrals the coupled rigid–flexible dynamics needs: ``int phi``,
  ``int x phi``, ``int m phi``, ``int m x phi``, ``int phi phi``, ``int phi' phi'``
  (axial foreshortening / geometric stiffness), ``int phi'' phi''``, plus the end values;

and, by :func:`geometric_stiffness`, the geometric stiffness of an axial force
distribution ``N(x)``: ``K_G,ij = int N phi_i' phi_j' dx``.

References
----------
Thesis ch. 2.1.3 (assumed-mode discretisation of the link, eq. 2.17–2.25) and ch. 2.1.4;
L. Meirovitch, *Fundamentals of Vibrations* (2001), sec. 8.5 (assumed-modes method);
R. D. Cook, D. S. Malkus, M. E. Plesha, R. J. Witt, *Concepts and Applications of Finite
Element Analysis*, 4th ed. (2002), sec. 18.2 (stress stiffness).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_int, describe, readonly
from flexpkm.beams.beam import Beam, Segment
from flexpkm.beams.modes import BeamModes
from flexpkm.errors import InputError

Array = NDArray[np.float64]
ShapeCallable = Callable[[NDArray[np.float64], int], Any]


@dataclass(frozen=True, eq=False)
class AssumedModeMatrices:
    """Modal matrices and shape integrals of ``n`` shape functions on a beam.

    Attributes
    ----------
    mass : ndarray, shape (n, n)
        Modal mass incl. end masses and rotary inertias [kg (shape unit)^2].
    stiffness : ndarray, shape (n, n)
        Modal stiffness incl. finite end springs [N/m (shape unit)^2].
    int_phi, int_x_phi : ndarray, shape (n,)
        ``int phi dx`` [m], ``int x phi dx`` [m^2] (geometric, shape unit 1).
    int_m_phi, int_m_x_phi : ndarray, shape (n,)
        ``int m phi dx`` [kg], ``int m x phi dx`` [kg m] (beam only, no end masses).
    int_phi_phi, int_dphi_dphi, int_ddphi_ddphi : ndarray, shape (n, n)
        ``int phi_i phi_j``, ``int phi_i' phi_j'``, ``int phi_i'' phi_j''`` dx.
    left_values, right_values : ndarray, shape (4, n)
        ``phi, phi', phi'', phi'''`` at x = 0 and x = L.
    length : float
        Beam length L [m].
    """

    mass: Array
    stiffness: Array
    int_phi: Array
    int_x_phi: Array
    int_m_phi: Array
    int_m_x_phi: Array
    int_phi_phi: Array
    int_dphi_dphi: Array
    int_ddphi_ddphi: Array
    left_values: Array
    right_values: Array
    length: float

    @property
    def n_shapes(self) -> int:
        """Number of shape functions."""
        return int(self.mass.shape[0])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready content (nested lists)."""
        out: dict[str, Any] = {"length": self.length}
        for name in (
            "mass",
            "stiffness",
            "int_phi",
            "int_x_phi",
            "int_m_phi",
            "int_m_x_phi",
            "int_phi_phi",
            "int_dphi_dphi",
            "int_ddphi_ddphi",
            "left_values",
            "right_values",
        ):
            out[name] = getattr(self, name).tolist()
        return out


def _derivs_from_callables(
    shapes: Sequence[ShapeCallable], x: Array, needed: Sequence[int]
) -> dict[int, Array]:
    out: dict[int, Array] = {}
    for d in needed:
        cols = []
        for i, f in enumerate(shapes):
            v = np.asarray(f(x, d), dtype=float)
            if v.shape != x.shape:
                raise InputError(
                    f"shapes[{i}](x, {d}) must return an array of shape {x.shape}, got {v.shape}"
                )
            if not np.all(np.isfinite(v)):
                raise InputError(f"shapes[{i}](x, {d}) returned non-finite values")
            cols.append(v)
        out[d] = np.column_stack(cols)
    return out


@dataclass(frozen=True, eq=False)
class _Quadrature:
    """Validated shapes on a beam and the Gauss rule of the integrals (internal)."""

    beam: Beam
    n_gauss: int
    modes: BeamModes | None
    funcs: list[ShapeCallable]
    include_rigid: bool

    def values(self, x: Array) -> dict[int, Array]:
        """Shape values and first two derivatives at ``x``, each ``(n_x, n)``."""
        if self.modes is not None:
            D = self.modes.derivatives(x)
            vals = {d: np.array(D[d]) for d in range(3)}
            if self.include_rigid and self.modes.rigid_modes:
                for d in range(3):
                    vals[d] = np.hstack((self.modes.rigid_shapes(x, d), vals[d]))
            return vals
        return _derivs_from_callables(self.funcs, x, (0, 1, 2))

    def segments(self) -> Iterator[tuple[Segment, Array, Array, dict[int, Array]]]:
        """Per segment: the segment, its Gauss points [m], weights [m] and shape values."""
        xg, wg = np.polynomial.legendre.leggauss(self.n_gauss)
        xn = self.beam.x_nodes
        for s, seg in enumerate(self.beam.segments):
            half = 0.5 * seg.length
            x = np.clip(xn[s] + (xg + 1.0) * half, xn[s], xn[s + 1])
            yield seg, x, wg * half, self.values(x)


def _quadrature(
    shapes: BeamModes | Sequence[ShapeCallable],
    beam: Beam | None,
    n_gauss: int | None,
    include_rigid: bool,
) -> _Quadrature:
    if not isinstance(include_rigid, bool):
        raise InputError(f"include_rigid must be True or False, got {include_rigid!r}")
    modes: BeamModes | None = None
    if isinstance(shapes, BeamModes):
        modes = shapes
        if beam is None:
            beam = modes.beam
        elif beam is not modes.beam and beam != modes.beam:
            raise InputError("beam must be the beam the modes were solved for (or None)")
        funcs: list[ShapeCallable] = []
    else:
        if beam is None:
            raise InputError("beam is required when shapes are callables")
        if isinstance(shapes, (str, bytes)) or not isinstance(shapes, Sequence) or not shapes:
            raise InputError("shapes must be BeamModes or a non-empty sequence of callables")
        for i, f in enumerate(shapes):
            if not callable(f):
                raise InputError(f"shapes[{i}] must be callable, got {type(f).__name__}")
        funcs = list(shapes)
    if not isinstance(beam, Beam):
        raise InputError(f"beam must be a Beam, got {type(beam).__name__}")
    if n_gauss is None:
        lam = 0.0
        if modes is not None and modes.n_modes:
            lam = max(
                float(np.sqrt(modes.omega[-1]) * (s.mass_per_length / s.EI) ** 0.25 * s.length)
                for s in beam.segments
            )
        n_gauss = max(24, 8 + math.ceil(lam))
    ng = check_int("n_gauss", n_gauss, lo=1, hi=2000)
    return _Quadrature(beam, ng, modes, funcs, include_rigid)


def _sym(a: Array) -> Array:
    return readonly(np.array(0.5 * (a + a.T)))


def assumed_mode_matrices(
    shapes: BeamModes | Sequence[ShapeCallable],
    beam: Beam | None = None,
    *,
    n_gauss: int | None = None,
    include_rigid: bool = False,
) -> AssumedModeMatrices:
    """Modal mass/stiffness and shape integrals by Gauss–Legendre quadrature per segment.

    Parameters
    ----------
    shapes : BeamModes or sequence of callables
        Either solved modes (their flexible modes; rigid ones first if ``include_rigid``)
        or callables ``phi(x, d) -> ndarray`` returning the ``d``-th derivative
        (``d = 0, 1, 2``) at the points ``x`` [m].
    beam : Beam, optional
        The beam (required for callables; defaults to ``shapes.beam``).
    n_gauss : int, optional
        Gauss points per segment (default ``max(24, 8 + ceil(max beta L))``; a
        polynomial integrand of degree ``2 n_gauss - 1`` is integrated exactly).
    include_rigid : bool
        Put the rigid-body modes of a :class:`BeamModes` first.

    Returns
    -------
    AssumedModeMatrices

    References
    ----------
    Thesis ch. 2.1.3–2.1.4; Meirovitch (2001) sec. 8.5.
    """
    quad = _quadrature(shapes, beam, n_gauss, include_rigid)
    beam, modes, funcs = quad.beam, quad.modes, quad.funcs
    acc: dict[str, Array] = {}

    def add(name: str, value: Array) -> None:
        acc[name] = acc[name] + value if name in acc else value

    for seg, x, w, v in quad.segments():
        p0, p1, p2 = v[0], v[1], v[2]
        add("int_phi", w @ p0)
        add("int_x_phi", (w * x) @ p0)
        add("int_m_phi", seg.mass_per_length * (w @ p0))
        add("int_m_x_phi", seg.mass_per_length * ((w * x) @ p0))
        add("int_phi_phi", p0.T @ (w[:, None] * p0))
        add("int_dphi_dphi", p1.T @ (w[:, None] * p1))
        add("int_ddphi_ddphi", p2.T @ (w[:, None] * p2))
        add("mass", seg.mass_per_length * (p0.T @ (w[:, None] * p0)))
        add("stiffness", seg.EI * (p2.T @ (w[:, None] * p2)))
    ends = np.array([0.0, beam.length])
    if modes is not None:
        D = np.array(modes.derivatives(ends))  # (4, 2, n)
        if quad.include_rigid and modes.rigid_modes:
            R = np.array([modes.rigid_shapes(ends, d) for d in range(4)])
            D = np.concatenate((R, D), axis=2)
    else:
        E = _derivs_from_callables(funcs, ends, (0, 1, 2))
        third = []
        for f in funcs:
            try:
                third.append(np.asarray(f(ends, 3), dtype=float))
            except (ValueError, TypeError, IndexError, KeyError, NotImplementedError):
                third.append(np.full(2, np.nan))
        D = np.array([E[0], E[1], E[2], np.column_stack(third)])
    M, K = acc["mass"], acc["stiffness"]
    for j, end in enumerate((beam.left, beam.right)):
        p, dp = D[0, j], D[1, j]
        M = M + end.mass * np.outer(p, p) + end.rotary_inertia * np.outer(dp, dp)
        if not end.w_locked:
            K = K + end.translational_stiffness * np.outer(p, p)
        if not end.theta_locked:
            K = K + end.rotational_stiffness * np.outer(dp, dp)

    return AssumedModeMatrices(
        mass=_sym(M),
        stiffness=_sym(K),
        int_phi=readonly(np.array(acc["int_phi"])),
        int_x_phi=readonly(np.array(acc["int_x_phi"])),
        int_m_phi=readonly(np.array(acc["int_m_phi"])),
        int_m_x_phi=readonly(np.array(acc["int_m_x_phi"])),
        int_phi_phi=_sym(acc["int_phi_phi"]),
        int_dphi_dphi=_sym(acc["int_dphi_dphi"]),
        int_ddphi_ddphi=_sym(acc["int_ddphi_ddphi"]),
        left_values=readonly(np.array(D[:, 0, :])),
        right_values=readonly(np.array(D[:, 1, :])),
        length=beam.length,
    )


def geometric_stiffness(
    shapes: BeamModes | Sequence[ShapeCallable],
    axial_force: float | Callable[[Array], Any],
    beam: Beam | None = None,
    *,
    n_gauss: int | None = None,
    include_rigid: bool = False,
) -> Array:
    """Geometric (stress) stiffness ``K_G,ij = int N(x) phi_i'(x) phi_j'(x) dx`` of shapes.

    The work of an axial force ``N`` (tension positive) on the foreshortening of the beam,
    ``1/2 int N w'^2 dx``: under tension it stiffens the transverse modes (a spinning beam's
    centrifugal force), under compression it softens them (buckling at
    ``det(K - P K_G) = 0``).

    Parameters
    ----------
    shapes : BeamModes or sequence of callables
        As for :func:`assumed_mode_matrices`.
    axial_force : float or callable
        ``N`` [N]: a uniform value, or ``N(x) -> ndarray`` at the points ``x`` [m].
    beam : Beam, optional
        The beam (required for callables; defaults to ``shapes.beam``).
    n_gauss : int, optional
        Gauss points per segment (default as :func:`assumed_mode_matrices`; add the degree
        of a polynomial ``N`` for an exact integral of polynomial shapes).
    include_rigid : bool
        Put the rigid-body modes of a :class:`BeamModes` first.

    Returns
    -------
    ndarray, shape (n, n)
        Symmetric [N/m (shape unit)^2].

    Raises
    ------
    InputError
        Bad shapes or beam, or an axial force that is not finite or not of the shape of
        ``x``.

    References
    ----------
    Cook, Malkus, Plesha & Witt (2002) sec. 18.2 (stress stiffness of a beam);
    T. R. Kane, R. R. Ryan, A. K. Banerjee, J. Guidance Control Dyn. 10(2) (1987) 139–151
    (the centrifugal stiffening of a rotating beam).
    """
    quad = _quadrature(shapes, beam, n_gauss, include_rigid)
    if callable(axial_force):
        force: Callable[[Array], Any] = axial_force
    else:
        value = float(axial_force)
        if not math.isfinite(value):
            raise InputError(f"axial_force must be finite, got {describe(axial_force)}")

        def force(x: Array) -> Array:
            return np.full(x.shape, value)

    out: Array | None = None
    for _, x, w, v in quad.segments():
        N = np.asarray(force(x), dtype=float)
        if N.shape != x.shape or not np.all(np.isfinite(N)):
            raise InputError(
                f"axial_force(x) must return finite values of shape {x.shape}, got "
                f"{'non-finite values' if N.shape == x.shape else f'shape {N.shape}'}"
            )
        part = v[1].T @ ((w * N)[:, None] * v[1])
        out = part if out is None else out + part
    assert out is not None  # a beam has at least one segment
    return _sym(out)


__all__ = ["AssumedModeMatrices", "assumed_mode_matrices", "geometric_stiffness"]
