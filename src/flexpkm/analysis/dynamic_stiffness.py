"""Cartesian FRF matrix and dynamic stiffness at an output point (e.g. the TCP).

Two routes to the same receptance ``H(omega)`` (displacement per force):

* :func:`frf_modal` — modal superposition, thesis eq. (3.2):
  ``H(w) = sum_r  c_r c_rᵀ / (omega_r^2 - w^2 + 2 i zeta_r omega_r w)`` with
  ``c_r = P phi_r`` (``P`` selects the point's dofs), evaluated by the one modal FRF
  evaluator :func:`flexpkm.systems.modal_frf`, plus optionally the residual (static)
  compliance of the truncated modes ``P (K^-1 - sum_r phi_r phi_rᵀ / omega_r^2) Pᵀ``;
* :func:`frf_direct` — direct harmonic solution of ``(K - w^2 M + i w C) X = Pᵀ``,
  thesis eq. (3.3), one sparse LU per frequency, with ``C`` from the discrete dashpots
  plus Rayleigh ``alpha M + beta K``.

The minimum dynamic stiffness in direction ``d`` is ``1 / max_w |H_dd(w)|`` (thesis
section 3.1); :func:`min_dynamic_stiffness_exact` locates that maximum of the modal
receptance exactly (every natural frequency in the band is a candidate, each local
maximum is refined by a bounded Brent search), so it does not depend on a frequency grid.

References
----------
Thesis ch. 3.1, eqs. (3.2)-(3.3) and Figs 3.8-3.16 (prototype TCP FRFs).
D. J. Ewins, Modal Testing: Theory, Practice and Application, 2nd ed., Research Studies
Press 2000, section 2.6 (receptance by modal summation, residual terms).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_positive, check_real, describe, readonly
from flexpkm.analysis.modal import ModalResult
from flexpkm.errors import InputError
from flexpkm.fem.assembly import FEModel
from flexpkm.systems import modal_frf

__all__ = [
    "FRFResult",
    "StiffnessMinimum",
    "frf_direct",
    "frf_modal",
    "locate_peaks",
    "min_dynamic_stiffness_exact",
    "rayleigh_coefficients",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

_LABELS = ("x", "y", "z", "rx", "ry", "rz")


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class FRFResult:
    """Receptance matrix at an output point (frozen; arrays read-only).

    Attributes
    ----------
    omega : ndarray (n_freq,)
        Angular frequencies [rad/s].
    H : ndarray (n_out, n_in, n_freq), complex
        Receptance [m/N; rad/(N m) for rotations]; rows/columns ``x, y, z`` (and
        ``rx, ry, rz`` when 6×6), global axes, collocated force and response.
    labels : tuple of str
        Direction of each row/column.
    modes_hz : ndarray (n_modes,)
        Natural frequencies used (modal route) or found (direct route, if given) [Hz].
    method : str
        ``"modal"`` or ``"direct"``.
    point : str
        Output point name.
    peaks : tuple of tuple of (float, float)
        Per direction, every local maximum of ``|H_dd|`` inside the band
        ``[omega[0], omega[-1]]`` as ``(omega [rad/s], |H_dd| [m/N])``, highest first,
        each located exactly (:func:`locate_peaks`: the grid joined with every natural
        frequency and damped peak frequency, each maximum refined by a bounded Brent
        search), so that no peak or minimum stiffness depends on the frequency grid.
    residual : bool
        True when the static residual compliance of the truncated modes is included (the
        modal route is then exact at low frequency; the direct route is always exact).
    """

    omega: Array
    H: CArray
    labels: tuple[str, ...]
    modes_hz: Array
    method: str
    point: str
    peaks: tuple[tuple[tuple[float, float], ...], ...] = ()
    residual: bool = False

    @property
    def freq_hz(self) -> Array:
        """Frequencies [Hz]."""
        return readonly(self.omega / (2.0 * np.pi))

    def dynamic_stiffness(self) -> Array:
        """Direct dynamic stiffness ``1 / |H_dd(w)|`` per direction, ``(n, n_freq)``
        [N/m; N m/rad for rotations] (thesis section 3.1)."""
        mag = np.abs(np.diagonal(self.H, axis1=0, axis2=1)).T  # (n, n_freq)
        with np.errstate(divide="ignore"):
            out = np.where(mag > 0, 1.0 / np.where(mag > 0, mag, 1.0), np.inf)
        return readonly(out)

    def _peaks(self, i: int) -> tuple[tuple[float, float], ...]:
        if self.peaks:
            return self.peaks[i]
        # a result built by hand without located peaks: the grid is all there is
        m = np.abs(self.H[i, i])
        k = int(np.argmax(m))
        return ((float(self.omega[k]), float(m[k])),)

    def min_dynamic_stiffness(self) -> dict[str, float]:
        """Minimum dynamic stiffness per direction ``1 / max_w |H_dd|`` [N/m or N m/rad],
        with the maximum located exactly inside the band (see :attr:`peaks`).

        References
        ----------
        Thesis section 3.1.
        """
        out = {}
        for i, lab in enumerate(self.labels):
            top = self._peaks(i)[0][1] if self._peaks(i) else 0.0
            out[lab] = float(1.0 / top) if top > 0 else float("inf")
        return out

    def compliance_peaks(self, *, rel_height: float = 0.05) -> dict[str, list[tuple[float, float]]]:
        """Local maxima of ``|H_dd|`` per direction as ``(freq_hz, |H| [m/N])``, highest
        first, located exactly (see :attr:`peaks`); peaks lower than ``rel_height`` times
        the direction's highest one are dropped."""
        out: dict[str, list[tuple[float, float]]] = {}
        for i, lab in enumerate(self.labels):
            pk = self._peaks(i)
            top = pk[0][1] if pk else 0.0
            out[lab] = [(w / (2.0 * np.pi), m) for w, m in pk if m >= rel_height * top]
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON layout of ``flexpkm frf --json`` (``docs/schemas/frf.json``).

        Translational quantities carry their unit in the key (``receptance_m_per_N`` holds
        ``H_ab`` as ``{"re": [...], "im": [...]}`` for ``a, b`` in x, y, z); a 6x6 result
        adds a ``rotational`` block: the rotation-rotation receptance [rad/(N m)], the
        translation-rotation one [m/(N m) = rad/N by reciprocity] and the rotational
        stiffness minima [N m/rad].  Minima and peaks are the located ones (:attr:`peaks`).
        """
        trans = [i for i, lab in enumerate(self.labels) if len(lab) == 1]
        rot = [i for i, lab in enumerate(self.labels) if len(lab) == 2]

        def block(rows: list[int], cols: list[int], sep: str) -> dict[str, Any]:
            return {
                f"{self.labels[i]}{sep}{self.labels[j]}": {
                    "re": self.H[i, j].real.tolist(),
                    "im": self.H[i, j].imag.tolist(),
                }
                for i in rows
                for j in cols
            }

        kmin = self.min_dynamic_stiffness()
        peaks = self.compliance_peaks(rel_height=0.0)

        def peak_list(lab: str, unit: str) -> list[dict[str, float]]:
            return [{"freq_hz": f, f"receptance_abs_{unit}": m} for f, m in peaks[lab]]

        out: dict[str, Any] = {
            "method": self.method,
            "point": self.point,
            "residual_compliance": self.residual,
            "freq_hz": self.freq_hz.tolist(),
            "receptance_m_per_N": block(trans, trans, ""),
            "natural_freq_hz": self.modes_hz.tolist(),
            "min_dynamic_stiffness_N_per_m": {self.labels[i]: kmin[self.labels[i]] for i in trans},
            "compliance_peaks": {
                self.labels[i]: peak_list(self.labels[i], "m_per_N") for i in trans
            },
        }
        if rot:
            out["rotational"] = {
                "receptance_rad_per_N_m": block(rot, rot, ","),
                "receptance_m_per_N_m": block(trans, rot, ","),
                "min_dynamic_stiffness_N_m_per_rad": {
                    self.labels[i]: kmin[self.labels[i]] for i in rot
                },
                "compliance_peaks": {
                    self.labels[i]: peak_list(self.labels[i], "rad_per_N_m") for i in rot
                },
            }
        return out

    def plot(self, ax: Any = None, *, directions: Sequence[str] | None = None) -> Any:
        """Plot ``|H_dd|`` [m/N] against frequency [Hz] on log axes (Figs 3.8-3.14 style);
        see :func:`flexpkm.plotting.fem.plot_frf`."""
        from flexpkm.plotting.fem import plot_frf

        return plot_frf(self, ax, directions=directions)


def rayleigh_coefficients(zeta: float, omega_1: float, omega_2: float) -> tuple[float, float]:
    """Rayleigh coefficients ``(alpha, beta)`` giving the damping ratio ``zeta`` at two
    frequencies.

    ``zeta_r = alpha / (2 omega_r) + beta omega_r / 2`` equals ``zeta`` at ``omega_1`` and
    ``omega_2`` (and is lower between them): ``beta = 2 zeta / (omega_1 + omega_2)``,
    ``alpha = beta omega_1 omega_2``.

    Parameters
    ----------
    zeta : float
        Damping ratio [-], 0 <= zeta < 1.
    omega_1, omega_2 : float
        The two angular frequencies [rad/s], > 0 (e.g. the first mode and the top of the
        band of a direct harmonic solution).

    Returns
    -------
    (alpha, beta) : tuple of float
        [1/s, s] for ``C = alpha M + beta K``.

    References
    ----------
    A. K. Chopra, *Dynamics of Structures*, 4th ed., Prentice Hall 2012, section 11.4.1
    (eq. 11.4.9, equal ratios at two frequencies).
    """
    z = check_real("zeta", zeta, lo=0.0, hi=1.0, hi_open=True)
    w1 = check_positive("omega_1", omega_1)
    w2 = check_positive("omega_2", omega_2)
    beta = 2.0 * z / (w1 + w2)
    return beta * w1 * w2, beta


def _omega(omega: ArrayLike) -> Array:
    w = check_array("omega", omega, ndim=1, lo=0.0)
    if w.size == 0:
        raise InputError("omega must contain at least one frequency [rad/s]")
    return w


def _selection(fe: FEModel, point: str, rotations: bool) -> tuple[sp.csr_matrix, tuple[str, ...]]:
    if not isinstance(rotations, bool | np.bool_):
        raise InputError(f"rotations must be True or False, got {rotations!r}")
    if not isinstance(point, str):
        raise InputError(f"point must be an output-point name (str), got {describe(point)}")
    nd = 6 if rotations else 3
    return fe.point_matrix(point, dofs=nd), _LABELS[:nd]


def locate_peaks(
    magnitude: Callable[[Array], Array],
    grid: ArrayLike,
    *,
    candidates: ArrayLike = (),
    xtol: float = 1e-10,
    min_rel_height: float = 0.0,
) -> tuple[tuple[float, float], ...]:
    """Every local maximum of a magnitude curve inside a band, located exactly.

    The curve is evaluated on ``grid`` joined with the ``candidates`` inside the band
    ``[grid[0], grid[-1]]`` (the natural frequencies and damped peak frequencies: then no
    resonance can fall between two evaluation points); each local maximum is refined by a
    bounded Brent search between its neighbours, and a maximum at an end of the band stays
    there (the band's edge is where it lies).

    Parameters
    ----------
    magnitude : callable
        ``magnitude(omega)`` -> ``|H(omega)|`` for an array of frequencies [rad/s].
    grid : array_like, shape (n,)
        Ascending evaluation frequencies [rad/s], n >= 2.
    candidates : array_like
        Extra evaluation frequencies [rad/s] (those outside the band are ignored).
    xtol : float
        Relative tolerance of each peak frequency.
    min_rel_height : float
        Local maxima lower than this fraction of the highest are not refined or returned.

    Returns
    -------
    tuple of (omega [rad/s], magnitude)
        Highest first.

    References
    ----------
    R. P. Brent, *Algorithms for Minimization without Derivatives*, Prentice-Hall 1973,
    ch. 5 (bounded scalar minimisation).
    """
    from scipy.optimize import minimize_scalar

    g = np.asarray(grid, dtype=float)
    lo, hi = float(g[0]), float(g[-1])
    c = np.asarray(candidates, dtype=float).ravel()
    w = np.unique(np.concatenate([g, c[(c > lo) & (c < hi)]]))
    if w.size == 1:
        return ((float(w[0]), float(magnitude(w)[0])),)
    m = np.asarray(magnitude(w), dtype=float)
    finite = np.isfinite(m)
    if not finite.all():  # a rigid-body mode at omega = 0: infinite compliance there
        k = int(np.argmax(~finite))
        return ((float(w[k]), float("inf")),)
    idx = [int(i) for i in np.flatnonzero((m[1:-1] > m[:-2]) & (m[1:-1] >= m[2:])) + 1]
    top = float(m.max())
    out: list[tuple[float, float]] = []
    if m[0] > m[1]:
        out.append((lo, float(m[0])))
    if m[-1] > m[-2]:
        out.append((hi, float(m[-1])))
    for i in idx:
        if m[i] < min_rel_height * top:
            continue
        a, b = float(w[i - 1]), float(w[i + 1])
        r = minimize_scalar(
            lambda x: -float(magnitude(np.array([x]))[0]),
            bounds=(a, b),
            method="bounded",
            options={"xatol": xtol * float(w[i])},
        )
        if -float(r.fun) > m[i]:
            out.append((float(r.x), -float(r.fun)))
        else:
            out.append((float(w[i]), float(m[i])))
    out.sort(key=lambda p: -p[1])
    return tuple(out)


def _damped_peaks(omega: Array, zeta: Array) -> Array:
    """Natural and damped-peak frequencies ``omega_r sqrt(1 - 2 zeta_r^2)`` [rad/s]."""
    wd = omega * np.sqrt(np.clip(1.0 - 2.0 * zeta**2, 0.0, None))
    return np.concatenate([omega, wd])


def frf_modal(
    modal: ModalResult,
    omega: ArrayLike,
    *,
    point: str = "tcp",
    rotations: bool = False,
    residual: bool = False,
) -> FRFResult:
    """Receptance at ``point`` by modal superposition (thesis eq. 3.2).

    Parameters
    ----------
    modal : ModalResult
        Modes (and modal damping ``modal.zeta``) from
        :func:`~flexpkm.analysis.modal.modal_analysis`.
    omega : array_like (n_freq,)
        Angular frequencies [rad/s] (>= 0).
    point : str
        Output point of the frame (default ``"tcp"``).
    rotations : bool
        ``False``: 3×3 translational; ``True``: 6×6 with rotations.
    residual : bool
        Add the static residual compliance of the truncated modes (needs a supported
        structure).

    Returns
    -------
    FRFResult
        ``H`` of shape ``(n, n, n_freq)``, ``n = 3`` or ``6``.

    References
    ----------
    Thesis eq. (3.2); Ewins (2000) section 2.6.
    """
    if not isinstance(modal, ModalResult):
        raise InputError(f"modal must be a ModalResult, got {type(modal).__name__}")
    w = _omega(omega)
    fe = modal.fe
    P, labels = _selection(fe, point, rotations)
    Cm = np.asarray(P @ modal.shapes)  # (n, n_modes): c_r = P phi_r
    H = modal_frf(modal.omega, modal.zeta, Cm[:, None, :] * Cm[None, :, :], w)
    if modal.rigid_modes:
        if residual:
            raise InputError(
                "residual compliance needs a supported structure; this model has "
                f"{modal.rigid_modes} rigid-body/mechanism mode(s)"
            )
        Rm = np.asarray(P @ modal.rigid_shapes)
        with np.errstate(divide="ignore"):
            rig = np.where(w > 0, -1.0 / np.where(w > 0, w, 1.0) ** 2, -np.inf)
        H = H + np.einsum("ir,jr,f->ijf", Rm, Rm, rig)
    resid = np.zeros((len(labels), len(labels)))
    if residual:
        static = fe.static_compliance(point, dofs=len(labels))
        trunc = np.einsum("ir,jr,r->ij", Cm, Cm, 1.0 / modal.omega**2)
        resid = static - trunc
        H = H + resid[:, :, None]
    R, rig = (
        Cm**2,
        (
            np.sum(np.asarray(P @ modal.rigid_shapes) ** 2, axis=1)
            if modal.rigid_modes
            else np.zeros(len(labels))
        ),
    )
    cand = _damped_peaks(np.asarray(modal.omega), np.asarray(modal.zeta))
    peaks = tuple(
        locate_peaks(_modal_magnitude(modal, R[d], rig[d], resid[d, d]), w, candidates=cand)
        for d in range(len(labels))
    )
    return FRFResult(
        omega=w,
        H=readonly(np.ascontiguousarray(H, dtype=complex)),
        labels=labels,
        modes_hz=modal.freq_hz,
        method="modal",
        point=point,
        peaks=peaks,
        residual=bool(residual),
    )


def _modal_magnitude(
    modal: ModalResult, res: Array, rigid: float, resid: float
) -> Callable[[Array], Array]:
    """``|H_dd(w)|`` of one direct receptance: modal sum (the sum of
    :func:`flexpkm.systems.modal_frf`, written out for the many one-point evaluations of a
    peak search), rigid-body term and residual compliance."""
    keep = res != 0.0
    wn2 = np.asarray(modal.omega)[keep] ** 2
    two_zw = 2.0 * (np.asarray(modal.zeta) * np.asarray(modal.omega))[keep]
    r = res[keep]

    def mag(w: Array) -> Array:
        w = np.asarray(w, dtype=float)
        h = (r / ((wn2 - w[:, None] ** 2) + 1j * two_zw * w[:, None])).sum(axis=1) + resid
        if rigid > 0.0:
            with np.errstate(divide="ignore"):
                h = h - rigid / np.where(w > 0, w, 0.0) ** 2
        return np.asarray(np.abs(h))

    return mag


def frf_direct(
    fe: FEModel,
    omega: ArrayLike,
    *,
    point: str = "tcp",
    rotations: bool = False,
    rayleigh: tuple[float, float] | None = None,
    modes_hz: ArrayLike | None = None,
    progress: Callable[[int], None] | None = None,
) -> FRFResult:
    """Receptance at ``point`` by direct harmonic solution (thesis eq. 3.3).

    Solves ``(K - w^2 M + i w C) X = Pᵀ`` with a sparse LU per frequency, where ``C`` is
    the frame's discrete damping (joint and support dashpots) plus Rayleigh damping
    ``alpha M + beta K``.  Modal damping ratios cannot be represented here; for a like-for-
    like comparison with :func:`frf_modal` use Rayleigh damping in both.

    Parameters
    ----------
    fe : FEModel
    omega : array_like (n_freq,)
        Angular frequencies [rad/s].
    point : str
        Output point name.
    rotations : bool
        6×6 instead of 3×3.
    rayleigh : (alpha, beta), optional
        Rayleigh coefficients [1/s, s].
    modes_hz : array_like, optional
        Natural frequencies to record in the result (e.g. from a modal analysis) [Hz];
        they are also the candidates of the peak location.
    progress : callable, optional
        Called with the number of frequencies solved so far (every 100 and at the end).

    Returns
    -------
    FRFResult

    Raises
    ------
    InputError
        When ``K - w^2 M + i w C`` is singular at a requested frequency (an undamped
        resonance, or ``w = 0`` with rigid-body modes).

    References
    ----------
    Thesis eq. (3.3).
    """
    if not isinstance(fe, FEModel):
        raise InputError(f"fe must be an FEModel, got {type(fe).__name__}")
    w = _omega(omega)
    P, labels = _selection(fe, point, rotations)
    solve = _direct_solver(fe, P, rayleigh)
    H = np.empty((len(labels), len(labels), w.size), dtype=complex)
    for k, wk in enumerate(w):
        H[:, :, k] = solve(float(wk))
        if progress is not None and ((k + 1) % 100 == 0 or k + 1 == w.size):
            progress(k + 1)
    mh = np.zeros(0) if modes_hz is None else check_array("modes_hz", modes_hz, ndim=1)
    cand = 2.0 * np.pi * np.asarray(mh, dtype=float)
    peaks = []
    for d in range(len(labels)):
        mag_grid = np.abs(H[d, d])

        def mag(x: Array, d: int = d, grid: Array = mag_grid) -> Array:
            # the grid's own values where asked for, one direct solve elsewhere
            out = np.empty(x.size)
            for i, xi in enumerate(x):
                j = int(np.searchsorted(w, xi))
                out[i] = grid[j] if j < w.size and w[j] == xi else abs(solve(float(xi))[d, d])
            return out

        # damped resonances lie next to the natural frequencies; 1e-7 in frequency is far
        # below any modelling accuracy and keeps the number of extra solves small
        peaks.append(locate_peaks(mag, w, candidates=cand, xtol=1e-7, min_rel_height=0.01))
    return FRFResult(
        omega=w,
        H=readonly(H),
        labels=labels,
        modes_hz=readonly(np.array(mh, dtype=float)),
        method="direct",
        point=point,
        peaks=tuple(peaks),
        residual=True,
    )


def _direct_solver(
    fe: FEModel, P: sp.csr_matrix, rayleigh: tuple[float, float] | ArrayLike | None
) -> Callable[[float], CArray]:
    """``w -> P (K - w^2 M + i w C)^-1 Pᵀ``: one sparsity pattern built once, one sparse LU
    per call (thesis eq. 3.3)."""
    K, M, C = fe.K.tocoo(), fe.M.tocoo(), fe.E.tocoo()
    if rayleigh is not None:
        ab = check_array("rayleigh", rayleigh, shape=(2,), lo=0.0)
        C = (fe.E + float(ab[0]) * fe.M + float(ab[1]) * fe.K).tocoo()
    n = fe.n_dof
    rows = np.concatenate([K.row, M.row, C.row]).astype(np.int64)
    cols = np.concatenate([K.col, M.col, C.col]).astype(np.int64)
    key = cols.astype(np.int64) * n + rows
    uniq, pos = np.unique(key, return_inverse=True)
    nk, nm = K.nnz, M.nnz
    kd = np.bincount(pos[:nk], weights=K.data, minlength=uniq.size)
    md = np.bincount(pos[nk : nk + nm], weights=M.data, minlength=uniq.size)
    cd = np.bincount(pos[nk + nm :], weights=C.data, minlength=uniq.size)
    indices = (uniq % n).astype(np.int32)
    indptr = np.searchsorted(uniq // n, np.arange(n + 1)).astype(np.int32)
    rhs = P.T.toarray().astype(complex)
    Pd = P.toarray()

    def solve(wk: float) -> CArray:
        data = kd - wk**2 * md + 1j * wk * cd
        A = sp.csc_matrix((data, indices, indptr), shape=(n, n))
        try:
            lu = spla.splu(
                A,
                permc_spec="MMD_AT_PLUS_A",
                diag_pivot_thresh=0.1,
                options={"SymmetricMode": True},
            )
            X = lu.solve(rhs)
        except RuntimeError:
            raise InputError(
                f"dynamic stiffness is singular at omega = {wk:.6g} rad/s (undamped resonance "
                "or rigid-body motion at omega = 0)"
            ) from None
        if not np.all(np.isfinite(X)):
            raise InputError(f"dynamic stiffness is singular at omega = {wk:.6g} rad/s")
        out: CArray = Pd @ X
        return out

    return solve


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class StiffnessMinimum:
    """Minimum dynamic stiffness per direction, located exactly in a frequency band.

    Attributes
    ----------
    labels : tuple of str
        Directions (``x, y, z`` and, with rotations, ``rx, ry, rz``).
    k_min : ndarray (n,)
        Minimum dynamic stiffness ``1 / max_w |H_dd(w)|`` [N/m; N m/rad for rotations].
    omega : ndarray (n,)
        Angular frequency of the compliance peak [rad/s].
    peak : ndarray (n,)
        The peak ``max_w |H_dd(w)|`` [m/N; rad/(N m)].
    band : (float, float)
        The band searched [rad/s].

    References
    ----------
    Thesis section 3.1 (minimum dynamic stiffness), eq. (3.2).
    """

    labels: tuple[str, ...]
    k_min: Array
    omega: Array
    peak: Array
    band: tuple[float, float]

    @property
    def freq_hz(self) -> Array:
        """Frequencies of the peaks [Hz]."""
        return readonly(self.omega / (2.0 * np.pi))

    def as_dict(self) -> dict[str, float]:
        """``{direction: k_min}`` [N/m or N m/rad]."""
        return {lab: float(k) for lab, k in zip(self.labels, self.k_min, strict=True)}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "min_dynamic_stiffness": self.as_dict(),
            "peak_freq_hz": dict(zip(self.labels, self.freq_hz.tolist(), strict=True)),
            "band_hz": [self.band[0] / (2.0 * np.pi), self.band[1] / (2.0 * np.pi)],
        }


def _direct_terms(
    modal: ModalResult, point: str, rotations: bool
) -> tuple[Array, Array, tuple[str, ...]]:
    """Residues of the direct receptances: flexible ``(n, n_modes)``, rigid ``(n,)``."""
    P, labels = _selection(modal.fe, point, rotations)
    Cm = np.asarray(P @ modal.shapes)
    rig = (
        np.sum(np.asarray(P @ modal.rigid_shapes) ** 2, axis=1)
        if modal.rigid_modes
        else np.zeros(len(labels))
    )
    return Cm**2, rig, labels


def min_dynamic_stiffness_exact(
    modal: ModalResult,
    band: tuple[float, float] | ArrayLike,
    *,
    point: str = "tcp",
    rotations: bool = False,
    n_grid: int = 400,
    xtol: float = 1e-10,
) -> StiffnessMinimum:
    """Minimum dynamic stiffness per direction with the compliance peak located exactly.

    ``|H_dd(w)|`` of the modal receptance (thesis eq. 3.2, the same sum as
    :func:`frf_modal` without residual) is evaluated on a coarse grid of the band joined
    with every natural frequency and damped peak ``omega_r sqrt(1 - 2 zeta_r^2)`` inside
    it, so that no resonance falls between grid points; each local maximum is then
    refined by a bounded Brent search between its neighbours (relative tolerance
    ``xtol`` in frequency).  The result does not depend on a frequency grid (issue 15:
    1000 grid points overestimate a lightly damped machine's minimum by 5 %).

    Parameters
    ----------
    modal : ModalResult
        Modes and modal damping (:func:`~flexpkm.analysis.modal.modal_analysis`).
    band : (omega_lo, omega_hi)
        Frequency band [rad/s], ``0 <= omega_lo < omega_hi``.
    point : str
        Output point (default ``"tcp"``).
    rotations : bool
        Also the three rotational directions.
    n_grid : int
        Points of the coarse grid (>= 2); the natural frequencies are added to it.
    xtol : float
        Relative tolerance of the peak frequency (> 0).

    Returns
    -------
    StiffnessMinimum

    Raises
    ------
    InputError
        Bad band, grid or tolerance.

    References
    ----------
    Thesis section 3.1, eq. (3.2); R. P. Brent, *Algorithms for Minimization without
    Derivatives*, Prentice-Hall 1973, ch. 5 (bounded scalar minimisation).
    """
    from flexpkm._validation import check_int

    if not isinstance(modal, ModalResult):
        raise InputError(f"modal must be a ModalResult, got {type(modal).__name__}")
    b = check_array("band", band, shape=(2,), lo=0.0)
    lo, hi = float(b[0]), float(b[1])
    if not hi > lo:
        raise InputError(
            f"band must be (omega_lo, omega_hi) with omega_lo < omega_hi, got {describe(band)}"
        )
    ng = check_int("n_grid", n_grid, lo=2)
    tol = check_positive("xtol", xtol)
    R, rig, labels = _direct_terms(modal, point, rotations)
    cand = _damped_peaks(np.asarray(modal.omega), np.asarray(modal.zeta))
    grid = np.linspace(lo, hi, ng)
    k_min, w_pk, pk = [], [], []
    for d in range(len(labels)):
        best_w, best = locate_peaks(
            _modal_magnitude(modal, R[d], float(rig[d]), 0.0), grid, candidates=cand, xtol=tol
        )[0]
        k_min.append(0.0 if not np.isfinite(best) else (1.0 / best if best > 0 else np.inf))
        w_pk.append(best_w)
        pk.append(best)
    return StiffnessMinimum(
        labels=labels,
        k_min=readonly(np.array(k_min)),
        omega=readonly(np.array(w_pk)),
        peak=readonly(np.array(pk)),
        band=(lo, hi),
    )
