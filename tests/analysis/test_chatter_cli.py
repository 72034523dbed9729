"""``flexpkm lobes``: JSON contract, plot, and one-line errors with exit status 2."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from flexpkm._cli.lobes import parse_rpm_range
from flexpkm.analysis.chatter import milling_from_model, stability_lobes
from flexpkm.errors import InputError
from flexpkm.models import load_model
from tests.cli_helpers import run_cli


@pytest.mark.parametrize("method", ["zoa", "sdm"])
def test_json_is_the_library_result(method: str) -> None:
    res = run_cli(
        "lobes", "--milling", "milling_1dof", "--rpm", "8000:20000:7", "--method", method, "--json"
    )
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert {"rpm", "critical_depth_m", "min_critical_depth_m", "method"} <= set(doc)
    assert doc["method"] == method
    process, system = milling_from_model(load_model("milling_1dof"))
    lib = stability_lobes(system, process, np.linspace(8000, 20000, 7), method=method)
    np.testing.assert_allclose(doc["rpm"], lib.rpm)
    np.testing.assert_allclose(doc["critical_depth_m"], lib.critical_depth, rtol=1e-12)
    assert doc["min_critical_depth_m"] == pytest.approx(lib.min_critical_depth, rel=1e-12)
    assert doc["kind"] == list(lib.kind)


def test_table_plot_and_overrides(tmp_path: Path) -> None:
    out = tmp_path / "lobes.png"
    res = run_cli(
        "lobes",
        "--milling",
        "milling_1dof",
        "--set",
        "cutting.radial_immersion=1",
        "--rpm",
        "5000:25000:30",
        "--method",
        "zoa",
        "--plot",
        str(out),
    )
    assert res.exit_code == 0, res.stderr
    assert out.stat().st_size > 1000
    assert "min critical depth" in res.stdout


def test_depth_limit_and_steps_options() -> None:
    res = run_cli(
        "lobes",
        "--milling",
        "milling_1dof",
        "--rpm",
        "14000:14500:2",
        "--steps",
        "16",
        "--depth-max-mm",
        "2",
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["steps"] == [16, 16]
    assert doc["depth_max_m"] == pytest.approx(2e-3)
    # stable beyond 2 mm there (the zero-order and time-domain lobes are > 8 mm): null
    assert doc["critical_depth_m"] == [None, None]
    assert doc["min_critical_depth_m"] is None


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--rpm", "25000:5000:200"], "--rpm range is reversed"),
        (["--rpm", "5000:25000"], "FROM:TO:N"),
        (["--rpm", "0:25000:10"], "--rpm"),
        (["--method", "fdm"], "--method"),
        (["--set", "mode=[]"], "at least one [[mode]]"),
        (["--set", "cutting.radial_immersion=1.5"], "cutting.radial_immersion"),
        (["--set", "cutting.tangential_coefficient=-1"], "cutting.tangential_coefficient"),
        (["--method", "zoa", "--steps", "10"], "--method sdm"),
        (["--plot", "lobes.txt"], "--plot"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args: list[str], message: str) -> None:
    res = run_cli("lobes", "--milling", "milling_1dof", "--rpm", "5000:6000:3", *args)
    assert res.exit_code == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert message in lines[0]
    assert "Traceback" not in res.stderr


def test_missing_model_file_is_an_error(tmp_path: Path) -> None:
    res = run_cli("lobes", "--milling", str(tmp_path / "none.toml"))
    assert res.exit_code == 2 and res.stderr.startswith("error: ")
    res = run_cli("lobes", "--milling", "smartlink")
    assert res.exit_code == 2 and "milling" in res.stderr


def test_rpm_range_parser() -> None:
    assert parse_rpm_range("5000:6000:3") == [5000.0, 5500.0, 6000.0]
    with pytest.raises(InputError, match="reversed"):
        parse_rpm_range("6000:5000:3")
    with pytest.raises(InputError, match="N must"):
        parse_rpm_range("5000:6000:1")
    with pytest.raises(InputError):
        parse_rpm_range(f"5000:{math.inf}:3")


# --- the tool-tip dynamics from a machine model or a measured FRF -------------------


def test_machine_json_is_the_per_configuration_analysis() -> None:
    from flexpkm.analysis.chatter import configuration_stability, process_from_model

    res = run_cli(
        "lobes", "--model", "prototype3", "--config", "AA", "--method", "zoa",
        "--rpm", "2000:20000:9", "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["source"] == "machine" and doc["milling"] == "milling_pkm"
    assert doc["machine"]["configuration"]["name"] == "AA"
    assert doc["tool_tip"]["n_modes"] == 12 and doc["tool_tip"]["residual_compliance"]
    lib = configuration_stability(
        load_model("prototype3", kind="pkm"),
        "AA",
        process=process_from_model(load_model("milling_pkm", kind="milling")),
        rpm=np.linspace(2000, 20000, 9),
    )
    np.testing.assert_allclose(doc["critical_depth_m"], lib.lobes.critical_depth, rtol=1e-12)
    assert doc["min_critical_depth_m"] == pytest.approx(lib.min_critical_depth, rel=1e-12)
    np.testing.assert_allclose(doc["tool_tip"]["natural_freq_hz"], lib.modes_hz, rtol=1e-12)


def test_machine_sdm_routes_overrides_and_says_the_file_modes_are_unused() -> None:
    res = run_cli(
        "lobes", "--milling", "milling_1dof", "--config", "Home", "--modes", "3",
        "--set", "cutting.radial_immersion=0.2", "--set", "structure.rail_stiffness=1e8",
        "--rpm", "3000:6000:2", "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["method"] == "sdm" and doc["tool_tip"]["residual_compliance"] is False
    assert doc["process"]["radial_immersion"] == 0.2
    assert any("unused" in n for n in doc["notes"]) and "unused" in res.stderr
    stiff = run_cli(
        "lobes", "--config", "Home", "--modes", "6", "--method", "zoa", "--rpm", "3000:6000:2",
        "--set", "structure.rail_stiffness=1e8", "--json",
    )  # fmt: skip
    base = run_cli(
        "lobes", "--config", "Home", "--modes", "6", "--method", "zoa", "--rpm", "3000:6000:2",
        "--json",
    )  # fmt: skip
    f_stiff = json.loads(stiff.stdout)["tool_tip"]["natural_freq_hz"]
    f_base = json.loads(base.stdout)["tool_tip"]["natural_freq_hz"]
    # the support modes (~576 Hz) stiffen with the rails: the override reached the machine
    assert f_stiff[4] > 1.2 * f_base[4]


def test_measured_frf_both_methods_and_the_fit_quality(tmp_path: Path) -> None:
    from flexpkm.analysis.chatter import tool_tip_system
    from flexpkm.ema import Channel, FRFData, write_uff_frf

    system = tool_tip_system(
        2 * np.pi * np.array([600.0, 700.0]), [0.03, 0.03], [0.5, 0.5], ["x", "y"]
    )
    w = 2 * np.pi * np.linspace(0.0, 2000.0, 2001)
    xy = [Channel(3, d, "displacement") for d in (1, 2)]
    forces = [Channel(3, d, "force") for d in (1, 2)]
    path = tmp_path / "tip.uff"
    write_uff_frf(path, FRFData(system.frf(w), w, xy, forces, "receptance"))
    args = ["lobes", "--frf", str(path), "--rpm", "8000:20000:4", "--json"]
    zoa = run_cli(*args, "--method", "zoa")
    assert zoa.exit_code == 0, zoa.stderr
    doc = json.loads(zoa.stdout)
    assert doc["source"] == "frf" and doc["frf"]["node"] == 3 and "fit" not in doc
    sdm = run_cli(*args, "--method", "sdm", "--band", "100:1500")
    assert sdm.exit_code == 0, sdm.stderr
    fit = json.loads(sdm.stdout)
    assert fit["fit"]["receptance_fit_error"] < 1e-6
    assert [m["natural_freq_hz"] for m in fit["fit"]["modes"]] == pytest.approx(
        [600.0, 700.0], rel=1e-6
    )
    assert fit["fit"]["fit_band_hz"] == [100.0, 1500.0]
    assert "reproduces the measured" in sdm.stderr
    assert fit["milling"] == "milling_pkm" and fit["process"]["radial_immersion"] == 0.5


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--milling", "milling_pkm"], "at least one [[mode]]"),
        ([], "give --milling FILE"),
        (["--milling", "milling_1dof", "--modes", "5"], "machine model only"),
        (["--milling", "milling_1dof", "--frf-node", "3"], "--frf only"),
        (["--frf", "none.uff", "--config", "AA"], "choose one"),
        (
            ["--frame", "portal_frame", "--set", "outputs.1.name='tip'"],
            "unknown output point 'tcp'",
        ),
        (["--frame", "portal_frame", "--set", "supports=[]"], "rigid-body"),
        (["--config", "ZZ"], "ZZ"),
        (["--config", "AA", "--set", "cutting.teeth=0"], "cutting.teeth"),
        (["--frf", "none.uff"], "none.uff"),
        (["--milling", "milling_1dof", "--band", "10:20"], "--band applies to --frf only"),
    ],
)
def test_bad_structure_sources_are_one_line_and_exit_2(args: list[str], message: str) -> None:
    res = run_cli("lobes", "--method", "zoa", "--rpm", "5000:6000:3", *args)
    assert res.exit_code == 2, res.stdout
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    assert message in lines[0]


@pytest.mark.parametrize(("method", "n"), [("zoa", 450), ("sdm", 25)])
def test_speeds_in_chunks_join_exactly(method: str, n: int) -> None:
    """The CLI solves the speeds in chunks (memory, progress): the same numbers as one
    library call over all of them (each speed's depth is found on its own)."""
    from flexpkm._cli.lobes import SPEED_CHUNK

    assert n > SPEED_CHUNK[method]
    res = run_cli(
        "lobes", "--milling", "milling_1dof", "--rpm", f"8000:20000:{n}", "--method", method,
        "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    process, system = milling_from_model(load_model("milling_1dof"))
    lib = stability_lobes(system, process, np.linspace(8000, 20000, n), method=method)
    np.testing.assert_array_equal(doc["critical_depth_m"], lib.critical_depth)
    assert doc["kind"] == list(lib.kind)
    assert doc["min_critical_depth_m"] == lib.min_critical_depth
