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
    # its largest magnitude along the beam
    ref = np.array(case["shapes_at_nodes"])
    got = modes.derivatives(beam.x_nodes)
    scale = np.max(np.abs(ref), axis=1, keepdims=True)
    np.testing.assert_allclose(got / scale, ref / scale, rtol=0.0, atol=1e-6)
