"""Drawing of sweep results: workspace maps of dynamic stiffness and dominant frequency.

References
----------
Thesis Figs 3.12–3.16 (configuration dependence of the tool-tip FRF), drawn here as maps
over the workspace.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from flexpkm.plotting import new_figure

__all__ = ["plot_map", "plot_workspace_maps"]


def _axis_values(da: Any, dim: str) -> tuple[Any, str]:
    """Coordinate values for display (radians shown in degrees) and the axis label."""
    units = da[dim].attrs.get("units", "")
    v = np.asarray(da[dim].values, dtype=float)
    if units == "rad":
        return np.rad2deg(v), f"{dim} [deg]"
    if units == "m":
        return v * 1e3, f"{dim} [mm]"
    return v, f"{dim} [{units}]" if units else dim


def plot_map(da: Any, ax: Any = None, *, log: bool | None = None, cmap: str = "viridis") -> Any:
    """Draw one map from :func:`flexpkm.sweep.workspace_map` (``(y, x)``) on ``ax``.

    Points not computed (infeasible) stay blank.  ``log`` (default: for stiffness and
    compliance) uses a logarithmic colour scale.  Returns the axes.
    """
    from matplotlib.colors import LogNorm

    if ax is None:
        _, ax = new_figure()
    ydim, xdim = (str(d) for d in da.dims)
    xs, xl = _axis_values(da, xdim)
    ys, yl = _axis_values(da, ydim)
    data = np.asarray(da.values, dtype=float)
    units = da.attrs.get("units", "")
    if log is None:
        log = units in ("N m-1", "m N-1")
    finite = data[np.isfinite(data) & (data > 0)] if log else data[np.isfinite(data)]
    norm = LogNorm(vmin=finite.min(), vmax=finite.max()) if log and finite.size else None
    mesh = ax.pcolormesh(
        xs, ys, np.ma.masked_invalid(data), shading="nearest", norm=norm, cmap=cmap
    )
    cb = ax.figure.colorbar(mesh, ax=ax)
    label = {"N m-1": "N/m", "m N-1": "m/N", "min-1": "rpm"}.get(units, units)
    cb.set_label(f"[{label}]")
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    held = da.attrs.get("at", {})
    units = da.attrs.get("held_units", {})
    where = ", ".join(
        f"{k}={np.rad2deg(v):.3g}°" if units.get(k) == "rad" else f"{k}={v:.4g}"
        for k, v in held.items()
    )
    d = da.attrs.get("direction", "")
    head = f"direction {d}" if d else str(da.attrs.get("long_name", ""))  # a scalar variable
    ax.set_title(head + (f" ({where})" if where else ""))
    if not np.all(np.isfinite(data)):
        ax.set_facecolor("#dddddd")  # infeasible points: grey background
    return ax


def plot_workspace_maps(maps: Sequence[Any], *, title: str = "") -> Any:
    """Maps side by side (e.g. the x, y, z directions); a sequence of such rows gives one
    row per entry (e.g. stiffness above, dominant frequency below).  Returns the figure."""
    rows = [list(r) for r in maps] if maps and isinstance(maps[0], (list, tuple)) else [maps]
    ncol = max(len(r) for r in rows)
    fig, axes = new_figure(len(rows), ncol, size=(4.6 * ncol, 3.9 * len(rows)))
    axes = np.atleast_2d(np.asarray(axes, dtype=object).reshape(len(rows), ncol))
    for r, row in enumerate(rows):
        for c in range(ncol):
            if c < len(row):
                plot_map(row[c], axes[r, c])
            else:
                axes[r, c].set_visible(False)
    if title:
        fig.suptitle(title)
    return fig
