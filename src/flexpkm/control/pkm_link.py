"""One IRC controller for every configuration of the PKM link, judged in the sampled loop.

The plant set is the configurations (:func:`flexpkm.piezo.machine_link.pkm_link_family`:
joint sets, bending set, static correction).  :func:`design_pkm_link` designs the IRC
schemes on the continuous loop (the thesis's procedure: "the transfer function of the
controller obtained from the simulations was discretized") with the existing
:func:`flexpkm.control.compare_schemes`, and judges every design where it runs: in the
sampled loop (ZOH, one-sample delay, 4-pole Bessel anti-aliasing filter), with the
attenuation of each target set located on a fine grid per plant.
:func:`sample_rate_study` discretises one design at a list of sample rates and says at
which rate the sampled loop delivers the design's attenuation.

Why the thesis's set-up cannot damp its bending set: at 4 kHz the set (~1.3 kHz) is at
0.65 of the Nyquist frequency, where the zero-order hold (half a sample) and the
one-sample computation delay cost ``360 f 1.5 / fs`` ~ 178 deg of phase, and the 2.5 kHz
Bessel filter another ~64 deg; a collocated IRC loop relies on the plant's phase staying
within (-180, 0) deg.

This module is the temporary home of the PKM-link design: the robust-control rework of
issue 10 (uncertainty sets, sampled-loop tuning) replaces :func:`design_pkm_link`'s call of
``compare_schemes`` by its own API; the plant family and the sampled-loop judgement stay.

References
----------
Thesis section 5.4.2, Figs 5.14-5.15, Table 5.2; Franklin, Powell, Workman (1998) ch. 6.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_choice, check_int, readonly
from flexpkm.control.discrete import (
    DiscreteController,
    bessel_filter,
    check_fs_hz,
    discrete_loop,
    discretise,
)
from flexpkm.control.irc import SCHEMES, IRCController
from flexpkm.control.runtime.loop import sampled_loop
from flexpkm.control.study import ControlStudy, EvaluationOptions, compare_schemes
from flexpkm.control.tuning import TuningOptions, check_target_modes, tune_irc, tune_shift_gain
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = [
    "PKMLinkDesign",
    "SampleRateStudy",
    "design_pkm_link",
    "hold_delay_phase_deg",
    "sample_rate_study",
    "sampled_attenuation_db",
]

Array = NDArray[np.float64]

#: Band around a target mode searched for its open- and closed-loop peak [x omega_r].
_BAND = (0.85, 1.15)
_N_GRID = 1500


def hold_delay_phase_deg(freq_hz: ArrayLike, fs_hz: float, delay_samples: int = 1) -> Array:
    """Phase lag of the zero-order hold and the computation delay [deg]: ``360 f (D + 1/2)/fs``.

    References
    ----------
    Franklin, Powell, Workman (1998) section 6.2 (the hold's half-sample delay).
    """
    f = check_array("freq_hz", freq_hz, lo=0.0)
    fs = check_fs_hz(fs_hz)
    nd = check_int("delay_samples", delay_samples, lo=0, hi=20)
    return readonly(360.0 * f * (nd + 0.5) / fs)


def sampled_attenuation_db(
    dctrl: DiscreteController,
    family: ModalFamily,
    target_modes: Sequence[int],
    *,
    delay_samples: int = 1,
    aa_cutoff_hz: float | None = 2500.0,
) -> tuple[Array, NDArray[np.bool_]]:
    """Attenuation of each target mode in the sampled loop, per plant, and stability.

    The attenuation is ``20 log10(max |y/d|_open / max |y/d|_closed)`` over
    ``0.85 .. 1.15 omega_r`` (below the Nyquist frequency) on a grid of 1500 points per
    plant; stability is that of :func:`flexpkm.control.discrete_loop`.  An unstable
    plant's attenuation is NaN (its frequency response is not a steady state).

    Returns
    -------
    attenuation : ndarray, shape (n_plants, n_targets)
        [dB].
    stable : ndarray of bool, shape (n_plants,)

    References
    ----------
    Thesis section 5.4.2; Franklin, Powell, Workman (1998) ch. 6.
    """
    targets = check_target_modes(target_modes, family.n_modes)
    nyq = np.pi * dctrl.fs_hz
    att = np.full((family.n_plants, len(targets)), np.nan)
    stable = np.zeros(family.n_plants, dtype=bool)
    for i in range(family.n_plants):
        dl = discrete_loop(dctrl, family, i, delay_samples=delay_samples, aa_cutoff_hz=aa_cutoff_hz)
        stable[i] = dl.stable
        if not dl.stable:
            continue
        lp = sampled_loop(dctrl, family, i, delay_samples=delay_samples, aa_cutoff_hz=aa_cutoff_hz)
        for k, t in enumerate(targets):
            wr = family.omega[i, t - 1]
            w = np.linspace(_BAND[0] * wr, _BAND[1] * wr, _N_GRID)
            w = w[w < 0.999 * nyq]
            if w.size < 2:
                continue
            op = np.max(np.abs(lp.frf(w, closed=False)))
            cl = np.max(np.abs(lp.frf(w, closed=True)))
            att[i, k] = 20.0 * np.log10(op / cl)
    return readonly(att), readonly(stable)


@dataclass(frozen=True, eq=False)
class PKMLinkDesign:
    """IRC designs on the PKM-link family, judged in the continuous and the sampled loop.

    Attributes
    ----------
    study : ControlStudy
        :func:`flexpkm.control.compare_schemes` on the family (continuous tuning).
    target_modes : tuple of int
    fs_hz, aa_cutoff_hz : float
        Sample rate and anti-aliasing cut-off of the sampled loop [Hz].
    sampled_attenuation : ndarray, shape (n_schemes, n_plants, n_targets)
        Attenuation in the sampled loop [dB] (NaN where the sampled loop is unstable).
    sampled_stable : ndarray of bool, shape (n_schemes, n_plants)
    hold_delay_deg : ndarray, shape (n_targets,)
        Hold + delay phase lag at each target mode (family mean) [deg].
    filter_deg : ndarray, shape (n_targets,)
        Phase of the anti-aliasing filter there [deg].
    warnings : tuple of str
    """

    study: ControlStudy
    target_modes: tuple[int, ...]
    fs_hz: float
    aa_cutoff_hz: float
    sampled_attenuation: Array
    sampled_stable: NDArray[np.bool_]
    hold_delay_deg: Array
    filter_deg: Array
    warnings: tuple[str, ...] = field(default=())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: per scheme the gains, continuous and sampled attenuation per plant."""
        out = []
        for s, r in enumerate(self.study.schemes):
            cont = r.frf.attenuation_db[:, [t - 1 for t in self.target_modes]]
            out.append(
                {
                    "scheme": r.controller.scheme,
                    "gains": r.controller.to_dict(),
                    "continuous_stable_for_all_plants": r.stable_for_all_plants,
                    "sampled_stable_for_all_plants": bool(np.all(self.sampled_stable[s])),
                    "continuous_attenuation_db": {
                        f"mode{t}": cont[:, k].tolist() for k, t in enumerate(self.target_modes)
                    },
                    "sampled_attenuation_db": {
                        f"mode{t}": [
                            None if np.isnan(v) else float(v)
                            for v in self.sampled_attenuation[s, :, k]
                        ]
                        for k, t in enumerate(self.target_modes)
                    },
                }
            )
        return {
            "fs_hz": self.fs_hz,
            "aa_cutoff_hz": self.aa_cutoff_hz,
            "target_modes": list(self.target_modes),
            "hold_delay_phase_deg": self.hold_delay_deg.tolist(),
            "aa_filter_phase_deg": self.filter_deg.tolist(),
            "schemes": out,
            "warnings": list(self.warnings),
        }


def _filter_phase(freq_hz: Array, aa_cutoff_hz: float | None) -> Array:
    if aa_cutoff_hz is None:
        return readonly(np.zeros_like(freq_hz))
    b, a = bessel_filter(4, aa_cutoff_hz)
    _, h = sig.freqs(b, a, worN=2 * np.pi * freq_hz)
    return readonly(np.angle(h, deg=True))


def design_pkm_link(
    family: ModalFamily,
    *,
    schemes: Sequence[str] = SCHEMES,
    target_modes: Sequence[int] = (3,),
    fs_hz: float = 4000.0,
    aa_cutoff_hz: float | None = 2500.0,
    delay_samples: int = 1,
    controller: IRCController | None = None,
) -> PKMLinkDesign:
    """Design the IRC schemes on the PKM-link family and judge them in the sampled loop.

    Parameters
    ----------
    family : ModalFamily
        E.g. ``pkm_link_family(model, TABLE_5_2).family`` (mode 3 = the bending set).
    schemes : sequence of str
        IRC schemes (the modified one is the thesis's).
    target_modes : sequence of int
        1-based target modes (thesis: the bending set, mode 3).
    fs_hz : float
        Sample rate [Hz] (thesis: 4 kHz).
    aa_cutoff_hz : float or None
        Cut-off of the 4-pole Bessel filter [Hz] (thesis: 2.5 kHz).
    delay_samples : int
        Computation delay [samples].
    controller : IRCController, optional
        A standard (k, p, delta) to use instead of tuning (the default tunes them on the
        continuous loop, :func:`flexpkm.control.tune_irc`; the shift gain K is half the
        continuous stable range of the resonance-shifted scheme for the family).

    Returns
    -------
    PKMLinkDesign

    References
    ----------
    Thesis section 5.4.2, Figs 5.14-5.15.
    """
    if not isinstance(family, ModalFamily):
        raise InputError(f"family must be a ModalFamily, got {type(family).__name__}")
    fs = check_fs_hz(fs_hz)
    targets = check_target_modes(target_modes, family.n_modes)
    # the continuous design: (k, p, delta) tuned on the continuous loop, K half the
    # continuous stable range of the resonance-shifted scheme
    base = tune_irc(family, targets, options=TuningOptions(fs_hz=None)).controller
    if controller is not None:
        if not isinstance(controller, IRCController):
            raise InputError(
                f"controller must be an IRCController, got {type(controller).__name__}"
            )
        base = controller.with_(scheme="standard-irc", shift_gain=0.0)
    shift = tune_shift_gain(base, family, "resonance-shifted-irc").shift_gain
    study = compare_schemes(
        family,
        list(schemes),
        target_modes=targets,
        fs_hz=fs,
        evaluation=EvaluationOptions(
            fmax_hz=1.5 * float(family.omega[:, max(targets) - 1].max()) / (2 * np.pi),
            delay_samples=delay_samples,
            aa_cutoff_hz=aa_cutoff_hz,
        ),
        controller=base,
        shift_gain=shift,
    )
    atts, stabs = [], []
    for r in study.schemes:
        a, s = sampled_attenuation_db(
            r.discrete, family, targets, delay_samples=delay_samples, aa_cutoff_hz=aa_cutoff_hz
        )
        atts.append(a)
        stabs.append(s)
    f_t = np.array([float(family.omega[:, t - 1].mean()) / (2 * np.pi) for t in targets])
    hd = hold_delay_phase_deg(f_t, fs, delay_samples)
    warnings = [w for r in study.schemes for w in r.warnings]
    for r, s in zip(study.schemes, stabs, strict=True):
        if not np.all(s):
            warnings.append(
                f"{r.controller.scheme}: the sampled loop at {fs:g} Hz is UNSTABLE for "
                f"{int(np.sum(~s))} of {family.n_plants} configurations although the "
                "continuous loop is stable"
            )
    return PKMLinkDesign(
        study=study,
        target_modes=targets,
        fs_hz=fs,
        aa_cutoff_hz=float("nan") if aa_cutoff_hz is None else float(aa_cutoff_hz),
        sampled_attenuation=readonly(np.stack(atts)),
        sampled_stable=readonly(np.stack(stabs)),
        hold_delay_deg=hd,
        filter_deg=_filter_phase(f_t, aa_cutoff_hz),
        warnings=tuple(warnings),
    )


@dataclass(frozen=True, eq=False)
class SampleRateStudy:
    """One continuous design discretised at several sample rates.

    Attributes
    ----------
    controller : IRCController
        The design (tuned on the continuous loop at the family).
    target_mode : int
    fs_hz : ndarray, shape (n_rates,)
    aa_cutoff_hz : ndarray, shape (n_rates,)
        The anti-aliasing cut-off used at each rate [Hz].
    aa_rule : str
        ``"fixed"`` (the thesis's 2.5 kHz at every rate) or ``"scaled"`` (0.625 fs, the
        thesis's ratio of cut-off to rate).
    continuous_attenuation : ndarray, shape (n_plants,)
        The design's attenuation of the target in the continuous loop [dB].
    sampled_attenuation : ndarray, shape (n_rates, n_plants)
        In the sampled loop [dB] (NaN: unstable).
    stable : ndarray of bool, shape (n_rates, n_plants)
    hold_delay_deg, filter_deg : ndarray, shape (n_rates,)
        Phase lags at the target (family mean) [deg].
    lowest_working_fs_hz : float or None
        The lowest rate at which the sampled loop is stable for every plant and its
        worst-case attenuation reaches 90 % of the continuous one (in dB); None if none.
    """

    controller: IRCController
    target_mode: int
    fs_hz: Array
    aa_cutoff_hz: Array
    aa_rule: str
    continuous_attenuation: Array
    sampled_attenuation: Array
    stable: NDArray[np.bool_]
    hold_delay_deg: Array
    filter_deg: Array
    lowest_working_fs_hz: float | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready table."""
        worst = [
            None if not np.all(self.stable[k]) else float(np.min(self.sampled_attenuation[k]))
            for k in range(self.fs_hz.size)
        ]
        return {
            "controller": {"scheme": self.controller.scheme, **self.controller.to_dict()},
            "target_mode": self.target_mode,
            "aa_rule": self.aa_rule,
            "continuous_worst_attenuation_db": float(np.min(self.continuous_attenuation)),
            "rates": [
                {
                    "fs_hz": float(self.fs_hz[k]),
                    "aa_cutoff_hz": float(self.aa_cutoff_hz[k]),
                    "stable_for_all_plants": bool(np.all(self.stable[k])),
                    "worst_sampled_attenuation_db": worst[k],
                    "hold_delay_phase_deg": float(self.hold_delay_deg[k]),
                    "aa_filter_phase_deg": float(self.filter_deg[k]),
                }
                for k in range(self.fs_hz.size)
            ],
            "lowest_working_fs_hz": self.lowest_working_fs_hz,
        }


def sample_rate_study(
    design: PKMLinkDesign,
    fs_values: Sequence[float],
    *,
    scheme: str = "modified-irc",
    aa_rule: str = "scaled",
    delay_samples: int = 1,
) -> SampleRateStudy:
    """Discretise one design of ``design`` at each rate and judge the sampled loop.

    Parameters
    ----------
    design : PKMLinkDesign
        Its ``scheme`` result gives the continuous controller; its first target mode is
        the one judged.
    fs_values : sequence of float
        Sample rates [Hz], ascending.
    scheme : str
        Which of the design's schemes.
    aa_rule : {"scaled", "fixed"}
        Anti-aliasing cut-off 0.625 fs (the thesis's ratio 2.5/4) or the thesis's 2.5 kHz.
    delay_samples : int
        Computation delay [samples].

    References
    ----------
    Thesis section 5.4.2; Franklin, Powell, Workman (1998) ch. 6.
    """
    if not isinstance(design, PKMLinkDesign):
        raise InputError(f"design must be a PKMLinkDesign, got {type(design).__name__}")
    rule = check_choice("aa_rule", aa_rule, ("scaled", "fixed"))
    rates = check_array("fs_values", fs_values, ndim=1, lo=0.0, lo_open=True)
    if rates.size == 0 or np.any(np.diff(rates) <= 0):
        raise InputError("fs_values must hold at least one rate, strictly ascending")
    res = design.study.scheme(scheme)
    ctrl = res.controller
    fam = design.study.family
    t = design.target_modes[0]
    cont = np.asarray(res.frf.attenuation_db[:, t - 1])
    f_t = float(fam.omega[:, t - 1].mean()) / (2 * np.pi)
    cut = np.array([0.625 * fs if rule == "scaled" else 2500.0 for fs in rates])
    att = np.full((rates.size, fam.n_plants), np.nan)
    stab = np.zeros((rates.size, fam.n_plants), dtype=bool)
    lowest = None
    for q, fs in enumerate(rates):
        check_fs_hz(fs, "fs_values[i]")
        dctrl = discretise(ctrl, float(fs), "prewarp", prewarp_hz=min(f_t, 0.45 * fs))
        a, s = sampled_attenuation_db(
            dctrl, fam, (t,), delay_samples=delay_samples, aa_cutoff_hz=float(cut[q])
        )
        att[q], stab[q] = a[:, 0], s
        if lowest is None and np.all(s) and np.min(a) >= 0.9 * np.min(cont):
            lowest = float(fs)
    return SampleRateStudy(
        controller=ctrl,
        target_mode=t,
        fs_hz=readonly(rates),
        aa_cutoff_hz=readonly(cut),
        aa_rule=rule,
        continuous_attenuation=readonly(cont),
        sampled_attenuation=readonly(att),
        stable=readonly(stab),
        hold_delay_deg=readonly(
            np.array([float(hold_delay_phase_deg([f_t], fs, delay_samples)[0]) for fs in rates])
        ),
        filter_deg=readonly(np.array([float(_filter_phase(np.array([f_t]), c)[0]) for c in cut])),
        lowest_working_fs_hz=lowest,
    )
