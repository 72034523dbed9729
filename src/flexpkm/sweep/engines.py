"""Where the blocks of a sweep are computed: in-process, a local process pool, or Dask.

An engine receives the specification and the pending blocks and hands each finished
block back to the driver (:func:`flexpkm.sweep.run_sweep`), which alone writes the store.
A task is a whole block of points, so that the per-task overhead (Dask's 1–7 ms, a
process pool's ~0.3 ms) stays small against ~40 ms per configuration.

* :class:`Serial` — one process, in order (tests, debugging, a baseline).
* :class:`ProcessPool` — :class:`concurrent.futures.ProcessPoolExecutor` on a
  ``forkserver`` context (safe next to the driver's threads); a worker that dies breaks
  the pool, which is restarted and the blocks it was running retried (``retries`` times,
  then recorded as ``worker_failed``).
* :class:`Dask` — Dask distributed: a :class:`distributed.LocalCluster` of ``n_workers``
  processes, or an existing cluster's scheduler at ``address``; the specification is
  scattered once to every worker; a worker that dies has its tasks rescheduled by the
  scheduler (``distributed.scheduler.allowed-failures``), a block that keeps killing
  workers is recorded as ``worker_failed``.

Every engine computes a block with :func:`flexpkm.sweep.evaluate.compute_block`, so the
results do not depend on the engine.

References
----------
M. Rocklin, "Dask: parallel computation with blocked algorithms and task scheduling",
Proc. 14th Python in Science Conf. (2015) 130–136; Dask distributed documentation
("Managing computation", "Resilience").
"""

from __future__ import annotations

import abc
import logging
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_int, check_positive
from flexpkm.errors import InputError
from flexpkm.sweep.evaluate import STATUS, Block, compute_block
from flexpkm.sweep.spec import SweepSpec

__all__ = ["Dask", "Engine", "ProcessPool", "Serial", "failed_block"]

OnDone = Callable[[Block, dict[str, NDArray[Any]]], None]

_WORKER_FAILED = next(k for k, v in STATUS.items() if v == "worker_failed")


def failed_block(spec: SweepSpec, block: Block) -> dict[str, NDArray[Any]]:
    """The results of a block whose computation killed its workers: ``worker_failed``."""
    from flexpkm.sweep.evaluate import _nan_values

    out: dict[str, NDArray[Any]] = {
        k: np.broadcast_to(v, (*block.shape, *v.shape)).copy() for k, v in _nan_values(spec).items()
    }
    out["status"] = np.full(block.shape, _WORKER_FAILED, dtype=np.int8)
    return out


class Engine(abc.ABC):
    """Computes blocks of a sweep and returns each to the driver as it finishes."""

    @abc.abstractmethod
    def run(self, spec: SweepSpec, blocks: Sequence[Block], on_done: OnDone) -> None:
        """Compute every block; call ``on_done(block, arrays)`` in the caller's thread."""

    @abc.abstractmethod
    def describe(self) -> str:
        """Short name for messages (``"pool (2 workers)"``)."""


@dataclass(frozen=True)
class Serial(Engine):
    """Every block in this process, in order."""

    def run(self, spec: SweepSpec, blocks: Sequence[Block], on_done: OnDone) -> None:
        """Compute the blocks one after the other."""
        for b in blocks:
            on_done(b, compute_block(spec, b))

    def describe(self) -> str:
        """``"serial"``."""
        return "serial"


# ---- process pool -------------------------------------------------------------------------

_WORKER_SPEC: SweepSpec | None = None

#: Modules a pool worker needs for a point (imported once by the forkserver).
_PRELOAD = (
    "flexpkm.sweep.engines",
    "flexpkm.fem.pkm",
    "flexpkm.analysis.modal",
    "flexpkm.analysis.dynamic_stiffness",
)


def _pool_init(spec: SweepSpec) -> None:
    import importlib

    global _WORKER_SPEC
    _WORKER_SPEC = spec
    for name in _PRELOAD:  # no-ops after the forkserver's preload; imports under spawn
        importlib.import_module(name)


def _pool_work(block: Block) -> dict[str, NDArray[Any]]:
    assert _WORKER_SPEC is not None  # set by the pool initializer
    return compute_block(_WORKER_SPEC, block)


def _default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1)


@dataclass(frozen=True)
class ProcessPool(Engine):
    """A local process pool.

    Parameters
    ----------
    workers : int, optional
        Worker processes (default: the CPUs this process may use).
    retries : int
        Times a block is retried after its worker died (then ``worker_failed``).
    """

    workers: int | None = None
    retries: int = 2

    def __post_init__(self) -> None:
        if self.workers is not None:
            object.__setattr__(self, "workers", check_int("workers", self.workers, lo=1, hi=1024))
        object.__setattr__(self, "retries", check_int("retries", self.retries, lo=0, hi=100))

    def describe(self) -> str:
        """``"pool (N workers)"``."""
        return f"pool ({self.workers or _default_workers()} workers)"

    def run(self, spec: SweepSpec, blocks: Sequence[Block], on_done: OnDone) -> None:
        """Compute the blocks in worker processes; restart the pool when a worker dies."""
        import concurrent.futures as cf
        import multiprocessing as mp
        from concurrent.futures.process import BrokenProcessPool

        ctx: Any
        if "forkserver" in mp.get_all_start_methods():
            # the server imports the whole per-point stack once; every worker forks from it
            # warm (otherwise each new worker spends ~1 s importing scipy and flexpkm)
            ctx = mp.get_context("forkserver")
            ctx.set_forkserver_preload(list(_PRELOAD))
        else:  # Windows: no forkserver
            ctx = mp.get_context("spawn")
        n = self.workers or _default_workers()
        todo = dict(enumerate(blocks))
        attempts = dict.fromkeys(todo, 0)
        while todo:
            ex = cf.ProcessPoolExecutor(
                max_workers=min(n, len(todo)),
                mp_context=ctx,
                initializer=_pool_init,
                initargs=(spec,),
            )
            try:
                futures = {ex.submit(_pool_work, b): i for i, b in todo.items()}
                pending = set(futures)
                broken: set[cf.Future[Any]] = set()
                while pending and not broken:
                    running = {f for f in pending if f.running()}
                    done, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
                    for f in done:
                        exc = f.exception()
                        if isinstance(exc, BrokenProcessPool):
                            broken = running or set(futures)
                            continue
                        if exc is not None:
                            raise exc
                        i = futures[f]
                        on_done(todo.pop(i), f.result())
                for f in broken:
                    i = futures[f]
                    if i in todo:
                        attempts[i] += 1
                        if attempts[i] > self.retries:
                            on_done(todo.pop(i), failed_block(spec, blocks[i]))
            finally:
                ex.shutdown(wait=True, cancel_futures=True)


# ---- Dask -------------------------------------------------------------------------------


def _dask_work(spec: SweepSpec, block: Block) -> dict[str, NDArray[Any]]:
    return compute_block(spec, block)


def _check_address(address: str) -> str:
    if not isinstance(address, str) or "://" not in address:
        raise InputError(
            f"--scheduler must be a Dask scheduler address such as tcp://HOST:PORT, got {address!r}"
        )
    proto, rest = address.split("://", 1)
    host, _, port = rest.rpartition(":")
    if proto not in ("tcp", "tls", "inproc", "ucx", "ws", "wss") or not host or not port.isdigit():
        raise InputError(
            f"--scheduler must be a Dask scheduler address such as tcp://HOST:PORT, got {address!r}"
        )
    return address


@dataclass(frozen=True)
class Dask(Engine):
    """Dask distributed: a new LocalCluster or an existing cluster.

    Parameters
    ----------
    n_workers : int, optional
        Workers of a :class:`distributed.LocalCluster` (one thread each) started for the
        sweep; default the CPUs of this machine.  Ignored with ``address``.
    address : str, optional
        Scheduler of an existing cluster (``tcp://HOST:PORT``); its workers need flexpkm
        installed.
    retries : int
        Retries of a block whose task raised (Dask's ``retries``).
    timeout_s : float
        Seconds to wait for the scheduler [s].

    Raises
    ------
    InputError
        A malformed address; (on :meth:`run`) an unreachable scheduler.
    """

    n_workers: int | None = None
    address: str | None = None
    retries: int = 2
    timeout_s: float = 10.0

    def __post_init__(self) -> None:
        if self.n_workers is not None:
            object.__setattr__(
                self, "n_workers", check_int("n_workers", self.n_workers, lo=1, hi=1024)
            )
        if self.address is not None:
            object.__setattr__(self, "address", _check_address(self.address))
        object.__setattr__(self, "retries", check_int("retries", self.retries, lo=0, hi=100))
        object.__setattr__(self, "timeout_s", check_positive("timeout_s", self.timeout_s))

    def describe(self) -> str:
        """``"dask (tcp://...)"`` or ``"dask LocalCluster (N workers)"``."""
        if self.address:
            return f"dask ({self.address})"
        return f"dask LocalCluster ({self.n_workers or _default_workers()} workers)"

    def _client(self) -> tuple[Any, Any]:
        from distributed import Client, LocalCluster

        if self.address is not None:
            try:
                return Client(self.address, timeout=self.timeout_s), None
            except (OSError, TimeoutError) as exc:
                raise InputError(
                    f"--scheduler {self.address}: cannot reach the Dask scheduler "
                    f"within {self.timeout_s:g} s ({type(exc).__name__}: {exc})"
                ) from None
        cluster = LocalCluster(
            n_workers=self.n_workers or _default_workers(),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
        return Client(cluster), cluster

    def run(self, spec: SweepSpec, blocks: Sequence[Block], on_done: OnDone) -> None:
        """Submit one task per block, write each result as it arrives."""
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        client, cluster = self._client()
        try:
            spec_f = client.scatter(spec, broadcast=True, hash=False)
            tag = spec.fingerprint[:12]
            futures: dict[Any, int] = {}
            for i, b in enumerate(blocks):
                f = client.submit(
                    _dask_work,
                    spec_f,
                    b,
                    key=f"flexpkm-sweep-{tag}-{i}-{os.getpid()}",
                    retries=self.retries,
                    pure=False,
                )
                futures[f] = i
            for f in as_completed(list(futures)):
                i = futures[f]
                if f.status == "error":
                    exc = f.exception()
                    if isinstance(exc, KilledWorker):
                        on_done(blocks[i], failed_block(spec, blocks[i]))
                    else:
                        raise exc
                else:
                    on_done(blocks[i], f.result())
                f.release()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
