"""Report section: dynamic stiffness over the workspace of prototype III (a sweep).

References
----------
Thesis section 3.3.1, Figs 3.12–3.16 (configuration dependence of the tool-tip FRF),
section 6.2 (a workspace-wide map of dynamic stiffness).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexpkm.report import Claim, Reduction, ReportContext, Section, table_html
from flexpkm.report.sections.s08_redundancy import AMPLITUDE_VARIES, FREQUENCY_VARIES

ORDER = 70
TITLE = "Workspace maps of dynamic stiffness (prototype III)"

#: Height of the x–y slice [m] (the home pose's tool tip is at 0.30248 m).
SLICE_Z = 0.30
#: Half-width of the slice [m].
HALF_WIDTH = 0.04
N_GRID = Reduction("poses per axis of the x-y grid", full=17, quick=5)
#: The quick build's tool-tip analysis (the full one is ``TCPResponse()``: 30 modes, 1000
#: frequencies).
N_MODES = Reduction("modes per pose", full=30, quick=12)
N_FREQ = Reduction("frequency points per pose", full=1000, quick=200)


def _claims(stats: dict[str, Any], f1_range: tuple[float, float]) -> list[Claim]:
    """Section 3.3.1/3.4's configuration dependence "within the workspace", computed.

    "Strong" and "undergoes variations" are read with the thresholds of the redundancy
    section's roll claims (Fig. 3.20): a spread max/min - 1 above 10 % for the peak
    amplitude, above 1 % for the frequency.
    """
    k = stats["variables"]["min_dynamic_stiffness"]
    f = stats["variables"]["dominant_frequency"]
    k_spread = {d: k[d]["max"] / k[d]["min"] - 1.0 for d in "xyz"}
    f_spread = {d: f[d]["max"] / f[d]["min"] - 1.0 for d in "xyz"}
    detail = "; ".join
    return [
        Claim(
            ref="sections 3.3.1, 3.4 (Figs 3.12–3.14): dynamic stiffness varies over the workspace",
            thesis="a strong dependence on the configuration in the FRF peak amplitudes",
            ours=max(k_spread.values()) > AMPLITUDE_VARIES,
            kind="trend",
            detail=detail(f"{d}: {100 * v:.1f} %" for d, v in k_spread.items())
            + f" spread of 1/max|H|; threshold {100 * AMPLITUDE_VARIES:g} %",
            note="over an x-y slice at one height and orientation; the thesis's 8 "
            "configurations also tilt and roll the platform",
        ),
        Claim(
            ref="sections 3.3.1, 3.4 (Figs 3.12–3.14): and the peak frequencies",
            thesis="a strong dependence on the configuration in the corresponding frequencies",
            ours=max(f_spread.values()) > FREQUENCY_VARIES,
            kind="trend",
            detail=detail(f"{d}: {100 * v:.1f} %" for d, v in f_spread.items())
            + f" spread of the dominant peak; threshold {100 * FREQUENCY_VARIES:g} %",
            note="the highest peak also moves from one mode to another across the slice; "
            f"the first natural frequency alone spans {f1_range[0]:.1f}–{f1_range[1]:.1f} Hz",
        ),
    ]


def build(ctx: ReportContext) -> Section:
    """A pose-grid sweep of prototype III at one height; maps per direction and a table."""
    from flexpkm.models import load_model
    from flexpkm.plotting import save_figure
    from flexpkm.plotting.sweep import plot_workspace_maps
    from flexpkm.sweep import (
        STATUS,
        Axis,
        PoseGrid,
        ProcessPool,
        Serial,
        SweepSpec,
        TCPResponse,
        open_sweep,
        run_sweep,
        sweep_statistics,
        workspace_map,
    )

    n = ctx.pick(N_GRID)
    analysis = TCPResponse(n_modes=ctx.pick(N_MODES), n_freq=ctx.pick(N_FREQ))
    grid = PoseGrid(
        (
            Axis("x", np.linspace(-HALF_WIDTH, HALF_WIDTH, n), "m"),
            Axis("y", np.linspace(-HALF_WIDTH, HALF_WIDTH, n), "m"),
            Axis("z", np.array([SLICE_Z]), "m"),
        )
    )
    spec = SweepSpec(load_model("prototype3", kind="pkm"), grid, analysis=analysis)
    store = ctx.out_dir / "s07_workspace.zarr"
    engine = Serial() if ctx.quick else ProcessPool()
    summary = run_sweep(spec, store, engine=engine, overwrite=True)
    ds = open_sweep(store)
    stiff = [workspace_map(ds, "min_dynamic_stiffness", d) for d in "xyz"]
    freq = [workspace_map(ds, "dominant_frequency", d) for d in "xyz"]
    fig_name = "s07_workspace.png"
    save_figure(
        plot_workspace_maps(
            [stiff, freq],
            title=f"prototype III at z = {SLICE_Z} m, home orientation: minimum dynamic "
            "stiffness (top) and dominant frequency (bottom) per direction",
        ),
        ctx.figure_path(fig_name),
    )
    stats = sweep_statistics(ds)
    f1 = np.asarray(ds["natural_frequency"].isel(mode=0).values, dtype=float)
    f1_range = (float(np.nanmin(f1)), float(np.nanmax(f1)))
    rows = []
    for d in "xyz":
        k = stats["variables"]["min_dynamic_stiffness"][d]
        f = stats["variables"]["dominant_frequency"][d]
        rows.append(
            [
                d,
                k["min"],
                k["median"],
                k["max"],
                k["max"] / k["min"],
                f"({k['argmin']['x'] * 1e3:.0f}, {k['argmin']['y'] * 1e3:.0f})",
                f"{f['min']:.0f}–{f['max']:.0f}",
            ]
        )
    reasons = ", ".join(
        f"{name.replace('_', ' ')}: {c}"
        for name, c in stats["status"].items()
        if c and name not in ("ok", "pending")
    )
    ok = stats["status"].get("ok", 0)
    head = [
        "direction",
        "min k_dyn [N/m]",
        "median [N/m]",
        "max [N/m]",
        "max / min",
        "softest at (x, y) [mm]",
        "dominant peak [Hz]",
    ]
    codes = ", ".join(f"{c} {name}" for c, name in STATUS.items())
    body = f"""
<p>A configuration sweep (<code>flexpkm.sweep</code>, as
<code>flexpkm sweep run --grid "x={-HALF_WIDTH}:{HALF_WIDTH}:{n},y={-HALF_WIDTH}:{HALF_WIDTH}:{n},
z={SLICE_Z}"</code>) of the prototype III model over an x–y slice of its workspace at the tool
height z = {SLICE_Z} m, the platform level (a = b = 0) and the roll angle c = 0: at each of the
{summary.points} poses the inverse kinematics, the frame model, {analysis.n_modes}
Sturm-checked modes and the tool-tip receptance over {analysis.fmax_hz:g} Hz — each point what
<code>flexpkm frf --pose</code> gives for that pose alone. The minimum dynamic stiffness
1/max|H<sub>dd</sub>| (thesis section 3.1) and the frequency of the highest peak, per direction,
are the maps of the thesis's configuration dependence (Figs 3.12–3.16: 8 configurations)
over the whole slice. Results: Zarr store <code>s07_workspace.zarr</code>, status codes
{codes}.</p>
<img src="{fig_name}" alt="workspace maps">
{table_html(head, rows)}
<p>{ok} of {summary.points} poses computed; the grey cells are outside the joint ranges or the
workspace ({reasons or "none"}): recorded with their reason, not fatal. Across the slice the
minimum dynamic stiffness varies by a factor {rows[0][4]:.1f} (x), {rows[1][4]:.1f} (y) and
{rows[2][4]:.1f} (z). The maps are symmetric about y = 0 (the mirror plane of the model: chain 1
lies on the +x axis, chains 2 and 3 at ±120°) but not about x = 0. Absolute values follow
from the [E] dimensions of the model file (see the prototypes section), so, as the thesis
argues for its simplified FE model, only the relative variation is comparable.</p>
"""
    return Section(
        TITLE,
        body,
        (fig_name,),
        claims=tuple(_claims(stats, f1_range)),
        reductions=(N_GRID, N_MODES, N_FREQ),
    )
