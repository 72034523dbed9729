"""Report section: dynamic stiffness over the workspace of prototype III (a sweep).

References
----------
Thesis section 3.3.1, Figs 3.12–3.16 (configuration dependence of the tool-tip FRF),
section 6.2 (a workspace-wide map of dynamic stiffness).
"""

from __future__ import annotations

import numpy as np

from flexpkm.report import ReportContext, Section, table_html

ORDER = 70
TITLE = "Workspace maps of dynamic stiffness (prototype III)"

#: Height of the x–y slice [m] (the home pose's tool tip is at 0.30248 m).
SLICE_Z = 0.30
#: Half-width of the slice [m].
HALF_WIDTH = 0.04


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

    n = 5 if ctx.quick else 17
    analysis = TCPResponse(n_modes=12, n_freq=200) if ctx.quick else TCPResponse()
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
    return Section(TITLE, body, (fig_name,))
