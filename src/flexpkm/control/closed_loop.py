"""Closed-loop frequency and time responses of the IRC schemes over a plant family.

Disturbance ``d`` at the plant input (PZT actuator 1, thesis section 5.4.2), output the
sensor voltage ``y``: ``y/d = G/(1 + K_fb G)``; the control voltage is
``u_c/d = -K_fb G/(1 + K_fb G)`` (see :mod:`flexpkm.control.irc` for ``K_fb``).

References
----------
Thesis section 5.4, Figs 5.6, 5.7 (closed-loop FRFs) and 5.15 (chirp time response).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_choice, check_int, check_positive, readonly
from flexpkm.control.irc import IRCController, closed_loop_matrices
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = [
    "ClosedLoopFRF",
    "TimeResponse",
    "attenuation_db",
    "chirp",
    "closed_loop_frf",
    "default_omega",
    "time_response",
]


def default_omega(family: ModalFamily, n: int = 800, fmax_hz: float = 1000.0) -> NDArray[Any]:
    """Frequency grid [rad/s]: ``n`` log-spaced points from 0.3 omega_min to
    ``max(2 pi fmax, 1.3 omega_max)`` plus every plant's natural frequencies (for families
    of up to 200 plants), so open-loop peaks are sampled exactly."""
    n = check_int("n", n, lo=10)
    lo = 0.3 * float(family.omega.min())
    hi = max(2 * np.pi * check_positive("fmax_hz", fmax_hz), 1.3 * float(family.omega.max()))
    w = np.geomspace(lo, hi, n)
    if family.n_plants <= 200:
        w = np.unique(np.concatenate([w, np.asarray(family.omega).ravel()]))
    return readonly(w)


BAND_RATIO = np.sqrt(2.0)
"""Half-width (ratio) of the band around each mode used for its attenuation [-]."""


def _bands(omega_n: NDArray[Any]) -> tuple[NDArray[Any], NDArray[Any]]:
    """Band ``[lo, hi]`` per plant and mode, each ``(n_plants, n_modes)``.

    ``omega_r / sqrt(2) .. sqrt(2) omega_r``, clipped at the geometric midpoints between
    neighbouring modes.
    """
    mids = np.sqrt(omega_n[:, 1:] * omega_n[:, :-1])
    n = omega_n.shape[0]
    lo = np.maximum(np.hstack([np.zeros((n, 1)), mids]), omega_n / BAND_RATIO)
    hi = np.minimum(np.hstack([mids, np.full((n, 1), np.inf)]), omega_n * BAND_RATIO)
    return lo, hi


def attenuation_db(
    family: ModalFamily,
    open_loop: NDArray[Any],
    closed_loop: NDArray[Any],
    omega: ArrayLike,
) -> NDArray[np.float64]:
    """Peak reduction [dB] of each mode: ``20 log10(max |G| / max |y/d|)`` in its band.

    Each mode's band is ``omega_r / sqrt(2) .. sqrt(2) omega_r`` of that plant, clipped at
    the geometric means of neighbouring natural frequencies (so the moderately shifted
    closed-loop peaks of the resonance-shifting schemes stay in their band, and the
    low-frequency amplification that IRC causes for a disturbance at the actuator is not
    counted as a mode). Both peaks are taken on the same grid (:func:`default_omega`
    contains the natural frequencies), so zero control gives exactly 0 dB.

    Returns
    -------
    ndarray, shape (n_plants, n_modes)

    References
    ----------
    Thesis section 5.4.1 ("attenuate the first resonance modes ... by at least 10 dB").
    """
    w = check_array("omega", omega, ndim=1)
    lo, hi = _bands(np.asarray(family.omega))
    ol = np.abs(np.asarray(open_loop))
    cl = np.abs(np.asarray(closed_loop))
    out = np.empty((family.n_plants, family.n_modes))
    for r in range(family.n_modes):
        inband = (w[None, :] >= lo[:, r : r + 1]) & (w[None, :] <= hi[:, r : r + 1])
        ol_pk = np.max(np.where(inband, ol, 0.0), axis=1)
        cl_pk = np.max(np.where(inband, cl, 0.0), axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            # NaN when the grid has no point in the band
            out[:, r] = np.where(np.any(inband, axis=1), 20 * np.log10(ol_pk / cl_pk), np.nan)
    return readonly(out)


@dataclass(frozen=True)
class ClosedLoopFRF:
    """Open- and closed-loop FRFs of one scheme over a family.

    Attributes
    ----------
    scheme : str
    omega : ndarray, shape (n_freq,)
        Frequencies [rad/s].
    open_loop : ndarray, shape (n_plants, n_freq)
        ``G`` (disturbance to sensor without control).
    closed_loop : ndarray, shape (n_plants, n_freq)
        ``y/d = G/(1 + K_fb G)``.
    control : ndarray, shape (n_plants, n_freq)
        ``u_c/d``, control voltage per disturbance voltage.
    T : ndarray, shape (n_plants, n_freq)
        QFT complementary sensitivity ``L/(1+L)``, ``L = C (G_x + delta)`` (eq. 5.8).
    attenuation_db : ndarray, shape (n_plants, n_modes)
        Peak reduction of each mode (:func:`attenuation_db`).
    nominal : int

    References
    ----------
    Thesis Figs 5.6-5.7, 5.9-5.10.
    """

    scheme: str
    omega: NDArray[np.float64]
    open_loop: NDArray[np.complex128]
    closed_loop: NDArray[np.complex128]
    control: NDArray[np.complex128]
    T: NDArray[np.complex128]
    attenuation_db: NDArray[np.float64]
    nominal: int

    @property
    def freq_hz(self) -> NDArray[np.float64]:
        """Frequencies [Hz]."""
        return readonly(self.omega / (2 * np.pi))

    def worst_case_T_db(self) -> NDArray[np.float64]:
        """``max_i |T_i|`` [dB] per frequency (thesis Fig. 5.9)."""
        return readonly(20 * np.log10(np.max(np.abs(self.T), axis=0)))

    def worst_case_closed_loop_db(self) -> NDArray[np.float64]:
        """``max_i |y/d|`` [dB] per frequency (thesis Fig. 5.10)."""
        return readonly(20 * np.log10(np.max(np.abs(self.closed_loop), axis=0)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (worst-case curves and attenuation)."""
        return {
            "scheme": self.scheme,
            "freq_hz": self.freq_hz.tolist(),
            "worst_case_T_db": self.worst_case_T_db().tolist(),
            "worst_case_closed_loop_db": self.worst_case_closed_loop_db().tolist(),
            "attenuation_db_min": self.attenuation_db.min(axis=0).tolist(),
            "attenuation_db_nominal": self.attenuation_db[self.nominal].tolist(),
        }

    def plot(self, ax: Any = None, *, plants: ArrayLike | None = None) -> Any:
        """Open/closed-loop magnitudes [dB] vs frequency [Hz] (thesis Fig. 5.7)."""
        from flexpkm.plotting.control import plot_closed_loop

        return plot_closed_loop(self, ax=ax, plants=plants)


def closed_loop_frf(
    controller: IRCController, family: ModalFamily, omega: ArrayLike | None = None
) -> ClosedLoopFRF:
    """Closed-loop FRFs of ``controller`` for every plant of ``family``.

    Parameters
    ----------
    controller : IRCController
    family : ModalFamily
    omega : array_like, shape (n_freq,), optional
        Frequencies [rad/s]; default :func:`default_omega`.

    References
    ----------
    Thesis section 5.4.1, Figs 5.6-5.7.
    """
    family.require_collocated(controller.scheme)
    w = default_omega(family) if omega is None else check_array("omega", omega, ndim=1)
    G = family.frf(w)
    kfb = controller.feedback_frf(w)[None, :]
    cl = G / (1.0 + kfb * G)
    L = controller.loop_frf(family, w)
    return ClosedLoopFRF(
        scheme=controller.scheme,
        omega=readonly(np.array(w)),
        open_loop=readonly(G),
        closed_loop=readonly(cl),
        control=readonly(-kfb * cl),
        T=readonly(L / (1.0 + L)),
        attenuation_db=attenuation_db(family, G, cl, w),
        nominal=family.nominal,
    )


def chirp(
    t: ArrayLike, *, f0_hz: float = 0.0, f1_hz: float = 1000.0, amplitude: float = 1.5
) -> NDArray[np.float64]:
    """Linear swept sine ``amplitude * sin(...)`` from ``f0_hz`` to ``f1_hz`` over ``t``.

    The thesis disturbance is a 3 V peak-to-peak chirp, 0-1000 Hz: ``amplitude = 1.5`` [V].

    References
    ----------
    Thesis section 5.4.2.
    """
    tt = check_array("t", t, ndim=1)
    out = amplitude * sig.chirp(tt, f0=f0_hz, t1=float(tt[-1]), f1=f1_hz, method="linear", phi=-90)
    return readonly(np.asarray(out, dtype=float))


@dataclass(frozen=True)
class TimeResponse:
    """Time response of one plant under one scheme.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Time [s].
    signals : ndarray, shape (4, n_t)
        Rows: disturbance ``d`` [V], open-loop output ``y_ol`` [V], closed-loop output
        ``y`` [V], control voltage ``u_c`` [V].
    labels : tuple of str
    voltage_limit : float
        Amplifier limit [V] (inf if none).
    exceeds_limit : bool
        True if ``max |u_c| > voltage_limit`` (the design would saturate).
    """

    t: NDArray[np.float64]
    signals: NDArray[np.float64]
    labels: tuple[str, ...]
    voltage_limit: float
    exceeds_limit: bool

    @property
    def peak_control_voltage(self) -> float:
        """``max |u_c|`` [V]."""
        return float(np.max(np.abs(self.signals[3])))

    def rms_reduction_db(self) -> float:
        """``20 log10(rms(y_ol) / rms(y))`` [dB]."""
        return float(20 * np.log10(np.std(self.signals[1]) / np.std(self.signals[2])))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no time histories)."""
        return {
            "peak_control_voltage_v": self.peak_control_voltage,
            "voltage_limit_v": self.voltage_limit,
            "exceeds_limit": self.exceeds_limit,
            "rms_reduction_db": self.rms_reduction_db(),
        }


def time_response(
    controller: IRCController,
    family: ModalFamily,
    plant: int | None = None,
    *,
    signal: str = "chirp",
    duration: float = 1.0,
    fs_hz: float = 20000.0,
    amplitude: float = 1.5,
    f1_hz: float = 1000.0,
    voltage_limit: float = np.inf,
) -> TimeResponse:
    """Open- and closed-loop responses to a chirp or impulse disturbance at the actuator.

    Parameters
    ----------
    controller, family : the design and the plants
    plant : int, optional
        Plant index (default the nominal).
    signal : {"chirp", "impulse"}
        Chirp 0..``f1_hz`` with ``amplitude`` [V] (thesis: 1.5 V, i.e. 3 V p-p), or a unit
        impulse of area ``amplitude`` [V s].
    duration : float
        Simulated time [s].
    fs_hz : float
        Simulation sampling rate [Hz] (first-order hold between samples).
    voltage_limit : float
        Amplifier output limit [V] for the control voltage check (thesis: SS08 amplifier).

    References
    ----------
    Thesis section 5.4.2, Fig. 5.15.
    """
    check_choice("signal", signal, ("chirp", "impulse"))
    family.require_collocated(controller.scheme)
    i = family.nominal if plant is None else check_int("plant", plant, lo=0, hi=family.n_plants - 1)
    T = check_positive("duration", duration)
    fs = check_positive("fs_hz", fs_hz)
    lim = check_positive("voltage_limit", voltage_limit, allow_inf=True)
    t = np.arange(round(T * fs) + 1) / fs
    A_cl, B_d, C_out, D_out = closed_loop_matrices(controller, family, i)
    ss = family.state_space(i)
    A, B, C = ss.A, ss.B, ss.C
    if signal == "chirp":
        d = chirp(t, f1_hz=f1_hz, amplitude=amplitude)
        _, y_ol, _ = sig.lsim((A, B, C, ss.D), d, t)
        _, y_cl, _ = sig.lsim((A_cl, B_d, C_out, D_out), d, t)
    else:
        if np.any(ss.D):
            raise InputError("an impulse response needs a plant without feed-through")
        d = np.zeros_like(t)
        d[0] = amplitude * fs
        _, y_ol = sig.impulse((A, B * amplitude, C, np.zeros((1, 1))), T=t)
        y_cl = np.stack(
            [
                sig.impulse((A_cl, B_d * amplitude, C_out[j : j + 1], np.zeros((1, 1))), T=t)[1]
                for j in range(2)
            ],
            axis=1,
        )
    y_cl = np.asarray(y_cl).reshape(len(t), 2)
    signals = np.vstack([d, np.asarray(y_ol).reshape(-1), y_cl[:, 0], y_cl[:, 1]])
    return TimeResponse(
        t=readonly(t),
        signals=readonly(signals),
        labels=("d", "y_open_loop", "y_closed_loop", "u_control"),
        voltage_limit=lim,
        exceeds_limit=bool(np.max(np.abs(y_cl[:, 1])) > lim),
    )
