"""The sampled loop the real-time runtime runs, and its Python simulation.

:func:`sampled_loop` fixes everything the C program needs: the exact zero-order-hold
discretisation of one plant of a :class:`~flexpkm.systems.ModalFamily` together with the
anti-aliasing Bessel filter on its sensor (state space in fixed arrays), the discrete
controller, the computation delay and the rate.  :func:`simulate` runs the same recursion
sample by sample in Python (the reference of the C program); :meth:`SampledLoop.frf`
gives its exact frequency responses (open and closed loop).

One sample ``k`` (the model of :func:`flexpkm.control.discrete_loop`)::

    y_k = Cy x_k,   m_k = Cm x_k,   u_k = K(m_k),   v_k = d_k + u_{k-D},
    x_{k+1} = Ad x_k + Bd v_k

References
----------
Thesis section 5.4.2 (4 kHz LabVIEW RT loop, 4-pole Bessel anti-aliasing at 2.5 kHz);
G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*, 3rd ed.,
Addison-Wesley 1998, section 6.2 (ZOH equivalent, eq. 6.12); R. E. Kalman, Y. C. Ho,
K. S. Narendra, "Controllability of linear dynamical systems", Contrib. Diff. Eq. 1
(1963) 189-213 (pathological sampling).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, readonly
from flexpkm.control.discrete import DiscreteController, bessel_filter, check_fs_hz
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = ["SampledLoop", "sampled_loop", "simulate"]

Array = NDArray[np.float64]

#: A mode whose damped frequency times the sample period is within this of a multiple of
#: pi is sampled pathologically: the ZOH-sampled plant loses its controllability.
_PATHOLOGICAL_TOL = 1e-6


@dataclass(frozen=True, eq=False)
class SampledLoop:
    """One plant and one discrete controller at one sample rate.

    Attributes
    ----------
    Ad : ndarray, shape (nx, nx)
        ZOH transition matrix of plant + filter.
    Bd : ndarray, shape (nx,)
        ZOH input vector (actuator voltage [V]).
    Cm : ndarray, shape (nx,)
        Measured output (after the anti-aliasing filter) [V].
    Cy : ndarray, shape (nx,)
        Plant output (sensor voltage) [V].
    controller : DiscreteController
        ``u = -K_d(z) m`` (sections of :func:`flexpkm.control.export.c_header`).
    delay_samples : int
        Computation delay D [samples].
    fs_hz : float
        Sample rate [Hz].
    aa_order : int
        Order of the Bessel anti-aliasing filter (0: none).
    aa_cutoff_hz : float
        Its cut-off [Hz] (NaN: none).
    plant_name : str
    """

    Ad: Array
    Bd: Array
    Cm: Array
    Cy: Array
    controller: DiscreteController
    delay_samples: int
    fs_hz: float
    aa_order: int
    aa_cutoff_hz: float
    plant_name: str = ""

    @property
    def n_states(self) -> int:
        """States of plant + filter."""
        return int(self.Ad.shape[0])

    def frf(self, omega: ArrayLike, *, closed: bool = True) -> NDArray[np.complex128]:
        """``y/d`` at ``z = exp(i w / fs)`` [V/V], shape ``(n_freq,)``.

        Open loop (``closed=False``): ``Cy (zI - Ad)^-1 Bd``; closed loop: divided by
        ``1 + K_d(z) z^-D G_m(z)`` with ``G_m = Cm (zI - Ad)^-1 Bd``.

        References
        ----------
        Franklin, Powell, Workman (1998), ch. 6.
        """
        w = check_array("omega", omega, ndim=1)
        z = np.exp(1j * w / self.fs_hz)
        n = self.n_states
        out = np.empty(w.size, dtype=complex)
        kd = -self.controller.frf(w)  # K_d(e^{iwT}) (the controller's u/m is -K_d)
        for j, zj in enumerate(z):
            x = np.linalg.solve(zj * np.eye(n) - self.Ad, self.Bd)
            gy, gm = self.Cy @ x, self.Cm @ x
            out[j] = gy if not closed else gy / (1.0 + kd[j] * zj ** (-self.delay_samples) * gm)
        return readonly(out)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no matrices)."""
        return {
            "plant": self.plant_name,
            "fs_hz": self.fs_hz,
            "n_states": self.n_states,
            "delay_samples": self.delay_samples,
            "aa_order": self.aa_order,
            "aa_cutoff_hz": None if np.isnan(self.aa_cutoff_hz) else self.aa_cutoff_hz,
            "controller_sections": int(self.controller.sos().shape[0]),
        }


def sampled_loop(
    controller: DiscreteController,
    family: ModalFamily,
    i: int | None = None,
    *,
    delay_samples: int = 1,
    aa_order: int = 4,
    aa_cutoff_hz: float | None = 2500.0,
) -> SampledLoop:
    """The sampled loop of plant ``i`` of ``family`` under ``controller``.

    Parameters
    ----------
    controller : DiscreteController
        From :func:`flexpkm.control.discretise`; its ``fs_hz`` is the loop's rate.
    family : ModalFamily
        Plant family; plant ``i`` (default the nominal) in the block-diagonal modal form
        :meth:`~flexpkm.systems.ModalFamily.state_space`.
    delay_samples : int
        Computation delay [samples] (thesis target: one).
    aa_order, aa_cutoff_hz : int, float or None
        Bessel anti-aliasing filter on the sensor (``None``: none).

    Returns
    -------
    SampledLoop

    Raises
    ------
    InputError
        A mode sampled pathologically (its damped frequency a multiple of the Nyquist
        frequency: the sampled plant is not controllable), a non-finite discretisation, a
        sample rate out of range.

    References
    ----------
    Franklin, Powell, Workman (1998), eq. (6.12): ``[[Ad, Bd], [0, 1]] = expm([[A, B], [0,
    0]] T)``; Kalman, Ho, Narendra (1963).
    """
    if not isinstance(controller, DiscreteController):
        raise InputError(
            f"controller must be a DiscreteController, got {type(controller).__name__}"
        )
    if not isinstance(family, ModalFamily):
        raise InputError(f"family must be a ModalFamily, got {type(family).__name__}")
    fs = check_fs_hz(controller.fs_hz, "controller.fs_hz")
    idx = family.nominal if i is None else check_int("i", i, lo=0, hi=family.n_plants - 1)
    nd = check_int("delay_samples", delay_samples, lo=0, hi=20)
    T = 1.0 / fs
    wd = family.omega[idx] * np.sqrt(1.0 - family.zeta**2)
    ratio = wd * T / np.pi
    bad = np.flatnonzero(np.abs(ratio - np.round(ratio)) < _PATHOLOGICAL_TOL)
    if bad.size:
        r = int(bad[0])
        raise InputError(
            f"fs_hz = {fs:g}: mode {r + 1} ({wd[r] / (2 * np.pi):.6g} Hz damped) is a multiple "
            "of the Nyquist frequency, where the sampled plant loses its controllability "
            "(pathological sampling); choose another sample rate"
        )
    ss = family.state_space(idx)
    a, b, c = ss.A, ss.B, ss.C
    ng = a.shape[0]
    if aa_cutoff_hz is not None and aa_order > 0:
        bf, af = bessel_filter(aa_order, aa_cutoff_hz)
        af_, bf_, cf_, df_ = sig.tf2ss(bf, af)
        nf = af_.shape[0]
        a = np.block([[a, np.zeros((ng, nf))], [bf_ @ c, af_]])
        b = np.vstack([b, np.zeros((nf, 1))])
        cm = np.hstack([df_ @ c, cf_])
        order, cutoff = int(aa_order), float(aa_cutoff_hz)
    else:
        cm, order, cutoff = c, 0, float("nan")
    cy = np.hstack([c, np.zeros((1, a.shape[0] - ng))])
    n = a.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = a * T
    aug[:n, n:] = b * T
    e = sla.expm(aug)
    ad, bd = e[:n, :n], e[:n, n]
    if not (np.all(np.isfinite(ad)) and np.all(np.isfinite(bd))):
        raise InputError(f"fs_hz = {fs:g}: the zero-order-hold discretisation is not finite")
    return SampledLoop(
        Ad=readonly(np.array(ad)),
        Bd=readonly(np.array(bd)),
        Cm=readonly(np.array(cm[0], dtype=float)),
        Cy=readonly(np.array(cy[0], dtype=float)),
        controller=controller,
        delay_samples=nd,
        fs_hz=fs,
        aa_order=order,
        aa_cutoff_hz=cutoff,
        plant_name=f"{family.name} [{idx}]",
    )


def simulate(loop: SampledLoop, d: ArrayLike, *, closed: bool = True) -> tuple[Array, Array]:
    """Run the loop sample by sample in Python: the reference of the C program.

    Parameters
    ----------
    loop : SampledLoop
    d : array_like, shape (n_steps,)
        Disturbance at the actuator [V], one value per sample.
    closed : bool
        False: open loop (``u = 0``).

    Returns
    -------
    y, u : ndarray, shape (n_steps,)
        Plant output and controller output [V] at every sample.

    References
    ----------
    Thesis section 5.4.2; the recursion of the module docstring.
    """
    if not isinstance(loop, SampledLoop):
        raise InputError(f"loop must be a SampledLoop, got {type(loop).__name__}")
    dist = check_array("d", d, ndim=1)
    sos = loop.controller.sos()
    ns = sos.shape[0]
    zc = np.zeros((ns, 2))
    x = np.zeros(loop.n_states)
    line = [0.0] * max(loop.delay_samples, 1)
    head = 0
    ad, bd, cm, cy = loop.Ad, loop.Bd, loop.Cm, loop.Cy
    y = np.empty(dist.size)
    u = np.empty(dist.size)
    for k in range(dist.size):
        y[k] = cy @ x
        uk = 0.0
        if closed:
            s = float(cm @ x)
            for q in range(ns):  # transposed direct form II, as the C header
                c = sos[q]
                out = c[0] * s + zc[q, 0]
                zc[q, 0] = c[1] * s - c[4] * out + zc[q, 1]
                zc[q, 1] = c[2] * s - c[5] * out
                s = out
            uk = s
        u[k] = uk
        if loop.delay_samples > 0:
            v = dist[k] + line[head]
            line[head] = uk
            head = (head + 1) % loop.delay_samples
        else:
            v = dist[k] + uk
        x = ad @ x + bd * v
    return readonly(y), readonly(u)
