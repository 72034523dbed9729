"""A configuration sweep of prototype III: 10^4 configurations on this machine's cores.

The sweep is ``flexpkm sweep run``'s: at every configuration the kinematics, the frame,
the assembly, 30 Sturm-checked modes and the 3x3 tool-tip FRF at 1000 frequencies (what
``flexpkm frf`` computes), written block by block into a Zarr store.

1. The headline: all ``POINTS`` configurations on the local process pool with 2 workers
   (start-up included), with points/s.  Goal (issue 12): under 5 minutes.
2. The ratios, in interleaved rounds so that the load of the other jobs on this shared
   2-core machine hits every engine alike: per round, serial, the pool (2 workers) and
   Dask (a LocalCluster of 2 workers, started once) each sweep a slice of the same grid;
   the ratio of each parallel rate to the serial rate of the same round, the median over
   the rounds is printed, next to what two plain Python processes get against one in the
   same round (2.0 on an idle machine; far less when other jobs hold the cores).  Goal: at
   least 1.7x from 2 workers.  The per-point overhead
   (store writes, task transport) is the engine's wall time per point times its workers
   minus the time of evaluating a point alone (``evaluate_point`` in a loop) in that round.

``FLEXPKM_BENCH_SWEEP_POINTS`` (default 10000) shrinks the headline sweep for a quick look.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

from flexpkm.models import load_model
from flexpkm.sweep import (
    Axis,
    Dask,
    JointGrid,
    ProcessPool,
    Serial,
    SweepSpec,
    evaluate_point,
    run_sweep,
)

POINTS = int(os.environ.get("FLEXPKM_BENCH_SWEEP_POINTS", "10000"))
WORKERS = 2
ROUNDS = 5
#: Points of a serial slice per round (the parallel engines get WORKERS times as many).
SLICE = 96
GOAL_S = 300.0
GOAL_RATIO = 1.7


def _spec(n_points: int) -> SweepSpec:
    """Prototype III over q1, theta1, q2, theta2 (about ``n_points``: n^4), within
    +-20 mm and +-10 deg (thesis Table 3.2 uses +-20 mm, +-15 deg; beyond +-10 deg the
    forward kinematics finds no assembly at some corners of this 4-D grid)."""
    n = max(2, round(n_points ** (1 / 4)))
    axes = (
        Axis("q1", np.linspace(-0.02, 0.02, n), "m"),
        Axis("theta1", np.deg2rad(np.linspace(-10.0, 10.0, n)), "rad"),
        Axis("q2", np.linspace(-0.02, 0.02, n), "m"),
        Axis("theta2", np.deg2rad(np.linspace(-10.0, 10.0, n)), "rad"),
    )
    return SweepSpec(load_model("prototype3"), JointGrid(axes))


def _slice(n: int) -> SweepSpec:
    """``n`` configurations of the same ranges: q1 over n/4 values x theta1 over 4."""
    axes = (
        Axis("q1", np.linspace(-0.02, 0.02, max(1, n // 4)), "m"),
        Axis("theta1", np.deg2rad(np.linspace(-10.0, 10.0, 4)), "rad"),
    )
    return SweepSpec(load_model("prototype3"), JointGrid(axes))


def _capacity(n: int = 60_000_000) -> float:
    """What 2 processes get now against 1 (``sum(range(n))``, a C loop; 2.0 on an idle
    2-core machine): the yardstick of the engine ratios on a machine shared with others."""
    import multiprocessing as mp

    t0 = time.perf_counter()
    sum(range(n))
    t1 = time.perf_counter() - t0
    with mp.get_context("fork").Pool(WORKERS) as pool:
        pool.map(sum, [range(10)] * WORKERS)  # start-up outside the timing
        t0 = time.perf_counter()
        pool.map(sum, [range(n)] * WORKERS)
        t2 = time.perf_counter() - t0
    return WORKERS * t1 / t2


def _point_time(spec: SweepSpec, n: int = 24) -> float:
    idx = list(np.ndindex(*spec.shape))[:n]
    evaluate_point(spec, idx[0])
    t0 = time.perf_counter()
    for i in idx:
        evaluate_point(spec, i)
    return (time.perf_counter() - t0) / len(idx)


def main() -> bool:
    from distributed import LocalCluster

    spec = _spec(POINTS)
    tmp = Path(tempfile.mkdtemp(prefix="flexpkm-bench-sweep-"))
    ok = True
    try:
        t_point = _point_time(spec)
        head = run_sweep(spec, tmp / "all.zarr", engine=ProcessPool(workers=WORKERS))
        good = head.seconds <= GOAL_S
        ok &= good
        print(
            f"   prototype III, {spec.n_points} configurations ({' x '.join(spec.dims)}), "
            f"30 modes + 3x3 FRF at 1000 frequencies each, one point alone ~"
            f"{t_point * 1e3:.0f} ms; {os.cpu_count()} CPUs shared with other jobs (load "
            f"average {os.getloadavg()[0]:.1f})\n"
            f"   pool ({WORKERS} workers): {head.points} points in {head.seconds:.1f} s = "
            f"{head.points / head.seconds:.1f} points/s ({head.infeasible} infeasible)  "
            f"[goal < {GOAL_S:g} s: {'ok' if good else 'MISSED'}]",
            flush=True,
        )
        shutil.rmtree(tmp / "all.zarr", ignore_errors=True)
        # interleaved rounds: the same ranges for every engine
        ratios: dict[str, list[float]] = {"pool": [], "dask": []}
        overheads: dict[str, list[float]] = {"serial": [], "pool": [], "dask": []}
        capacity: list[float] = []
        with LocalCluster(
            n_workers=WORKERS, threads_per_worker=1, dashboard_address=None
        ) as cluster:
            address = cluster.scheduler_address
            for r in range(ROUNDS):
                capacity.append(_capacity())
                t_point = _point_time(spec, 8)
                rates = {}
                for name, engine, w in (
                    ("serial", Serial(), 1),
                    ("pool", ProcessPool(workers=WORKERS), WORKERS),
                    ("dask", Dask(address=address), WORKERS),
                ):
                    part = _slice(SLICE * w)
                    s = run_sweep(part, tmp / f"{r}-{name}.zarr", engine=engine, block_points=8)
                    rates[name] = s.points / s.seconds
                    overheads[name].append(s.seconds * w / s.points - t_point)
                    shutil.rmtree(tmp / f"{r}-{name}.zarr", ignore_errors=True)
                for name in ("pool", "dask"):
                    ratios[name].append(rates[name] / rates["serial"])
                print(
                    f"   round {r + 1}: serial {rates['serial']:.1f}, pool {rates['pool']:.1f}, "
                    f"Dask {rates['dask']:.1f} points/s; {WORKERS} plain processes get "
                    f"{capacity[-1]:.2f}x one (load average {os.getloadavg()[0]:.1f})",
                    flush=True,
                )
        for name, label in (("pool", "pool"), ("dask", "Dask (existing LocalCluster)")):
            med = float(np.median(ratios[name]))
            good = med >= GOAL_RATIO
            ok &= good
            eff = float(np.median(np.array(ratios[name]) / np.array(capacity)))
            print(
                f"   {label}, {WORKERS} workers / serial: median {med:.2f}x over {ROUNDS} "
                f"rounds ({', '.join(f'{v:.2f}' for v in ratios[name])}); {eff:.0%} of what "
                f"{WORKERS} plain processes got; overhead "
                f"{float(np.median(overheads[name])) * 1e3:+.1f} ms/point  "
                f"[goal >= {GOAL_RATIO}x: {'ok' if good else 'MISSED'}]",
                flush=True,
            )
        print(
            f"   serial overhead (store writes) "
            f"{float(np.median(overheads['serial'])) * 1e3:+.1f} ms/point",
            flush=True,
        )
        return ok
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
