"""Figures of the machine studies: tool-tip FRFs over configurations (magnitude and phase),
the roll-angle sweep, a tool path's rolls, the architecture comparison and the two-fidelity
ranking.

matplotlib is imported lazily (through :func:`flexpkm.plotting.new_figure`).

References
----------
Thesis Figs 3.8–3.14 (FRFs per configuration), section 3.3.3 (Figs 3.19–3.20), section
3.3.2 (Fig. 3.18), Fig. 3.16.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from flexpkm.plotting import new_figure
from flexpkm.plotting.fem import format_phase_axes, phase_deg

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.machine import (
        ArchitectureComparison,
        ConfigurationFRFs,
        FidelityComparison,
    )
    from flexpkm.analysis.redundancy import RollPath, RollStudy

__all__ = [
    "plot_architectures",
    "plot_configuration_frfs",
    "plot_fidelity",
    "plot_roll_path",
    "plot_roll_study",
]

#: Decades of magnitude shown (and below which the phase is not drawn): the cross terms of
#: symmetric configurations vanish to rounding.
DECADES = 5


def plot_configuration_frfs(
    study: ConfigurationFRFs,
    pairs: Sequence[tuple[int, int]],
    axes: Any = None,
    *,
    title: str = "",
) -> Any:
    """|H_ij| [m/N] (top row) and its phase [deg] (bottom row) per configuration.

    Parameters
    ----------
    study : ConfigurationFRFs
        From :func:`flexpkm.analysis.machine.configuration_frfs` or ``redundancy_frfs``.
    pairs : sequence of (int, int)
        Receptance entries (0-based output, input of ``x, y, z``), one column each.
    axes : (2, n_pairs) array of matplotlib axes, optional
        Default: a new figure.
    title : str
        Prefix of each column's title.

    Returns
    -------
    (2, n_pairs) array of matplotlib axes

    References
    ----------
    Thesis Figs 3.8–3.10 (prototype II), 3.12–3.14 (prototype III), 3.20 (redundancy).
    """
    n = len(pairs)
    if axes is None:
        _, axes = new_figure(2, n, size=(5.0 * n, 6.4), sharex="col", squeeze=False)
    axes = np.asarray(axes).reshape(2, n)
    for col, (i, j) in enumerate(pairs):
        mag_ax, ph_ax = axes[0, col], axes[1, col]
        top = max(float(np.abs(frf.H[i, j]).max()) for frf in study.frfs)
        for name, frf in zip(study.configurations, study.frfs, strict=True):
            h = frf.H[i, j]
            (line,) = mag_ax.semilogy(frf.freq_hz, np.abs(h), label=name, lw=1.0)
            ph = phase_deg(h, floor=10.0**-DECADES, reference=top)
            ph_ax.plot(frf.freq_hz, ph, lw=0.9, color=line.get_color())
        mag_ax.set_ylim(top * 10.0**-DECADES, top * 2.0)
        lab = "xyz"[i] + "xyz"[j]
        mag_ax.set_title(f"{title}: |H_{lab}|" if title else f"|H_{lab}|")
        mag_ax.set_ylabel("receptance [m/N]")
        mag_ax.grid(True, which="both", alpha=0.3)
        mag_ax.legend(fontsize="x-small", ncol=2)
        format_phase_axes(ph_ax)
    return axes


def plot_roll_study(study: RollStudy, ax: Any = None) -> Any:
    """Minimum dynamic stiffness per direction and the objective against the roll [deg].

    Feasible branches only; the refined optimum is marked.

    References
    ----------
    Thesis section 3.3.3, Fig. 3.20.
    """
    if ax is None:
        _, ax = new_figure(size=(7.0, 4.2))
    c = np.rad2deg(study.rolls)
    for ib, b in enumerate(study.branches):
        if not study.feasible[ib].any():
            continue
        tag = "" if ib == 0 else f" {b}"
        for i, d in enumerate("xyz"):
            ax.plot(c, study.k_min[ib, i], lw=1.0, label=f"k_min {d}{tag}")
        ax.plot(c, study.objective[ib], "k--", lw=1.5, label=f"objective{tag}")
    if study.best is not None:
        ax.plot(np.rad2deg(study.best.pose[5]), study.best.objective, "r*", ms=12, label="best")
    ax.set_yscale("log")
    ax.set_xlabel("roll c about the tool axis [deg]")
    ax.set_ylabel("minimum dynamic stiffness [N/m]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small")
    return ax


def plot_roll_path(path: RollPath, ax: Any = None) -> Any:
    """The objective table (point × roll) and the chosen roll sequence.

    References
    ----------
    Thesis section 6.2 (roll optimised along the tool path).
    """
    if ax is None:
        _, ax = new_figure(size=(7.0, 4.2))
    T = np.where(np.isfinite(path.table), path.table, np.nan)
    g = np.rad2deg(path.roll_grid)
    k = np.arange(T.shape[0])
    mesh = ax.pcolormesh(k, g, T.T, shading="nearest")
    ax.plot(k, np.rad2deg(path.rolls), "w.-", lw=1.5, label=f"chosen ({path.source})")
    ax.figure.colorbar(mesh, ax=ax, label="objective [N/m]")
    ax.set_xlabel("path point")
    ax.set_ylabel("roll [deg]")
    ax.legend(fontsize="small")
    return ax


def plot_architectures(cmp: ArchitectureComparison, ax: Any = None) -> Any:
    """|H_xx|, |H_yy|, |H_zz| at Home for each architecture (Fig. 3.18 style), with phase.

    ``ax`` may be three axes (magnitude only) or a (2, 3) array (magnitude above, phase
    [deg] below); default a new (2, 3) figure.

    References
    ----------
    Thesis section 3.3.2, Fig. 3.18.
    """
    if ax is None:
        _, ax = new_figure(2, 3, size=(14.0, 6.4), sharex="col")
    axes = np.asarray(ax)
    mag_axes = axes[0] if axes.ndim == 2 else np.atleast_1d(axes)
    ph_axes = axes[1] if axes.ndim == 2 else [None] * 3
    for i, (a, p) in enumerate(zip(mag_axes[:3], ph_axes[:3], strict=True)):
        for name, frf in zip(cmp.names, cmp.frfs, strict=True):
            (line,) = a.semilogy(frf.freq_hz, np.abs(frf.H[i, i]), lw=1.0, label=name)
            if p is not None:
                p.plot(frf.freq_hz, phase_deg(frf.H[i, i]), lw=0.9, color=line.get_color())
        d = "xyz"[i]
        a.set_title(f"|H_{d}{d}| at Home")
        if p is None:
            a.set_xlabel("frequency [Hz]")
        a.set_ylabel("receptance [m/N]")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize="x-small")
        if p is not None:
            format_phase_axes(p)
    return axes


def plot_fidelity(cmp: FidelityComparison, ax: Any = None) -> Any:
    """Peak amplitude per configuration, detailed vs simplified, each over its own mean
    (Fig. 3.16 style).

    References
    ----------
    Thesis Fig. 3.16.
    """
    if ax is None:
        _, ax = new_figure(size=(8.0, 4.0))
    x = np.arange(len(cmp.configurations))
    for k, (lab, amp) in enumerate((("detailed", cmp.detailed), ("simplified", cmp.simplified))):
        rel = amp / amp.mean(axis=1, keepdims=True)
        for d in range(3):
            ax.plot(
                x + 0.1 * (k - 0.5), rel[d], "o-" if k == 0 else "s--", label=f"{lab} {'xyz'[d]}"
            )
    ax.set_xticks(x, cmp.configurations)
    ax.set_ylabel("peak |H_dd| / mean over configurations")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", ncol=2)
    return ax
