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


def _random_beams(seed: int, n: int, min_length: float) -> list[Beam]:
    rng = np.random.default_rng(seed)
    beams = []
    for _ in range(n):
        ns = int(rng.integers(1, 8))
        segs = tuple(
            Segment(*rng.uniform(min_length, 1.0, 1), *rng.uniform(0.2, 5.0, 2)) for _ in range(ns)
        )
        ends = [
            EndCondition(
                *(float(rng.choice([0.0, math.inf, rng.uniform(0.1, 10.0)])) for _ in range(2)),
                *rng.uniform(0.0, 1.0, 2),
            )
            for _ in range(2)
        ]
        beams.append(Beam(segs, *ends))
    return beams


def test_roots_and_shapes_equal_the_loop_reference_solver() -> None:
    # The batched solver (index-array matrices, batched counts, all roots refined at once,
    # stacked null vectors) gives the roots of the plain per-root loop of
    # tests/reference/beams_loop_solver.py (its own count bisection, brentq on the
    # per-segment matrix, one equilibrated SVD per root), and the same shapes at the segment
    # boundaries up to the mass normalisation; random beams and ends, and the smart link
    # (both bases in use at 10 modes).
    from flexpkm.models import load_model
    from flexpkm.piezo.smartlink import smartlink_beam
    from tests.reference.beams_loop_solver import (
        isolating_brackets,
        krylov_mask,
        loop_roots,
        node_values,
    )

    beams = [*_random_beams(11, 12, 0.05), smartlink_beam(load_model("smartlink"))]
    for beam in beams:
        modes = solve_modes(beam, 8)
        brackets = isolating_brackets(beam, 8, modes.rigid_modes)
        np.testing.assert_allclose(modes.omega, loop_roots(beam, brackets), rtol=1e-13)
        got = modes.derivatives(beam.x_nodes)  # (4, n_nodes, n_modes)
        for k, (w, (_, hi, _)) in enumerate(zip(modes.omega, brackets, strict=True)):
            ref = node_values(beam, float(w), krylov_mask(beam, hi))
            alpha = np.sum(ref * got[:, :, k]) / np.sum(ref * ref)
            scale = np.max(np.abs(got[:, :, k]), axis=1, keepdims=True)
            np.testing.assert_allclose(got[:, :, k] / scale, alpha * ref / scale, atol=1e-9)


@pytest.mark.slow
def test_count_equals_the_extended_precision_reference() -> None:
    # count_below (double precision, with pole subdivision, or extended precision for the
    # high-contrast beam and far below the first mode) equals the plain extended-precision
    # count of tests/reference/beams_loop_solver.py, from far below the first mode to high
    # modes, and at the first two clamped-clamped frequencies of every segment (poles of
    # its dynamic stiffness: beta L = 4.730040745, 7.853204624, Blevins 1979 Table 8-1).
    from flexpkm.beams import count_below
    from tests.reference.beams_loop_solver import count_below_mp

    stiff = Beam(
        (Segment(0.5, 1.0, 1.0), Segment(1e-6, 1e12, 1.0), Segment(0.5, 1.0, 1.0)),
        EndCondition.pinned(),
        EndCondition.free(),
    )
    rng = np.random.default_rng(5)
    for beam in [stiff, *_random_beams(5, 12, 0.05)]:
        poles = [
            (lam / seg.length) ** 2 * math.sqrt(seg.EI / seg.mass_per_length)
            for seg in beam.segments
            for lam in (4.730040745, 7.853204624)
        ]
        w = np.concatenate((rng.uniform(1e-3, 5000.0, 12), np.geomspace(1e-7, 1e5, 12), poles))
        for v in w:
            assert count_below(beam, float(v)) == count_below_mp(beam, float(v)), (beam, v)


def test_shapes_satisfy_the_beam_equation_on_every_segment() -> None:
    # The evaluated shapes are consistent derivatives of one another and solve
    # EI phi'''' = omega^2 m phi on every segment: by Gauss quadrature,
    # phi^(d)(b) - phi^(d)(a) = int_a^b phi^(d+1) (d = 0, 1, 2) and
    # phi'''(b) - phi'''(a) = beta^4 int_a^b phi.  On the smart link at 10 modes both the
    # Krylov (beta L_s <= 4) and the exponential bases are in use.
    from flexpkm.models import load_model
    from flexpkm.piezo.smartlink import smartlink_beam

    beam = smartlink_beam(load_model("smartlink"))
    modes = solve_modes(beam, 10)
    lam = np.array([np.sqrt(modes.omega) * (s.mass_per_length / s.EI) ** 0.25 * s.length
                    for s in beam.segments])  # fmt: skip
    assert np.any(lam <= 4.0) and np.any(lam > 4.0)
    xg, wg = np.polynomial.legendre.leggauss(40)
    xn = beam.x_nodes
    for s, seg in enumerate(beam.segments):
        a, b = xn[s], xn[s + 1]
        x = a + (xg + 1.0) * 0.5 * (b - a)
        D = modes.derivatives(x)  # (4, n_gauss, n_modes)
        ends = modes.derivatives(np.array([a, np.nextafter(b, a)]))
        beta4 = modes.omega**2 * seg.mass_per_length / seg.EI
        integrand = np.concatenate((D[1:], beta4[None, None, :] * D[:1]))
        integral = 0.5 * (b - a) * np.einsum("g,dgm->dm", wg, integrand)
        jump = ends[:, 1] - ends[:, 0]
        scale = np.max(np.abs(D), axis=1)
        np.testing.assert_allclose(jump / scale, integral / scale, atol=1e-10, rtol=0)
