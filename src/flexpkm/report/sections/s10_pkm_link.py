"""Report section: the smart link inside the machine (thesis section 5.4.2).

The PKM-link plant per configuration of Table 5.2 and its fit to Fig. 5.13, one IRC
controller for all of them designed on the sampled loop over the configuration set (at
4 kHz and at the lowest rate that works), the per-configuration mode tables, and the
real-time run's latency histogram.

References
----------
Thesis section 5.4.2, Table 5.2, Figs 5.11-5.15.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

import numpy as np

from flexpkm.report import Claim, ReportContext, Section, table_html

ORDER = 100
TITLE = "The smart link inside the machine: PKM-link plant, one controller, real-time run"

TABLE_5_2 = ("T52-Home", "T52-AA", "T52-BB", "T52-CC")
#: "Do not undergo significant changes with configuration" (section 5.4.2, the two low
#: sets): a spread (max - min)/mean below 5 %.
STEADY = 0.05


def _claims(
    names: Sequence[str],
    freq: Any,
    thesis_hz: Sequence[tuple[float, float] | None],
    inside: Any,
    spread: Any,
    suppression: dict[str, tuple[float, float]],
    attainable_db: float,
) -> list[Claim]:
    """Fig. 5.13's three mode sets and section 5.4.2's statements, computed.

    ``suppression``: per loop (label) the modified IRC's worst-case sampled attenuation of
    the bending set [dB] and the loop's rate [Hz].
    """
    claims: list[Claim] = []
    for k, (name, rng) in enumerate(zip(names, thesis_hz, strict=True)):
        if rng is None:
            continue
        claims.append(
            Claim(
                ref=f"Fig. 5.13: the {name} set at {rng[0]:g}–{rng[1]:g} Hz",
                thesis=f"open-loop modes of the PKM link between {rng[0]:g} and {rng[1]:g} Hz",
                ours=bool(np.all(inside[:, k])),
                kind="trend",
                detail=", ".join(f"{float(v):.0f}" for v in freq[:, k])
                + " Hz over Table 5.2's configurations",
                fitted=True,
                note="one [E] stiffness per set was fitted so that the set's geometric mean is "
                "the centre of the range",
            )
        )
    low = [float(spread[k]) for k in range(min(2, len(spread)))]
    claims.append(
        Claim(
            ref="section 5.4.2: the low sets do not change with configuration",
            thesis="the 1st and 2nd sets of modes do not undergo significant changes with "
            "configuration (joint clearances)",
            ours=bool(low) and max(low) < STEADY,
            kind="trend",
            detail="spread (max-min)/mean "
            + ", ".join(f"{n}: {100 * v:.1f} %" for n, v in zip(names, low, strict=False))
            + f"; threshold {100 * STEADY:g} %",
            note="Fig. 5.13's own ranges span 40 % and 23 %: the text and the figure disagree",
        )
    )
    for label, (att, fs) in suppression.items():
        claims.append(
            Claim(
                ref=f"section 5.4.2 (Fig. 5.14): the bending set suppressed, {label}",
                thesis="the 3rd set (link bending) is suppressed by the proposed IRC in every "
                "configuration",
                ours=bool(att >= attainable_db),
                kind="trend",
                detail=f"modified IRC, worst case over the configurations {att:.2f} dB in the "
                f"sampled loop at {fs:.0f} Hz; threshold {attainable_db:g} dB",
                note="the set sits at 0.66 of the Nyquist frequency at 4 kHz (parameters.md)"
                if fs <= 4000.0
                else "the lowest rate at which the worst case reaches the threshold; the "
                "thesis ran 4 kHz",
            )
        )
    return claims


def _design_rows(designs: object, m: int) -> list[list[object]]:
    from flexpkm.control.irc import gains_text

    rows: list[list[object]] = []
    for d in designs:  # type: ignore[attr-defined]
        ev = d.evaluation
        rows.append(
            [
                d.controller.scheme,
                gains_text(d.controller.to_dict()),
                f"{ev.worst(m)[0]:.2f}",
                f"{ev.worst(m, continuous=True)[0]:.2f}",
                f"{ev.dc.loop_gain:.3g}",
                f"{float(np.max(ev.spectral_radius)):.5f}",
                "yes" if ev.stable_for_all_plants else "NO",
            ]
        )
    return rows


def build(ctx: ReportContext) -> Section:
    """Plant family, robust design at 4 kHz and at the lowest rate that works, RT run."""
    from flexpkm.control.pkm_link import design_pkm_link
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
    g0 = fam.family.dc_gain()
    rows = []
    for i, name in enumerate(fam.configurations):
        p = fam.plants[i]
        rows.append(
            [name]
            + [f"{f[i, k]:.1f}{'' if inside[i, k] else ' (out)'}" for k in range(f.shape[1])]
            + [float(fam.family.residues[i, 2]), float(g0[i]), p.system.n_modes]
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
    design = design_pkm_link(fam)
    cmp = design.comparison
    fs0 = cmp.loop.fs_hz
    head = [
        "scheme",
        "parameters",
        "worst sampled att. [dB]",
        "worst continuous att. [dB]",
        "DC loop gain λ",
        "max spectral radius",
        "stable, all configurations",
    ]
    fig2 = "s10_pkm_link_closed_loops.png"
    save_design_plot(design, ctx.figure_path(fig2))
    key = "at_rate" if "at_rate" in design.mode_tables else "at_fs"
    mrows = []
    for t in design.mode_tables[key]:
        for r in t["modes"]:
            ol, cl = r["open_loop"], r["closed_loop"]
            mrows.append(
                [
                    t["configuration"],
                    r["name"],
                    f"{ol['freq_hz']:.1f}",
                    f"{ol['zeta']:.4f}",
                    f"{cl['freq_hz']:.1f}",
                    f"{cl['zeta']:.4f}",
                    f"{r['attenuation_db']:.2f}",
                ]
            )
    cert = design.certificate(at_rate=key == "at_rate")
    rt_design = design.design(at_rate=key == "at_rate")
    rt_html, fig3 = _rt_part(ctx, rt_design.evaluation, fam.family)
    d_share = float(np.mean(fam.family.feedthrough / g0))
    fs_txt = "" if cmp.rate_loop is None else f"{cmp.rate_loop.fs_hz:.0f} Hz"
    body = (
        "<p>Prototype III with one smart link (thesis section 5.4.2, Fig. 5.11): link 1 is "
        "an aluminium bar with the three PZT pairs of the chapter-4 smart link, meshed "
        "segment by segment (bare bar, laminate) inside the whole-machine frame of each "
        "configuration of Table 5.2 (model <code>prototype3_smartlink</code>, "
        "<code>flexpkm.piezo.machine_link</code>). Each pair's first transducer actuates and "
        "its second one senses over its full length, so B = C<sup>T</sup> and the plant is "
        "exactly collocated in every configuration (residues &ge; 0, FE zeros interlacing "
        "the poles: tested). "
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
        + "<p>The plant set for control is the four configurations "
        "(<code>flexpkm.control.ConfigurationSet</code>): each set's mode and a feed-through "
        f"D carrying the static gain of every other mode ({100 * d_share:.0f} % of G(0), "
        "the local strain of the PZT segment), so that every member's G(0) is the FE "
        "model's. The set is finite, so its largest static gain is exact and its vertices "
        "are all its members: the negative-imaginary DC condition at max G(0) proves the "
        "continuous loops stable, the closed-loop eigenvalues of every member's sampled "
        "loop prove the sampled loops stable.</p>"
        + f"<p><b>One controller for all configurations at the thesis's {fs0:g} Hz</b>, "
        "each scheme tuned for the worst-case attenuation of the bending set in the "
        "sampled loop (ZOH, one-sample delay, 4-pole Bessel at 2.5 kHz; "
        "<code>flexpkm.control.compare_schemes</code>): the set sits at 0.66 of the Nyquist "
        f"frequency, where hold and delay cost {design.hold_delay_deg:.0f}&deg; and the "
        f"filter {-design.filter_deg:.0f}&deg;.</p>"
        + table_html(head, _design_rows(cmp.designs, 3))
        + (
            f"<p><b>At {fs_txt}</b> (the lowest rate at which the bending set reaches "
            f"{cmp.options.attainable_db:g} dB worst case, the filter scaled with the "
            "rate):</p>" + table_html(head, _design_rows(cmp.designs_at_rate, 3))
            if cmp.rate_loop is not None
            else ""
        )
        + "<ul>"
        + "".join(f"<li>{html.escape(x)}</li>" for x in design.findings)
        + "</ul>"
        + f"<p>Stability certificate: {html.escape(cert['continuous'])}; "
        f"{html.escape(cert['sampled'])}.</p>"
        + f"<p>Open- and closed-loop modes per configuration ({design.scheme}, "
        f"{'at ' + fs_txt if key == 'at_rate' else f'at {fs0:g} Hz'}; closed-loop poles "
        "of the sampled loop as s = fs ln z, the one nearest each open-loop pole; the attenuation "
        "is that of the peak of |y/d| in the mode's band):</p>"
        + table_html(
            [
                "configuration",
                "mode",
                "open f [Hz]",
                "open ζ",
                "closed f [Hz]",
                "closed ζ",
                "attenuation [dB]",
            ],
            mrows,
        )
        + f'<img src="{fig2}" alt="closed loops">'
        + rt_html
    )
    figs = tuple(x for x in (fig1, fig2, fig3) if x)
    suppression = {}
    for label, designs, loop in (
        ("thesis's 4 kHz", cmp.designs, cmp.loop),
        ("lowest working rate", cmp.designs_at_rate, cmp.rate_loop),
    ):
        mod = [d for d in designs if d.controller.scheme == "modified-irc"]
        if mod and loop is not None:
            suppression[label] = (float(mod[0].evaluation.worst(3)[0]), float(loop.fs_hz))
    claims = _claims(
        fam.set_names,
        f,
        fam.thesis_hz,
        inside,
        fam.spread(),
        suppression,
        float(cmp.options.attainable_db),
    )
    return Section(TITLE, body, figs, claims=tuple(claims))


def _rt_part(ctx: ReportContext, ev: object, family: object) -> tuple[str, str | None]:
    """The real-time run of the design at T52-Home (skipped under quick / no cc)."""
    from flexpkm.control.runtime import run_rt, sampled_loop
    from flexpkm.errors import DependencyMissingError
    from flexpkm.plotting.pkm_link import save_rt_plot

    if ctx.quick:
        return (
            "<p class='note'>Real-time run: skipped in the quick report (its latency depends "
            "on the machine; <code>flexpkm rt</code> runs it).</p>",
            None,
        )
    lp = ev.loop  # type: ignore[attr-defined]
    loop = sampled_loop(ev.discrete, family, 0, aa_cutoff_hz=lp.aa_cutoff_hz)  # type: ignore[attr-defined, arg-type]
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
        f"<p><b>Real-time run</b> (<code>flexpkm rt</code>): the {lp.fs_hz:.0f} Hz modified "
        "IRC's C header and the ZOH plant of T52-Home in one C99 program on an "
        "absolute-deadline loop "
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
