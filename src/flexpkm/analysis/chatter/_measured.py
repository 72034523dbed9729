"""The tool-tip dynamics from a measurement: a 2 x 2 FRF and a modal model fitted to it.

A tool-tip hammer test gives the receptances between the forces and the displacements at
the tool tip in x and y (a UFF 58 file read by :func:`flexpkm.ema.read_frf`).  The channels
are named by node and UFF direction code (+-1 = +-X, +-2 = +-Y); :func:`tool_tip_frf`
picks the four x-y pairs of the tool-tip node and applies the signs, for the zero-order
method, which works on the sampled FRF directly.  The semi-discretisation needs a modal
model: :func:`tool_tip_system_from_modal_constants` turns the modal constants of an
identification (:func:`flexpkm.ema.identify_modes`) into a real-mode
:class:`~flexpkm.systems.ModalSystem`, and :func:`receptance_fit_error` says how well that
model reproduces the measurement.

This module takes plain arrays and ``(node, direction)`` pairs, so that the analysis layer
does not depend on the experiments layer; the CLI passes the channels of the file.

References
----------
Ewins, *Modal Testing*, 2nd ed., 2000, sections 2.7 and 4.3 (modal constants, residues of
real modes); Altintas (2012) section 3.3 (the measured tool-tip FRF matrix in x-y).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_nonnegative, describe
from flexpkm.analysis.chatter._dynamics import ToolTipFRF, check_tool_tip_system
from flexpkm.errors import InputError
from flexpkm.systems import ModalSystem

#: UFF direction codes of the two directions of the cut.
_X, _Y = 1, 2


def _channels(name: str, channels: Sequence[tuple[int, int]]) -> list[tuple[int, int]]:
    try:
        out = [(int(n), int(d)) for n, d in channels]
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of (node, direction) pairs") from None
    return out


def tool_tip_node(
    outputs: Sequence[tuple[int, int]],
    inputs: Sequence[tuple[int, int]],
    *,
    node: int | None = None,
) -> int:
    """The node whose x and y responses and x and y references are all among the channels.

    Parameters
    ----------
    outputs, inputs : sequence of (int, int)
        ``(node, UFF direction)`` of each response and each reference channel.
    node : int, optional
        The tool-tip node; default the only node that has all four.

    Returns
    -------
    int

    Raises
    ------
    InputError
        No such node, several (and ``node`` not given), or ``node`` lacks a channel.
    """
    outs, ins = _channels("outputs", outputs), _channels("inputs", inputs)

    def complete(n: int) -> bool:
        return all(
            any(c == (n, s * d) for c in chans for s in (1, -1))
            for chans in (outs, ins)
            for d in (_X, _Y)
        )

    candidates = sorted({n for n, _ in outs} & {n for n, _ in ins})
    full = [n for n in candidates if complete(n)]
    if node is not None:
        if node not in full:
            raise InputError(
                f"node {node} does not have x and y responses and x and y references "
                f"(UFF directions +-1 and +-2); nodes that do: {full or 'none'}"
            )
        return int(node)
    if len(full) == 1:
        return full[0]
    if not full:
        have = ", ".join(f"{n}:{d:+d}" for n, d in outs) or "none"
        refs = ", ".join(f"{n}:{d:+d}" for n, d in ins) or "none"
        raise InputError(
            "the FRFs hold no node with x and y responses and x and y references "
            f"(UFF directions +-1 and +-2) for the 2 x 2 tool-tip matrix; responses "
            f"{have}, references {refs}"
        )
    raise InputError(f"several nodes have the 2 x 2 x-y FRFs ({full}); give the tool-tip node")


def _selection(
    outputs: Sequence[tuple[int, int]],
    inputs: Sequence[tuple[int, int]],
    node: int | None,
) -> tuple[list[int], list[int], NDArray[np.float64]]:
    """Indices of the x, y responses and references of the tool-tip node and their signs."""
    n = tool_tip_node(outputs, inputs, node=node)
    outs, ins = _channels("outputs", outputs), _channels("inputs", inputs)

    def find(chans: list[tuple[int, int]], d: int) -> tuple[int, float]:
        for i, (nn, dd) in enumerate(chans):
            if nn == n and abs(dd) == d:
                return i, float(np.sign(dd))
        raise InputError(f"node {n} has no channel along direction {d}")  # pragma: no cover

    o = [find(outs, d) for d in (_X, _Y)]
    i = [find(ins, d) for d in (_X, _Y)]
    sign = np.outer([s for _, s in o], [s for _, s in i])
    return [k for k, _ in o], [k for k, _ in i], sign


def tool_tip_frf(
    omega: ArrayLike,
    H: ArrayLike,
    outputs: Sequence[tuple[int, int]],
    inputs: Sequence[tuple[int, int]],
    *,
    node: int | None = None,
) -> ToolTipFRF:
    """The 2 x 2 tool-tip receptance in x-y from measured FRFs of named channels.

    Parameters
    ----------
    omega : array_like, shape (n_freq,)
        Frequencies of the data [rad/s], >= 0 and strictly increasing; lines at 0 (the
        DC line of a spectrum) are dropped.
    H : array_like, shape (n_out, n_in, n_freq), complex
        Receptances [m/N] (convert a mobility or accelerance first, e.g.
        ``FRFData.to_form("receptance")``).
    outputs, inputs : sequence of (int, int)
        ``(node, UFF direction)`` of each response and each reference: +-1 along +-X,
        +-2 along +-Y.
    node : int, optional
        The tool-tip node (default the only one with the four x-y channels).

    Returns
    -------
    ToolTipFRF
        ``H[i, j]`` = displacement along +x_i per unit force along +x_j, the signs of
        channels measured along a negative direction applied.

    References
    ----------
    Altintas (2012) section 3.3 (the measured tool-tip FRF matrix).
    """
    w = np.asarray(check_array("omega", omega, ndim=1, lo=0.0))
    h = np.asarray(check_array("H", H, ndim=3, dtype=complex))
    if h.shape[2] != w.size or h.shape[0] != len(outputs) or h.shape[1] != len(inputs):
        raise InputError(
            f"H must have shape ({len(outputs)}, {len(inputs)}, {w.size}) for the channels "
            f"and frequencies given, got {h.shape}"
        )
    oi, ii, sign = _selection(outputs, inputs, node)
    keep = w > 0
    sub = h[np.ix_(oi, ii)][:, :, keep] * sign[:, :, None]
    return ToolTipFRF(w[keep], sub)


def tool_tip_system_from_modal_constants(
    omega: ArrayLike,
    zeta: ArrayLike,
    modal_constants: ArrayLike,
    outputs: Sequence[tuple[int, int]],
    inputs: Sequence[tuple[int, int]],
    *,
    node: int | None = None,
    name: str = "",
) -> ModalSystem:
    """A real-mode tool-tip modal model (F_x, F_y) -> (x, y) from identified modes.

    Mode ``r`` of an identification contributes ``A_r / (omega_r^2 - w^2 + 2 i zeta_r
    omega_r w)`` with the modal constant ``A_r`` (n_out x n_in, complex) to the
    receptance.  A classically damped structure has real, rank-one constants ``A_r =
    phi_r phi_r^T``; the model keeps the best rank-one approximation of the real part of
    the 2 x 2 x-y block, ``Re A_r ~ s u v^T`` (its largest singular triple), as the mode's
    output and input rows ``sqrt(s) u`` and ``sqrt(s) v``.  What it drops (the imaginary
    part, the second singular value, the residual terms of the fit) shows in
    :func:`receptance_fit_error`.

    Parameters
    ----------
    omega : array_like, shape (n_modes,)
        Natural frequencies [rad/s], > 0.
    zeta : array_like, shape (n_modes,)
        Damping ratios [-].
    modal_constants : array_like, shape (n_out, n_in, n_modes), complex
        Modal constants ``A_r`` [1/kg] (``ModalTable.modal_constants``).
    outputs, inputs : sequence of (int, int)
        ``(node, UFF direction)`` of the constants' rows and columns.
    node : int, optional
        The tool-tip node (default the only one with the four x-y channels).
    name : str
        Name of the system.

    Returns
    -------
    ModalSystem
        Two inputs, two displacement outputs, one mode per identified mode.

    References
    ----------
    Ewins (2000), sections 2.7 and 4.3 (modal constants of real modes); Eckart and Young
    (1936) (best low-rank approximation by the singular value decomposition).
    """
    w = np.asarray(check_array("omega", omega, ndim=1, lo=0.0, lo_open=True))
    if w.size == 0:
        raise InputError("omega: at least one identified mode is required, got none")
    a = np.asarray(check_array("modal_constants", modal_constants, ndim=3, dtype=complex))
    if a.shape != (len(outputs), len(inputs), w.size):
        raise InputError(
            f"modal_constants must have shape ({len(outputs)}, {len(inputs)}, {w.size}), "
            f"got {a.shape}"
        )
    oi, ii, sign = _selection(outputs, inputs, node)
    block = a[np.ix_(oi, ii)].real * sign[:, :, None]  # (2, 2, n_modes)
    u, s, vh = np.linalg.svd(np.moveaxis(block, 2, 0))  # (n, 2, 2), (n, 2), (n, 2, 2)
    root = np.sqrt(s[:, 0])
    c = (u[:, :, 0] * root[:, None]).T  # (2, n_modes)
    b = vh[:, 0, :] * root[:, None]  # (n_modes, 2)
    return ModalSystem(w, zeta, b, c, name=name)


def _receptance(
    system: ModalSystem, s: NDArray[np.complexfloating[Any, Any]]
) -> NDArray[np.complex128]:
    """The system's receptance at the Laplace variables ``s``: (n_out, n_in, n_s)."""
    wn, z = np.asarray(system.omega), np.asarray(system.zeta)
    den = wn[:, None] ** 2 + s[None, :] ** 2 + 2.0 * (z * wn)[:, None] * s[None, :]
    h = np.einsum("or,rf,ri->oif", system.C_modal, 1.0 / den, system.B_modal)
    out: NDArray[np.complex128] = h + np.asarray(system.D)[:, :, None]
    return out


def receptance_fit_error(
    system: ModalSystem,
    measured: ToolTipFRF,
    *,
    band: tuple[float, float] | None = None,
    window_decay: float = 0.0,
) -> float:
    """Relative error of a tool-tip model against a measured FRF, over a band [-].

    ``||H_model - H_measured||_F / ||H_measured||_F`` over all four x-y pairs and every
    frequency line in ``band``.  An FRF measured with an exponential window of decay
    ``sigma`` is ``H(i omega + sigma)`` (every pole moved by ``-sigma``,
    :class:`flexpkm.ema.FRFData`); the model is then evaluated there too.

    Parameters
    ----------
    system : ModalSystem
        Tool-tip model (F_x, F_y) -> (x, y).
    measured : ToolTipFRF
    band : (float, float), optional
        ``(omega_lo, omega_hi)`` [rad/s]; default every line of ``measured``.
    window_decay : float
        Decay rate ``sigma`` of the measurement's exponential window [1/s].

    Returns
    -------
    float

    References
    ----------
    Ewins (2000) section 4.4 (regeneration of the FRF from the modal model); Fladung and
    Rost (1997) (exponential window: ``H(i omega + sigma)``).
    """
    check_tool_tip_system(system, feedthrough=True)
    if not isinstance(measured, ToolTipFRF):
        raise InputError(f"measured must be a ToolTipFRF, got {type(measured).__name__}")
    sigma = check_nonnegative("window_decay", window_decay)
    w = np.asarray(measured.omega)
    sel = np.ones(w.size, dtype=bool)
    if band is not None:
        lo, hi = (float(v) for v in band)
        if not lo < hi:
            raise InputError(f"band must be (lo, hi) with lo < hi [rad/s], got {describe(band)}")
        sel = (w >= lo) & (w <= hi)
        if not np.any(sel):
            raise InputError("band holds no frequency line of the measurement")
    h_meas = np.asarray(measured.H)[:, :, sel]
    h_model = _receptance(system, 1j * w[sel] + sigma)
    den = float(np.linalg.norm(h_meas))
    if den == 0:
        raise InputError("the measured FRF is zero in the band")
    return float(np.linalg.norm(h_model - h_meas)) / den
