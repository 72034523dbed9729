"""Figures of the control study (thesis Figs 5.7-5.10, 5.15), saved atomically."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from flexpkm.plotting import new_figure, pyplot, save_figure


def save_study_plot(study: Any, path: str | os.PathLike[str]) -> Path:
    """Write the four-panel study figure (Nichols templates + bounds + nominal loop,
    nominal closed-loop FRFs, worst-case |T| and worst-case |y/d|) to ``path``.

    Parameters
    ----------
    study : flexpkm.control.ControlStudy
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
