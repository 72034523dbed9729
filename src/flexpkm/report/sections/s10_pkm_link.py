"""Report section: the smart link inside the machine (thesis section 5.4.2).

The PKM-link plant per configuration of Table 5.2 and its fit to Fig. 5.13, one IRC
controller's sampled closed loop in all of them with the sample rate that makes it work,
and the real-time run's latency histogram.

References
----------
Thesis section 5.4.2, Table 5.2, Figs 5.11-5.15.
"""

from __future__ import annotations

import dataclasses
import html

import numpy as np

from flexpkm.report import ReportContext, Section, table_html

ORDER = 100
TITLE = "The smart link inside the machine: PKM-link plant, one controller, real-time run"

TABLE_5_2 = ("T52-Home", "T52-AA", "T52-BB", "T52-CC")


def build(ctx: ReportContext) -> Section:
    """Plant family, design at 4 kHz, sample-rate study, RT run (skipped under quick)."""
    from flexpkm.control import compare_schemes, discretise
    from flexpkm.control.pkm_link import (
        design_pkm_link,
        sample_rate_study,
        sampled_attenuation_db,
    )
    from flexpkm.control.runtime import sampled_loop
    from flexpkm.models import load_model
    from flexpkm.piezo.machine_link import pkm_link_family
    from flexpkm.plotting.pkm_link import save_design_plot, save_family_plot

    model = load_model("prototype3_smartlink", kind="pkmlink")
    assert model.machine.structure is not None  # schema-validated
    fam = pkm_link_family(model, TABLE_5_2)
    fig1 = "s10_pkm_link_plants.png"
    save_family_plot(fam, ctx.figure_path(fig1))
    f = fam.set_freq_hz
    inside = fam.inside_thesis_ranges()
    rows = []
    for i, name in enumerate(fam.configurations):
        p = fam.plants[i]
        rows.append(
            [name]
            + [f"{f[i, k]:.1f}{'' if inside[i, k] else ' (out)'}" for k in range(f.shape[1])]
            + [float(fam.family.residues[i, 2]), float(p.static_gain[0, 0]), p.system.n_modes]
        )
    rng = ["" if r is None else f"{r[0]:g}-{r[1]:g}" for r in fam.thesis_hz]
    rows.append(["Fig. 5.13 [T]", *rng, "", "", ""])
    rows.append(["spread (max-min)/mean", *[f"{100 * s:.1f} %" for s in fam.spread()], "", "", ""])
    header = [
        "configuration",
        *[f"{n} [Hz]" for n in fam.set_names],
        "bending residue F",
        "G(0) [V/V]",
        "modes < 5 kHz",
    ]
    fs_design = 4000.0
    design = design_pkm_link(fam.family, fs_hz=fs_design)
    drows = []
    for s, r in enumerate(design.study.schemes):
        cont = float(np.min(r.frf.attenuation_db[:, 2]))
        samp = design.sampled_attenuation[s, :, 0]
        stable = bool(np.all(design.sampled_stable[s]))
        drows.append(
            [
                r.controller.scheme,
                ", ".join(f"{k}={v:.4g}" for k, v in r.controller.to_dict().items()),
                cont,
                f"{np.min(samp):.2f}" if stable else "UNSTABLE",
            ]
        )
    # the same design with the sampled loop in the tuning (the existing tuner at 4 kHz)
    tuned = compare_schemes(fam.family, ["modified-irc"], target_modes=(3,), fs_hz=fs_design)
    t_att, t_stable = sampled_attenuation_db(tuned.schemes[0].discrete, fam.family, (3,))
    rates = [4000.0, 8000.0, 12000.0]
    if not ctx.quick:
        rates = [4000.0, 6000.0, 8000.0, 12000.0, 16000.0, 24000.0]
    studies = {rule: sample_rate_study(design, rates, aa_rule=rule) for rule in ("scaled", "fixed")}
    srows = []
    for q, fs in enumerate(rates):
        row: list[object] = [f"{fs:g}"]
        for rule in ("scaled", "fixed"):
            st = studies[rule]
            ok = bool(np.all(st.stable[q]))
            row += [
                f"{st.aa_cutoff_hz[q]:g}",
                f"{np.min(st.sampled_attenuation[q]):.2f}" if ok else "UNSTABLE",
            ]
        row += [float(studies["scaled"].hold_delay_deg[q])]
        srows.append(row)
    fs_ok = studies["scaled"].lowest_working_fs_hz
    fs_ok_fixed = studies["fixed"].lowest_working_fs_hz
    fig2 = None
    if fs_ok is not None:
        # the same continuous design, discretised as in the sample-rate study
        f_t = float(fam.family.omega[:, 2].mean()) / (2 * np.pi)
        ctrl = design.study.scheme("modified-irc").controller
        dctrl = discretise(ctrl, fs_ok, "prewarp", prewarp_hz=min(f_t, 0.45 * fs_ok))
        d_ok = dataclasses.replace(design, fs_hz=fs_ok)
        loops = {
            name: sampled_loop(dctrl, fam.family, i, aa_cutoff_hz=0.625 * fs_ok)
            for i, name in enumerate(fam.configurations)
        }
        fig2 = "s10_pkm_link_closed_loops.png"
        save_design_plot(d_ok, loops, ctx.figure_path(fig2))
    rt_html, fig3 = _rt_part(ctx, tuned.schemes[0].discrete, fam.family)
    d0 = design.to_dict()
    g0 = np.array([p.static_gain[0, 0] for p in fam.plants])
    rest = fam.family.residues[:, 3] / fam.family.omega[:, 3] ** 2
    share = 1.0 - float(np.mean(rest / g0))
    body = (
        "<p>Prototype III with one smart link (thesis section 5.4.2, Fig. 5.11): link 1 is "
        "an aluminium bar with the three PZT pairs of the chapter-4 smart link, meshed "
        "segment by segment (bare bar, laminate) inside the whole-machine frame of each "
        "configuration of Table 5.2 (model <code>prototype3_smartlink</code>, "
        "<code>flexpkm.piezo.machine_link</code>). Each pair's second transducer senses "
        "over its full length, so B = C<sup>T</sup> and the plant is exactly collocated in "
        "every configuration (residues &ge; 0, FE zeros interlacing the poles: tested). "
        "Three parameters the text lost were fitted, one per set of Fig. 5.13, so that the "
        "geometric mean of each set over the four configurations is the centre of its "
        "measured range (<code>tests/reference/pkmlink_fit.py</code>): the bar's depth in "
        f"its bending plane ({model.link.beam.thickness * 1e3:.1f} mm) for the bending set, "
        "the pre-sliding stiffness of the revolute bearings "
        f"({model.revolute_rotational_stiffness:.3g} N m/rad) for the first set (platform "
        "modes in which the links turn about their revolutes) and the rail-carriage "
        f"stiffness ({model.machine.structure.rail_stiffness:.3g} N/m) for the second "
        "(the smart link's chain rocking on its carriage). The spreads "
        "are the model's prediction: the first set moves with the configuration, the "
        "bending set by a few per cent, the rail set hardly (Fig. 5.13 spreads it "
        "over 368-465 Hz while the text calls the low sets configuration-independent).</p>"
        + table_html(header, rows)
        + f'<img src="{fig1}" alt="PKM-link plants">'
        + "<p>The family for control (<code>pkm_link_family</code>) keeps each set's mode "
        "and a static-correction term for the rest: the three sets carry "
        f"{100 * share:.0f} % of G(0), the local strain of the PZT segment the rest; "
        "without it an IRC feed-through chosen from the modes alone would not satisfy "
        "&Delta; &lt; -G(0).</p>"
        + f"<p><b>One controller for all configurations at the thesis's {fs_design:g} Hz.</b> "
        "Designed on the continuous loop (the thesis's procedure) and judged in the "
        "sampled loop (ZOH, one-sample delay, 4-pole Bessel at 2.5 kHz): the bending set "
        f"sits at 0.65 of the Nyquist frequency, where hold and delay cost "
        f"{d0['hold_delay_phase_deg'][0]:.0f}&deg; and the filter "
        f"{-d0['aa_filter_phase_deg'][0]:.0f}&deg;. Worst case over the four "
        "configurations:</p>"
        + table_html(
            ["scheme", "parameters", "continuous att. [dB]", "4 kHz sampled att. [dB]"], drows
        )
        + "<p>With the sampled loop inside the tuning (the existing tuner at 4 kHz) the "
        "modified IRC is "
        + ("stable" if bool(np.all(t_stable)) else "UNSTABLE")
        + f" but changes the bending set by {float(np.nanmin(t_att)):.1f} dB (negative: "
        "amplified). The thesis's 0-1000 Hz chirp does not reach the set at all. What the "
        "thesis's set-up could not do, a faster loop does: the same continuous design, "
        "discretised (Tustin prewarped at the set) at higher rates:</p>"
        + table_html(
            [
                "fs [Hz]",
                "AA cut-off (0.625 fs) [Hz]",
                "worst att. [dB]",
                "AA cut-off (thesis) [Hz]",
                "worst att. [dB]",
                "hold + delay [deg]",
            ],
            srows,
        )
        + f"<p>Lowest rate at which the sampled loop is stable in every configuration and "
        f"delivers 90 % of the continuous attenuation: "
        f"<b>{'none in the list' if fs_ok is None else f'{fs_ok:g} Hz'}</b> with the filter "
        f"scaled to the rate, "
        f"<b>{'none in the list' if fs_ok_fixed is None else f'{fs_ok_fixed:g} Hz'}</b> with "
        "the thesis's 2.5 kHz filter.</p>"
        + (f'<img src="{fig2}" alt="closed loops">' if fig2 else "")
        + rt_html
    )
    figs = tuple(x for x in (fig1, fig2, fig3) if x)
    return Section(TITLE, body, figs)


def _rt_part(ctx: ReportContext, dctrl: object, family: object) -> tuple[str, str | None]:
    """The real-time run of the 4 kHz design at T52-Home (skipped under quick / no cc)."""
    from flexpkm.control.runtime import run_rt, sampled_loop
    from flexpkm.errors import DependencyMissingError
    from flexpkm.plotting.pkm_link import save_rt_plot

    if ctx.quick:
        return (
            "<p class='note'>Real-time run: skipped in the quick report (its latency depends "
            "on the machine; <code>flexpkm rt</code> runs it).</p>",
            None,
        )
    loop = sampled_loop(dctrl, family, 0)  # type: ignore[arg-type]
    w3 = float(family.omega[0, 2]) / (2 * np.pi)  # type: ignore[attr-defined]
    try:
        rep = run_rt(loop, duration_s=2.0, bands_hz={"bending": (0.85 * w3, 1.15 * w3)})
    except DependencyMissingError as exc:
        return f"<p class='note'>Real-time run skipped: {html.escape(str(exc))}.</p>", None
    fig = "s10_pkm_link_rt.png"
    save_rt_plot(rep, ctx.figure_path(fig))
    d = rep.to_dict()
    lat = d["latency_us"]
    att = d["attenuation_db"]["bending"]
    warn = "".join(f"<li>{html.escape(w)}</li>" for w in d["warnings"])
    text = (
        "<p><b>Real-time run</b> (<code>flexpkm rt</code>): the 4 kHz modified IRC's C header "
        "and the ZOH plant of T52-Home in one C99 program on an absolute-deadline loop "
        f"(clock_nanosleep; SCHED_FIFO {d['sched_fifo']}, mlockall {d['mlockall']}), "
        f"{d['steps']} steps: wake-up latency p50 {lat['p50']:.1f} us, p99 {lat['p99']:.1f} "
        f"us, max {lat['max']:.1f} us; {d['deadline_misses']} deadline misses; "
        f"{d['compute_ns_per_step']:.0f} ns of computation per step (budget "
        f"{d['budget_ns'] / 1e3:.0f} us). Deterministic output vs the Python loop: "
        f"{d['max_abs_diff_vs_python']:.2g} V. Bending-set attenuation measured from the run "
        f"{att['measured']:.4f} dB, predicted {att['predicted']:.4f} dB.</p>"
        + (f"<ul>{warn}</ul>" if warn else "")
        + f'<img src="{fig}" alt="RT latency histogram">'
    )
    return text, fig
