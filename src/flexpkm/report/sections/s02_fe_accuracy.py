"""Report section: accuracy of the link shape functions against whole-machine FE modes.

References
----------
Thesis section 2.2.2, eq. (2.45), Figs 2.7–2.10, Table 2.3.
"""

from __future__ import annotations

import numpy as np

from flexpkm.report import ReportContext, Section, table_html

ORDER = 20
TITLE = "Shape-function accuracy against the whole-machine FE model (mMT)"

#: Thesis Table 2.3 [T]: (recommended, max error %) below / above the (lost) mass-ratio split.
THESIS_TABLE_2_3 = {
    "first out-of-plane": (("first fixed-mass", 14.9), ("first fixed-mass", 2.56)),
    "second out-of-plane": (("second fixed-mass", 15.05), ("first fixed-pinned", 5.21)),
    "first in-plane": (("first pinned-pinned", 11.6), ("first pinned-pinned", 8.97)),
    "second in-plane": (("second pinned-pinned", 14.1), ("second pinned-pinned", 15.2)),
}


def _figure(res_whole, res_clamped, path):  # type: ignore[no-untyped-def]
    from flexpkm.plotting import new_figure, save_figure

    fig, axes = new_figure(2, 2, size=(11.0, 8.0))
    for t, ax in enumerate(axes.ravel()):
        res_whole.plot(t, ax)
        ax.semilogx(
            res_clamped.mass_ratios,
            res_clamped.fe_freq_hz[t],
            "s:",
            color="grey",
            label="FE, housings clamped",
        )
        ax.legend(fontsize="x-small")
        ax.set_title(f"{res_whole.targets[t]} (thesis Fig. {('2.7', '2.8', '2.9', '2.10')[t]})")
    save_figure(fig, path)


def build(ctx: ReportContext) -> Section:
    """Sweep r for the mMT (whole machine and clamped housings), Figs 2.7–2.10, Table 2.3."""
    from flexpkm.analysis.modal import modal_analysis
    from flexpkm.analysis.shape_accuracy import shape_function_accuracy
    from flexpkm.beams import LinkProperties, shape_modes
    from flexpkm.fem import assemble
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.models import load_model

    model = load_model("mmt", kind="pkm")
    # Numbers quoted in the prose below, computed rather than typed in.
    f_fixed_free = float(
        shape_modes("fixed-free", LinkProperties.from_model(model), 0.0, 1).freq_hz[0]
    )
    machine_modes = modal_analysis(assemble(machine_frame(model).frame), 12)
    column_hz = [
        float(f)
        for f, g in zip(machine_modes.freq_hz, machine_modes.dominant_group, strict=True)
        if g.startswith("column")
    ]
    column_text = (
        f"{min(column_hz):.0f}–{max(column_hz):.0f} Hz"
        if column_hz
        else "(none below the 12th mode)"
    )
    e_gpa = model.link_material.youngs_modulus / 1e9
    ratios = np.logspace(-3, 2, 3 if ctx.quick else 16)
    whole = shape_function_accuracy(model, ratios)
    clamped = shape_function_accuracy(model, ratios, rigid_columns=True)
    fig = "s02_shape_accuracy.png"
    _figure(whole, clamped, ctx.figure_path(fig))

    def rows_of(res):  # type: ignore[no-untyped-def]
        return [
            [
                row["mode"],
                row["recommended"],
                f"{row['mass_ratio_from']:.3g} – {row['mass_ratio_to']:.3g}",
                float(row["max_error_percent"]),
            ]
            for row in res.table()
        ]

    header = ["mode", "recommended shape function", "mass ratio range", "max error [%] (eq. 2.45)"]
    thesis_rows = [
        [mode, lo[0], float(lo[1]), hi[0], float(hi[1])]
        for mode, (lo, hi) in THESIS_TABLE_2_3.items()
    ]
    r_real = model.mass_ratio
    k_real = int(np.argmin(np.abs(np.log(ratios / r_real))))
    fe_rows = [
        [t, float(whole.fe_freq_hz[i, k_real]), float(clamped.fe_freq_hz[i, k_real])]
        for i, t in enumerate(whole.targets)
    ]
    agree = []
    for i, t in enumerate(whole.targets):
        ours = set(clamped.recommended[i]) | set(whole.recommended[i])
        thesis = {THESIS_TABLE_2_3[t][0][0], THESIS_TABLE_2_3[t][1][0]}
        agree.append(
            [
                t,
                ", ".join(sorted(thesis)),
                ", ".join(sorted(ours - {""})),
                "yes" if ours & thesis else "no",
            ]
        )
    body = f"""
<p>For the mMT (model <code>mmt</code>, Home configuration) the platform + spindle mass is
swept over r = {ratios[0]:.3g} … {ratios[-1]:.3g} (r = m<sub>platform</sub>/(3 m<sub>link</sub>);
the machine itself has r = {r_real:.3f}). Every point is a whole-machine frame model
(<code>flexpkm.fem.pkm.machine_frame</code>; Timoshenko links, columns on rail springs,
Table 2.2 masses) solved with a Sturm-checked eigen-solution. Link-dominated modes are those
with ≥ 50 % of the strain energy in the links and ≥ 50 % of that in bending; their plane
(in-plane / out-of-plane) follows from the split of the links' bending energy, their order
from the families of three (one per link). Each of the eight shape functions of
<code>flexpkm.beams</code> is compared with eq. (2.45)
(<code>flexpkm.analysis.shape_accuracy.shape_function_accuracy</code>). The grey curves clamp
the revolute housings (links + platform only).</p>
<img src="{fig}" alt="Figs 2.7-2.10 style">
<h3>Recommended shape functions (Table 2.3 style), whole machine</h3>
{table_html(header, rows_of(whole))}
<h3>Recommended shape functions, housings clamped</h3>
{table_html(header, rows_of(clamped))}
<h3>Thesis Table 2.3 [T] (the mass-ratio split was lost in the text extraction)</h3>
{table_html(["mode", "below split", "max error [%]", "above split", "max error [%]"], thesis_rows)}
<h3>Agreement of the recommended families</h3>
{table_html(["mode", "thesis", "flexpkm (either model)", "common family"], agree)}
<h3>FE link modes near the machine's own mass ratio (r = {ratios[k_real]:.3g})</h3>
{table_html(["mode", "whole machine [Hz]", "housings clamped [Hz]"], fe_rows)}
<p><b>Where we agree.</b> The recommended families share at least one member with the
thesis's Table 2.3 for the modes marked "yes" above. With clamped housings the in-plane modes
follow the pinned-pinned functions over the whole range (thesis Figs 2.9–2.10), the first
out-of-plane mode follows the fixed-mass function (Fig. 2.7) and the second out-of-plane mode
the first fixed-pinned function at large r (Fig. 2.8). With clamped housings and
Euler–Bernoulli links the FE link modes converge to the exact fixed-pinned and pinned-pinned
frequencies as r → ∞ (a test checks this to 2·10<sup>-4</sup>), so the classification and the
two solvers agree where they must.</p>
<p><b>Where we do not, and why.</b> (1) Our first out-of-plane errors are much larger than the
thesis's 14.9 % / 2.56 %. The fixed-mass function treats each link as a cantilever carrying a
third of the platform mass along its own out-of-plane direction. In the whole machine the lowest
out-of-plane family is the platform's horizontal translation and yaw: a translation d loads link
i out of plane only with the projection (a<sub>i</sub>·d)<sup>2</sup> (a<sub>i</sub> = revolute
axis), which sums to 1.5 rather than 3 over the three links at Home, while the links loaded in
their own planes pivot freely about their revolute joints and add their inertia to the
platform. So the family stays well below the fixed-free frequency
({f_fixed_free:.0f} Hz at {e_gpa:g} GPa) even as r → 0. The thesis's ANSYS model (CAD
geometry, contact interfaces) and its FE frequencies are not available (only plotted), so we
cannot tell how large this effect was there.
(2) The mMT columns (0.40 m, 30 × 30 mm aluminium, an [E]
estimate that reproduces Table 2.2's column mass) are compliant: column-dominated modes at
{column_text} (machine at its own r) couple with the platform modes and lower them further,
and in the whole machine some in-plane modes mix with the columns (gaps in the black curves,
pinned-mass winning where the spherical end is not held). (3) Our links are Timoshenko beams
while the shape functions are Euler–Bernoulli:
about −3 % on the first fixed-pinned and −5 % on the second pinned-pinned frequency of this
16/12 mm × 230 mm tube. (4) At small r the thesis recommends the second fixed-mass function for
the second out-of-plane mode; in our model the first fixed-pinned function is closer there too.
</p>
"""
    return Section(TITLE, body, (fig,))


__all__ = ["ORDER", "THESIS_TABLE_2_3", "TITLE", "build"]
