"""Report section: the admissible shape functions of the mMT link versus mass ratio.

References
----------
Thesis ch. 2.1.4 and 2.2.2, eq. (2.37)–(2.42), Figs 2.7–2.10.
"""

from __future__ import annotations

import html

import numpy as np

from flexpkm.report import Claim, Reduction, ReportContext, Section, table_html

ORDER = 10
TITLE = "Admissible shape functions of the mMT link"

#: Mass ratios on the figure's curves.
N_RATIOS = Reduction("mass ratios on the figure's curves", full=300, quick=40)
#: The exact link frequencies are closed-form roots: the thesis prints 0.1 Hz (~0.01 %), and
#: its βL = 3.926 truncation accounts for 0.03 % (see the text) [relative].
EXACT_TOL = 1e-3
#: "close" in section 2.2.2's "fixed-mass yields close results to fixed-free when r is very
#: small": within 1 % at the thesis's smallest simulated r = 1/300.
CLOSE = 0.01

#: Mass ratios used in the thesis's simulations (Tables 2.4–2.5, Figs 2.14–2.16).
THESIS_RATIOS = (1.0 / 300.0, 2.0 / 3.0, 150.0 / 3.0)
#: First fixed-pinned / fixed-fixed link frequencies quoted in section 2.2.2 [Hz].
THESIS_HZ = {"fixed-pinned": 1170.3, "fixed-fixed": 1698.8}


def build(ctx: ReportContext) -> Section:
    """Frequency-versus-mass-ratio figure, table at the thesis's r and the 1170/1699 Hz check."""
    from flexpkm.beams.shapes import SHAPES, LinkProperties, shape_modes, shape_sweep
    from flexpkm.models import load_model
    from flexpkm.plotting import save_figure
    from flexpkm.plotting.shapes import shape_frequency_figure

    model = load_model("mmt", kind="pkm")
    link = LinkProperties.from_model(model)
    ratios = np.logspace(-3, 2, ctx.pick(N_RATIOS))
    sweeps = [shape_sweep(name, ratios, 2) for name in SHAPES]
    fig = shape_frequency_figure(
        sweeps,
        link,
        modes=[0, 1],
        marks=THESIS_RATIOS,
        title="mMT link: in-plane (pinned-*) and out-of-plane (fixed-*) shape functions",
    )
    fig_name = "s01_shapes_vs_mass_ratio.png"
    save_figure(fig, ctx.figure_path(fig_name))

    # first flexible frequency at the thesis's mass ratios and the machine's own r
    r_cols = [*THESIS_RATIOS, model.mass_ratio]
    at = [shape_sweep(name, r_cols, 2) for name in SHAPES]
    rows = []
    for sw in at:
        f = sw.freq_hz(link)
        rows.append([sw.name, sw.rigid_modes, *(float(v) for v in f[:, 0])])
    header = [
        "shape",
        "rigid modes",
        "f1 [Hz] r = 1/300",
        "f1 [Hz] r = 2/3",
        "f1 [Hz] r = 150/3",
        f"f1 [Hz] r = {model.mass_ratio:.3f} (machine)",
    ]
    table = table_html(header, rows, fmt="{:.1f}")

    # comparison with section 2.2.2
    e_table = model.link_material.youngs_modulus
    link200 = LinkProperties.from_model(
        load_model("mmt", ["materials.steel.youngs_modulus=200e9"], kind="pkm")
    )
    cmp_rows = []
    diffs = []
    claims = []
    for name, f_thesis in THESIS_HZ.items():
        f205 = float(shape_modes(name, link, n_modes=1).freq_hz[0])
        f200 = float(shape_modes(name, link200, n_modes=1).freq_hz[0])
        e_exact = e_table * (f_thesis / f205) ** 2  # omega ~ sqrt(E)
        diffs.append((100 * (f205 / f_thesis - 1), 100 * (f200 / f_thesis - 1)))
        ref = f"section 2.2.2, first {name} link mode"
        claims += [
            Claim(
                ref=f"{ref} (Table 2.2: E = {e_table / 1e9:g} GPa)",
                thesis=f_thesis,
                ours=f205,
                unit="Hz",
                tolerance=EXACT_TOL,
                relative=True,
                note=f"the thesis evidently used E = 200 GPa (E = {e_exact / 1e9:.2f} GPa "
                "reproduces it exactly); the model file keeps Table 2.2's value",
            ),
            Claim(
                ref=f"{ref} (E = 200 GPa)",
                thesis=f_thesis,
                ours=f200,
                unit="Hz",
                tolerance=EXACT_TOL,
                relative=True,
                note="exact root of the Euler–Bernoulli link (Wittrick–Williams checked)",
            ),
        ]
        cmp_rows.append(
            [
                name,
                f_thesis,
                f205,
                f"{100 * (f205 / f_thesis - 1):+.2f} %",
                f200,
                f"{100 * (f200 / f_thesis - 1):+.3f} %",
                f"{e_exact / 1e9:.2f}",
            ]
        )
    f_trunc = float(link200.omega(3.926) / (2 * np.pi))
    # Fig. 2.7 text: fixed-mass -> fixed-free as r -> 0 (at the thesis's smallest r)
    f_ff = float(at[list(SHAPES).index("fixed-free")].freq_hz(link)[0, 0])
    f_fm = float(at[list(SHAPES).index("fixed-mass")].freq_hz(link)[0, 0])
    gap = abs(f_fm / f_ff - 1.0)
    claims.append(
        Claim(
            ref="section 2.2.2 (Fig. 2.7): fixed-mass close to fixed-free at very small r",
            thesis="the first fixed-mass frequency approaches the fixed-free one as r → 0",
            ours=gap < CLOSE,
            kind="trend",
            detail=f"r = 1/300: {f_fm:.1f} vs {f_ff:.1f} Hz, {100 * gap:.2f} % apart; "
            f"threshold {100 * CLOSE:g} %",
            note="the end mass r·m_link vanishes: the fixed-mass problem becomes fixed-free",
        )
    )
    cmp_table = table_html(
        [
            "shape",
            "thesis [Hz]",
            f"E = {e_table / 1e9:g} GPa [Hz]",
            "diff.",
            "E = 200 GPa [Hz]",
            "diff.",
            "E reproducing thesis [GPa]",
        ],
        cmp_rows,
        fmt="{:.1f}",
    )
    body = (
        "<p>The exact free vibration of one mMT link "
        f"(L = {link.length * 1e3:.0f} mm, tube 16/12 mm, m_link = {link.mass * 1e3:.2f} g, "
        f"EI = {link.EI:.1f} N m², Table 2.1–2.2) for the eight admissible shape-function "
        "families of thesis section 2.1.4. In-plane the revolute end is pinned, out of plane "
        "it is clamped; the platform end carries r·m_link (rotation free, spherical joint). "
        "Only the <em>-mass</em> families depend on the mass ratio "
        "r = (m_platform + m_spindle)/(3 m_link) (thesis section 2.1.4; "
        f"{model.mass_ratio:.3f} for the machine itself, the one definition used throughout "
        "this report); pinned-free and pinned-mass have one rigid rotation about the pin, "
        "reported separately and never counted as the first mode. "
        "Vertical lines mark the thesis's r = 1/300, 2/3 and 150/3. Frequencies come from "
        "<code>flexpkm.beams.shape_sweep</code> (Wittrick–Williams-checked roots).</p>"
        f'<img src="{html.escape(fig_name)}" alt="frequency versus mass ratio">'
        f"{table}"
        "<p>Section 2.2.2 quotes 1170.3 Hz (fixed-pinned) and 1698.8 Hz (fixed-fixed) for the "
        f"first link modes. With Table 2.2's E = {e_table / 1e9:g} GPa the link gives "
        f"{diffs[0][0]:+.2f} % and {diffs[1][0]:+.2f} %; E = 200 GPa with ρ = 7850 kg/m³ gives "
        f"{diffs[0][1]:+.3f} % and {diffs[1][1]:+.3f} %, so the thesis's shape-function numbers "
        "evidently used 200 GPa (a residual of a few 0.01 % on fixed-pinned would be explained "
        f"by βL = 3.92660 truncated to 3.926, which gives {f_trunc:.2f} Hz). The model file "
        "keeps the table value.</p>"
        f"{cmp_table}"
    )
    return Section(TITLE, body, (fig_name,), claims=tuple(claims), reductions=(N_RATIOS,))
