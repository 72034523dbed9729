"""QFT templates and bounds on the Nichols chart, vectorised over plants and phases.

For a plant template ``P_i(i w)`` (``n_plants``) with nominal ``P_0`` and a nominal loop
``L_0 = g e^{i phi}`` placed at Nichols phase ``phi`` with gain ``g``, each plant's loop is
``L_i = L_0 P_i / P_0 = g a_i e^{i (phi + theta_i)}``.  A specification is then a
quadratic inequality in ``x = g a_i`` with ``c = cos(phi + theta_i)``:

* robust stability ``|L/(1+L)| <= mu`` (thesis eq. 5.8):
  ``(1 - mu^2) x^2 - 2 mu^2 c x - mu^2 <= 0``;
* input-disturbance attenuation ``|P/(1+L)| <= delta_d`` (thesis eq. 5.11):
  ``x^2 + 2 c x + 1 - rho_i^2 >= 0`` with ``rho_i = |P_i| / delta_d``.

Each plant forbids an interval of ``g``; the bound at ``(w, phi)`` is the hull
``[g_lo, g_hi]`` of the union of the forbidden intervals (NaN when nothing is forbidden),
so the nominal loop meets the specification for every plant iff at each frequency its
Nichols point lies outside ``[g_lo, g_hi]`` (exactly, when the union is one interval,
which :func:`bounds_are_connected` checks; conservative otherwise).

References
----------
Thesis section 5.3, eq. (5.8)-(5.11), Figs 5.8-5.10.
C. H. Houpis, S. J. Rasmussen, M. Garcia-Sanz, *Quantitative Feedback Theory*, 2nd ed.,
CRC Press 2006, ch. 3 (templates, bounds, U-contour).
Y. Chait, O. Yaniv, "Multi-input/single-output computer-aided control design using the
quantitative feedback theory", Int. J. Robust Nonlinear Control 3 (1993) 47-54
(quadratic-inequality bound computation).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_real, readonly
from flexpkm.errors import InputError

__all__ = [
    "QFTBounds",
    "Template",
    "disturbance_bounds",
    "margins_from_mu",
    "nichols",
    "robust_stability_bounds",
    "template",
    "worst_case_magnitude",
]


def nichols(H: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Nichols coordinates ``(phase_deg, mag_db)`` of complex values (phase unwrapped along
    the last axis and shifted into ``(-360, 0]`` at the first point)."""
    h = np.asarray(H, dtype=complex)
    ph = np.degrees(np.unwrap(np.angle(h), axis=-1))
    first = ph[..., :1]
    shift = -360.0 * np.ceil(first / 360.0)
    ph = ph + shift
    return readonly(ph), readonly(20 * np.log10(np.abs(h)))


@dataclass(frozen=True)
class Template:
    """Plant template: every plant's response at each design frequency.

    Attributes
    ----------
    omega : ndarray, shape (n_freq,)
        Design frequencies [rad/s].
    P : ndarray, shape (n_plants, n_freq)
        Plant responses.
    nominal : int
        Index of the nominal plant.

    References
    ----------
    Thesis section 5.3, Fig. 5.8.
    """

    omega: NDArray[np.float64]
    P: NDArray[np.complex128]
    nominal: int

    def nichols(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(phase_deg, mag_db)`` of every plant, each ``(n_plants, n_freq)``."""
        return nichols(self.P)

    def plot(self, ax: Any = None, *, freq_index: ArrayLike | None = None) -> Any:
        """Templates on the Nichols chart (thesis Fig. 5.8)."""
        from flexpkm.control._plot import plot_template

        return plot_template(self, ax=ax, freq_index=freq_index)


def template(P: ArrayLike, omega: ArrayLike, nominal: int = 0) -> Template:
    """Build a :class:`Template` from plant responses ``P (n_plants, n_freq)``."""
    w = check_array("omega", omega, ndim=1)
    p = np.array(P, dtype=complex)
    if p.ndim != 2 or p.shape[1] != w.shape[0]:
        raise InputError(f"P must have shape (n_plants, {w.shape[0]}), got {p.shape}")
    if not np.all(np.isfinite(p)) or np.any(p == 0):
        raise InputError("P must be finite and non-zero at every design frequency")
    nom = check_int("nominal", nominal, lo=0, hi=p.shape[0] - 1)
    return Template(omega=w, P=readonly(p), nominal=nom)


@dataclass(frozen=True)
class QFTBounds:
    """Bounds on the nominal loop per frequency and Nichols phase.

    Attributes
    ----------
    kind : str
        ``"robust_stability"`` or ``"disturbance"``.
    omega : ndarray, shape (n_freq,)
        [rad/s]
    phase_deg : ndarray, shape (n_phase,)
        Nichols phases of the nominal loop [deg].
    lo_db, hi_db : ndarray, shape (n_freq, n_phase)
        Forbidden band of the nominal loop magnitude [dB] (``lo_db = -inf`` when every
        gain below ``hi_db`` is forbidden; NaN where nothing is forbidden).
    spec : ndarray, shape (n_freq,)
        ``mu`` or ``delta_d`` per frequency.

    References
    ----------
    Thesis eq. (5.8), (5.11).
    """

    kind: str
    omega: NDArray[np.float64]
    phase_deg: NDArray[np.float64]
    lo_db: NDArray[np.float64]
    hi_db: NDArray[np.float64]
    spec: NDArray[np.float64]

    def violated(self, L0: ArrayLike) -> NDArray[np.bool_]:
        """Whether a nominal loop ``L0 (n_freq,)`` enters the bound at each frequency.

        The loop phase is mapped into ``[phase_deg[0], phase_deg[0] + 360)`` and the bound
        interpolated linearly between phase grid points.
        """
        L = np.asarray(L0, dtype=complex)
        ph = np.degrees(np.angle(L))
        base = self.phase_deg[0]
        ph = base + np.mod(ph - base, 360.0)
        mag = 20 * np.log10(np.abs(L))
        out = np.zeros(L.shape[0], dtype=bool)
        for j in range(L.shape[0]):
            lo = np.interp(ph[j], self.phase_deg, self.lo_db[j])
            hi = np.interp(ph[j], self.phase_deg, self.hi_db[j])
            out[j] = bool(not np.isnan(hi) and not np.isnan(lo) and lo < mag[j] < hi)
        return readonly(out)

    def plot(self, ax: Any = None, *, freq_index: ArrayLike | None = None) -> Any:
        """Bounds on the Nichols chart."""
        from flexpkm.control._plot import plot_bounds

        return plot_bounds(self, ax=ax, freq_index=freq_index)


def margins_from_mu(mu: float) -> tuple[float, float]:
    """Gain margin [dB] and phase margin [deg] guaranteed by ``|L/(1+L)| <= mu``.

    ``GM = 20 log10(1 + 1/mu)``, ``PM = 180 - (180/pi) arccos(1/(2 mu^2) - 1)``.

    References
    ----------
    Thesis eq. (5.9); Houpis et al. (2006), section 3.
    """
    m = check_real("mu", mu, lo=0.5)
    gm = 20 * np.log10(1 + 1 / m)
    pm = 180.0 - np.degrees(np.arccos(1 / (2 * m**2) - 1))
    return float(gm), float(pm)


def _phases(phase_deg: ArrayLike | None) -> NDArray[np.float64]:
    if phase_deg is None:
        return readonly(np.linspace(-360.0, 0.0, 361))
    return check_array("phase_deg", phase_deg, ndim=1)


def _spec(name: str, value: ArrayLike, n: int) -> NDArray[np.float64]:
    v = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    return check_array(name, v, ndim=1, lo=0.0, lo_open=True)


def _chunks(n_freq: int, n_plants: int, n_phase: int) -> int:
    """Frequencies per chunk so a chunk holds ~0.5 M elements (cache friendly)."""
    return max(1, int(5e5 // max(1, n_plants * n_phase)))


def robust_stability_bounds(
    tpl: Template, mu: ArrayLike, phase_deg: ArrayLike | None = None
) -> QFTBounds:
    """Robust-stability bounds ``|L_i/(1+L_i)| <= mu`` for every plant of the template.

    Parameters
    ----------
    tpl : Template
    mu : float or array_like, shape (n_freq,)
        Bound on the closed-loop magnitude (> 0; ``mu > 1`` gives the usual U-contour).
    phase_deg : array_like, shape (n_phase,), optional
        Nominal-loop phases [deg]; default ``-360 .. 0`` in 1 deg steps (361 phases).

    References
    ----------
    Thesis eq. (5.8)-(5.9).
    """
    ph = _phases(phase_deg)
    m = _spec("mu", mu, tpl.omega.shape[0])
    r = tpl.P / tpl.P[tpl.nominal][None, :]
    a, th = np.abs(r), np.angle(r)
    cos_ph, sin_ph = np.cos(np.radians(ph)), np.sin(np.radians(ph))
    n_f = tpl.omega.shape[0]
    lo = np.full((n_f, ph.shape[0]), np.nan)
    hi = np.full((n_f, ph.shape[0]), np.nan)
    step = _chunks(n_f, a.shape[0], ph.shape[0])
    for j0 in range(0, n_f, step):
        sl = slice(j0, min(n_f, j0 + step))
        if np.all(m[sl] > 1):
            g_lo, g_hi = _rs_kernel(th[:, sl].T, a[:, sl].T, m[sl], cos_ph, sin_ph)
        else:
            ct, st = np.cos(th[:, sl]).T, np.sin(th[:, sl]).T
            c = ct[:, :, None] * cos_ph[None, None, :] - st[:, :, None] * sin_ph[None, None, :]
            g_lo, g_hi = _general_rs(c, (m[sl] ** 2)[:, None, None], 1.0 / a[:, sl].T)
        has = np.isfinite(g_lo) & (g_hi > g_lo) & (g_hi > 0)
        with np.errstate(divide="ignore"):
            lo[sl] = np.where(has, 20 * np.log10(np.where(has, np.maximum(g_lo, 0.0), 1.0)), np.nan)
            hi[sl] = np.where(has, 20 * np.log10(np.where(has, g_hi, 1.0)), np.nan)
    return QFTBounds(
        "robust_stability",
        tpl.omega,
        readonly(np.array(ph)),
        readonly(lo),
        readonly(hi),
        readonly(m),
    )


_WORK = np.float32
"""Working precision of the (n_freq, n_plants, n_phase) kernels: float32 halves the memory
traffic; bounds are then exact to ~1e-5 dB, far below any QFT specification."""


def _neg_cos(
    th: NDArray[Any], cos_ph: NDArray[Any], sin_ph: NDArray[Any], out: NDArray[Any]
) -> NDArray[Any]:
    """``out[f, i, k] = -cos(phi_k + theta_fi)`` without temporaries of full size."""
    ct = np.cos(th).astype(out.dtype)[:, :, None]
    st = np.sin(th).astype(out.dtype)[:, :, None]
    np.multiply(st, sin_ph.astype(out.dtype)[None, None, :], out=out)
    tmp = ct * cos_ph.astype(out.dtype)[None, None, :]
    out -= tmp
    return out


def _rs_kernel(
    th: NDArray[Any], a: NDArray[Any], mu: NDArray[Any], cos_ph: NDArray[Any], sin_ph: NDArray[Any]
) -> tuple[NDArray[Any], NDArray[Any]]:
    """Hull of the forbidden gains for ``mu > 1`` (th, a: (nf, n_plants)).

    With ``q = -cos(phi + theta)`` the forbidden ``x`` lie between the roots of
    ``(mu^2 - 1) x^2 - 2 mu^2 q x + mu^2 = 0``, real iff ``q > q0 = sqrt(1 - 1/mu^2)``;
    the larger root is ``x_hi = mu (mu q + sqrt(mu^2 q^2 - mu^2 + 1)) / (mu^2 - 1)`` and
    the smaller ``x_lo = mu^2 / ((mu^2 - 1) x_hi)``.
    """
    nf, n_pl = th.shape
    q = _neg_cos(th, cos_ph, sin_ph, np.empty((nf, n_pl, cos_ph.shape[0]), dtype=_WORK))
    mu2 = (mu**2)[:, None, None].astype(_WORK)
    q0 = np.sqrt(1.0 - 1.0 / mu2)
    valid = q > q0
    np.maximum(q, q0, out=q)
    sq = q * q
    sq *= mu2
    sq -= mu2 - 1.0
    np.maximum(sq, 0.0, out=sq)  # rounding at the tangent point q = q0
    np.sqrt(sq, out=sq)
    sq *= np.sqrt(mu2)
    q *= mu2
    q += sq
    q /= mu2 - 1.0
    q *= valid  # x_hi, 0 where no forbidden interval
    np.multiply(q, (1.0 / a).astype(_WORK)[:, :, None], out=sq)
    g_hi = sq.max(axis=1).astype(float)
    np.multiply(q, a.astype(_WORK)[:, :, None], out=sq)
    top = sq.max(axis=1).astype(float)
    mu2 = mu2.astype(float)
    with np.errstate(divide="ignore"):
        g_lo = np.where(
            top > 0, (mu2[:, :, 0] / (mu2[:, :, 0] - 1.0)) / np.where(top > 0, top, 1.0), np.inf
        )
    g_hi = np.where(top > 0, g_hi, -np.inf)
    return g_lo, g_hi


def _dist_kernel(
    th: NDArray[Any],
    a: NDArray[Any],
    rho2: NDArray[Any],
    cos_ph: NDArray[Any],
    sin_ph: NDArray[Any],
) -> tuple[NDArray[Any], NDArray[Any]]:
    """Hull of forbidden gains of ``|1 + x e^{i psi}| >= rho`` (th, a, rho2: (nf, n_plants)).

    With ``q = -cos psi`` the forbidden ``x`` lie in ``(q - s, q + s)``,
    ``s = sqrt(q^2 - 1 + rho^2)``, clipped to ``x > 0``.
    """
    nf, n_pl = th.shape
    q = _neg_cos(th, cos_ph, sin_ph, np.empty((nf, n_pl, cos_ph.shape[0]), dtype=_WORK))
    s = q * q
    s += (rho2 - 1.0).astype(_WORK)[:, :, None]
    valid = s > 0
    np.maximum(s, 0.0, out=s)
    np.sqrt(s, out=s)
    x2 = q + s
    valid &= x2 > 0
    q -= s  # x1
    np.maximum(q, 0.0, out=q)
    inv_a = (1.0 / a).astype(_WORK)[:, :, None]
    x2 *= valid
    x2 *= inv_a
    g_hi = x2.max(axis=1).astype(float)
    q *= inv_a
    np.copyto(q, np.inf, where=~valid)
    g_lo = q.min(axis=1).astype(float)
    g_hi = np.where(np.isfinite(g_lo), g_hi, -np.inf)
    return g_lo, g_hi


def _general_rs(
    c: NDArray[Any], mu2: NDArray[Any], inv_a: NDArray[Any]
) -> tuple[NDArray[Any], NDArray[Any]]:
    """Forbidden hull for ``mu <= 1``: every gain above ``g_lo`` is forbidden.

    ``mu < 1``: ``(1 - mu^2) x^2 - 2 mu^2 c x - mu^2 <= 0`` holds between a negative and
    a positive root ``x+``, so ``x > x+`` is forbidden.  ``mu = 1``: ``1 + 2 c x >= 0``,
    forbidden ``x > -1/(2c)`` when ``c < 0``.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        A = 1.0 - mu2
        x_lt = (mu2 * c + np.sqrt(mu2 * mu2 * c * c + mu2 * A)) / np.where(A > 0, A, 1.0)
        x_eq = np.where(c < 0, -0.5 / np.where(c < 0, c, -1.0), np.inf)
        x = np.where(A > 0, x_lt, x_eq)
    g_lo = (x * inv_a[:, :, None]).min(axis=1)
    g_hi = np.where(np.isfinite(g_lo), np.inf, -np.inf)
    return g_lo, g_hi


def disturbance_bounds(
    tpl: Template, delta_d: ArrayLike, phase_deg: ArrayLike | None = None
) -> QFTBounds:
    """Input-disturbance bounds ``|P_i/(1+L_i)| <= delta_d`` for every plant.

    Parameters
    ----------
    tpl : Template
    delta_d : float or array_like, shape (n_freq,)
        Allowed magnitude of the disturbance-to-output response (> 0).
    phase_deg : array_like, shape (n_phase,), optional
        Nominal-loop phases [deg] (default 361 phases over ``-360 .. 0``).

    References
    ----------
    Thesis eq. (5.11).
    """
    ph = _phases(phase_deg)
    dd = _spec("delta_d", delta_d, tpl.omega.shape[0])
    r = tpl.P / tpl.P[tpl.nominal][None, :]
    a, th = np.abs(r), np.angle(r)
    rho2_all = (np.abs(tpl.P) / dd[None, :]) ** 2
    cos_ph, sin_ph = np.cos(np.radians(ph)), np.sin(np.radians(ph))
    n_f = tpl.omega.shape[0]
    lo = np.full((n_f, ph.shape[0]), np.nan)
    hi = np.full((n_f, ph.shape[0]), np.nan)
    step = _chunks(n_f, a.shape[0], ph.shape[0])
    for j0 in range(0, n_f, step):
        sl = slice(j0, min(n_f, j0 + step))
        g_lo, g_hi = _dist_kernel(th[:, sl].T, a[:, sl].T, rho2_all[:, sl].T, cos_ph, sin_ph)
        has = np.isfinite(g_hi) & (g_hi > 0)
        with np.errstate(divide="ignore"):
            lo[sl] = np.where(has, 20 * np.log10(np.where(has, g_lo, 1.0)), np.nan)
            hi[sl] = np.where(has, 20 * np.log10(np.where(has, g_hi, 1.0)), np.nan)
    return QFTBounds(
        "disturbance", tpl.omega, readonly(np.array(ph)), readonly(lo), readonly(hi), readonly(dd)
    )


def worst_case_magnitude(H: ArrayLike) -> NDArray[np.float64]:
    """``max_i |H_i(i w)|`` [dB] over the plants, shape ``(n_freq,)`` (thesis Figs 5.9-5.10)."""
    h = np.asarray(H)
    if h.ndim != 2:
        raise InputError(f"H must have shape (n_plants, n_freq), got {h.shape}")
    return readonly(20 * np.log10(np.max(np.abs(h), axis=0)))
