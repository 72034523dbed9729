"""Wittrick–Williams counting: the number of natural frequencies of a beam below a frequency.

``J(omega) = sum_s J0_s(omega) + s{K(omega)}``: the clamped–clamped frequencies of the
pieces below ``omega`` plus the number of negative eigenvalues of the assembled dynamic
stiffness matrix (DSM, :mod:`flexpkm.beams._dsm`).  The count is taken in double precision
or, where rounding would hide the sign of a small eigenvalue, in extended precision
(``mpmath``) on the same formulation; both go through one assembly.

References
----------
W. H. Wittrick and F. W. Williams, "A general algorithm for computing natural frequencies
of elastic structures", Q. J. Mech. Appl. Math. 24 (1971) 263–284.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_int, check_real, readonly
from flexpkm.beams._dsm import (
    Terms,
    assemble,
    clamped_count,
    clamped_count_mp,
    negative_count,
    negative_count_mp,
    segment_dsm_terms,
    segment_dsm_terms_mp,
)
from flexpkm.beams.beam import Beam
from flexpkm.errors import InputError

Array = NDArray[np.float64]

#: Stiffness contrast above which counts are taken in extended precision (see count_below).
_MP_CONTRAST = 1e8
#: ``beta L`` (whole beam) below which counts are taken in extended precision: there the
#: inertia terms ~ (beta L)^4 < 1e-8 of the static stiffness (near-rigid modes on tiny springs).
_MP_LOW_LAMBDA = 1e-2
#: Smallest ``|d|`` of a piece past its first clamped–clamped frequency (a pole of the DSM)
#: for which the undivided DSM is trusted.
_POLE_DISTANCE = 1e-4


@dataclass(frozen=True, eq=False)
class _CountData:
    """Per-beam constants of the DSM: the beam cut into ``subdivide`` equal pieces per segment.

    DOFs are ``(w_i, L theta_i)`` at the piece boundaries, the matrix is divided by
    ``EI_max / L**3`` (reference length ``Lr = L``, stiffness ``EIr = EI_max``).
    """

    beam: Beam
    EI: Array  # per piece [N m^2]
    mass_per_length: Array  # per piece [kg/m]
    lengths: Array  # per piece [m]
    q: Array  # (m / EI)^(1/4) per piece [s^(1/2) / m]
    q_max: float
    Lr: float
    EIr: float
    a: Array  # EI / EIr per piece
    rho: Array  # Lr / length per piece
    contrast: float  # largest (EI_s / EI_max) (L / L_s)^3 over the segments
    free: NDArray[np.intp]

    def lam(self, omegas: Array) -> Array:
        """``beta L`` of every piece at ``omegas`` [rad/s], shape ``(n_w, n_pieces)``."""
        return (np.sqrt(omegas)[:, None] * self.q[None, :]) * self.lengths[None, :]


@functools.lru_cache(maxsize=32)
def _count_data(beam: Beam, subdivide: int = 1) -> _CountData:
    """The constants of ``beam`` with every segment cut into ``subdivide`` pieces
    (cached: a solve counts the same beam hundreds of times)."""
    segs = beam.segments
    pieces = [s for s in segs for _ in range(subdivide)]
    Lr, EIr = beam.length, max(s.EI for s in segs)
    q = np.array([(s.mass_per_length / s.EI) ** 0.25 for s in pieces])
    EI, lengths = np.array([s.EI for s in pieces]), np.array([s.length / subdivide for s in pieces])
    n = 2 * (len(pieces) + 1)
    locked = {
        dof
        for node, end in ((0, beam.left), (n - 2, beam.right))
        for dof, is_locked in ((node, end.w_locked), (node + 1, end.theta_locked))
        if is_locked
    }
    return _CountData(
        beam=beam,
        EI=readonly(EI),
        mass_per_length=readonly(np.array([s.mass_per_length for s in pieces])),
        lengths=readonly(lengths),
        q=readonly(q),
        q_max=float(np.max(q)),
        Lr=Lr,
        EIr=EIr,
        a=readonly(EI / EIr),
        rho=readonly(Lr / lengths),
        contrast=max((s.EI / EIr) * (Lr / s.length) ** 3 for s in segs),
        free=readonly(np.array([i for i in range(n) if i not in locked], dtype=np.intp)),
    )


@dataclass(frozen=True)
class _Backend:
    """A number type for the DSM: conversion of floats, the piece constants ``beta L``,
    ``a = EI / EIr`` and ``rho = Lr / L_s`` in that type, and the segment terms."""

    num: Callable[[float], Any]
    array: Callable[[Any], NDArray[Any]]
    beta_l: Callable[[_CountData, NDArray[Any]], NDArray[Any]]
    a_rho: Callable[[_CountData], tuple[NDArray[Any], NDArray[Any]]]
    terms: Callable[[NDArray[Any]], Terms]


def _mp_array(values: Any) -> NDArray[Any]:
    import mpmath

    return np.array([mpmath.mpf(float(v)) for v in np.ravel(values)], dtype=object)


def _mp_num(value: float) -> Any:
    import mpmath

    return mpmath.mpf(value)


def _mp_beta_l(data: _CountData, w: NDArray[Any]) -> NDArray[Any]:
    import mpmath

    q = (_mp_array(data.mass_per_length) / _mp_array(data.EI)) ** mpmath.mpf(0.25)
    sqrt_w = np.frompyfunc(mpmath.sqrt, 1, 1)(w)
    return np.asarray((sqrt_w[:, None] * q[None, :]) * _mp_array(data.lengths)[None, :])


def _mp_a_rho(data: _CountData) -> tuple[NDArray[Any], NDArray[Any]]:
    return _mp_array(data.EI) / _mp_num(data.EIr), _mp_num(data.Lr) / _mp_array(data.lengths)


#: Double precision (numpy float arrays).
_DOUBLE = _Backend(
    num=float,
    array=lambda v: np.asarray(v, dtype=float),
    beta_l=lambda data, w: data.lam(w),
    a_rho=lambda data: (data.a, data.rho),
    terms=segment_dsm_terms,
)
#: Extended precision at the current ``mpmath`` working precision (object arrays).
_EXTENDED = _Backend(
    num=_mp_num,
    array=_mp_array,
    beta_l=_mp_beta_l,
    a_rho=_mp_a_rho,
    terms=segment_dsm_terms_mp,
)


def _dsm(data: _CountData, omegas: Array, bk: _Backend) -> tuple[NDArray[Any], Any, Any]:
    """The DSMs at ``omegas`` [rad/s] on the free DOFs, ``(n_w, n_free, n_free)``, with the
    ``beta L`` and denominators ``d`` of every piece, ``(n_w, n_pieces)``, in backend ``bk``.
    """
    w = bk.array(omegas)
    lam = bk.beta_l(data, w)
    terms = bk.terms(lam)
    Lr, EIr = bk.num(data.Lr), bk.num(data.EIr)
    a, rho = bk.a_rho(data)
    w2 = w * w
    diagonal: list[Any | None] = []
    for end in (data.beam.left, data.beam.right):
        kt, M = bk.num(end.translational_stiffness), bk.num(end.mass)
        kr, J = bk.num(end.rotational_stiffness), bk.num(end.rotary_inertia)
        diagonal.append(None if end.w_locked else (kt - w2 * M) * Lr**3 / EIr)
        diagonal.append(None if end.theta_locked else (kr - w2 * J) * Lr / EIr)
    return assemble(terms, a, rho, diagonal, data.free), lam, terms[6]


def _pole_distance(lam: Array, d: Array) -> Array:
    """Smallest ``|d|`` per row over the pieces past their first clamped–clamped frequency.

    Only pieces past it (4.73) have poles; below it ``d -> lam^4 / 6`` is small without any.
    """
    return np.asarray(np.min(np.where(lam > 4.0, np.abs(d), math.inf), axis=-1))


def _count_extended(beam: Beam, omega: float) -> int:
    """Wittrick–Williams count in extended precision (mpmath) with an ``LDL^T`` sign count.

    For beams with very short segments the DSM entries ~ EI / L_s^3 dwarf the physical
    small eigenvalues, which double precision then loses; the working precision here is
    raised by the number of digits lost (the stiffness contrast, and ``(beta L)^-4`` at
    very low frequencies).
    """
    import mpmath

    data = _count_data(beam)
    lam_f = data.lam(np.array([float(omega)]))[0]
    lost = math.log10(max(data.contrast, 1.0)) + 4.0 * max(0.0, -math.log10(lam_f.min()))
    with mpmath.workdps(30 + int(lost)):
        K, lam, d = _dsm(data, np.array([float(omega)]), _EXTENDED)
        return int(np.sum(clamped_count_mp(lam, d))) + negative_count_mp(K[0])


def _needs_extended(data: _CountData, omegas: Array) -> NDArray[np.bool_]:
    """Where the double-precision count cannot be trusted at ``omegas``: a high-contrast
    beam, or a frequency so low (whole-beam ``beta L < 1e-2``) that the inertia terms
    (~ lam^4) drown in the rounding of the static stiffness."""
    if data.contrast > _MP_CONTRAST:
        return np.ones(omegas.shape, dtype=bool)
    return np.asarray(np.sqrt(omegas) * data.q_max * data.Lr < _MP_LOW_LAMBDA)


def dynamic_stiffness(beam: Beam, omega: float, *, subdivide: int = 1) -> tuple[Array, int]:
    """Assembled, non-dimensionalised DSM on the unlocked DOFs and ``sum J0``.

    DOFs are ``(w_i, L theta_i)`` at the segment boundaries (each segment optionally cut
    into ``subdivide`` equal pieces); the matrix is divided by ``EI_max / L**3``.  This is
    a congruence transformation of the physical DSM, so its inertia (number of negative
    eigenvalues) is unchanged.

    Parameters
    ----------
    beam : Beam
    omega : float
        Frequency [rad/s], >= 0.
    subdivide : int
        Pieces per segment, 1 … 1000.

    Returns
    -------
    K : ndarray, shape (n_free, n_free)
    j0 : int
        Number of clamped–clamped piece frequencies below ``omega``.

    References
    ----------
    Wittrick & Williams (1971); Banerjee (1997) for the segment matrix.
    """
    if not isinstance(beam, Beam):
        raise InputError(f"beam must be a Beam, got {type(beam).__name__}")
    omega = check_real("omega", omega, lo=0.0)
    subdivide = check_int("subdivide", subdivide, lo=1, hi=1000)
    K, lam, d = _dsm(_count_data(beam, subdivide), np.array([omega]), _DOUBLE)
    return np.asarray(K[0], dtype=float), int(np.sum(clamped_count(lam, d)))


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
    data = _count_data(beam)
    w = np.array([omega])
    if _needs_extended(data, w)[0]:
        return _count_extended(beam, omega)
    for sub in (1, 2, 3):
        K, lam, d = _dsm(data if sub == 1 else _count_data(beam, sub), w, _DOUBLE)
        if _pole_distance(lam, d)[0] > _POLE_DISTANCE:
            break
    j0 = int(np.sum(clamped_count(lam, d)))
    return (j0 + int(negative_count(K[0]))) if K.shape[-1] else j0


def _count_many(data: _CountData, omegas: Array) -> NDArray[np.int64]:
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
    K, lam, d = _dsm(data, omegas, _DOUBLE)
    out[:] = np.sum(clamped_count(lam, d), axis=1)
    if data.free.size:
        out += negative_count(K)
    redo = _needs_extended(data, omegas) | ~(_pole_distance(lam, d) > _POLE_DISTANCE)
    for i in (int(v) for v in np.flatnonzero(redo)):
        out[i] = count_below(beam, float(omegas[i]))
    return out


__all__ = ["count_below", "dynamic_stiffness"]
