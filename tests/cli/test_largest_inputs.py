"""Every command with its largest allowed inputs, under a memory cap and a time limit
(issue 15 item 1).

Each case runs ``flexpkm ARGS`` in a subprocess whose address space is capped
(``resource.setrlimit(RLIMIT_AS)``, :data:`MEMORY_CAP`), and must end in one of three
ways, stated per case:

* ``refused`` — exit 2 before any long work, one stderr line naming the option (``--``)
  and the estimate (a number) that is over the limit;
* ``ran`` — exit 0 within :data:`RUN_LIMIT_S`;
* ``progress`` — a run that takes longer: still running (or done) after
  :data:`PROGRESS_WINDOW_S`, with progress lines on stderr although stderr is a pipe.

Never a traceback, a MemoryError, an exit status other than 0/2, or silence.
"""

from __future__ import annotations

import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from tests.cli.test_help import COMMANDS

#: Address-space cap of each run [bytes] (numpy, scipy and the FE models fit in it).
MEMORY_CAP = 2 * 2**30
#: A run expected to finish must do so within this [s].
RUN_LIMIT_S = 60.0
#: A long run must show progress within this [s] (progress lines every 1 s in the test).
PROGRESS_WINDOW_S = 8.0

_RUNNER = f"""
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, ({MEMORY_CAP}, {MEMORY_CAP}))
from flexpkm.cli import main
main(sys.argv[1:])
"""

#: (command path, arguments, expected outcome); ``{tmp}`` is a scratch directory.
CASES: list[tuple[str, str, str]] = [
    ("shapes", "shapes --shape all --mass-ratio logspace:1e-3:1e2:100000 --modes 50", "refused"),
    ("shapes", "shapes --shape all --mass-ratio logspace:1e-3:1e2:12500 --modes 50", "progress"),
    ("modes", "modes --model prototype3 --modes 500", "ran"),
    ("frf", "frf --model prototype3 --n-freq 20000 --modes 2000 --fmax-hz 1e6 --rotations", "ran"),
    ("model list", "model list", "ran"),
    ("model show", "model show prototype3", "ran"),
    ("smartlink", "smartlink --tip-mass-scale linspace:0:10:100000 --modes 40", "refused"),
    ("smartlink", "smartlink --tip-mass-scale linspace:0:10:20000", "progress"),
    ("smartlink", "smartlink --sweep pzt.1.center=linspace:0.03:0.04:100000 --modes 40", "refused"),
    ("simulate", "simulate --model mmt --t-end 1e6 --dt 1e-9", "refused"),
    ("simulate", "simulate --model mmt --t-end 199 --dt 1e-4", "progress"),
    ("simulate", "simulate --link spinup --t-end 1e6 --dt 1e-9", "refused"),
    ("redundancy roll", "redundancy roll --n-rolls 10000 --modes 500", "refused"),
    ("redundancy roll", "redundancy roll --n-rolls 10000 --modes 500 --branches model", "progress"),
    ("redundancy path", "redundancy path --path {tmp}/path.csv --roll -90:90:100000", "refused"),
    ("redundancy surrogate", "redundancy surrogate --n 100000 --modes 500", "refused"),
    ("redundancy surrogate", "redundancy surrogate --n 8000 --modes 500", "progress"),
    ("sweep path", "sweep path --path {tmp}/path.csv --roll -90:90:100000", "refused"),
    ("sweep surrogate", "sweep surrogate --n 100000 --modes 500", "refused"),
    ("redundancy architectures", "redundancy architectures --modes 500 --fmax-hz 1e5", "ran"),
    ("redundancy fidelity", "redundancy fidelity --modes 500 --fmax-hz 1e5", "ran"),
    ("lobes", "lobes --milling milling_1dof --rpm 1000:100000:20000 --method zoa", "ran"),
    ("lobes", "lobes --milling milling_1dof --rpm 1000:100000:20000 --method sdm", "progress"),
    (
        "lobes",
        "lobes --milling milling_1dof --rpm 1000:100000:20000 --method sdm --steps 2000",
        "refused",
    ),
    (
        "lobes",
        "lobes --model prototype3 --rpm 1000:100000:20000 --modes 500 --method sdm --steps 2000",
        "refused",
    ),
    ("lobes", "lobes --model prototype3 --rpm 1000:100000:20000 --modes 500", "refused"),
    ("ema simulate-test", "ema simulate-test --hits 10000", "refused"),
    ("ema simulate-test", "ema simulate-test --hits 200 --out {tmp}/h.uff", "progress"),
    ("ema simulate-test", "ema simulate-test --duration 1e4 --fs-hz 1e6", "refused"),
    # the inputs of these are files: their size is the user's; the largest options
    ("ema frf", "ema frf {tmp}/h1.uff --out {tmp}/f.uff", "ran"),
    ("ema fit", "ema fit {tmp}/h1.uff --band 1:5000 --max-order 400", "progress"),
    (
        "ema update",
        "ema update {tmp}/fit.json --config Home --points tcp,C --modes 500 --out {tmp}/u.toml",
        "ran",
    ),
    (
        "sweep run",
        "sweep run --grid x=-0.03:0.03:7000,y=-0.03:0.03:7000 --out {tmp}/big.zarr",
        "progress",
    ),
    (
        "sweep run",
        "sweep run --analysis chatter --grid x=-0.03:0.03:7000,y=-0.03:0.03:7000 "
        "--rpm 1000:100000:20000 --modes 2000 --out {tmp}/c.zarr",
        "refused",
    ),
    (
        "sweep run",
        "sweep run --analysis chatter --method sdm --grid x=-0.03:0.03:7000 "
        "--rpm 1000:100000:20000 --modes 2000 --out {tmp}/c.zarr",
        "refused",
    ),
    ("sweep show", "sweep show {tmp}/s.zarr", "ran"),
    ("sweep plot", "sweep plot {tmp}/s.zarr --out {tmp}/m.png", "ran"),
    ("report", "report --out {tmp}/report", "progress"),
    ("control", "control --n-check 100000 --modes 40 --scheme all", "refused"),
    ("control", "control --plant pkm-link --scheme all --n-check 100000", "refused"),
    ("control", "control --plant pkm-link --scheme all --n-check 6500", "progress"),
    ("rt", "rt --duration 600 --fs-hz 1e6", "refused"),
    ("rt", "rt --plant table51 --duration 600", "progress"),
]

#: Commands whose largest inputs are not driven here yet, and why.
NOT_YET: dict[str, str] = {}


def _env() -> dict[str, str]:
    return dict(
        os.environ,
        OPENBLAS_NUM_THREADS="1",
        OMP_NUM_THREADS="1",
        MPLBACKEND="Agg",
        FLEXPKM_PROGRESS_INTERVAL_S="1",
    )


def _run(args: list[str], cwd: Path, window: float) -> tuple[str, int | None, str]:
    """``(state, exit status, stderr)``; state is "exited" or "running" (then killed)."""
    p = subprocess.Popen(
        [sys.executable, "-c", _RUNNER, *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=_env(),
        cwd=cwd,
    )
    try:
        _, err = p.communicate(timeout=window)
        return "exited", p.returncode, err
    except subprocess.TimeoutExpired:
        p.kill()
        _, err = p.communicate()
        return "running", None, err


def _judge(args: str, expect: str, cwd: Path) -> str | None:
    """None when the run behaved as ``expect``; else what went wrong."""
    argv = args.replace("{tmp}", str(cwd)).split()
    window = PROGRESS_WINDOW_S if expect == "progress" else RUN_LIMIT_S
    state, code, err = _run(argv, cwd, window)
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    if "Traceback" in err or "MemoryError" in err:
        return f"{args}: crashed: {lines[-1] if lines else ''}"
    if expect == "refused":
        if state != "exited" or code != 2:
            return f"{args}: not refused ({state}, exit {code})"
        if len(lines) != 1 or not lines[0].startswith("error: --"):
            return f"{args}: the refusal is not one line naming the option: {lines}"
        if not any(ch.isdigit() for ch in lines[0]):
            return f"{args}: the refusal states no estimate: {lines[0]}"
        return None
    if expect == "ran":
        if state != "exited" or code != 0:
            return f"{args}: did not finish within {window:g} s ({state}, exit {code}): {lines}"
        return None
    # progress: a long run shows a sign of life on a pipe
    if state == "exited" and code != 0:
        return f"{args}: exit {code}: {lines}"
    if state == "running" and not lines:
        return f"{args}: no progress on stderr after {window:g} s"
    return None


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Input files of the cases: a tool path, a hammer test, its fit, a sweep store."""
    from tests.reference import json_schemas as js

    tmp = js.setup(tmp_path_factory.mktemp("largest"))
    (tmp / "h1.uff").write_bytes((tmp / "hammer.uff").read_bytes())
    return tmp


@pytest.mark.slow
def test_largest_allowed_inputs_run_with_progress_or_are_refused(scratch: Path) -> None:
    with ThreadPoolExecutor(max_workers=2) as pool:
        problems = list(pool.map(lambda c: _judge(c[1], c[2], scratch), CASES))
    bad = [p for p in problems if p is not None]
    assert not bad, "\n".join(bad)


def test_every_command_has_a_largest_input_case() -> None:
    driven = {c for c, _, _ in CASES}
    names = {" ".join(p) for p, _ in COMMANDS}
    assert driven <= names, driven - names
    assert names - driven == set(NOT_YET), names - driven - set(NOT_YET)
    for cmd, args, expect in CASES:
        assert args.split()[: len(cmd.split())] == cmd.split(), args
        assert expect in ("refused", "ran", "progress")
