"""The thesis's comparison of the three IRC schemes, judged on the sampled loop over a set.

:func:`compare_schemes` tunes each scheme for itself on the sampled loop over a plant set
(:func:`flexpkm.control.tune_robust`), finds the lowest sample rate at which the modes that
cannot be attenuated at the given rate can (:func:`flexpkm.control.lowest_sample_rate`),
tunes again there, replays the thesis's own procedure (the standard (k, p, delta) reused
by both shifted schemes with one shift gain K) and states what the thesis's claims become.
The CLI ``flexpkm control`` and the report section s05 print exactly these numbers.

References
----------
Thesis section 5.4.1 (procedure, Figs 5.6-5.10), section 5.4.2 (discrete implementation),
section 5.5 (claims).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_choice, check_real, readonly
from flexpkm.control.discrete import discretise
from flexpkm.control.irc import SCHEMES, IRCController
from flexpkm.control.qft import (
    QFTBounds,
    Template,
    disturbance_bounds,
    robust_stability_bounds,
    template,
)
from flexpkm.control.robust import (
    DesignEvaluation,
    RobustDesign,
    SampleRateResult,
    TuningOptions,
    dc_loop_gain,
    lowest_sample_rate,
    tune_robust,
)
from flexpkm.control.sampled import (
    SampledLoop,
    closed_loop_spectral_radius,
    refine_extrema,
    sample_plants,
)
from flexpkm.control.sets import PlantSet
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = [
    "ControlComparison",
    "QFTView",
    "ThesisProcedure",
    "compare_schemes",
    "qft_view",
    "sampled_gain_margin",
    "thesis_procedure",
]

#: Largest robust-stability bound ``mu`` on the QFT loop's |T| accepted (60 dB: no
#: constraint at all; the thesis uses 1.2).
MAX_MU = 1.0e3


def _stable_all(family: ModalFamily, loop: SampledLoop, c: IRCController, method: str) -> bool:
    d = discretise(c, loop.fs_hz, method)
    return bool(np.all(closed_loop_spectral_radius(sample_plants(family, loop), d) < 1.0))


def sampled_gain_margin(
    controller: IRCController,
    family: ModalFamily,
    loop: SampledLoop,
    *,
    method: str = "prewarp",
    gamma_max: float = 64.0,
    rtol: float = 1e-2,
) -> float:
    """Smallest factor ``gamma > 1`` on the whole law ``gamma K_fb`` at which a member's
    sampled loop is unstable (inf if none up to ``gamma_max``).

    A ladder ``2^(k/8)`` from 1 finds the first unstable factor, bisection refines it; the
    continuous loop's counterpart over the whole set is exactly ``1/lambda``
    (:func:`flexpkm.control.dc_loop_gain`).
    """
    K, k, p = controller.feedback_gains

    def scaled(g: float) -> IRCController:
        return IRCController.from_feedback(
            "modified-irc", g * K, g * k, p, -p / (g * k) if k > 0 else 0.0
        )

    if not _stable_all(family, loop, controller, method):
        return 1.0
    lo = 1.0
    g = 1.0
    while g < gamma_max:
        g = min(g * 2.0**0.125, gamma_max)
        if not _stable_all(family, loop, scaled(g), method):
            hi = g
            while hi / lo > 1.0 + rtol:
                mid = float(np.sqrt(lo * hi))
                if _stable_all(family, loop, scaled(mid), method):
                    lo = mid
                else:
                    hi = mid
            return float(hi)
        lo = g
    return float("inf")


@dataclass(frozen=True)
class QFTView:
    """The thesis's QFT quantities of one design (continuous loop, design template).

    The QFT loop is ``L_qft = C(s) (G_x + delta)`` with ``C = -k/(s + p)`` and ``G_x`` the
    scheme's equivalent plant (thesis eq. 5.8) -- NOT the physical loop ``K_fb G``.

    Attributes
    ----------
    template : Template
    rs_bounds, dist_bounds : QFTBounds
    nominal_loop : ndarray, shape (n_qft_freq,)
    T_peak_db : float
        ``max |L_qft/(1 + L_qft)|`` over the template's plants and frequencies [dB]
        (each grid maximum refined by golden section,
        :func:`~flexpkm.control.sampled.refine_extrema`).
    mu, delta_d : float
    """

    template: Template
    rs_bounds: QFTBounds
    dist_bounds: QFTBounds
    nominal_loop: NDArray[np.complex128]
    T_peak_db: float
    mu: float
    delta_d: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "definition": "thesis eq. (5.8): L_qft = C(s) (G_x + delta), C = -k/(s + p), "
            "G_x the scheme's equivalent plant; continuous time, on the design template. "
            "Not the physical loop (see physical_sensitivity)",
            "T_peak_db": self.T_peak_db,
            "mu": self.mu,
            "delta_d": self.delta_d,
            "nominal_loop_violations": {
                "robust_stability": int(np.sum(self.rs_bounds.violated(self.nominal_loop))),
                "disturbance": int(np.sum(self.dist_bounds.violated(self.nominal_loop))),
                "n_freq": int(self.nominal_loop.shape[0]),
            },
        }


def qft_view(
    controller: IRCController,
    family: ModalFamily,
    target_mode: int,
    *,
    mu: float = 1.2,
    n_freq: int = 24,
    fmax_hz: float = 1000.0,
) -> QFTView:
    """QFT templates, bounds and the QFT-loop |T| peak of ``controller`` on ``family``.

    References
    ----------
    Thesis section 5.3, eqs. (5.8)-(5.11), Figs 5.8-5.10.
    """
    m = check_real("mu", mu, lo=0.5, hi=MAX_MU)
    w_q = np.geomspace(float(family.omega.min()) * 0.5, 2 * np.pi * fmax_hz, n_freq)
    tpl = template(controller.qft_plant_frf(family, w_q), w_q, family.nominal)
    L0 = controller.compensator_frf(w_q) * tpl.P[tpl.nominal]
    delta_d = float(np.max(np.abs(family.frf(family.omega[:, target_mode - 1].ravel())))) / 10
    w = np.geomspace(float(family.omega.min()) * 0.3, 2 * np.pi * fmax_hz, 600)
    L = controller.loop_frf(family, w)

    def t_abs(rows: NDArray[np.int_], om: NDArray[np.float64]) -> NDArray[np.float64]:
        lq = controller.loop_frf(family, om.ravel()).reshape(family.n_plants, *om.shape)
        lr = lq[rows, np.arange(rows.size)]
        return np.asarray(np.abs(lr / (1 + lr)), dtype=float)

    # every grid maximum of each plant's |T_qft| refined between its neighbours (a peak
    # read off the grid would understate a shifted closed-loop resonance)
    t_max, _ = refine_extrema(t_abs, np.broadcast_to(w, L.shape), np.abs(L / (1 + L)))
    T_peak = float(20 * np.log10(np.max(t_max)))
    return QFTView(
        template=tpl,
        rs_bounds=robust_stability_bounds(tpl, m),
        dist_bounds=disturbance_bounds(tpl, delta_d),
        nominal_loop=readonly(np.asarray(L0)),
        T_peak_db=T_peak,
        mu=m,
        delta_d=delta_d,
    )


@dataclass(frozen=True)
class ThesisProcedure:
    """The thesis's procedure replayed: the standard design's (k, p, delta) reused by the
    resonance-shifted and modified schemes with one shift gain K (section 5.4.1).

    Attributes
    ----------
    base : IRCController
        The standard design.
    K_continuous : dict of str to float
        Largest stable K of each shifted scheme over the WHOLE set, continuous time (exact,
        the DC condition: inf for the modified scheme, whose ``lambda`` falls with K).
    K_sampled : dict of str to float
        Largest K of each shifted scheme at which every confirmation member's sampled loop
        is stable (ladder + bisection to 1 %; inf up to 100/G0).
    K : float
        The common shift gain compared: half the smaller sampled limit (the thesis chose K
        inside the resonance-shifted scheme's root-locus range).
    evaluations : dict of str to DesignEvaluation
        Both shifted schemes at that K over the set.
    qft : dict of str to QFTView
        Their QFT quantities (the thesis's robustness index).
    fraction_lower_qft_T : float
        Share of 0-1000 Hz where the modified scheme's worst-case QFT |T| is below the
        resonance-shifted one's (thesis Fig. 5.9: "almost the entire frequency range").
    """

    base: IRCController
    K_continuous: dict[str, float]
    K_sampled: dict[str, float]
    K: float
    evaluations: dict[str, DesignEvaluation]
    qft: dict[str, QFTView]
    fraction_lower_qft_T: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (an infinite limit is ``None``)."""

        def fin(v: float) -> float | None:
            return None if not np.isfinite(v) else float(v)

        return {
            "base": self.base.to_dict(),
            "largest_stable_K_continuous": {k: fin(v) for k, v in self.K_continuous.items()},
            "largest_stable_K_sampled": {k: fin(v) for k, v in self.K_sampled.items()},
            "note": "null: no limit (continuous: guaranteed for every K by the DC condition; "
            "sampled: none found up to K = 100/G0)",
            "K": self.K,
            "schemes": {
                k: {
                    "attenuation_db": {
                        f"mode{m}": {
                            "sampled_worst_case": ev.worst(m)[0],
                            "continuous_worst_case": ev.worst(m, continuous=True)[0],
                        }
                        for m in ev.target_modes
                    },
                    "stable_for_all_plants": ev.stable_for_all_plants,
                    "qft_loop": self.qft[k].to_dict(),
                }
                for k, ev in self.evaluations.items()
            },
            "fraction_0_1000hz_modified_qft_T_below_resonance_shifted": self.fraction_lower_qft_T,
        }


def _largest_stable_K(
    base: IRCController, scheme: str, family: ModalFamily, loop: SampledLoop, method: str, g0: float
) -> float:
    k_top = 100.0 / g0

    def ok(K: float) -> bool:
        return _stable_all(family, loop, base.with_(scheme=scheme, shift_gain=K), method)

    lo, K = 0.0, 1e-3 / g0
    if not ok(K):
        return 0.0
    while k_top > K:
        lo, K = K, K * 2.0**0.25
        if not ok(K):
            hi = K
            while hi / max(lo, 1e-300) > 1.01:
                mid = float(np.sqrt(lo * hi))
                if ok(mid):
                    lo = mid
                else:
                    hi = mid
            return float(lo)
    return float("inf")


def thesis_procedure(
    base: IRCController,
    plant_set: PlantSet,
    target_modes: Sequence[int] = (1, 3),
    *,
    loop: SampledLoop | None = None,
    options: TuningOptions | None = None,
    confirmation: tuple[ModalFamily, NDArray[Any]] | None = None,
    mu: float = 1.2,
) -> ThesisProcedure:
    """Replay the thesis's procedure with ``base`` (a standard IRC) on the sampled loop.

    References
    ----------
    Thesis section 5.4.1 ("for resonance-shifted IRC and proposed IRC schemes, the
    standard IRC was synthesized using the tuned parameters ... the range of the
    compensator gain to achieve stability is obtained from the root-locus").
    """
    from flexpkm.control.robust import _confirmation, evaluate_design

    if base.scheme != "standard-irc":
        raise InputError(f"base must be a standard-irc design, got {base.scheme}")
    o = TuningOptions() if options is None else options
    lp = SampledLoop() if loop is None else loop
    conf = _confirmation(plant_set, o) if confirmation is None else confirmation
    g0 = plant_set.dc_gain_bound().value
    _, k, p_eq = base.feedback_gains
    # continuous (exact, DC condition): modified lambda = G0 k / ((1 + K G0) p_eq) falls with
    # K; resonance-shifted lambda = K G0 k / ((1 + K G0) p_eq) rises to k / p_eq
    r = p_eq / k
    k_rs = float("inf") if r >= 1 else r / (g0 * (1.0 - r))
    k_mod = float("inf") if dc_loop_gain(base, g0) < 1 else 0.0
    K_c = {"resonance-shifted-irc": k_rs, "modified-irc": k_mod}
    K_s = {
        s: _largest_stable_K(base, s, conf[0], lp, o.method, g0)
        for s in ("resonance-shifted-irc", "modified-irc")
    }
    lim = min(min(K_s.values()), min(K_c.values()))
    K = 0.5 * lim if np.isfinite(lim) else 1.0 / g0
    evs, qfts = {}, {}
    fam_t = plant_set.design_template()
    for s in ("resonance-shifted-irc", "modified-irc"):
        c = base.with_(scheme=s, shift_gain=float(K))
        evs[s] = evaluate_design(c, plant_set, target_modes, loop=lp, options=o, confirmation=conf)
        qfts[s] = qft_view(c, fam_t, min(target_modes), mu=mu)
    w = np.linspace(2 * np.pi, 2 * np.pi * 1000.0, 2000)
    t_rs = _worst_qft_T(base.with_(scheme="resonance-shifted-irc", shift_gain=float(K)), fam_t, w)
    t_mod = _worst_qft_T(base.with_(scheme="modified-irc", shift_gain=float(K)), fam_t, w)
    return ThesisProcedure(
        base=base,
        K_continuous=K_c,
        K_sampled=K_s,
        K=float(K),
        evaluations=evs,
        qft=qfts,
        fraction_lower_qft_T=float(np.mean(t_mod < t_rs)),
    )


def _worst_qft_T(c: IRCController, family: ModalFamily, w: NDArray[Any]) -> NDArray[Any]:
    L = c.loop_frf(family, w)
    out: NDArray[Any] = np.max(np.abs(L / (1 + L)), axis=0)
    return out


@dataclass(frozen=True)
class ControlComparison:
    """Results of :func:`compare_schemes`.

    Attributes
    ----------
    plant_set : PlantSet
    loop : SampledLoop
    options : TuningOptions
    target_modes : tuple of int
    designs : tuple of RobustDesign
        Each scheme tuned for itself at ``loop.fs_hz``.
    gain_margins : dict of str to float
        Sampled-loop gain margin over the confirmation members of each design
        (:func:`sampled_gain_margin`).
    rates : tuple of SampleRateResult
        For each target mode no scheme attenuates at ``loop.fs_hz``: the lowest rate.
    rate_loop : SampledLoop or None
        The loop at the highest of those rates (None if none is needed or found).
    designs_at_rate : tuple of RobustDesign
        Each scheme tuned again at ``rate_loop``.
    gain_margins_at_rate : dict of str to float
    thesis : ThesisProcedure or None
        The thesis's procedure at ``loop.fs_hz``.
    qft : dict of str to QFTView
        QFT quantities of the designs at ``loop.fs_hz``.
    findings : tuple of str
        What the thesis's claims become (computed statements).
    """

    plant_set: PlantSet
    loop: SampledLoop
    options: TuningOptions
    target_modes: tuple[int, ...]
    designs: tuple[RobustDesign, ...]
    gain_margins: dict[str, float]
    rates: tuple[SampleRateResult, ...]
    rate_loop: SampledLoop | None
    designs_at_rate: tuple[RobustDesign, ...]
    gain_margins_at_rate: dict[str, float]
    thesis: ThesisProcedure | None
    qft: dict[str, QFTView]
    findings: tuple[str, ...]

    def design(self, scheme: str, *, at_rate: bool = False) -> RobustDesign:
        """The design of ``scheme`` (at the attainable rate with ``at_rate``)."""
        for d in self.designs_at_rate if at_rate else self.designs:
            if d.controller.scheme == scheme:
                return d
        raise InputError(f"scheme {scheme!r} was not designed{' at the rate' if at_rate else ''}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the set, the loop, every design, the rates, the thesis's claims."""

        def fin(v: float) -> float | None:
            return None if not np.isfinite(v) else float(v)

        def rec(d: RobustDesign, gm: dict[str, float]) -> dict[str, Any]:
            out = d.to_dict()
            g = gm[d.controller.scheme]
            out["sampled_gain_margin"] = fin(g)
            out["continuous_gain_margin"] = fin(1.0 / d.evaluation.dc.loop_gain)
            if d.controller.scheme in self.qft and d in self.designs:
                out["qft_loop"] = self.qft[d.controller.scheme].to_dict()
            return out

        return {
            "plant_set": self.plant_set.to_dict(),
            "sampled_loop": self.loop.to_dict(),
            "target_modes": list(self.target_modes),
            "attainable_db": self.options.attainable_db,
            "gain_margin_note": "sampled: smallest factor on the whole control law at which a "
            "confirmation member's sampled loop is unstable (null: none up to 64); "
            "continuous: 1/lambda, exact over the whole set (DC condition)",
            "designs": [rec(d, self.gain_margins) for d in self.designs],
            "rate_search": [r.to_dict() for r in self.rates],
            "at_attainable_rate": None
            if self.rate_loop is None
            else {
                "sampled_loop": self.rate_loop.to_dict(),
                "designs": [rec(d, self.gain_margins_at_rate) for d in self.designs_at_rate],
            },
            "thesis_procedure": None if self.thesis is None else self.thesis.to_dict(),
            "findings": list(self.findings),
        }

    def plot(self, fig: Any = None) -> Any:
        """Nichols chart with templates and bounds, closed-loop FRFs, worst |S|, |y/d|."""
        from flexpkm.plotting.control import plot_comparison

        return plot_comparison(self, fig)


def _findings(cmp: ControlComparison) -> tuple[str, ...]:
    """Statements computed from the numbers (the thesis's claims judged on the sampled loop)."""
    out: list[str] = []
    fs = cmp.loop.fs_hz
    ds = {d.controller.scheme: d for d in cmp.designs}
    tm = cmp.target_modes

    def att(d: RobustDesign, m: int) -> float:
        return d.evaluation.worst(m)[0]

    if "resonance-shifted-irc" in ds and "modified-irc" in ds:
        w = np.geomspace(1.0, cmp.loop.nyquist, 400)
        a = ds["resonance-shifted-irc"].controller.feedback_frf(w)
        b = ds["modified-irc"].controller.feedback_frf(w)
        diff = float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
        out.append(
            "Seen from the plant every scheme is K_fb(s) = K - k_int/(s + p_eq); the "
            "resonance-shifted and modified schemes realise the same family of controllers, "
            f"and tuned each for itself their K_fb(i w) differ by {diff:.2g} (relative, "
            "1 rad/s to Nyquist)"
        )
    best = {m: max(ds.values(), key=lambda d: att(d, m)) for m in tm}
    parts = [
        f"mode {m}: best {best[m].controller.scheme} {att(best[m], m):.2f} dB ("
        + ", ".join(f"{s} {att(d, m):.2f}" for s, d in ds.items())
        + ")"
        for m in tm
    ]
    out.append(f"Worst-case sampled attenuation over the set at {fs:g} Hz: " + "; ".join(parts))
    for s, d in ds.items():
        if (
            s != "standard-irc"
            and d.controller.shift_gain * cmp.plant_set.dc_gain_bound().value < 1e-3
        ):
            out.append(
                f"{s}: the tuned shift gain is K G(0) = "
                f"{d.controller.shift_gain * cmp.plant_set.dc_gain_bound().value:.2g}, i.e. the "
                "best robust design of this scheme is the standard IRC"
            )
    gm = cmp.gain_margins
    top = max(gm.values())
    robust = [s for s, v in gm.items() if v >= top * (1 - 1e-2)]
    out.append(
        f"Most robust at {fs:g} Hz (largest sampled-loop gain margin over the set, within 1 %): "
        + " = ".join(robust)
        + " ("
        + ", ".join(f"{s} {v:.3g}" for s, v in gm.items())
        + ")"
    )
    for r in cmp.rates:
        if np.isfinite(r.fs_hz):
            out.append(
                f"Mode {r.mode} cannot be attenuated by {cmp.options.attainable_db:g} dB "
                f"(worst case over the set) at {fs:g} Hz by any scheme; it can from "
                f"{r.fs_hz:.0f} Hz with the {r.scheme} (worst case {r.best_db:.2f} dB tuned "
                "alone; the modified scheme contains the standard one, so its rate is no "
                f"higher; anti-aliasing {'scaled with the rate' if r.aa_follows_fs else 'kept'})"
            )
        else:
            out.append(
                f"Mode {r.mode} cannot be attenuated by {cmp.options.attainable_db:g} dB at any "
                "rate up to "
                f"{r.loop.fs_hz:.0f} Hz over this set (best {r.best_db:.2f} dB): the limit is "
                "the robust DC condition and the low-frequency margin, not the sample rate"
            )
    if cmp.designs_at_rate and cmp.rate_loop is not None:
        dr = {d.controller.scheme: d for d in cmp.designs_at_rate}
        parts = [
            f"mode {m}: " + ", ".join(f"{s} {att(d, m):.2f}" for s, d in dr.items()) for m in tm
        ]
        gmr = cmp.gain_margins_at_rate
        out.append(
            f"At {cmp.rate_loop.fs_hz:.0f} Hz: worst-case sampled attenuation "
            + "; ".join(parts)
            + "; sampled gain margins "
            + ", ".join(f"{s} {v:.3g}" for s, v in gmr.items())
        )
        conflicts = [(s, n) for s, d in dr.items() for n in d.notes if "together" in n]
        if conflicts:
            s0, n0 = conflicts[0]
            out.append(f"At {cmp.rate_loop.fs_hz:.0f} Hz ({s0}; likewise the others): {n0}")
    th = cmp.thesis
    if th is not None:
        ks = th.K_sampled
        out.append(
            "The thesis's procedure (standard (k, p, delta) shared, one K): the "
            "resonance-shifted scheme stays stable (continuous, whole set) for K < "
            f"{th.K_continuous['resonance-shifted-irc']:.3g}, the modified one for every K; "
            "in the sampled loop for K < "
            f"{ks['resonance-shifted-irc']:.3g} and K < {ks['modified-irc']:.3g}; at K = "
            f"{th.K:.3g} the modified scheme's QFT |T| is below the resonance-shifted one's on "
            f"{th.fraction_lower_qft_T:.0%} of 0-1000 Hz"
        )
    sd = ds.get("standard-irc")
    if sd is not None and 1 in tm:
        ref = sd.evaluation.reference
        if ref is not None:
            j = tm.index(1)
            vals = ", ".join(
                f"{lab} {v:.1f} dB" for lab, v in zip(ref[0], ref[1][:, j], strict=True)
            )
            ok = bool(np.all(ref[1][:, j] >= 10.0))
            out.append(
                "Thesis: the standard IRC attenuates mode 1 by at least 10 dB at 1x and 4x -- "
                f"sampled loop at {fs:g} Hz on the reference plants: {vals} "
                f"({'holds' if ok else 'does not hold'})"
            )
    return tuple(out)


def compare_schemes(
    plant_set: PlantSet,
    schemes: Sequence[str] = SCHEMES,
    *,
    target_modes: Sequence[int] = (1, 3),
    loop: SampledLoop | None = None,
    options: TuningOptions | None = None,
    rate_search: bool = True,
    thesis: bool = True,
    mu: float = 1.2,
) -> ControlComparison:
    """Tune and compare the IRC schemes on the sampled loop over a plant set.

    Parameters
    ----------
    plant_set : PlantSet
    schemes : sequence of str
    target_modes : sequence of int
        1-based (thesis: 1 and 3).
    loop : SampledLoop, optional
        Default ``SampledLoop()`` (thesis target, 4 kHz).
    options : TuningOptions, optional
    rate_search : bool
        Find the lowest rate for the target modes no scheme attenuates at ``loop.fs_hz``
        (with the modified scheme when designed, else the first one) and compare there too.
    thesis : bool
        Replay the thesis's procedure (needs the standard scheme).
    mu : float
        QFT robust-stability bound of the thesis (QFT quantities only).

    References
    ----------
    Thesis section 5.4.1.
    """
    from flexpkm.control.robust import _confirmation

    for s in schemes:
        check_choice("scheme", s, SCHEMES)
    if not schemes:
        raise InputError("schemes must name at least one scheme")
    check_real("mu", mu, lo=0.5, hi=MAX_MU)
    o = TuningOptions() if options is None else options
    lp = SampledLoop() if loop is None else loop
    designs = tuple(tune_robust(plant_set, s, target_modes, loop=lp, options=o) for s in schemes)
    targets = designs[0].target_modes
    conf = _confirmation(plant_set, o)
    gms = {d.controller.scheme: sampled_gain_margin(d.controller, conf[0], lp, method=o.method)
           for d in designs}  # fmt: skip
    fam_t = plant_set.design_template()
    qfts = {
        d.controller.scheme: qft_view(d.controller, fam_t, min(targets), mu=mu) for d in designs
    }
    rates: list[SampleRateResult] = []
    rate_loop = None
    at_rate: tuple[RobustDesign, ...] = ()
    gm_rate: dict[str, float] = {}
    if rate_search:
        missing = [m for m in targets if not any(d.attainable[m] for d in designs)]
        for m in missing:
            # the standard scheme first (two parameters; the modified scheme contains it, so
            # its rate is an upper bound of the modified one's); the modified scheme only if
            # the standard one never attains
            r = lowest_sample_rate(plant_set, m, "standard-irc", loop=lp, options=o)
            if not np.isfinite(r.fs_hz) and "modified-irc" in schemes:
                r = lowest_sample_rate(plant_set, m, "modified-irc", loop=lp, options=o)
            rates.append(r)
        found = [r for r in rates if np.isfinite(r.fs_hz)]
        if found:
            rate_loop = max(found, key=lambda r: r.fs_hz).loop
            at_rate = tuple(
                tune_robust(plant_set, s, target_modes, loop=rate_loop, options=o) for s in schemes
            )
            conf_r = conf
            gm_rate = {
                d.controller.scheme: sampled_gain_margin(
                    d.controller, conf_r[0], rate_loop, method=o.method
                )
                for d in at_rate
            }
    th = None
    if thesis and "standard-irc" in schemes:
        base = next(d for d in designs if d.controller.scheme == "standard-irc").controller
        th = thesis_procedure(
            base, plant_set, targets, loop=lp, options=o, confirmation=conf, mu=mu
        )
    cmp = ControlComparison(
        plant_set=plant_set,
        loop=lp,
        options=o,
        target_modes=targets,
        designs=designs,
        gain_margins=gms,
        rates=tuple(rates),
        rate_loop=rate_loop,
        designs_at_rate=at_rate,
        gain_margins_at_rate=gm_rate,
        thesis=th,
        qft=qfts,
        findings=(),
    )
    return ControlComparison(**{**cmp.__dict__, "findings": _findings(cmp)})
