"""The solver reproduces stored results of hard beams (regression guard for speed work).

Reference: ``tests/reference/beams_solver_reference.json``, written by
``tests/reference/beams_solver_reference.py`` with the solver at commit b922edd (before the
multi-segment speed-up): smart-link beams, a 20-mode cantilever, near-coincident pairs,
tiny segments, huge end masses, tiny springs and random stepped beams.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flexpkm.beams import Beam, EndCondition, Segment, solve_modes

_REF = Path(__file__).parents[1] / "reference" / "beams_solver_reference.json"
_CASES: list[dict[str, Any]] = json.loads(_REF.read_text())["cases"]


def _end(v: list[float | str]) -> EndCondition:
    return EndCondition(*(math.inf if x == "inf" else float(x) for x in v))


@pytest.mark.parametrize("case", _CASES, ids=[c["name"] for c in _CASES])
def test_roots_identical_to_stored_reference(case: dict[str, Any]) -> None:
    beam = Beam(
        tuple(Segment(*s) for s in case["segments"]), _end(case["left"]), _end(case["right"])
    )
    modes = solve_modes(beam, case["n_modes"])
    assert modes.rigid_modes == case["rigid_modes"]
    np.testing.assert_allclose(modes.omega, case["omega"], rtol=1e-12, atol=0.0)
    # shapes at the segment boundaries (value and three derivatives), each relative to
    # its largest magnitude along the beam.  Modes of a near-coincident pair (relative gap
    # < 1e-6) are left out: their shapes are fixed only to ~ rounding / gap (a 1e-13 split
    # mixes them at ~1e-3 under a 1e-16 change of the root); test_solver checks their
    # orthonormality instead.  Shapes near a very soft segment are fixed only to ~ rounding
    # x stiffness contrast (a 1e-10 EI ratio moves w''' at its end by 1e-5 under a 1e-15
    # change of the root), hence the tolerance max(1e-6, 1e-14 EI_max / EI_min).
    w = np.array(case["omega"])
    gap = np.full(w.size, np.inf)
    if w.size > 1:
        rel = np.diff(w) / w[:-1]
        gap[:-1] = rel
        gap[1:] = np.minimum(gap[1:], rel)
    # Near-rigid modes (whole-beam beta L < 1e-2, tiny end springs) are left out too:
    # there the coefficient matrix has two singular values ~ (beta L)^4, below rounding,
    # so their shapes are a rounding-level mix of the two rigid motions (known gap: not
    # orthonormal at k = 1e-40 either before or after the speed work).
    seg = case["segments"]
    q = max((s[2] / s[1]) ** 0.25 for s in seg)
    keep = (gap > 1e-6) & (np.sqrt(w) * q * sum(s[0] for s in seg) > 1e-2)
    ref = np.array(case["shapes_at_nodes"])[:, :, keep]
    got = modes.derivatives(beam.x_nodes)[:, :, keep]
    # (derivative d at least in units of max|phi| / L^d: the curvature and shear of a
    # near-rigid mode on tiny springs are ~1e-20 of that, pure rounding)
    scale = np.max(np.abs(ref), axis=1, keepdims=True)
    unit = np.max(scale[0:1], axis=0, keepdims=True) / beam.length ** np.arange(4)[:, None, None]
    scale = np.maximum(scale, unit)
    ei = [s[1] for s in seg]
    tol = max(1e-6, 1e-14 * max(ei) / min(ei))
    np.testing.assert_allclose(got / scale, ref / scale, rtol=0.0, atol=tol)


def test_fast_coefficient_matrix_equals_reference_implementation() -> None:
    # The precomputed-index evaluator used in root polishing builds the same matrix as the
    # plain per-segment loop (to rounding), for random beams, ends and frequencies.
    from flexpkm.beams.solver import (
        _BeamData,
        _coefficient_matrix,
        _coefficient_matrix_fast,
        _kinds_at,
    )

    rng = np.random.default_rng(11)
    for _ in range(40):
        ns = int(rng.integers(1, 9))
        segs = tuple(
            Segment(*rng.uniform(0.01, 1.0, 1), *rng.uniform(0.2, 5.0, 2)) for _ in range(ns)
        )
        ends = [
            EndCondition(
                *(float(rng.choice([0.0, math.inf, rng.uniform(0.1, 10.0)])) for _ in range(2)),
                *rng.uniform(0.0, 1.0, 2),
            )
            for _ in range(2)
        ]
        beam = Beam(segs, *ends)
        data = _BeamData(beam)
        for w in rng.uniform(0.01, 5000.0, 10):
            kinds = _kinds_at(beam, float(w))
            ref = _coefficient_matrix(beam, float(w), kinds)
            got = _coefficient_matrix_fast(data, float(w), kinds)
            np.testing.assert_allclose(got, ref, rtol=1e-14, atol=1e-14 * np.max(np.abs(ref)))


def test_batched_count_equals_count_below() -> None:
    # The batched Wittrick-Williams count used for bisection and for the root checks is
    # count_below at every frequency: random beams and ends, frequencies from far below
    # the first mode (extended-precision branch) to high modes (pole-subdivision branch),
    # and a high-contrast beam (extended precision throughout).
    from flexpkm.beams import count_below
    from flexpkm.beams.solver import _BeamData, _count_many

    rng = np.random.default_rng(5)
    beams = [
        Beam(
            (Segment(0.5, 1.0, 1.0), Segment(1e-6, 1e12, 1.0), Segment(0.5, 1.0, 1.0)),
            EndCondition.pinned(),
            EndCondition.free(),
        )
    ]
    for _ in range(25):
        ns = int(rng.integers(1, 8))
        segs = tuple(
            Segment(*rng.uniform(0.05, 1.0, 1), *rng.uniform(0.2, 5.0, 2)) for _ in range(ns)
        )
        ends = [
            EndCondition(
                *(float(rng.choice([0.0, math.inf, rng.uniform(0.1, 10.0)])) for _ in range(2)),
                *rng.uniform(0.0, 1.0, 2),
            )
            for _ in range(2)
        ]
        beams.append(Beam(segs, *ends))
    for beam in beams:
        w = np.concatenate((rng.uniform(1e-3, 5000.0, 20), np.geomspace(1e-7, 1e5, 20)))
        ref = [count_below(beam, float(v)) for v in w]
        assert _count_many(_BeamData(beam), w).tolist() == ref


def test_vectorised_shapes_equal_per_mode_basis_evaluation() -> None:
    # BeamModes.derivatives (vectorised over modes) equals the per-segment, per-mode sum
    # of the basis functions of _special.basis (to rounding), at random points, on the
    # smart link (Krylov and exponential bases both in use at 10 modes).
    from flexpkm.beams._special import basis
    from flexpkm.models import load_model
    from flexpkm.piezo.smartlink import smartlink_beam

    beam = smartlink_beam(load_model("smartlink"))
    modes = solve_modes(beam, 10)
    kinds = {kd for row in modes._kinds for kd in row}
    assert kinds == {"krylov", "exp"}
    x = np.concatenate((np.random.default_rng(3).uniform(0.0, beam.length, 50), beam.x_nodes))
    got = modes.derivatives(x)
    xn = beam.x_nodes
    idx = np.clip(np.searchsorted(xn, x, side="right") - 1, 0, beam.n_segments - 1)
    ref = np.zeros_like(got)
    for p, (xp, s) in enumerate(zip(x, idx, strict=True)):
        for k in range(modes.n_modes):
            b = modes._beta[k, s]
            B = basis(modes._kinds[k][s], np.array([b * (xp - xn[s])]), b * beam.segments[s].length)
            ref[:, p, k] = np.einsum("j,djn->dn", modes._coef[k, s], B)[:, 0] * b ** np.arange(4)
    scale = np.max(np.abs(ref), axis=1, keepdims=True)
    np.testing.assert_allclose(got / scale, ref / scale, rtol=0.0, atol=1e-13)


def test_batched_null_vectors_equal_single() -> None:
    # the stacked equilibrated-SVD null vectors equal the one-matrix version (up to sign)
    from flexpkm.beams.solver import (
        _BeamData,
        _coefficient_matrices,
        _kinds_at,
        _null_vector,
        _null_vectors,
    )
    from flexpkm.models import load_model
    from flexpkm.piezo.smartlink import smartlink_beam

    beam = smartlink_beam(load_model("smartlink"))
    w = solve_modes(beam, 10).omega
    kry = np.array([[kd == "krylov" for kd in _kinds_at(beam, float(v))] for v in w])
    A = _coefficient_matrices(_BeamData(beam), w, kry)
    got = _null_vectors(A)
    for i in range(w.size):
        ref = _null_vector(A[i])
        np.testing.assert_allclose(got[i] * np.sign(got[i] @ ref), ref, atol=1e-12)
