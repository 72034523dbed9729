"""FRF estimation from time records: H1, H2, coherence, averaging over hits, hit
rejection, force and exponential windows with their effects accounted for.

Estimators
----------
With the DFTs ``F_h`` (inputs) and ``Y_h`` (outputs) of the hits ``h`` of one reference,
``G_yf = sum_h Y_h F_h^H``, ``G_ff = sum_h F_h F_h^H`` and ``G_yy = sum_h |Y_h|^2``:

* ``H1 = G_yf G_ff^-1`` — unbiased by noise on the outputs;
* ``H2 = G_yy / conj(G_yf)`` (one input) — unbiased by noise on the input;
* coherence ``gamma^2 = (G_yf G_ff^-1 G_yf^H) / G_yy`` (the multiple coherence; for one
  input the ordinary coherence ``|G_yf|^2 / (G_ff G_yy) = H1 / H2``).

The spectra are plain DFT sums over each record, so no window normalisation enters the
ratio: the amplitude of H is right with any window (pyFRF scales H1 by ``N / sum(w)``
when a force window is combined with an exponential one).

Windows
-------
* Force window: 1 from the record start to the end of the contact plus one contact
  length, a half-cosine taper of one contact length, 0 afterwards — applied to the force
  channels only.  Outside the contact the force is zero, so the window removes only noise
  and needs no amplitude correction.
* Exponential window ``w(t) = exp(-sigma t)``, ``sigma = -ln(w_end) / T`` (T the record
  length), applied to forces and responses alike.  Then exactly
  ``y w = (h w) * (f w)``: the estimate is the FRF of the impulse response
  ``h(t) exp(-sigma t)``, i.e. ``H(i omega + sigma)``, whose poles are shifted by
  ``-sigma`` and whose residues are unchanged.  ``sigma`` is stored in
  :attr:`FRFData.window_decay` and the modal fit adds it back:
  ``zeta = zeta_fit - sigma / omega_r`` to first order (the exact pole shift is used).

Hit rejection
-------------
* Double hit: the force exceeds ``double_hit_ratio`` of its peak outside the main
  contact (the contiguous samples around the peak above half that level).
* Overload: a channel stays within a relative ``1e-9`` of its largest magnitude for
  ``overload_samples`` consecutive samples (a clipped, flat-topped signal).

References
----------
J. S. Bendat, A. G. Piersol, *Random Data*, 4th ed., Wiley 2010, sections 6.1.4, 7.2 and
9.2 (H1, coherence, multiple coherence, bias errors); Ewins 2000, sections 3.6 and 3.11
(impact testing, force and exponential windows, double hits); Thesis section 3.2.3.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from flexpkm._validation import check_choice, check_int, check_real
from flexpkm.ema.records import (
    FRF_FORMS,
    QUANTITIES,
    Channel,
    FRFData,
    TimeRecords,
    convert_frf,
    natural_form,
)
from flexpkm.errors import InputError

__all__ = [
    "detect_double_hit",
    "detect_overload",
    "estimate_frf",
    "exponential_window",
    "force_window",
]


def exponential_window(n_t: int, dt: float, end_value: float) -> tuple[NDArray[np.float64], float]:
    """Exponential window ``exp(-sigma k dt)`` and its decay rate.

    Parameters
    ----------
    n_t : int
        Number of samples.
    dt : float
        Sampling interval [s].
    end_value : float
        Window value at ``t = T = n_t dt`` [-], in (0, 1].

    Returns
    -------
    w : ndarray, shape (n_t,)
    sigma : float
        ``-ln(end_value) / T`` [1/s]; the added damping of mode ``r`` is ``sigma / omega_r``.

    References
    ----------
    Ewins 2000, section 3.11.
    """
    n = check_int("n_t", n_t, lo=2)
    end = check_real("exp_window_end", end_value, lo=0.0, hi=1.0, lo_open=True)
    sigma = -math.log(end) / (n * dt)
    return np.exp(-sigma * dt * np.arange(n)), sigma


def _contact(force: NDArray[np.float64], ratio: float) -> tuple[int, int, float]:
    """First and last sample of the main contact (above ``ratio/2`` of the peak) and peak."""
    mag = np.abs(force)
    i_pk = int(np.argmax(mag))
    peak = float(mag[i_pk])
    thr = 0.5 * ratio * peak
    below = mag <= thr
    left = np.flatnonzero(below[:i_pk])
    right = np.flatnonzero(below[i_pk:])
    i0 = int(left[-1]) + 1 if left.size else 0
    i1 = i_pk + int(right[0]) - 1 if right.size else force.size - 1
    return i0, i1, peak


def force_window(force: NDArray[np.float64], *, ratio: float = 0.1) -> NDArray[np.float64]:
    """Force window of one force signal (see the module notes).

    Parameters
    ----------
    force : ndarray, shape (n_t,)
        Force samples [N].
    ratio : float
        Level (relative to the peak, halved) that delimits the contact [-].

    Returns
    -------
    ndarray, shape (n_t,)
    """
    f = np.asarray(force, dtype=float)
    i0, i1, peak = _contact(f, ratio)
    n = f.size
    w = np.zeros(n)
    if peak == 0.0:
        return np.ones(n)
    width = i1 - i0 + 1
    flat_end = min(n, i1 + 1 + width)
    w[:flat_end] = 1.0
    taper_end = min(n, flat_end + width)
    k = np.arange(taper_end - flat_end)
    w[flat_end:taper_end] = 0.5 * (1.0 + np.cos(np.pi * (k + 1) / (width + 1)))
    return w


def detect_double_hit(force: NDArray[np.float64], *, ratio: float = 0.1) -> bool:
    """Whether the force exceeds ``ratio`` of its peak outside the main contact.

    Parameters
    ----------
    force : ndarray, shape (n_t,)
        Force samples [N].
    ratio : float
        Threshold relative to the peak [-].
    """
    f = np.asarray(force, dtype=float)
    i0, i1, peak = _contact(f, ratio)
    if peak == 0.0:
        return False
    mag = np.abs(f)
    return bool(np.any(mag[:i0] > ratio * peak) or np.any(mag[i1 + 1 :] > ratio * peak))


def detect_overload(signal: NDArray[np.float64], *, n_samples: int = 3) -> bool:
    """Whether the signal is clipped: ``n_samples`` consecutive samples at its largest magnitude.

    Parameters
    ----------
    signal : ndarray, shape (n_t,)
        Samples of one channel.
    n_samples : int
        Length of the flat top that counts as clipping.
    """
    x = np.abs(np.asarray(signal, dtype=float))
    top = float(np.max(x))
    if top == 0.0:
        return False
    at = np.concatenate([[False], x >= top * (1.0 - 1e-9), [False]])
    edges = np.flatnonzero(np.diff(at.astype(np.int8)))
    runs = edges[1::2] - edges[0::2]  # lengths of the runs at the top
    return bool(runs.size and runs.max() >= n_samples)


def _overloaded(data: NDArray[np.float64], n_samples: int) -> int:
    """First row of ``data`` that :func:`detect_overload` finds clipped, -1 if none (all
    rows at once: the rows whose largest magnitude occurs at least ``n_samples`` times are
    the only candidates)."""
    x = np.abs(data)
    top = np.max(x, axis=1, keepdims=True)
    at = x >= top * (1.0 - 1e-9)
    for i in np.flatnonzero((np.count_nonzero(at, axis=1) >= n_samples) & (top[:, 0] > 0)):
        if detect_overload(data[i], n_samples=n_samples):
            return int(i)
    return -1


def _group_hits(hits: Sequence[TimeRecords]) -> dict[tuple[tuple[int, int], ...], list[int]]:
    groups: dict[tuple[tuple[int, int], ...], list[int]] = {}
    for k, h in enumerate(hits):
        key = tuple((h.channels[i].node, h.channels[i].direction) for i in h.force_index)
        groups.setdefault(key, []).append(k)
    return groups


def estimate_frf(
    hits: Sequence[TimeRecords],
    *,
    estimator: str = "H1",
    form: str | None = None,
    force_window_on: bool = True,
    exp_window_end: float | None = None,
    reject_double_hits: bool = True,
    reject_overloads: bool = True,
    double_hit_ratio: float = 0.1,
    overload_samples: int = 3,
) -> FRFData:
    """FRFs and coherence of hammer (or shaker) records, averaged over hits.

    Hits are grouped by their force channels: each group gives the FRF columns of its
    references (a roving-hammer test gives one column per hammer position), so all
    groups must share the response channels.

    Parameters
    ----------
    hits : sequence of TimeRecords
        The measurements: same channels (per group), length and sampling.
    estimator : str
        ``"H1"`` (noise on the outputs) or ``"H2"`` (noise on the input; one input per
        group).
    form : str, optional
        ``"receptance"``, ``"mobility"`` or ``"accelerance"``; default the form of the
        response quantity (accelerance for accelerometers), which is the exact one with an
        exponential window (another form is converted with ``(i omega)^k``, an error of
        order ``sigma / omega`` on windowed data).
    force_window_on : bool
        Apply a force window to the force channels (see the module notes); switch it off
        for random or chirp excitation.
    exp_window_end : float, optional
        End value of an exponential window on all channels (e.g. 0.05); the decay rate goes
        into :attr:`FRFData.window_decay` and the modal fit removes its damping.
    reject_double_hits, reject_overloads : bool
        Leave such hits out of the average (they are listed in :attr:`FRFData.rejected`).
    double_hit_ratio : float
        Threshold of :func:`detect_double_hit` [-].
    overload_samples : int
        Flat-top length of :func:`detect_overload`.

    Returns
    -------
    FRFData
        ``H`` of shape (n_out, n_in, n_t // 2 + 1) on the DFT lines ``k / T``, coherence
        (n_out, n_in, n_freq), ``n_averages`` the smallest number of hits averaged per group.

    Raises
    ------
    InputError
        No hits, no force channel, records of different lengths or sampling, groups with
        different responses, every hit of a group rejected, or too few hits to separate
        several simultaneous inputs.

    References
    ----------
    Bendat & Piersol 2010, sections 6.1.4 and 7.2; Ewins 2000, sections 3.6, 3.11.
    """
    hits = list(hits)
    if not hits or any(not isinstance(h, TimeRecords) for h in hits):
        raise InputError("hits must be a non-empty sequence of TimeRecords")
    check_choice("estimator", estimator, ("H1", "H2"))
    ratio = check_real("double_hit_ratio", double_hit_ratio, lo=0.0, hi=1.0, lo_open=True)
    n_over = check_int("overload_samples", overload_samples, lo=2)
    first = hits[0]
    for h in hits:
        if not h.force_index:
            raise InputError(f"{h.source or 'time records'}: no force channel (quantity 'force')")
        if not h.response_index:
            raise InputError(f"{h.source or 'time records'}: no response channel")
        if h.n_t != first.n_t:
            raise InputError(
                f"{h.source} has {h.n_t} samples but {first.source} has {first.n_t}: "
                "records of different lengths"
            )
        if not math.isclose(h.dt, first.dt, rel_tol=1e-9):
            raise InputError(
                f"{h.source} is sampled at dt = {h.dt:g} s but {first.source} at "
                f"{first.dt:g} s: records of different sampling"
            )
    n_t, dt = first.n_t, first.dt
    resp_key = [
        (first.channels[i].node, first.channels[i].direction, first.channels[i].quantity)
        for i in first.response_index
    ]
    for h in hits:
        key = [
            (h.channels[i].node, h.channels[i].direction, h.channels[i].quantity)
            for i in h.response_index
        ]
        if key != resp_key:
            raise InputError(f"{h.source}: response channels differ from those of {first.source}")
    outputs = [first.channels[i] for i in first.response_index]
    out_form = natural_form([c.quantity for c in outputs]) if form is None else form
    check_choice("form", out_form, FRF_FORMS)
    if exp_window_end is not None:
        w_exp, sigma = exponential_window(n_t, dt, exp_window_end)
    else:
        w_exp, sigma = np.ones(n_t), 0.0
    omega = 2 * np.pi * np.fft.rfftfreq(n_t, dt)
    # factor taking each response's spectrum to the output form ((i omega)^k, 0 at DC if k < 0)
    to_form = np.stack(
        [convert_frf(np.ones(omega.size), omega, _form_of(c.quantity), out_form) for c in outputs]
    )
    groups = _group_hits(hits)
    multi = [key for key in groups if len(key) > 1]
    if multi and len(groups) > 1:
        raise InputError("hits with several force channels cannot be mixed with other groups")
    rejected: list[str] = []
    columns_h: list[NDArray[Any]] = []
    inputs: list[Channel] = []
    coh_cols: list[NDArray[np.float64]] = []
    n_used: list[int] = []
    for group_key, members in groups.items():
        keep = []
        for k in members:
            h = hits[k]
            reason = None
            if reject_double_hits:
                for i in h.force_index:
                    if detect_double_hit(h.data[i], ratio=ratio):
                        reason = f"double hit on {h.channels[i].label}"
                        break
            if reason is None and reject_overloads:
                over = _overloaded(h.data, n_over)
                if over >= 0:
                    reason = f"overload on {h.channels[over].label}"
            if reason is None:
                keep.append(k)
            else:
                rejected.append(f"{h.source or f'hit {k + 1}'}: {reason}")
        if not keep:
            hint = (
                " (random or chirp excitation: switch off the force window and the double-hit "
                "check)"
                if any("double hit" in r for r in rejected)
                else ""
            )
            raise InputError(
                f"every hit at reference {group_key} was rejected: " + "; ".join(rejected) + hint
            )
        n_in = len(group_key)
        if len(keep) < n_in:
            raise InputError(
                f"{n_in} simultaneous inputs need at least {n_in} hits, got {len(keep)}"
            )
        n_out = len(outputs)
        gff = np.zeros((n_in, n_in, omega.size), complex)
        gyf = np.zeros((n_out, n_in, omega.size), complex)
        gyy = np.zeros((n_out, omega.size))
        for k in keep:
            h = hits[k]
            fsig = h.data[list(h.force_index)] * w_exp
            if force_window_on:
                fsig = fsig * np.vstack(
                    [force_window(row, ratio=ratio) for row in h.data[list(h.force_index)]]
                )
            ysig = h.data[list(h.response_index)] * w_exp
            F = scipy.fft.rfft(fsig, axis=1, overwrite_x=True)
            Y = scipy.fft.rfft(ysig, axis=1, overwrite_x=True)
            Y *= to_form  # responses to the output form
            Fc = F.conj()
            gff += F[:, None, :] * Fc[None, :, :]
            gyf += Y[:, None, :] * Fc[None, :, :]
            gyy += Y.real**2 + Y.imag**2
        if n_in == 1:
            with np.errstate(divide="ignore", invalid="ignore"):
                h1 = gyf / gff[0, 0]
                coh = np.abs(gyf[:, 0]) ** 2 / (gff[0, 0].real * gyy)  # (n_out, n_freq)
            if estimator == "H2":
                with np.errstate(divide="ignore", invalid="ignore"):
                    hcol = (gyy / gyf[:, 0].conj())[:, None, :]
            else:
                hcol = h1
        else:
            if estimator == "H2":
                raise InputError("H2 needs one input per hit; use H1 for several inputs")
            a = np.moveaxis(gff, -1, 0)  # (f, i, j)
            b = np.moveaxis(gyf, -1, 0)  # (f, o, j)
            try:
                # H G_ff = G_yf  ->  G_ff^T H^T = G_yf^T
                ht = np.linalg.solve(np.swapaxes(a, 1, 2), np.swapaxes(b, 1, 2))
            except np.linalg.LinAlgError:
                raise InputError(
                    "the input cross-spectral matrix is singular: the forces of the hits are "
                    "not independent"
                ) from None
            hcol = np.moveaxis(np.swapaxes(ht, 1, 2), 0, -1)
            with np.errstate(divide="ignore", invalid="ignore"):
                coh = np.einsum("oif,oif->of", hcol, gyf.conj()).real / gyy
        hcol = np.nan_to_num(hcol)
        coh = np.clip(np.nan_to_num(coh), 0.0, 1.0)
        columns_h.append(hcol)
        coh_cols.append(np.repeat(coh[:, None, :], n_in, axis=1))
        inputs.extend(hits[members[0]].channels[i] for i in hits[members[0]].force_index)
        n_used.append(len(keep))
    H = np.concatenate(columns_h, axis=1)
    coherence = np.concatenate(coh_cols, axis=1)
    return FRFData(
        H,
        omega,
        outputs,
        inputs,
        out_form,
        coherence=coherence,
        n_averages=min(n_used),
        window_decay=sigma,
        rejected=rejected,
        source=", ".join(dict.fromkeys(h.source.split(" hit ")[0] for h in hits if h.source)),
    )


def _form_of(quantity: str) -> str:
    return {0: "receptance", 1: "mobility", 2: "accelerance"}[QUANTITIES[quantity]]
