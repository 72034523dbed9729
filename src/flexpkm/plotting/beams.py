"""Figures of the beam solver: mode shapes along a multi-segment beam.

References
----------
Thesis ch. 2.1.4 (link mode shapes, eq. 2.37–2.42) and ch. 4.1 (stepped smart link).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from flexpkm.plotting import new_figure

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.beams.modes import BeamModes

__all__ = ["plot_beam_modes"]


def plot_beam_modes(modes: BeamModes, ax: Any = None, *, n_points: int = 201) -> Any:
    """Mass-normalised flexible mode shapes ``phi(x)`` [kg^-1/2] along the beam.

    Parameters
    ----------
    modes : BeamModes
        From :func:`flexpkm.beams.solve_modes`.
    ax : matplotlib Axes, optional
        Drawn into (a new figure if omitted).
    n_points : int
        Evaluation points along the beam.

    Returns
    -------
    matplotlib Axes

    References
    ----------
    Thesis eq. (2.37)–(2.42).
    """
    if ax is None:
        _, ax = new_figure()
    x = np.linspace(0.0, modes.beam.length, n_points)
    phi = modes.evaluate(x)
    for k in range(modes.n_modes):
        ax.plot(x, phi[:, k], label=f"mode {k + 1}: {modes.freq_hz[k]:.4g} Hz")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("phi [kg^-1/2]")
    ax.legend()
    return ax
