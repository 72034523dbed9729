"""Regenerate the CLI behaviour snapshot: the ``--json`` of every README example.

The snapshot pins the numbers every command prints, so that a refactoring (issue 8: the
redesign of the layers) can prove it changed no behaviour: ``tests/test_cli_snapshot.py``
re-runs each command and compares every number to 1e-12 (relative, with an absolute floor
of 1e-12 times the largest magnitude in the same array) and every string exactly.

A deliberate change of the numbers (a new model parameter set, a corrected method)
regenerates the snapshot with this script in the same commit, and says why there.

Run from the repository root (optionally with the names to regenerate, ``report``,
``examples`` or a command name of :data:`COMMANDS`)::

    .venv/bin/python -m tests.reference.cli_snapshot [NAME ...]
"""

from __future__ import annotations

import gzip
import json
import os
import re
import sys
from pathlib import Path

# The same BLAS threading as ``make test`` (threaded BLAS rounds differently).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

HERE = Path(__file__).parent / "cli_snapshot"

#: Every README example (and the capability table's), with ``--json`` appended; ``--plot``
#: and ``--export`` are dropped (files, not numbers).
COMMANDS: dict[str, list[str]] = {
    "shapes_all_logspace": ["shapes", "--shape", "all", "--mass-ratio", "logspace:1e-3:1e2:200"],
    "shapes_pinned_mass": [
        "shapes",
        "--shape",
        "pinned-mass",
        "--mass-ratio",
        "0.01,1,50",
        "--rotary-inertia-ratio",
        "0.01",
    ],
    "shapes_fixed_mass": ["shapes", "--shape", "fixed-mass", "--mass-ratio", "1", "--modes", "4"],
    "modes_mmt_pose": ["modes", "--model", "mmt", "--pose", "0.002,0.001,0.13"],
    "modes_prototype3_AA": ["modes", "--model", "prototype3", "--config", "AA"],
    "modes_portal_frame": ["modes", "--frame", "portal_frame"],
    "frf_prototype3_joints_direct": [
        "frf",
        "--model",
        "prototype3",
        "--joints",
        "15,0.02,-15,0,15,0",
        "--method",
        "direct",
    ],
    "frf_prototype2_BB": ["frf", "--model", "prototype2", "--config", "BB", "--fmax-hz", "1000"],
    "smartlink_uniform": ["smartlink", "--uniform", "--modes", "5"],
    "smartlink_sweep": [
        "smartlink",
        "--tip-mass-scale",
        "linspace:0:10:11",
        "--sweep",
        "pzt.1.center=linspace:0.03:0.04:5",
    ],
    "smartlink_pair1": ["smartlink", "--tip-mass-scale", "1,4", "--pair", "1"],
    "control_smartlink": [
        "control",
        "--plant",
        "smartlink",
        "--tip-mass-scale",
        "1,4",
        "--pair",
        "1",
    ],
    "control_all_4k": ["control", "--scheme", "all", "--fs-hz", "4000"],
    "redundancy_roll_prototype3": [
        "redundancy",
        "roll",
        "--model",
        "prototype3",
        "--pose",
        "0.01,0,0.30,0,0,0",
    ],
    "lobes_milling_1dof": ["lobes", "--milling", "milling_1dof", "--rpm", "5000:25000:200"],
    "control_pkm_link": [
        "control",
        "--plant",
        "pkm-link",
        "--model",
        "prototype3",
        "--configs",
        "Home,AA,BB,CC",
    ],
    "model_show_mmt": ["model", "show", "mmt"],
    "ema_simulate_test_prototype3_home": [
        "ema",
        "simulate-test",
        "--model",
        "prototype3",
        "--config",
        "Home",
        "--points",
        "tcp,C",
        "--hit",
        "tcp:x",
        "--hit",
        "tcp:z",
    ],
}


def run(args: list[str]) -> object:
    """Run ``flexpkm ARGS --json`` in-process and parse its stdout."""
    from tests.cli_helpers import run_cli

    res = run_cli(*args, "--json")
    if res.exit_code != 0:
        raise RuntimeError(f"flexpkm {' '.join(args)} exited {res.exit_code}: {res.stderr}")
    return json.loads(res.stdout)


def load(name: str) -> object:
    """The stored output of command ``name``."""
    with gzip.open(HERE / f"{name}.json.gz", "rt", encoding="utf-8") as fh:
        return json.load(fh)


def report_text(index: Path) -> str:
    """The report's HTML without its generation time stamp and timings (numbers stay)."""
    page = index.read_text(encoding="utf-8")
    page = re.sub(r"generated \d{4}-\d\d-\d\d \d\d:\d\d", "generated <time>", page)
    return re.sub(r"Built in \d+\.\d+ s\.", "Built in <t> s.", page)


EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("[0-9][0-9]_*.py"))


def example_stdout(script: Path, cwd: Path) -> str:
    """What an example prints (run in ``cwd``, as ``tests/test_examples.py`` does)."""
    import subprocess

    env = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run(
        [sys.executable, str(script)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
    )
    return proc.stdout


def main() -> int:
    import tempfile

    from flexpkm.report import build_report

    only = set(sys.argv[1:])  # names to regenerate (default: everything)
    HERE.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        if not only or "report" in only:
            text = report_text(build_report(Path(tmp) / "rep", quick=True))
            (HERE / "report_quick.html").write_text(text, encoding="utf-8")
        if not only or "examples" in only:
            examples = {p.name: example_stdout(p, Path(tmp)) for p in EXAMPLES}
            (HERE / "examples_stdout.json").write_text(
                json.dumps(examples, indent=1, sort_keys=True), encoding="utf-8"
            )
    for name, args in COMMANDS.items():
        if only and name not in only:
            continue
        text = json.dumps({"args": args, "output": run(args)}, sort_keys=True)
        target = HERE / f"{name}.json.gz"
        if target.exists() and gzip.decompress(target.read_bytes()).decode("utf-8") == text:
            continue  # unchanged: keep the file byte for byte
        # mtime=0: the same output gives the same bytes
        target.write_bytes(gzip.compress(text.encode("utf-8"), compresslevel=9, mtime=0))
        print(name, file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
