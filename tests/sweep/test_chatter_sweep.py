"""A chatter map of the workspace is a sweep: each point equals
``analysis.chatter.configuration_stability`` at that pose alone (issue 14 item 3)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexpkm.analysis.chatter import configuration_stability, process_from_model
from flexpkm.errors import InputError
from flexpkm.models import load_model
from flexpkm.sweep import (
    STATUS,
    ChatterStability,
    PoseList,
    Serial,
    SweepSpec,
    evaluate_point,
    open_sweep,
    run_sweep,
)

CODE = {v: k for k, v in STATUS.items()}
RPM = tuple(np.linspace(6000.0, 12000.0, 12))


@pytest.fixture(scope="module")
def analysis() -> ChatterStability:
    process = process_from_model(load_model("milling_pkm"))
    return ChatterStability(process, RPM, n_modes=8)


def test_a_point_equals_the_single_configuration(analysis: ChatterStability) -> None:
    model = load_model("prototype3")
    pose = np.array([0.01, -0.005, 0.30, 0.0, 0.0, np.deg2rad(10.0)])
    spec = SweepSpec(model, PoseList(pose[None, :]), analysis=analysis)
    res = evaluate_point(spec, (0,))
    assert res.status == 0, res.message
    alone = configuration_stability(
        model, pose=pose, process=analysis.process, rpm=np.asarray(RPM), n_modes=8
    )
    assert res.values["min_critical_depth"] == alone.min_critical_depth
    assert res.values["rpm_of_min"] == alone.rpm_of_min
    np.testing.assert_array_equal(res.values["critical_depth"], alone.lobes.critical_depth)
    # located between the speeds: at or below the lowest speed's depth
    assert alone.min_critical_depth == alone.lobes.min_critical_depth
    assert alone.min_critical_depth <= alone.lobes.critical_depth.min()


def test_a_stored_map_flags_the_unreachable(tmp_path: Path, analysis: ChatterStability) -> None:
    poses = np.array([[0.0, 0.0, 0.30, 0.0, 0.0, 0.0], [0.0, 0.0, 0.9, 0.0, 0.0, 0.0]])
    spec = SweepSpec(load_model("prototype3"), PoseList(poses), analysis=analysis)
    run_sweep(spec, tmp_path / "chatter.zarr", engine=Serial())
    ds = open_sweep(tmp_path / "chatter.zarr")
    status = np.asarray(ds["status"].values)
    assert status.tolist() == [0, CODE["outside_workspace"]]
    depth = np.asarray(ds["min_critical_depth"].values)
    assert depth[0] > 0 and np.isnan(depth[1])
    assert ds["critical_depth"].dims[-1] == "rpm" and ds["min_critical_depth"].attrs["units"] == "m"


def test_bad_settings_are_named() -> None:
    process = process_from_model(load_model("milling_pkm"))
    with pytest.raises(InputError, match="rpm"):
        ChatterStability(process, (2000.0, 1000.0))
    with pytest.raises(InputError, match="process"):
        ChatterStability("cut", RPM)  # type: ignore[arg-type]
