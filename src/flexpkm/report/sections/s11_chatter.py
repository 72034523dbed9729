"""Report section: milling stability lobes, the 1-DOF benchmark and prototype III.

References
----------
Insperger and Stépán (2004) and Ding et al. (2010) (the 1-DOF milling benchmark); Altintas
and Budak (1995) (zero-order solution); thesis section 3.1 (the tool-tip receptance decides
the stable depth of cut), section 3.3 (configuration dependence), section 3.3.3 (the
redundant roll).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flexpkm.report import Claim, Reduction, ReportContext, Section, table_html
from flexpkm.report.sections.s08_redundancy import AMPLITUDE_VARIES

ORDER = 110
TITLE = "Chatter: milling stability lobes of the benchmark and of prototype III"

#: Configurations of prototype III shown side by side (thesis Table 3.2).
CONFIGURATIONS = ("Home", "AA", "BB", "CC")
#: Spindle-speed range of the prototype III diagrams [rpm].
PKM_RPM = (2000.0, 20000.0)
#: The tool pose of the roll study (the redundancy section's): x, y, z [m], tilt a [deg].
ROLL_POSE_DEG = (0.005, 0.0, 0.30, 5.0, 0.0)
N_BENCH = Reduction("spindle speeds of the benchmark", full=200, quick=40)
N_PKM = Reduction("spindle speeds of the prototype III lobes", full=120, quick=30)
SDM_CONFIGS = Reduction(
    "configurations with the semi-discretisation (10 speeds, 3 modes in quick)",
    full=CONFIGURATIONS,
    quick=("AA",),
)
N_GRID = Reduction("tool positions per axis of the stability map", full=7, quick=3)
N_MAP_RPM = Reduction("spindle speeds of the map and the roll study", full=80, quick=20)
N_ROLLS = Reduction("roll angles of the roll study", full=25, quick=5)
#: "Agree" (Insperger et al. 2003: the two methods agree at high immersion): the
#: minima within 10 % [relative].
AGREE = 0.10


def altintas_budak_limit(system: Any, process: Any) -> float:
    """The closed-form absolute limit of one mode along x [m] (Altintas and Budak 1995).

    Evaluated here, beside :func:`~flexpkm.analysis.chatter.zoa_absolute_limit`, so that
    the report's benchmark row compares the library with the published formula.

    ``a_lim = -1 / (2 K0_xx Re H)`` at the extreme of ``Re H``, which ranges over
    ``[-1/(4 k zeta (1 + zeta)), 1/(4 k zeta (1 - zeta))]``, with the averaged
    directional factor ``K0_xx = (N / 2 pi) [K_t sin^2(phi) / 2 + K_n (phi/2 -
    sin(2 phi)/4)]`` between the entry and exit angles.
    """
    kt, kn = process.tangential_coefficient, process.normal_coefficient

    def f(x: float) -> float:
        return float(kt * math.sin(x) ** 2 / 2 + kn * (x / 2 - math.sin(2 * x) / 4))

    k0 = process.teeth / (2 * math.pi) * (f(process.exit_angle) - f(process.entry_angle))
    stiffness = 1.0 / float(system.frf(np.array([1e-9]))[0, 0, 0].real)
    zeta = float(np.ravel(system.zeta)[0])
    return float(2 * stiffness * zeta * (1 + math.copysign(zeta, k0)) / abs(k0))


def _claims(
    limits: dict[float, tuple[float, float]],
    minima: dict[float, tuple[float, float, str, int]],
    spread: float,
    roll_spread: float,
) -> list[Claim]:
    """The benchmark's published values and findings; thesis 3.3/3.3.3 on the stable depth."""
    claims = [
        Claim(
            ref=f"Altintas and Budak (1995): absolute limit of the benchmark, a/D = {ad:g}",
            thesis=closed * 1e3,
            ours=ours * 1e3,
            unit="mm",
            tolerance=1e-6,
            relative=True,
            note="one mode: 2 k ζ (1 ± ζ) / |K0_xx| (Altintas, Manufacturing Automation, "
            "2012, section 3.3), evaluated in this section",
        )
        for ad, (closed, ours) in limits.items()
    ]
    s_zoa, s_sdm, _, _ = minima[1.0]
    l_zoa, l_sdm, l_kind, l_flips = minima[0.05]
    claims += [
        Claim(
            ref="Insperger et al. (2003): ZOA and SDM agree in slotting",
            thesis="at high radial immersion the zero-order and time-domain lobes agree",
            ours=abs(s_zoa / s_sdm - 1) <= AGREE,
            kind="trend",
            detail=f"minima {s_zoa:.4g} vs {s_sdm:.4g} mm; threshold {100 * AGREE:g} %",
        ),
        Claim(
            ref="Insperger et al. (2003): flip lobes at low immersion, a/D = 0.05",
            thesis="at low immersion period-doubling lobes appear that only the time-domain "
            "method predicts, below the zero-order lobes",
            ours=l_flips > 0 and l_kind == "flip" and l_zoa > l_sdm,
            kind="trend",
            detail=f"flip at {l_flips} speeds; SDM minimum {l_sdm:.4g} mm ({l_kind}), ZOA "
            f"{l_zoa:.4g} mm",
        ),
        Claim(
            ref="sections 3.1, 3.3: the stable depth depends on the configuration",
            thesis="the dynamic stiffness at the tool tip, which sets the stable depth of cut, "
            "depends strongly on the configuration",
            ours=spread - 1.0 > AMPLITUDE_VARIES,
            kind="trend",
            detail=f"ZOA minimum depth max/min {spread:.3f} over {', '.join(CONFIGURATIONS)}; "
            f"threshold {100 * AMPLITUDE_VARIES:g} %",
            note="the thesis states it for the FRF; the cut ([E] milling_pkm) is ours",
        ),
        Claim(
            ref="section 3.3.3: the redundant roll changes the stable depth",
            thesis="the roll angle can be used to optimise the configuration for a tool pose",
            ours=roll_spread - 1.0 > AMPLITUDE_VARIES,
            kind="trend",
            detail=f"ZOA minimum depth max/min {roll_spread:.3f} over the feasible rolls; "
            f"threshold {100 * AMPLITUDE_VARIES:g} %",
        ),
    ]
    return claims


def build(ctx: ReportContext) -> Section:
    """Benchmark lobes by both methods; prototype III per configuration, map and roll."""
    from flexpkm.analysis.chatter import (
        DEFAULT_N_MODES,
        configuration_stability,
        cutting_axes,
        milling_from_model,
        process_from_model,
        stability_lobes,
        stability_map,
        stability_roll_study,
        tool_tip_system_from_fe,
        zoa_absolute_limit,
    )
    from flexpkm.analysis.modal import modal_analysis
    from flexpkm.fem import assemble
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.models import load_model
    from flexpkm.plotting import new_figure, save_figure

    figs = ("s11_benchmark.png", "s11_configurations.png", "s11_map.png", "s11_roll.png")

    # --- the 1-DOF benchmark ---------------------------------------------------------
    n_bench = ctx.pick(N_BENCH)
    bench_rpm = np.linspace(5000.0, 25000.0, n_bench)
    bench_rows: list[list[object]] = []
    minima: dict[float, tuple[float, float, str, int]] = {}  # ZOA, SDM [mm], kind, flips
    limits: dict[float, tuple[float, float]] = {}  # closed form, ours [m]
    fig, axes = new_figure(1, 2, size=(12.0, 4.2))
    for ax, immersion in zip(axes, (1.0, 0.05), strict=True):
        model = load_model(
            "milling_1dof", [f"cutting.radial_immersion={immersion}"], kind="milling"
        )
        process, system = milling_from_model(model)
        # minima located between the speeds (refine_lobe_minimum), not read off the grid
        b_zoa = stability_lobes(system, process, bench_rpm, method="zoa")
        b_sdm = stability_lobes(system, process, bench_rpm, method="sdm")
        b_sdm.plot(ax, label="SDM", color="C0")
        b_zoa.plot(ax, label="ZOA", color="C1", shade=False)
        ax.set_title(f"1-DOF benchmark, a/D = {immersion:g}")
        lim = zoa_absolute_limit(system, process).depth
        limits[immersion] = (altintas_budak_limit(system, process), lim)
        flips = sum(k == "flip" for k in b_sdm.kind)
        minima[immersion] = (
            b_zoa.min_critical_depth * 1e3,
            b_sdm.min_critical_depth * 1e3,
            b_sdm.kind_of_min,
            flips,
        )
        bench_rows.append(
            [
                f"{immersion:g}",
                lim * 1e3,
                b_zoa.min_critical_depth * 1e3,
                b_sdm.min_critical_depth * 1e3,
                f"{b_sdm.rpm_of_min:.0f}",
                b_sdm.kind_of_min,
                flips,
            ]
        )
    save_figure(fig, ctx.figure_path(figs[0]))
    s_zoa, s_sdm, _, _ = minima[1.0]
    l_zoa, l_sdm, l_kind, l_flips = minima[0.05]
    bench_words = (
        f"In slotting the averaged solution's minimum is within {abs(s_zoa / s_sdm - 1):.0%} "
        f"of the time-domain one; at a/D = 0.05 the time-domain method finds flip "
        f"(period-doubling) lobes at {l_flips} of the {n_bench} speeds, which the zero-order "
        f"method cannot see: its minimum, {l_zoa:.3g} mm, is {abs(l_zoa / l_sdm - 1):.0%} "
        f"{'above' if l_zoa > l_sdm else 'below'} the time-domain {l_sdm:.3g} mm ({l_kind})."
    )

    # --- prototype III, configurations side by side -----------------------------------
    p3 = load_model("prototype3", kind="pkm")
    cut_model = load_model("milling_pkm", kind="milling")
    cut = process_from_model(cut_model)
    n_pkm = ctx.pick(N_PKM)
    rpm = np.linspace(*PKM_RPM, n_pkm)
    sdm_configs = ctx.pick(SDM_CONFIGS)
    sdm_rpm = np.linspace(*PKM_RPM, 10) if ctx.quick else rpm
    sdm_modes = 3 if ctx.quick else DEFAULT_N_MODES
    fig, axes = new_figure(2, 2, size=(12.0, 8.0), sharex=True)
    cfg_rows: list[list[object]] = []
    base_frame: dict[str, float] = {}
    zoa_min: dict[str, float] = {}  # [m]
    tilts: dict[str, float] = {}  # [deg]
    sdm_of = {}
    for ax, name in zip(np.ravel(axes), CONFIGURATIONS, strict=True):
        zoa = configuration_stability(p3, name, process=cut, rpm=rpm)
        if name in sdm_configs:
            sdm = configuration_stability(
                p3, name, process=cut, rpm=sdm_rpm, method="sdm", n_modes=sdm_modes
            )
            sdm_of[name] = sdm
            sdm.lobes.plot(ax, label="SDM", color="C0")
        zoa.lobes.plot(ax, label="ZOA", color="C1", shade=name not in sdm_configs)
        ax.set_ylim(0.0, 5.0 * zoa.min_critical_depth * 1e3)  # the lowest lobes
        ax.set_title(f"prototype III {name}")
        mf = machine_frame(p3, name)
        tilt = math.degrees(math.acos(cutting_axes(mf.configuration.state.pose)[2, 2]))
        modal = modal_analysis(assemble(mf.frame), DEFAULT_N_MODES)
        flat = stability_lobes(
            tool_tip_system_from_fe(modal, residual=True), cut, rpm, method="zoa"
        )
        base_frame[name] = flat.min_critical_depth
        zoa_min[name] = zoa.min_critical_depth
        tilts[name] = tilt
        s = sdm_of.get(name)
        cfg_rows.append(
            [
                name,
                f"{tilt:.1f}",
                ", ".join(f"{f:.0f}" for f in zoa.modes_hz[:3]),
                zoa.zoa_absolute_limit * 1e3,
                zoa.min_critical_depth * 1e3,
                f"{zoa.rpm_of_min:.0f}",
                "-" if s is None else f"{s.min_critical_depth * 1e3:.4g}",
                "-" if s is None else f"{s.rpm_of_min:.0f} ({s.kind_of_min})",
                flat.min_critical_depth * 1e3,
            ]
        )
    save_figure(fig, ctx.figure_path(figs[1]))
    spread = max(zoa_min.values()) / min(zoa_min.values())
    max_tilt = max(tilts.values())
    tilt_error = max(abs(base_frame[n] / zoa_min[n] - 1) for n in CONFIGURATIONS)
    aa = sdm_of["AA"]
    # the zero-order minimum over the speeds the time-domain run used
    aa_zoa = configuration_stability(p3, "AA", process=cut, rpm=sdm_rpm).min_critical_depth
    aa_words = ""
    if aa.kind_of_min == "flip":
        half = cut.teeth * aa.rpm_of_min / 120.0  # half the tooth-passing frequency [Hz]
        near = float(aa.modes_hz[int(np.argmin(np.abs(aa.modes_hz - half)))])
        aa_words = (
            f": period doubling, chatter at half the tooth-passing frequency, {half:.0f} Hz, "
            f"next to the {near:.0f} Hz mode"
        )
    rel = aa.min_critical_depth / aa_zoa - 1.0
    missed = ", as it misses the flip lobes" if aa.kind_of_min == "flip" else ""
    aa_verdict = (
        f"the averaged solution overestimates the stable depth by {-rel:.0%}, on the unsafe "
        f"side{missed}"
        if rel < 0
        else f"the averaged solution is {rel:.0%} below it, on the safe side"
    )

    # --- workspace map and roll ------------------------------------------------------
    n_grid = ctx.pick(N_GRID)
    half = 0.02
    grid = np.linspace(-half, half, n_grid)
    map_rpm = np.linspace(*PKM_RPM, ctx.pick(N_MAP_RPM))
    smap = stability_map(p3, grid, grid, process=cut, rpm=map_rpm)
    fig, ax = new_figure(size=(6.0, 5.0))
    smap.plot(ax)
    save_figure(fig, ctx.figure_path(figs[2]))
    ok = smap.feasible
    dmap = smap.min_critical_depth[ok]

    x, y, z, a, b = ROLL_POSE_DEG
    roll = stability_roll_study(
        p3,
        [x, y, z, math.radians(a), math.radians(b), 0.0],
        process=cut,
        rpm=map_rpm,
        n_rolls=ctx.pick(N_ROLLS),
    )
    fig, ax = new_figure(size=(7.0, 4.2))
    roll.plot(ax)
    ax.set_title(f"prototype III at x = {x * 1e3:g} mm, tilt a = {a:g} deg")
    save_figure(fig, ctx.figure_path(figs[3]))
    rd = roll.min_critical_depth[np.isfinite(roll.min_critical_depth)]

    body = f"""
<p>Regenerative chatter limits the axial depth of cut; the stability lobe diagram gives the
critical depth at each spindle speed. <code>flexpkm.analysis.chatter</code> computes it by the
zero-order approximation (ZOA, Altintas and Budak 1995: the directional matrix averaged over
a tooth period, Hopf lobes only) and by the first-order semi-discretisation (SDM, Insperger
and Stépán 2004: the Floquet multipliers of the periodic delay equation, Hopf and flip
lobes); at each speed the critical depth is a root of the spectral radius, not a grid
reading.</p>
<h3>The published one-degree-of-freedom benchmark</h3>
<p>Two teeth, K<sub>t</sub> = 6·10⁸ N/m², K<sub>n</sub> = 2·10⁸ N/m², one mode of 922 Hz,
ζ = 0.011, 0.03993 kg, down-milling, {n_bench} speeds over 5000–25000 rpm (model file
<code>milling_1dof</code>). The tests check both methods against an independent brute-force
Floquet computation (<code>tests/reference/chatter_reference.py</code>), ZOA's absolute limit
against its closed form and the SDM's second-order convergence.</p>
<img src="{figs[0]}" alt="benchmark lobes">
{
        table_html(
            [
                "a/D",
                "ZOA absolute limit [mm]",
                "ZOA min [mm]",
                "SDM min [mm]",
                "at [rpm]",
                "kind",
                "flip speeds",
            ],
            bench_rows,
        )
    }
<p>{bench_words}</p>
<h3>Prototype III in four configurations</h3>
<p>The tool-tip receptance of the FE model of each configuration (thesis Table 3.2,
{DEFAULT_N_MODES} FE modes; the zero-order method adds the residual compliance of the
truncated ones) in the plane of the cut, normal to the tool axis; the cut of
<code>milling_pkm</code> ([E]: the benchmark's coefficients, {cut.teeth} teeth,
a/D = {cut.radial_immersion:g}, {cut.direction}-milling; the thesis gives no cutting data).
Per configuration (<code>configuration_stability</code>,
the per-point analysis a workspace sweep calls). The tests check the time-domain method on
the coupled three-mode tool tip of CC against an independent brute-force Floquet computation
(<code>tests/reference/chatter_machine_reference.py</code>: second-order convergence to it, the
same Hopf and flip kinds).</p>
<img src="{figs[1]}" alt="lobes of prototype III per configuration">
{
        table_html(
            [
                "configuration",
                "tool tilt [deg]",
                "first modes [Hz]",
                "ZOA absolute limit [mm]",
                "ZOA min [mm]",
                "at [rpm]",
                "SDM min [mm]",
                "at [rpm] (kind)",
                "ZOA min, base x-y [mm]",
            ],
            cfg_rows,
        )
    }
<p>The smallest zero-order depth changes by a factor {spread:.2f} between these
configurations: the machine's chatter limit depends on where it cuts, as its dynamic
stiffness does (thesis section 3.3). In AA the time-domain minimum is
{aa.min_critical_depth * 1e3:.3g} mm ({aa.kind_of_min} at {aa.rpm_of_min:.0f} rpm{aa_words})
against the zero-order {aa_zoa * 1e3:.3g} mm over the same speeds: {aa_verdict}. The
configurations of Table 3.2 tilt the tool by up to {max_tilt:.1f}°; the plane of the cut
then takes part of the tool tip's z compliance, and the base frame's x-y block (last column)
would misstate the zero-order minimum by up to {tilt_error:.0%}.</p>
<h3>Over the workspace and the redundant roll</h3>
<p>The zero-order minimum over {map_rpm.size} speeds on a {n_grid} × {n_grid} grid of tool
positions (±{half * 1e3:g} mm about the machine axis at the home height and orientation,
<code>stability_map</code>): {np.count_nonzero(ok)} of {ok.size} poses are reachable, their minimum
depths span {float(dmap.min()) * 1e3:.3g}–{float(dmap.max()) * 1e3:.3g} mm. The feed is along
the base x axis everywhere, which is why the map does not share the machine's three-fold
symmetry. At the tool pose of the redundancy section (x = {x * 1e3:g} mm, tilt a = {a:g}°)
the roll about the tool axis, swept over
its feasible range (<code>stability_roll_study</code>), changes the minimum depth from
{float(rd.min()) * 1e3:.3g} to {float(rd.max()) * 1e3:.3g} mm; the deepest roll of the
{roll.rolls.size}-point grid is c = {math.degrees(roll.best_roll):.1f}°. Along a tool path,
<code>stability_roll_path</code> chooses the roll per point that maximises the smallest depth
along the path within the joint limits and a roll-rate bound (the bottleneck dynamic
programming of the redundancy section).</p>
<img src="{figs[2]}" alt="minimum critical depth over x-y">
<img src="{figs[3]}" alt="minimum critical depth over the roll">
"""
    claims = _claims(limits, minima, spread, float(rd.max() / rd.min()))
    return Section(
        TITLE,
        body,
        figs,
        claims=tuple(claims),
        reductions=(N_BENCH, N_PKM, SDM_CONFIGS, N_GRID, N_MAP_RPM, N_ROLLS),
    )


__all__ = ["CONFIGURATIONS", "ORDER", "PKM_RPM", "ROLL_POSE_DEG", "TITLE", "build"]
