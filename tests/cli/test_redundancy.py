"""CLI ``flexpkm redundancy`` (issue 12 items 5-8): JSON against the library, errors, files.

Each CLI number is checked against the library function that produces it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from flexpkm.analysis.machine import compare_architectures
from flexpkm.analysis.redundancy import roll_path, roll_study
from flexpkm.models import load_model
from tests.cli_helpers import run_cli


def test_roll_json_matches_library(tmp_path: Path) -> None:
    png = tmp_path / "roll.png"
    r = run_cli(
        "redundancy", "roll", "--pose", "0.005,0,0.30,5,0", "--roll", "-10:10:5",
        "--modes", "10", "--branches", "model", "--plot", str(png), "--json",
    )  # fmt: skip
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    ref = roll_study(
        load_model("prototype3"),
        [0.005, 0.0, 0.30, math.radians(5.0), 0.0, 0.0],
        rolls=np.deg2rad(np.linspace(-10, 10, 5)),
        branches="model",
        n_modes=10,
    )
    np.testing.assert_allclose(data["rolls_deg"], np.linspace(-10, 10, 5))
    got = data["branches"][0]["objective_N_per_m"]
    np.testing.assert_allclose(got, ref.objective[0], rtol=1e-12)
    assert data["best"]["objective_N_per_m"] == pytest.approx(ref.best.objective, rel=1e-12)  # type: ignore[union-attr]
    assert png.stat().st_size > 1000
    table = run_cli("redundancy", "roll", "--roll", "-5:5:3", "--modes", "8", "--branches", "model")
    assert table.exit_code == 0 and "stiffest: roll" in table.stdout


def test_path_csv_json_and_out(tmp_path: Path) -> None:
    csv = tmp_path / "path.csv"
    csv.write_text("# a short path\nx,y,z,a_deg,b_deg\n0.005,0,0.30,5,0\n0,0.004,0.30,0,3\n")
    out = tmp_path / "chosen.csv"
    r = run_cli(
        "redundancy", "path", "--path", str(csv), "--roll", "-10:10:3",
        "--max-roll-step-deg", "10", "--modes", "10", "--out", str(out), "--json",
    )  # fmt: skip
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    poses = np.array(
        [[0.005, 0, 0.30, math.radians(5), 0, 0], [0, 0.004, 0.30, 0, math.radians(3), 0]]
    )
    ref = roll_path(
        load_model("prototype3"),
        poses,
        roll_grid=np.deg2rad([-10.0, 0.0, 10.0]),
        max_roll_step=math.radians(10.0),
        n_modes=10,
    )
    np.testing.assert_allclose(data["rolls_deg"], np.rad2deg(ref.rolls))
    assert data["bottleneck_N_per_m"] == pytest.approx(ref.bottleneck, rel=1e-12)
    lines = out.read_text().splitlines()
    assert lines[0] == "x,y,z,a_deg,b_deg,c_deg" and len(lines) == 3
    assert float(lines[1].split(",")[5]) == pytest.approx(data["rolls_deg"][0])


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("", "is empty"),
        ("x,y,z\n0,0,0.3\n", "missing a_deg, b_deg"),
        ("x,y,z,a_deg,b_deg\n", "no poses"),
        ("x,y,z,a_deg,b_deg\n0,0,zero,0,0\n", "line 2: expected numbers"),
    ],
)
def test_path_bad_files(tmp_path: Path, content: str, message: str) -> None:
    csv = tmp_path / "p.csv"
    csv.write_text(content)
    r = run_cli("redundancy", "path", "--path", str(csv))
    assert r.exit_code == 2 and message in r.stderr and "Traceback" not in r.stderr
    assert r.stderr.count("\n") == 1


@pytest.mark.parametrize(
    "args",
    [
        ["roll", "--pose", "0,0,0.3"],
        ["roll", "--roll", "5:1:3"],
        ["roll", "--directions", "xq"],
        ["roll", "--branches", "some"],
        ["roll", "--fmax-hz", "0.5"],
        ["path", "--path", "/nonexistent/p.csv"],
        ["architectures", "--models", ","],
        ["architectures", "--models", "nosuchmodel"],
        ["path", "--path", "x.csv", "--surrogate", "/nonexistent.npz"],
    ],
)
def test_bad_input_is_one_line(args: list[str], tmp_path: Path) -> None:
    (tmp_path / "x.csv").write_text("x,y,z,a_deg,b_deg\n0,0,0.3,0,0\n")
    args = [a.replace("x.csv", str(tmp_path / "x.csv")) for a in args]
    r = run_cli("redundancy", *args)
    assert r.exit_code == 2, r.stdout
    assert r.stderr.startswith("error: ") and r.stderr.count("\n") == 1


@pytest.mark.slow
def test_architectures_json_matches_library(tmp_path: Path) -> None:
    png = tmp_path / "arch.png"
    r = run_cli("redundancy", "architectures", "--modes", "20", "--plot", str(png), "--json")
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    names = ("arch_3pprs", "arch_eclipse", "arch_alizade", "arch_glozman")
    ref = compare_architectures(
        [load_model(n) for n in names], omega=2 * np.pi * np.linspace(1.0, 1000.0, 1000), n_modes=20
    )
    for k, a in enumerate(ref.architectures):
        got = [data["min_dynamic_stiffness_N_per_m"][a][d] for d in "xyz"]
        np.testing.assert_allclose(got, ref.k_min[k], rtol=1e-12)
    assert data["thesis_claims"] == ref.thesis_claims()
    assert png.stat().st_size > 1000


@pytest.mark.slow
def test_surrogate_then_path_with_it(tmp_path: Path) -> None:
    pytest.importorskip("sklearn")
    from flexpkm.analysis.emulator import load_emulator

    em_file = tmp_path / "em.npz"
    r = run_cli(
        "redundancy", "surrogate", "--n", "16", "--modes", "8", "--out", str(em_file), "--json"
    )
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    em = load_emulator(em_file)
    assert data["n_train"] == em.train_index.size == 12
    assert data["held_out_error"] == em.error.to_dict()  # type: ignore[union-attr]
    csv = tmp_path / "path.csv"
    csv.write_text("x,y,z,a_deg,b_deg\n0.002,0,0.302,2,0\n0,0.002,0.302,0,2\n")
    p = run_cli(
        "redundancy", "path", "--path", str(csv), "--roll", "-10:10:3", "--modes", "8",
        "--surrogate", str(em_file), "--json",
    )  # fmt: skip
    assert p.exit_code == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["source"] == em.name and len(out["fe_objective_N_per_m"]) == 2
    other = run_cli(
        "redundancy", "path", "--path", str(csv), "--model", "mmt", "--surrogate", str(em_file)
    )
    assert other.exit_code == 2 and "trained on model 'prototype3'" in other.stderr


def test_fidelity_json() -> None:
    r = run_cli("redundancy", "fidelity", "--modes", "8", "--json")
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    assert len(data["configurations"]) == 8 and set(data["spearman"]) == {"x", "y", "z"}
