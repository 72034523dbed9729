"""Coupled rigid-flexible dynamics (issue 9): the mMT impulse response and the spin-up beam.

* 0.1 s of the mMT tool-tip response to an impulse, 2+2 shape functions per link
  (fixed-mass / pinned-pinned, 12 modal coordinates), gravity off: the nonlinear
  independent-coordinate integration (forward kinematics of the elastic machine at every
  evaluation, modal frame, DOP853 at the default rtol 1e-8) with the compiled kernel and
  with the numpy one (the fallback without a C compiler), and the exact fast path
  (linearisation + matrix exponential), each against the Baumgarte-stabilised constrained
  DAE route integrated directly in the same run (the baseline).  Goals: nonlinear < 2 s,
  fast path < 50 ms.  The one-time build of the kernel (at the first use on a machine) is
  printed apart, and so is the tool-tip error of each route against a tight reference.
* 20 s of the spin-up beam (4 clamped-free modes, geometric stiffening): goal < 5 s; with
  the ``[mbs]`` extra, the ratio to Exudyn's geometrically exact ANCF cable (16 elements,
  generalised-alpha step 1e-3 s) in the same run.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1]))

from _timing import best_time, report

from flexpkm.dynamics import (
    IntegrationOptions,
    ToolImpulse,
    _native,
    linear_response,
    linearize,
    pkm_dynamics,
    simulate,
)
from flexpkm.dynamics.spinup import SpinupBeam, simulate_spinup
from flexpkm.models import load_model


def _once(func):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = func()
    return time.perf_counter() - t0, out


def main() -> bool:
    model = load_model("mmt", kind="pkm")
    dyn = pkm_dynamics(model, "Home", gravity=False)
    imp = ToolImpulse([1e-3, 0.0, 0.0])
    t_build, lib = _once(_native.library)
    kernel = "compiled" if lib is not None else "numpy"
    status = f"built or loaded in {t_build:.2f} s" if lib else "unavailable"
    if lib is None:
        status += f" ({_native.unavailable_reason()})"
    print(f"   compiled kernel: {status}", flush=True)
    opts = IntegrationOptions(kernel=kernel)  # rtol 1e-8
    opts_np = IntegrationOptions(kernel="numpy")

    def nonlinear(o: IntegrationOptions) -> object:
        return simulate(dyn, t_end=0.1, dt=1e-4, impulse=imp, options=o)

    def dae() -> object:
        return simulate(dyn, t_end=0.1, dt=1e-4, impulse=imp, formulation="dae", options=opts)

    def fast() -> object:
        return linear_response(linearize(dyn), t_end=0.1, dt=1e-4, impulse=imp)

    t_nl, r_nl = _once(lambda: nonlinear(opts))
    t_np, r_np = _once(lambda: nonlinear(opts_np))
    t_dae, r_dae = _once(dae)
    t_fast = best_time(fast, repeat=5)
    # accuracy: the tool tip against a tight reference (rtol 1e-11), not timed
    r_ref = nonlinear(IntegrationOptions(kernel=kernel, rtol=1e-11))
    amp = float(abs(r_ref.tcp_elastic).max())  # type: ignore[attr-defined]

    def err(r: object) -> float:
        return float(abs(r.tcp - r_ref.tcp).max()) / amp  # type: ignore[attr-defined]

    print(
        f"   mMT 0.1 s, 2+2 shapes: {r_nl.n_evaluations} evaluations (independent), "  # type: ignore[attr-defined]
        f"{r_dae.n_evaluations} (DAE); tool-tip error against rtol 1e-11 [of the peak]: "  # type: ignore[attr-defined]
        f"{kernel} {err(r_nl):.1e}, numpy kernel {err(r_np):.1e}, DAE {err(r_dae):.1e}",
        flush=True,
    )
    ok = report(f"nonlinear (independent, {kernel} kernel)", t_nl, t_dae, "DAE", goal_s=2.0)
    report("nonlinear (independent, numpy kernel)", t_np, t_dae, "DAE")
    ok &= report("fast path (linearised, exact)", t_fast, t_dae, "DAE", goal_s=0.05)
    beam = SpinupBeam.from_model(load_model("spinup", kind="link"))
    t_spin, _ = _once(lambda: simulate_spinup(beam, t_end=20.0, dt=0.01))
    try:
        from tests.reference.dynamics_spinup_reference import exudyn_spinup

        t_exu, _ = _once(lambda: exudyn_spinup(16, 1e-3))
        ok &= report("spin-up 20 s (4 modes)", t_spin, t_exu, "Exudyn ANCF 16 el.", goal_s=5.0)
    except ImportError:
        print(
            f"   spin-up 20 s (4 modes): {t_spin * 1e3:.1f} ms [goal < 5 s: "
            f"{'ok' if t_spin < 5 else 'MISSED'}] (Exudyn not installed: no ratio)"
        )
        ok &= t_spin < 5.0
    return bool(ok)


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
