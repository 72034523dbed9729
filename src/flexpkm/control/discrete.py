"""Discretisation of the IRC controllers for a real-time target (thesis section 5.4.2).

The sampled loop model: the controller ``K_d(z)`` runs at ``fs`` (default 4 kHz), its output
is applied one sample later (computation delay) through a zero-order hold (DAC), and the
sensor passes a 4-pole Bessel anti-aliasing filter (2.5 kHz) before the ADC.  The plant
(and the filter) are discretised exactly for the ZOH (step-invariant); the disturbance is
produced by the same DAC.

References
----------
Thesis section 5.4.2 (LabVIEW RT target at 4 kHz, NI SCXI 1531 with a 4-pole Bessel
filter of 2.5 kHz cut-off).
G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*, 3rd ed.,
Addison-Wesley 1998, ch. 6 (ZOH equivalent, Tustin with prewarping).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import (
    check_array,
    check_choice,
    check_int,
    check_positive,
    check_real,
    readonly,
)
from flexpkm.control.irc import IRCController
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = [
    "MAX_FS_HZ",
    "METHODS",
    "DiscreteController",
    "DiscreteLoop",
    "bessel_filter",
    "check_fs_hz",
    "discrete_loop",
    "discretise",
    "sample_rate_warnings",
]

METHODS = ("zoh", "tustin", "prewarp")

#: Highest controller sample rate accepted [Hz].  A lightly damped mode's sampled pole
#: ``exp((-zeta omega + i omega_d) T)`` lies ``~ zeta omega T`` inside the unit circle (2e-7
#: for 200 rad/s, zeta = 1 % at 10 MHz): far above this rate the stability margin of the
#: sampled loop and the Tustin warping ``tan(omega T / 2)`` approach double-precision
#: round-off, and (at 1e300 Hz) the discretisation overflows.  Real targets run at a few
#: kHz (thesis: 4 kHz).
MAX_FS_HZ = 1.0e7


def check_fs_hz(fs_hz: Any, name: str = "fs_hz") -> float:
    """Check a sample rate: a finite number in ``(0, MAX_FS_HZ]`` [Hz]; return it as float."""
    fs = check_real(name, fs_hz, lo=0.0, lo_open=True)
    if fs > MAX_FS_HZ:
        raise InputError(
            f"{name} must be <= {MAX_FS_HZ:g} Hz (above it the sampled loop's stability test "
            f"approaches round-off; real targets run at a few kHz), got {fs:g}"
        )
    return fs


def bessel_filter(order: int = 4, cutoff_hz: float = 2500.0) -> tuple[NDArray[Any], NDArray[Any]]:
    """Analog Bessel low-pass ``(b, a)`` with -3 dB at ``cutoff_hz`` (scipy ``norm='mag'``).

    References
    ----------
    Thesis section 5.4.2 ("4-pole low-pass Bessel filter of 2.5 kHz cut-off").
    """
    n = check_int("order", order, lo=1, hi=10)
    fc = check_positive("cutoff_hz", cutoff_hz)
    b, a = sig.bessel(n, 2 * np.pi * fc, btype="low", analog=True, norm="mag")
    return readonly(np.asarray(b, float)), readonly(np.asarray(a, float))


def sample_rate_warnings(fs_hz: float, family: ModalFamily, target_modes: ArrayLike) -> list[str]:
    """Validate ``fs`` against the targeted modes; return warnings.

    Raises
    ------
    InputError
        If ``fs_hz <= 2 f_max`` with ``f_max`` the highest targeted natural frequency of
        the family (Nyquist).

    Returns
    -------
    list of str
        A warning when ``fs < 10 f_max`` (phase loss of the delay and ZOH then matters).
    """
    fs = check_fs_hz(fs_hz)
    modes = [int(m) - 1 for m in np.atleast_1d(np.asarray(target_modes))]
    f_max = float(np.max(family.omega[:, modes])) / (2 * np.pi)
    if fs <= 2 * f_max:
        raise InputError(
            f"fs_hz must be > 2 x the highest targeted mode ({2 * f_max:.1f} Hz), got {fs:g}"
        )
    if fs < 10 * f_max:
        return [
            f"fs_hz = {fs:g} is below 10 x the highest targeted mode ({f_max:.1f} Hz): "
            "expect phase loss from the ZOH and the one-sample delay"
        ]
    return []


@dataclass(frozen=True)
class DiscreteController:
    """A discrete controller ``u = -K_d(z) y`` (i.e. ``b/a`` is ``-K_fb``'s negative).

    Attributes
    ----------
    b, a : ndarray
        Numerator and denominator of ``U(z)/Y(z) = -K_d(z)`` in powers of ``z^-1``.
    fs_hz : float
        Sample rate [Hz].
    method : str
        ``"zoh"``, ``"tustin"`` or ``"prewarp"``.
    prewarp_hz : float
        Prewarping frequency [Hz] (NaN unless ``method == "prewarp"``).
    scheme : str

    References
    ----------
    Thesis section 5.4.2.
    """

    b: NDArray[np.float64]
    a: NDArray[np.float64]
    fs_hz: float
    method: str
    prewarp_hz: float = float("nan")
    scheme: str = ""
    warnings: tuple[str, ...] = field(default=())

    def frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``-K_d(e^{i w T})`` at ``omega`` [rad/s], shape ``(n_freq,)``."""
        w = check_array("omega", omega, ndim=1)
        _, h = sig.freqz(self.b, self.a, worN=w / self.fs_hz)
        return readonly(np.asarray(h))

    def sos(self) -> NDArray[np.float64]:
        """Second-order sections ``(n_sections, 6)`` of ``-K_d(z)`` (scipy ``tf2sos``).

        A fresh writable array (``scipy.signal.sosfilt`` rejects read-only ones).
        """
        return np.array(np.atleast_2d(sig.tf2sos(self.b, self.a)), dtype=float)

    def state_space(self) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any]]:
        """Discrete ``(A, B, C, D)`` of ``u = -K_d y``.

        First order (every IRC): ``x[n+1] = -a1 x[n] + y[n]``, ``u = (b1 - a1 b0) x + b0 y``
        (exact for any coefficients, also a zero or tiny numerator, which
        ``scipy.signal.tf2ss`` would strip with a warning); higher orders via ``tf2ss``.
        """
        b, a = np.asarray(self.b, float), np.asarray(self.a, float)
        if a.size == 2 and b.size <= 2:
            b0 = float(b[0])
            b1 = float(b[1]) if b.size == 2 else 0.0
            a1 = float(a[1])
            return (
                np.array([[-a1]]),
                np.array([[1.0]]),
                np.array([[b1 - a1 * b0]]),
                np.array([[b0]]),
            )
        A, B, C, D = sig.tf2ss(b, a)
        return np.atleast_2d(A), np.atleast_2d(B), np.atleast_2d(C), np.atleast_2d(D)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (what :func:`flexpkm.control.export.export_json` writes)."""
        return {
            "scheme": self.scheme,
            "fs_hz": self.fs_hz,
            "method": self.method,
            "prewarp_hz": None if np.isnan(self.prewarp_hz) else self.prewarp_hz,
            "b": self.b.tolist(),
            "a": self.a.tolist(),
            "sos": self.sos().tolist(),
            "convention": "u[k] = sosfilt(sos, y)[k]: controller output for the sensor "
            "input y (negative feedback already included)",
            "warnings": list(self.warnings),
        }


def discretise(
    controller: IRCController,
    fs_hz: float = 4000.0,
    method: str = "prewarp",
    *,
    prewarp_hz: float | None = None,
) -> DiscreteController:
    """Discretise ``-K_fb(s)`` of an IRC scheme.

    Parameters
    ----------
    controller : IRCController
    fs_hz : float
        Sample rate [Hz] (thesis: 4 kHz).
    method : {"zoh", "tustin", "prewarp"}
        Step-invariant, bilinear, or bilinear prewarped at ``prewarp_hz`` (exact response
        at that frequency).  Note that the ZOH equivalent of the controller carries the
        hold's half-sample lag (18 deg at fs/10): Tustin or prewarped Tustin is the right
        choice when the sampled loop is modelled with its own ZOH and delay.
    prewarp_hz : float, optional
        Prewarping frequency for ``"prewarp"`` [Hz], below ``fs/2``.  Default: the corner
        of the controller, ``p_eq / 2 pi`` with ``p_eq = p - k delta`` the pole of
        ``K_fb(s)`` (eq. 5.5), where the IRC acts (below and around the first mode): the
        discrete pole and the response there are then those of the continuous controller
        (to ``(p_eq T)^2``).  Prewarping far above the corner moves the discrete pole: at
        mode 3 of Table 5.1 (826 Hz, 4 kHz) ``tan(w T/2)/(w T/2) = 1.17``, i.e. the
        controller's corner near mode 1 came out 17 % off.  A corner above ``0.45 fs``
        (no realistic IRC) falls back to plain Tustin.

    References
    ----------
    Franklin, Powell, Workman (1998), sections 6.3.1-6.3.2.
    """
    fs = check_fs_hz(fs_hz)
    check_choice("method", method, METHODS)
    num, den = controller.feedback_tf()
    b_s, a_s = -np.asarray(num), np.asarray(den)
    pw = float("nan")
    if method == "zoh":
        # first order: H(s) = n1 + c/(s + a) -> n1 + c (1 - e)/a z^-1 / (1 - e z^-1), e = exp(-aT)
        T = 1.0 / fs
        n1, n0 = float(b_s[0]), float(b_s[1])
        a0 = float(a_s[1])
        c = n0 - n1 * a0
        e = float(np.exp(-a0 * T))
        gain = (1.0 - e) / a0 if a0 != 0 else T
        bz, az = np.array([n1, c * gain - n1 * e]), np.array([1.0, -e])
    else:
        fs_eff = fs
        if method == "prewarp":
            if prewarp_hz is None:
                corner = max(controller.p_eq, 0.0) / (2 * np.pi)
                pw = corner if 0.0 < corner < 0.45 * fs else float("nan")
            else:
                pw = check_positive("prewarp_hz", prewarp_hz)
                if pw >= fs / 2:
                    raise InputError(f"prewarp_hz must be < fs_hz/2 = {fs / 2:g}, got {pw:g}")
            if np.isfinite(pw):
                wp = 2 * np.pi * pw
                fs_eff = wp / (2 * np.tan(wp / (2 * fs)))
        if np.any(b_s):
            bz, az = sig.bilinear(b_s, a_s, fs=fs_eff)
        else:  # k = 0 (controller off): scipy's bilinear fails on a zero numerator
            _, az = sig.bilinear(np.array([0.0, 1.0]), a_s, fs=fs_eff)
            bz = np.zeros(len(az))
    bz, az = np.asarray(bz, float), np.asarray(az, float)
    return DiscreteController(
        b=readonly(bz / az[0]),
        a=readonly(az / az[0]),
        fs_hz=fs,
        method=method,
        prewarp_hz=pw,
        scheme=controller.scheme,
    )


@dataclass(frozen=True)
class DiscreteLoop:
    """Sampled closed loop of one plant.

    Attributes
    ----------
    A, B, C : ndarray
        Discrete closed-loop state space from the DAC disturbance to ``y`` (plant output
        at the sample instants, before the filter).
    D : float
        Its direct term (the plant's feed-through).
    poles : ndarray
        Closed-loop eigenvalues (z-plane).
    stable : bool
        ``max |pole| < 1``.
    fs_hz : float
    delay_samples : int
    aa_cutoff_hz : float
        Anti-aliasing cut-off [Hz] (NaN if none).

    References
    ----------
    Thesis section 5.4.2.
    """

    A: NDArray[np.float64]
    B: NDArray[np.float64]
    C: NDArray[np.float64]
    D: float
    poles: NDArray[np.complex128]
    stable: bool
    fs_hz: float
    delay_samples: int
    aa_cutoff_hz: float

    @property
    def spectral_radius(self) -> float:
        """``max |pole|``."""
        return float(np.max(np.abs(self.poles)))

    def frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``y/d`` at ``z = exp(i w / fs)``, shape ``(n_freq,)``."""
        w = check_array("omega", omega, ndim=1)
        z = np.exp(1j * w / self.fs_hz)
        n = self.A.shape[0]
        out = np.empty(w.shape[0], dtype=complex)
        for j, zj in enumerate(z):
            out[j] = (self.C @ np.linalg.solve(zj * np.eye(n) - self.A, self.B))[0, 0] + self.D
        return readonly(out)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "stable": self.stable,
            "spectral_radius": self.spectral_radius,
            "fs_hz": self.fs_hz,
            "delay_samples": self.delay_samples,
            "aa_cutoff_hz": None if np.isnan(self.aa_cutoff_hz) else self.aa_cutoff_hz,
        }


def zoh_plant(
    family: ModalFamily,
    i: int,
    fs_hz: float,
    *,
    aa_order: int = 4,
    aa_cutoff_hz: float | None = 2500.0,
    states: str = "blocks",
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any], float, float]:
    """ZOH-equivalent ``(Ad, Bd, Cm, Cy, Dm, Dy)`` of plant ``i`` with the AA filter.

    ``Cm, Dm`` give the filtered (measured) output, ``Cy, Dy`` the plant output (``Dy`` the
    plant's feed-through; ``Dm`` is zero behind the strictly proper filter).  ``states``
    orders the plant's states (:meth:`flexpkm.systems.ModalFamily.state_space`).
    """
    fs_hz = check_fs_hz(fs_hz)
    ss = family.state_space(i, states=states)
    A, B, C, D = ss.A, ss.B, ss.C, float(ss.D[0, 0])
    ng = A.shape[0]
    if aa_cutoff_hz is not None:
        bf, af = bessel_filter(aa_order, aa_cutoff_hz)
        Af, Bf, Cf, Df = sig.tf2ss(bf, af)
        nf = Af.shape[0]
        Ac = np.block([[A, np.zeros((ng, nf))], [Bf @ C, Af]])
        Bc = np.vstack([B, Bf * D])
        Cm = np.hstack([Df @ C, Cf])
        dm = float(Df[0, 0]) * D
    else:
        Ac, Bc, Cm, dm = A, B, C, D
    Cy = np.hstack([C, np.zeros((1, Ac.shape[0] - ng))])
    Ad, Bd, *_ = sig.cont2discrete((Ac, Bc, Cm, np.zeros((1, 1))), 1.0 / fs_hz, method="zoh")
    return np.asarray(Ad), np.asarray(Bd), np.asarray(Cm), Cy, dm, D


def assemble_loop(
    Ad: NDArray[Any],
    Bd: NDArray[Any],
    Cm: NDArray[Any],
    Cy: NDArray[Any],
    Dm: float,
    Dy: float,
    dctrl: DiscreteController,
    nd: int,
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any]]:
    """Closed-loop ``(A, B, C, D)`` from the DAC disturbance to ``y`` with ``nd`` delays.

    The plant input is ``v = d + u[n - nd]``; ``y_m = Cm x + Dm v`` feeds the controller
    ``u = C(z) y_m`` and ``y = Cy x + Dy v`` is the output.
    """
    Ak, Bk, Ck, Dk = dctrl.state_space()
    dk = float(Dk[0, 0])
    nx, nk = Ad.shape[0], Ak.shape[0]
    n = nx + nk + nd
    Acl = np.zeros((n, n))
    Bcl = np.zeros((n, 1))
    Ccl = np.zeros((1, n))
    Ccl[:, :nx] = Cy
    if nd == 0:
        # v = d + u, u = Ck xc + Dk y_m, y_m = Cm x + Dm v  =>  y_m = e (Cm x + Dm Ck xc + Dm d)
        e = 1.0 / (1.0 - Dm * dk)
        ym = np.hstack([e * Cm, e * Dm * Ck])  # on [x, xc]
        ym_d = e * Dm
        u = np.hstack([np.zeros((1, nx)), Ck]) + dk * ym
        u_d = dk * ym_d
        Acl[:nx, :nx] = Ad
        Acl[:nx] += Bd @ u
        Bcl[:nx] = Bd * (1.0 + u_d)
        Acl[nx:, :] = np.hstack([np.zeros((nk, nx)), Ak]) + Bk @ ym
        Bcl[nx:] = Bk * ym_d
        Ccl += Dy * u
        return Acl, Bcl, Ccl, np.array([[Dy * (1.0 + u_d)]])
    w_last = nx + nk + nd - 1
    Acl[:nx, :nx] = Ad
    Acl[:nx, w_last] = Bd[:, 0]
    Bcl[:nx] = Bd
    Acl[nx : nx + nk, :nx] = Bk @ Cm
    Acl[nx : nx + nk, nx : nx + nk] = Ak
    Acl[nx : nx + nk, w_last] += Bk[:, 0] * Dm
    Bcl[nx : nx + nk] = Bk * Dm
    w0 = nx + nk
    Acl[w0, :nx] = dk * Cm[0]
    Acl[w0, nx : nx + nk] = Ck[0]
    Acl[w0, w_last] += dk * Dm
    Bcl[w0, 0] = dk * Dm
    for j in range(1, nd):
        Acl[w0 + j, w0 + j - 1] = 1.0
    Ccl[0, w_last] += Dy
    return Acl, Bcl, Ccl, np.array([[Dy]])


def discrete_loop(
    dctrl: DiscreteController,
    family: ModalFamily,
    i: int | None = None,
    *,
    delay_samples: int = 1,
    aa_order: int = 4,
    aa_cutoff_hz: float | None = 2500.0,
    states: str = "blocks",
) -> DiscreteLoop:
    """Discrete closed loop: ZOH plant (+ Bessel AA filter), ``delay_samples`` delay, ``K_d``.

    Parameters
    ----------
    dctrl : DiscreteController
    family : ModalFamily
    i : int, optional
        Plant index (default nominal).
    delay_samples : int
        Computation delay (thesis target: one sample).
    aa_order, aa_cutoff_hz : int, float or None
        Anti-aliasing Bessel filter; ``None`` for none.
    states : {"blocks", "stacked"}
        State ordering of the plant (the same loop up to a permutation).

    References
    ----------
    Thesis section 5.4.2; Franklin et al. (1998) section 6.2 (ZOH equivalent).
    """
    idx = family.nominal if i is None else check_int("i", i, lo=0, hi=family.n_plants - 1)
    nd = check_int("delay_samples", delay_samples, lo=0, hi=20)
    Ad, Bd, Cm, Cy, Dm, Dy = zoh_plant(
        family, idx, dctrl.fs_hz, aa_order=aa_order, aa_cutoff_hz=aa_cutoff_hz, states=states
    )
    fc = float("nan") if aa_cutoff_hz is None else float(aa_cutoff_hz)
    Acl, Bcl, Ccl, Dcl = assemble_loop(Ad, Bd, Cm, Cy, Dm, Dy, dctrl, nd)
    poles = np.linalg.eigvals(Acl)
    return DiscreteLoop(
        A=readonly(Acl),
        B=readonly(Bcl),
        C=readonly(Ccl),
        D=float(Dcl[0, 0]),
        poles=readonly(poles),
        stable=bool(np.max(np.abs(poles)) < 1.0),
        fs_hz=dctrl.fs_hz,
        delay_samples=nd,
        aa_cutoff_hz=fc,
    )
