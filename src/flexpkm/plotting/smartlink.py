"""Smart-link figures: FRFs (Fig. 4.4), mode shapes and strains (Figs. 4.5–4.6),
controllability versus tip mass (Fig. 4.8).  matplotlib is imported lazily.

References
----------
Thesis section 4.3, Figs. 4.4–4.8.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from flexpkm.plotting import new_figure, pyplot

__all__ = [
    "plot_controllability",
    "plot_frf",
    "plot_shapes",
    "shapes_vs_tip_mass_figure",
    "smartlink_figure",
]


def plot_frf(
    links: Sequence[Any],
    pair: int,
    ax: Any = None,
    *,
    omega: Any = None,
    labels: Any = None,
    phase_ax: Any = None,
) -> Any:
    """Magnitude of the collocated FRF of ``pair`` (1-based) of each SmartLink [dB, Hz].

    ``phase_ax``: axes for the phase [deg] (a collocated pair's lies in [-180, 0]: the
    poles and zeros alternate).
    """
    if ax is None:
        _, ax = new_figure()
    if omega is None:
        top = max(float(lk.omega[-1]) for lk in links) * 1.3
        omega = np.linspace(top / 4000, top, 4000)
    w = np.asarray(omega)
    for k, lk in enumerate(links):
        h = lk.system.frf(w)[pair - 1, pair - 1]
        label = labels[k] if labels is not None else f"x{lk.tip_mass_scale:g}"
        line = ax.plot(w / (2 * np.pi), 20 * np.log10(np.abs(h)), label=label)
        if phase_ax is not None:
            phase_ax.plot(w / (2 * np.pi), np.degrees(np.angle(h)), color=line[0].get_color())
    ax.set_ylabel(f"|G{pair}{pair}| [dB V/V]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    if phase_ax is not None:
        phase_ax.set_ylabel("phase [deg]")
        phase_ax.set_yticks([-180, -90, 0, 90, 180])
        phase_ax.set_xlabel("frequency [Hz]")
        phase_ax.grid(True, alpha=0.3)
    else:
        ax.set_xlabel("frequency [Hz]")
    return ax


def plot_shapes(link: Any, ax: Any = None, *, derivative: int = 0, label: str = "") -> Any:
    """Mode shapes (``derivative=0``) or modal strains phi'' (``2``) versus x/L."""
    if ax is None:
        _, ax = new_figure()
    x = np.linspace(0.0, link.beam_length, 400)
    y = link.mode_shapes(x) if derivative == 0 else link.modal_strains(x)
    style = "--" if link.uniform else "-"
    for r in range(y.shape[1]):
        # one colour per mode number: stepped (solid) and uniform (dashed) mode r match
        ax.plot(
            x / link.beam_length, y[:, r], style, color=f"C{r % 10}", label=f"{label}mode {r + 1}"
        )
    for lo, hi in link.actuator_spans:
        ax.axvspan(lo / link.beam_length, hi / link.beam_length, color="0.9", zorder=0)
    ax.set_xlabel("x / L [-]")
    ax.set_ylabel("phi [1/sqrt(kg)]" if derivative == 0 else "phi'' [1/(m^2 sqrt(kg))]")
    ax.grid(True, alpha=0.3)
    # beside the panel: inside, it covered the uniform model's curves
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return ax


def shapes_vs_tip_mass_figure(links: Mapping[float, Any], n_modes: int = 3) -> Any:
    """Mode shapes versus x/L, one panel per mode, one curve per tip mass (Fig. 4.7).

    Parameters
    ----------
    links : mapping of float to SmartLink
        Tip-mass scale (1 = nominal) to the link solved with it.
    n_modes : int
        Panels (modes 1 ... ``n_modes``).

    Returns
    -------
    matplotlib Figure
        Each shape's sign chosen so that its largest excursion is positive (a mode shape's
        sign is arbitrary); y axis the mass-normalised shape phi [1/sqrt(kg)].

    References
    ----------
    Thesis Fig. 4.7 (variation of the mode shapes with the tip mass).
    """
    fig, axes = new_figure(1, n_modes, size=(4.4 * n_modes, 3.9), squeeze=False)
    scales = sorted(links)
    for k, scale in enumerate(scales):
        lk = links[scale]
        x = np.linspace(0.0, lk.beam_length, 300)
        phi = lk.mode_shapes(x)
        # one colour per tip mass, light to dark as the mass grows
        color = pyplot().get_cmap("viridis")(0.85 * k / max(1, len(scales) - 1))
        for r, ax in enumerate(axes[0]):
            sgn = np.sign(phi[np.argmax(np.abs(phi[:, r])), r])
            ax.plot(x / lk.beam_length, sgn * phi[:, r], color=color, label=f"tip x{scale:g}")
    for r, ax in enumerate(axes[0]):
        ax.set_title(f"mode {r + 1}")
        ax.set_xlabel("x / L [-]")
        ax.set_ylabel(f"phi_{r + 1} [1/sqrt(kg)]")
        ax.grid(True, alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(scales), fontsize="small")
    return fig


def plot_controllability(sweep: Any, ax: Any = None, *, kind: str = "state") -> Any:
    """Controllability index of each pair versus tip mass (Fig. 4.8); returns the axes.

    For a parameter map (``sweep.parameter`` swept over several ``values``) the indices are
    drawn versus the parameter instead, one curve per pair and tip mass; a value the model
    rejected (``sweep.feasible`` False) is a dotted vertical line.
    """
    if ax is None:
        _, ax = new_figure()
    idx = sweep.state_index if kind == "state" else sweep.output_index
    if sweep.parameter is not None and sweep.values.size > 1:
        for k, scale in enumerate(sweep.tip_mass_scale):
            for j in range(idx.shape[-1]):
                ax.semilogy(
                    sweep.values,
                    idx[:, k, j],
                    marker="o",
                    ms=3,
                    label=f"pair {j + 1}, tip x{scale:g}",
                )
        for k, v in enumerate(sweep.values[~sweep.feasible]):  # recorded, not computed
            ax.axvline(v, color="0.5", ls=":", lw=1.0, label="infeasible" if k == 0 else None)
        ax.set_xlabel(f"{sweep.parameter} [SI]")
    else:
        for j in range(idx.shape[-1]):
            ax.semilogy(sweep.tip_mass_scale, idx[0, :, j], marker="o", ms=3, label=f"pair {j + 1}")
        ax.set_xlabel("tip mass / nominal [-]")
    ax.set_ylabel(f"{kind} controllability index")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    return ax


def smartlink_figure(
    links: Sequence[Any], uniform_links: Sequence[Any], sweep: Any, pair: int
) -> Any:
    """2 x 2 overview: FRF stepped vs uniform, shapes, strains, controllability."""
    fig, axes = new_figure(2, 2, size=(11.0, 8.0))
    pairs = [*links, *uniform_links]
    labels = [f"stepped x{lk.tip_mass_scale:g}" for lk in links] + [
        f"uniform x{lk.tip_mass_scale:g}" for lk in uniform_links
    ]
    plot_frf(pairs, pair, axes[0, 0], labels=labels)
    plot_shapes(links[0], axes[0, 1], label="")
    if uniform_links:
        plot_shapes(uniform_links[0], axes[0, 1], label="uniform ")
    plot_shapes(links[0], axes[1, 0], derivative=2)
    if uniform_links:
        plot_shapes(uniform_links[0], axes[1, 0], derivative=2, label="uniform ")
    if sweep is not None:
        plot_controllability(sweep, axes[1, 1])
    return fig
