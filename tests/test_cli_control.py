"""``flexpkm control`` (issue 5 item 7), run in-process."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.cli_helpers import run_cli


def test_json_per_scheme_with_issue_keys(tmp_path: Path) -> None:
    res = run_cli(
        "control",
        "--scheme",
        "all",
        "--json",
        "--export",
        str(tmp_path / "exp"),
        "--plot",
        str(tmp_path / "s.png"),
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert [d["scheme"] for d in data] == ["standard-irc", "resonance-shifted-irc", "modified-irc"]
    for d in data:
        assert set(d["attenuation_db"]) == {"mode1", "mode3"}
        assert len(d["stable_gain_range"]) == 2
        assert isinstance(d["stable_for_all_plants"], bool)
        assert len(d["worst_case_T_db"]) == len(d["freq_hz"])
    assert (tmp_path / "s.png").stat().st_size > 1000
    sos = json.loads((tmp_path / "exp" / "modified_irc.json").read_text())["sos"]
    assert len(sos[0]) == 6
    assert "modified_irc_step" in (tmp_path / "exp" / "modified_irc.h").read_text()


def test_given_gains_and_single_scheme() -> None:
    res = run_cli(
        "control",
        "--scheme",
        "modified-irc",
        "--k",
        "2000",
        "--p",
        "20",
        "--delta",
        "-0.1",
        "--shift-gain",
        "0.2",
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    (d,) = json.loads(res.stdout)
    assert d["gains"] == {"k": 2000.0, "p": 20.0, "delta": -0.1, "K": 0.2}


def test_ranges_file(tmp_path: Path) -> None:
    p = tmp_path / "r.toml"
    p.write_text(
        "[nominal]\nomega = [222.63, 5188.0]\nresidues = [2206.0, 996162.0]\n"
        "[heavy]\nomega = [129.46, 3803.0]\nresidues = [754.7, 243929.0]\n"
    )
    res = run_cli(
        "control",
        "--plant-ranges",
        str(p),
        "--target-modes",
        "1,2",
        "--scheme",
        "standard-irc",
        "--k",
        "300",
        "--p",
        "40",
        "--delta",
        "-0.3",
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    (d,) = json.loads(res.stdout)
    assert set(d["attenuation_db"]) == {"mode1", "mode2"}


@pytest.mark.parametrize(
    ("args", "msg"),
    [
        (("--scheme", "lqr"), "--scheme"),
        (("--fs-hz", "1000"), "2 x the highest targeted mode"),
        (("--k", "100"), "--k, --p and --delta"),
        (("--plant", "beam"), "--plant"),
        (
            (
                "--k",
                "25000",
                "--p",
                "0.001",
                "--delta",
                "-0.0873",
                "--scheme",
                "standard-irc",
                "--require-stable",
            ),
            "UNSTABLE",
        ),
        (("--target-modes", "1.5"), "integers"),
        (("--set", "tip.mass=0.02"), "--plant smartlink"),
    ],
)
def test_bad_input_exits_2_with_one_line(args: tuple[str, ...], msg: str) -> None:
    res = run_cli("control", *args)
    assert res.exit_code == 2
    assert msg in res.stderr
    assert "Traceback" not in res.stderr


@pytest.mark.slow
def test_smartlink_plant() -> None:
    res = run_cli(
        "control",
        "--plant",
        "smartlink",
        "--tip-mass-scale",
        "1,4",
        "--pair",
        "1",
        "--scheme",
        "standard-irc",
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    (d,) = json.loads(res.stdout)
    # thesis section 5.4.1: >= 10 dB on mode 1 with the smart-link plants too
    assert d["attenuation_db"]["mode1"] >= 10.0


def test_unstable_sampled_design_warns_on_stderr_with_json(tmp_path: Path) -> None:
    # never silent: the JSON flags it and every warning also goes to stderr
    res = run_cli(
        "control", "--scheme", "modified-irc", "--k", "3000", "--p", "20", "--delta", "-0.1",
        "--shift-gain", "50", "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    (d,) = json.loads(res.stdout)
    assert d["discrete"]["stable_for_all_plants"] is False
    assert "UNSTABLE" in res.stderr


def test_unwritable_export_dir_exits_2(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = run_cli(
        "control", "--scheme", "standard-irc", "--k", "2000", "--p", "20", "--delta", "-0.1",
        "--export", str(blocker / "sub"),
    )  # fmt: skip
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert "--export" in res.stderr and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
