"""Figures of the time-domain dynamics: tool-tip responses (thesis Figs 2.11–2.16), FRFs,
the FE convergence and the spin-up beam.

References
----------
Thesis section 2.2.3 (Figs 2.11–2.16); Kane, Ryan & Banerjee (1987) (spin-up beam).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexpkm.plotting import new_figure


def _axes(ax: Any) -> Any:
    if ax is None:
        _, ax = new_figure()
    return ax


def plot_response(resp: Any, ax: Any = None, *, label: str | None = None) -> Any:
    """Elastic tool-tip deviation [µm] of a :class:`~flexpkm.dynamics.PKMResponse`."""
    ax = _axes(ax)
    d = resp.tcp_elastic * 1e6
    for k, c in enumerate("xyz"):
        if np.any(d[k]):
            ax.plot(resp.t, d[k], label=f"{label + ' ' if label else ''}{c}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("tool-tip deviation [µm]")
    ax.legend(fontsize="small")
    return ax


def plot_thesis_set(res: Any, ax: Any = None) -> Any:
    """A set of thesis section 2.2.3: the pair and its reference (Figs 2.11–2.16 style)."""
    ax = _axes(ax)
    s = res.signals * 1e6
    r = res.set.mass_ratio
    ax.plot(res.t, s[1], "-", lw=1.4, label=f"{res.set.label(True)} (reference), r = {r:.4g}")
    ax.plot(res.t, s[0], "--", lw=1.1, label=f"{res.set.label(False)}, r = {r:.4g}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("tool-tip response [µm]")
    ax.set_title(f"set {res.set.name} (thesis Fig. {res.set.figure})", fontsize="medium")
    # headroom above the response for the legend, which otherwise covers the curves
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.35 * (hi - lo))
    ax.legend(fontsize="x-small", loc="upper center")
    return ax


def plot_frf(lin: Any, ax: Any = None, *, fmax_hz: float | None = None) -> Any:
    """Magnitudes of the direct tool-tip compliances of a linearised PKM [m/N]."""
    ax = _axes(ax)
    f_top = fmax_hz or 1.5 * float(np.max(lin.freq_hz))
    f = np.linspace(1.0, f_top, 2000)
    H = lin.frf(2 * np.pi * f)
    for k, c in enumerate("xyz"):
        if np.any(np.abs(H[k, k]) > 0):
            ax.semilogy(f, np.abs(H[k, k]), label=f"{c}{c}")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|H| [m/N]")
    ax.legend(fontsize="small")
    return ax


def plot_fe_convergence(res: Any, ax: Any = None) -> Any:
    """|frequency error| against shape functions per plane, one line per mode."""
    ax = _axes(ax)
    err = np.abs(res.error_percent)
    for k, (p, i) in enumerate(zip(res.plane, res.index, strict=True)):
        ax.semilogy(
            res.n_shapes,
            np.maximum(err[k], 1e-4),
            "o-" if p == "out-of-plane" else "s--",
            label=f"{p} {i}",
        )
    ax.set_xlabel("shape functions per plane")
    ax.set_ylabel("|f_AMM - f_FE| / f_FE [%]")
    ax.legend(fontsize="x-small", ncol=2)
    return ax


def plot_spinup(resp: Any, ax: Any = None, *, label: str | None = None) -> Any:
    """Tip deflection of the spin-up beam [m] in the rotating frame."""
    ax = _axes(ax)
    ax.plot(resp.t, resp.tip_deflection[0], label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("tip deflection [m]")
    if label:
        ax.legend(fontsize="small")
    return ax


__all__ = [
    "plot_fe_convergence",
    "plot_frf",
    "plot_response",
    "plot_spinup",
    "plot_thesis_set",
]
