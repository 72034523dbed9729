"""Shape-function sweep: 4 flexible modes x 8 families x 1000 mass ratios.

flexpkm's vectorised sweep (interlacing brackets, batched bracketed secant on the overflow-free
determinant, batched Wittrick–Williams check of every root) against a naive loop that
calls ``scipy.optimize.brentq`` once per (family, mass ratio, mode) on the plain
``cos/sin/cosh/sinh`` determinant.  The naive loop is given the same brackets (the
r -> 0 / r -> inf limits for the -mass families, +-2 % around the root for the classical
ones), so the comparison is of the root finding alone.  Goal (issue 2): < 0.5 s and at
least 20x faster, with identical roots.

Second part: one multi-segment solve, the smart link's 7-segment clamped beam with tip mass
and inertia, 10 modes (``solve_modes``, best of 5, absolute ms).  Baseline, same run: a
naive per-root loop that calls ``scipy.optimize.brentq`` on the determinant of the plain
per-segment coefficient matrix inside the same isolating Wittrick-Williams brackets and
checks each root with two scalar ``count_below`` calls (no bracket isolation, no mode
shapes: it does less work than ``solve_modes``, so the ratio understates the gain).  The
naive loops are those of ``tests/reference/beams_loop_solver.py``.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1]))  # tests.reference

from _timing import best_time, report
from tests.reference.beams_loop_solver import loop_roots, plain_characteristic

from flexpkm.beams import SHAPES, Beam, EndCondition, Segment, shape_sweep, solve_modes
from flexpkm.beams.shapes import clear_cache

N_R, N_MODES = 1000, 4


def flexpkm_sweep(r: np.ndarray) -> dict[str, np.ndarray]:
    clear_cache()  # measure cold calls: the unit-beam limits are solved inside the timing
    return {name: np.asarray(shape_sweep(name, r, N_MODES).beta_l) for name in SHAPES}


def naive_sweep(r: np.ndarray) -> dict[str, np.ndarray]:
    from scipy.optimize import brentq

    seg = (Segment(1.0, 1.0, 1.0),)
    out = {}
    for name, shape in SHAPES.items():
        left = EndCondition.pinned() if shape.left == "pinned" else EndCondition.fixed()
        if shape.mass_dependent:
            free = solve_modes(Beam(seg, left, EndCondition.free()), N_MODES)
            locked = solve_modes(Beam(seg, left, EndCondition.pinned()), N_MODES)
            up = np.concatenate((np.zeros(free.rigid_modes), np.sqrt(free.omega)))
            low = np.concatenate((np.zeros(locked.rigid_modes), np.sqrt(locked.omega)))
            nr = free.rigid_modes
            brackets = [
                ((low[nr + i - 1] if nr + i >= 1 else 1e-9) * (1 + 1e-12), up[nr + i])
                for i in range(N_MODES)
            ]
        else:
            lam = np.sqrt(shape_sweep(name, [0.0], N_MODES).beta_l[0] ** 2)
            brackets = [(v * 0.98, v * 1.02) for v in lam]
        res = np.empty((r.size, N_MODES))
        for i, ri in enumerate(r):
            for k, (a, b) in enumerate(brackets):

                def f(x: float, ri: float = float(ri), name: str = name) -> float:
                    return plain_characteristic(name, x, ri)

                res[i, k] = brentq(f, a, b, xtol=1e-15, rtol=1e-15)
        out[name] = res
    return out


def smartlink_solve() -> tuple[float, float, float]:
    """(solve_modes time, naive time, max relative root difference) for the smart link."""
    from flexpkm.beams import count_below
    from flexpkm.models import load_model
    from flexpkm.piezo.smartlink import smartlink_beam

    beam = smartlink_beam(load_model("smartlink"))
    n = 10
    t_fast = best_time(lambda: solve_modes(beam, n), repeat=5)
    roots = solve_modes(beam, n).omega
    # the isolating brackets (untimed): bisection on the count, hi/lo <= 1.5 as in the solver
    brackets = []
    for k, w in enumerate(roots, start=1):
        lo, hi = w / 1.2, w * 1.2
        while count_below(beam, lo) != k - 1 or count_below(beam, hi) != k:
            lo, hi = 0.5 * (lo + w), 0.5 * (hi + w)
        brackets.append((lo, hi, k))

    def naive() -> np.ndarray:
        return loop_roots(beam, brackets)

    t_naive = best_time(naive, repeat=5)
    diff = float(np.max(np.abs(naive() / roots - 1.0)))
    return t_fast, t_naive, diff


def main() -> bool:
    t_one, t_one_naive, d_one = smartlink_solve()
    print(
        f"   smart-link beam (7 segments, tip mass + inertia), 10 modes: "
        f"{t_one * 1e3:.1f} ms per solve_modes (best of 5); max relative root difference to "
        f"the naive brentq loop {d_one:.1e}",
        flush=True,
    )
    ok_one = report(
        "solve_modes (smart link, 10 modes)",
        t_one,
        t_one_naive,
        "per-root brentq + 2 counts",
        goal_ratio=1.0,
    )
    r = np.logspace(-3, 2, N_R)
    t_fast = best_time(lambda: flexpkm_sweep(r), repeat=5)
    t0 = time.perf_counter()
    naive = naive_sweep(r)
    t_naive = time.perf_counter() - t0
    fast = flexpkm_sweep(r)
    diff = max(float(np.max(np.abs(fast[n] / naive[n] - 1.0))) for n in SHAPES)
    print(
        f"   {len(SHAPES)} families x {N_R} mass ratios x {N_MODES} modes "
        f"= {len(SHAPES) * N_R * N_MODES} roots; max relative difference to brentq "
        f"{diff:.2e} (goal < 1e-10)",
        flush=True,
    )
    ok = report("shape_sweep", t_fast, t_naive, "naive brentq loop", goal_s=0.5, goal_ratio=20.0)
    return ok and ok_one and diff < 1e-10 and d_one < 1e-12 and math.isfinite(diff)


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
