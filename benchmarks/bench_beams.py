"""Shape-function sweep: 4 flexible modes x 8 families x 1000 mass ratios.

flexpkm's vectorised sweep (interlacing brackets, batched bracketed secant on the overflow-free
determinant, batched Wittrick–Williams check of every root) against a naive loop that
calls ``scipy.optimize.brentq`` once per (family, mass ratio, mode) on the plain
``cos/sin/cosh/sinh`` determinant.  The naive loop is given the same brackets (the
r -> 0 / r -> inf limits for the -mass families, +-2 % around the root for the classical
ones), so the comparison is of the root finding alone.  Goal (issue 2): < 0.5 s and at
least 20x faster, with identical roots.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from _timing import best_time, report

from flexpkm.beams import SHAPES, Beam, EndCondition, Segment, shape_sweep, solve_modes
from flexpkm.beams.shapes import clear_cache, plain_characteristic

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


def main() -> bool:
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
    return ok and diff < 1e-10 and math.isfinite(diff)


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
