"""A sweep store as the stiffness emulator's training data (``sweep surrogate --from-sweep``)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from flexpkm.analysis.emulator import N_MODES_EMULATED
from flexpkm.analysis.redundancy import pose_stiffness
from flexpkm.errors import InputError
from flexpkm.sweep import (
    STATUS,
    Axis,
    PoseGrid,
    Serial,
    SweepSpec,
    open_sweep,
    run_sweep,
    training_set_from_sweep,
)
from tests.sweep._helpers import ANALYSIS, small_spec

OK = next(k for k, v in STATUS.items() if v == "ok")


@pytest.fixture(scope="module")
def joint_sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """q1 x theta1 of prototype III, q1 running past its limit (infeasible points)."""
    out = tmp_path_factory.mktemp("training") / "j.zarr"
    run_sweep(small_spec(4, 2, q_hi=0.06), out, engine=Serial())
    return out


def test_feasible_points_become_the_training_set(joint_sweep: Path) -> None:
    ds = open_sweep(joint_sweep)
    ok = np.asarray(ds["status"].values) == OK
    assert 0 < ok.sum() < ok.size  # the fixture has infeasible points to leave out
    ts = training_set_from_sweep(joint_sweep)
    assert ts.model == "prototype3"
    assert ts.n == int(ok.sum())
    np.testing.assert_array_equal(ts.poses, np.asarray(ds["pose"].values)[ok])
    np.testing.assert_array_equal(ts.k_min, np.asarray(ds["min_dynamic_stiffness"].values)[ok])
    np.testing.assert_array_equal(ts.peak_hz, np.asarray(ds["dominant_frequency"].values)[ok])
    modes = np.asarray(ds["natural_frequency"].values)[ok][:, :N_MODES_EMULATED]
    np.testing.assert_array_equal(ts.modes_hz, modes)
    # the box spans the points; the band is the sweep's [fmax / n_freq, fmax]
    np.testing.assert_allclose(ts.centre - ts.half_ranges, ts.poses.min(axis=0))
    np.testing.assert_allclose(ts.centre + ts.half_ranges, ts.poses.max(axis=0))
    fmax, nf = ANALYSIS.fmax_hz, ANALYSIS.n_freq
    assert ts.band == pytest.approx((2 * math.pi * fmax / nf, 2 * math.pi * fmax))
    assert math.isnan(ts.seconds)
    # each peak is carried by the natural frequency nearest it
    for i in range(ts.n):
        for d in range(3):
            j = ts.peak_mode[i, d]
            assert np.all(
                np.abs(ts.modes_hz[i] - ts.peak_hz[i, d])
                >= abs(ts.modes_hz[i, j] - ts.peak_hz[i, d])
            )


def test_sweep_data_are_the_emulator_samplers_quantity(joint_sweep: Path) -> None:
    """The sweep's k_min (modal FRF with the truncated modes' residual compliance R) and
    ``pose_stiffness``'s (the emulator sampler's: the same modes and band, no R) differ by
    the residual term alone: ``|max|H + R| - max|H|| <= |R_dd|`` (triangle inequality of
    the sup norm; R is real and constant in frequency), i.e.
    ``|1/k_sweep - 1/k_pose| <= |R_dd|`` per direction."""
    from flexpkm.analysis.modal import modal_analysis
    from flexpkm.fem import assemble
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.kinematics import resolve_configuration
    from flexpkm.models import load_model

    ts = training_set_from_sweep(joint_sweep)
    model = load_model("prototype3")
    for i in range(ts.n):
        ref = pose_stiffness(model, ts.poses[i], band=ts.band, n_modes=ANALYSIS.n_modes)
        fe = assemble(machine_frame(model, resolve_configuration(model, pose=ts.poses[i])).frame)
        modes = modal_analysis(fe, ANALYSIS.n_modes)
        C = np.asarray(fe.point_matrix("tcp") @ modes.shapes)[:3]
        r_dd = np.diag(fe.static_compliance("tcp", dofs=3)) - (C**2 / modes.omega**2).sum(1)
        gap = np.abs(1.0 / ts.k_min[i] - 1.0 / np.asarray(ref.k_min))
        assert np.all(gap <= np.abs(r_dd) * (1 + 1e-6) + 1e-6 / np.asarray(ref.k_min)), i


def test_sweeps_the_emulator_cannot_learn_are_refused(tmp_path: Path) -> None:
    base = small_spec(2, 2)
    with_params = SweepSpec(
        base.model, base.configurations, (Axis("link.outer_diameter", [0.02, 0.022]),), ANALYSIS
    )
    run_sweep(with_params, tmp_path / "p.zarr", engine=Serial())
    with pytest.raises(InputError, match="parameter axes"):
        training_set_from_sweep(tmp_path / "p.zarr")
    tiny = SweepSpec(base.model, PoseGrid((Axis("x", [0.0, 0.01], "m"),)), analysis=ANALYSIS)
    run_sweep(tiny, tmp_path / "t.zarr", engine=Serial())
    with pytest.raises(InputError, match="at least 4"):
        training_set_from_sweep(tmp_path / "t.zarr")
    with pytest.raises(InputError, match="not a flexpkm sweep store"):
        training_set_from_sweep(tmp_path)
    from flexpkm.analysis.chatter import process_from_model
    from flexpkm.models import load_model
    from flexpkm.sweep import ChatterStability

    cut = process_from_model(load_model("milling_pkm", kind="milling"))
    chatter = SweepSpec(
        base.model,
        PoseGrid((Axis("x", [0.0, 0.01], "m"),)),
        analysis=ChatterStability(cut, (4000.0, 6000.0, 8000.0), n_modes=4),
    )
    run_sweep(chatter, tmp_path / "c.zarr", engine=Serial())
    with pytest.raises(InputError, match="analysis is 'chatter_stability'"):
        training_set_from_sweep(tmp_path / "c.zarr")


def test_cli_sweep_surrogate_from_a_sweep(joint_sweep: Path, tmp_path: Path) -> None:
    pytest.importorskip("sklearn")
    from typer.testing import CliRunner

    from flexpkm.cli import app

    runner = CliRunner()
    em = tmp_path / "em.npz"
    res = runner.invoke(
        app,
        ["sweep", "surrogate", "--from-sweep", str(joint_sweep), "--out", str(em), "--json"],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["n_data"] == training_set_from_sweep(joint_sweep).n
    assert doc["fe_time_per_point_s"] is None
    assert doc["from_sweep"] == str(joint_sweep)
    assert em.exists()
    # the tool-path optimiser of the same group uses it (two of the sweep's own poses)
    ts = training_set_from_sweep(joint_sweep)
    csv = tmp_path / "tool.csv"
    rows = [f"{p[0]},{p[1]},{p[2]},{np.rad2deg(p[3])},{np.rad2deg(p[4])}" for p in ts.poses[:2]]
    csv.write_text("x,y,z,a_deg,b_deg\n" + "\n".join(rows) + "\n")
    res = runner.invoke(
        app,
        ["sweep", "path", "--path", str(csv), "--surrogate", str(em), "--roll", "-5:5:3", "--json"],
    )
    assert res.exit_code == 0, res.output
    path_doc = json.loads(res.stdout)
    # rolls outside the box the sweep spans are evaluated by the FE model, and said so
    assert path_doc["source"].startswith("gp-emulator(prototype3)")
    # options that the sweep already fixes are refused, naming the option
    for extra in (["--n", "50"], ["--modes", "6"], ["--fmax-hz", "500"]):
        bad = runner.invoke(app, ["sweep", "surrogate", "--from-sweep", str(joint_sweep), *extra])
        assert bad.exit_code == 2
        assert extra[0] in bad.output and "not used with --from-sweep" in bad.output
    bad = runner.invoke(
        app, ["sweep", "surrogate", "--from-sweep", str(joint_sweep), "--model", "mmt"]
    )
    assert bad.exit_code == 2 and "is of 'prototype3'" in bad.output
