"""Bad input never shows Python or numpy internals (issue 15 item 8): each of these exits 2
with one ``error:`` line on stderr and no ``np.float64(...)``, ``array([...])``, dtype or
traceback in it -- numbers are printed as a user wrote them."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from flexpkm._validation import check_array, describe
from flexpkm.errors import InputError
from tests.cli_helpers import run_cli

#: What a leaked internal looks like in a message.
LEAK = re.compile(r"np\.[a-z_]+\d*\(|array\(|dtype|Traceback|numpy\.|<class |object at 0x")

#: ``{tmp}`` is a directory with the files of :func:`files`.
BAD = [
    ["shapes", "--mass-ratio", "-1"],
    ["shapes", "--mass-ratio", "nan"],
    ["shapes", "--mass-ratio", "1e300"],
    ["shapes", "--rotary-inertia-ratio", "-0.5"],
    ["shapes", "--mass-ratio", "logspace:1:0:3"],
    ["modes", "--model", "mmt", "--pose", "0.1,0.1"],
    ["modes", "--model", "mmt", "--pose", "a,b,c"],
    ["modes", "--model", "mmt", "--pose", "9,9,9"],
    ["modes", "--model", "prototype3", "--joints", "1e9,0,0,0,0,0"],
    ["modes", "--model", "mmt", "--set", "structure.servo_stiffness=-1"],
    ["modes", "--model", "mmt", "--set", "structure.servo_stiffness=nan"],
    ["frf", "--fmax-hz", "nan"],
    ["frf", "--n-freq", "abc"],
    ["frf", "--model", "mmt", "--pose", "0,0,inf"],
    ["frf", "--model", "prototype3", "--set", "structure.servo_stiffness=1e400"],
    ["smartlink", "--tip-mass-scale", "nan"],
    ["smartlink", "--set", "beam.length=abc"],
    ["smartlink", "--sweep", "beam.thickness=-1,-2"],
    ["smartlink", "--sweep", "pzt.1.center=0.07,0.2"],
    ["control", "--fs-hz", "nan"],
    ["control", "--k", "2000", "--p", "nan", "--delta", "-0.1"],
    ["control", "--tip-mass-scale", "5,1"],
    ["control", "--zeta-range", "-1,2"],
    ["control", "--plant", "table51", "--scheme", "standard-irc", "--k", "1e300", "--p", "0",
     "--delta", "-0.2"],
    ["control", "--plant", "ranges", "--plant-ranges", "{tmp}/ranges.toml"],
    ["rt", "--duration", "nan"],
    ["lobes", "--rpm", "-5:5:3"],
    ["redundancy", "roll", "--roll", "1e9:2e9:3"],
    ["redundancy", "path", "--path", "{tmp}/path_nan.csv", "--roll", "-10:10:3"],
    ["simulate", "--model", "mmt", "--impulse", "1,2"],
    ["simulate", "--model", "mmt", "--damping", "1.5", "--impulse", "1e-3,0,0"],
    # the times of a CSV are numpy numbers: this one printed "t = np.float64(0.05) s"
    ["simulate", "--model", "mmt", "--trajectory", "{tmp}/traj.csv", "--t-end", "0.01"],
    ["ema", "simulate-test", "--model", "prototype3", "--hits", "0", "--out", "{tmp}/h.uff"],
    ["sweep", "run", "--grid", "x=1:0:0", "--out", "{tmp}/s.zarr"],
]  # fmt: skip


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("bad_inputs")
    (tmp / "traj.csv").write_text(
        "t_s,theta1_deg,q1_m,theta2_deg,q2_m,theta3_deg,q3_m\n"
        "0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0\n0.05,0,0,0,0,0,0\n",
        encoding="utf-8",
    )
    (tmp / "path_nan.csv").write_text(
        "x,y,z,a_deg,b_deg\n0.002,0,0.302,2,0\nnan,0.002,0.302,0,2\n", encoding="utf-8"
    )
    (tmp / "ranges.toml").write_text(
        "[nominal]\nomega = [100.0, -5.0]\nresidues = [1.0, 2.0]\n", encoding="utf-8"
    )
    return tmp


@pytest.mark.parametrize("args", BAD, ids=[" ".join(a) for a in BAD])
def test_bad_input_shows_no_internals(args: list[str], files: Path) -> None:
    res = run_cli(*(a.replace("{tmp}", str(files)) for a in args))
    assert res.exit_code == 2, (res.stdout, res.stderr)
    line = res.stderr.strip()
    assert line.startswith("error:") and len(line.splitlines()) == 1, line
    assert not LEAK.search(res.stderr + res.stdout), line


#: Errors that named the library's argument (``n_hits``, ``zeta``, ``shape``, ``k``, ``pose``
#: for a roll) instead of the option given, and what they say now.
NAMED = [
    (["shapes", "--mass-ratio", "1e300"], "--mass-ratio values must be <= 1e+12"),
    (["shapes", "--shape", "nope"], "--shape must be all or one of"),
    (["simulate", "--model", "mmt", "--damping", "1.5"], "--damping must be < 1"),
    (["simulate", "--model", "mmt", "--damping", "-1"], "--damping must be >= 0"),
    (["ema", "simulate-test", "--model", "prototype3", "--hits", "0"], "--hits must be >= 1"),
    (["ema", "simulate-test", "--model", "prototype3", "--hit", "tcp:w"],
     "--hit 'tcp:w': direction must be"),
    (["control", "--plant", "table51", "--scheme", "standard-irc", "--k", "1e300", "--p",
      "0", "--delta", "-0.2"], "--k must be <= 1e+12"),
    (["redundancy", "roll", "--roll", "1e9:2e9:3"], "--roll must lie within -360..360 deg"),
    (["modes", "--model", "prototype3", "--pose", "0,0,0.3,1e300,0,0"],
     "--pose: a must lie within -360..360 deg"),
    (["frf", "--model", "mmt", "--pose", "2000,0,0.3"], "--pose: x must lie within -1000..1000 m"),
]  # fmt: skip


@pytest.mark.parametrize(("args", "message"), NAMED, ids=[" ".join(a) for a, _ in NAMED])
def test_the_error_names_the_option(args: list[str], message: str) -> None:
    res = run_cli(*args)
    assert res.exit_code == 2 and res.stderr.startswith(f"error: {message}"), res.stderr


def test_the_trajectory_times_are_printed_as_numbers(files: Path) -> None:
    res = run_cli("simulate", "--model", "mmt", "--trajectory", str(files / "traj.csv"))
    assert "line 4 (t = 0.05 s) does not follow line 3 (t = 0.1 s)" in res.stderr


def test_describe_prints_numpy_values_as_python_ones() -> None:
    assert describe(np.float64(-222.63)) == "-222.63"
    assert describe(np.int64(3)) == "3"
    assert describe(np.array([1.0, 2.5])) == "[1.0, 2.5]"
    assert describe((np.float64(1.0), np.str_("z"))) == "(1.0, 'z')"
    assert describe("abc") == "'abc'" and describe(np.float64("nan")) == "nan"
    assert describe(list(range(100))).endswith("...") and len(describe(list(range(100)))) == 60
    for value, shown in (([1.0, np.nan], "got nan"), (np.array([1.0, -2.0]), "got -2.0")):
        with pytest.raises(InputError, match=re.escape(shown) + "$"):
            check_array("x", value, lo=0.0)
