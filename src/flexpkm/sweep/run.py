"""The sweep driver: create or resume the store, run an engine, write blocks as they come.

References
----------
Thesis ch. 3.3 and section 6.2 (dynamic stiffness over the whole workspace).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_int
from flexpkm.errors import InputError
from flexpkm.sweep.engines import Engine, ProcessPool
from flexpkm.sweep.evaluate import PENDING, STATUS, Block
from flexpkm.sweep.spec import SweepSpec
from flexpkm.sweep.store import create_store, open_store

__all__ = ["SweepSummary", "run_sweep", "summarize_status"]

#: ``progress(done_points, total_points)`` after every block.
Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class SweepSummary:
    """What a run of :func:`run_sweep` did.

    Attributes
    ----------
    points : int
        Points of the sweep.
    done : int
        Points finished (computed or infeasible), this run and earlier ones.
    infeasible : int
        Points with a status code > 0 (outside the workspace, singular, ...).
    seconds : float
        Wall time of this run [s].
    out : str
        The store.
    computed : int
        Points computed by this run.
    reasons : dict of str to int
        Number of points per status name (pending included).
    engine : str
        The engine that ran.
    """

    points: int
    done: int
    infeasible: int
    seconds: float
    out: str
    computed: int
    reasons: dict[str, int]
    engine: str

    def to_dict(self) -> dict[str, Any]:
        """``flexpkm sweep run --json``: points, done, infeasible, elapsed_s, out."""
        return {
            "points": self.points,
            "done": self.done,
            "infeasible": self.infeasible,
            "elapsed_s": self.seconds,
            "out": self.out,
        }


def summarize_status(status: NDArray[Any]) -> dict[str, int]:
    """Number of points per status name (:data:`~flexpkm.sweep.evaluate.STATUS`)."""
    s = np.asarray(status)
    return {name: int(np.count_nonzero(s == code)) for code, name in STATUS.items()}


def run_sweep(
    spec: SweepSpec,
    out: str | os.PathLike[str],
    *,
    engine: Engine | None = None,
    resume: bool = False,
    overwrite: bool = False,
    block_points: int = 32,
    progress: Progress | None = None,
) -> SweepSummary:
    """Run (or resume) a sweep into the Zarr store ``out``.

    Parameters
    ----------
    spec : SweepSpec
        What to compute.
    out : path-like
        The ``.zarr`` store.
    engine : Engine, optional
        :class:`~flexpkm.sweep.engines.Serial`, :class:`~flexpkm.sweep.engines.ProcessPool`
        (default) or :class:`~flexpkm.sweep.engines.Dask`.
    resume : bool
        Continue the sweep in ``out`` (which must hold this very sweep); the blocks
        already written are kept, the others computed.  A missing ``out`` starts afresh.
    overwrite : bool
        Replace a sweep already in ``out`` (without it, an existing store is an error).
    block_points : int
        Points per block (the unit of a task, of a write and of a resume) for a new
        store; a resumed store keeps its blocks.
    progress : callable, optional
        ``progress(done_points, total_points)`` after each block.

    Returns
    -------
    SweepSummary

    Raises
    ------
    InputError
        ``out`` holds something else, or (``resume``) a different sweep; both
        ``resume`` and ``overwrite``; an unreachable scheduler.

    References
    ----------
    Thesis ch. 3.3, section 6.2.
    """
    if not isinstance(spec, SweepSpec):
        raise InputError(f"spec must be a SweepSpec, got {type(spec).__name__}")
    if resume and overwrite:
        raise InputError("give either resume or overwrite, not both")
    block_points = check_int("block_points", block_points, lo=1, hi=1_000_000)
    eng = ProcessPool() if engine is None else engine
    if not isinstance(eng, Engine):
        raise InputError(f"engine must be an Engine, got {type(eng).__name__}")
    path = Path(out)
    t0 = time.perf_counter()
    if resume and path.exists():
        store = open_store(path, spec)
    else:
        store = create_store(spec, path, block_points=block_points, overwrite=overwrite)
    pending = store.pending_blocks()
    status0 = store.status()
    done = int(np.count_nonzero(status0 != PENDING))
    total = spec.n_points
    computed = 0
    if progress is not None:
        progress(done, total)

    def on_done(block: Block, arrays: dict[str, NDArray[Any]]) -> None:
        nonlocal done, computed
        before = int(np.count_nonzero(status0[block.slices] != PENDING))
        store.write_block(block, arrays)
        done += block.size - before
        computed += block.size
        if progress is not None:
            progress(done, total)

    if pending:
        eng.run(spec, pending, on_done)
    status = store.status()
    reasons = summarize_status(status)
    return SweepSummary(
        points=total,
        done=total - reasons["pending"],
        infeasible=int(np.count_nonzero(status > 0)),
        seconds=time.perf_counter() - t0,
        out=str(path),
        computed=computed,
        reasons=reasons,
        engine=eng.describe(),
    )
