"""Experimental modal analysis figures: time records, FRFs with coherence, the synthesised
fit, the stabilisation chart, the MAC matrix of a test against a model and the model
update.  matplotlib is imported lazily.

References
----------
Thesis section 3.2.3 (measured FRFs, multimode fit); Peeters et al. 2004 (stabilisation
chart: poles per model order, stable in frequency, damping and vector); Allemang 2003
(MAC matrix); Friswell & Mottershead 1995 (sensitivities of model updating).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexpkm.plotting import new_figure

__all__ = [
    "fit_figure",
    "frf_figure",
    "plot_coherence",
    "plot_frequency_errors",
    "plot_frf",
    "plot_mac",
    "plot_records",
    "plot_stabilisation",
    "update_figure",
]

_UNITS = {"receptance": "m/N", "mobility": "m/(N s)", "accelerance": "m/(N s^2)"}
_MARKERS = {
    0: ("o", "0.7", "new"),
    1: ("x", "tab:orange", "f"),
    2: ("+", "tab:green", "f+d"),
    3: ("^", "tab:purple", "f+v"),
    4: ("s", "tab:blue", "stable"),
}


def plot_frf(frf: Any, ax: Any = None, *, synthesised: Any = None, pairs: Any = None) -> Any:
    """Magnitude of the FRFs [dB re 1 SI unit] against frequency [Hz].

    Parameters
    ----------
    frf : FRFData
        The measured FRFs.
    ax : matplotlib Axes, optional
    synthesised : ndarray, shape (n_out, n_in, n_freq), optional
        A fitted model on the same lines, drawn dashed.
    pairs : sequence of (int, int), optional
        ``(output, input)`` pairs to draw (default all).
    """
    if ax is None:
        _, ax = new_figure()
    f = np.asarray(frf.freq_hz)
    sel = f > 0
    pairs = pairs or [(o, i) for o in range(frf.n_out) for i in range(frf.n_in)]
    for o, i in pairs:
        label = f"{frf.outputs[o].label}/{frf.inputs[i].label}"
        (line,) = ax.plot(
            f[sel], 20 * np.log10(np.abs(frf.H[o, i, sel]) + 1e-300), lw=1, label=label
        )
        if synthesised is not None:
            ax.plot(
                f[sel],
                20 * np.log10(np.abs(synthesised[o, i, sel]) + 1e-300),
                "--",
                color=line.get_color(),
                lw=1,
            )
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"|H| [dB re 1 {_UNITS.get(frf.form, '')}]")
    title = f"{frf.form} FRF" + (f", {frf.n_averages} averages" if frf.n_averages else "")
    if synthesised is not None:
        title += " (dashed: fit)"
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if len(pairs) <= 8:
        ax.legend(fontsize="small")
    return ax


def plot_coherence(frf: Any, ax: Any = None, *, pairs: Any = None) -> Any:
    """Coherence of the output/reference pairs (default all) against frequency [Hz]."""
    if ax is None:
        _, ax = new_figure()
    f = np.asarray(frf.freq_hz)
    pairs = pairs or [(o, i) for o in range(frf.n_out) for i in range(frf.n_in)]
    if frf.coherence is not None:
        for o, i in pairs:
            ax.plot(f, frf.coherence[o, i], lw=0.8)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("coherence [-]")
    ax.grid(True, alpha=0.3)
    return ax


def plot_stabilisation(chart: Any, ax: Any = None, *, modes: Any = None) -> Any:
    """Stabilisation chart: the poles of every model order, marked by their stability.

    Parameters
    ----------
    chart : StabilisationChart
    ax : matplotlib Axes, optional
    modes : ModalTable, optional
        Selected modes, drawn as vertical lines.
    """
    if ax is None:
        _, ax = new_figure()
    f = np.asarray(chart.omega) / (2 * np.pi)
    for code, (marker, color, label) in _MARKERS.items():
        sel = np.asarray(chart.status) == code
        if np.any(sel):
            ax.scatter(
                f[sel], np.asarray(chart.order)[sel], s=12, marker=marker, c=color, label=label
            )
    if modes is not None:
        for fr in np.asarray(modes.freq_hz):
            ax.axvline(fr, color="k", lw=0.6, alpha=0.6)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("model order")
    ax.set_title("stabilisation chart (lines: selected modes)")
    ax.legend(fontsize="small", loc="upper right", ncol=5)
    ax.grid(True, alpha=0.3)
    return ax


def frf_figure(frf: Any) -> Any:
    """FRF magnitude over coherence (one figure)."""
    fig, (a1, a2) = new_figure(2, 1, size=(8.0, 6.0), sharex=True, height_ratios=[3, 1])
    plot_frf(frf, a1)
    plot_coherence(frf, a2)
    return fig


def _visible_pairs(frf: Any, level: float = 1e-2) -> list[tuple[int, int]]:
    """The ``(output, input)`` pairs whose RMS is at least ``level`` of the largest (a hit
    direction that a channel does not see leaves only its noise floor there)."""
    rms = np.sqrt(np.mean(np.abs(np.asarray(frf.H)) ** 2, axis=2))
    keep = np.argwhere(rms >= level * rms.max())
    return [(int(o), int(i)) for o, i in keep]


def fit_figure(result: Any, *, pairs: Any = None) -> Any:
    """FRF with the synthesised fit, coherence, and the stabilisation chart (one figure).

    Parameters
    ----------
    result : ModalIdentification
    pairs : sequence of (int, int), optional
        ``(output, input)`` pairs to draw; default those above 1 % of the largest RMS.
    """
    fig, axes = new_figure(3, 1, size=(8.0, 9.0), sharex=True, height_ratios=[3, 1, 3])
    pairs = pairs or _visible_pairs(result.frf)
    plot_frf(result.frf, axes[0], synthesised=result.synthesised(), pairs=pairs)
    plot_coherence(result.frf, axes[1], pairs=pairs)
    plot_stabilisation(result.chart, axes[2], modes=result.modes)
    lo, hi = (b / (2 * np.pi) for b in result.band)
    axes[2].set_xlim(lo, hi)
    return fig


def plot_records(records: Any, ax: Any = None) -> Any:
    """One measurement: the excitation (top) and the responses against time [s].

    Parameters
    ----------
    records : TimeRecords
    ax : matplotlib Axes, optional
        Axes of the responses; the excitation gets a twin axis.
    """
    if ax is None:
        _, ax = new_figure()
    t = np.asarray(records.time)
    for i in records.response_index:
        c = records.channels[i]
        ax.plot(t, records.data[i], lw=0.7, label=f"{c.name or c.label} [{c.unit}]")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("response")
    ax.grid(True, alpha=0.3)
    twin = ax.twinx()
    for i in records.force_index:
        c = records.channels[i]
        twin.plot(t, records.data[i], "k", lw=0.8, label=f"{c.name or c.label} [{c.unit}]")
    twin.set_ylabel("excitation")
    resp = np.abs(records.data[list(records.response_index)]) if records.response_index else None
    if resp is not None and resp.size and np.max(resp) > 0:
        # a decaying (hammer) record: show it until it has fallen below 1 % of its peak
        last = int(np.flatnonzero(np.max(resp, axis=0) > 1e-2 * np.max(resp))[-1])
        ax.set_xlim(t[0], t[0] + max(1.2 * (t[last] - t[0]), 0.1 * (t[-1] - t[0])))
    lines = ax.get_legend_handles_labels()
    extra = twin.get_legend_handles_labels()
    ax.legend(lines[0] + extra[0], lines[1] + extra[1], fontsize="small", loc="upper right")
    ax.set_title(records.source or "time records")
    return ax


def plot_mac(comparison: Any, ax: Any = None) -> Any:
    """MAC matrix of the test modes (rows) against the model modes (columns), pairs boxed.

    Parameters
    ----------
    comparison : ModeComparison
    ax : matplotlib Axes, optional
    """
    if ax is None:
        _, ax = new_figure(size=(7.0, 4.0))
    m = np.asarray(comparison.mac_matrix)
    hi = int(comparison.model_index.max()) + 2 if comparison.n_pairs else m.shape[1]
    hi = min(max(hi, 1), m.shape[1])
    im = ax.imshow(m[:, :hi], vmin=0.0, vmax=1.0, cmap="viridis", aspect="auto", origin="lower")
    ax.figure.colorbar(im, ax=ax, label="MAC")
    for t, j in zip(comparison.test_index, comparison.model_index, strict=True):
        ax.add_patch(
            _rectangle((j - 0.5, t - 0.5), 1.0, 1.0, fill=False, edgecolor="r", linewidth=1.5)
        )
    tf = np.asarray(comparison.test.freq_hz)
    mf = np.asarray(comparison.model.freq_hz)[:hi]
    ax.set_yticks(range(tf.size), [f"{f:.1f}" for f in tf], fontsize="small")
    ax.set_xticks(range(mf.size), [f"{f:.0f}" for f in mf], fontsize="small", rotation=90)
    ax.set_ylabel("test mode [Hz]")
    ax.set_xlabel("model mode [Hz]")
    ax.set_title(f"MAC, test against model (boxes: pairs, MAC >= {comparison.mac_min:g})")
    return ax


def _rectangle(*args: Any, **kwargs: Any) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle(*args, **kwargs)


def plot_frequency_errors(comparisons: Any, labels: Any, ax: Any = None) -> Any:
    """Frequency error of each pair [%] against the test frequency [Hz], one series per
    comparison (e.g. before and after an update)."""
    if ax is None:
        _, ax = new_figure()
    for cmp, label in zip(comparisons, labels, strict=True):
        f = np.asarray(cmp.test.freq_hz)[cmp.test_index]
        ax.plot(f, 100 * np.asarray(cmp.freq_error), "o-", label=label)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("test frequency [Hz]")
    ax.set_ylabel("model / test - 1 [%]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def update_figure(update: Any) -> Any:
    """Frequency errors before/after a parameter update and the singular values of the
    weighted sensitivity matrix (with the identifiability limit).

    Parameters
    ----------
    update : ParameterUpdate
    """
    fig, (a1, a2) = new_figure(1, 2, size=(10.0, 4.0))
    plot_frequency_errors([update.before, update.after], ["start model", "updated"], a1)
    sv = np.asarray(update.singular_values)
    k = np.arange(1, sv.size + 1)
    a2.semilogy(k, np.maximum(sv, 1e-12), "s-", label="singular values")
    a2.axhline(1.0 / update.identifiable_std, color="r", lw=0.8, ls="--", label="determined above")
    a2.set_xticks(k)
    a2.set_xlabel("direction (singular vector) of the parameters")
    a2.set_ylabel("weighted sensitivity [-]")
    a2.set_title(f"{update.rank} of {sv.size} directions determined")
    a2.grid(True, alpha=0.3)
    a2.legend(fontsize="small")
    return fig
