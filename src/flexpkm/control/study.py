"""The thesis's comparison of the three IRC schemes on one plant family, in one call.

:func:`compare_schemes` tunes the standard IRC (k, p, delta), derives the
resonance-shifted and modified schemes with the same (k, p, delta) and one shift gain K,
computes each scheme's stable gain range, closed-loop FRFs, attenuation of the target
modes, worst-case |T| and |y/d| over the family, QFT templates and bounds, and the
discrete controller at ``fs`` with its sampled loop.  The CLI ``flexpkm control`` and the
report section print exactly these numbers.

References
----------
Thesis section 5.4.1 (procedure), Figs 5.6-5.10; section 5.4.2 (discrete implementation).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import (
    check_choice,
    check_options,
    check_positive,
    check_real,
    readonly,
)
from flexpkm.control.closed_loop import ClosedLoopFRF, closed_loop_frf, default_omega
from flexpkm.control.discrete import (
    DiscreteController,
    check_fs_hz,
    check_sample_rate,
    discrete_loop,
    discretise,
)
from flexpkm.control.irc import (
    SCHEMES,
    GainRange,
    IRCController,
    closed_loop_poles,
    stable_gain_range,
)
from flexpkm.control.plants import PlantFamily
from flexpkm.control.qft import (
    QFTBounds,
    Template,
    disturbance_bounds,
    robust_stability_bounds,
    template,
)
from flexpkm.control.tuning import (
    TuningResult,
    check_target_modes,
    feedthrough_limit,
    tune_irc,
    tune_shift_gain,
)
from flexpkm.errors import InputError, StabilityError

__all__ = ["ControlStudy", "SchemeResult", "compare_schemes", "evaluate_scheme"]


@dataclass(frozen=True)
class SchemeResult:
    """Everything computed for one scheme.

    Attributes
    ----------
    controller : IRCController
    gain_range : GainRange
        Stable range of ``k`` (standard) or ``K`` (shifted schemes) over the family.
    stable_for_all_plants : bool
    frf : ClosedLoopFRF
        Over ``n_plants`` plants and ``n_freq`` frequencies.
    target_modes : tuple of int
    template : Template
        QFT plant template ``G_x + delta`` at the design frequencies.
    rs_bounds, dist_bounds : QFTBounds
        Robust-stability (``mu``) and disturbance (``delta_d``) bounds.
    nominal_loop : ndarray, shape (n_qft_freq,)
        Nominal ``L_0 = C (G_x,0 + delta)`` at the design frequencies.
    discrete : DiscreteController
    discrete_stable : ndarray of bool, shape (n_plants,)
        Sampled closed loop (ZOH, delay, Bessel AA) stable for each plant.
    discrete_max_diff_db : float
        Largest ``|20 log10 |y/d|_discrete - 20 log10 |y/d|_continuous|`` of the nominal
        plant over the band ``f <= fs/10`` [dB].
    warnings : tuple of str
    """

    controller: IRCController
    gain_range: GainRange
    stable_for_all_plants: bool
    frf: ClosedLoopFRF
    target_modes: tuple[int, ...]
    template: Template
    rs_bounds: QFTBounds
    dist_bounds: QFTBounds
    nominal_loop: NDArray[np.complex128]
    discrete: DiscreteController
    discrete_stable: NDArray[np.bool_]
    discrete_max_diff_db: float
    warnings: tuple[str, ...] = field(default=())

    def attenuation_db(self) -> dict[str, float]:
        """Worst case over the plants of each target mode's attenuation [dB]."""
        att = self.frf.attenuation_db.min(axis=0)
        return {f"mode{m}": float(att[m - 1]) for m in self.target_modes}

    def attenuation_db_nominal(self) -> dict[str, float]:
        """Nominal plant's attenuation of each target mode [dB]."""
        att = self.frf.attenuation_db[self.frf.nominal]
        return {f"mode{m}": float(att[m - 1]) for m in self.target_modes}

    def to_dict(self) -> dict[str, Any]:
        """The ``--json`` record of issue 5 item 7 (plus a few extras)."""
        return {
            "scheme": self.controller.scheme,
            "gains": self.controller.to_dict(),
            "stable_gain_range": [self.gain_range.lo, self.gain_range.hi],
            "stable_gain": self.gain_range.gain,
            "stable_for_all_plants": self.stable_for_all_plants,
            "attenuation_db": self.attenuation_db(),
            "attenuation_db_nominal": self.attenuation_db_nominal(),
            "worst_case_T_db": self.frf.worst_case_T_db().tolist(),
            "worst_case_closed_loop_db": self.frf.worst_case_closed_loop_db().tolist(),
            "freq_hz": self.frf.freq_hz.tolist(),
            "qft_violations": {
                "robust_stability": int(np.sum(self.rs_bounds.violated(self.nominal_loop))),
                "disturbance": int(np.sum(self.dist_bounds.violated(self.nominal_loop))),
                "n_freq": int(self.nominal_loop.shape[0]),
            },
            "discrete": {
                **self.discrete.to_dict(),
                "stable_for_all_plants": bool(np.all(self.discrete_stable)),
                "max_diff_db_below_fs_over_10": self.discrete_max_diff_db,
            },
            "warnings": list(self.warnings),
        }


@dataclass(frozen=True)
class ControlStudy:
    """Results of :func:`compare_schemes`.

    Attributes
    ----------
    family : PlantFamily
    tuning : TuningResult
    schemes : tuple of SchemeResult
    mu : float
        Robust-stability specification [-].
    delta_d : float
        Disturbance specification (absolute |y/d|) [-].
    """

    family: PlantFamily
    tuning: TuningResult
    schemes: tuple[SchemeResult, ...]
    mu: float
    delta_d: float

    def scheme(self, name: str) -> SchemeResult:
        """Result of scheme ``name``."""
        for s in self.schemes:
            if s.controller.scheme == name:
                return s
        raise InputError(
            f"scheme {name!r} was not computed; have {[s.controller.scheme for s in self.schemes]}"
        )

    def fraction_lower_T(self, a: str, b: str, fmax_hz: float = 1000.0) -> float:
        """Share of ``0 .. fmax_hz`` (linear in Hz) where scheme ``a`` has a lower worst-case
        ``|T|`` than scheme ``b`` (thesis Fig. 5.9: modified below resonance-shifted "for
        almost the entire frequency range")."""
        fa, fb = self.scheme(a).frf, self.scheme(b).frf
        f = np.linspace(float(fa.freq_hz[0]), check_positive("fmax_hz", fmax_hz), 4000)
        ta = np.interp(f, fa.freq_hz, fa.worst_case_T_db())
        tb = np.interp(f, fb.freq_hz, fb.worst_case_T_db())
        return float(np.mean(ta < tb))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: family, tuning and one record per scheme."""
        return {
            "family": self.family.to_dict(),
            "tuning": self.tuning.to_dict(),
            "mu": self.mu,
            "delta_d": self.delta_d,
            "schemes": [s.to_dict() for s in self.schemes],
        }

    def plot(self, fig: Any = None) -> Any:
        """Nichols chart with templates and bounds, closed-loop FRFs, worst-case |T|, |y/d|."""
        from flexpkm.control._plot import plot_study

        return plot_study(self, fig)


#: Largest robust-stability bound ``mu`` on |T| accepted: 1e3 (60 dB) is no constraint
#: at all (the thesis uses 1.2, i.e. 1.6 dB); far above it ``mu**2`` in the QFT bounds
#: overflows (``mu = 1e300`` printed RuntimeWarnings).
MAX_MU = 1.0e3

_DEFAULTS: dict[str, Any] = {
    "mu": 1.2,
    "delta_d_factor": 1.0,
    "n_qft_freq": 24,
    "n_freq": 600,
    "shift_fraction": 0.5,
    "shift_gain": None,
    "controller": None,
    "tuning": None,
    "method": "prewarp",
    "delay_samples": 1,
    "aa_cutoff_hz": 2500.0,
    "fmax_hz": 1000.0,
    "delta_per_scheme": False,
    "delta_margin": 1.2,
}


def evaluate_scheme(
    controller: IRCController,
    family: PlantFamily,
    *,
    target_modes: Sequence[int] = (1, 3),
    fs_hz: float = 4000.0,
    options: Mapping[str, Any] | None = None,
) -> SchemeResult:
    """Analyse one given controller over ``family`` (see :class:`SchemeResult`).

    Options: ``mu`` (1.2), ``delta_d_factor`` (1.0: delta_d = factor x the worst-case
    open-loop |G| at the first target mode divided by 10, i.e. 20 dB below it),
    ``n_qft_freq`` (24), ``n_freq`` (600), ``method`` ("prewarp", at the highest target mode),
    ``delay_samples`` (1), ``aa_cutoff_hz`` (2500), ``fmax_hz`` (1000).

    References
    ----------
    Thesis section 5.3-5.4.
    """
    o = check_options("evaluate_scheme", dict(options) if options else None, _DEFAULTS)
    family.require_collocated(controller.scheme)
    targets = check_target_modes(target_modes, family.n_modes)
    warnings = list(check_sample_rate(fs_hz, family, targets))
    mu = check_real("mu", o["mu"], lo=0.5, hi=MAX_MU)
    limit = feedthrough_limit(family, controller.scheme, controller.shift_gain)
    if controller.delta >= limit:
        warnings.append(
            f"delta = {controller.delta:g} violates eq. (5.4) (needs delta < {limit:.6g} = "
            f"-max G_x(0) over the plants): G_x + delta loses the zero below the first mode "
            "and IRC's unconditional stability; stability then holds only inside the stable "
            "gain range"
        )
    rng = stable_gain_range(controller, family)
    # the Kronecker-sum range, cross-checked by the closed-loop poles themselves
    max_re = float(np.max(closed_loop_poles(controller, family).real))
    stable_all = rng.reference_stable and max_re < 0
    if not stable_all:
        warnings.append(
            f"the closed loop is UNSTABLE for at least one plant: {rng.gain} = "
            f"{rng.reference:g} (stable range ({rng.lo:g}, {rng.hi:g})), largest pole real "
            f"part {max_re:.4g} rad/s"
        )
    w = default_omega(family, int(o["n_freq"]), float(o["fmax_hz"]))
    frf = closed_loop_frf(controller, family, w)
    w_q = np.geomspace(
        float(family.omega.min()) * 0.5, 2 * np.pi * float(o["fmax_hz"]), int(o["n_qft_freq"])
    )
    tpl = template(controller.qft_plant_frf(family, w_q), w_q, family.nominal)
    L0 = controller.compensator_frf(w_q) * tpl.P[tpl.nominal]
    delta_d = (
        float(o["delta_d_factor"])
        * float(np.max(np.abs(family.frf(family.omega[:, targets[0] - 1].ravel()))))
        / 10
    )
    rs_b = robust_stability_bounds(tpl, mu)
    d_b = disturbance_bounds(tpl, delta_d)
    f_hi = max(float(np.max(family.omega[:, [t - 1 for t in targets]])) / (2 * np.pi), 1.0)
    dctrl = discretise(controller, fs_hz, o["method"], prewarp_hz=min(f_hi, 0.45 * fs_hz))
    dl = [
        discrete_loop(
            dctrl, family, i, delay_samples=int(o["delay_samples"]), aa_cutoff_hz=o["aa_cutoff_hz"]
        )
        for i in range(family.n_plants)
    ]
    d_stable = np.array([d.stable for d in dl])
    if not np.all(d_stable):
        warnings.append(
            f"the sampled loop at {fs_hz:g} Hz is UNSTABLE for {int(np.sum(~d_stable))} of "
            f"{family.n_plants} plants"
        )
    band = w[w <= 2 * np.pi * fs_hz / 10]
    if band.size:
        cont = np.abs(frf.closed_loop[family.nominal, : band.size])
        disc = np.abs(dl[family.nominal].frf(band))
        diff = float(np.max(np.abs(20 * np.log10(disc / cont))))
    else:
        diff = float("nan")
    return SchemeResult(
        controller=controller,
        gain_range=rng,
        stable_for_all_plants=stable_all,
        frf=frf,
        target_modes=targets,
        template=tpl,
        rs_bounds=rs_b,
        dist_bounds=d_b,
        nominal_loop=readonly(np.asarray(L0)),
        discrete=dctrl,
        discrete_stable=readonly(d_stable),
        discrete_max_diff_db=diff,
        warnings=tuple(warnings),
    )


def compare_schemes(
    family: PlantFamily,
    schemes: Sequence[str] = SCHEMES,
    *,
    target_modes: Sequence[int] = (1, 3),
    fs_hz: float = 4000.0,
    options: Mapping[str, Any] | None = None,
    require_stable: bool = False,
) -> ControlStudy:
    """Tune and compare the IRC schemes on a plant family (thesis section 5.4.1).

    Parameters
    ----------
    family : PlantFamily
    schemes : sequence of str
        Any of ``"standard-irc"``, ``"resonance-shifted-irc"``, ``"modified-irc"``.
    target_modes : sequence of int
        1-based target modes (thesis: 1 and 3).
    fs_hz : float
        Sample rate of the discrete controller [Hz].
    options : mapping, optional
        :func:`evaluate_scheme` options plus ``shift_fraction`` (0.5: K = fraction x the
        resonance-shifted scheme's K_max), ``shift_gain`` (fixed K instead), ``controller``
        (an :class:`IRCController` with the standard (k, p, delta), skipping the tuning),
        ``tuning`` (options for :func:`tune_irc`), ``delta_per_scheme`` (False: the shifted
        schemes reuse the standard delta; True: each gets ``delta_margin`` (1.2) x its own
        :func:`~flexpkm.control.tuning.feedthrough_limit` for its equivalent plant).
    require_stable : bool
        Raise :class:`StabilityError` instead of warning when a design is unstable for some
        plant (continuous or sampled).

    References
    ----------
    Thesis section 5.4.1.
    """
    o = check_options("compare_schemes", dict(options) if options else None, _DEFAULTS)
    for s in schemes:
        check_choice("scheme", s, SCHEMES)
    if not schemes:
        raise InputError("schemes must name at least one scheme")
    check_fs_hz(fs_hz)
    family.require_collocated("compare_schemes")
    target_modes = check_target_modes(target_modes, family.n_modes)
    if o["controller"] is not None:
        base = o["controller"]
        if not isinstance(base, IRCController):
            raise InputError("options['controller'] must be an IRCController")
        base = base.with_(scheme="standard-irc", shift_gain=0.0)
        tuning = TuningResult(
            base,
            base,
            tuple(target_modes),
            readonly(np.full(len(target_modes), np.nan)),
            float("nan"),
            float("nan"),
            True,
            0,
        )
    else:
        t_opts = {
            "fs_hz": fs_hz,
            "delay_samples": o["delay_samples"],
            "aa_cutoff_hz": o["aa_cutoff_hz"],
            **(o["tuning"] or {}),
        }
        tuning = tune_irc(family, target_modes, options=t_opts)
        base = tuning.controller
    eval_opts = {
        k: o[k]
        for k in (
            "mu",
            "delta_d_factor",
            "n_qft_freq",
            "n_freq",
            "method",
            "delay_samples",
            "aa_cutoff_hz",
            "fmax_hz",
        )
    }
    results = []
    for name in schemes:
        if name == "standard-irc":
            c = base
        elif o["shift_gain"] is not None:
            c = base.with_(scheme=name, shift_gain=check_positive("shift_gain", o["shift_gain"]))
        else:
            c = tune_shift_gain(
                base,
                family,
                name,
                fraction=o["shift_fraction"],
                fs_hz=fs_hz,
                delay_samples=o["delay_samples"],
                aa_cutoff_hz=o["aa_cutoff_hz"],
            )
        if o["delta_per_scheme"] and name != "standard-irc":
            margin = check_real("delta_margin", o["delta_margin"], lo=1.0, lo_open=True)
            c = c.with_(delta=margin * feedthrough_limit(family, name, c.shift_gain))
        r = evaluate_scheme(c, family, target_modes=target_modes, fs_hz=fs_hz, options=eval_opts)
        if require_stable and (not r.stable_for_all_plants or not np.all(r.discrete_stable)):
            raise StabilityError(f"{name}: " + "; ".join(r.warnings))
        results.append(r)
    delta_d = float(results[0].dist_bounds.spec[0])
    return ControlStudy(family, tuning, tuple(results), float(o["mu"]), delta_d)
