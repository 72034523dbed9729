"""Virtual hammer test of a modal system: exact sampled responses to half-sine hits.

The response of every mode to a half-sine force pulse is integrated in closed form, so
the samples are the exact continuous response at the sample times (no hold assumption,
no integration error); noise is added afterwards.  The virtual tests of a machine's FE
model (:func:`flexpkm.ema.simulate_machine_test`) build its
:class:`~flexpkm.systems.ModalSystem` and call :func:`simulate_hammer_test`.

Partial fractions
-----------------
With displacement outputs ``C eta + Cv eta'`` and a sensor of derivative order ``k``
(0 displacement, 1 velocity, 2 acceleration), output ``o`` of mode ``r`` for input ``j``
is ``P(s) / ((s - lam)(s - conj(lam)))`` with ``P(s) = (C_or + Cv_or s) B_rj s^k``; it
splits into ``a / (s - lam) + conj(a) / (s - conj(lam))`` with
``a = P(lam) / (lam - conj(lam))`` plus a polynomial part ``q1 s + q0`` acting on the
force directly (``q1 f' + q0 f``; for accelerometers on displacement outputs
``q0 = C_or B_rj``, the mass line).  The convolution of ``exp(lam t)`` with
``A sin(Omega (t - t_h))`` on ``[t_h, t_h + tau]`` (``Omega = pi / tau``) is, with
``T = t - t_h`` and ``m = min(max(T, 0), tau)``::

    I(T) = A [Omega exp(lam T) - exp(lam (T - m)) (lam sin(Omega m) + Omega cos(Omega m))]
           / (lam^2 + Omega^2)        (T >= 0; 0 before the hit)

References
----------
Ewins 2000, section 3.6 (impact testing, the half-sine pulse and its spectrum, double
hits); Thesis section 3.2.3 (hammer tests: 10 kHz, 8 s records, 5 averaged hits).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.signal import firwin

from flexpkm._validation import check_int, check_nonnegative, check_positive, check_real
from flexpkm.ema._adapters import ModalSystem
from flexpkm.ema.records import QUANTITIES, Channel, TimeRecords
from flexpkm.errors import InputError

__all__ = ["half_sine", "simulate_hammer_test"]

#: Oversampling factor of the anti-aliased acquisition.
_OVERSAMPLING = 8


def record_length(fs: float, duration: float) -> tuple[float, int]:
    """Checked sampling frequency [Hz] and number of samples ``round(duration * fs)``."""
    fs = check_positive("fs", fs)
    n_t = round(check_positive("duration", duration) * fs)
    if n_t < 16 or n_t > 50_000_000:
        raise InputError(f"duration * fs must give 16 .. 5e7 samples, got {n_t}")
    return fs, n_t


def half_sine(t: NDArray[Any], t_hit: float, width: float, amplitude: float) -> NDArray[Any]:
    """Half-sine pulse ``amplitude * sin(pi (t - t_hit) / width)`` on ``[t_hit, t_hit + width]``.

    Parameters
    ----------
    t : ndarray
        Times [s].
    t_hit : float
        Start of the contact [s].
    width : float
        Contact duration [s] (about 1 ms for a steel tip on steel).
    amplitude : float
        Peak force [N].
    """
    tt = np.asarray(t, dtype=float) - t_hit
    inside = (tt >= 0) & (tt <= width)
    return np.where(inside, amplitude * np.sin(np.pi * np.clip(tt, 0, width) / width), 0.0)


def _force(t: NDArray[Any], pulses: Sequence[tuple[float, float]], width: float) -> NDArray[Any]:
    f = np.zeros(t.shape)
    for th, ah in pulses:
        f += half_sine(t, th, width, ah)
    return f


@dataclass(frozen=True)
class _Terms:
    """Partial fractions of one input's outputs (see the module notes)."""

    lam: NDArray[Any]  # (n_modes,) poles
    ad: NDArray[Any]  # (n_out, n_modes) a / (lam^2 + Omega^2)
    q0: NDArray[Any]  # (n_out,) direct term on f
    q1: NDArray[Any]  # (n_out,) direct term on f'
    omega_p: float
    width: float


def _terms(system: ModalSystem, j: int, k: int, width: float) -> _Terms:
    lam = -system.zeta * system.omega + 1j * system.omega * np.sqrt(1.0 - system.zeta**2)
    b = system.B_modal[:, j]
    c, cv = system.C_modal, system.Cv_modal
    # P(s) = (c + cv s) b s^k  ->  coefficients p_n of s^n, shape (n_out, n_modes)
    p = np.zeros((4, *c.shape))
    p[k] = c * b
    p[k + 1] = cv * b
    pl = sum(p[n] * lam**n for n in range(4))
    a = pl / (lam - lam.conj())
    beta = 2.0 * system.zeta * system.omega
    if k > 0 and np.any(system.D):
        raise InputError("D (feed-through) must be zero for a velocity or acceleration sensor")
    omega_p = np.pi / width
    den = lam**2 + omega_p**2
    if np.any(np.abs(den) < 1e-12 * omega_p**2):
        raise InputError("an undamped mode lies exactly at the pulse frequency pi/width")
    q0 = (p[2] - beta * p[3]).sum(axis=1)
    if k == 0:
        q0 = q0 + system.D[:, j]
    return _Terms(lam, a / den, q0, p[3].sum(axis=1), omega_p, width)


def _exact(terms: _Terms, t: NDArray[Any], pulses: Sequence[tuple[float, float]]) -> NDArray[Any]:
    """Exact outputs (n_out, n_t) at the sorted times t for pulses ``(t_hit, amplitude)``."""
    lam, w_p, tau = terms.lam, terms.omega_p, terms.width
    y = np.zeros((terms.ad.shape[0], t.size))
    for t_hit, amp in pulses:
        i_on = int(np.searchsorted(t, t_hit))  # first sample with t >= t_hit
        i_end = int(np.searchsorted(t, t_hit + tau, side="right"))  # first after the contact
        # during the contact (m = T): I = Omega e^{lam T} - (lam sin + Omega cos)(Omega T)
        since = t[i_on:i_end] - t_hit
        sin_m, cos_m = np.sin(w_p * since), np.cos(w_p * since)
        during = w_p * np.exp(np.outer(lam, since)) - (np.outer(lam, sin_m) + w_p * cos_m)
        y[:, i_on:i_end] += amp * 2.0 * np.real(terms.ad @ during)
        y[:, i_on:i_end] += amp * (terms.q0[:, None] * sin_m + terms.q1[:, None] * w_p * cos_m)
        y[:, i_end:] += _free(terms, t[i_end:], [(t_hit, amp)], np.ones_like(lam))
    return y


def _free(
    terms: _Terms,
    t: NDArray[Any],
    pulses: Sequence[tuple[float, float]],
    gain: NDArray[Any],
) -> NDArray[Any]:
    """Outputs after the contacts (m = tau): ``I = Omega (1 + e^{-lam tau}) e^{lam T}``, each
    mode multiplied by ``gain`` (a filter's response to ``e^{lam t}``)."""
    lam = terms.lam
    y = np.zeros((terms.ad.shape[0], t.size))
    for t_hit, amp in pulses:
        coef = terms.ad * (gain * terms.omega_p * (1.0 + np.exp(-lam * terms.width)))[None, :]
        y += amp * 2.0 * np.real(coef @ np.exp(np.outer(lam, t - t_hit)))
    return y


def _acquire(
    terms: _Terms,
    pulses: Sequence[tuple[float, float]],
    n_t: int,
    fs: float,
    anti_alias: bool,
) -> tuple[NDArray[Any], NDArray[Any]]:
    """Sampled force (n_t,) and outputs (n_out, n_t), optionally through the converter's FIR.

    The converter samples at ``q fs`` and keeps every q-th output of a linear-phase FIR
    ``g`` (``y_d[n] = sum_k g_k y(n T + (c - k) T / q)``, ``c`` the centre tap).  Once every
    tap lies after the last contact the signal is a sum of ``e^{lam t}``, for which the FIR
    is the factor ``G(lam) = sum_k g_k e^{lam (c - k) T / q}``: only the samples near the
    hits are computed on the fine grid.
    """
    dt = 1.0 / fs
    t = np.arange(n_t) * dt
    t_last = max(th for th, _ in pulses) + terms.width
    if not anti_alias:
        n_head = min(n_t, int(np.searchsorted(t, t_last, side="right")))
        f = _force(t, pulses, terms.width)
        y = np.empty((terms.ad.shape[0], n_t))
        y[:, :n_head] = _exact(terms, t[:n_head], pulses)
        y[:, n_head:] = _free(terms, t[n_head:], pulses, np.ones_like(terms.lam))
        return f, y
    q = _OVERSAMPLING
    g = firwin(20 * q + 1, 1.0 / q, window="hamming")
    c = g.size // 2
    delta = dt / q
    offsets = (c - np.arange(g.size)) * delta  # tap k samples y(nT + offsets[k])
    # first decimated sample whose taps all lie after the last contact
    n_head = min(n_t, int(np.ceil((t_last + c * delta) / dt)) + 1)
    fine = np.arange(-c, n_head * q + c + 1) * delta  # covers every tap of samples < n_head
    f_fine = _force(fine, pulses, terms.width)
    y_fine = _exact(terms, fine, pulses)
    # y_d[n] = sum_k g_k x(fine index n q + 2c - k)  ->  'valid' correlation, every q-th
    sig = np.vstack([f_fine, y_fine])
    conv = np.stack([np.convolve(row, g, mode="valid") for row in sig])[:, : n_head * q : q]
    f = np.zeros(n_t)
    y = np.empty((terms.ad.shape[0], n_t))
    f[:n_head] = conv[0, :n_head]
    y[:, :n_head] = conv[1:, :n_head]
    gain = np.exp(np.outer(terms.lam, offsets)) @ g
    y[:, n_head:] = _free(terms, t[n_head:], pulses, gain)
    return f, y


def simulate_hammer_test(
    system: ModalSystem,
    *,
    reference: int = 0,
    quantity: str = "acceleration",
    n_hits: int = 5,
    fs: float = 10_000.0,
    duration: float = 8.0,
    pretrigger: float = 0.01,
    pulse_width: float = 1e-3,
    amplitude: float = 100.0,
    amplitude_spread: float = 0.2,
    noise: float = 0.0,
    noise_floor: float = 0.0,
    force_noise: float = 0.0,
    double_hits: Sequence[int] = (),
    double_hit_delay: float = 4e-3,
    double_hit_ratio: float = 0.4,
    full_scale: float | None = None,
    anti_alias: bool = True,
    outputs: Sequence[Channel] | None = None,
    force_channel: Channel | None = None,
    seed: int = 0,
) -> tuple[TimeRecords, ...]:
    """Hammer hits at one input of a modal system, sampled responses with sensor noise.

    Parameters
    ----------
    system : ModalSystem
        The structure (displacement outputs ``C_modal``, optional ``Cv_modal``).
    reference : int
        Input (column of ``B_modal``) that is hit.
    quantity : str
        What the response sensors measure: ``"displacement"``, ``"velocity"`` or
        ``"acceleration"`` (derivatives of the system's outputs).
    n_hits : int
        Number of hits (one record set each).
    fs : float
        Sampling frequency [Hz].
    duration : float
        Record length [s] (``n_t = round(duration * fs)``).
    pretrigger : float
        Time from the record start to the hit [s].
    pulse_width : float
        Duration of the half-sine contact [s].
    amplitude : float
        Mean peak force [N].
    amplitude_spread : float
        Relative spread of the peak force: each hit is ``amplitude * (1 + spread u)``,
        ``u`` uniform in [-1, 1].
    noise : float
        Standard deviation of the white Gaussian noise added to each response channel,
        relative to the RMS of the channel's noise-free signal over the record [-]
        (0.02 = "2 % noise", the usual definition in identification studies).
    noise_floor : float
        Smallest noise standard deviation of a response channel, relative to the RMS of
        the largest response channel [-] (a sensor's noise floor: 1e-3 is a 60 dB dynamic
        range).  Without it a channel that sees almost nothing (a direction no mode moves
        for this hit) gets noise relative to its own round-off-sized signal.
    force_noise : float
        The same for the force channel.
    double_hits : sequence of int
        Hits (0-based) that get a second contact ``double_hit_delay`` after the first,
        ``double_hit_ratio`` times as strong (the tip bounced).
    double_hit_delay : float
        Delay of the second contact [s].
    double_hit_ratio : float
        Amplitude of the second contact relative to the first [-].
    full_scale : float, optional
        Input range of the response channels [SI]; samples beyond it are clipped, as an
        overloaded amplifier does.
    anti_alias : bool
        Acquire like an oversampling (sigma-delta) converter: the exact signals are sampled
        at ``8 fs`` and decimated to ``fs`` by one linear-phase FIR low-pass applied to
        force and responses alike, so the ratio of their spectra is the structure's FRF in
        the pass band (up to about 0.8 of the Nyquist frequency).  Without it the force of
        the half-sine, which has no band limit, aliases (about 0.3 % at 10 kHz for a 1 ms
        contact), as with a converter that has no anti-aliasing filter.
    outputs : sequence of Channel, optional
        Response channels; default node ``o + 1``, direction +Z.
    force_channel : Channel, optional
        The hammer's channel; default node ``reference + 1``, direction +Z (a driving
        point of output ``reference`` when the system is collocated).
    seed : int
        Seed of the generator for amplitudes and noise.

    Returns
    -------
    tuple of TimeRecords
        One per hit: rows ``[force, responses...]``, shape (1 + n_out, n_t).

    References
    ----------
    Ewins 2000, section 3.6; Thesis section 3.2.3.
    """
    if not isinstance(system, ModalSystem):
        raise InputError(f"system must be a ModalSystem, got {type(system).__name__}")
    j = check_int("reference", reference, lo=0, hi=system.n_in - 1)
    if quantity not in QUANTITIES or quantity == "force":
        raise InputError(
            f"quantity must be displacement, velocity or acceleration, got {quantity!r}"
        )
    k = QUANTITIES[quantity]
    n_hits = check_int("n_hits", n_hits, lo=1, hi=10_000)
    fs, n_t = record_length(fs, duration)
    width = check_positive("pulse_width", pulse_width)
    pre = check_nonnegative("pretrigger", pretrigger)
    amp = check_positive("amplitude", amplitude)
    spread = check_real("amplitude_spread", amplitude_spread, lo=0.0, hi=0.99)
    noise = check_nonnegative("noise", noise)
    floor = check_nonnegative("noise_floor", noise_floor)
    force_noise = check_nonnegative("force_noise", force_noise)
    delay = check_positive("double_hit_delay", double_hit_delay)
    ratio = check_nonnegative("double_hit_ratio", double_hit_ratio)
    doubles = {check_int("double_hits entry", h, lo=0, hi=n_hits - 1) for h in double_hits}
    fsc = None if full_scale is None else check_positive("full_scale", full_scale)
    if outputs is None:
        outs = [Channel(o + 1, 3, quantity) for o in range(system.n_out)]
    else:
        outs = list(outputs)
        if len(outs) != system.n_out or any(
            not isinstance(c, Channel) or c.quantity != quantity for c in outs
        ):
            raise InputError(f"outputs must be {system.n_out} Channel objects measuring {quantity}")
    fch = Channel(j + 1, 3, "force") if force_channel is None else force_channel
    if not isinstance(fch, Channel) or not fch.is_force:
        raise InputError("force_channel must be a force Channel")
    rng = np.random.default_rng(seed)
    terms = _terms(system, j, k, width)
    hits = []
    for h in range(n_hits):
        a = amp * (1.0 + spread * rng.uniform(-1.0, 1.0))
        pulses = [(pre, a)]
        if h in doubles:
            pulses.append((pre + delay, ratio * a))
        f, y = _acquire(terms, pulses, n_t, fs, anti_alias)
        if noise or floor:
            rms = np.sqrt(np.mean(y**2, axis=1, keepdims=True))
            std = np.maximum(noise * rms, floor * float(np.max(rms)))
            y = y + std * rng.standard_normal(y.shape)
        if force_noise:
            f = f + force_noise * np.sqrt(np.mean(f**2)) * rng.standard_normal(n_t)
        if fsc is not None:
            y = np.clip(y, -fsc, fsc)
        hits.append(
            TimeRecords(np.vstack([f, y]), 1.0 / fs, [fch, *outs], source=f"virtual hit {h + 1}")
        )
    return tuple(hits)
