"""``flexpkm simulate``: JSON keys of issue 9, bad input, the spin-up link."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.cli_helpers import run_cli

FAST = ["--model", "mmt", "--out-of-plane", "fixed-mass:1", "--in-plane", "pinned-pinned:1"]


def test_pkm_json_keys_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "r.png"
    res = run_cli(
        "simulate",
        *FAST,
        "--impulse",
        "1e-3,0,0",
        "--t-end",
        "0.004",
        "--dt",
        "1e-4",
        "--no-gravity",
        "--plot",
        str(png),
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert set(data) == {
        "schema_version", "t_s", "tcp_elastic_displacement_m", "linear_freq_hz", "energy_drift_rel"
    }  # fmt: skip
    assert len(data["t_s"]) == 41
    assert len(data["tcp_elastic_displacement_m"]) == 3
    assert len(data["tcp_elastic_displacement_m"][0]) == 41
    assert len(data["linear_freq_hz"]) == 6
    assert data["energy_drift_rel"] < 1e-6
    assert png.is_file()
    damped = run_cli(
        "simulate",
        *FAST,
        "--impulse",
        "1e-3,0,0",
        "--t-end",
        "0.002",
        "--damping",
        "0.02",
        "--json",
    )
    assert damped.exit_code == 0, damped.stderr
    assert json.loads(damped.stdout)["energy_drift_rel"] is None


def test_link_json_keys() -> None:
    res = run_cli("simulate", "--link", "spinup", "--t-end", "2", "--dt", "0.5", "--json")
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert set(data) == {"schema_version", "t_s", "tip_deflection_m"}
    assert data["t_s"] == [0.0, 0.5, 1.0, 1.5, 2.0]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--out-of-plane", "fixed-mas:1"], "--out-of-plane: shape family"),
        (["--in-plane", "pinned-pinned:99"], "--in-plane: mode number"),
        (["--in-plane", "fixed-mass:1"], "in-plane"),
        (["--mass-ratio", "-0.5"], "--mass-ratio must be >= 0"),
        (["--pose", "0.5,0,0.1"], "unreachable"),
        (["--impulse", "1,2"], "--impulse needs 3 values"),
        (["--frame", "portal_frame"], "--frame"),
        (["--t-end", "1e6", "--dt", "1e-9"], "--t-end/--dt: 1e+06 s at a 1e-09 s step"),
        (["--dt", "0.01", "--t-end", "0.001"], "--dt must be <= --t-end"),
        (["--dt", "0", "--t-end", "0.001"], "--dt must be a finite step > 0"),
    ],
)
def test_bad_input_is_one_line_exit_2(args: list[str], needle: str) -> None:
    res = run_cli("simulate", "--model", "mmt", "--t-end", "0.001", "--dt", "1e-4", *args)
    assert res.exit_code == 2
    assert res.stderr.startswith("error:")
    assert needle in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_bad_trajectory_file(tmp_path: Path) -> None:
    f = tmp_path / "t.csv"
    f.write_text(
        "t_s,theta1_rad,q1_m,theta2_rad,q2_m,theta3_rad,q3_m\n"
        "0,0,0.34,0,0.34,0,0.34\n0.2,0,0.34,0,0.34,0,0.34\n0.1,0,0.34,0,0.34,0,0.34\n"
    )
    res = run_cli("simulate", *FAST, "--trajectory", str(f), "--t-end", "0.01")
    assert res.exit_code == 2
    assert "--trajectory" in res.stderr and "increase strictly" in res.stderr
    res = run_cli("simulate", *FAST, "--trajectory", str(tmp_path / "none.csv"))
    assert res.exit_code == 2 and res.stderr.startswith("error:")
