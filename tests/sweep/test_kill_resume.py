"""A real sweep killed mid-way (SIGKILL of the driver, or of a pool worker) loses nothing:
``--resume`` recomputes only the pending blocks, and the result is identical to an
uninterrupted run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import zarr

from flexpkm.sweep import open_sweep
from tests.cli_helpers import run_cli
from tests.sweep._helpers import assert_same_results

GRID = "q1=-0.02:0.03:6,theta1=-10:10:10"  # 60 points
ARGS = ("--grid", GRID, "--modes", "8", "--n-freq", "100", "--batch", "2", "--quiet")


def _start(out: Path, *extra: str) -> subprocess.Popen[bytes]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    return subprocess.Popen(
        [sys.executable, "-m", "flexpkm.cli", "sweep", "run", "--out", str(out), *ARGS, *extra],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )


def _done_points(out: Path) -> int:
    try:
        st = zarr.open_array(str(out / "status"), mode="r", zarr_format=2)[...]
    except Exception:  # the store is not created yet
        return 0
    return int(np.count_nonzero(st != -1))


def _wait_for(out: Path, proc: subprocess.Popen[bytes], at_least: int) -> int:
    t0 = time.monotonic()
    while time.monotonic() - t0 < 120:
        n = _done_points(out)
        if n >= at_least:
            return n
        if proc.poll() is not None:
            break
        time.sleep(0.005)
    raise AssertionError(f"the sweep did not get to {at_least} points (exit {proc.poll()})")


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _reference(tmp_path: Path) -> object:
    ref = tmp_path / "ref.zarr"
    res = run_cli("sweep", "run", "--out", str(ref), *ARGS, "--serial", "--json")
    assert res.exit_code == 0, res.stderr
    return open_sweep(ref).load()


@pytest.mark.slow
def test_sigkill_of_the_driver_then_resume_is_identical(tmp_path: Path) -> None:
    out = tmp_path / "killed.zarr"
    proc = _start(out, "--serial")
    try:
        _wait_for(out, proc, 4)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(30)
    assert proc.returncode == -signal.SIGKILL
    done = _done_points(out)
    assert 4 <= done < 60, done  # killed mid-way
    # a plain re-run refuses to touch it
    again = run_cli("sweep", "run", "--out", str(out), *ARGS, "--serial")
    assert again.exit_code == 2
    assert "--resume" in again.stderr
    res = run_cli("sweep", "run", "--out", str(out), *ARGS, "--serial", "--resume", "--json")
    assert res.exit_code == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["points"] == summary["done"] == 60
    resumed = open_sweep(out).load()
    assert_same_results(resumed, _reference(tmp_path))
    # nothing finished was recomputed: a second resume computes nothing
    res2 = run_cli("sweep", "run", "--out", str(out), *ARGS, "--serial", "--resume")
    assert res2.exit_code == 0
    assert "0 computed now" in res2.stdout


@pytest.mark.slow
def test_sigkill_of_a_pool_worker_is_retried(tmp_path: Path) -> None:
    out = tmp_path / "pool.zarr"
    proc = _start(out, "--workers", "2")
    try:
        _wait_for(out, proc, 2)
        workers = [c for k in _children(proc.pid) for c in _children(k)]  # forkserver's
        assert workers, "no pool worker found"
        os.kill(workers[0], signal.SIGKILL)
        _, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(30)
    assert proc.returncode == 0, err.decode()
    ds = open_sweep(out).load()
    assert int((ds["status"] == 7).sum()) == 0  # no block given up
    assert_same_results(ds, _reference(tmp_path))
