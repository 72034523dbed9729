"""Real-time runtime (issue 13): C compute time per controller + plant step at 4 kHz.

The PKM-link loop of ``flexpkm rt`` (modified IRC on the T52-Home plant of the prototype
III smart link: 10 states of plant + Bessel filter, one controller section): the C
program's median computation time per step in its deterministic run, against the 250 us
budget of the thesis's 4 kHz loop, and against the Python loop
(:func:`flexpkm.control.runtime.simulate`) in the same run.  Goal: the C step within
the budget (by a wide margin: < 1 % of it).  Then the latency statistics of a 2 s run on
the absolute-deadline schedule are printed, not asserted: a shared machine cannot promise
real time.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from flexpkm.control import SampledLoop, TuningOptions, tune_robust
from flexpkm.control.pkm_link import configuration_set
from flexpkm.control.runtime import (
    build_program,
    periodic_chirp,
    run_program,
    run_rt,
    sampled_loop,
    simulate,
)
from flexpkm.models import load_model
from flexpkm.piezo.machine_link import pkm_link_family

FS = 4000.0
BUDGET_NS = 1e9 / FS


def main() -> bool:
    if shutil.which("cc") is None:
        print("   no system C compiler: skipped")
        return True
    model = load_model("prototype3_smartlink", kind="pkmlink")
    pset = configuration_set(pkm_link_family(model, ["T52-Home", "T52-AA", "T52-BB", "T52-CC"]))
    design = tune_robust(
        pset, "modified-irc", (3,), loop=SampledLoop(FS), options=TuningOptions(n_check=0)
    )
    loop = sampled_loop(design.evaluation.discrete, pset.family, 0)
    n = int(2 * FS)
    d = periodic_chirp(FS, n, f1_hz=0.475 * FS)
    with tempfile.TemporaryDirectory() as tmp:
        build = build_program(loop, tmp)
        run = run_program(build, d, mode="free", fifo_priority=0, lock_memory=False)
        c_ns = run.compute_ns_per_step()
        t0 = time.perf_counter()
        y, _ = simulate(loop, d)
        py_ns = (time.perf_counter() - t0) / n * 1e9
        ok = c_ns < 0.01 * BUDGET_NS
        print(
            f"   C step (controller + {loop.n_states}-state plant): {c_ns:.0f} ns median "
            f"= {100 * c_ns / BUDGET_NS:.3f} % of the {BUDGET_NS / 1e3:.0f} us budget "
            f"(goal < 1 %){'' if ok else '  GOAL MISSED'}"
        )
        print(
            f"   Python loop, same run: {py_ns:.0f} ns per step -> C is {py_ns / c_ns:.0f}x "
            f"faster; max |y_C - y_Python| = {np.max(np.abs(run.y - y)):.2e} V"
        )
        rep = run_rt(loop, duration_s=2.0, directory=Path(tmp) / "timed")
    d2 = rep.to_dict()
    lat = d2["latency_us"]
    print(
        f"   timed 2 s run (clock_nanosleep, SCHED_FIFO {d2['sched_fifo']}, mlockall "
        f"{d2['mlockall']}): latency p50 {lat['p50']:.1f} us, p99 {lat['p99']:.1f} us, "
        f"max {lat['max']:.1f} us; {d2['deadline_misses']} of {d2['steps']} deadlines missed; "
        f"{d2['compute_ns_per_step']:.0f} ns per step (not asserted)"
    )
    for w in d2["warnings"]:
        print(f"   note: {w}")
    return ok


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
