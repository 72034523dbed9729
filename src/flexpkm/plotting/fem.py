"""Figures of FE results: mode shapes of a frame (3D lines) and receptances (Figs. 3.8-3.16).

matplotlib is imported lazily (through :func:`flexpkm.plotting.new_figure`).

References
----------
Thesis ch. 3.2 (mode shapes of the prototypes), Figs. 3.8-3.16 (TCP receptances).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from flexpkm.errors import InputError
from flexpkm.plotting import new_figure

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.dynamic_stiffness import FRFResult
    from flexpkm.analysis.modal import ModalResult

__all__ = ["format_phase_axes", "phase_deg", "plot_frf", "plot_mode"]


def plot_mode(
    result: ModalResult, mode: int = 0, ax: Any = None, *, scale: float | None = None
) -> Any:
    """3D line plot of the undeformed frame (grey) and flexible mode ``mode`` (0-based).

    Parameters
    ----------
    result : ModalResult
        Modes of an FE model.
    mode : int
        Flexible mode index, ``0 <= mode < result.n_modes``.
    ax : matplotlib 3D axes, optional
        Where to draw; default a new figure with 3D axes.
    scale : float, optional
        Factor on the mass-normalised shape; by default the largest nodal translation is
        drawn as 10 % of the frame's size.

    Returns
    -------
    matplotlib axes

    References
    ----------
    Thesis ch. 3.2.3 (mode shapes of the whole-machine models).
    """
    if ax is None:
        _, ax = new_figure(subplot_kw={"projection": "3d"})
    fe = result.fe
    X = fe.coordinates
    U = result.nodal_displacements(mode)
    size = float(np.ptp(X, axis=1).max()) or 1.0
    umax = float(np.abs(U).max())
    k = scale if scale is not None else (0.1 * size / umax if umax > 0 else 0.0)
    Y = X + k * U
    for a, b in fe.element_nodes:
        ax.plot(*X[:, [a, b]], color="0.75", lw=1.0)
        ax.plot(*Y[:, [a, b]], color="C0", lw=1.5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(
        f"mode {mode + 1}: {result.freq_hz[mode]:.1f} Hz "
        f"({result.dominant_group[mode]}, {result.dominant_direction[mode]})"
    )
    return ax


def phase_deg(h: Any, *, floor: float = 1e-5, reference: float | None = None) -> Any:
    """Phase [deg] in (-180, 180] of a complex FRF, NaN where ``|h| < floor * reference``.

    The phase of a term that vanishes (a cross receptance of a symmetric configuration) is
    rounding noise; masking it keeps the phase panel readable.

    Parameters
    ----------
    h : (n_freq,) complex array_like
        One FRF.
    floor : float
        Magnitude below which the phase is not drawn, relative to ``reference`` [-].
    reference : float, optional
        Magnitude the floor refers to (default the largest ``|h|``; pass the largest over
        the curves of one panel to hide the phase where the magnitude is off the scale).

    Returns
    -------
    (n_freq,) ndarray
    """
    h = np.asarray(h)
    mag = np.abs(h)
    top = reference if reference is not None else (float(mag.max()) if mag.size else 0.0)
    if not top > 0:
        return np.full(h.shape, np.nan)
    return np.where(mag >= floor * top, np.degrees(np.angle(h)), np.nan)


def plot_frf(
    result: FRFResult,
    ax: Any = None,
    *,
    directions: Sequence[str] | None = None,
    phase_ax: Any = None,
) -> Any:
    """Direct receptances ``|H_dd|`` [m/N] against frequency [Hz] on a log axis.

    Parameters
    ----------
    result : FRFResult
        Receptance at an output point.
    ax : matplotlib axes, optional
        Where to draw; default a new figure.
    directions : sequence of str, optional
        Which of ``result.labels`` to draw; default the translations ``x, y, z``.
    phase_ax : matplotlib axes, optional
        If given, the phase [deg] of the same receptances is drawn there (a direct
        receptance falls from 0° to −180° through each resonance).

    Returns
    -------
    matplotlib axes
        The magnitude axes.

    References
    ----------
    Thesis Figs. 3.8-3.14 (prototype TCP receptances); Ewins, *Modal Testing* (2000)
    section 2.7 (magnitude and phase of a receptance).
    """
    if ax is None:
        _, ax = new_figure()
    dirs = list(directions) if directions is not None else [d for d in result.labels if len(d) == 1]
    f = result.freq_hz
    for d in dirs:
        if d not in result.labels:
            raise InputError(f"direction must be one of {', '.join(result.labels)}, got {d!r}")
        i = result.labels.index(d)
        (line,) = ax.semilogy(f, np.abs(result.H[i, i]), label=f"H_{d}{d}")
        if phase_ax is not None:
            phase_ax.plot(f, phase_deg(result.H[i, i]), color=line.get_color(), label=f"H_{d}{d}")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("receptance |H| [m/N]")
    ax.set_title(f"{result.point}: direct receptance ({result.method})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    if phase_ax is not None:
        format_phase_axes(phase_ax)
    return ax


def format_phase_axes(ax: Any) -> None:
    """Labels, ticks every 90° and the grid of a phase panel."""
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("phase [deg]")
    ax.set_ylim(-190.0, 190.0)
    ax.set_yticks([-180, -90, 0, 90, 180])
    ax.grid(True, alpha=0.3)
