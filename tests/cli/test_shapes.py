"""``flexpkm shapes``: table, JSON, plot and bad input (exit 2, one line, no traceback)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from flexpkm.beams import LinkProperties, shape_sweep
from flexpkm.models import load_model
from tests.cli_helpers import run_cli


def test_json_records() -> None:
    res = run_cli(
        "shapes", "--shape", "fixed-mass", "--shape", "pinned-mass", "--mass-ratio", "0.5,2",
        "--modes", "3", "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["model"] == "mmt" and doc["link"]["length_m"] == pytest.approx(0.23)
    recs = doc["results"]
    assert [(r["shape"], r["mass_ratio"]) for r in recs] == [
        ("fixed-mass", 0.5),
        ("fixed-mass", 2.0),
        ("pinned-mass", 0.5),
        ("pinned-mass", 2.0),
    ]
    assert set(recs[0]) == {
        "shape", "mass_ratio", "rotary_inertia_ratio", "beta_L", "natural_freq_hz", "rigid_modes",
    }  # fmt: skip
    assert recs[2]["rigid_modes"] == 1
    # the numbers are the library's
    link = LinkProperties.from_model(load_model("mmt"))
    ref = shape_sweep("pinned-mass", [2.0], 3).freq_hz(link)[0]
    assert recs[3]["natural_freq_hz"] == pytest.approx(list(ref), rel=1e-12)
    for r in recs:
        assert r["beta_L"] == sorted(r["beta_L"])


def test_all_default_mass_ratio_and_table() -> None:
    res = run_cli("shapes", "--shape", "all", "--modes", "2", "--json")
    recs = json.loads(res.stdout)["results"]
    assert len(recs) == 8
    model = load_model("mmt")
    assert all(r["mass_ratio"] == pytest.approx(model.mass_ratio) for r in recs)
    res = run_cli("shapes", "--shape", "fixed-mass", "--mass-ratio", "1", "--modes", "4")
    assert res.exit_code == 0
    assert "1.247917" in res.stdout  # beta L of the tip-mass-ratio-1 cantilever


def test_logspace_set_and_plot(tmp_path: Path) -> None:
    out = tmp_path / "f.png"
    res = run_cli(
        "shapes", "--shape", "fixed-fixed", "--mass-ratio", "logspace:1e-3:1e2:20",
        "--set", "materials.steel.youngs_modulus=200e9", "--modes", "1", "--json",
        "--plot", str(out),
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    recs = json.loads(res.stdout)["results"]
    assert len(recs) == 20
    # 200 GPa reproduces the thesis's 1698.8 Hz (section 2.2.2)
    assert recs[0]["natural_freq_hz"][0] == pytest.approx(1698.8, rel=1e-3)
    assert out.stat().st_size > 1000


def test_rotary_inertia_ratio() -> None:
    a = json.loads(run_cli("shapes", "--shape", "fixed-mass", "--mass-ratio", "1", "--json").stdout)
    b = json.loads(
        run_cli(
            "shapes", "--shape", "fixed-mass", "--mass-ratio", "1",
            "--rotary-inertia-ratio", "0.1", "--json",
        ).stdout
    )  # fmt: skip
    ra, rb = a["results"][0], b["results"][0]
    assert rb["rotary_inertia_ratio"] == 0.1
    assert all(x < y for x, y in zip(rb["beta_L"], ra["beta_L"], strict=True))


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--shape", "fixed-banana"], "--shape must be all or one of"),
        (["--mass-ratio", "-0.3"], "--mass-ratio"),
        (["--mass-ratio", "nan"], "--mass-ratio"),
        (["--mass-ratio", "abc"], "--mass-ratio"),
        (["--rotary-inertia-ratio", "-1"], "rotary-inertia-ratio"),
        (["--modes", "0"], "--modes"),
        (["--set", "link.colour=3"], "link.colour"),
        (["--set", "link.length=-1"], "link.length"),
        (["--model", "/nonexistent/file.toml"], "file.toml"),
        (["--plot", "x.txt"], "--plot"),
        (["--plot", ""], "--plot must name a file"),
        (["--mass-ratio", "1,,2"], "empty item"),
        (["--mass-ratio", "linspace:1:2:100000000"], "at most"),
        (["--mass-ratio", "logspace:0:1:5"], "logspace bounds"),
        (["--mass-ratio", "1e13"], "--mass-ratio values must be <= 1e+12"),
        # usage errors found by the option parser are one line too
        (["--modes", "abc"], "'--modes'"),
        (["--rotary-inertia-ratio", "abc"], "'--rotary-inertia-ratio'"),
        (["--no-such-flag"], "--no-such-flag"),
        (["extra-argument"], "extra-argument"),
    ],
)
def test_bad_input_exit_2(args: list[str], needle: str) -> None:
    res = run_cli("shapes", *args)
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert needle in res.stderr
    assert "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "args",
    [("no-such-command",), ("model", "show"), ("model", "show", "mmt", "--bogus")],
)
def test_usage_errors_are_one_line(args: tuple[str, ...]) -> None:
    res = run_cli(*args)
    assert res.exit_code == 2
    assert "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: flexpkm"), res.stderr


def test_help_still_exits_0() -> None:
    res = run_cli("shapes", "--help")
    assert res.exit_code == 0
    assert "--mass-ratio" in res.stdout


def test_report_cli_bad_input(tmp_path: Path) -> None:
    afile = tmp_path / "a.txt"
    afile.write_text("x")
    for args, needle in (
        (["--only", "no_such_section"], "--only: unknown section"),
        (["--out", str(afile)], "--out must be a directory, but"),
        (["--out", ""], "--out must name a directory"),  # the option, not the API's out_dir
    ):
        res = run_cli("report", *args)
        assert res.exit_code == 2, (args, res.stderr)
        assert needle in res.stderr
        assert len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "index.html").exists()
