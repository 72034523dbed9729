"""One IRC controller for every configuration of the PKM link, designed on the sampled loop.

The plant set is the configurations: :func:`configuration_set` turns the collocated
pair-1 plants of :func:`flexpkm.piezo.machine_link.pkm_link_family` (one per configuration,
each set of Fig. 5.13 one mode, the left-out modes' static gain in the feed-through) into
a :class:`flexpkm.control.ConfigurationSet`.  :func:`design_pkm_link` runs
:func:`flexpkm.control.compare_schemes` on it -- each scheme tuned for the worst-case
SAMPLED attenuation of the bending set over the configurations (ZOH, one-sample delay,
4-pole Bessel filter), the lowest sample rate at which the set can be attenuated, every
scheme tuned again there -- and adds what the machine needs on top: per configuration the
open- and closed-loop mode table (sampled loop) and the chirp response at the nominal
configuration against the amplifier limit.

Stability certificate: the set is finite, so (1) the continuous loops of all members are
stable iff the negative-imaginary DC condition holds at the largest member ``G(0)`` (exact,
attained; :func:`flexpkm.control.dc_stability`), and (2) the sampled loops are stable iff
every member's closed-loop eigenvalues lie inside the unit circle, which
:func:`flexpkm.control.evaluate_design` computes for every vertex -- and a finite set's
vertices are all its members.  Both are proofs, not samples.

Why the thesis's set-up cannot damp its bending set: at 4 kHz the set (~1.3 kHz) is at
0.65 of the Nyquist frequency, where the zero-order hold (half a sample) and the
one-sample computation delay cost ``360 f 1.5 / fs`` ~ 178 deg of phase and the 2.5 kHz
Bessel filter another ~64 deg; a collocated IRC loop relies on the plant's phase staying
within (-180, 0) deg.

References
----------
Thesis section 5.4.2, Figs 5.13-5.15, Table 5.2; Franklin, Powell, Workman (1998) ch. 6.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_positive, check_real, readonly
from flexpkm.control.closed_loop import chirp
from flexpkm.control.discrete import bessel_filter, check_fs_hz
from flexpkm.control.irc import SCHEMES
from flexpkm.control.robust import (
    DesignEvaluation,
    RobustDesign,
    SampleRateResult,
    TuningOptions,
    evaluate_design,
    lowest_sample_rate,
)
from flexpkm.control.runtime.loop import sampled_loop, simulate
from flexpkm.control.sampled import SampledLoop, closed_loop_matrices, sample_plants
from flexpkm.control.sets import ConfigurationSet
from flexpkm.control.study import ControlComparison, compare_schemes
from flexpkm.errors import InputError

if TYPE_CHECKING:
    from flexpkm.piezo.machine_link import PKMLinkFamily

__all__ = [
    "AMPLIFIER_LIMIT_V",
    "ChirpResponse",
    "PKMLinkDesign",
    "configuration_set",
    "design_pkm_link",
    "hold_delay_phase_deg",
    "mode_table",
]

Array = NDArray[np.float64]

#: Output limit of the power amplifier [V] ([E]: the thesis names the SensorTech SS08
#: amplifier but not its range; +-200 V is the range of such PZT amplifiers, as in s05).
AMPLIFIER_LIMIT_V = 200.0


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


def _filter_phase_deg(freq_hz: float, loop: SampledLoop) -> float:
    if loop.aa_cutoff_hz is None:
        return 0.0
    b, a = bessel_filter(loop.aa_order, loop.aa_cutoff_hz)
    _, h = sig.freqs(b, a, worN=[2 * np.pi * freq_hz])
    return float(np.angle(h[0], deg=True))


def configuration_set(
    plants: PKMLinkFamily, *, zeta_range: ArrayLike | None = None
) -> ConfigurationSet:
    """The PKM-link plants as a plant set: one member per configuration.

    Parameters
    ----------
    plants : PKMLinkFamily
        From :func:`flexpkm.piezo.machine_link.pkm_link_family`.
    zeta_range : array_like, optional
        ``[min, max]`` (or one per mode) of the damping ratios; default each
        configuration's own (modal strain energy of the model), a finite set.

    References
    ----------
    Thesis section 5.4.2, Table 5.2.
    """
    return ConfigurationSet(
        plants.family,
        plants.configurations,
        zeta_range=zeta_range,
        name=f"{plants.model_name} pair {plants.pair} configurations",
        source=f"flexpkm.piezo.machine_link.pkm_link_family({plants.model_name!r})",
    )


def _configuration_set_of(evaluation: DesignEvaluation, what: str) -> ConfigurationSet:
    ps = evaluation.plant_set
    if not isinstance(ps, ConfigurationSet):
        raise InputError(f"{what} needs the evaluation of a ConfigurationSet")
    return ps


def mode_table(evaluation: DesignEvaluation, set_names: Sequence[str] = ()) -> list[dict[str, Any]]:
    """Open- and closed-loop modes of every configuration of an evaluated finite set.

    For each member (configuration) and each target mode: the open-loop natural frequency
    and damping, the closed-loop pole of the SAMPLED loop nearest to it (its equivalent
    ``s = fs ln z``: frequency ``|s|/2 pi`` and damping ``-Re s/|s|``), the sampled
    open- and closed-loop peaks of ``|y/d|`` (refined) and the attenuation.

    Parameters
    ----------
    evaluation : DesignEvaluation
        Of a :class:`ConfigurationSet` (its ``family`` holds the members evaluated).
    set_names : sequence of str
        Names of the modes (Fig. 5.13's sets), else ``mode r``.

    References
    ----------
    Thesis section 5.4.2, Fig. 5.14; Franklin, Powell, Workman (1998) section 4.3.
    """
    ps = _configuration_set_of(evaluation, "mode_table")
    fam, lp = evaluation.family, evaluation.loop
    sp = sample_plants(fam, lp)
    z = np.linalg.eigvals(closed_loop_matrices(sp, evaluation.discrete))
    s = lp.fs_hz * np.log(z.astype(complex))
    labels = ps.member_labels(fam)
    out: list[dict[str, Any]] = []
    for i in range(fam.n_plants):
        if labels[i] in {r["configuration"] for r in out}:
            continue  # the nominal is listed once
        cand = s[i][s[i].imag > 0]
        used = np.zeros(cand.size, dtype=bool)
        rows = []
        for j, m in enumerate(evaluation.target_modes):
            w, zeta = float(fam.omega[i, m - 1]), float(fam.zeta[i, m - 1])
            p_ol = complex(-zeta * w, w * np.sqrt(1 - zeta**2))
            dist = np.where(used, np.inf, np.abs(cand - p_ol))
            k = int(np.argmin(dist))
            used[k] = True
            p = cand[k]
            rows.append(
                {
                    "mode": m,
                    "name": set_names[m - 1] if m - 1 < len(set_names) else f"mode {m}",
                    "open_loop": {
                        "freq_hz": w / (2 * np.pi),
                        "zeta": zeta,
                        "peak_db": float(evaluation.open_loop_peak_db[i, j]),
                    },
                    "closed_loop": {
                        "freq_hz": float(abs(p) / (2 * np.pi)),
                        "zeta": float(-p.real / abs(p)),
                        "peak_db": float(evaluation.closed_loop_peak_db[i, j]),
                        "peak_freq_hz": float(evaluation.peak_freq[i, j] / (2 * np.pi)),
                    },
                    "attenuation_db": float(evaluation.attenuation_db[i, j]),
                    "continuous_attenuation_db": float(evaluation.attenuation_cont_db[i, j]),
                }
            )
        out.append(
            {
                "configuration": labels[i],
                "spectral_radius": float(evaluation.spectral_radius[i]),
                "modes": rows,
            }
        )
    return out


@dataclass(frozen=True, eq=False)
class ChirpResponse:
    """The sampled loop's response to a chirp at the actuator, one configuration.

    Attributes
    ----------
    configuration : str
    fs_hz : float
    band_hz : tuple of float
        Chirp band [Hz].
    amplitude : float
        Chirp amplitude [V] (thesis: 1.5, i.e. 3 V peak to peak).
    t : ndarray, shape (n_t,)
        Sample instants [s].
    signals : ndarray, shape (4, n_t)
        Disturbance, open-loop output, closed-loop output, control voltage [V].
    voltage_limit : float
        Amplifier limit [V].
    """

    configuration: str
    fs_hz: float
    band_hz: tuple[float, float]
    amplitude: float
    t: Array
    signals: Array
    voltage_limit: float

    @property
    def peak_control_voltage(self) -> float:
        """``max |u|`` [V]."""
        return float(np.max(np.abs(self.signals[3])))

    @property
    def exceeds_limit(self) -> bool:
        """The control voltage exceeds the amplifier limit (the design would saturate)."""
        return self.peak_control_voltage > self.voltage_limit

    def peak_reduction_db(self) -> float:
        """``20 log10(max |y_open| / max |y_closed|)`` over the record [dB]."""
        return float(
            20 * np.log10(np.max(np.abs(self.signals[1])) / np.max(np.abs(self.signals[2])))
        )

    def rms_reduction_db(self) -> float:
        """``20 log10(rms y_open / rms y_closed)`` over the record [dB]."""
        return float(20 * np.log10(np.std(self.signals[1]) / np.std(self.signals[2])))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no time histories)."""
        return {
            "configuration": self.configuration,
            "fs_hz": self.fs_hz,
            "chirp_band_hz": list(self.band_hz),
            "amplitude_v": self.amplitude,
            "duration_s": float(self.t[-1] + 1.0 / self.fs_hz),
            "peak_control_voltage_v": self.peak_control_voltage,
            "amplifier_limit_v": self.voltage_limit,
            "exceeds_limit": self.exceeds_limit,
            "peak_reduction_db": self.peak_reduction_db(),
            "rms_reduction_db": self.rms_reduction_db(),
            "loop": "sampled (flexpkm.control.runtime.simulate: the C program's recursion)",
        }


def chirp_response(
    evaluation: DesignEvaluation,
    member: int,
    *,
    band_hz: tuple[float, float],
    duration_s: float = 1.0,
    amplitude: float = 1.5,
    voltage_limit: float = AMPLIFIER_LIMIT_V,
) -> ChirpResponse:
    """Open- and closed-loop chirp response of member ``member`` in the sampled loop."""
    ps = _configuration_set_of(evaluation, "chirp_response")
    dur = check_real("duration_s", duration_s, lo=0.0, lo_open=True, hi=60.0)
    amp = check_positive("amplitude", amplitude)
    lim = check_positive("voltage_limit", voltage_limit, allow_inf=True)
    lp = evaluation.loop
    loop = sampled_loop(
        evaluation.discrete,
        ps.family,
        member,
        delay_samples=lp.delay_samples,
        aa_order=lp.aa_order,
        aa_cutoff_hz=lp.aa_cutoff_hz,
    )
    t = np.arange(round(dur * lp.fs_hz)) / lp.fs_hz
    d = chirp(t, f0_hz=band_hz[0], f1_hz=band_hz[1], amplitude=amp)
    y_ol, _ = simulate(loop, d, closed=False)
    y_cl, u = simulate(loop, d, closed=True)
    return ChirpResponse(
        configuration=ps.labels[member],
        fs_hz=lp.fs_hz,
        band_hz=(float(band_hz[0]), float(band_hz[1])),
        amplitude=amp,
        t=readonly(t),
        signals=readonly(np.vstack([d, y_ol, y_cl, u])),
        voltage_limit=lim,
    )


@dataclass(frozen=True, eq=False)
class PKMLinkDesign:
    """IRC designs for all configurations of the PKM link, on the sampled loop.

    Attributes
    ----------
    plants : PKMLinkFamily
    plant_set : ConfigurationSet
    comparison : ControlComparison
        :func:`flexpkm.control.compare_schemes` over the set at the loop's rate (with the
        lowest-rate search and every scheme tuned again there).
    scheme : str
        The scheme the tables and the chirp are for (the thesis's modified IRC).
    rate_fixed_filter : SampleRateResult or None
        The lowest rate for the first target mode with the loop's anti-aliasing filter
        kept (the thesis's 2.5 kHz), None if the mode is attainable at the loop's rate.
    mode_tables : dict of str to list
        ``"at_fs"`` and (if a rate was found) ``"at_rate"``: :func:`mode_table` of
        ``scheme``'s design over every mode.
    chirps : dict of str to ChirpResponse
        The nominal configuration's chirp response, same keys.
    hold_delay_deg, filter_deg : float
        Phase lag of hold + delay and of the filter at the first target mode (mean over
        the configurations) at the loop's rate [deg].
    findings : tuple of str
    """

    plants: PKMLinkFamily
    plant_set: ConfigurationSet
    comparison: ControlComparison
    scheme: str
    rate_fixed_filter: SampleRateResult | None
    mode_tables: dict[str, list[dict[str, Any]]]
    chirps: dict[str, ChirpResponse]
    hold_delay_deg: float
    filter_deg: float
    findings: tuple[str, ...] = field(default=())

    def design(self, *, at_rate: bool = False) -> RobustDesign:
        """``scheme``'s design at the loop's rate or at the rate that works."""
        return self.comparison.design(self.scheme, at_rate=at_rate)

    def certificate(self, *, at_rate: bool = False) -> dict[str, Any]:
        """How the design's stability over the configurations is proven."""
        ev = self.design(at_rate=at_rate).evaluation
        finite = self.plant_set.finite
        return {
            "continuous": "negative-imaginary DC condition at the largest member G(0) "
            f"(exact, finite set): lambda = {ev.dc.loop_gain:.4g} "
            + (
                "< 1: stable for every configuration"
                if ev.dc.guaranteed
                else ">= 1: NOT guaranteed"
            ),
            "sampled": (
                "closed-loop eigenvalues of every configuration's sampled loop (the finite "
                "set's vertices are all its members): max spectral radius "
                f"{float(np.max(ev.spectral_radius)):.6f}"
                if finite
                else "zero exclusion on the template, eigenvalues of vertices and random members"
            ),
            "proof": bool(finite and ev.dc.guaranteed and np.all(ev.spectral_radius < 1.0)),
        }

    def frf_curves(
        self, *, at_rate: bool = False, n_freq: int = 2000
    ) -> tuple[Array, NDArray[np.complex128], NDArray[np.complex128]]:
        """Sampled open- and closed-loop ``y/d`` of every configuration (family order).

        Returns
        -------
        freq_hz : ndarray, shape (n_freq,)
            20 Hz to 0.499 fs (at most 1.4 x the highest target mode).
        open_loop, closed_loop : ndarray, shape (n_configurations, n_freq), complex
            ``P_y`` and ``P_y / (1 + L)`` of :mod:`flexpkm.control.sampled`.
        """
        from flexpkm.control.sampled import controller_frf

        des = self.design(at_rate=at_rate)
        lp = des.evaluation.loop
        fam = self.plant_set.family
        f_hi = 1.4 * float(np.max(fam.omega[:, max(des.target_modes) - 1])) / (2 * np.pi)
        f = np.linspace(20.0, min(f_hi, 0.499 * lp.fs_hz), check_int("n_freq", n_freq, lo=2))
        w = 2 * np.pi * f
        pm, py = sample_plants(fam, lp).frf(w)
        c = controller_frf(des.evaluation.discrete, w, lp.delay_samples)
        return readonly(f), readonly(py), readonly(py / (1.0 - c[None, :] * pm))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the comparison plus the per-configuration mode tables and chirps."""
        out = self.comparison.to_dict()
        out["pkm_link"] = {
            "model": self.plants.model_name,
            "pair": self.plants.pair,
            "configurations": list(self.plants.configurations),
            "mode_set_names": list(self.plants.set_names),
            "scheme": self.scheme,
            "hold_delay_phase_deg": self.hold_delay_deg,
            "aa_filter_phase_deg": self.filter_deg,
            "lowest_rate_thesis_filter": None
            if self.rate_fixed_filter is None
            else self.rate_fixed_filter.to_dict(),
            "certificate": {
                k: self.certificate(at_rate=(k == "at_rate")) for k in self.mode_tables
            },
            "mode_tables": self.mode_tables,
            "chirp": {k: c.to_dict() for k, c in self.chirps.items()},
            "findings": list(self.findings),
        }
        return out

    def plot(self, fig: Any = None) -> Any:
        """Open- and closed-loop |y/d| per configuration, at the rate that works."""
        from flexpkm.plotting.pkm_link import plot_design

        return plot_design(self, fig)


def _per_configuration(pset: ConfigurationSet, ev: DesignEvaluation, mode: int) -> str:
    """``"name x.xx dB, ..."``: the sampled attenuation of ``mode`` per configuration."""
    j = ev.target_modes.index(mode)
    labels = pset.member_labels(ev.family)
    return ", ".join(
        f"{lab} {v:.2f} dB" for lab, v in zip(labels, ev.attenuation_db[:, j], strict=True)
    )


def _findings(d: PKMLinkDesign, targets: tuple[int, ...]) -> tuple[str, ...]:
    cmp = d.comparison
    fs = cmp.loop.fs_hz
    m = targets[0]
    f_m = float(np.mean(d.plants.family.omega[:, m - 1])) / (2 * np.pi)
    out = [
        f"At {fs:g} Hz mode {m} ({f_m:.0f} Hz mean over the configurations) is at "
        f"{f_m / (fs / 2):.2f} of the Nyquist frequency: hold + one-sample delay lag "
        f"{d.hold_delay_deg:.0f} deg there, the anti-aliasing filter {-d.filter_deg:.0f} deg"
    ]
    ds = d.design()
    best = max(cmp.designs, key=lambda r: r.evaluation.worst(m)[0])
    out.append(
        f"At {fs:g} Hz the best worst-case sampled attenuation of mode {m} over the "
        f"{d.plant_set.family.n_plants} configurations is {best.evaluation.worst(m)[0]:.2f} dB "
        f"({best.controller.scheme}); {d.scheme}: "
        + _per_configuration(d.plant_set, ds.evaluation, m)
        + (
            " -- the bending set cannot be attenuated at this rate by any scheme"
            if not any(r.attainable[m] for r in cmp.designs)
            else ""
        )
    )
    if d.rate_fixed_filter is not None:
        r = d.rate_fixed_filter
        scaled = [q for q in cmp.rates if np.isfinite(q.fs_hz)]
        out.append(
            (
                f"Mode {m} reaches {cmp.options.attainable_db:g} dB from "
                f"{scaled[0].fs_hz:.0f} Hz with the anti-aliasing cut-off scaled with the "
                f"rate ({scaled[0].loop.aa_cutoff_hz:.0f} Hz there); "
                if scaled
                else ""
            )
            + f"with the thesis's filter kept ({cmp.loop.aa_cutoff_hz:g} Hz) the lowest rate is "
            + (
                f"{r.fs_hz:.0f} Hz"
                if np.isfinite(r.fs_hz)
                else f"no rate up to {r.loop.fs_hz:.0f} Hz"
            )
        )
    if "at_rate" in d.mode_tables and cmp.rate_loop is not None:
        dr = d.design(at_rate=True)
        out.append(
            f"At {cmp.rate_loop.fs_hz:.0f} Hz the {d.scheme} attenuates mode {m} by "
            + _per_configuration(d.plant_set, dr.evaluation, m)
        )
    for key, rows in d.mode_tables.items():
        others = [
            (r["attenuation_db"], t["configuration"], r["name"])
            for t in rows
            for r in t["modes"]
            if r["mode"] not in targets
        ]
        if others:
            worst = min(others)
            ev = d.design(at_rate=key == "at_rate").evaluation
            s0 = ev.sensitivity["sampled"]["S_at_dc_db"]
            out.append(
                f"{'At the rate that works' if key == 'at_rate' else f'At {fs:g} Hz'} the "
                f"untargeted modes change by {worst[0]:.2f} dB at worst ({worst[2]}, "
                f"{worst[1]}; negative: amplified) -- a design for the target modes alone "
                "does not constrain them (pass them as later target modes to cap them); "
                f"the static amplification 1/(1 - lambda) of lambda = {ev.dc.loop_gain:.3g} "
                f"is {s0:.1f} dB"
            )
    for k, c in d.chirps.items():
        out.append(
            f"Chirp {c.band_hz[0]:.0f}-{c.band_hz[1]:.0f} Hz, {c.amplitude:g} V at "
            f"{c.configuration} ("
            + ("at the rate that works, " if k == "at_rate" else "")
            + f"{c.fs_hz:.0f} Hz): peak control voltage {c.peak_control_voltage:.3g} V "
            + (
                f"EXCEEDS the {c.voltage_limit:g} V amplifier limit"
                if c.exceeds_limit
                else f"within the {c.voltage_limit:g} V amplifier limit"
            )
            + f"; peak output reduced by {c.peak_reduction_db():.2f} dB"
        )
    return tuple(out)


def design_pkm_link(
    plants: PKMLinkFamily,
    *,
    schemes: Sequence[str] = SCHEMES,
    target_modes: Sequence[int] = (3,),
    loop: SampledLoop | None = None,
    options: TuningOptions | None = None,
    zeta_range: ArrayLike | None = None,
    scheme: str = "modified-irc",
    rate_search: bool = True,
    chirp_s: float = 1.0,
    voltage_limit: float = AMPLIFIER_LIMIT_V,
) -> PKMLinkDesign:
    """Design the IRC schemes for all configurations of the PKM link on the sampled loop.

    Parameters
    ----------
    plants : PKMLinkFamily
        From :func:`flexpkm.piezo.machine_link.pkm_link_family` (mode 3 = the bending set).
    schemes : sequence of str
        IRC schemes compared; ``scheme`` must be one of them.
    target_modes : sequence of int
        1-based target modes (thesis: the bending set, mode 3).
    loop : SampledLoop, optional
        Default ``SampledLoop()`` (thesis: 4 kHz, one sample, Bessel 2.5 kHz).
    options : TuningOptions, optional
        Default ``TuningOptions(n_check=0)`` for a finite set (its vertices are all its
        members; random draws would repeat them).
    zeta_range : array_like, optional
        Damping range of :func:`configuration_set` (default each member's own).
    scheme : str
        The scheme of the mode tables and the chirp.
    rate_search : bool
        Find the lowest rate that works and design there too.
    chirp_s : float
        Duration of the chirp responses [s] (0: none).
    voltage_limit : float
        Amplifier limit [V].

    Returns
    -------
    PKMLinkDesign

    References
    ----------
    Thesis section 5.4.2, Figs 5.14-5.15.
    """
    from flexpkm.piezo.machine_link import PKMLinkFamily

    if not isinstance(plants, PKMLinkFamily):
        raise InputError(f"plants must be a PKMLinkFamily, got {type(plants).__name__}")
    if scheme not in schemes:
        raise InputError(f"scheme {scheme!r} must be one of schemes {list(schemes)}")
    pset = configuration_set(plants, zeta_range=zeta_range)
    lp = SampledLoop() if loop is None else loop
    o = TuningOptions(n_check=0 if pset.finite else 400) if options is None else options
    cmp = compare_schemes(
        pset, schemes, target_modes=target_modes, loop=lp, options=o, rate_search=rate_search
    )
    targets = cmp.target_modes
    m = targets[0]
    all_modes = tuple(range(1, pset.n_modes + 1))
    f_m = float(np.mean(plants.family.omega[:, m - 1])) / (2 * np.pi)
    hd = float(hold_delay_phase_deg([f_m], lp.fs_hz, lp.delay_samples)[0])
    fixed = None
    if rate_search and cmp.rates and lp.aa_cutoff_hz is not None:
        fixed = lowest_sample_rate(pset, m, "standard-irc", loop=lp, options=o, aa_follows_fs=False)
    tables: dict[str, list[dict[str, Any]]] = {}
    chirps: dict[str, ChirpResponse] = {}
    cd = check_real("chirp_s", chirp_s, lo=0.0, hi=60.0)
    for key, at_rate in (("at_fs", False), ("at_rate", True)):
        if at_rate and cmp.rate_loop is None:
            continue
        des = cmp.design(scheme, at_rate=at_rate)
        ev = evaluate_design(des.controller, pset, all_modes, loop=des.evaluation.loop, options=o)
        tables[key] = mode_table(ev, plants.set_names)
        if cd > 0:
            f_hi = float(np.max(plants.family.omega[:, m - 1])) / (2 * np.pi)
            band = (0.0, min(1.25 * f_hi, 0.45 * ev.loop.fs_hz))
            chirps[key] = chirp_response(
                ev, plants.family.nominal, band_hz=band, duration_s=cd, voltage_limit=voltage_limit
            )
    d = PKMLinkDesign(
        plants=plants,
        plant_set=pset,
        comparison=cmp,
        scheme=scheme,
        rate_fixed_filter=fixed,
        mode_tables=tables,
        chirps=chirps,
        hold_delay_deg=hd,
        filter_deg=_filter_phase_deg(f_m, lp),
    )
    return PKMLinkDesign(**{**d.__dict__, "findings": _findings(d, targets)})
