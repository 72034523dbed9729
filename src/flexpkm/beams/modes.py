"""The result of the beam solver: natural frequencies and mass-normalised mode shapes.

References
----------
Thesis eq. (2.37)–(2.42); R. D. Blevins, *Formulas for Natural Frequency and Mode Shape*
(1979), Table 8-1.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, readonly
from flexpkm.beams._special import _CYCLIC, krylov
from flexpkm.beams.beam import Beam
from flexpkm.beams.counting import count_below
from flexpkm.errors import InputError

Array = NDArray[np.float64]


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
    _krylov: NDArray[np.bool_] = field(repr=False)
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
            kry = self._krylov[:, s]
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
        """Plot the flexible mode shapes along the beam at ``n_points`` points.

        Draws into ``ax`` (a new matplotlib figure if omitted) and returns the axes; see
        :func:`flexpkm.plotting.beams.plot_beam_modes`.
        """
        from flexpkm.plotting.beams import plot_beam_modes

        return plot_beam_modes(self, ax, n_points=n_points)


def _rigid_basis(beam: Beam) -> Array:
    """Coefficients ``(a, b)`` of rigid shapes ``a + b x``, shape (2, n_rigid), mass-normalised."""
    L = beam.length
    # constraints on (a, c) with c = b L (rigid shape a + c x / L): scale-free rows, so
    # the rank tolerance is the same for a beam of any length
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


@functools.lru_cache(maxsize=64)
def _gauss(n: int) -> tuple[Array, Array]:
    x, w = np.polynomial.legendre.leggauss(n)
    return readonly(x), readonly(w)


def _normalised(modes: BeamModes) -> BeamModes:
    """``modes`` mass-normalised and signed as the :class:`BeamModes` notes say.

    The modal mass is integrated by Gauss–Legendre quadrature on every segment (``24 +
    beta L_s`` points: exact to rounding for the oscillating shapes) plus the end masses
    and rotary inertias.
    """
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
    return replace(modes, _coef=readonly(np.array(modes._coef * scale[:, None, None])))


__all__ = ["BeamModes"]
