"""Figures of the control results (thesis Figs 5.7-5.10, 5.15); the ``plot`` methods of
:mod:`flexpkm.control` delegate here.

References
----------
Thesis Figs 5.7-5.10, 5.15.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from flexpkm.plotting import new_figure, pyplot, save_figure

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.control.closed_loop import ClosedLoopFRF
    from flexpkm.control.qft.bounds import QFTBounds, Template
    from flexpkm.control.study import ControlComparison

_COLORS = {
    "standard-irc": "tab:blue",
    "resonance-shifted-irc": "tab:orange",
    "modified-irc": "tab:green",
}


def _axes(ax: Any) -> Any:
    if ax is not None:
        return ax
    _, axis = new_figure()
    return axis


def _pick(n: int, index: ArrayLike | None, default: int = 6) -> Any:
    if index is not None:
        return np.asarray(index, dtype=int)
    return np.unique(np.linspace(0, n - 1, min(n, default)).round().astype(int))


def plot_template(tpl: Template, ax: Any = None, *, freq_index: ArrayLike | None = None) -> Any:
    """Plant templates on the Nichols chart; nominal plant marked (thesis Fig. 5.8)."""
    axis = _axes(ax)
    ph, mag = tpl.nichols()
    for j in _pick(tpl.omega.shape[0], freq_index):
        line = axis.plot(ph[:, j], mag[:, j], ".", ms=3, label=f"{tpl.omega[j] / 2 / np.pi:.0f} Hz")
        axis.plot(ph[tpl.nominal, j], mag[tpl.nominal, j], "*", color=line[0].get_color(), ms=8)
    axis.set_xlabel("phase [deg]")
    axis.set_ylabel("magnitude [dB]")
    axis.set_title("QFT plant templates (* nominal)")
    axis.legend(fontsize=7, ncol=2)
    return axis


def plot_bounds(bounds: QFTBounds, ax: Any = None, *, freq_index: ArrayLike | None = None) -> Any:
    """Upper and lower edges of the bounds on the Nichols chart."""
    axis = _axes(ax)
    for j in _pick(bounds.omega.shape[0], freq_index):
        line = axis.plot(
            bounds.phase_deg,
            bounds.hi_db[j],
            "-",
            lw=1,
            label=f"{bounds.omega[j] / 2 / np.pi:.0f} Hz",
        )
        lo = np.where(np.isfinite(bounds.lo_db[j]), bounds.lo_db[j], np.nan)
        axis.plot(bounds.phase_deg, lo, "--", lw=1, color=line[0].get_color())
    axis.set_xlabel("phase [deg]")
    axis.set_ylabel("nominal loop magnitude [dB]")
    axis.set_title(f"QFT {bounds.kind.replace('_', ' ')} bounds")
    axis.legend(fontsize=7, ncol=2)
    return axis


def plot_closed_loop(frf: ClosedLoopFRF, ax: Any = None, *, plants: ArrayLike | None = None) -> Any:
    """Open- and closed-loop |y/d| [dB] of selected plants (thesis Fig. 5.7)."""
    axis = _axes(ax)
    idx = _pick(frf.open_loop.shape[0], plants, default=2)
    for i in idx:
        axis.semilogx(frf.freq_hz, 20 * np.log10(np.abs(frf.open_loop[i])), "k-", lw=0.8, alpha=0.6)
        axis.semilogx(
            frf.freq_hz,
            20 * np.log10(np.abs(frf.closed_loop[i])),
            lw=1.2,
            color=_COLORS.get(frf.scheme),
            label=f"{frf.scheme} plant {i}",
        )
    axis.set_xlabel("frequency [Hz]")
    axis.set_ylabel("|y/d| [dB]")
    axis.legend(fontsize=7)
    return axis


def plot_comparison(cmp: ControlComparison, fig: Any = None) -> Any:
    """Four panels: QFT templates + robust-stability bounds + nominal QFT loop of the last
    scheme (Fig. 5.8), nominal sampled |y/d| (Fig. 5.7), worst-case physical |S| over the
    set (sampled), worst-case sampled |y/d| (Fig. 5.10)."""
    if fig is None:
        fig, axes = new_figure(2, 2, size=(12, 8))
    else:
        axes = np.array(fig.subplots(2, 2))
    ax_n, ax_f, ax_s, ax_d = axes.ravel()
    last = cmp.designs[-1].controller.scheme
    q = cmp.qft[last]
    plot_template(q.template, ax_n)
    for j in _pick(q.rs_bounds.omega.shape[0], None):
        ax_n.plot(q.rs_bounds.phase_deg, q.rs_bounds.hi_db[j], "-", lw=0.6, color="grey")
        ax_n.plot(q.rs_bounds.phase_deg, q.rs_bounds.lo_db[j], "-", lw=0.6, color="grey")
    ph = np.degrees(np.unwrap(np.angle(q.nominal_loop)))
    ph = ph - 360.0 * np.ceil(ph[0] / 360.0)
    ax_n.plot(ph, 20 * np.log10(np.abs(q.nominal_loop)), "k-", lw=1.2, label="nominal QFT loop")
    ax_n.set_title(f"{last}: QFT templates, RS bounds (grey), QFT loop")
    for d in cmp.designs:
        cv = d.evaluation.curves
        col = _COLORS.get(d.controller.scheme)
        lab = d.controller.scheme
        ax_f.semilogx(cv["freq_hz"], cv["nominal_sampled_closed_loop_db"], color=col, label=lab)
        ax_s.semilogx(cv["freq_hz"], cv["worst_sampled_S_db"], color=col, label=lab)
        ax_d.semilogx(cv["freq_hz"], cv["worst_sampled_closed_loop_db"], color=col, label=lab)
    cv0 = cmp.designs[0].evaluation.curves
    ax_f.semilogx(
        cv0["freq_hz"], cv0["nominal_sampled_open_loop_db"], "k-", lw=0.8, label="open loop"
    )
    ax_d.semilogx(cv0["freq_hz"], cv0["worst_open_loop_db"], "k-", lw=0.8, label="open loop")
    fs = cmp.loop.fs_hz
    ax_f.set(xlabel="frequency [Hz]", ylabel="|y/d| [dB]", title=f"nominal plant, {fs:g} Hz loop")
    ax_s.set(
        xlabel="frequency [Hz]", ylabel="max |S| [dB]", title="worst-case physical |S| (sampled)"
    )
    ax_d.set(xlabel="frequency [Hz]", ylabel="max |y/d| [dB]", title="worst-case |y/d| (sampled)")
    for a in (ax_f, ax_s, ax_d):
        a.legend(fontsize=7)
        a.grid(True, alpha=0.3)
    return fig


def save_study_plot(study: Any, path: str | os.PathLike[str]) -> Path:
    """Write the four-panel comparison figure (:func:`plot_comparison`) to ``path``.

    Parameters
    ----------
    study : flexpkm.control.ControlComparison
    path : str or Path
        ``.png``, ``.pdf``, ``.svg`` or ``.jpg``.

    References
    ----------
    Thesis Figs 5.7-5.10.
    """
    plt = pyplot()
    fig = plt.figure(figsize=(12, 8), constrained_layout=True)
    study.plot(fig)
    return save_figure(fig, path)


def save_time_response_plot(response: Any, path: str | os.PathLike[str]) -> Path:
    """Open- and closed-loop sensor voltage and control voltage vs time (thesis Fig. 5.15)."""
    fig, axes = new_figure(2, 1, size=(8, 5.5), sharex=True)
    t = response.t
    axes[0].plot(t, response.signals[1], lw=0.6, color="0.5", label="open loop")
    axes[0].plot(t, response.signals[2], lw=0.6, label="closed loop")
    axes[0].set_ylabel("sensor voltage [V]")
    axes[0].legend(fontsize=8)
    axes[1].plot(t, response.signals[3], lw=0.6, color="tab:red", label="control voltage")
    if response.voltage_limit != float("inf"):
        for sgn in (1, -1):
            axes[1].axhline(sgn * response.voltage_limit, color="k", ls="--", lw=0.8)
    axes[1].set_xlabel("time [s]")
    axes[1].set_ylabel("u [V]")
    return save_figure(fig, path)
