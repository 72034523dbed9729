"""The lowest critical depth of a lobe diagram is located between the speeds, not read off
the speed grid (issue 15's rule for every reported minimum, applied to the lobes).

Reference: the same method evaluated on a grid 40 times finer over the same range (an
independent sampling of the same function): the refined minimum must lie at or below the
dense grid's minimum (a grid can only overestimate a minimum) and within 0.1 % of it.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.analysis.chatter import (
    milling_from_model,
    refine_lobe_minimum,
    stability_lobes,
)
from flexpkm.errors import InputError
from flexpkm.models import load_model

COARSE, FINE = 40, 1600


@pytest.fixture(scope="module")
def benchmark() -> tuple[object, object]:
    """The 1-DOF benchmark of Insperger and Stepan at a/D = 0.5 (flip and Hopf lobes)."""
    model = load_model("milling_1dof", ["cutting.radial_immersion=0.5"], kind="milling")
    return milling_from_model(model)


@pytest.mark.parametrize("method", ["zoa", "sdm"])
def test_refined_minimum_against_a_40_times_finer_grid(
    benchmark: tuple[object, object], method: str
) -> None:
    process, system = benchmark
    lo, hi = 8000.0, 20000.0
    coarse = stability_lobes(system, process, np.linspace(lo, hi, COARSE), method=method)
    grid_only = stability_lobes(
        system, process, np.linspace(lo, hi, COARSE), method=method, refine_min=False
    )
    fine = stability_lobes(
        system, process, np.linspace(lo, hi, FINE), method=method, refine_min=False
    )
    ref = fine.min_critical_depth
    got = coarse.min_critical_depth
    assert coarse.refined_minimum is not None and grid_only.refined_minimum is None
    assert got <= ref * (1 + 1e-9), (got, ref)
    assert got >= ref * (1 - 1e-3), (got, ref)
    # the coarse grid alone overestimates it: the refinement is what gets there
    assert grid_only.min_critical_depth > ref * (1 + 1e-3)
    # the speed and kind belong to the located point
    again = stability_lobes(system, process, [coarse.rpm_of_min], method=method, refine_min=False)
    assert again.critical_depth[0] == pytest.approx(got, rel=1e-12)
    assert again.kind[0] == coarse.kind_of_min
    assert lo <= coarse.rpm_of_min <= hi


def test_refinement_keeps_the_diagram_and_never_raises_the_minimum(
    benchmark: tuple[object, object],
) -> None:
    process, system = benchmark
    rpm = np.linspace(8000.0, 20000.0, 30)
    base = stability_lobes(system, process, rpm, method="zoa", refine_min=False)
    ref = refine_lobe_minimum(system, process, base)
    np.testing.assert_array_equal(ref.critical_depth, base.critical_depth)
    np.testing.assert_array_equal(ref.rpm, base.rpm)
    assert ref.min_critical_depth <= base.min_critical_depth
    assert ref.to_dict()["min_refined_between_speeds"] is True
    assert base.to_dict()["min_refined_between_speeds"] is False
    with pytest.raises(InputError, match="max_minima"):
        refine_lobe_minimum(system, process, base, max_minima=0)
