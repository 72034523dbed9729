"""``flexpkm control`` (issues 5 and 10), run in-process."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import run_cli

QUICK = ("--n-check", "30", "--no-rate-search")


@pytest.mark.slow
def test_json_of_the_tuned_comparison(tmp_path: Path) -> None:
    res = run_cli(
        "control", "--scheme", "standard-irc", *QUICK, "--json",
        "--export", str(tmp_path / "exp"), "--plot", str(tmp_path / "s.png"),
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["plant_set"]["type"] == "tip-mass family"
    assert data["sampled_loop"]["fs_hz"] == 4000.0
    (d,) = data["designs"]
    assert d["scheme"] == "standard-irc"
    assert set(d["attenuation_db"]) == {"mode1", "mode3"}
    assert isinstance(d["stable_for_all_plants"], bool)
    for key in ("continuous", "sampled"):
        assert key in d["stability"]
    assert "established_by" in d["stability"]["sampled"]
    assert (tmp_path / "s.png").stat().st_size > 1000
    sos = json.loads((tmp_path / "exp" / "standard_irc.json").read_text())["sos"]
    assert len(sos[0]) == 6
    assert "standard_irc_step" in (tmp_path / "exp" / "standard_irc.h").read_text()


def test_given_gains_are_evaluated_not_tuned() -> None:
    res = run_cli(
        "control", "--plant", "table51", "--scheme", "modified-irc", "--k", "200", "--p", "0",
        "--delta", "-0.25", "--shift-gain", "0.2", "--n-check", "20", "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    (d,) = json.loads(res.stdout)["designs"]
    assert d["gains"] == {"k_rad_s": 200.0, "p_rad_s": 0.0, "delta_v_per_v": -0.25, "K": 0.2}
    assert d["plant_set"]["type"] == "box"


def test_ranges_file_table(tmp_path: Path) -> None:
    res = run_cli(
        "control", "--plant-ranges", "examples/my_ranges.toml", "--target-modes", "1",
        "--scheme", "standard-irc", "--k", "200", "--p", "0", "--delta", "-0.2",
        "--n-check", "10",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    assert "my_ranges" in res.stdout


@pytest.mark.parametrize(
    ("text", "msg"),
    [
        ('[nominal]\nomega = [1.0]\nresidues = [1.0]\n[heavy]\nomega = [2.0]\nresidues = [1.0]\n'
         '[damping]\nzeta = "x"\n', "[damping]: zeta must be a finite number"),
        ('[nominal]\nomega = [100.0, 500.0]\nresidues = [1.0, 1.0]\n[heavy]\n'
         'omega = [200.0, 600.0]\nresidues = [1.0, 1.0]\n[damping]\nzeta = [0.01]\n',
         "zeta has 1 values, expected 2"),
        ('[nominal]\nomega = [100.0, 500.0]\nresidues = [1.0]\n[heavy]\nomega = [200.0, 600.0]\n'
         'residues = [1.0, 1.0]\n', "residues has 1 values, expected 2"),
        ('[nominal]\nomega = [100.0]\nresidues = [1.0]\n[heavy]\nomega = [200.0]\n'
         'residues = [1.0]\nzeta = 0.01\n', "unknown key 'zeta' in [heavy]"),
        ("not toml [", "is not valid"),
        ('[nominal]\nomega = [100.0]\nresidues = [1.0]\n', "needs a second table"),
    ],
)  # fmt: skip
def test_bad_ranges_file_exits_2_with_one_line(tmp_path: Path, text: str, msg: str) -> None:
    p = tmp_path / "r.toml"
    p.write_text(text)
    res = run_cli("control", "--plant-ranges", str(p), "--target-modes", "1")
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert msg in res.stderr and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr


@pytest.mark.parametrize(
    ("args", "msg"),
    [
        (("--scheme", "lqr"), "--scheme"),
        (("--fs-hz", "1000"), "--fs-hz must be > 2 x the highest targeted"),
        (("--plant", "table51", "--fs-hz", "1000"), "--fs-hz must be > 2 x"),
        (("--k", "100"), "--k, --p and --delta"),
        (("--plant", "beam"), "--plant"),
        (("--plant", "ranges"), "--plant ranges needs --plant-ranges"),
        (("--target-modes", "1.5"), "integers"),
        (("--plant", "table51", "--set", "tip.mass=0.02"), "--set applies to --plant smartlink"),
        (("--plant", "table51", "--pair", "1"), "--pair applies to --plant smartlink or pkm-link"),
        (("--plant", "table51", "--tip-mass-scale", "1,4"), "--tip-mass-scale applies to"),
        (("--plant", "table51", "--mimo"), "--mimo applies to --plant smartlink"),
        (("--tip-mass-scale", "1e300,1e301"), "--tip-mass-scale values must be >= 0"),
        (("--tip-mass-scale", "4,1"), "--tip-mass-scale expects LO <= HI"),
        (("--tip-mass-scale", "1"), "--tip-mass-scale expects two values"),
        (("--tip-mass-scale", "nan,1"), "--tip-mass-scale"),
        (("--zeta-range", "0,0.1"), "--zeta-range values must be > 0"),
        (("--zeta-range", "0.1,2"), "--zeta-range values must be >= 0 and <= 0.999"),
        (("--set", "tip.mass=1e300"), "tip"),
        (("--fs-hz", "1e300"), "--fs-hz must be <= 1e+07 Hz"),
        (("--fs-hz", "nan"), "--fs-hz must be a finite number"),
        (("--fs-hz", "-4000"), "--fs-hz must be > 0"),
        (("--pair", "99"), "--pair must be <= 3"),
        (("--pair", "0"), "--pair must be >= 1"),
        (("--modes", "0"), "--modes must be >= 1"),
        (("--target-modes", "1,1"), "--target-modes must be distinct"),
        (("--target-modes", "1,9"), "--target-modes must be <= 3"),
        (("--target-modes", "0"), "--target-modes must be >= 1"),
        (("--target-modes", ""), "--target-modes"),
        (("--export", ""), "--export expects a directory"),
        (("--model", ""), "model ''"),
        (("--mu", "1e300"), "--mu must be <= 1000"),
        (("--method", "bogus"), "--method must be one of zoh, tustin, prewarp"),
        (("--delay-samples", "-1"), "--delay-samples must be >= 0"),
        (("--aa-cutoff-hz", "0"), "--aa-cutoff-hz must be > 0"),
        (("--n-check", "-1"), "--n-check must be >= 0"),
        (("--seed", "-1"), "--seed must be >= 0"),
        (("--shift-gain", "1"), "--shift-gain is a given-design option"),
        (("--shift-gain", "0"), "--shift-gain must be > 0"),
        (("--scheme", "standard-irc", "--shift-gain", "1"), "--shift-gain applies to the"),
        (("--k", "-1", "--p", "20", "--delta", "-0.1"), "--k must be > 0"),
        (("--k", "2000", "--p", "nan", "--delta", "-0.1"), "--p must be a finite number"),
        (("--k", "2000", "--p", "20", "--delta", "-0.1"), "need --shift-gain"),
        (("--scheme", "standard-irc", "--k", "2000", "--p", "20", "--delta", "1e300"),
         "--delta must be <= 1e+12"),
        (("--plant-ranges", "/nonexistent.toml"), "cannot read the plant ranges file"),
    ],
)  # fmt: skip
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


def test_unstable_given_design_warns_and_require_stable_fails() -> None:
    args = ("control", "--plant", "table51", "--scheme", "modified-irc", "--k", "3000", "--p",
            "20", "--delta", "-0.3", "--shift-gain", "50", "--n-check", "10")  # fmt: skip
    res = run_cli(*args, "--json")
    assert res.exit_code == 0, res.stderr
    (d,) = json.loads(res.stdout)["designs"]
    assert d["stable_for_all_plants"] is False
    assert "NOT established stable" in res.stderr
    bad = run_cli(*args, "--require-stable")
    assert bad.exit_code == 2 and "--require-stable" in bad.stderr


def test_unwritable_export_dir_exits_2(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = run_cli(
        "control", "--plant", "table51", "--scheme", "standard-irc", "--k", "200", "--p", "0",
        "--delta", "-0.25", "--n-check", "5", "--export", str(blocker / "sub"),
    )  # fmt: skip
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert "--export" in res.stderr and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_pkm_link_json_has_the_mode_tables_per_configuration() -> None:
    """``--plant pkm-link --model prototype3 --configs Home,AA,BB,CC`` (issue 13 item 5):
    the comparison's JSON as for the other plants plus, per configuration, the open- and
    closed-loop mode table at 4 kHz and at the rate that works."""
    res = run_cli(
        "control", "--plant", "pkm-link", "--model", "prototype3",
        "--configs", "Home,AA,BB,CC", "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["plant_set"]["type"] == "configuration set"
    assert [d["scheme"] for d in data["designs"]] == [
        "standard-irc", "resonance-shifted-irc", "modified-irc"
    ]  # fmt: skip
    assert data["target_modes"] == [3]
    pk = data["pkm_link"]
    assert pk["model"] == "prototype3_smartlink" and pk["configurations"] == [
        "Home", "AA", "BB", "CC"
    ]  # fmt: skip
    for key in ("at_fs", "at_rate"):
        tables = pk["mode_tables"][key]
        assert [t["configuration"] for t in tables] == ["Home", "AA", "BB", "CC"]
        for t in tables:
            assert [m["name"] for m in t["modes"]] == ["joint 1", "joint 2", "bending"]
            for m in t["modes"]:
                assert set(m["open_loop"]) == {"freq_hz", "zeta", "peak_db"}
                assert {"freq_hz", "zeta", "peak_db"} <= set(m["closed_loop"])
        assert pk["certificate"][key]["proof"] is True
    assert data["rate_search"][0]["lowest_fs_hz"] > 4000.0
    assert pk["chirp"]["at_rate"]["amplifier_limit_v"] == 200.0


def _pathological_fs() -> str:
    """2 x the damped bending frequency of T52-Home: that mode sampled at a multiple of
    the Nyquist frequency (with --target-modes 1 the Nyquist check passes)."""
    from flexpkm.models import load_model
    from flexpkm.piezo.machine_link import pkm_link_family

    fam = pkm_link_family(load_model("prototype3_smartlink", kind="pkmlink"), ["T52-Home"])
    f = fam.family
    return repr(float(f.omega[0, 2] * (1 - f.zeta[0, 2] ** 2) ** 0.5 / np.pi))


@pytest.mark.parametrize(
    ("args", "msg"),
    [
        (("--configs", "Home,XX"), "unknown configuration 'XX'"),
        (("--configs", "Home,,AA"), "--configs expects a comma list"),
        (("--configs", "Home,Home"), "--configs must name distinct configurations"),
        (("--link", "2"), "link 2 of 'prototype3_smartlink' is not a smart link"),
        (("--fs-hz", "2500"), "--fs-hz must be > 2 x the highest targeted"),
        (("--target-modes", "1", "--configs", "T52-Home", "--fs-hz", "PATHOLOGICAL"),
         "pathological sampling"),
        (("--model", "smartlink"), "smartlink"),
        (("--tip-mass-scale", "1,2"), "--tip-mass-scale applies to --plant smartlink only"),
        (("--target-modes", "4"), "--target-modes must be <= 3"),
    ],
)  # fmt: skip
def test_pkm_link_bad_input_exits_2_with_one_line(args: tuple[str, ...], msg: str) -> None:
    args = tuple(_pathological_fs() if a == "PATHOLOGICAL" else a for a in args)
    res = run_cli("control", "--plant", "pkm-link", *args)
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert msg in res.stderr
    assert "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_pkm_link_options_need_the_pkm_link_plant() -> None:
    res = run_cli("control", "--plant", "table51", "--configs", "Home")
    assert res.exit_code == 2
    assert "--configs applies to --plant pkm-link only" in res.stderr


def test_a_failed_export_leaves_no_partial_set(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 15 item 6: a failed --export left 1 of 6 files.  The set is written aside and
    moved only when complete: a failure at the header, after the JSON is written, leaves
    the directory as it was (here: one earlier file, untouched), and no temporary
    directory behind."""
    import flexpkm.control as control

    real = control.export_c_header
    calls: list[int] = []

    def failing(dctrl, path, **kw):  # type: ignore[no-untyped-def]
        calls.append(1)
        if len(calls) == 1:
            raise OSError(28, "No space left on device")
        return real(dctrl, path, **kw)

    monkeypatch.setattr(control, "export_c_header", failing)
    out = tmp_path / "exp"
    out.mkdir()
    (out / "keep.txt").write_text("earlier result")
    res = run_cli(
        "control", "--plant", "table51", "--scheme", "modified-irc", "--k", "200",
        "--p", "0", "--delta", "-0.25", "--shift-gain", "0.2", "--n-check", "5",
        "--export", str(out),
    )  # fmt: skip
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert "--export" in res.stderr and "No space left" in res.stderr
    assert len(calls) == 1
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    monkeypatch.setattr(control, "export_c_header", real)
    ok = run_cli(
        "control", "--plant", "table51", "--scheme", "modified-irc", "--k", "200",
        "--p", "0", "--delta", "-0.25", "--shift-gain", "0.2", "--n-check", "5",
        "--export", str(out),
    )  # fmt: skip
    assert ok.exit_code == 0, ok.stderr
    names = sorted(p.name for p in out.iterdir())
    assert names == ["keep.txt", "modified_irc.h", "modified_irc.json"]


def test_pkm_link_table_lists_the_modes_of_every_configuration() -> None:
    """Issue 13 item 5 without --json: the per-configuration open- and closed-loop mode
    tables are printed too (they were only in the JSON), with the JSON's numbers."""
    res = run_cli("control", "--plant", "pkm-link")
    assert res.exit_code == 0, res.stderr
    js = run_cli("control", "--plant", "pkm-link", "--json")
    tables = json.loads(js.stdout)["pkm_link"]["mode_tables"]
    assert "PKM-link modes per configuration, sampled loop at --fs-hz" in res.stdout
    for rows in tables.values():
        for r in rows:
            assert r["configuration"] in res.stdout
            for m in r["modes"]:
                assert f"{m['closed_loop']['freq_hz']:.1f}" in res.stdout
                assert f"{m['attenuation_db']:.2f}" in res.stdout
