"""Report section: the smart link (thesis ch. 4 and Table 5.1).

Stepped versus uniform beam (Fig. 4.4), mode shapes and modal strains (Figs. 4.5–4.6),
mode shapes versus tip mass (Fig. 4.7), controllability versus tip mass (Fig. 4.8) and
the plant ranges of Table 5.1.  Every number comes from :mod:`flexpkm.piezo` and
:mod:`flexpkm.analysis.controllability`.
"""

from __future__ import annotations

import html
import math

import numpy as np

from flexpkm.report import ReportContext, Section, table_html

ORDER = 40
TITLE = "Smart link: stepped-beam PZT model, controllability and plant data (ch. 4, Table 5.1)"

#: Table 5.1 of the thesis [T]: omega [rad/s] and residues F_r, pair 1.
TABLE_5_1 = {
    1.0: ([222.63, 1787.1, 5188.0], [2206.0, 13645.0, 996162.0]),
    4.0: ([129.46, 1533.5, 3803.0], [754.7, 3916.2, 243929.0]),
}


def _img(name: str, alt: str) -> str:
    return f'<img src="{html.escape(name)}" alt="{html.escape(alt)}">'


def build(ctx: ReportContext) -> Section:
    """Build the section (``ctx.quick``: coarser sweeps)."""
    from flexpkm.analysis.controllability import controllability_sweep
    from flexpkm.models import load_model, with_overrides
    from flexpkm.piezo import build_smartlink, collocated_family
    from flexpkm.plotting import new_figure, save_figure
    from flexpkm.plotting.smartlink import plot_frf, plot_shapes

    mdl = load_model("smartlink", kind="smartlink")
    figures: list[str] = []
    parts: list[str] = []

    # --- model ----------------------------------------------------------------------
    p1 = mdl.pzt[0]
    coef = mdl.tip.inertia_coefficients or [0.0]
    parts.append(
        "<p>Clamped aluminium beam with three 5H4E PZT pairs and a tip mass, modelled as a "
        "stepped Euler–Bernoulli beam (2N+1 segments, exact dynamic-stiffness solver of "
        "<code>flexpkm.beams</code>; thesis 4.1.1). Each pair is read as a bimorph whose "
        "first transducer actuates (C<sub>a</sub> = E<sub>p</sub> d<sub>31</sub> b "
        "(t<sub>b</sub> + t<sub>p</sub>)/2 for one patch) and whose second transducer senses "
        "over its full length (C<sub>s</sub> = E<sub>p</sub> d<sub>31</sub> b (t<sub>b</sub> + "
        "t<sub>p</sub>)/(2 C<sub>p</sub>); eqs. 4.11, 4.13, derived in "
        "<code>flexpkm.piezo.coefficients</code>): the pair is truly collocated, every "
        "residue is g C<sub>a</sub> C<sub>s</sub> (&phi;'(x<sub>2</sub>) &minus; "
        "&phi;'(x<sub>1</sub>))<sup>2</sup> &ge; 0. Table 4.1's dimensions are lost: the "
        "geometry is the preferred [E] set of <code>shared/parameters.md</code>, fitted by "
        "least squares (L, b, transducer length, pair-1 centre, two J(M) coefficients and "
        "one sensor gain) to the twelve numbers of Table 5.1.</p>"
    )
    parts.append(
        table_html(
            ["quantity", "value", "source"],
            [
                [
                    "beam L x b x t_b [mm]",
                    f"{mdl.beam.length * 1e3:g} x {mdl.beam.width * 1e3:g} x "
                    f"{mdl.beam.thickness * 1e3:g}",
                    "[E] fitted to Table 5.1 (t_b fixed)",
                ],
                [
                    "E_b, rho_b",
                    f"{mdl.beam.youngs_modulus / 1e9:g} GPa, {mdl.beam.density:g}",
                    "[T] Table 4.2",
                ],
                [
                    "transducer length x t_p [mm]",
                    f"{p1.length * 1e3:g} x {p1.thickness * 1e3:g}",
                    "[E] length fitted, t_p a standard sheet",
                ],
                [
                    "pair centres [mm]",
                    ", ".join(f"{p.center * 1e3:g}" for p in mdl.pzt),
                    "[E] pair 1 fitted; L/2, 3L/4",
                ],
                ["sensor", "second transducer, full length", "[E] (parameters.md)"],
                ["d31 [pm/V]", f"{p1.d31 * 1e12:g}", "maker's value (lost in [T])"],
                ["tip mass [g]", f"{mdl.tip.mass * 1e3:g}", "[T]"],
                [
                    "tip inertia J(M) [kg m^2]",
                    " + ".join(f"{c:g} M^{k}" for k, c in enumerate(coef) if c),
                    "[E] fitted to Table 5.1",
                ],
                ["sensor gain", f"{mdl.sensor.gain:g}", "[E] fitted (geometric mean)"],
                ["zeta", f"{mdl.damping.zeta}", "[E]"],
            ],
        )
    )

    # --- Table 5.1 --------------------------------------------------------------------
    pd = collocated_family(mdl, [1.0, 4.0], pair=1)
    rows = []
    for k, s in enumerate((1.0, 4.0)):
        uni = build_smartlink(mdl, tip_mass_scale=s, uniform=True)
        om_t, f_t = TABLE_5_1[s]
        for r in range(3):
            rows.append(
                [
                    f"{s:g}x, mode {r + 1}",
                    om_t[r],
                    float(pd.omega[k, r]),
                    f"{100 * (pd.omega[k, r] / om_t[r] - 1):+.2f} %",
                    float(uni.omega[r]),
                    f"{100 * (uni.omega[r] / om_t[r] - 1):+.1f} %",
                    f_t[r],
                    float(pd.residues[k, r]),
                    f"{pd.residues[k, r] / f_t[r]:.2f}",
                ]
            )
    parts.append("<h3>Table 5.1: resonances and residues of pair 1</h3>")
    parts.append(
        table_html(
            [
                "tip mass, mode",
                "Table 5.1 w [rad/s]",
                "stepped w",
                "error",
                "uniform w",
                "error",
                "Table 5.1 F",
                "model F",
                "model/thesis",
            ],
            rows,
            fmt="{:.5g}",
        )
    )
    w_err = max(
        abs(float(pd.omega[k, r]) / TABLE_5_1[s_][0][r] - 1)
        for k, s_ in enumerate((1.0, 4.0))
        for r in range(3)
    )
    f_err = max(
        abs(float(pd.residues[k, r]) / TABLE_5_1[s_][1][r] - 1)
        for k, s_ in enumerate((1.0, 4.0))
        for r in range(3)
    )
    parts.append(
        f"<p>The stepped model reproduces the six Table 5.1 frequencies within "
        f"{100 * w_err:.2f} % and, with its one sensor gain, the six residues within "
        f"{100 * f_err:.2f} % (an independent Hermite FE in <code>tests/reference</code> gives "
        "the same numbers). The uniform model (PZT mass and stiffness neglected) misses the "
        "first mode by 11–16 % (Fig. 4.4: the stepped model is closer). The first [E] set "
        "(10 mm centre electrode) had matched the frequencies as well but missed F2 and F3 by "
        "factors 0.36–0.81: the residues pin the pair's position and the sensor's extent, the "
        "frequencies do not. The fit is still not unique (t<sub>b</sub> 1.6–3.2 mm trade "
        "against L and b).</p>"
    )

    # --- sensitivity of the residues to the lost pair position ------------------------
    centres = [0.035, 0.04372, 0.048] if ctx.quick else [0.03, 0.035, 0.04, 0.04372, 0.046, 0.049]
    rows = []
    for c in centres:
        m_c = with_overrides(mdl, {"pzt.1.center": c})
        pc = collocated_family(m_c, [1.0, 4.0], pair=1)
        gain = TABLE_5_1[1.0][1][0] / float(pc.residues[0, 0])
        ratio = [gain * float(pc.residues[k, r]) / TABLE_5_1[s][1][r] for k, s in
                 enumerate((1.0, 4.0)) for r in range(3)]  # fmt: skip
        err = max(abs(float(pc.omega[k, r]) / TABLE_5_1[s][0][r] - 1) for k, s in
                  enumerate((1.0, 4.0)) for r in range(3))  # fmt: skip
        rows.append([f"{c * 1e3:g}", f"{100 * err:.1f} %", *[f"{v:.2f}" for v in ratio]])
    parts.append(
        "<p>How sensitive the residues are to the lost position of pair 1 (gain refitted "
        "to F1 at 1x for each centre; model/Table 5.1):</p>"
    )
    parts.append(
        table_html(
            [
                "pzt.1.center [mm]",
                "max freq. error",
                "F1 1x",
                "F2 1x",
                "F3 1x",
                "F1 4x",
                "F2 4x",
                "F3 4x",
            ],
            rows,
        )
    )
    parts.append(
        "<p>Moving pair 1 by a few mm changes F2 and F3 by large factors while F1 barely "
        "moves: Table 5.1's F2 and F3 are what fix the pair's position (43.72 mm) in the "
        "fit.</p>"
    )

    # --- plant ranges -----------------------------------------------------------------
    scales = np.linspace(1.0, 4.0, 4 if ctx.quick else 31)
    fam = collocated_family(mdl, scales, pair=1)
    parts.append("<h3>Plant family of pair 1 for tip masses 1x–4x (eqs. 5.2–5.3)</h3>")
    parts.append(
        table_html(
            ["mode", "w min", "w max", "F min", "F max"],
            [
                [
                    f"{r + 1}",
                    float(fam.omega[:, r].min()),
                    float(fam.omega[:, r].max()),
                    float(fam.residues[:, r].min()),
                    float(fam.residues[:, r].max()),
                ]
                for r in range(3)
            ],
            fmt="{:.5g}",
        )
    )

    # --- Fig. 4.4: FRFs -----------------------------------------------------------------
    links = {s: build_smartlink(mdl, tip_mass_scale=s, n_modes=6) for s in (0.0, 1.0, 4.0, 10.0)}
    unif = build_smartlink(mdl, tip_mass_scale=1.0, n_modes=6, uniform=True)
    fig, axes = new_figure(1, 3, size=(13.0, 3.8))
    w = np.linspace(2 * np.pi * 1.0, 2 * np.pi * 1000.0, 1500 if ctx.quick else 5000)
    for j in range(3):
        plot_frf([links[1.0], unif], j + 1, axes[j], omega=w, labels=["stepped", "uniform"])
        axes[j].set_title(f"pair {j + 1}")
    save_figure(fig, ctx.figure_path("smartlink_frf.png"))
    figures.append("smartlink_frf.png")
    parts.append("<h3>Collocated FRFs, stepped vs uniform (Fig. 4.4)</h3>")
    parts.append(_img("smartlink_frf.png", "FRFs"))

    # --- Figs. 4.5-4.6: shapes and strains --------------------------------------------
    one = build_smartlink(mdl, n_modes=3)
    uni3 = build_smartlink(mdl, n_modes=3, uniform=True)
    fig, axes = new_figure(1, 2, size=(12.0, 4.2))
    plot_shapes(one, axes[0])
    plot_shapes(uni3, axes[0], label="uniform ")
    plot_shapes(one, axes[1], derivative=2)
    plot_shapes(uni3, axes[1], derivative=2, label="uniform ")
    save_figure(fig, ctx.figure_path("smartlink_shapes.png"))
    figures.append("smartlink_shapes.png")
    parts.append("<h3>Mode shapes and modal strains (Figs. 4.5–4.6)</h3>")
    parts.append(_img("smartlink_shapes.png", "mode shapes and strains"))
    parts.append(
        "<p>Modal strains are the curvatures phi''. They jump at every PZT end by "
        "EI<sub>bare</sub>/EI<sub>PZT</sub> (the bending moment EI phi'' is continuous). "
        "The uniform model overestimates the strain over the PZT pairs, as the thesis "
        "notes.</p>"
    )

    # --- Fig. 4.7: shapes vs tip mass -------------------------------------------------
    fig, axes = new_figure(1, 3, size=(13.0, 3.8))
    x = np.linspace(0.0, mdl.beam.length, 300)
    for s, lk in links.items():
        phi = lk.mode_shapes(x)
        for r in range(3):
            sgn = np.sign(phi[np.argmax(np.abs(phi[:, r])), r])
            axes[r].plot(x / mdl.beam.length, sgn * phi[:, r], label=f"x{s:g}")
    for r in range(3):
        axes[r].set_title(f"mode {r + 1}")
        axes[r].set_xlabel("x / L [-]")
        axes[r].legend(fontsize="small")
        axes[r].grid(True, alpha=0.3)
    save_figure(fig, ctx.figure_path("smartlink_shapes_tip.png"))
    figures.append("smartlink_shapes_tip.png")
    parts.append("<h3>Mode shapes versus tip mass (Fig. 4.7)</h3>")
    parts.append(_img("smartlink_shapes_tip.png", "mode shapes vs tip mass"))

    # --- Fig. 4.8: controllability --------------------------------------------------------
    sc = np.array([0.0, 0.5, 1.0, 2.0, 4.0, 7.0, 10.0]) if ctx.quick else np.linspace(0, 10, 41)
    sweep = controllability_sweep(mdl, sc)
    sweep_inf = controllability_sweep(mdl, sc, horizon=math.inf, position=mdl.beam.length)
    fig, axes = new_figure(2, 2, size=(11.0, 7.5))
    sweep.plot(axes[0, 0], kind="state")
    sweep.plot(axes[0, 1], kind="output")
    sweep_inf.plot(axes[1, 0], kind="state")
    sweep_inf.plot(axes[1, 1], kind="output")
    axes[0, 0].set_title(f"state, t = {sweep.horizon:g} s")
    axes[0, 1].set_title(f"output at x = {sweep.position * 1e3:g} mm, t = {sweep.horizon:g} s")
    axes[1, 0].set_title("state, t = inf")
    axes[1, 1].set_title("output at the tip, t = inf")
    save_figure(fig, ctx.figure_path("smartlink_controllability.png"))
    figures.append("smartlink_controllability.png")
    st = sweep.state_index[0]
    rows = [
        [
            f"pair {j + 1}",
            float(st[0, j]),
            float(st[np.searchsorted(sc, 1.0), j]),
            float(st[-1, j]),
            float(sweep_inf.state_index[0, 0, j]),
            float(sweep_inf.state_index[0, -1, j]),
        ]
        for j in range(3)
    ]
    parts.append("<h3>Controllability versus tip mass (Fig. 4.8, eqs. 4.18–4.23)</h3>")
    parts.append(_img("smartlink_controllability.png", "controllability vs tip mass"))
    parts.append(
        table_html(
            ["pair", "state idx 0x", "1x", "10x", "t=inf: 0x", "t=inf: 10x"], rows, fmt="{:.3e}"
        )
    )
    from flexpkm.analysis.controllability import ControllabilitySweep

    def trends(sw: ControllabilitySweep, kind: str) -> list[bool]:
        idx = (sw.state_index if kind == "state" else sw.output_index)[0]
        i1 = int(np.argmin(np.abs(sw.tip_mass_scale - 1.0)))
        return [
            bool(np.all(np.diff(idx[:, 0]) < 0)),
            bool(np.all(idx[1:, 1] < idx[0, 1])),
            bool(idx[-1, 1] < idx[i1, 1]),
            bool(idx[i1, 2] > idx[0, 2]),
            bool(idx[-1, 2] < idx[i1, 2]),
        ]

    names = [
        "pair 1 falls",
        "pair 2 below its 0x value",
        "pair 2 at 10x below 1x",
        "pair 3 gains 0x to 1x",
        "pair 3 at 10x below 1x",
    ]
    rows = [
        [n, "yes" if a else "NO", "yes" if b else "NO"]
        for n, a, b in zip(names, trends(sweep, "state"), trends(sweep, "output"), strict=True)
    ]
    parts.append(
        table_html(
            [
                "Fig. 4.8 statement",
                f"state index, t = {sweep.horizon:g} s",
                f"output index at {sweep.position * 1e3:.2f} mm",
            ],
            rows,
        )
    )
    parts.append(
        "<p>Gramians from scipy (vectorised diagonalisation, Lyapunov/Van Loan fallback), "
        "states [eta, eta'] as in eq. (4.16), index (sum lambda)(prod lambda)<sup>1/n</sup> "
        "of eqs. (4.19)/(4.22). The thesis's horizon t and output point are lost. The model "
        f"file's t = {sweep.horizon:g} s and x = L/4 are <b>tuned</b> [E]: they were chosen "
        "on the first [E] plant so that Fig. 4.8's trends appear, i.e. they reproduced the "
        "trends by construction and do not confirm the model independently. They were not "
        "retuned for the preferred plant, and there the trends hold only in part (table): "
        "the output-index trends still appear, but pair 2's <em>state</em> index rises above "
        "its 0x value (about 1.18 times at 2x) before it falls, for every horizon from "
        "0.02 s; no horizon gives all of Fig. 4.8a's trends "
        "(<code>tests/analysis/test_controllability.py</code> pins the window). With the "
        "infinite horizon the state Gramian's eigenvalues scale like b<sup>2</sup>/(4 zeta "
        "omega<sup>3</sup>) and the falling frequencies outweigh the falling slopes for pair "
        "2, whose state index then rises with the tip mass; with the tip as output point "
        "pair 3's gain disappears (bottom row).</p>"
    )
    return Section(title=TITLE, body_html="".join(parts), figures=tuple(figures))
