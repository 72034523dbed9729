"""The sampled loop the real-time runtime runs, and its Python simulation.

:func:`sampled_loop` fixes everything the C program needs: the exact zero-order-hold
discretisation of one plant of a :class:`~flexpkm.systems.ModalFamily` together with the
anti-aliasing Bessel filter on its sensor (state space in fixed arrays), the discrete
controller, the computation delay and the rate.  :func:`simulate` runs the same recursion
sample by sample in Python (the reference of the C program); :meth:`LoopRealisation.frf`
gives its exact frequency responses (open and closed loop).

One sample ``k`` (the model of :func:`flexpkm.control.discrete_loop`)::

    v_k = d_k + u_{k-D},   m_k = Cm x_k + Dm v_k,   u_k = K(m_k),
    y_k = Cy x_k + Dy v_k,   x_{k+1} = Ad x_k + Bd v_k

(with ``D = 0``: ``v_k = d_k + u_k`` and ``Dm = 0``).  The plant is the one
discretisation of :mod:`flexpkm.control.sampled` in real modal form.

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
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, readonly
from flexpkm.control.discrete import DiscreteController, check_fs_hz
from flexpkm.control.sampled import SampledLoop as ControlLoop
from flexpkm.control.sampled import check_sampling, sample_plants
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = ["LoopRealisation", "sampled_loop", "simulate"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class LoopRealisation:
    """One plant and one discrete controller at one sample rate, in fixed arrays.

    (The loop's *specification* — rate, delay, filter — is
    :class:`flexpkm.control.SampledLoop`; this is its realisation for one plant, what the
    C program runs.)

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
    Dm, Dy : float
        Feed-through of the actuator voltage into the measured and the plant output [V/V]
        (the plant's static correction; ``Dm`` is zero behind a filter).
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
    Dm: float = 0.0
    Dy: float = 0.0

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
            gy, gm = self.Cy @ x + self.Dy, self.Cm @ x + self.Dm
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
) -> LoopRealisation:
    """The sampled loop of plant ``i`` of ``family`` under ``controller``.

    The plant is :func:`flexpkm.control.sampled.sample_plants`'s exact partial-fraction
    ZOH equivalent (with the filter and the plant's feed-through), in its real modal form
    (:meth:`~flexpkm.control.sampled.SampledPlants.real_realisation`): the loop the
    robust design is judged on, in fixed real arrays for the C program.

    Parameters
    ----------
    controller : DiscreteController
        From :func:`flexpkm.control.discretise`; its ``fs_hz`` is the loop's rate.
    family : ModalFamily
        Plant family; plant ``i`` (default the nominal).
    delay_samples : int
        Computation delay [samples] (thesis target: one).
    aa_order, aa_cutoff_hz : int, float or None
        Bessel anti-aliasing filter on the sensor (``None`` or order 0: none).

    Returns
    -------
    LoopRealisation

    Raises
    ------
    InputError
        A mode sampled pathologically (:func:`flexpkm.control.sampled.check_sampling`), a
        non-finite discretisation, a sample rate out of range, a feed-through into the
        measured output without a computation delay (an algebraic loop).

    References
    ----------
    Franklin, Powell, Workman (1998), section 6.2; Kalman, Ho, Narendra (1963).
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
    one = ModalFamily(
        family.omega[idx : idx + 1],
        family.residues[idx : idx + 1],
        family.zeta[idx : idx + 1],
        feedthrough=family.feedthrough[idx : idx + 1],
        name=family.name,
    )
    check_sampling(one, fs)
    cutoff = None if aa_cutoff_hz is None or aa_order <= 0 else float(aa_cutoff_hz)
    cfg = ControlLoop(
        fs_hz=fs,
        delay_samples=nd,
        aa_order=aa_order if cutoff is not None else 4,
        aa_cutoff_hz=cutoff,
    )
    ad, bd, cm, cy, dm, dy = sample_plants(one, cfg).real_realisation(0)
    if not all(np.all(np.isfinite(a)) for a in (ad, bd, cm, cy)):
        raise InputError(f"fs_hz = {fs:g}: the zero-order-hold discretisation is not finite")
    if nd == 0 and dm != 0.0:
        raise InputError(
            "delay_samples = 0 with a feed-through into the measured output is an algebraic "
            "loop; use an anti-aliasing filter or a computation delay"
        )
    return LoopRealisation(
        Ad=ad,
        Bd=bd,
        Cm=cm,
        Cy=cy,
        controller=controller,
        delay_samples=nd,
        fs_hz=fs,
        aa_order=int(aa_order) if cutoff is not None else 0,
        aa_cutoff_hz=float("nan") if cutoff is None else cutoff,
        plant_name=f"{family.name} [{idx}]",
        Dm=dm,
        Dy=dy,
    )


def simulate(loop: LoopRealisation, d: ArrayLike, *, closed: bool = True) -> tuple[Array, Array]:
    """Run the loop sample by sample in Python: the reference of the C program.

    Parameters
    ----------
    loop : LoopRealisation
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
    if not isinstance(loop, LoopRealisation):
        raise InputError(f"loop must be a LoopRealisation, got {type(loop).__name__}")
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
    dm, dy = loop.Dm, loop.Dy
    for k in range(dist.size):
        # the order of the C step (flexpkm_rt.c): v first (it does not depend on u_k when
        # there is a delay), then the controller, the output and the update
        v = dist[k] + line[head] if loop.delay_samples > 0 else 0.0
        uk = 0.0
        if closed:
            s = float(cm @ x) + dm * v
            for q in range(ns):  # transposed direct form II, as the C header
                c = sos[q]
                out = c[0] * s + zc[q, 0]
                zc[q, 0] = c[1] * s - c[4] * out + zc[q, 1]
                zc[q, 1] = c[2] * s - c[5] * out
                s = out
            uk = s
        u[k] = uk
        if loop.delay_samples > 0:
            line[head] = uk
            head = (head + 1) % loop.delay_samples
        else:
            v = dist[k] + uk
        y[k] = float(cy @ x) + dy * v
        x = ad @ x + bd * v
    return readonly(y), readonly(u)
