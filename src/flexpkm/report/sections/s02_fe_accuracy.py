"""Report section: accuracy of the link shape functions against whole-machine FE modes.

References
----------
Thesis section 2.2.2, eq. (2.45), Figs 2.7–2.10, Table 2.3.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from flexpkm.report import Claim, Reduction, ReportContext, Section, table_html

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.shape_accuracy import ShapeAccuracyResult

ORDER = 20
TITLE = "Shape-function accuracy against the whole-machine FE model (mMT)"

#: Thesis Table 2.3 [T]: (recommended, max error %) below / above the (lost) mass-ratio split.
THESIS_TABLE_2_3 = {
    "first out-of-plane": (("first fixed-mass", 14.9), ("first fixed-mass", 2.56)),
    "second out-of-plane": (("second fixed-mass", 15.05), ("first fixed-pinned", 5.21)),
    "first in-plane": (("first pinned-pinned", 11.6), ("first pinned-pinned", 8.97)),
    "second in-plane": (("second pinned-pinned", 14.1), ("second pinned-pinned", 15.2)),
}


#: Mass ratios of the two FE sweeps (whole machine, housings clamped).
N_RATIOS = Reduction("mass ratios of the two FE sweeps", full=16, quick=3)
#: Tolerance on Table 2.3's maximum errors [percentage points]: about three times the
#: thesis's own disagreement between its text and its table (15.6 vs 14.9 %, 5.69 vs 5.21 %).
ERROR_TOL = 2.0
#: FE modes searched for link modes (the library's default).
N_MODES = 40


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


def _err(res: ShapeAccuracyResult, t: int, label: str) -> NDArray[np.float64]:
    """Eq. (2.45) errors [%] of candidate ``label`` for target ``t`` over the mass ratios."""
    out: NDArray[np.float64] = res.error_percent[t][res.candidates[t].index(label)]
    return out


def _claims(whole: ShapeAccuracyResult, clamped: ShapeAccuracyResult) -> list[Claim]:
    """Table 2.3 and the section 2.2.2 numbers against the whole-machine sweep."""
    r = whole.mass_ratios
    claims: list[Claim] = []
    maxima: list[float] = []
    for t, target in enumerate(whole.targets):
        (lo_fam, lo_err), (hi_fam, hi_err) = THESIS_TABLE_2_3[target]
        found = np.isfinite(whole.fe_freq_hz[t])
        # closest family at the two ends of the sweep (the split between them was lost)
        ends = []
        holds: bool | None = True
        for k, fam in ((0, lo_fam), (r.size - 1, hi_fam)):
            if not found[k]:
                ends.append(f"r = {r[k]:.3g}: no {target} link mode found")
                holds = None
                continue
            errs = [float(_err(whole, t, c)[k]) for c in whole.candidates[t]]
            best = int(np.nanargmin(errs))
            mine = float(_err(whole, t, fam)[k])
            ok = mine - errs[best] <= ERROR_TOL
            if holds is not None:
                holds = holds and ok
            closest = (
                "the closest"
                if best == whole.candidates[t].index(fam)
                else f"closest: {whole.candidates[t][best]} {errs[best]:.1f} %"
            )
            ends.append(f"r = {r[k]:.3g}: {fam} {mine:.1f} % ({closest})")
        claims.append(
            Claim(
                ref=f"Table 2.3, {target}: recommended family",
                thesis=f"{lo_fam} below the split, {hi_fam} above",
                ours=holds,
                kind="trend",
                detail="; ".join(ends) + f"; a tie within {ERROR_TOL:g} points counts",
                note="the family only: which of the eight is closest at the two ends of our "
                "sweep (the thesis's split value was lost)",
            )
        )
        # the largest error over the whole range, with the most favourable split
        fams = {lo_fam, hi_fam}
        env = np.min([_err(whole, t, f) for f in fams], axis=0)
        env_c = np.min([_err(clamped, t, f) for f in fams], axis=0)
        ours = float(np.max(env)) if found.all() else float("nan")
        maxima.append(float(np.nanmax(env)) if found.any() else float("nan"))
        split = (
            f"with the split where {lo_fam} and {hi_fam} cross (the most favourable); "
            if lo_fam != hi_fam
            else ""
        )
        gap = (
            ""
            if found.all()
            else f"not found at {int((~found).sum())} of {r.size} mass ratios (in-plane link "
            "modes mixing with the columns); max over the rest "
            f"{float(np.nanmax(env)) if found.any() else float('nan'):.1f} %; "
        )
        claims.append(
            Claim(
                ref=f"Table 2.3, {target}: largest eq. (2.45) error of that family",
                thesis=max(lo_err, hi_err),
                ours=ours,
                unit="%",
                tolerance=ERROR_TOL,
                note=f"whole machine, r = {r[0]:.3g}…{r[-1]:.3g}; {split}{gap}"
                f"housings clamped: {float(np.nanmax(env_c)):.1f} %",
            )
        )
    # section 2.2.2's text on the first out-of-plane mode at very small r
    e_fm = float(_err(whole, 0, "first fixed-mass")[0])
    e_ff = float(_err(whole, 0, "first fixed-free")[0])
    claims.append(
        Claim(
            ref="section 2.2.2 text: first out-of-plane, fixed-free and fixed-mass at very small r",
            thesis=15.6,
            ours=e_fm,
            unit="%",
            tolerance=ERROR_TOL,
            note=f"first fixed-mass at r = {r[0]:.3g} (fixed-free {e_ff:.1f} %); the thesis's "
            "Table 2.3 says 14.9 % for the same number",
        )
    )
    worst = float(np.nanmax(maxima))
    incomplete = any(not np.isfinite(m) for m in maxima) or any(
        not np.isfinite(whole.fe_freq_hz[t]).all() for t in range(len(whole.targets))
    )
    claims.append(
        Claim(
            ref="section 2.2.2: the recommended set within 15.2 % over the whole range",
            thesis=15.2,
            ours=worst if worst > 15.2 or not incomplete else float("nan"),
            kind="bound",
            unit="%",
            tolerance=0.0,
            note="largest of the four errors above (whole machine)",
        )
    )
    return claims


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
    ratios = np.logspace(-3, 2, ctx.pick(N_RATIOS))
    whole = shape_function_accuracy(model, ratios, n_modes=N_MODES)
    clamped = shape_function_accuracy(model, ratios, n_modes=N_MODES, rigid_columns=True)
    fig = "s02_shape_accuracy.png"
    _figure(whole, clamped, ctx.figure_path(fig))
    claims = _claims(whole, clamped)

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
    # the FE link modes at the machine's own mass ratio, exactly (not the nearest grid point)
    r_real = model.mass_ratio
    at_whole = shape_function_accuracy(model, [r_real], n_modes=N_MODES)
    at_clamped = shape_function_accuracy(model, [r_real], n_modes=N_MODES, rigid_columns=True)
    missing = "not found ¹"

    def hz(v: float) -> str:
        return f"{v:.4g}" if np.isfinite(v) else missing

    fe_rows = [
        [t, hz(float(at_whole.fe_freq_hz[i, 0])), hz(float(at_clamped.fe_freq_hz[i, 0]))]
        for i, t in enumerate(whole.targets)
    ]
    any_missing = any(missing in row for row in fe_rows)
    footnote = (
        f"<p class='note'>¹ No FE mode among the {N_MODES} lowest is classified as this link "
        "mode: in the whole machine the in-plane link modes mix with the column modes (less "
        "than half their strain energy in the links), so the families of three that the "
        "classification counts (<code>classify_link_modes</code>) are incomplete and the "
        "mode cannot be named. The same holds for the gaps of the black curves above.</p>"
        if any_missing
        else ""
    )
    e_oop = _err(whole, 0, "first fixed-mass")
    e_oop_c = _err(clamped, 0, "first fixed-mass")
    f_ratio = float(whole.shape_freq_hz[0][whole.candidates[0].index("first fixed-mass")][-1]) / (
        float(whole.fe_freq_hz[0, -1])
    )
    body = f"""
<p>For the mMT (model <code>mmt</code>, Home configuration) the platform + spindle mass is
swept over r = {ratios[0]:.3g} … {ratios[-1]:.3g} (r = m<sub>platform</sub>/(3 m<sub>link</sub>),
the one definition of section 1; the machine itself has r = {r_real:.3f}). Every point is a
whole-machine frame model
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
<h3>What is compared with Table 2.3</h3>
<p>Table 2.3 says two things per mode: which family is closest to the FE mode, and how far
it is (the largest eq. (2.45) error). The table at the end of this section (and the summary
at the top) compares both, separately, on
the whole machine (the thesis's ANSYS model is a whole machine too): the <i>family</i> at the
two ends of our sweep (the thesis's split value was lost, so no range boundary is assumed),
and the <i>largest error</i> over the whole range (for the second out-of-plane mode with the
split placed where the thesis's two families cross, the split most favourable to the
thesis). Agreement in the family does not imply agreement in the error: the first
out-of-plane mode is the clearest case — the fixed-mass function is the closest of the eight
here too, but {float(np.nanmin(e_oop)):.0f}–{float(np.nanmax(e_oop)):.0f} % away from the FE
mode (housings clamped: {float(np.nanmin(e_oop_c)):.0f}–{float(np.nanmax(e_oop_c)):.0f} %)
where the thesis finds at most 14.9 %.</p>
<h3>FE link modes at the machine's own mass ratio (r = {r_real:.3f})</h3>
{table_html(["mode", "whole machine [Hz]", "housings clamped [Hz]"], fe_rows)}
{footnote}
<p><b>Where we agree.</b> With clamped housings the in-plane modes follow the pinned-pinned
functions over the whole range (thesis Figs 2.9–2.10), the first out-of-plane mode follows
the fixed-mass function in shape (Fig. 2.7: the closest family, not within the thesis's
error) and the second out-of-plane mode the first fixed-pinned function at large r
(Fig. 2.8). With clamped housings and Euler–Bernoulli links the FE link modes converge to the
exact fixed-pinned and pinned-pinned frequencies as r → ∞ (a test checks this to
2·10<sup>-4</sup>), so the classification and the two solvers agree where they must.</p>
<p><b>Where we do not, and why.</b> (1) Our first out-of-plane errors are far larger than the
thesis's 14.9 % / 2.56 %: at r = {ratios[-1]:.3g} the fixed-mass frequency is
{f_ratio:.2f} times the FE one. The fixed-mass function treats each link as a cantilever
carrying a third of the platform mass along its own out-of-plane direction. In the whole
machine the lowest out-of-plane family is the platform's horizontal translation and yaw: a
translation d loads link i out of plane only with the projection (a<sub>i</sub>·d)<sup>2</sup>
(a<sub>i</sub> = revolute axis), which sums to 1.5 rather than 3 over the three links at Home,
while the links loaded in their own planes pivot freely about their revolute joints and add
their inertia to the platform. So the family stays well below the fixed-free frequency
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
    return Section(TITLE, body, (fig,), claims=tuple(claims), reductions=(N_RATIOS,))


__all__ = ["ERROR_TOL", "N_RATIOS", "ORDER", "THESIS_TABLE_2_3", "TITLE", "build"]
