"""Report section: tool-tip FRFs of prototypes II and III in the thesis configurations.

References
----------
Thesis ch. 3.2–3.3: Tables 3.1–3.3, Figs 3.8–3.16.
"""

from __future__ import annotations

import math

import numpy as np

from flexpkm.report import Claim, Reduction, ReportContext, Section, table_html

ORDER = 30
TITLE = "Configuration-dependent dynamic stiffness of prototypes II and III"

#: Thesis Table 3.3 [T]: dominant mode frequency of prototype II per configuration [Hz].
THESIS_TABLE_3_3 = {"Home": 104.9, "AA": 130.3, "BB": 100.1, "CC": 102.3}
#: Thesis Fig. 3.15 [T]: first two modes of prototype III at Home [Hz].
THESIS_P3_HOME = (85.0, 157.0)
#: Frequency points over 1–1000 Hz of every FRF.
N_FREQ = Reduction("frequency points over 1–1000 Hz", full=1000, quick=200)
#: Configurations of prototypes II and III (None: all of the model file's).
CONFIGS = Reduction("configurations of prototypes II and III", full=None, quick=("Home", "AA"))
#: Roll angles of the redundancy FRFs [deg].
ROLLS = Reduction(
    "roll angles of the redundancy FRFs [deg]", full=(-15.0, -5.0, 5.0, 15.0), quick=(-15.0, 15.0)
)
#: Tolerance on the prototype frequencies [relative]: a frame model on estimated [E]
#: dimensions against the thesis's CAD FE model; 10 % is what such a model can claim.
FREQ_TOL = 0.10


def _peak_figure(study, path):  # type: ignore[no-untyped-def]
    from flexpkm.plotting import new_figure, save_figure

    fig, ax = new_figure(size=(8.0, 4.0))
    n = len(study.configurations)
    x = np.arange(n)
    rel = study.peak_amplitude / study.peak_amplitude[:, :1]
    for d in range(3):
        ax.bar(x + (d - 1) * 0.27, rel[d], width=0.27, label=f"peak |H_{'xyz'[d] * 2}|")
    ax.set_xticks(x, study.configurations)
    ax.set_ylabel("peak amplitude / Home")
    ax.set_title("prototype III: FRF peak amplitude per configuration (Fig. 3.16 style)")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend()
    save_figure(fig, path)


def build(ctx: ReportContext) -> Section:
    """FRFs, dominant modes (Table 3.3 style) and peak variation (Fig. 3.16 style)."""
    from flexpkm.analysis.machine import configuration_frfs, redundancy_frfs
    from flexpkm.kinematics import pose_from_degrees
    from flexpkm.models import load_model
    from flexpkm.plotting import save_figure
    from flexpkm.plotting.machine import plot_configuration_frfs

    omega = 2.0 * np.pi * np.linspace(1.0, 1000.0, ctx.pick(N_FREQ))
    names = ctx.pick(CONFIGS)
    p2 = configuration_frfs(load_model("prototype2", kind="pkm"), names, omega)
    m3 = load_model("prototype3", kind="pkm")
    p3 = configuration_frfs(m3, names, omega)
    rolls_deg = ctx.pick(ROLLS)
    red_pose_deg = (0.005, 0.0, 0.30, 5.0, 0.0, 0.0)  # x, y, z [m], a, b, c [deg]
    red = redundancy_frfs(m3, pose_from_degrees(red_pose_deg), np.deg2rad(rolls_deg), omega)
    figs = ("s03_p2_frf.png", "s03_p3_frf.png", "s03_p3_peaks.png", "s03_p3_roll.png")
    for study, pairs, fig_name, label in (
        (p2, [(0, 0), (0, 1), (0, 2)], figs[0], "prototype II"),
        (p3, [(0, 0), (2, 2)], figs[1], "prototype III"),
        (red, [(0, 0), (1, 1)], figs[3], "prototype III, one pose"),
    ):
        axes = plot_configuration_frfs(study, pairs, title=label)
        save_figure(axes[0, 0].figure, ctx.figure_path(fig_name))
    _peak_figure(p3, ctx.figure_path(figs[2]))
    rows_r = [
        [
            name,
            float(red.first_mode_hz[k]),
            float(red.dominant_hz[k]),
            *(float(v) for v in red.peak_amplitude[:, k]),
        ]
        for k, name in enumerate(red.configurations)
    ]

    ours2 = {name: float(p2.dominant_hz[k]) for k, name in enumerate(p2.configurations)}
    rows2 = []
    for k, name in enumerate(p2.configurations):
        th = THESIS_TABLE_3_3.get(name)
        rows2.append(
            [
                name,
                "—" if th is None else f"{th:g}",
                ours2[name],
                "—" if th is None else f"{100.0 * (ours2[name] / th - 1.0):+.1f} %",
                p2.dominant_direction[k],
                float(p2.first_mode_hz[k]),
                *(float(v) for v in p2.peak_amplitude[:, k]),
            ]
        )
    claims = [
        Claim(
            ref=f"Table 3.3, prototype II {name}: dominant mode",
            thesis=f,
            ours=ours2.get(name),
            unit="Hz",
            tolerance=FREQ_TOL,
            relative=True,
            note="not in this quick build"
            if name not in ours2
            else "highest tool-tip receptance peak; [E] dimensions, no bolted-interface or "
            "contact model (Table 3.3 is the thesis's CAD FE model)",
        )
        for name, f in THESIS_TABLE_3_3.items()
    ]
    common = [c for c in THESIS_TABLE_3_3 if c in ours2]
    th_order = tuple(sorted(common, key=lambda c: -THESIS_TABLE_3_3[c]))
    our_order = tuple(sorted(common, key=lambda c: -ours2[c]))
    claims.append(
        Claim(
            ref="Table 3.3: configurations from the highest to the lowest dominant mode",
            thesis=th_order,
            ours=our_order,
            kind="ranking",
            note=f"{len(common)} values: one of {math.factorial(len(common))} orderings, a "
            "weak test on its own — the frequencies themselves are in the rows above",
        )
    )
    th_spread = max(THESIS_TABLE_3_3[c] for c in common) / min(THESIS_TABLE_3_3[c] for c in common)
    our_spread = max(ours2[c] for c in common) / min(ours2[c] for c in common)
    claims.append(
        Claim(
            ref=f"Table 3.3: spread max/min of the dominant mode over {', '.join(common)}",
            thesis=th_spread,
            ours=our_spread,
            tolerance=FREQ_TOL,
            relative=True,
            note="how strongly the configuration moves the dominant mode; ours comes from "
            "the [E] post and column sections",
        )
    )
    errors = [100.0 * (ours2[c] / THESIS_TABLE_3_3[c] - 1.0) for c in common]
    n_within = sum(c.status == "reproduced" for c in claims[: len(THESIS_TABLE_3_3)])
    rows3 = [
        [
            name,
            float(p3.first_mode_hz[k]),
            float(p3.distinct_modes_hz(k)[1]),
            float(p3.dominant_hz[k]),
            p3.dominant_direction[k],
            *(float(v) for v in p3.peak_amplitude[:, k]),
        ]
        for k, name in enumerate(p3.configurations)
    ]
    h3 = p3.distinct_modes_hz(0)[:2]
    claims += [
        Claim(
            ref="Fig. 3.15, prototype III Home: 1st mode",
            thesis=THESIS_P3_HOME[0],
            ours=float(h3[0]),
            unit="Hz",
            tolerance=FREQ_TOL,
            relative=True,
            fitted=True,
            note="the [E] platform + spindle mass was chosen to put this mode near 85 Hz",
        ),
        Claim(
            ref="Fig. 3.15, prototype III Home: 2nd mode",
            thesis=THESIS_P3_HOME[1],
            ours=float(h3[1]),
            unit="Hz",
            tolerance=FREQ_TOL,
            relative=True,
            note="platform yaw; a prediction of the [E] model (the first mode was fitted)",
        ),
    ]
    zeta = m3.damping.zeta if isinstance(m3.damping.zeta, float) else m3.damping.zeta[0]
    ratio = p3.peak_amplitude.max(axis=1) / p3.peak_amplitude.min(axis=1)
    head2 = [
        "configuration",
        "thesis Table 3.3 [Hz]",
        "flexpkm dominant peak [Hz]",
        "error",
        "direction",
        "first mode [Hz]",
        "peak |Hxx| [m/N]",
        "peak |Hyy| [m/N]",
        "peak |Hzz| [m/N]",
    ]
    head3 = [
        "configuration",
        "mode 1 [Hz]",
        "next distinct mode [Hz]",
        "dominant peak [Hz]",
        "direction",
        "peak |Hxx| [m/N]",
        "peak |Hyy| [m/N]",
        "peak |Hzz| [m/N]",
    ]
    body = f"""
<p>Frame models of prototypes II and III (model files <code>prototype2</code>,
<code>prototype3</code>: every dimension is an [E] estimate — the thesis defers them to a
master's thesis we do not have) in the thesis configurations of Tables 3.1 and 3.2 (minus signs
lost in the extraction reconstructed, [E]). Cartesian receptance at the tool tip by modal
superposition (eq. 3.2, 30 modes, modal damping from the model file) over 0–1000 Hz
(<code>flexpkm.analysis.machine.configuration_frfs</code>); magnitude above, phase below
(not drawn where a cross term vanishes).</p>
<img src="{figs[0]}" alt="prototype II FRFs">
<h3>Prototype II: dominant mode per configuration (Table 3.3 style)</h3>
{table_html(head2, rows2)}
<p>Our dominant frequencies differ from Table 3.3 by {min(errors):+.0f} … {max(errors):+.0f} %
({n_within} of {len(common)} within the {100 * FREQ_TOL:g} % tolerance), and the spread over
the configurations is {our_spread:.2f} against the thesis's {th_spread:.2f}; what agrees is the
ordering of the configurations ({" > ".join(our_order)}), which over {len(common)} values is
one of {math.factorial(len(common))} possible orderings and says little on its own.
Prototype II's posts are adjusted radially so that the platform
stays level (our reading of "the radial position of the posts can be adjusted"), and θ<sub>i</sub>
is read as a swivel of each post about its own axis, because with rails about the base centre
configuration AA cannot be assembled at all. The thesis attributes the dominant modes to post
and column bending (Fig. 3.11); the [E] post sections were chosen so that post bending
dominates the lowest modes here too. Absolute frequencies differ (no CAD, contact or bolt
model; [E] dimensions), and the ranking is fragile: with slightly stiffer posts the dominant
peak of BB moves to a link mode. The configuration dependence is strong in both, stronger
in ours.</p>
<img src="{figs[1]}" alt="prototype III FRFs">
<h3>Prototype III: modes and peaks per configuration</h3>
{table_html(head3, rows3)}
<p>Home: first two distinct modes {h3[0]:.1f} Hz (a symmetric pair: platform translation on
the links' out-of-plane bending) and {h3[1]:.1f} Hz (platform yaw) (thesis Fig. 3.15: 85 Hz and
157 Hz; the platform + spindle mass is the [E] value chosen to put the first mode near 85 Hz, so
only the second is a prediction). Across the configurations the peak amplitudes vary by a
factor of {ratio[0]:.1f} (x), {ratio[1]:.1f} (y) and {ratio[2]:.1f} (z) — the configuration
dependence the thesis reports in Figs 3.13–3.16; our absolute levels follow from the [E]
dimensions and a modal damping of {zeta:.3f} ([E]), not from the thesis's contact
models, so only the relative trends are comparable (as the thesis itself argues for its
simplified FE model).</p>
<img src="{figs[2]}" alt="Fig. 3.16 style">
<h3>Prototype III: redundancy (section 3.3.3, Figs 3.19–3.20 style)</h3>
<p>One tool pose (x, y, z = {red_pose_deg[0]}, {red_pose_deg[1]}, {red_pose_deg[2]} m, tilt a =
{red_pose_deg[3]}°) with different roll angles c about the tool axis — the redundant coordinate of
a 6-dof machine used for 5-axis machining
(<code>flexpkm.analysis.machine.redundancy_frfs</code>):</p>
{
        table_html(
            [
                "roll",
                "first mode [Hz]",
                "dominant peak [Hz]",
                "peak |Hxx| [m/N]",
                "peak |Hyy| [m/N]",
                "peak |Hzz| [m/N]",
            ],
            rows_r,
        )
    }
<p>The directional peak amplitudes change markedly with the roll angle (the chains turn
relative to the fixed x, y axes), as the thesis reports for its three redundant
configurations; in our nearly three-fold symmetric model the natural frequencies change far
less than the amplitudes.</p>
<img src="{figs[3]}" alt="Fig. 3.20 style">
"""
    return Section(TITLE, body, figs, claims=tuple(claims), reductions=(N_FREQ, CONFIGS, ROLLS))


__all__ = ["FREQ_TOL", "ORDER", "THESIS_P3_HOME", "THESIS_TABLE_3_3", "TITLE", "build"]
