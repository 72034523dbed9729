"""A sweep's results as the training data of the stiffness emulator (thesis section 6.2).

The emulator of :mod:`flexpkm.analysis.emulator` regresses the minimum dynamic stiffness
per direction and the lowest natural frequencies over the pose.  Its own sampler
(:func:`~flexpkm.analysis.emulator.sample_training_set`) evaluates the FE model at
scrambled-Sobol poses; a sweep that has already evaluated the FE model over the workspace
(a pose grid with a roll axis, a joint grid or a pose list) holds the same quantities at
every feasible point, so :func:`training_set_from_sweep` turns its store into a
:class:`~flexpkm.analysis.emulator.TrainingSet` without a new FE evaluation.

What the data mean: the sweep's :class:`~flexpkm.sweep.TCPResponse` — ``1 / max |H_dd|``
of the modal FRF with ``n_modes`` modes and the residual compliance of the truncated
modes, its peak located exactly, over the band ``[fmax_hz / n_freq, fmax_hz]`` (the
band is recorded in the training set).  The emulator's own sampler uses
:func:`~flexpkm.analysis.redundancy.pose_stiffness` (the same exact peak, without the
residual term, over ``[1 Hz, fmax]``); where the two differ is what the residual
compliance of the truncated modes adds at the peak.

References
----------
Thesis section 6.2 (an emulator trained on FE dynamic-stiffness results) and ch. 3.1.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from flexpkm._validation import readonly
from flexpkm.analysis.emulator import N_MODES_EMULATED, TrainingSet, nearest_mode
from flexpkm.errors import InputError
from flexpkm.sweep.evaluate import STATUS
from flexpkm.sweep.store import open_sweep

__all__ = ["training_set_from_sweep"]

_OK = next(code for code, name in STATUS.items() if name == "ok")


def training_set_from_sweep(
    sweep: str | os.PathLike[str] | Any, *, max_points: int | None = None
) -> TrainingSet:
    """The feasible points of a sweep store as emulator training data.

    Parameters
    ----------
    sweep : path or xarray.Dataset
        A ``flexpkm sweep run`` store (or :func:`~flexpkm.sweep.open_sweep`'s Dataset) of a
        :class:`~flexpkm.sweep.TCPResponse` analysis without parameter axes (the emulator
        maps the pose of one model to its stiffness).
    max_points : int, optional
        Refuse (before reading the results) a sweep with more feasible points than this.

    Returns
    -------
    TrainingSet
        ``poses`` (n, 6) [m, rad] of the points whose status is ``ok`` and whose
        stiffness, peak frequency and first natural frequencies are all finite;
        ``centre`` and ``half_ranges`` the box they span; ``band`` the sweep's
        ``[fmax_hz / n_freq, fmax_hz]`` [rad/s]; ``seconds`` NaN (the sweep's compute time
        is not kept per point).

    Raises
    ------
    InputError
        Not a sweep store, another analysis, parameter axes, fewer than 4 usable points,
        more feasible points than ``max_points``.

    References
    ----------
    Thesis section 6.2.
    """
    ds: Any = sweep if hasattr(sweep, "data_vars") else open_sweep(sweep)
    spec = ds.attrs.get("spec", {})
    analysis = spec.get("analysis", {})
    if analysis.get("name") != "tcp_response":
        raise InputError(
            f"the sweep's analysis is {analysis.get('name')!r}; the emulator trains on a "
            "tcp_response sweep (min_dynamic_stiffness, dominant_frequency, natural_frequency)"
        )
    if spec.get("parameters"):
        names = ", ".join(str(p.get("key", p)) for p in spec["parameters"])
        raise InputError(
            f"the sweep has parameter axes ({names}); the emulator maps the pose of one "
            "model, train it on a sweep without --set axes"
        )
    status = np.asarray(ds["status"].values)
    n_ok = int(np.count_nonzero(status == _OK))
    if max_points is not None and n_ok > max_points:
        raise InputError(
            f"the sweep has {n_ok} feasible points, more than the {max_points} the emulator "
            "can be trained on"
        )
    k = np.asarray(ds["min_dynamic_stiffness"].values)[status == _OK]
    f = np.asarray(ds["dominant_frequency"].values)[status == _OK]
    modes = np.asarray(ds["natural_frequency"].values)[status == _OK][:, :N_MODES_EMULATED]
    poses = np.asarray(ds["pose"].values)[status == _OK]
    usable = (
        np.all(np.isfinite(k) & (k > 0), axis=1)
        & np.all(np.isfinite(f), axis=1)
        & np.all(np.isfinite(modes), axis=1)
        & np.all(np.isfinite(poses), axis=1)
    )
    if int(usable.sum()) < 4:
        raise InputError(
            f"the sweep has {int(usable.sum())} feasible points with finite results; the "
            "emulator needs at least 4"
        )
    P, K, F, Mh = poses[usable], k[usable], f[usable], modes[usable]
    lo, hi = P.min(axis=0), P.max(axis=0)
    fmax, nf = float(analysis["fmax_hz"]), int(analysis["n_freq"])
    return TrainingSet(
        model=str(spec["model"]["name"]),
        centre=readonly(0.5 * (lo + hi)),
        half_ranges=readonly(0.5 * (hi - lo)),
        poses=readonly(P.copy()),
        k_min=readonly(K.copy()),
        peak_hz=readonly(F.copy()),
        modes_hz=readonly(Mh.copy()),
        peak_mode=readonly(nearest_mode(F, Mh)),
        band=(2.0 * math.pi * fmax / nf, 2.0 * math.pi * fmax),
        seconds=math.nan,
    )
