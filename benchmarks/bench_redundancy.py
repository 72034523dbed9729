"""Redundancy, the stiffness emulator and the two fidelities of prototype III (issue 12).

* the exact minimum dynamic stiffness against a 40 000-point grid of the same modal sum;
* the stiffness emulator (thesis section 6.2): held-out error and the time of one query
  against one FE evaluation of the same pose (goal: query < 1 ms);
* the roll along a tool path: FE table vs emulator table, same dynamic programme;
* Fig. 3.16: the 8-configuration study with the detailed and the simplified model (the
  cost ratio the thesis's simplified model was made for).

Every ratio is measured in the same run.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from _timing import best_time, report

from flexpkm.analysis.dynamic_stiffness import frf_modal, min_dynamic_stiffness_exact
from flexpkm.analysis.machine import compare_fidelities
from flexpkm.analysis.modal import modal_analysis
from flexpkm.analysis.redundancy import pose_stiffness, roll_path
from flexpkm.fem import assemble
from flexpkm.fem.pkm import machine_frame
from flexpkm.models import load_model

N_TRAIN = 200


def main() -> bool:
    ok = True
    model = load_model("prototype3")
    band = (2 * math.pi, 2 * math.pi * 1000.0)
    modal = modal_analysis(assemble(machine_frame(model, "BB").frame), 30)
    grid = np.linspace(*band, 40_000)
    exact = min_dynamic_stiffness_exact(modal, band)
    dense = frf_modal(modal, grid).min_dynamic_stiffness()
    err = max(abs(exact.k_min[i] / dense[d] - 1) for i, d in enumerate("xyz"))
    print(f"   exact k_min vs 40 000-point grid (prototype III BB): max rel. difference {err:.1e}")
    t_ex = best_time(lambda: min_dynamic_stiffness_exact(modal, band), repeat=5)
    t_gr = best_time(lambda: frf_modal(modal, grid).min_dynamic_stiffness(), repeat=5)
    report("exact minimum (Brent on the modal sum)", t_ex, t_gr, "40 000-point grid")

    try:
        from flexpkm.analysis.emulator import sample_training_set, train_emulator
    except ImportError:  # pragma: no cover
        print("   emulator: scikit-learn missing (pip install 'flexpkm[ml]')")
        return ok
    data = sample_training_set(model, N_TRAIN, seed=3)
    em = train_emulator(data, test_fraction=0.25, seed=3)
    e = em.error
    assert e is not None
    print(
        f"   emulator: {data.n} FE points ({data.seconds / data.n * 1e3:.0f} ms each), "
        f"{em.train_index.size} fitted, "
        f"held-out {e.n_test}: objective rel. error median {e.objective_median:.3f}, "
        f"p90 {e.objective_p90:.3f}, max {e.objective_max:.3f}; dominant frequency median "
        f"{e.dominant_hz_median:.4f}, p90 {e.dominant_hz_p90:.3f}; softest direction "
        f"right in {e.argmin_agreement:.0%}"
    )
    x = data.poses[:1] * (1 + 1e-6)
    t_q = best_time(lambda: em.predict(x), repeat=200)
    t_fe = best_time(lambda: pose_stiffness(model, x[0], n_modes=20), repeat=5)
    ok &= report("emulator query (one pose)", t_q, t_fe, "FE evaluation of the pose", goal_s=1e-3)

    rng = np.random.default_rng(0)
    c = data.centre
    poses = c + np.column_stack(
        [np.linspace(-0.008, 0.008, 8), 0.004 * np.sin(np.linspace(0, 3, 8)), np.zeros(8),
         np.deg2rad(rng.uniform(-5, 5, 8)), np.deg2rad(rng.uniform(-5, 5, 8)), np.zeros(8)]
    )  # fmt: skip
    g = np.deg2rad(np.linspace(-20, 20, 9))
    step = math.radians(10.0)
    fe_path = roll_path(model, poses, roll_grid=g, max_roll_step=step, n_modes=20)
    t_fe_path = best_time(
        lambda: roll_path(model, poses, roll_grid=g, max_roll_step=step, n_modes=20), repeat=1
    )
    sur = roll_path(model, poses, roll_grid=g, max_roll_step=step, surrogate=em, n_modes=20)
    t_sur = best_time(
        lambda: roll_path(
            model, poses, roll_grid=g, max_roll_step=step, surrogate=em, check_with_fe=False
        ),
        repeat=3,
    )
    assert sur.fe_objective is not None
    print(
        f"   tool path 8 points x 9 rolls: FE bottleneck {fe_path.bottleneck:.4g} N/m; "
        f"emulator's rolls give {float(np.min(sur.fe_objective)):.4g} N/m by FE "
        f"({float(np.min(sur.fe_objective)) / fe_path.bottleneck:.3f} of the FE optimum); "
        f"rolls equal at {int(np.sum(sur.rolls == fe_path.rolls))} of 8 points"
    )
    report("path optimiser with the emulator", t_sur, t_fe_path, "with FE evaluations")

    det, sim = load_model("prototype3"), load_model("prototype3_simplified")
    res = compare_fidelities(det, sim)
    t_det = best_time(lambda: compare_fidelities(det, det, n_modes=30), repeat=2) / 2
    t_sim = best_time(lambda: compare_fidelities(sim, sim, n_modes=30), repeat=2) / 2
    rho = ", ".join(f"{d} {v:.3f}" for d, v in zip("xyz", res.spearman, strict=True))
    print(
        f"   Fig. 3.16: Spearman of the 8 configurations' peaks, detailed vs simplified: {rho}; "
        f"{res.n_dof_detailed} vs {res.n_dof_simplified} dof"
    )
    report("simplified prototype III, 8 configurations", t_sim, t_det, "detailed prototype III")
    return ok


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
