"""``flexpkm rt``: JSON keys of issue 13, bad input -> one line, exit 2."""

from __future__ import annotations

import json
import shutil

import pytest

from tests.cli_helpers import run_cli

needs_cc = pytest.mark.skipif(shutil.which("cc") is None, reason="no system C compiler")


@needs_cc
@pytest.mark.slow
def test_rt_pkm_link_json() -> None:
    res = run_cli(
        "rt",
        "--scheme",
        "modified-irc",
        "--plant",
        "pkm-link",
        "--duration",
        "3",
        "--deterministic-only",
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    out = json.loads(res.stdout)
    for key in (
        "fs_hz",
        "steps",
        "deadline_misses",
        "latency_us",
        "compute_ns_per_step",
        "max_abs_diff_vs_python",
        "attenuation_db",
    ):
        assert key in out
    assert out["fs_hz"] == 4000.0 and out["steps"] == 12000
    assert out["max_abs_diff_vs_python"] < 1e-9
    att = out["attenuation_db"]["mode3"]
    assert att["measured"] == pytest.approx(att["predicted"], abs=1e-6)
    assert out["configuration"] == "T52-Home" and out["plant"] == "pkm-link"
    assert out["plant_set"]["type"] == "configuration set"
    assert out["stable_for_all_plants"] is True


@needs_cc
@pytest.mark.slow
def test_rt_smartlink_default_with_feedthrough() -> None:
    """The default plant: the [E] smart link's 1x member with the static correction, a
    feed-through D the C program carries (Dy on the output, Dm = 0 behind the filter):
    the C run equals the Python loop, the measured attenuation of the (well excited,
    fast-settling) mode 3 band equals the prediction."""
    res = run_cli("rt", "--duration", "2", "--deterministic-only", "--json")
    assert res.exit_code == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["plant"] == "smartlink" and out["plant_set"]["type"] == "tip-mass family"
    assert out["max_abs_diff_vs_python"] < 1e-9
    att = out["attenuation_db"]["mode3"]
    assert att["measured"] == pytest.approx(att["predicted"], abs=1e-3)


@needs_cc
def test_rt_table51_timed_and_emit(tmp_path: object) -> None:
    res = run_cli(
        "rt",
        "--plant",
        "table51",
        "--duration",
        "0.5",
        "--no-fifo",
        "--no-mlock",
        "--emit",
        str(tmp_path),
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    out = json.loads(res.stdout)
    assert set(out["latency_us"]) == {"p50", "p99", "max"}  # values not asserted
    assert out["max_abs_diff_vs_python"] < 1e-9 and out["sched_fifo"] is False
    assert out["emitted"].endswith("libflexpkm_rt.a")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--plant", "pkm-link", "--link", "2"), "link 2 of 'prototype3_smartlink' is not a smart"),
        (("--plant", "pkm-link", "--configs", "T52-Home,XX"), "unknown configuration 'XX'"),
        (("--plant", "pkm-link", "--config", "T52-ZZ"), "--config 'T52-ZZ' is not one of"),
        (("--fs-hz", "-4000"), "--fs-hz must be > 0"),
        (("--plant", "table51", "--link", "1"), "--link applies to --plant pkm-link only"),
        (("--plant", "smartlink", "--config", "T52-Home"), "--config applies to --plant pkm-link"),
        (("--plant", "smartlink", "--configs", "Home"), "--configs applies to --plant pkm-link"),
        (("--plant", "pkm-link", "--fs-hz", "2000"), "--fs-hz must be > 2 x the highest"),
        (("--scheme", "fast-irc"), "--scheme must be one of"),
        (("--chirp-hz", "0,1,2"), "--chirp-hz expects f0,f1"),
    ],
)
def test_rt_bad_input(args: tuple[str, ...], message: str) -> None:
    res = run_cli("rt", *args, "--duration", "0.5", "--json")
    assert res.exit_code == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], res.stderr


def test_rt_missing_compiler(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CC", "no-such-compiler-flexpkm")
    res = run_cli("rt", "--plant", "table51", "--json")
    assert res.exit_code == 2
    assert res.stderr.strip().splitlines() == [
        "error: no C compiler: flexpkm rt builds its program with the system C compiler "
        "('no-such-compiler-flexpkm' not found); install gcc or clang, or set CC"
    ]
