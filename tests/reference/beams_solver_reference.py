"""Generate ``beams_solver_reference.json``: roots of hard beams from the solver as it was.

Run once with the solver at commit b922edd (before the speed work on ``solve_modes``):
``.venv/bin/python tests/reference/beams_solver_reference.py``.  The JSON stores every beam
(segments and ends) and its flexible natural frequencies, rigid-mode count and mode-shape
values at the segment boundaries; ``tests/beams/test_solver_reference.py`` re-solves them and
requires identical roots to 1e-12 relative, so a faster solver cannot change a result.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from flexpkm.beams import Beam, EndCondition, Segment, solve_modes

OUT = Path(__file__).with_name("beams_solver_reference.json")


def _f(v: float) -> float | str:
    return "inf" if math.isinf(v) else float(v)


def _end(e: EndCondition) -> list[float | str]:
    return [
        _f(e.translational_stiffness),
        _f(e.rotational_stiffness),
        _f(e.mass),
        _f(e.rotary_inertia),
    ]


def cases() -> list[tuple[str, Beam, int]]:
    from flexpkm.models import load_model
    from flexpkm.piezo.smartlink import smartlink_beam

    E = EndCondition
    out: list[tuple[str, Beam, int]] = []
    mdl = load_model("smartlink")
    for s in (0.0, 1.0, 3.7, 10.0):
        out.append((f"smartlink tip_mass_scale={s}", smartlink_beam(mdl, tip_mass_scale=s), 10))
    out.append(("smartlink unmerged", smartlink_beam(mdl, merge=False), 10))
    out.append(("cantilever", Beam((Segment(1.0, 1.0, 1.0),), E.fixed(), E.free()), 20))
    mm = [20.5, 40.0, 0.5, 40.0, 0.5, 40.0, 20.5]
    out.append(
        (
            "stepped 0.5 mm gaps",
            Beam(
                tuple(
                    Segment(v * 1e-3, 2.0 if i % 2 == 0 else 3.1, 0.5 if i % 2 == 0 else 0.8)
                    for i, v in enumerate(mm)
                ),
                E.fixed(),
                E.with_mass(0.0132, 7.6e-7),
            ),
            10,
        )
    )
    for soft in (1e-7, 1e-10, 1e-13):
        segs = (Segment(1.0, 1.0, 1.0), Segment(0.01, soft, 1e-9), Segment(1.0, 1.0, 1.0))
        out.append((f"near-coincident soft={soft}", Beam(segs, E.fixed(), E.fixed()), 6))
    hard = [
        ([(0.5, 1.0, 1.0), (1e-6, 1e12, 1.0), (0.5, 1.0, 1.0)], (math.inf, 0, 0, 0), (0, 0, 0, 0)),
        ([(1.0, 1.0, 1.0), (0.3, 2.0, 3.0)], (0, 0, 1e8, 0), (0, 0, 1e8, 1.0)),
        ([(1.0, 1.0, 1.0), (0.5, 3.0, 2.0)], (math.inf, 1e8, 0, 0), (math.inf, 1e-3, 0, 0)),
    ]
    for i, (segs, left, right) in enumerate(hard):
        beam = Beam(tuple(Segment(*s) for s in segs), E(*left), E(*right))
        out.append((f"hard case {i}", beam, 10))
    for k in (1e-20, 1e-40):
        segs2 = (Segment(1.0, 1.0, 1.0), Segment(0.5, 2.0, 1.0))
        out.append((f"tiny springs k={k}", Beam(segs2, E(k, 0.0), E(k, 0.0)), 3))
    tip = E.with_mass(0.0132, 7.6e-7)
    for ls in (6e-7, 6e-8):
        segs3 = (Segment(0.05, 20.0, 0.5), Segment(0.06, 40.0, 1.2), Segment(ls, 20.0, 0.5),
                 Segment(0.05, 40.0, 1.2))  # fmt: skip
        out.append((f"tiny segment {ls}", Beam(segs3, E.fixed(), tip), 4))
    rng = np.random.default_rng(2026)
    for i in range(12):
        ns = int(rng.integers(1, 8))
        segs4 = tuple(
            Segment(*rng.uniform(0.05, 1.0, 1), *rng.uniform(0.2, 5.0, 2)) for _ in range(ns)
        )

        def rand_end() -> EndCondition:
            choice = rng.integers(0, 4)
            vals = [rng.choice([0.0, math.inf, float(rng.uniform(0.1, 100.0))]) for _ in range(2)]
            mj = [0.0, 0.0] if choice == 0 else list(rng.uniform(0.0, 1.0, 2))
            return E(float(vals[0]), float(vals[1]), float(mj[0]), float(mj[1]))

        out.append((f"random {i}", Beam(segs4, rand_end(), rand_end()), 12))
    return out


def main() -> None:
    records = []
    for name, beam, n in cases():
        modes = solve_modes(beam, n)
        shapes = modes.derivatives(beam.x_nodes)
        records.append(
            {
                "name": name,
                "segments": [[s.length, s.EI, s.mass_per_length] for s in beam.segments],
                "left": _end(beam.left),
                "right": _end(beam.right),
                "n_modes": n,
                "omega": modes.omega.tolist(),
                "rigid_modes": modes.rigid_modes,
                "shapes_at_nodes": shapes.tolist(),
            }
        )
    OUT.write_text(
        json.dumps(
            {
                "generated_by": "tests/reference/beams_solver_reference.py",
                "solver_commit": "b922edd",
                "cases": records,
            },
            indent=1,
        )
        + "\n"
    )
    print(f"wrote {len(records)} cases to {OUT}")


if __name__ == "__main__":
    main()
