"""Stability lobe diagrams (milling chatter).  matplotlib is imported lazily.

References
----------
Insperger and Stépán (2004) (stability charts with Hopf and flip lobes); Altintas and Budak
(1995).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexpkm.plotting import new_figure

__all__ = [
    "plot_lobe_curves",
    "plot_lobes",
    "plot_roll_path_stability",
    "plot_roll_stability",
    "plot_stability_map",
]

#: Line style of each kind of stability loss.
_STYLE = {
    "hopf": {"linestyle": "-", "linewidth": 1.6},
    "flip": {"linestyle": "--", "linewidth": 2.2},
    "fold": {"linestyle": ":", "linewidth": 2.2},
}
_NAME = {"hopf": "Hopf", "flip": "flip (period doubling)", "fold": "fold"}


def plot_lobes(
    lobes: Any,
    ax: Any = None,
    *,
    label: str | None = None,
    color: str | None = None,
    shade: bool = True,
) -> Any:
    """Critical depth [mm] over spindle speed [rpm]; flip and Hopf parts distinguished.

    Parameters
    ----------
    lobes : StabilityLobes
    ax : matplotlib axes, optional
    label : str, optional
        Legend prefix (default: the method name).
    color : str, optional
        Colour of the Hopf parts (flip parts are drawn dashed in red, fold dotted green).
    shade : bool
        Shade the stable region below the curve.

    Returns
    -------
    matplotlib axes
    """
    if ax is None:
        _, ax = new_figure()
    ax.autoscale(enable=True, axis="y")  # a second diagram on the same axes must fit too
    rpm = np.asarray(lobes.rpm)
    depth_mm = np.where(np.isfinite(lobes.critical_depth), lobes.critical_depth * 1e3, np.nan)
    kinds = np.asarray(lobes.kind)
    prefix = label if label is not None else lobes.method.upper()
    base = color or "C0"
    colours = {"hopf": base, "flip": "C3", "fold": "C2"}
    if shade:
        ax.fill_between(rpm, 0.0, depth_mm, color=base, alpha=0.12, linewidth=0)
    for kind, style in _STYLE.items():
        mask = kinds == kind
        if not np.any(mask):
            continue
        # extend each run by one point on both sides so that the parts join up
        grown = mask.copy()
        grown[1:] |= mask[:-1]
        grown[:-1] |= mask[1:]
        y = np.where(grown, depth_mm, np.nan)
        ax.plot(rpm, y, color=colours[kind], label=f"{prefix} {_NAME[kind]}", **style)
    ax.set_xlabel("spindle speed [rpm]")
    ax.set_ylabel("axial depth of cut [mm]")
    ax.set_xlim(float(rpm.min()), float(rpm.max()))
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_lobe_curves(
    curves: Any,
    ax: Any = None,
    *,
    rpm_range: tuple[float, float] | None = None,
    depth_max: float | None = None,
) -> Any:
    """Every zero-order lobe as a thin line (depth [mm] over speed [rpm]).

    Parameters
    ----------
    curves : ZOALobeCurves
    ax : matplotlib axes, optional
    rpm_range : (float, float), optional
        Speed axis limits [rpm].
    depth_max : float, optional
        Depth axis limit [m] (default: five times the smallest depth).

    Returns
    -------
    matplotlib axes
    """
    if ax is None:
        _, ax = new_figure()
    for c in range(curves.rpm.shape[0]):
        ax.plot(curves.rpm[c], curves.depth[c] * 1e3, color="0.5", linewidth=0.8)
    top = depth_max if depth_max is not None else 5.0 * float(np.nanmin(curves.depth))
    ax.set_ylim(0.0, top * 1e3)
    if rpm_range is not None:
        ax.set_xlim(*rpm_range)
    ax.set_xlabel("spindle speed [rpm]")
    ax.set_ylabel("axial depth of cut [mm]")
    ax.grid(True, alpha=0.3)
    return ax


def _depth_mesh(ax: Any, x: Any, y: Any, depth: Any, method: str) -> None:
    """Critical depths [m] of shape (n_y, n_x) as a colour mesh in mm; non-finite blank."""
    d = np.asarray(depth, dtype=float)
    shown = np.ma.masked_invalid(np.where(np.isinf(d), np.nan, d) * 1e3)
    if np.size(x) > 1 and np.size(y) > 1:
        mesh = ax.pcolormesh(x, y, shown, shading="nearest", cmap="viridis")
    else:
        mesh = ax.scatter(*np.meshgrid(x, y), c=shown, cmap="viridis")
    ax.figure.colorbar(mesh, ax=ax, label=f"min. critical depth [mm] ({method.upper()})")


def plot_stability_map(smap: Any, ax: Any = None) -> Any:
    """Minimum critical depth [mm] over the x-y grid; infeasible poses left blank.

    Parameters
    ----------
    smap : StabilityMap
    ax : matplotlib axes, optional

    Returns
    -------
    matplotlib axes
    """
    if ax is None:
        _, ax = new_figure()
    x_mm, y_mm = np.asarray(smap.x) * 1e3, np.asarray(smap.y) * 1e3
    _depth_mesh(ax, x_mm, y_mm, smap.min_critical_depth, smap.method)
    ax.set_xlabel("tool x [mm]")
    ax.set_ylabel("tool y [mm]")
    ax.set_title(f"z = {smap.z * 1e3:.1f} mm")
    ax.set_aspect("equal")
    return ax


def plot_roll_stability(study: Any, ax: Any = None) -> Any:
    """Minimum critical depth [mm] against the roll about the tool axis [deg].

    Parameters
    ----------
    study : StabilityRollStudy
    ax : matplotlib axes, optional

    Returns
    -------
    matplotlib axes
    """
    if ax is None:
        _, ax = new_figure()
    rolls = np.rad2deg(study.rolls)
    ax.plot(rolls, np.asarray(study.min_critical_depth) * 1e3, "o-", label="minimum over speeds")
    if np.isfinite(study.best_roll):
        ax.axvline(np.rad2deg(study.best_roll), color="C3", linestyle="--", label="deepest")
    ax.set_xlabel("roll c [deg]")
    ax.set_ylabel(f"min. critical depth [mm] ({study.method.upper()})")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_roll_path_stability(path: Any, ax: Any = None) -> Any:
    """Minimum depth [mm] over path point and roll, and the chosen roll sequence.

    Parameters
    ----------
    path : StabilityRollPath
    ax : matplotlib axes, optional

    Returns
    -------
    matplotlib axes
    """
    if ax is None:
        _, ax = new_figure()
    table = np.asarray(path.table, dtype=float)
    k = np.arange(table.shape[0])
    _depth_mesh(ax, k, np.rad2deg(path.roll_grid), table.T, path.method)
    ax.plot(k, np.rad2deg(path.rolls), "w.-", label="chosen roll")
    ax.set_xlabel("path point")
    ax.set_ylabel("roll c [deg]")
    ax.legend(fontsize="small")
    return ax
