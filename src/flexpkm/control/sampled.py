"""The sampled control loop of the real-time target, vectorised over a plant family.

The loop of thesis section 5.4.2: the controller runs at ``fs`` (4 kHz), its output is
applied ``delay_samples`` samples later (computation delay, one sample) through a
zero-order hold (the DAC), the sensor passes a 4-pole Bessel anti-aliasing filter
(2.5 kHz) before the ADC; the disturbance ``d`` comes from the same DAC and adds to the
actuator voltage.  Every plant of a :class:`flexpkm.systems.ModalFamily` (modal sum plus a
feed-through ``D``) is discretised exactly for the ZOH in partial fractions: with the
continuous poles ``p_k`` and residues ``c_k`` of ``H(s)`` (modal poles and, for the
measured output, the Bessel poles),

    H_zoh(z) = sum_k c_k (e^{p_k T} - 1) / (p_k (z - e^{p_k T}))  (+ the direct term),

which is evaluated for all plants and frequencies at once and gives a diagonal state-space
realisation for the closed-loop eigenvalues.  With the discrete controller ``C(z)`` of
:class:`flexpkm.control.DiscreteController` (``u = C y_m``, negative feedback included):

    L = -z^{-n_d} C(z) P_m(z),   S = 1 / (1 + L),   y/d = P_y(z) S,

``P_m`` from the DAC to the measured (filtered) sensor voltage and ``P_y`` to the sensor
voltage itself (what the attenuation is read on).

Peaks and margins are located exactly: every local maximum (minimum) of a grid is refined
by a vectorised golden-section search between its neighbours (:func:`refine_extrema`).

References
----------
Thesis section 5.4.2.
G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*, 3rd ed.,
Addison-Wesley 1998, sections 6.2-6.3 (ZOH equivalent, partial fractions).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_positive, readonly
from flexpkm.control.discrete import DiscreteController, bessel_filter, check_fs_hz
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = [
    "BAND_RATIO",
    "SampledLoop",
    "SampledPlants",
    "band_grid",
    "band_limits",
    "check_sampling",
    "closed_loop_spectral_radius",
    "controller_frf",
    "controller_frf_zi",
    "first_order_loop_matrices",
    "refine_extrema",
    "resonance_points",
    "sample_plants",
]

#: Half-width (ratio) of the band around each mode in which its peak is read [-].
BAND_RATIO = float(np.sqrt(2.0))

_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0

#: A mode whose damped frequency times the sample period is within this of a multiple of
#: pi is sampled pathologically: the ZOH-sampled plant loses its controllability.
PATHOLOGICAL_TOL = 1e-6


@dataclass(frozen=True)
class SampledLoop:
    """The sampled-loop model of the real-time target.

    Attributes
    ----------
    fs_hz : float
        Sample rate [Hz] (thesis: 4 kHz).
    delay_samples : int
        Computation delay [samples] (thesis target: one).
    aa_order : int
        Order of the Bessel anti-aliasing filter (thesis: 4).
    aa_cutoff_hz : float or None
        Its -3 dB frequency [Hz] (thesis: 2.5 kHz); None: no filter.

    References
    ----------
    Thesis section 5.4.2 (LabVIEW RT at 4 kHz, NI SCXI 1531 4-pole Bessel at 2.5 kHz).
    """

    fs_hz: float = 4000.0
    delay_samples: int = 1
    aa_order: int = 4
    aa_cutoff_hz: float | None = 2500.0

    def __post_init__(self) -> None:
        check_fs_hz(self.fs_hz)
        check_int("delay_samples", self.delay_samples, lo=0, hi=20)
        check_int("aa_order", self.aa_order, lo=1, hi=10)
        if self.aa_cutoff_hz is not None:
            check_positive("aa_cutoff_hz", self.aa_cutoff_hz)

    @property
    def T(self) -> float:
        """Sample period [s]."""
        return 1.0 / self.fs_hz

    @property
    def nyquist(self) -> float:
        """Nyquist frequency [rad/s]."""
        return float(np.pi * self.fs_hz)

    def with_(self, **changes: Any) -> SampledLoop:
        """Copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "fs_hz": self.fs_hz,
            "delay_samples": self.delay_samples,
            "hold": "zero-order",
            "aa_filter": None
            if self.aa_cutoff_hz is None
            else {"type": "bessel", "order": self.aa_order, "cutoff_hz": self.aa_cutoff_hz},
        }


def _aa_partial_fractions(loop: SampledLoop) -> tuple[NDArray[Any], NDArray[Any]]:
    """Poles and residues of the (strictly proper) Bessel filter; empty without one."""
    if loop.aa_cutoff_hz is None:
        return np.zeros(0, complex), np.zeros(0, complex)
    b, a = bessel_filter(loop.aa_order, loop.aa_cutoff_hz)
    r, p, k = sig.residue(b, a)
    if np.any(np.asarray(k) != 0):  # pragma: no cover - a low-pass Bessel is strictly proper
        raise InputError("the anti-aliasing filter must be strictly proper")
    return np.asarray(p, complex), np.asarray(r, complex)


def _aa_frf(loop: SampledLoop, s: NDArray[Any]) -> NDArray[Any]:
    if loop.aa_cutoff_hz is None:
        return np.ones_like(s)
    b, a = bessel_filter(loop.aa_order, loop.aa_cutoff_hz)
    return np.polyval(b, s) / np.polyval(a, s)


@dataclass(frozen=True)
class SampledPlants:
    """ZOH-equivalent of every plant of a family (DAC input, sample instants).

    Diagonal form ``x_k[n+1] = lambda_k x_k[n] + v[n]`` with the outputs
    ``y_m = g_m . x + D_m v`` (the measured, anti-aliased sensor voltage) and
    ``y = g_y . x + D_y v`` (the sensor voltage itself).

    Attributes
    ----------
    family : ModalFamily
    loop : SampledLoop
    poles : ndarray, shape (n_plants, n_states), complex
        ``lambda_k = exp(p_k T)``: the modal poles (both of each pair), then the filter's.
    gain_m, gain_y : ndarray, shape (n_plants, n_states), complex
        Output coefficients (``gain_y`` is zero on the filter's states).
    direct_m, direct_y : ndarray, shape (n_plants,)
        Direct terms (``D_y`` the plant's feed-through; ``D_m`` zero with a filter).

    References
    ----------
    Franklin, Powell, Workman (1998), section 6.2.
    """

    family: ModalFamily
    loop: SampledLoop
    poles: NDArray[np.complex128]
    gain_m: NDArray[np.complex128]
    gain_y: NDArray[np.complex128]
    direct_m: NDArray[np.float64]
    direct_y: NDArray[np.float64]

    @property
    def n_plants(self) -> int:
        """Number of plants."""
        return int(self.poles.shape[0])

    def _z(self, omega: NDArray[Any]) -> NDArray[Any]:
        return np.exp(1j * omega * self.loop.T)

    def frf(
        self, omega: ArrayLike, rows: ArrayLike | None = None
    ) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
        """``(P_m, P_y)`` at ``z = exp(i w T)``.

        Parameters
        ----------
        omega : array_like, shape (n_freq,) or (n_rows, n_freq)
            Frequencies [rad/s]: one grid for every plant, or one row per plant of ``rows``.
        rows : array_like of int, shape (n_rows,), optional
            Plants evaluated (default all; needed with a 2-D ``omega``).

        Returns
        -------
        P_m, P_y : ndarray, shape (n_rows, n_freq), complex
        """
        w = np.asarray(omega, dtype=float)
        idx = np.arange(self.n_plants) if rows is None else np.asarray(rows, dtype=int)
        if w.ndim == 1:
            w = np.broadcast_to(w, (idx.size, w.size))
        if w.ndim != 2 or w.shape[0] != idx.size:
            raise InputError(f"omega must have shape (n_freq,) or ({idx.size}, n_freq)")
        z = self._z(w)[:, :, None]
        inv = 1.0 / (z - self.poles[idx][:, None, :])
        pm = np.einsum("rfk,rk->rf", inv, self.gain_m[idx]) + self.direct_m[idx][:, None]
        py = np.einsum("rfk,rk->rf", inv, self.gain_y[idx]) + self.direct_y[idx][:, None]
        return pm, py

    def real_realisation(
        self, i: int
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
               float, float]:  # fmt: skip
        """Plant ``i``'s ZOH equivalent as a REAL state space (for generated code).

        Each conjugate pair of the diagonal form (``x' = lambda x + v``, output
        ``g x + conj(g x)``) becomes the 2x2 block ``[[Re l, -Im l], [Im l, Re l]]`` on
        ``(Re x, Im x)`` with input ``[1, 0]`` and output ``2 [Re g, -Im g]``; a real pole
        stays one state.  The same transfer functions exactly (no second discretisation).

        Returns
        -------
        Ad : ndarray, shape (n, n)
        Bd, Cm, Cy : ndarray, shape (n,)
        Dm, Dy : float
            ``x[k+1] = Ad x[k] + Bd v[k]``, ``y_m = Cm x + Dm v``, ``y = Cy x + Dy v``.

        References
        ----------
        Franklin, Powell, Workman (1998), section 4.3 (real modal form).
        """
        lam = np.asarray(self.poles[i])
        gm, gy = np.asarray(self.gain_m[i]), np.asarray(self.gain_y[i])
        scale = np.maximum(np.abs(lam), 1e-300)
        is_real = np.abs(lam.imag) <= 1e-12 * scale
        upper = np.flatnonzero(~is_real & (lam.imag > 0))
        lower = np.flatnonzero(~is_real & (lam.imag < 0))
        if upper.size != lower.size:  # pragma: no cover - a real plant has conjugate pairs
            raise InputError("the sampled plant is not real (unpaired complex pole)")
        blocks: list[tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any]]] = []
        used = np.zeros(lam.size, dtype=bool)
        for k in upper:
            j = lower[int(np.argmin(np.abs(lam[lower] - np.conj(lam[k])) + 1e300 * used[lower]))]
            used[j] = True
            lr, li = float(lam[k].real), float(lam[k].imag)
            blocks.append(
                (
                    np.array([[lr, -li], [li, lr]]),
                    np.array([1.0, 0.0]),
                    2.0 * np.array([gm[k].real, -gm[k].imag]),
                    2.0 * np.array([gy[k].real, -gy[k].imag]),
                )
            )
        for k in np.flatnonzero(is_real):
            blocks.append(
                (
                    np.array([[float(lam[k].real)]]),
                    np.array([1.0]),
                    np.array([float(gm[k].real)]),
                    np.array([float(gy[k].real)]),
                )
            )
        n = sum(b[1].size for b in blocks)
        ad = np.zeros((n, n))
        pos = 0
        for a_blk, *_ in blocks:
            m = a_blk.shape[0]
            ad[pos : pos + m, pos : pos + m] = a_blk
            pos += m
        bd, cm, cy = (np.concatenate([b[q] for b in blocks]) for q in (1, 2, 3))
        return (
            readonly(ad),
            readonly(bd),
            readonly(cm),
            readonly(cy),
            float(self.direct_m[i]),
            float(self.direct_y[i]),
        )


def check_sampling(family: ModalFamily, fs_hz: float, *, name: str = "fs_hz") -> float:
    """The sample rate at which every plant of ``family`` can be discretised for control.

    Raises
    ------
    InputError
        ``fs_hz`` out of range, or a mode whose damped frequency is a multiple of the
        Nyquist frequency (pathological sampling: the ZOH-sampled plant loses its
        controllability), named by ``name``.

    References
    ----------
    R. E. Kalman, Y. C. Ho, K. S. Narendra, "Controllability of linear dynamical systems",
    Contrib. Diff. Eq. 1 (1963) 189-213.
    """
    fs = check_fs_hz(fs_hz, name)
    wd = family.omega * np.sqrt(1.0 - family.zeta**2)
    ratio = wd / (np.pi * fs)
    bad = np.argwhere((np.abs(ratio - np.round(ratio)) < PATHOLOGICAL_TOL) & (np.round(ratio) >= 1))
    if bad.size:
        i, r = (int(v) for v in bad[0])
        raise InputError(
            f"{name} = {fs:g}: mode {r + 1} of plant {i} ({wd[i, r] / (2 * np.pi):.6g} Hz "
            "damped) is a multiple of the Nyquist frequency, where the sampled plant loses its "
            "controllability (pathological sampling); choose another sample rate"
        )
    return fs


def sample_plants(family: ModalFamily, loop: SampledLoop | None = None) -> SampledPlants:
    """Exact ZOH discretisation of every plant of ``family`` with the loop's filter.

    Parameters
    ----------
    family : ModalFamily
        Plants ``sum_r F_r / (s^2 + 2 zeta_r w_r s + w_r^2) + D`` (``zeta > 0``).
    loop : SampledLoop, optional
        Default ``SampledLoop()`` (thesis target).

    Returns
    -------
    SampledPlants

    References
    ----------
    Franklin, Powell, Workman (1998), section 6.2 (ZOH equivalent
    ``(1 - z^-1) Z{H(s)/s}``, here term by term in partial fractions).
    """
    lp = SampledLoop() if loop is None else loop
    if not isinstance(lp, SampledLoop):
        raise InputError(f"loop must be a SampledLoop, got {type(lp).__name__}")
    if np.any(family.zeta <= 0) or np.any(family.zeta >= 1):
        raise InputError("the sampled loop needs 0 < zeta < 1 for every mode of every plant")
    T = lp.T
    w, z, f = family.omega, family.zeta, family.residues
    wd = w * np.sqrt(1.0 - z * z)
    p1 = -z * w + 1j * wd  # (n_plants, n_modes)
    c1 = f / (2j * wd)  # residue of F/((s - p1)(s - conj p1)) at p1
    p_mod = np.concatenate([p1, np.conj(p1)], axis=1)
    c_mod = np.concatenate([c1, np.conj(c1)], axis=1)
    beta, alpha = _aa_partial_fractions(lp)
    n = family.n_plants
    d = np.asarray(family.feedthrough, dtype=float)
    if beta.size:
        # measured output AA(s) (G(s) + D): residues AA(p_k) c_k at the modal poles and
        # alpha_j (G(beta_j) + D) at the filter's poles
        c_m_mod = c_mod * _aa_frf(lp, p_mod)
        bb = beta[None, :, None]
        g_beta = np.sum(
            f[:, None, :] / (bb**2 + 2 * (z * w)[:, None, :] * bb + (w * w)[:, None, :]), axis=2
        )  # fmt: skip
        c_m_aa = alpha[None, :] * (g_beta + d[:, None])
        poles_c = np.concatenate([p_mod, np.broadcast_to(beta, (n, beta.size))], axis=1)
        c_m = np.concatenate([c_m_mod, c_m_aa], axis=1)
        c_y = np.concatenate([c_mod, np.zeros((n, beta.size), complex)], axis=1)
        d_m = np.zeros(n)
    else:
        poles_c, c_m, c_y, d_m = p_mod, c_mod, c_mod, d.copy()
    lam = np.exp(poles_c * T)
    zoh = (lam - 1.0) / poles_c
    return SampledPlants(
        family=family,
        loop=lp,
        poles=readonly(lam),
        gain_m=readonly(c_m * zoh),
        gain_y=readonly(c_y * zoh),
        direct_m=readonly(d_m),
        direct_y=readonly(d.copy()),
    )


def controller_frf(
    dctrl: DiscreteController, omega: ArrayLike, delay_samples: int = 0
) -> NDArray[np.complex128]:
    """``z^{-n_d} C(z)`` at ``z = exp(i w / fs)`` for any shape of ``omega`` [rad/s].

    ``C = b/a`` in powers of ``z^-1`` (``u = C y``, negative feedback included).
    """
    w = np.asarray(omega, dtype=float)
    return controller_frf_zi(dctrl, np.exp(-1j * w / dctrl.fs_hz), delay_samples)


def controller_frf_zi(
    dctrl: DiscreteController, zi: NDArray[Any], delay_samples: int = 0
) -> NDArray[np.complex128]:
    """:func:`controller_frf` at given ``z^-1`` values (any shape)."""
    b, a = np.asarray(dctrl.b), np.asarray(dctrl.a)
    num = np.full(zi.shape, b[-1], dtype=complex)
    for c in b[-2::-1]:
        num = num * zi + c
    den = np.full(zi.shape, a[-1], dtype=complex)
    for c in a[-2::-1]:
        den = den * zi + c
    out: NDArray[np.complex128] = num / den
    if delay_samples:
        out = out * zi**delay_samples
    return out


def first_order_loop_matrices(
    poles: NDArray[Any],
    gain_m: NDArray[Any],
    direct_m: NDArray[Any],
    b0: NDArray[Any],
    b1: NDArray[Any],
    a1: NDArray[Any],
    delay_samples: int,
) -> NDArray[np.complex128]:
    """Closed-loop state matrices ``(n_batch, n, n)`` of sampled loops with first-order
    controllers ``C = (b0 + b1 z^-1)/(1 + a1 z^-1)`` (``u = C y_m``).

    Every argument has the batch axis first (plants, or controllers on one plant):
    ``poles, gain_m (n_batch, n_states)``, the rest ``(n_batch,)``.  States: the plant's
    (diagonal), the controller's (``x_c[n+1] = -a1 x_c + y_m``, ``u = (b1 - a1 b0) x_c +
    b0 y_m``) and the ``delay_samples`` delay registers; the plant input is
    ``v = d + u[n - n_d]`` and ``y_m = g_m . x + D_m v``.
    """
    lam, gm = np.asarray(poles), np.asarray(gain_m)
    dm, b0, b1, a1 = (np.asarray(v, dtype=float) for v in (direct_m, b0, b1, a1))
    m, ns = lam.shape
    nd = delay_samples
    n = ns + 1 + nd
    A = np.zeros((m, n, n), dtype=complex)
    A[:, np.arange(ns), np.arange(ns)] = lam
    cc = b1 - a1 * b0
    if nd >= 1:
        last = n - 1
        A[:, :ns, last] = 1.0
        A[:, ns, :ns] = gm
        A[:, ns, ns] = -a1
        A[:, ns, last] += dm
        A[:, ns + 1, :ns] = b0[:, None] * gm
        A[:, ns + 1, ns] = cc
        A[:, ns + 1, last] += b0 * dm
        for j in range(1, nd):
            A[:, ns + 1 + j, ns + j] = 1.0
    else:
        # v = d + u, u = cc x_c + b0 y_m, y_m = g_m x + D_m v  =>  y_m = e (g_m x + D_m cc x_c)
        e = 1.0 / (1.0 - dm * b0)
        ym_x = e[:, None] * gm
        ym_c = e * dm * cc
        A[:, :ns, :ns] += (b0[:, None] * ym_x)[:, None, :]
        A[:, :ns, ns] += (cc + b0 * ym_c)[:, None]
        A[:, ns, :ns] = ym_x
        A[:, ns, ns] = -a1 + ym_c
    return A


def closed_loop_matrices(
    plants: SampledPlants, dctrl: DiscreteController, rows: ArrayLike | None = None
) -> NDArray[np.complex128]:
    """Discrete closed-loop state matrices of the plants ``rows``, ``(n_rows, n, n)``
    (:func:`first_order_loop_matrices`; every IRC discretises to first order, a
    higher-order controller goes through :func:`flexpkm.control.discrete_loop`)."""
    idx = np.arange(plants.n_plants) if rows is None else np.asarray(rows, dtype=int)
    b, a = np.asarray(dctrl.b, float), np.asarray(dctrl.a, float)
    if a.size != 2 or b.size > 2:
        raise InputError("the partial-fraction loop needs a first-order controller")
    ones = np.ones(idx.size)
    return first_order_loop_matrices(
        plants.poles[idx],
        plants.gain_m[idx],
        plants.direct_m[idx],
        b[0] * ones,
        (b[1] if b.size == 2 else 0.0) * ones,
        a[1] * ones,
        plants.loop.delay_samples,
    )


def closed_loop_spectral_radius(
    plants: SampledPlants, dctrl: DiscreteController, rows: ArrayLike | None = None
) -> NDArray[np.float64]:
    """Largest closed-loop eigenvalue modulus of each sampled loop, shape ``(n_rows,)``."""
    A = closed_loop_matrices(plants, dctrl, rows)
    return readonly(np.max(np.abs(np.linalg.eigvals(A)), axis=1))


def band_limits(
    omega_n: NDArray[Any], targets: ArrayLike, upper: float = np.inf
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Band ``[lo, hi]`` of each plant's target modes, shapes ``(n_plants, n_targets)``.

    ``omega_r / sqrt(2) .. sqrt(2) omega_r`` clipped at the geometric means of neighbouring
    natural frequencies and at ``upper`` (e.g. just below the Nyquist frequency).
    """
    t = np.asarray(targets, dtype=int) - 1
    n = omega_n.shape[0]
    mids = np.sqrt(omega_n[:, 1:] * omega_n[:, :-1])
    lo_all = np.maximum(np.hstack([np.zeros((n, 1)), mids]), omega_n / BAND_RATIO)
    hi_all = np.minimum(np.hstack([mids, np.full((n, 1), np.inf)]), omega_n * BAND_RATIO)
    hi_all = np.minimum(hi_all, upper)
    return readonly(lo_all[:, t]), readonly(hi_all[:, t])


def resonance_points(centre: NDArray[Any], zeta: NDArray[Any], n: int = 37) -> NDArray[Any]:
    """``omega_r (1 + zeta_r tan(phi))`` for ``n`` phases ``phi`` evenly in ``(-0.49 pi,
    0.49 pi)``, shape ``(..., n)``: points evenly spaced (about 5 deg for ``n = 37``) along
    a lightly damped mode's resonance circle, where a loop changes fastest."""
    phi = np.linspace(-0.49 * np.pi, 0.49 * np.pi, n)
    out: NDArray[Any] = centre[..., None] * (1.0 + zeta[..., None] * np.tan(phi))
    return out


def band_grid(
    lo: NDArray[Any], hi: NDArray[Any], centre: NDArray[Any], zeta: NDArray[Any], n: int = 48
) -> NDArray[np.float64]:
    """Sorted per-row grids ``(n_rows, 2 n + 1)`` over ``[lo, hi]``, dense near ``centre``.

    ``n`` geometric points over the band plus ``n + 1`` along the resonance circle of the
    mode (:func:`resonance_points`; a lightly damped peak has half-power width
    ``2 zeta omega``).
    """
    u = np.linspace(0.0, 1.0, n)
    base = lo[:, None] * (hi / lo)[:, None] ** u[None, :]
    dense = np.clip(resonance_points(centre, zeta, n + 1), lo[:, None], hi[:, None])
    return readonly(np.sort(np.concatenate([base, dense], axis=1), axis=1))


def refine_extrema(
    func: Callable[[NDArray[np.int_], NDArray[np.float64]], NDArray[np.float64]],
    grid: NDArray[Any],
    values: NDArray[Any],
    *,
    kind: str = "max",
    iterations: int = 32,
    per_row: int | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact extremum of each row of a gridded function: every local extremum refined.

    Parameters
    ----------
    func : callable
        ``func(rows, omega)`` with ``rows (k,)`` and ``omega (k, q)`` returns the values
        ``(k, q)`` of row ``rows[i]`` at ``omega[i]``.
    grid, values : ndarray, shape (n_rows, m)
        Sorted grid of each row and ``func`` on it.
    kind : {"max", "min"}
    iterations : int
        Golden-section steps (the bracket shrinks by 0.618 per step: 32 steps, 2e-7; an
        extremum's value is then exact to ~1e-14 relative).
    per_row : int, optional
        Refine only the ``per_row`` largest (smallest) grid extrema of each row (default:
        every one).

    Returns
    -------
    extremum, where : ndarray, shape (n_rows,)
        The largest (smallest) value of each row and its abscissa: every interior grid
        extremum is refined by a golden-section search between its two neighbours, the
        row's end points count as they are.

    References
    ----------
    J. Kiefer, "Sequential minimax search for a maximum", Proc. AMS 4 (1953) 502-506.
    """
    sgn = 1.0 if kind == "max" else -1.0
    v = sgn * np.asarray(values, dtype=float)
    x = np.asarray(grid, dtype=float)
    n_rows, m = v.shape
    best = np.where(v[:, 0] >= v[:, -1], v[:, 0], v[:, -1])
    where = np.where(v[:, 0] >= v[:, -1], x[:, 0], x[:, -1])
    if m >= 3:
        inner = (v[:, 1:-1] >= v[:, :-2]) & (v[:, 1:-1] >= v[:, 2:])
        if per_row is not None and per_row < m:
            ranked = np.where(inner, v[:, 1:-1], -np.inf)
            kth = -np.sort(-ranked, axis=1)[:, min(per_row, m - 2) - 1 : min(per_row, m - 2)]
            inner &= ranked >= kth
        r_idx, j_idx = np.nonzero(inner)
        j_idx = j_idx + 1
        if r_idx.size:
            a = x[r_idx, j_idx - 1].copy()
            b = x[r_idx, j_idx + 1].copy()
            c = b - _GOLDEN * (b - a)
            d = a + _GOLDEN * (b - a)
            fc = sgn * func(r_idx, c[:, None])[:, 0]
            fd = sgn * func(r_idx, d[:, None])[:, 0]
            for _ in range(iterations):
                left = fc > fd  # the maximum lies in [a, d]
                b = np.where(left, d, b)
                a = np.where(left, a, c)
                c_new = np.where(left, b - _GOLDEN * (b - a), d)
                d_new = np.where(left, c, a + _GOLDEN * (b - a))
                fp = sgn * func(r_idx, np.where(left, c_new, d_new)[:, None])[:, 0]
                fc, fd = np.where(left, fp, fd), np.where(left, fc, fp)
                c, d = c_new, d_new
            xm = 0.5 * (a + b)
            fm = sgn * func(r_idx, xm[:, None])[:, 0]
            cand = np.maximum(fm, v[r_idx, j_idx])
            cand_x = np.where(fm >= v[r_idx, j_idx], xm, x[r_idx, j_idx])
            order = np.argsort(cand, kind="stable")
            r_s, c_s, x_s = r_idx[order], cand[order], cand_x[order]
            upd = np.full(n_rows, -np.inf)
            upd_x = np.zeros(n_rows)
            upd[r_s] = c_s  # the last write per row is its largest candidate
            upd_x[r_s] = x_s
            take = upd > best
            best = np.where(take, upd, best)
            where = np.where(take, upd_x, where)
    return readonly(sgn * best), readonly(where)


def check_omega_rows(omega: ArrayLike, n_rows: int) -> NDArray[np.float64]:
    """Validate a per-row frequency array ``(n_rows, n_freq)`` [rad/s]."""
    return check_array("omega", omega, shape=(n_rows, None), lo=0.0)
