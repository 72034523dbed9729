"""Timing helper for the benchmarks: best of several repeats (robust to noise)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def best_time(func: Callable[[], Any], *, repeat: int = 5, min_time: float = 0.0) -> float:
    """Best wall time [s] of ``repeat`` calls of ``func`` (after one warm-up call)."""
    func()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - t0)
        if min_time and best > min_time:
            break
    return best


def report(
    name: str,
    t: float,
    t_base: float,
    base_name: str,
    *,
    goal_s: float | None = None,
    goal_ratio: float | None = None,
) -> bool:
    """Print one result line with its ratio to the baseline; return whether goals are met."""
    ratio = t_base / t if t > 0 else float("inf")
    ok = (goal_s is None or t <= goal_s) and (goal_ratio is None or ratio >= goal_ratio)
    goals = []
    if goal_s is not None:
        goals.append(f"goal < {goal_s:g} s")
    if goal_ratio is not None:
        goals.append(f"goal >= {goal_ratio:g}x")
    print(
        f"   {name}: {t * 1e3:.1f} ms; {base_name}: {t_base * 1e3:.1f} ms; "
        f"speed-up {ratio:.1f}x  [{', '.join(goals) or 'no goal'}: {'ok' if ok else 'MISSED'}]",
        flush=True,
    )
    return ok
