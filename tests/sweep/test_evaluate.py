"""A sweep point is what ``flexpkm frf`` gives for that configuration alone; infeasible
points get a reason code."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flexpkm.errors import ConfigurationError, ConvergenceError, ModelFileError, RootCountError
from flexpkm.models import load_model
from flexpkm.sweep import (
    STATUS,
    Axis,
    PoseList,
    SweepSpec,
    compute_block,
    evaluate_point,
    infeasibility_reason,
)
from flexpkm.sweep.evaluate import Block
from tests.cli_helpers import run_cli
from tests.sweep._helpers import ANALYSIS, small_spec

CODE = {v: k for k, v in STATUS.items()}


def _frf_cli(*args: str) -> dict:  # type: ignore[type-arg]
    res = run_cli(
        "frf", "--model", "prototype3", "--modes", "8", "--n-freq", "100", *args, "--json"
    )
    assert res.exit_code == 0, res.stderr
    out: dict = json.loads(res.stdout)  # type: ignore[type-arg]
    return out


def _compare_with_cli(values: dict[str, np.ndarray], cli: dict) -> None:  # type: ignore[type-arg]
    """The sweep's numbers against ``flexpkm frf --json`` (bit for bit: the same calls)."""
    kmin = [cli["min_dynamic_stiffness_N_per_m"][d] for d in "xyz"]
    np.testing.assert_array_equal(values["min_dynamic_stiffness"], kmin)
    np.testing.assert_array_equal(values["natural_frequency"], cli["natural_freq_hz"][:8])
    for j, d in enumerate("xyz"):
        h = np.abs(
            np.asarray(cli["receptance_m_per_N"][d + d]["re"])
            + 1j * np.asarray(cli["receptance_m_per_N"][d + d]["im"])
        )
        # the highest peak, located between the grid points (issue 15 item 5)
        top = cli["compliance_peaks"][d][0]
        assert values["dominant_frequency"][j] == top["freq_hz"]
        assert values["peak_compliance"][j] == top["receptance_abs_m_per_N"]
        assert values["min_dynamic_stiffness"][j] == pytest.approx(
            1.0 / top["receptance_abs_m_per_N"], rel=1e-12
        )
        assert h.max() <= top["receptance_abs_m_per_N"] * (1 + 1e-12)  # no grid point above it


def test_joint_point_equals_flexpkm_frf_alone() -> None:
    spec = small_spec()
    res = evaluate_point(spec, (1, 2))  # q1 = 0.015 m, theta1 = +10 deg
    assert res.status == 0
    joints = spec.point((1, 2)).joints
    assert joints is not None
    # the CLI's degrees give these very radians (theta1 = +10 deg, q1 = 0.015 m, home 0)
    q1 = repr(float(joints[1]))
    text = ["10", q1, "0", "0", "0", "0"]
    assert joints.tolist() == [np.deg2rad(10.0), float(q1), 0.0, 0.0, 0.0, 0.0]
    cli = _frf_cli("--joints", ",".join(text))
    _compare_with_cli(res.values, cli)
    assert cli["configuration"]["theta_deg"][0] == pytest.approx(10.0, abs=1e-9)


def test_pose_point_equals_flexpkm_frf_alone() -> None:
    pose_deg = [0.01, -0.005, 0.30, 3.0, 0.0, 10.0]
    pose = np.array(pose_deg[:3] + list(np.deg2rad(pose_deg[3:])))
    spec = SweepSpec(load_model("prototype3"), PoseList(pose[None, :]), analysis=ANALYSIS)
    res = evaluate_point(spec, (0,))
    assert res.status == 0
    np.testing.assert_array_equal(res.values["pose"], pose)
    _compare_with_cli(res.values, _frf_cli("--pose", ",".join(repr(v) for v in pose_deg)))


def test_infeasible_points_are_recorded_not_fatal() -> None:
    spec = small_spec(3, 2, q_hi=0.06)  # q1 = -0.02, 0.02, 0.06 m; the slide stops at 0.04 m
    out = compute_block(spec, Block((0, 0), (3, 2)))
    np.testing.assert_array_equal(out["status"][:2], 0)
    np.testing.assert_array_equal(out["status"][2], CODE["joint_limits"])
    assert np.all(np.isnan(out["min_dynamic_stiffness"][2]))
    assert np.all(np.isfinite(out["min_dynamic_stiffness"][:2]))
    assert out["min_dynamic_stiffness"].shape == (3, 2, 3)
    assert out["natural_frequency"].shape == (3, 2, 8)
    far = np.array([[0.0, 0.0, 0.9, 0.0, 0.0, 0.0]])  # 0.6 m above home: links too short
    spec2 = SweepSpec(load_model("prototype3"), PoseList(far), analysis=ANALYSIS)
    res = evaluate_point(spec2, (0,))
    assert res.status == CODE["outside_workspace"]
    assert "unreachable" in res.message
    assert np.all(np.isnan(res.values["pose"]))


def test_invalid_parameter_combination_is_recorded() -> None:
    base = small_spec(1, 1)
    # each value is valid with the model's other diameter (20 mm outside, 14 mm inside) ...
    spec = SweepSpec(
        base.model,
        base.configurations,
        (Axis("link.outer_diameter", [0.020, 0.016]), Axis("link.inner_diameter", [0.014, 0.018])),
        base.analysis,
    )
    # ... but an 18 mm bore in a 16 mm tube is not
    assert evaluate_point(spec, (1, 1, 0, 0)).status == CODE["invalid_model"]
    assert evaluate_point(spec, (1, 0, 0, 0)).status == 0


@pytest.mark.parametrize(
    ("exc", "reason"),
    [
        (ConfigurationError("chain 1 joint 'q' = 0.05 m is outside its range"), "joint_limits"),
        (ConfigurationError("chain 2: serial singularity at this pose"), "singular"),
        (ConfigurationError("forward kinematics: singular loop-closure Jacobian"), "singular"),
        (ConfigurationError("chain 1: pose unreachable (link length ...)"), "outside_workspace"),
        (
            ConfigurationError("chain 1: revolute height lies outside its column"),
            "outside_workspace",
        ),
        (ConvergenceError("forward kinematics did not converge"), "no_convergence"),
        (ModelFileError("link.inner_diameter must be < outer"), "invalid_model"),
    ],
)
def test_reason_codes(exc: Exception, reason: str) -> None:
    assert STATUS[infeasibility_reason(exc)] == reason


def test_failed_analysis_is_recorded(monkeypatch: pytest.MonkeyPatch) -> None:
    """An analysis that raises a flexpkm error (e.g. a missed mode) marks the point only."""
    import flexpkm.analysis.modal as modal

    def fail(*args: object, **kwargs: object) -> None:
        raise RootCountError("injected: the Sturm count disagrees")

    monkeypatch.setattr(modal, "modal_analysis", fail)
    res = evaluate_point(small_spec(), (0, 0))
    assert STATUS[res.status] == "analysis_failed"
    assert "injected" in res.message
    assert np.all(np.isfinite(res.values["joints"]))  # the configuration itself was solved
