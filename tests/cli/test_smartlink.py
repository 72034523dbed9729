"""``flexpkm smartlink`` CLI (issue 4 item 7): JSON keys, plot, bad input -> exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from flexpkm.analysis.controllability import controllability_sweep, smartlink_study
from flexpkm.models import load_model
from tests.cli_helpers import run_cli
from tests.reference import json_schemas

SMART = load_model("smartlink", kind="smartlink")

KEYS = {
    "tip_mass_scale",
    "natural_freq_hz",
    "residues_rad2_per_s2",
    "state_controllability_index",
    "output_controllability_index",
}


def test_json_per_tip_mass_matches_library() -> None:
    res = run_cli("smartlink", "--tip-mass-scale", "1,4", "--json")
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["model"] == "smartlink" and doc["controllability_map"] is None
    data = doc["results"]
    assert [d["tip_mass_scale"] for d in data] == [1.0, 4.0]
    study = smartlink_study(SMART, [1.0, 4.0])
    for k, rec in enumerate(data):
        assert set(rec) >= KEYS
        res_k = rec["residues_rad2_per_s2"]
        assert len(res_k) == 3 and len(res_k[0]) == 3
        assert np.allclose(rec["natural_freq_hz"], study.omega[k] / (2 * np.pi), rtol=1e-12)
        assert np.allclose(res_k, study.residues[k], rtol=1e-12)
        assert np.allclose(rec["state_controllability_index"], study.state_index[k], rtol=1e-9)


def test_pair_modes_uniform_and_set() -> None:
    res = run_cli(
        "smartlink", "--pair", "2", "--modes", "4", "--uniform", "--json",
        "--set", "beam.length=0.17",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    (rec,) = json.loads(res.stdout)["results"]
    assert rec["pairs"] == [2] and rec["uniform"] is True
    assert len(rec["natural_freq_hz"]) == 4 and len(rec["residues_rad2_per_s2"]) == 1
    ref = smartlink_study(SMART, [1.0], pairs=[2], n_modes=4, uniform=True)
    assert not np.allclose(
        rec["natural_freq_hz"], ref.omega[0] / (2 * np.pi)
    )  # beam.length override applied


def test_table_output() -> None:
    res = run_cli("smartlink", "--tip-mass-scale", "0")
    assert res.exit_code == 0, res.stderr
    assert "smart link" in res.stdout


@pytest.mark.slow
def test_plot_written(tmp_path: Path) -> None:
    out = tmp_path / "sl.png"
    res = run_cli("smartlink", "--plot", str(out), "--json")
    assert res.exit_code == 0, res.stderr
    assert out.stat().st_size > 1000


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--set", "pzt.2.center=0.07"], "pzt.1 and pzt.2 overlap"),
        (["--set", "pzt.3.center=0.16"], "pzt.3"),
        (["--set", "pzt.1.thickness=0"], "pzt.1.thickness"),
        (["--set", "pzt.1.d3l=1"], "unknown --set key 'pzt.1.d3l'"),
        (["--pair", "4"], "--pair"),
        (["--modes", "0"], "--modes"),
        (["--tip-mass-scale", "-1"], "--tip-mass-scale"),
        (["--tip-mass-scale", "1e300"], "--tip-mass-scale values must be in [0, 1e+06]"),
        (["--tip-mass-scale", "1,1e7"], "--tip-mass-scale"),
        (["--tip-mass-scale", "nan"], "--tip-mass-scale"),
        (["--tip-mass-scale", ""], "--tip-mass-scale"),
        (["--set", "tip.mass=1e300"], "tip rotary inertia"),
        (["--tip-mass-scale", "abc"], "--tip-mass-scale"),
        (["--model", "mmt"], "smartlink"),
        (["--plot", "x.txt"], "--plot"),
    ],
)
def test_bad_input_exit_2(args: list[str], fragment: str, tmp_path: Path) -> None:
    if args[0] == "--plot":
        args = ["--plot", str(tmp_path / "x.txt")]
    res = run_cli("smartlink", *args)
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert fragment in res.stderr
    assert "Traceback" not in res.stderr + res.stdout
    assert len(res.stderr.strip().splitlines()) == 1


def test_unwritable_plot_exits_2(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = run_cli("smartlink", "--plot", str(blocker / "sl.png"))
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert "--plot" in res.stderr and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_empty_plot_is_an_error() -> None:
    # --plot "" was falsy and silently drew nothing (exit 0)
    res = run_cli("smartlink", "--plot", "")
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert "--plot must end in" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_sweep_map_matches_library() -> None:
    """``--sweep KEY=VALUES`` prints the library's controllability map (issue 4 item 5)."""
    res = run_cli(
        "smartlink", "--tip-mass-scale", "0,1", "--sweep", "beam.thickness=0.0018,0.002", "--json"
    )
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert [r["tip_mass_scale"] for r in doc["results"]] == [0.0, 1.0]  # the same layout
    data = doc["controllability_map"]
    ref = controllability_sweep(
        SMART,
        np.array([0.0, 1.0]),
        parameter="beam.thickness",
        values=[0.0018, 0.002],
    )
    assert data["parameter"] == "beam.thickness"
    np.testing.assert_allclose(data["state_controllability_index"], ref.state_index, rtol=1e-12)
    assert np.asarray(data["output_controllability_index"]).shape == (2, 2, 3)
    table = run_cli("smartlink", "--sweep", "beam.thickness=0.002", "--pair", "2")
    assert table.exit_code == 0, table.stderr
    assert "pair 2 state" in table.stdout


@pytest.mark.parametrize(
    ("spec", "fragment"),
    [
        ("nokey", "KEY=VALUES"),
        ("beam.nope=1,2", "--sweep: model 'smartlink': unknown override key 'beam.nope'"),
        ("beam.thickness=", "KEY"),
        ("beam.thickness=0.002,1e-3x", "--sweep"),  # a malformed value: refused up front
        # every value infeasible: one line naming the option, the key and each reason
        (
            "pzt.1.center=0.07,0.2",
            "--sweep: no value of pzt.1.center fits the model: "
            "pzt.1.center=0.07: model 'smartlink': pzt.1 and pzt.2 overlap",
        ),
    ],
)
def test_sweep_bad_spec_exit_2(spec: str, fragment: str) -> None:
    res = run_cli("smartlink", "--sweep", spec)
    assert res.exit_code == 2
    assert fragment in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_sweep_records_an_infeasible_value_and_computes_the_others() -> None:
    """A value the model rejects (pair 1 centred at 0.07 m overlaps pair 2) is recorded as
    infeasible with its reason, as ``flexpkm sweep`` records a point, and the other values
    are exactly what each gives alone (issue 15 item 6)."""
    args = ("smartlink", "--tip-mass-scale", "0,1", "--json", "--sweep")
    res = run_cli(*args, "pzt.1.center=0.035,0.07,0.045")
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    jsonschema.validate(doc, json.loads(json_schemas.path_of("smartlink").read_text("utf-8")))
    cmap = doc["controllability_map"]
    assert cmap["n_values"] == 3 and cmap["n_infeasible"] == 1
    assert [p["feasible"] for p in cmap["feasibility"]] == [True, False, True]
    bad = cmap["feasibility"][1]
    assert bad["value"] == 0.07 and bad["reason"] == "invalid_model"
    assert "pzt.1 and pzt.2 overlap" in bad["message"]
    keys = ("state_controllability_index", "output_controllability_index",
            "state_controllability_index_all", "output_controllability_index_all",
            "natural_freq_hz")  # fmt: skip
    assert all(v is None for k in keys for v in np.ravel(np.array(cmap[k][1], dtype=object)))
    for i, v in ((0, "0.035"), (2, "0.045")):
        alone = json.loads(run_cli(*args, f"pzt.1.center={v}").stdout)["controllability_map"]
        assert alone["n_infeasible"] == 0 and alone["feasibility"][0]["reason"] is None
        for k in keys:
            assert cmap[k][i] == alone[k][0], (v, k)
    table = run_cli("smartlink", "--tip-mass-scale", "1", "--sweep", "pzt.1.center=0.035,0.07")
    assert table.exit_code == 0, table.stderr
    assert "infeasible (invalid_model): model 'smartlink': pzt.1 and pzt.2" in table.stdout
    assert "2 values of pzt.1.center: 1 computed, 1 infeasible" in table.stdout


def test_largest_tip_mass_range_is_refused_up_front_with_the_estimate() -> None:
    """``linspace:0:10:100000`` (the most values a range may have) would take ~25 min: it
    is refused before any work, naming the option, the estimate and the limit (issue 15
    item 1); below the limit the work runs in chunks with progress on stderr."""
    res = run_cli("smartlink", "--tip-mass-scale", "linspace:0:10:100000", "--json")
    assert res.exit_code == 2
    line = res.stderr.strip()
    assert line.startswith("error: --tip-mass-scale: 100000 tip masses") and "min" in line
    assert "at most" in line and len(line.splitlines()) == 1
    assert json.loads(res.stdout)["error"] == line.removeprefix("error: ")
