"""Report section: the redundant roll angle, the architecture comparison, two fidelities.

References
----------
Thesis section 3.3.3 (Figs 3.19–3.20), section 3.3.2 (Figs 3.17–3.18), Fig. 3.16.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from flexpkm.report import Claim, Reduction, ReportContext, Section, table_html

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.machine import ArchitectureComparison, FidelityComparison

ORDER = 80
TITLE = "Redundancy, architectures and model fidelity (sections 3.3.2-3.3.3, Fig. 3.16)"

#: The tool pose of the roll study: x, y, z [m], tilt a [deg] (the pose of section 3's
#: redundancy figure, thesis Fig. 3.20 style).
ROLL_POSE_DEG = (0.005, 0.0, 0.30, 5.0, 0.0)
ARCHITECTURE_MODELS = ("arch_3pprs", "arch_eclipse", "arch_alizade", "arch_glozman")
N_MODES = Reduction("modes in every superposition", full=30, quick=12)
N_ROLLS = Reduction("roll angles of the roll study", full=41, quick=9)
N_FREQ = Reduction("frequency points of the architecture FRFs", full=1000, quick=300)
FIDELITY_CONFIGS = Reduction(
    "configurations of the two-fidelity ranking", full=None, quick=("Home", "AA", "BB", "CC")
)
#: "undergoes variations" (Fig. 3.20) as a spread over the feasible rolls: 10 % for the
#: peak amplitude (visible on a log plot), 1 % for the resonance frequency (a shift visible
#: on a 0–1000 Hz plot) [relative].
AMPLITUDE_VARIES, FREQUENCY_VARIES = 0.10, 0.01
#: "not able to predict the absolute amplitudes": the two fidelities' peaks differ by more
#: than 10 % somewhere [relative].
ABSOLUTE_DIFFERS = 0.10


def _pct(v: float) -> str:
    return f"{100.0 * v:.2f} %"


def _claims(
    cmp: ArchitectureComparison,
    cmp_s: ArchitectureComparison,
    v: dict[str, float],
    f1_broken: float,
    fid: FidelityComparison,
    ratio_abs: NDArray[np.float64],
) -> list[Claim]:
    """Section 3.3.2's ranking statements, section 3.3.3's roll statements, Fig. 3.16's."""
    claims: list[Claim] = []
    held = cmp.thesis_claims()
    held_s = cmp_s.thesis_claims()
    arch = list(cmp.architectures)
    for i, d in enumerate("xy"):
        k = cmp.k_min[:, i]
        claims.append(
            Claim(
                ref=f"section 3.3.2 (Fig. 3.18): stiffest architecture in {d}",
                thesis=("3xPPRS",),
                ours=(cmp.ranking(d)[0],),
                kind="ranking",
                note=f"locked actuators; 3xPPRS {_pct(1.0 - k[arch.index('3xPPRS')] / k.max())} "
                f"below the stiffest (one sizing rule: the links' out-of-plane bending sets x "
                f"and y); with 2e7 N/m servo springs: {cmp_s.ranking(d)[0]}",
            )
        )
    p = arch.index("3xPPRS")
    for other in ("Eclipse", "Alizade"):
        key = f"{other} stiffer in z"
        q = arch.index(other)
        claims.append(
            Claim(
                ref=f"section 3.3.2 (Fig. 3.18): {other} stiffer than the 3xPPRS in z",
                thesis=f"the {other} has the higher dynamic stiffness along z",
                ours=held.get(key),
                kind="trend",
                detail=f"k_z {cmp.k_min[q, 2]:.3g} vs {cmp.k_min[p, 2]:.3g} N/m, locked actuators",
                note=f"with 2e7 N/m servo springs it {'holds' if held_s.get(key) else 'does not'} "
                f"({cmp_s.k_min[q, 2]:.3g} vs {cmp_s.k_min[p, 2]:.3g} N/m)",
            )
        )
    amp = max(v["k_x"], v["k_y"], v["k_z"])
    claims += [
        Claim(
            ref="section 3.3.3 (Fig. 3.20): the roll changes the peak amplitude",
            thesis="the FRF peak amplitude varies with the redundant roll angle",
            ours=amp > AMPLITUDE_VARIES,
            kind="trend",
            detail=f"largest spread of the minimum dynamic stiffness {_pct(amp)}; threshold "
            f"{_pct(AMPLITUDE_VARIES)}",
        ),
        Claim(
            ref="section 3.3.3 (Fig. 3.20): the roll changes the resonance frequency",
            thesis="the resonance frequency varies with the redundant roll angle",
            ours=v["f1"] > FREQUENCY_VARIES,
            kind="trend",
            detail=f"first frequency spread {_pct(v['f1'])}; threshold {_pct(FREQUENCY_VARIES)}",
            note="our rails are full circles of one stiffness: the model is symmetric under "
            "every rotation about the machine axis, so the roll enters the frequencies at "
            "second order only; rail supports softening to half at the ends of their travel "
            f"give {_pct(f1_broken)} at the centred pose",
        ),
        Claim(
            ref="Fig. 3.16: the simplified model keeps the ranking",
            thesis="the simplified FE model captures the relative dynamic stiffness behaviour",
            ours=bool(np.all(fid.spearman > 1.0 - 1e-9)),
            kind="trend",
            detail="Spearman of the peaks x {:.3f}, y {:.3f}, z {:.3f} over {} "
            "configurations; threshold: the same ranking (1)".format(
                *fid.spearman, len(fid.configurations)
            ),
        ),
        Claim(
            ref="Fig. 3.16: but not the absolute amplitudes",
            thesis="the simplified FE model does not predict the absolute FRF amplitudes",
            ours=bool(np.max(np.abs(ratio_abs - 1.0)) > ABSOLUTE_DIFFERS),
            kind="trend",
            detail=f"simplified/detailed peaks {float(ratio_abs.min()):.2f}–"
            f"{float(ratio_abs.max()):.2f}; threshold {_pct(ABSOLUTE_DIFFERS)} apart",
        ),
    ]
    return claims


def build(ctx: ReportContext) -> Section:
    """Roll study with its symmetry explanation, Fig. 3.18 comparison, Fig. 3.16 ranking."""
    from flexpkm.analysis.machine import compare_architectures, compare_fidelities
    from flexpkm.analysis.redundancy import mode_azimuths, roll_study
    from flexpkm.kinematics import ik_branches, machine_from_model
    from flexpkm.models import load_model, with_overrides
    from flexpkm.plotting import new_figure, save_figure

    nm = ctx.pick(N_MODES)
    m3 = load_model("prototype3", kind="pkm")
    x, y, z, a, b = ROLL_POSE_DEG
    pose = [x, y, z, math.radians(a), math.radians(b), 0.0]
    rs = roll_study(m3, pose, n_rolls=ctx.pick(N_ROLLS), n_modes=nm)
    centred = [0.0, 0.0, z, 0.0, 0.0, 0.0]
    sym = roll_study(m3, centred, n_rolls=5, n_modes=nm, branches="model", refine=False)
    soft = with_overrides(m3, {"structure.rail_stiffness_end_ratio": 0.5})
    broken = roll_study(soft, centred, n_rolls=5, n_modes=nm, branches="model", refine=False)
    spreads = {}
    for tilt in (4.0, 8.0):
        f1 = [
            mode_azimuths(m3, [0.0, 0.0, z, math.radians(tilt), 0.0, math.radians(c)], 1)[0][0]
            for c in (-10.0, 0.0, 10.0)
        ]
        spreads[tilt] = max(f1) / min(f1) - 1.0
    az = [
        math.degrees(
            mode_azimuths(m3, [0.0, 0.0, z, math.radians(2.0), 0.0, math.radians(c)])[1][0]
        )
        for c in (-10.0, 10.0)
    ]
    turn = ((az[1] - az[0] + 90.0) % 180.0 - 90.0) / 20.0

    figs = ("s08_roll.png", "s08_architectures.png", "s08_fidelity.png")
    fig, ax = new_figure(size=(7.5, 4.5))
    rs.plot(ax)
    ax.set_title(f"prototype III at x = {x * 1e3:g} mm, tilt a = {a:g} deg")
    save_figure(fig, ctx.figure_path(figs[0]))

    v = rs.variation(0)
    free = ik_branches(machine_from_model(m3), pose, check_limits=False)
    last = free[-1].state  # every chain on the other working mode
    assert last is not None
    other_q = float(np.min(last.actuated[1::2]))
    slide_lo, slide_hi = m3.kinematics.slide_range  # type: ignore[union-attr]
    n_feasible = sum(bool(f.any()) for f in rs.feasible)
    (lo, hi) = rs.intervals[0][0]
    best = rs.best
    assert best is not None  # the model's own branch reaches the pose
    roll_rows = [
        ["min. dynamic stiffness x", _pct(v["k_x"])],
        ["min. dynamic stiffness y", _pct(v["k_y"])],
        ["min. dynamic stiffness z", _pct(v["k_z"])],
        ["objective (min over x, y, z)", _pct(v["objective"])],
        ["natural frequency 1", _pct(v["f1"])],
        ["natural frequency 2", _pct(v["f2"])],
        ["natural frequency 3", _pct(v["f3"])],
    ]

    w = 2.0 * np.pi * np.linspace(1.0, 1000.0, ctx.pick(N_FREQ))
    arch_models = [load_model(n, kind="pkm") for n in ARCHITECTURE_MODELS]
    cmp = compare_architectures(arch_models, omega=w, n_modes=nm)
    servo = [with_overrides(m, {"structure.servo_stiffness": 2.0e7}) for m in arch_models]
    cmp_s = compare_architectures(servo, omega=w, n_modes=nm)
    fig, axes = new_figure(2, 3, size=(14.0, 6.4), sharex="col")
    cmp.plot(axes)  # magnitude and phase
    save_figure(fig, ctx.figure_path(figs[1]))
    arch_rows = [
        [
            cmp.architectures[k],
            *(float(val) for val in cmp.k_min[k]),
            *(float(val) for val in cmp_s.k_min[k]),
            float(cmp.first_mode_hz[k]),
            float(cmp.total_mass[k]),
        ]
        for k in range(len(cmp.names))
    ]
    claims = cmp.thesis_claims()
    claims_s = cmp_s.thesis_claims()
    claim_rows = [
        [c, "holds" if claims[c] else "no", "holds" if claims_s[c] else "no"] for c in claims
    ]
    kx = cmp.k_min[:, 0]
    others = [k for k, arch in enumerate(cmp.architectures) if arch != "Alizade"]
    xy_spread = float(kx[others].max() / kx[others].min() - 1.0)
    p_gap = float(1.0 - kx[cmp.architectures.index("3xPPRS")] / kx.max())

    def z_words(c: dict[str, bool]) -> str:
        held = [a for a in ("Eclipse", "Alizade") if c[f"{a} stiffer in z"]]
        if len(held) == 2:
            return "holds for both"
        return f"holds for {held[0]} only" if held else "holds for neither"

    z_locked, z_servo = z_words(claims), z_words(claims_s)

    names = ctx.pick(FIDELITY_CONFIGS)
    fid = compare_fidelities(m3, load_model("prototype3_simplified", kind="pkm"), names, n_modes=nm)
    fig, ax = new_figure(size=(8.0, 4.0))
    fid.plot(ax)
    save_figure(fig, ctx.figure_path(figs[2]))
    ratio_abs = fid.simplified / fid.detailed
    found = _claims(cmp, cmp_s, v, broken.variation()["f1"], fid, ratio_abs)

    body = f"""
<h3>The roll about the tool axis (section 3.3.3)</h3>
<p>Prototype III at the tool pose x, y, z = {x}, {y}, {z} m, tilt a = {a}°: the roll c is swept
over its feasible range on all {len(rs.branches)} inverse-kinematics branches (working mode ±
per chain). {n_feasible} branch(es) reach the pose within the joint limits (the other working
mode of a chain needs a slide value of {other_q * 1e3:.0f} mm against a stroke of
{slide_lo * 1e3:.0f}…{slide_hi * 1e3:.0f} mm), so the branch cannot be what changes the frequency
here. The feasible roll range, bisected to the joint limits, is
{math.degrees(lo):.2f}° … {math.degrees(hi):.2f}°; the stiffest roll, located by Brent's method on
the continuous objective (smallest exact minimum dynamic stiffness over x, y, z,
<code>flexpkm.analysis.redundancy.roll_study</code>), is c = {math.degrees(best.pose[5]):.3f}°
with {best.objective:.4g} N/m (the best grid point: {
        float(np.nanmax(rs.objective[0])):.4g} N/m).</p>
<img src="{figs[0]}" alt="minimum dynamic stiffness against roll">
{table_html(["quantity", "spread over the feasible rolls (max/min - 1)"], roll_rows)}
<p><b>Why the amplitude changes several-fold and the frequency hardly at all.</b> The model's
curvilinear rails are circles about the machine axis with one stiffness everywhere and its
three chains are identical, so the machine is symmetric under every rotation about that
axis (not only 120°). At the centred, level pose a roll is therefore a rigid rotation of the
whole moving structure: the natural frequencies do not change at all (spread
{sym.variation()["f1"]:.1e}) and the receptance turns as Rz(c) H Rz(c)ᵀ (tested). Away from
the axis the pose breaks the symmetry only by its tilt and offset v, and the three-fold
symmetry that remains lets the roll enter the frequencies through |v|² cos 3c only, at second
order: the first frequency spreads by {_pct(spreads[4.0])} at a 4° tilt and {
        _pct(spreads[8.0])
    } at 8°
(×{spreads[8.0] / spreads[4.0]:.1f}, quadratic). The first mode pair's directions, however, turn at
first order — {turn:.2f}° per degree of roll at a 2° tilt — so the x and y minimum dynamic
stiffnesses, which see that pair through cos² and sin² of its direction, change by factors of
several. The thesis's prototype has no such continuous symmetry (finite rail arcs on a base,
bolted interfaces; its Fig. 3.19 configurations are far apart), and its frequencies change
too. A base-fixed asymmetry shows it: with rail carriages whose support stiffness falls to
half at the ends of their travel (<code>structure.rail_stiffness_end_ratio = 0.5</code>, [E] —
a rail segment stiffest where it is bolted), the same centred pose gives a first-frequency
spread of {_pct(broken.variation()["f1"])} over the roll.</p>
<h3>Architecture comparison at Home (section 3.3.2, Fig. 3.18)</h3>
<p>Four models under one sizing rule (model files <code>arch_*</code>): prototype III's link tube,
platform + spindle, carriage/housing masses, rail stiffnesses and member section; the same Home
(tool tip at 0.30248 m, level platform) with every link at 52.5° elevation; strokes sized so
that each reaches the workspace W = ±10 mm, ±10° tilts and roll about Home (tested). The
Eclipse chains carry the revolute on vertical columns, the Glozman–Shoham reading on
horizontal arms turned about a central hub, the Alizade reading on actuated telescopic struts
from the rail carriages (no column); the three chain topologies are [E] readings of the
thesis's one-line descriptions (the cited papers were not available). Minimum dynamic
stiffness located exactly, with locked actuators (as prototype III) and with every actuated
slide/strut on a 2·10⁷ N/m servo spring [E]:</p>
<img src="{figs[1]}" alt="FRF of the architectures">
{
        table_html(
            [
                "architecture",
                "k_x [N/m]",
                "k_y [N/m]",
                "k_z [N/m]",
                "k_x servo",
                "k_y servo",
                "k_z servo",
                "first mode [Hz]",
                "mass [kg]",
            ],
            arch_rows,
        )
    }
{table_html(["thesis statement", "locked actuators", "servo 2e7 N/m"], claim_rows)}
<p>With one sizing rule the x–y stiffness at Home is set by the links' out-of-plane bending
(the first mode pair, the same links): the 3×PPRS, Eclipse and Glozman–Shoham models lie within
{_pct(xy_spread)} of each other in x, the stiffest being {cmp.ranking("x")[0]} (the 3×PPRS
{_pct(p_gap)} below it); the Alizade struts are longer for the same elevation and softer. So
"3×PPRS stiffest in x and y" {"holds" if claims["3xPPRS stiffest in x"] else "is not reproduced"}
— the thesis's CAD designs differed in more than the chain topology. The z ranking
({" > ".join(cmp.ranking("z"))}) follows the first members: the hub arms of the Glozman–Shoham
reading bend as cantilevers under z loads (the thesis's own explanation: stiffness falls along
the axis on which the first links act as cantilevers), while the Alizade struts carry z loads
axially and the Eclipse columns in compression. With locked actuators "Eclipse and Alizade
stiffer in z" {z_locked}; with 2·10⁷ N/m servo springs it {z_servo}, because the Eclipse's
vertical slides and the Alizade struts then act in series with z loads while the 3×PPRS's
radial slides do not.</p>
<h3>Two fidelities (Fig. 3.16)</h3>
<p>The detailed model <code>prototype3</code> and <code>prototype3_simplified</code> (interface
compliance suppressed — rigid rail carriages — and one beam element per link and pedestal:
{fid.n_dof_detailed} vs {fid.n_dof_simplified} dof) over {len(fid.configurations)} configurations:
Spearman rank correlation of the peak amplitudes x {fid.spearman[0]:.3f}, y {fid.spearman[1]:.3f},
z {fid.spearman[2]:.3f}, while the absolute peaks differ by factors of
{float(ratio_abs.min()):.2f}–{float(ratio_abs.max()):.2f} (as the thesis found, the simplified model
keeps the ranking but not the amplitudes). The cost ratio is a timing, so the report does not
print it: <code>make bench</code> measures it (<code>benchmarks/bench_redundancy.py</code>).</p>
<img src="{figs[2]}" alt="Fig. 3.16 style ranking">
"""
    return Section(
        TITLE,
        body,
        figs,
        claims=tuple(found),
        reductions=(N_MODES, N_ROLLS, N_FREQ, FIDELITY_CONFIGS),
    )


__all__ = ["ARCHITECTURE_MODELS", "ORDER", "ROLL_POSE_DEG", "TITLE", "build"]
