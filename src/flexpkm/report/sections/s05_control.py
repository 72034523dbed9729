"""Report section: robust IRC over plant sets, judged on the sampled loop (thesis ch. 5).

Every number comes from :func:`flexpkm.control.compare_schemes`,
:func:`flexpkm.control.mimo.mimo_study` and the plant sets of :mod:`flexpkm.control`.

References
----------
Thesis ch. 5: eq. (5.2)-(5.11), Table 5.1, Figs 5.6-5.10, 5.15; section 6.2.
"""

from __future__ import annotations

import html
import math
from typing import Any

import numpy as np

from flexpkm.report import Claim, ReportContext, Section, table_html

ORDER = 50
TITLE = "Robust vibration control of the smart link: IRC over plant sets, sampled loop"


def _fin(v: float | None, spec: str = ".3g") -> str:
    return "none" if v is None or not np.isfinite(v) else format(v, spec)


def _design_rows(cmp: Any) -> list[list[Any]]:
    from flexpkm.control.irc import gains_text

    rows = []
    designs = list(cmp.designs) + list(cmp.designs_at_rate)
    gms = {**{("4k", k): v for k, v in cmp.gain_margins.items()}}
    gms.update({("rate", k): v for k, v in cmp.gain_margins_at_rate.items()})
    for d in designs:
        ev = d.evaluation
        at_rate = d in cmp.designs_at_rate
        tag = "rate" if at_rate else "4k"
        att = []
        for m in ev.target_modes:
            a_s, _ = ev.worst(m)
            a_c, _ = ev.worst(m, continuous=True)
            att.append(f"mode {m}: {a_s:.2f} ({a_c:.2f})")
        ref = ev.reference
        ref_txt = ""
        if ref is not None:
            j = ev.target_modes.index(min(ev.target_modes))
            ref_txt = ", ".join(
                f"{lab} {v:.1f}" for lab, v in zip(ref[0], ref[1][:, j], strict=True)
            )
        sens = ev.sensitivity["sampled"]
        rows.append(
            [
                f"{ev.loop.fs_hz:.0f}",
                d.controller.scheme,
                gains_text(d.controller.to_dict()),
                f"{ev.dc.loop_gain:.3f} ({'yes' if ev.dc.guaranteed else 'NO'})",
                ("stable" if ev.sampled_stable else "UNSTABLE")
                + f", GM {_fin(gms[(tag, d.controller.scheme)])}",
                "; ".join(att),
                ref_txt,
                f"{sens['S']['peak_db']:.1f} at {sens['S']['at_hz']:.0f} Hz",
            ]
        )
    return rows


_DESIGN_HEADER = [
    "fs [Hz]",
    "scheme",
    "parameters",
    "DC loop gain lambda (continuous guaranteed)",
    "sampled loop over the set (gain margin)",
    "worst-case attenuation, sampled (continuous) [dB]",
    "mode 1 on the reference plants, sampled [dB]",
    "physical |S| max (sampled)",
]


#: "Comparable" / "approximately similar" attenuation (section 5.4.1): within 3 dB.
COMPARABLE_DB = 3.0
#: "Almost the entire frequency range" (Fig. 5.9): at least 90 % of 0-1000 Hz.
ALMOST_ALL = 0.9
#: Fig. 5.7a: "at least 10 dB" on mode 1 at 1x and 4x.
MODE1_DB = 10.0


def thesis_claims(cmp: Any) -> list[Claim]:
    """Section 5.4.1's statements on the three IRC schemes, judged on the sampled loop."""
    ds = {d.controller.scheme: d for d in cmp.designs}
    st, rs, mod = (ds.get(k) for k in ("standard-irc", "resonance-shifted-irc", "modified-irc"))
    fs = f"{cmp.loop.fs_hz:g} Hz sampled loop, worst case over the set"

    def att(d: Any, m: int) -> float:
        return (
            float(d.evaluation.worst(m)[0]) if d is not None and m in cmp.target_modes else math.nan
        )

    claims: list[Claim] = []
    ref = st.evaluation.reference if st is not None else None
    if ref is not None and 1 in cmp.target_modes:
        j = cmp.target_modes.index(1)
        vals = ref[1][:, j]
        claims.append(
            Claim(
                ref="section 5.4.1 (Fig. 5.7a): standard IRC, mode 1 at 1x and 4x",
                thesis=f"the standard IRC attenuates the first mode at 1X and 4X by at least "
                f"{MODE1_DB:g} dB",
                ours=bool(np.all(vals >= MODE1_DB)),
                kind="trend",
                detail=", ".join(f"{lab} {v:.1f} dB" for lab, v in zip(ref[0], vals, strict=True))
                + f" (reference plants, sampled); worst over the set {att(st, 1):.1f} dB",
            )
        )
    a = {n: (att(d, 1), att(d, 3)) for n, d in (("st", st), ("rs", rs), ("mod", mod))}
    trends = [
        (
            "standard IRC: less on mode 3 than on mode 1",
            "the standard IRC provides less attenuation for the 3rd mode (limited bandwidth)",
            a["st"][1] < a["st"][0],
            f"mode 1 {a['st'][0]:.2f} dB, mode 3 {a['st'][1]:.2f} dB",
        ),
        (
            "resonance-shifted IRC improves mode 3",
            "with the resonance-shifted IRC the attenuation of the 3rd mode improves",
            a["rs"][1] > a["st"][1],
            f"mode 3: {a['rs'][1]:.2f} vs standard {a['st'][1]:.2f} dB",
        ),
        (
            "resonance-shifted IRC comparable on mode 1",
            "the attenuation of the 1st mode is comparable to the standard IRC's",
            abs(a["rs"][0] - a["st"][0]) <= COMPARABLE_DB,
            f"mode 1: {a['rs'][0]:.2f} vs {a['st'][0]:.2f} dB; threshold {COMPARABLE_DB:g} dB",
        ),
        (
            "proposed IRC similar to the resonance-shifted one",
            "the proposed IRC's attenuation of modes 1 and 3 is approximately that of the "
            "resonance-shifted IRC",
            max(abs(a["mod"][0] - a["rs"][0]), abs(a["mod"][1] - a["rs"][1])) <= COMPARABLE_DB,
            f"modes 1, 3: {a['mod'][0]:.2f}, {a['mod'][1]:.2f} vs {a['rs'][0]:.2f}, "
            f"{a['rs'][1]:.2f} dB; threshold {COMPARABLE_DB:g} dB",
        ),
        (
            "modes 1 and 3 attenuated by the proposed IRC",
            "the proposed IRC attenuates the targeted modes 1 and 3",
            min(a["mod"]) >= cmp.options.attainable_db,
            f"modes 1, 3: {a['mod'][0]:.2f}, {a['mod'][1]:.2f} dB; threshold "
            f"{cmp.options.attainable_db:g} dB",
        ),
    ]
    for ref_txt, thesis, ok, detail in trends:
        claims.append(
            Claim(
                ref=f"section 5.4.1 (Fig. 5.7): {ref_txt}",
                thesis=thesis,
                ours=None if not math.isfinite(sum(v for p in a.values() for v in p)) else ok,
                kind="trend",
                detail=f"{detail}; {fs}",
                note="each scheme tuned for itself on the set (the thesis's (k, p, Delta), K "
                "are lost)",
            )
        )
    th = cmp.thesis
    if th is not None:
        ks = th.K_sampled
        claims += [
            Claim(
                ref="section 5.4.1 (Fig. 5.9): proposed IRC more robust, QFT loop",
                thesis="the proposed IRC has less sensitivity and improved robustness than the "
                "resonance-shifted IRC for almost the entire frequency range",
                ours=th.fraction_lower_qft_T >= ALMOST_ALL,
                kind="trend",
                detail=f"QFT-loop |T| lower on {th.fraction_lower_qft_T:.0%} of 0–1000 Hz at "
                f"K = {th.K:.3g}; threshold {ALMOST_ALL:.0%}",
                note="the thesis's procedure (shared (k, p, Delta), one K) on its QFT loop "
                "C(G + Delta), not the physical loop",
            ),
            Claim(
                ref="sections 5.2.3, 5.4.1: proposed IRC stable for more gains, sampled loop",
                thesis="the proposed IRC's smaller equivalent plant improves its robust "
                "stability over the resonance-shifted IRC (whose gain range its root locus "
                "bounds)",
                ours=bool(ks["modified-irc"] > ks["resonance-shifted-irc"]),
                kind="trend",
                detail=f"largest stable K in the sampled loop {ks['modified-irc']:.3g} vs "
                f"{ks['resonance-shifted-irc']:.3g}",
            ),
        ]
    if rs is not None and mod is not None:
        w = np.geomspace(1.0, cmp.loop.nyquist, 300)
        fa, fb = rs.controller.feedback_frf(w), mod.controller.feedback_frf(w)
        diff = float(np.max(np.abs(fa - fb)) / np.max(np.abs(fb)))
        claims.append(
            Claim(
                ref="section 5.5: proposed IRC more robust, each tuned for itself",
                thesis="the presented IRC scheme has improved robustness over the existing IRC "
                "schemes",
                ours=diff >= 1e-3,
                kind="trend",
                detail=f"the two robust designs' feedback FRFs differ by {diff:.2g} (relative); "
                "identical controllers cannot differ in robustness",
            )
        )
    return claims


def _claims(cmp: Any) -> str:
    """The thesis's claims restated, each sentence conditioned on the computed numbers."""
    ds = {d.controller.scheme: d for d in cmp.designs}
    w = np.geomspace(1.0, cmp.loop.nyquist, 300)
    g0 = cmp.plant_set.dc_gain_bound().value
    out = ["<p>What the thesis's claims become, judged on the sampled loop over the set: "]
    rs, mod, st = (ds.get(k) for k in ("resonance-shifted-irc", "modified-irc", "standard-irc"))
    if rs is not None and mod is not None:
        a, b = rs.controller.feedback_frf(w), mod.controller.feedback_frf(w)
        same = float(np.max(np.abs(a - b)) / np.max(np.abs(b))) < 1e-3
        out.append(
            "tuned each for itself, the modified and the resonance-shifted IRC reach "
            + (
                "the same physical controller, so neither is more robust than the other; "
                if same
                else "different controllers; "
            )
        )
        k_zero = [
            s for s, d in ds.items() if s != "standard-irc" and d.controller.shift_gain * g0 < 1e-3
        ]
        if st is not None and k_zero:
            out.append(
                f"at {cmp.loop.fs_hz:g} Hz the best robust design of {', '.join(k_zero)} has "
                "K &rarr; 0, i.e. it is the standard IRC; "
            )
    r3 = [r for r in cmp.rates if r.mode == 3]
    if r3:
        out.append(
            f"mode 3 cannot be attenuated by {cmp.options.attainable_db:g} dB by any scheme at "
            f"{cmp.loop.fs_hz:g} Hz"
            + (
                f" (from {r3[0].fs_hz:.0f} Hz it can, tuned alone); "
                if np.isfinite(r3[0].fs_hz)
                else "; "
            )
        )
    th = cmp.thesis
    if th is not None:
        ks = th.K_sampled
        better = ks["modified-irc"] > ks["resonance-shifted-irc"]
        out.append(
            "in the thesis's own procedure (shared (k, p, &Delta;), one K) the modified scheme "
            "is stable for every K in continuous time while the resonance-shifted one is not, "
            "but in the sampled loop the modified scheme's stable K range is "
            + ("larger" if better else "not larger")
            + f" ({ks['modified-irc']:.3g} versus {ks['resonance-shifted-irc']:.3g}). "
        )
    ref = st.evaluation.reference if st is not None else None
    if st is not None and ref is not None and 1 in cmp.target_modes:
        j = cmp.target_modes.index(1)
        ok = bool(np.all(ref[1][:, j] >= 10.0))
        out.append(
            "The standard IRC's &ge; 10 dB on mode 1 at 1x and 4x (Fig. 5.7a) "
            + ("holds" if ok else "does not hold")
            + " on the reference plants (nominal damping); the worst case over the whole set "
            f"is {st.evaluation.worst(1)[0]:.1f} dB."
        )
    out.append("</p>")
    return "".join(out)


def build(ctx: ReportContext) -> Section:
    """Tune on the sets, compare the schemes on the sampled loop, MIMO and the tip output."""
    from flexpkm.control import (
        TuningOptions,
        compare_schemes,
        smartlink_tip_mass_set,
        table51_box,
        time_response,
    )
    from flexpkm.control.mimo import mimo_study
    from flexpkm.models import load_model
    from flexpkm.plotting.control import save_study_plot, save_time_response_plot

    quick = ctx.quick
    opts = TuningOptions(n_check=20, max_rounds=2) if quick else TuningOptions()
    mdl = load_model("smartlink", kind="smartlink")
    tip = smartlink_tip_mass_set(mdl)
    trunc = smartlink_tip_mass_set(mdl, static_correction=False)
    g_s = tip.dc_gain_bound().value
    g3 = float(trunc.nominal().dc_gain()[0])
    cmp = compare_schemes(tip, options=opts)
    fig1 = "s05_control_study.png"
    save_study_plot(cmp, ctx.figure_path(fig1))
    std = cmp.design("standard-irc").controller
    tr = time_response(
        std, tip.nominal(), duration=0.5 if quick else 2.0, fs_hz=20000.0, voltage_limit=200.0
    )
    fig2 = "s05_control_chirp.png"
    save_time_response_plot(tr, ctx.figure_path(fig2))
    box = table51_box()
    cmp_box = compare_schemes(
        box, ("standard-irc", "modified-irc"), options=opts, rate_search=False, thesis=False
    )
    mimo = mimo_study(mdl, options=opts, n_random=1 if quick else 12)

    parts: list[str] = []
    parts.append(
        "<p><b>Plant sets, not vertices.</b> Two sets, each a continuum: (1) the smart link "
        "(chapter 4 model, pair 1, three modes) for <em>every</em> tip mass between 1x and "
        "4x and every modal damping ratio between 0.005 and 0.02 [E], with the static "
        "correction of the modes above the third; (2) the box of Table 5.1: every "
        "&omega;<sub>r</sub> and F<sub>r</sub> anywhere between its 1x and 4x values, "
        "independently, and the same damping range. The static correction matters: the "
        f"pair's exact static gain is G<sub>static</sub> = {g_s:.4f} V/V at every tip mass "
        "(the clamped beam is statically determinate: masses do not enter statics), of which "
        f"the three modes carry only {g3:.4f} at 1x ({g3 / g_s:.0%}); the rest, modes above "
        "1000 Hz, acts as a feed-through at low frequency and enters IRC's stability "
        "condition directly.</p>"
    )
    parts.append(
        "<p><b>Continuous-time stability over the whole set, guaranteed.</b> Seen from the "
        "plant every scheme is K<sub>fb</sub>(s) = K &minus; k<sub>int</sub>/(s + "
        "p<sub>eq</sub>). The plant is negative imaginary (positive residues, damping); "
        "G/(1 + KG) stays so; the integrator part is strictly negative imaginary. By the NI "
        "theorem (Lanzon &amp; Petersen 2008) the loop is stable if and only if &lambda; = "
        "G(0) k<sub>int</sub>/((1 + K G(0)) p<sub>eq</sub>) &lt; 1 &mdash; for p = 0 "
        "exactly the thesis's &Delta; &lt; &minus;G<sub>x</sub>(0) &mdash; and &lambda; "
        "grows with G(0), so the condition at sup G(0) over the set holds for every member. "
        f"sup G(0) is {box.dc_gain_bound().value:.4f} for the box (a vertex; the issue's "
        "0.206, versus 0.086 and 0.063 for the thesis's two plants) and G<sub>static</sub> "
        "for the smart-link set. Every design below holds &lambda; &le; 1/1.2 (a 20 % margin "
        "on sup G(0)); the static disturbance amplification is then 1/(1 &minus; &lambda;) = "
        "15.6 dB, reported as the physical |S| at DC.</p>"
    )
    parts.append(
        "<p><b>Sampled loop (the headline).</b> ZOH, one-sample delay, 4-pole Bessel at "
        "2.5 kHz, 4 kHz (section 5.4.2), each plant discretised exactly in partial "
        "fractions. Each scheme is tuned for itself for the worst-case sampled attenuation "
        "of modes 1 and 3 over the set (a deterministic grid of (&lambda;, p<sub>eq</sub>, "
        "K) and compass search; members of a confirmation sample that fall short join the "
        "design template), subject to the DC condition and |1 + L| &ge; 0.5 from fs/20 to "
        "Nyquist; a target mode that cannot be attenuated by 3 dB is capped at 1 dB "
        "amplification. Stability of the sampled loop is established by zero exclusion on "
        "the template and confirmed by the closed-loop eigenvalues of the vertices and "
        f"{opts.n_check} random members. Attenuation = ratio of the largest open- and "
        "closed-loop |y/d| in each mode's band, every peak refined (golden section).</p>"
    )
    parts.append("<h3>Smart-link set (pair 1, 1x-4x)</h3>")
    parts.append(table_html(_DESIGN_HEADER, _design_rows(cmp)))
    th = cmp.thesis
    if th is not None:
        rows = []
        for s, ev in th.evaluations.items():
            rows.append(
                [
                    s,
                    _fin(th.K_continuous[s]),
                    _fin(th.K_sampled[s]),
                    f"{th.K:.3g}",
                    "; ".join(
                        f"mode {m}: {ev.worst(m)[0]:.2f} ({ev.worst(m, continuous=True)[0]:.2f})"
                        for m in ev.target_modes
                    ),
                    f"{th.qft[s].T_peak_db:.2f}",
                ]
            )
        parts.append(
            "<p>The thesis's procedure replayed: the standard design's (k, p, &Delta;) reused "
            "by both shifted schemes with one K.</p>"
            + table_html(
                [
                    "scheme",
                    "largest stable K, continuous (whole set, exact)",
                    "largest stable K, sampled (members)",
                    "K compared",
                    "worst-case attenuation sampled (continuous) [dB]",
                    "QFT-loop |T| peak [dB]",
                ],
                rows,
            )
            + f"<p>At that K the modified scheme's QFT-loop |T| is below the resonance-shifted "
            f"one's on {th.fraction_lower_qft_T:.0%} of 0&ndash;1000 Hz (thesis Fig. 5.9: "
            "&ldquo;almost the entire frequency range&rdquo;). The QFT loop is the thesis's "
            "C(G<sub>x</sub> + &Delta;), not the physical loop.</p>"
        )
    parts.append("<h3>Findings</h3><ul>")
    parts.extend(f"<li>{html.escape(f)}</li>" for f in cmp.findings)
    parts.append("</ul>")
    parts.append(_claims(cmp))
    parts.append("<h3>Table 5.1's box at 4 kHz</h3>")
    parts.append(table_html(_DESIGN_HEADER, _design_rows(cmp_box)))
    parts.append(
        "<p>The box contains physically unrelated combinations (a weak, high mode 1 next to "
        "the strong, low one of the DC vertex), so one controller must be weak for the strong "
        "corner and achieves little on the weak one: the box is far more pessimistic than "
        "the tip-mass continuum it was meant to cover.</p>"
    )
    parts.append("<h3>All three pairs and the tip output (section 6.2)</h3><ul>")
    parts.extend(f"<li>{html.escape(f)}</li>" for f in mimo.statements())
    parts.append("</ul>")
    rows = []
    for name, mev in mimo.evaluations.items():
        w = mev.worst()
        tip_i = mev.output_labels.index("tip")
        rows.append(
            [name, f"{mev.dc_loop_gain:.3f}", "stable" if mev.sampled_stable else "UNSTABLE"]
            + [f"{w[i, r]:.2f}" for i in (0, tip_i) for r in range(3)]
        )
    parts.append(
        table_html(
            ["design", "MIMO lambda", "sampled"]
            + [f"{o} mode {r}" for o in ("sensor 1", "tip") for r in (1, 2, 3)],
            rows,
        )
    )
    parts.append(
        f"<p>Chirp (Fig. 5.15 set-up: 3 V p-p, 0&ndash;1000 Hz on actuator 1), standard IRC on "
        f"the nominal member (continuous simulation): rms reduction "
        f"{tr.rms_reduction_db():.1f} dB, peak control voltage {tr.peak_control_voltage:.2f} V "
        f"(limit 200 V: {'exceeded' if tr.exceeds_limit else 'respected'}).</p>"
        f'<img src="{html.escape(fig1)}" alt="IRC comparison">'
        f'<img src="{html.escape(fig2)}" alt="chirp response">'
    )
    return Section(
        title=TITLE,
        body_html="".join(parts),
        figures=(fig1, fig2),
        claims=tuple(thesis_claims(cmp)),
    )
