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

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_positive, check_real, readonly
from flexpkm.analysis.modal import ModalResult
from flexpkm.errors import InputError
from flexpkm.fem.assembly import FEModel
from flexpkm.systems import modal_frf

__all__ = [
    "FRFResult",
    "StiffnessMinimum",
    "frf_direct",
    "frf_modal",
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
    """

    omega: Array
    H: CArray
    labels: tuple[str, ...]
    modes_hz: Array
    method: str
    point: str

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

    def min_dynamic_stiffness(self) -> dict[str, float]:
        """Minimum dynamic stiffness per direction ``1 / max_w |H_dd|`` [N/m or N m/rad].

        References
        ----------
        Thesis section 3.1.
        """
        mag = np.abs(np.diagonal(self.H, axis1=0, axis2=1))  # (n_freq, n)
        peak = mag.max(axis=0)
        return {
            lab: float(1.0 / p) if p > 0 else float("inf")
            for lab, p in zip(self.labels, peak, strict=True)
        }

    def compliance_peaks(self, *, rel_height: float = 0.05) -> dict[str, list[tuple[float, float]]]:
        """Local maxima of ``|H_dd|`` per direction as ``(freq_hz, |H| [m/N])``, highest first.

        Peaks lower than ``rel_height`` times the direction's highest peak are dropped.
        """
        out: dict[str, list[tuple[float, float]]] = {}
        f = self.freq_hz
        for i, lab in enumerate(self.labels):
            m = np.abs(self.H[i, i])
            if m.size < 3:
                out[lab] = [(float(f[int(np.argmax(m))]), float(m.max()))] if m.size else []
                continue
            inner = np.flatnonzero((m[1:-1] > m[:-2]) & (m[1:-1] >= m[2:])) + 1
            cand: list[int] = [int(k) for k in inner]
            if m[0] > m[1]:
                cand.append(0)
            if m[-1] > m[-2]:
                cand.append(m.size - 1)
            top = m.max()
            peaks = sorted(
                ((float(f[k]), float(m[k])) for k in cand if m[k] >= rel_height * top),
                key=lambda p: -p[1],
            )
            out[lab] = peaks
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON layout of ``flexpkm frf --json`` (issue 3 item 5)."""
        H: dict[str, dict[str, list[float]]] = {}
        for i, a in enumerate(self.labels):
            for j, b in enumerate(self.labels):
                key = a + b if len(a) == 1 and len(b) == 1 else f"{a},{b}"
                H[key] = {"re": self.H[i, j].real.tolist(), "im": self.H[i, j].imag.tolist()}
        kmin = self.min_dynamic_stiffness()
        return {
            "freq_hz": self.freq_hz.tolist(),
            "H": H,
            "modes_hz": self.modes_hz.tolist(),
            "min_dynamic_stiffness_N_per_m": {k: kmin[k] for k in self.labels if len(k) == 1},
            "min_dynamic_stiffness": kmin,
            "method": self.method,
            "point": self.point,
        }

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
        raise InputError(f"point must be an output-point name (str), got {point!r}")
    nd = 6 if rotations else 3
    return fe.point_matrix(point, dofs=nd), _LABELS[:nd]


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
    if residual:
        static = fe.static_compliance(point, dofs=len(labels))
        trunc = np.einsum("ir,jr,r->ij", Cm, Cm, 1.0 / modal.omega**2)
        H = H + (static - trunc)[:, :, None]
    return FRFResult(
        omega=w,
        H=readonly(np.ascontiguousarray(H, dtype=complex)),
        labels=labels,
        modes_hz=modal.freq_hz,
        method="modal",
        point=point,
    )


def frf_direct(
    fe: FEModel,
    omega: ArrayLike,
    *,
    point: str = "tcp",
    rotations: bool = False,
    rayleigh: tuple[float, float] | None = None,
    modes_hz: ArrayLike | None = None,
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
        Natural frequencies to record in the result (e.g. from a modal analysis) [Hz].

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
    K, M, C = fe.K.tocoo(), fe.M.tocoo(), fe.E.tocoo()
    if rayleigh is not None:
        ab = check_array("rayleigh", rayleigh, shape=(2,), lo=0.0)
        C = (fe.E + float(ab[0]) * fe.M + float(ab[1]) * fe.K).tocoo()
    # one sparsity pattern for K - w^2 M + i w C, built once; per frequency only its data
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
    H = np.empty((len(labels), len(labels), w.size), dtype=complex)
    for k, wk in enumerate(w):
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
        H[:, :, k] = Pd @ X
    mh = np.zeros(0) if modes_hz is None else check_array("modes_hz", modes_hz, ndim=1)
    return FRFResult(
        omega=w,
        H=readonly(H),
        labels=labels,
        modes_hz=readonly(np.array(mh, dtype=float)),
        method="direct",
        point=point,
    )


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
    from scipy.optimize import minimize_scalar

    from flexpkm._validation import check_int

    if not isinstance(modal, ModalResult):
        raise InputError(f"modal must be a ModalResult, got {type(modal).__name__}")
    b = check_array("band", band, shape=(2,), lo=0.0)
    lo, hi = float(b[0]), float(b[1])
    if not hi > lo:
        raise InputError(
            f"band must be (omega_lo, omega_hi) with omega_lo < omega_hi, got {band!r}"
        )
    ng = check_int("n_grid", n_grid, lo=2)
    tol = check_positive("xtol", xtol)
    R, rig, labels = _direct_terms(modal, point, rotations)
    wn, z = np.asarray(modal.omega), np.asarray(modal.zeta)
    wd = wn * np.sqrt(np.clip(1.0 - 2.0 * z**2, 0.0, None))
    extra = np.concatenate([wn, wd])
    grid = np.unique(np.concatenate([np.linspace(lo, hi, ng), extra[(extra > lo) & (extra < hi)]]))

    def mag(w: Array, d: int) -> Array:
        h = modal_frf(wn, z, R[d], w)
        if rig[d] > 0.0:
            with np.errstate(divide="ignore"):
                h = h - rig[d] / np.where(w > 0, w, 0.0) ** 2
        return np.abs(h)

    two_zw = 2.0 * z * wn
    wn2 = wn**2

    def neg_mag(x: float, d: int) -> float:  # the same sum for one frequency, no checks
        h = complex(np.sum(R[d] / (wn2 - x * x + 1j * two_zw * x)))
        if rig[d] > 0.0:
            h -= rig[d] / (x * x)
        return -abs(h)

    k_min, w_pk, pk = [], [], []
    for d in range(len(labels)):
        m = mag(grid, d)
        if not np.all(np.isfinite(m)):  # a rigid mode at omega = 0
            k_min.append(0.0)
            w_pk.append(float(grid[int(np.argmax(~np.isfinite(m)))]))
            pk.append(float("inf"))
            continue
        best_w, best = float(grid[int(np.argmax(m))]), float(m.max())
        inner = np.flatnonzero((m[1:-1] >= m[:-2]) & (m[1:-1] >= m[2:])) + 1
        # Every natural frequency and damped peak is a grid point, so a local maximum
        # whose grid value is below half the highest cannot be the highest peak: the
        # refinement moves a peak's height by far less than that (order zeta^2).
        for i in inner[m[inner] >= 0.5 * best]:
            a, c = float(grid[i - 1]), float(grid[i + 1])
            r = minimize_scalar(
                neg_mag,
                args=(d,),
                bounds=(a, c),
                method="bounded",
                options={"xatol": tol * float(grid[i])},
            )
            if -float(r.fun) > best:
                best, best_w = -float(r.fun), float(r.x)
        k_min.append(1.0 / best if best > 0 else float("inf"))
        w_pk.append(best_w)
        pk.append(best)
    return StiffnessMinimum(
        labels=labels,
        k_min=readonly(np.array(k_min)),
        omega=readonly(np.array(w_pk)),
        peak=readonly(np.array(pk)),
        band=(lo, hi),
    )
