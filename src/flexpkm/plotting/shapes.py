"""Figures of the shape-function study: link frequency versus mass ratio (thesis Figs 2.7–2.10).

References
----------
Thesis ch. 2.1.4 and section 2.2.2, Figs 2.7–2.10.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from flexpkm._validation import check_int
from flexpkm.plotting import new_figure

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.shape_accuracy import ShapeAccuracyResult
    from flexpkm.beams.shapes import LinkProperties, ShapeSweep

_STYLE = {
    "pinned-free": ("tab:blue", "--"),
    "pinned-pinned": ("tab:orange", "--"),
    "pinned-fixed": ("tab:green", "--"),
    "pinned-mass": ("tab:red", "-"),
    "fixed-free": ("tab:blue", ":"),
    "fixed-pinned": ("tab:orange", ":"),
    "fixed-fixed": ("tab:green", ":"),
    "fixed-mass": ("tab:red", "-."),
}


def shape_frequency_figure(
    sweeps: Sequence[ShapeSweep],
    link: LinkProperties,
    *,
    modes: Sequence[int] | None = None,
    marks: Sequence[float] = (),
    title: str | None = None,
) -> Any:
    """Frequency [Hz] of flexible modes versus mass ratio, one panel per mode.

    Parameters
    ----------
    sweeps : sequence of ShapeSweep
        One per family (same mass ratios not required).
    link : LinkProperties
        Converts ``beta L`` to Hz.
    modes : sequence of int, optional
        0-based flexible-mode indices to draw (default: first and second, as in the thesis).
    marks : sequence of float
        Mass ratios to mark with vertical lines (e.g. the thesis's 1/300, 2/3, 150/3).

    Returns
    -------
    matplotlib Figure

    References
    ----------
    Thesis Figs 2.7–2.10 (without the FE curve).
    """
    n_avail = min(s.beta_l.shape[1] for s in sweeps)
    idx = list(modes) if modes is not None else list(range(min(2, n_avail)))
    # the legend goes below the panels: inside, it covered the fixed-free/-mass curves
    fig, axes = new_figure(1, len(idx), size=(5.0 * len(idx), 4.9), squeeze=False)
    for ax, k in zip(axes[0], idx, strict=True):
        for sw in sweeps:
            color, ls = _STYLE.get(sw.name, (None, "-"))
            f = sw.freq_hz(link)[:, k]
            r = np.asarray(sw.mass_ratios)
            if r.size == 1:
                ax.plot(r, f, "o", color=color, label=sw.name)
            else:
                ax.plot(r, f, ls, color=color, label=sw.name)
        rs = [np.asarray(s.mass_ratios) for s in sweeps]
        if all(np.all(x > 0) for x in rs):
            ax.set_xscale("log")
        for r0 in marks:
            ax.axvline(r0, color="0.6", lw=0.8)
        ax.set_xlabel("mass ratio r = m_platform+spindle / (n m_link)")
        ax.set_ylabel("frequency [Hz]")
        ax.set_title(f"flexible mode {k + 1}")
        ax.grid(True, which="both", alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=8)
    if title:
        fig.suptitle(title)
    return fig


def plot_shape_sweep(
    sweep: ShapeSweep, link: LinkProperties, ax: Any = None, *, mode: int = 0, **kw: Any
) -> Any:
    """The ``mode``-th flexible frequency [Hz] of one family versus mass ratio (log axis).

    Parameters
    ----------
    sweep : ShapeSweep
        From :func:`flexpkm.beams.shape_sweep`.
    link : LinkProperties
        Converts ``beta L`` to Hz.
    ax : matplotlib Axes, optional
        Drawn into (a new figure if omitted).
    mode : int
        0-based flexible-mode index.
    **kw
        Line style passed to ``ax.semilogx``.

    Returns
    -------
    matplotlib Axes

    References
    ----------
    Thesis Figs 2.7–2.10.
    """
    mode = check_int("mode", mode, lo=0, hi=sweep.beta_l.shape[1] - 1)
    f = sweep.freq_hz(link)
    if ax is None:
        _, ax = new_figure()
    ax.semilogx(sweep.mass_ratios, f[:, mode], label=sweep.name, **kw)
    ax.set_xlabel("mass ratio r")
    ax.set_ylabel("frequency [Hz]")
    return ax


def plot_shape_accuracy(result: ShapeAccuracyResult, target: int = 0, ax: Any = None) -> Any:
    """FE and shape-function frequencies [Hz] of ``result.targets[target]`` versus r.

    Parameters
    ----------
    result : ShapeAccuracyResult
        From :func:`flexpkm.analysis.shape_accuracy.shape_function_accuracy`.
    target : int
        Index into ``result.targets``.
    ax : matplotlib Axes, optional
        Drawn into (a new figure if omitted).

    Returns
    -------
    matplotlib Axes

    References
    ----------
    Thesis section 2.2.2, Figs 2.7–2.10.
    """
    if ax is None:
        _, ax = new_figure()
    r = result.mass_ratios
    for c, label in enumerate(result.candidates[target]):
        ax.semilogx(r, result.shape_freq_hz[target][c], "--", label=label)
    ax.semilogx(r, result.fe_freq_hz[target], "ko-", label="FE (whole machine)")
    top = (
        float(np.nanmax(result.fe_freq_hz[target]))
        if np.any(np.isfinite(result.fe_freq_hz[target]))
        else float(np.nanmax(result.shape_freq_hz[target]))
    )
    ax.set_ylim(0.0, 2.0 * top)  # far-off candidates leave the frame (as in Fig. 2.7)
    ax.set_xlabel("mass ratio r")
    ax.set_ylabel(f"{result.targets[target]} mode [Hz]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    return ax


__all__ = ["plot_shape_accuracy", "plot_shape_sweep", "shape_frequency_figure"]
