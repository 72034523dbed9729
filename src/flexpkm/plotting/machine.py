"""Figures of the machine studies: the roll-angle sweep, a tool path's rolls, the
architecture comparison and the two-fidelity ranking.

matplotlib is imported lazily (through :func:`flexpkm.plotting.new_figure`).

References
----------
Thesis section 3.3.3 (Figs 3.19–3.20), section 3.3.2 (Fig. 3.18), Fig. 3.16.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from flexpkm.plotting import new_figure

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.machine import ArchitectureComparison, FidelityComparison
    from flexpkm.analysis.redundancy import RollPath, RollStudy

__all__ = ["plot_architectures", "plot_fidelity", "plot_roll_path", "plot_roll_study"]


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
    """|H_xx|, |H_yy|, |H_zz| at Home for each architecture (Fig. 3.18 style).

    ``ax`` may be a sequence of three axes.

    References
    ----------
    Thesis section 3.3.2, Fig. 3.18.
    """
    if ax is None:
        _, ax = new_figure(1, 3, size=(14.0, 4.0))
    axes = np.atleast_1d(ax)
    for i, a in enumerate(axes[:3]):
        for name, frf in zip(cmp.names, cmp.frfs, strict=True):
            a.semilogy(frf.freq_hz, np.abs(frf.H[i, i]), lw=1.0, label=name)
        d = "xyz"[i]
        a.set_title(f"|H_{d}{d}| at Home")
        a.set_xlabel("frequency [Hz]")
        a.set_ylabel("receptance [m/N]")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize="x-small")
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
