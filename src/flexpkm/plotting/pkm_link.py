"""Figures of the PKM-link plant, its control and the real-time run (thesis Figs 5.13-5.15).

The ``plot`` methods of :mod:`flexpkm.piezo.machine_link` and
:mod:`flexpkm.control.runtime` delegate here.

References
----------
Thesis section 5.4.2, Figs 5.13 (open-loop FRFs per configuration), 5.14 (with and without
control), 5.15 (time response).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from flexpkm.plotting import new_figure, pyplot, save_figure

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.control.pkm_link import PKMLinkDesign
    from flexpkm.control.runtime.run import RTReport
    from flexpkm.piezo.machine_link import PKMLinkFamily, PKMLinkPlant


def _axes(ax: Any) -> Any:
    if ax is not None:
        return ax
    _, axis = new_figure()
    return axis


def _grid_hz(fmax_hz: float) -> np.ndarray:
    return np.linspace(20.0, fmax_hz, 4000)


def plot_plant(plant: PKMLinkPlant, ax: Any = None, *, pair: int = 1) -> Any:
    """|G(i w)| [dB] of one pair, static correction included, its modes marked."""
    axis = _axes(ax)
    f = _grid_hz(min(plant.fmax_hz, 2500.0))
    g = plant.collocated_system(pair).frf(2 * np.pi * f)[0, 0]
    axis.plot(f, 20 * np.log10(np.abs(g)), lw=1.0)
    for fr in plant.freq_hz[plant.freq_hz <= f[-1]]:
        axis.axvline(fr, color="0.85", lw=0.5, zorder=0)
    axis.set_xlabel("frequency [Hz]")
    axis.set_ylabel("|G| [dB V/V]")
    axis.set_title(f"{plant.name}: pair {pair}")
    return axis


def plot_family(fam: PKMLinkFamily, ax: Any = None) -> Any:
    """Open-loop |G| of every configuration with the measured set ranges (Fig. 5.13)."""
    axis = _axes(ax)
    f = _grid_hz(1800.0)
    for name, plant in zip(fam.configurations, fam.plants, strict=True):
        g = plant.collocated_system(fam.pair).frf(2 * np.pi * f)[0, 0]
        axis.plot(f, 20 * np.log10(np.abs(g)), lw=1.0, label=name)
    for rng in fam.thesis_hz:
        if rng is not None:
            axis.axvspan(rng[0], rng[1], color="0.9", zorder=0)
    axis.set_xlabel("frequency [Hz]")
    axis.set_ylabel("|G| [dB V/V]")
    axis.set_title("PKM link, pair 1, per configuration (grey: Fig. 5.13's sets)")
    axis.legend(fontsize=8)
    return axis


def save_family_plot(fam: PKMLinkFamily, path: str | os.PathLike[str]) -> Path:
    """Write :func:`plot_family` to ``path``."""
    fig, ax = new_figure()
    plot_family(fam, ax)
    return save_figure(fig, path)


def plot_design(design: PKMLinkDesign, fig: Any = None, *, at_rate: bool | None = None) -> Any:
    """Open- and closed-loop |y/d| of the sampled loop, one panel per configuration
    (Fig. 5.14), at the rate that works (if one was found) or at the design rate."""
    plt = pyplot()
    use_rate = design.comparison.rate_loop is not None if at_rate is None else at_rate
    f, ol, cl = design.frf_curves(at_rate=use_rate)
    names = design.plant_set.labels
    n = len(names)
    cols = 2 if n > 1 else 1
    rows = -(-n // cols)
    figure = fig if fig is not None else plt.figure(figsize=(10.0, 3.2 * rows))
    axes = figure.subplots(rows, cols, squeeze=False)
    fs = design.design(at_rate=use_rate).evaluation.loop.fs_hz
    for k, name in enumerate(names):
        axis = axes[k // cols][k % cols]
        axis.plot(f, 20 * np.log10(np.abs(ol[k])), lw=1.0, label="open loop")
        axis.plot(f, 20 * np.log10(np.abs(cl[k])), lw=1.0, label=f"closed loop ({design.scheme})")
        axis.set_title(f"{name} ({fs / 1e3:.3g} kHz sampled loop)", fontsize=9)
        axis.set_xlabel("frequency [Hz]")
        axis.set_ylabel("|y/d| [dB]")
        axis.legend(fontsize=7)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].set_visible(False)
    return figure


def save_design_plot(
    design: PKMLinkDesign, path: str | os.PathLike[str], *, at_rate: bool | None = None
) -> Path:
    """Write :func:`plot_design` to ``path``."""
    n = len(design.plant_set.labels)
    fig = pyplot().figure(figsize=(10.0, 3.2 * -(-n // 2)), constrained_layout=True)
    plot_design(design, fig, at_rate=at_rate)
    return save_figure(fig, path)


def plot_rt(report: RTReport, fig: Any = None) -> Any:
    """Wake-up latency histogram of the timed run and the output of the run."""
    plt = pyplot()
    figure = fig if fig is not None else plt.figure(figsize=(10, 3.6), constrained_layout=True)
    ax1, ax2 = figure.subplots(1, 2)
    run = report.timed
    if run is not None:
        lat = run.latency_ns / 1e3
        ax1.hist(lat, bins=np.geomspace(max(lat.min(), 0.1), max(lat.max(), 1.0), 60))
        ax1.set_xscale("log")
        ax1.set_yscale("log")
        ax1.axvline(run.period_ns / 1e3, color="tab:red", lw=1, label="period")
        ax1.set_xlabel("wake-up latency [us]")
        ax1.set_ylabel("steps")
        ax1.set_title(f"{run.mode}: {run.deadline_misses} deadline misses", fontsize=9)
        ax1.legend(fontsize=7)
    else:
        ax1.set_visible(False)
    ref = report.timed if report.timed is not None else report.deterministic
    t = np.arange(ref.steps) / report.loop.fs_hz
    ax2.plot(t, report.open_loop.y, lw=0.5, label="open loop")
    ax2.plot(t, ref.y, lw=0.5, label="closed loop")
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("sensor voltage [V]")
    ax2.legend(fontsize=7)
    return figure


def save_rt_plot(report: RTReport, path: str | os.PathLike[str]) -> Path:
    """Write :func:`plot_rt` to ``path``."""
    fig = pyplot().figure(figsize=(10, 3.6), constrained_layout=True)
    plot_rt(report, fig)
    return save_figure(fig, path)
