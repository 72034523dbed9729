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
    data = json.loads(res.stdout)["schemes"]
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
    (d,) = json.loads(res.stdout)["schemes"]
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
    (d,) = json.loads(res.stdout)["schemes"]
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
        # fuzzing (defects 1, 2, 4, 5): each was a traceback or silently ignored
        (("--plant", "smartlink", "--tip-mass-scale", "1e300"), "--tip-mass-scale values must"),
        (("--plant", "smartlink", "--tip-mass-scale", "nan"), "--tip-mass-scale"),
        (("--plant", "smartlink", "--set", "tip.mass=1e300"), "tip rotary inertia"),
        (("--fs-hz", "1e300"), "--fs-hz must be <= 1e+07 Hz"),
        (("--fs-hz", "nan"), "--fs-hz must be a finite number"),
        (("--fs-hz", "inf"), "--fs-hz must be a finite number"),
        (("--fs-hz", "-4000"), "--fs-hz must be > 0"),
        (("--pair", "99"), "--pair applies to --plant smartlink only"),
        (("--pair", "1"), "--pair applies to --plant smartlink only"),
        (("--tip-mass-scale", "1,4"), "--tip-mass-scale applies to --plant smartlink only"),
        (("--model", "smartlink"), "--model applies to --plant smartlink only"),
        (("--plant", "smartlink", "--pair", "99"), "--pair must be <= 3"),
        (("--plant", "smartlink", "--pair", "0"), "--pair must be >= 1"),
        (("--plant", "smartlink", "--n-plants", "3"), "--n-plants applies to --plant ranges"),
        (("--n-plants", "0"), "--n-plants applies to --plant ranges only"),
        (("--sampling", "bogus"), "--sampling applies to --plant ranges only"),
        (("--seed", "1"), "--seed applies to --plant ranges only"),
        (("--plant", "ranges", "--n-plants", "0"), "--n-plants must be >= 1"),
        (("--plant", "ranges", "--n-plants", "13"), "--n-plants must be <= 12"),
        (
            ("--plant", "ranges", "--sampling", "random", "--n-plants", "100000000"),
            "--n-plants must be <= 10000",
        ),
        (("--plant", "ranges", "--sampling", "bogus"), "--sampling must be one of grid, random"),
        (("--plant", "ranges", "--seed", "3"), "--seed applies to --sampling random only"),
        (("--plant", "smartlink", "--plant-ranges", "x.toml"), "--plant-ranges"),
        (("--target-modes", "1,1"), "--target-modes must be distinct"),
        (("--target-modes", "1,9"), "--target-modes must be <= 3"),
        (("--target-modes", "0"), "--target-modes must be >= 1"),
        (("--target-modes", ""), "--target-modes"),
        (("--target-modes", "a"), "--target-modes"),
        (("--export", ""), "--export expects a directory"),
        (("--export", "  "), "--export expects a directory"),
        (("--fs-hz", "abc"), "--fs-hz"),
        (("--pair", "x"), "--pair"),
        # second fuzz round
        (("--plant", "ranges", "--sampling", "random", "--seed", "-1"), "--seed must be >= 0"),
        (("--plant", "smartlink", "--set", "sensor.gain=1e300"), "residues must be within"),
        (("--plant", "smartlink", "--model", ""), "model ''"),
        (("--mu", "1e300"), "--mu must be <= 1000"),
        (("--mu", "nan"), "--mu must be a finite number"),
        (("--method", "bogus"), "--method must be one of zoh, tustin, prewarp"),
        (("--shift-gain", "nan"), "--shift-gain must be a finite number"),
        (("--shift-gain", "0"), "--shift-gain must be > 0"),
        (("--scheme", "standard-irc", "--shift-gain", "1"), "--shift-gain applies to the"),
        (("--k", "-1", "--p", "20", "--delta", "-0.1"), "--k must be > 0"),
        (("--k", "0", "--p", "20", "--delta", "-0.1"), "--k must be > 0"),  # was a traceback
        (("--k", "2000", "--p", "nan", "--delta", "-0.1"), "--p must be a finite number"),
        (("--k", "2000", "--p", "20", "--delta", "1e300"), "delta must be within +-1e+12"),
        (("--k", "1e300", "--p", "20", "--delta", "-0.1"), "k must be within +-1e+12"),
    ],
)
def test_bad_input_exits_2_with_one_line(args: tuple[str, ...], msg: str) -> None:
    res = run_cli("control", *args)
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert msg in res.stderr
    assert "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_empty_export_writes_nothing_to_the_cwd(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # --export "" was Path("") == Path("."): the C headers landed in the working directory
    monkeypatch.chdir(tmp_path)
    res = run_cli("control", "--scheme", "standard-irc", "--export", "")
    assert res.exit_code == 2
    assert list(tmp_path.iterdir()) == []


def test_plant_options_are_used_by_the_plant_they_belong_to() -> None:
    gains = ("--scheme", "standard-irc", "--k", "2000", "--p", "20", "--delta", "-0.1")
    res = run_cli(
        "control", "--plant", "ranges", "--sampling", "random", "--n-plants", "5", "--seed",
        "2", *gains,
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    # 5 random draws plus the nominal plant (family_from_ranges keeps it as plant 0)
    assert "Table 5.1 ranges (6 plants)" in res.stdout
    res = run_cli(
        "control", "--plant", "smartlink", "--pair", "2", "--tip-mass-scale", "1,2,3", *gains
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    assert "smart link pair 2 (3 plants)" in res.stdout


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
    (d,) = json.loads(res.stdout)["schemes"]
    # thesis section 5.4.1: >= 10 dB on mode 1 with the smart-link plants too
    assert d["attenuation_db"]["mode1"] >= 10.0


def test_unstable_sampled_design_warns_on_stderr_with_json(tmp_path: Path) -> None:
    # never silent: the JSON flags it and every warning also goes to stderr
    res = run_cli(
        "control", "--scheme", "modified-irc", "--k", "3000", "--p", "20", "--delta", "-0.1",
        "--shift-gain", "50", "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    (d,) = json.loads(res.stdout)["schemes"]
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
