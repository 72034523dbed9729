"""``flexpkm ema frf|fit|simulate-test|update``: thin over the library, exit 2 on bad input."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flexpkm.ema import (
    estimate_frf,
    identify_modes,
    read_frf,
    read_uff,
    simulate_hammer_test,
    write_uff_time,
)
from tests.cli_helpers import run_cli
from tests.ema._truth import FIVE_F, FIVE_Z, system


@pytest.fixture(scope="module")
def test_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    hits = simulate_hammer_test(
        system(FIVE_F, FIVE_Z), n_hits=3, duration=2.0, noise=0.02, double_hits=[1], seed=3
    )
    return write_uff_time(tmp_path_factory.mktemp("ema") / "hammer.uff", hits, binary=True)


def test_fit_json_is_the_library_result(test_file: Path, tmp_path: Path) -> None:
    res = run_cli(
        "ema",
        "fit",
        str(test_file),
        "--band",
        "10:400",
        "--exp-window",
        "0.05",
        "--json",
        "--shapes-out",
        str(tmp_path / "m.uff"),
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["n_averages"] == 2  # the double hit was rejected
    lib = identify_modes(
        estimate_frf(read_uff(test_file).time, exp_window_end=0.05),
        (2 * np.pi * 10, 2 * np.pi * 400),
    ).modes
    assert [m["natural_freq_hz"] for m in data["modes"]] == pytest.approx(
        list(lib.freq_hz), rel=1e-12
    )
    assert [m["zeta"] for m in data["modes"]] == pytest.approx(list(lib.zeta), rel=1e-12)
    assert {"natural_freq_hz", "zeta", "quality"} <= set(data["modes"][0])
    np.testing.assert_allclose([m["natural_freq_hz"] for m in data["modes"]], FIVE_F, rtol=1e-3)
    shapes = read_uff(tmp_path / "m.uff").modes
    assert shapes is not None and shapes.n_modes == 5


def test_frf_then_fit_from_the_frf_file(test_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "frf.uff"
    plot = tmp_path / "frf.png"
    res = run_cli(
        "ema",
        "frf",
        str(test_file),
        "--exp-window",
        "0.05",
        "--out",
        str(out),
        "--plot",
        str(plot),
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["n_averages"] == 2 and len(data["rejected"]) == 1
    assert plot.stat().st_size > 0
    frf = read_frf(out)
    assert frf.window_decay > 0
    fit_plot = tmp_path / "fit.png"
    res = run_cli("ema", "fit", str(out), "--band", "10:400", "--plot", str(fit_plot))
    assert res.exit_code == 0, res.stderr
    assert "160.0" in res.stdout and fit_plot.stat().st_size > 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--band", "400:10"], "--band needs 0 <= FMIN < FMAX"),
        (["--band", "abc"], "--band expects FMIN:FMAX"),
        (["--band", "10:9000"], "outside the data"),
        (["--band", "10:400", "--plot", "x.txt"], "--plot must end in"),
        (["--band", "10:400", "--max-order", "2"], "--max-order must be in"),
        (["--band", "10:400", "--estimator", "H3"], "--estimator must be H1 or H2"),
        (["--band", "10:400", "--exp-window", "0"], "--exp-window must be in (0, 1]"),
        (["--band", "10:400", "--exp-window", "nan"], "--exp-window must be in (0, 1]"),
    ],
)
def test_fit_bad_options(test_file: Path, args: list[str], message: str) -> None:
    res = run_cli("ema", "fit", str(test_file), *args)
    assert res.exit_code == 2
    assert message in res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr


def test_bad_files(tmp_path: Path) -> None:
    bad = tmp_path / "bad.uff"
    bad.write_text("not a uff\n")
    res = run_cli("ema", "fit", str(bad), "--band", "10:400")
    assert res.exit_code == 2 and "bad.uff: not a UFF file" in res.stderr
    res = run_cli("ema", "frf", str(tmp_path / "missing.uff"))
    assert res.exit_code == 2 and "no such file" in res.stderr
    out = tmp_path / "keep.uff"
    out.write_text("good\n")
    res = run_cli("ema", "frf", str(bad), "--out", str(out))
    assert res.exit_code == 2 and out.read_text() == "good\n"


# ------------------------------------------------------------------ simulate-test, update

#: a virtual test file and the JSON that simulate-test printed for it
SimTest = tuple[Path, dict[str, Any]]

SIM = [
    "ema",
    "simulate-test",
    "--model",
    "prototype3",
    "--config",
    "Home",
    "--set",
    "structure.servo_stiffness=2e7",
    "--points",
    "tcp,C",
    "--hit",
    "tcp:x",
    "--hit",
    "tcp:y",
    "--hit",
    "tcp:z",
    "--hits",
    "3",
    "--duration",
    "2",
    "--seed",
    "7",
]


@pytest.fixture(scope="module")
def machine_test(tmp_path_factory: pytest.TempPathFactory) -> SimTest:
    out = tmp_path_factory.mktemp("sim") / "hammer.uff"
    res = run_cli(*SIM, "--out", str(out), "--binary", "--json")
    assert res.exit_code == 0, res.stderr
    return out, json.loads(res.stdout)


def test_simulate_test_json_is_the_library_result(
    machine_test: SimTest,
) -> None:
    from flexpkm.ema import MachineSetup, read_time_records, simulate_machine_test
    from flexpkm.models import load_model, with_overrides

    out, data = machine_test
    model = with_overrides(load_model("prototype3", kind="pkm"), {"structure.servo_stiffness": 2e7})
    lib = simulate_machine_test(
        model,
        MachineSetup("Home", points=("tcp", "C")),
        hits=[("tcp", "x"), ("tcp", "y"), ("tcp", "z")],
        n_hits=3,
        duration=2.0,
        seed=7,
    )
    assert data["truth"]["natural_freq_hz"] == pytest.approx(
        list(lib.truth.modes.freq_hz), rel=1e-12
    )
    assert data["nodes"] == {"1": "tcp", "2": "C"} and data["n_records"] == 9
    assert data["out"] == str(out)
    back = read_time_records(out)
    assert len(back) == 9
    np.testing.assert_array_equal(back[4].data, lib.records[4].data)


def test_update_from_the_fit_json(machine_test: SimTest, tmp_path: Path) -> None:
    """The CLI pipeline simulate-test -> fit -> update recovers the joint stiffness."""
    from flexpkm.models import load_model

    hammer, _ = machine_test
    res = run_cli("ema", "fit", str(hammer), "--band", "20:800", "--json")
    assert res.exit_code == 0, res.stderr
    table = tmp_path / "fit.json"
    table.write_text(res.stdout, encoding="utf-8")
    out = tmp_path / "updated.toml"
    plot = tmp_path / "update.png"
    args = [
        "ema",
        "update",
        str(table),
        "--model",
        "prototype3",
        "--config",
        "Home",
        "--points",
        "tcp,C",
        "--identify",
        "structure.servo_stiffness=1e7",
        "--out",
        str(out),
        "--plot",
        str(plot),
    ]
    res = run_cli(*args, "--json")
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    p = data["identification"]["parameters"][0]
    assert p["key"] == "structure.servo_stiffness" and p["determined"]
    assert abs(p["value"] / 2e7 - 1) < 0.02
    updated = load_model(out, kind="pkm")
    assert updated.structure is not None
    assert updated.structure.servo_stiffness == pytest.approx(p["value"], rel=1e-12)
    assert isinstance(updated.damping.zeta, list) and data["damping"]["updated_modes"]
    assert out.read_text(encoding="utf-8").startswith("# updated by flexpkm ema update")
    assert {"pairs", "mac_matrix"} <= set(data["before"]) and plot.stat().st_size > 0
    res = run_cli(*args)  # the table form
    assert res.exit_code == 0 and "updated model" in res.stdout


def test_smartlink_chirp_cli(tmp_path: Path) -> None:
    out = tmp_path / "chirp.uff"
    res = run_cli(
        "ema", "simulate-test", "--smartlink", "smartlink", "--pzt", "2", "--hits", "2",
        "--duration", "4", "--out", str(out), "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["excitation"] == "chirp" and data["references"][0]["node"] == 2
    res = run_cli("ema", "fit", str(out), "--band", "10:1000", "--no-force-window", "--json")
    assert res.exit_code == 0, res.stderr
    fit = json.loads(res.stdout)
    freqs = [m["natural_freq_hz"] for m in fit["modes"]]
    np.testing.assert_allclose(freqs, data["truth"]["natural_freq_hz"][:3], rtol=1e-3)
    # the FRF residual: the modal damping of the smart link's model (1 %) from a 2 % start
    frf = tmp_path / "frf.uff"
    args = ["ema", "frf", str(out), "--no-force-window", "--out", str(frf)]
    assert run_cli(*args).exit_code == 0
    table = tmp_path / "fit.json"
    table.write_text(json.dumps(fit), encoding="utf-8")
    res = run_cli(
        "ema", "update", str(table), "--smartlink", "smartlink", "--set", "damping.zeta=0.02",
        "--identify", "damping.zeta", "--residuals", "frf", "--frf", str(frf), "--band",
        "10:1000", "--no-damping", "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    p = json.loads(res.stdout)["identification"]["parameters"][0]
    assert p["start"] == 0.02 and abs(p["value"] / 0.01 - 1) < 0.02 and p["determined"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["simulate-test", "--hit", "tcp"], "--hit expects POINT:DIRECTION"),
        (["simulate-test", "--hit", "tcp:w"], "direction must be"),
        (["simulate-test", "--hit", "C:x"], "is not measured"),
        (["simulate-test", "--points", "tcp,nowhere"], "has no point 'nowhere'"),
        (["simulate-test", "--out", "x.txt"], "--out must end in .uff"),
        (["simulate-test", "--smartlink", "smartlink", "--config", "Home"], "takes no --config"),
        (["simulate-test", "--smartlink", "smartlink", "--hit", "tcp:x"], "for a hammer test"),
        (["simulate-test", "--smartlink", "smartlink", "--pzt", "9"], "actuator must be <= 3"),
        (["simulate-test", "--frame", "portal_frame"], "--frame is not a test setup"),
        (["simulate-test", "--hits", "0"], "--hits must be >= 1"),
        (["simulate-test", "--quantity", "force"], "quantity must be"),
    ],
)
def test_simulate_bad_options(args: list[str], message: str) -> None:
    res = run_cli("ema", *args)
    assert res.exit_code == 2, res.stdout
    assert message in res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr


def test_update_bad_input_writes_nothing(machine_test: SimTest, tmp_path: Path) -> None:
    from flexpkm.ema import MachineSetup, simulate_machine_test

    del machine_test
    out = tmp_path / "model.toml"
    out.write_text("good\n")
    notable = tmp_path / "t.json"
    notable.write_text('{"modes": []}')
    cases = [
        ([str(notable), "--out", str(out)], "dof_channels"),
        ([str(tmp_path / "none.json"), "--out", str(out)], "no such file"),
        ([str(notable), "--out", "x.txt"], "--out must end in .toml"),
        ([str(notable), "--residuals", "frf"], "needs --frf FILE and --band"),
        ([str(notable), "--residuals", "mode"], "--residuals must be a comma list"),
        ([str(notable), "--no-damping"], "nothing to update"),
        ([str(notable), "--identify", "=3"], "--identify expects KEY"),
    ]
    for extra, message in cases:
        res = run_cli("ema", "update", *extra)
        assert res.exit_code == 2, (extra, res.stdout)
        assert message in res.stderr, res.stderr
        assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    # a good table with an unknown key: one error naming it, the file untouched
    import flexpkm.models as fm

    test = simulate_machine_test(
        fm.load_model("prototype3", kind="pkm"),
        MachineSetup("Home"),
        n_hits=2,
        duration=1.0,
    )
    fit = identify_modes(estimate_frf(test.records), (2 * np.pi * 20, 2 * np.pi * 800))
    good = tmp_path / "fit.json"
    good.write_text(json.dumps(fit.to_dict()))
    res = run_cli("ema", "update", str(good), "--identify", "structure.nothing", "--out", str(out))
    assert res.exit_code == 2 and "structure.nothing" in res.stderr
    res = run_cli(
        "ema", "update", str(good), "--identify", "structure.rail_stiffness=-1", "--out", str(out)
    )
    assert res.exit_code == 2 and "structure.rail_stiffness" in res.stderr
    assert out.read_text() == "good\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fit.json", "model.toml", "t.json"]
