"""Running sweeps: the stored Dataset, never overwriting, resuming, every engine alike."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flexpkm.errors import InputError
from flexpkm.sweep import (
    STATUS,
    Block,
    Dask,
    Engine,
    ProcessPool,
    Serial,
    compute_block,
    evaluate_point,
    open_sweep,
    run_sweep,
)
from tests.sweep._helpers import assert_same_results, small_spec


class _StopAfter(Engine):
    """Serial, but the driver 'dies' after ``n`` blocks (what a kill leaves behind)."""

    def __init__(self, n: int) -> None:
        self.n = n

    def run(self, spec: Any, blocks: Sequence[Block], on_done: Any) -> None:
        for k, b in enumerate(blocks):
            if k == self.n:
                raise KeyboardInterrupt
            on_done(b, compute_block(spec, b))

    def describe(self) -> str:
        return "stop-after"


def test_dataset_layout_units_and_provenance(tmp_path: Path) -> None:
    spec = small_spec(3, 2, q_hi=0.06)
    out = tmp_path / "s.zarr"
    summary = run_sweep(spec, out, engine=Serial(), block_points=2)
    assert summary.to_dict() == {
        "points": 6,
        "done": 6,
        "infeasible": 2,
        "elapsed_s": summary.seconds,
        "out": str(out),
    }
    assert summary.reasons["joint_limits"] == 2
    assert summary.computed == 6
    ds = open_sweep(out)
    assert ds["status"].dims == ("q1", "theta1")
    assert ds["min_dynamic_stiffness"].dims == ("q1", "theta1", "direction")
    assert ds["natural_frequency"].dims == ("q1", "theta1", "mode")
    assert ds["pose"].dims == ("q1", "theta1", "pose_coordinate")
    assert ds["joints"].dims == ("q1", "theta1", "joint")
    assert list(ds["direction"].values) == ["x", "y", "z"]
    assert list(ds["joint"].values) == ["theta1", "q1", "theta2", "q2", "theta3", "q3"]
    assert ds["q1"].attrs["units"] == "m"
    assert ds["theta1"].attrs["units"] == "rad"
    assert ds["min_dynamic_stiffness"].attrs["units"] == "N m-1"
    assert ds["dominant_frequency"].attrs["units"] == "Hz"
    assert ds["status"].dtype == np.int8
    assert ds["status"].attrs["flag_meanings"].split() == list(STATUS.values())
    assert ds.attrs["spec"]["model"]["name"] == "prototype3"
    assert ds.attrs["spec"]["model"]["link"]["length"] == spec.model.link.length
    assert ds.attrs["flexpkm_version"]
    assert ds.attrs["fingerprint"] == spec.fingerprint
    assert ds["status"].chunks == ((1, 1, 1), (2,))  # blocks of 2 points, theta1 whole
    # every stored point is the point evaluated alone
    for idx in np.ndindex(*spec.shape):
        res = evaluate_point(spec, idx)
        assert int(ds["status"].values[idx]) == res.status
        for k, v in res.values.items():
            np.testing.assert_array_equal(ds[k].values[idx], v)


def test_plain_xarray_reads_the_coordinates_intact(tmp_path: Path) -> None:
    """``xr.open_zarr`` with its defaults (CF masking on) reads a 0 coordinate as 0.

    Zarr's default fill value is 0: a coordinate array stored with it opens as NaN where
    the value is 0 (theta1 = 0 here, mode 0), so a user's ``ds.sel(theta1=0)`` would fail.
    """
    import xarray as xr

    spec = small_spec(2, 3)  # theta1 = -10, 0, 10 deg
    out = tmp_path / "s.zarr"
    run_sweep(spec, out, engine=Serial())
    ds = xr.open_zarr(str(out))
    np.testing.assert_array_equal(ds["theta1"].values, np.deg2rad([-10.0, 0.0, 10.0]))
    np.testing.assert_array_equal(ds["mode"].values, np.arange(8))
    assert list(ds["direction"].values) == ["x", "y", "z"]
    ref = open_sweep(out)
    np.testing.assert_array_equal(
        ds["min_dynamic_stiffness"].sel(theta1=0.0).values,
        ref["min_dynamic_stiffness"].sel(theta1=0.0).values,
    )


def test_existing_result_is_never_overwritten_unless_asked(tmp_path: Path) -> None:
    out = tmp_path / "s.zarr"
    run_sweep(small_spec(2, 2), out, engine=Serial())
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    with pytest.raises(InputError, match="already holds a sweep.*--resume.*--overwrite"):
        run_sweep(small_spec(2, 2), out, engine=Serial())
    with pytest.raises(InputError, match="holds a different sweep"):
        run_sweep(small_spec(2, 3), out, engine=Serial(), resume=True)
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    s = run_sweep(small_spec(2, 3), out, engine=Serial(), overwrite=True)
    assert s.points == 6
    assert open_sweep(out).sizes["theta1"] == 3
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("keep")
    for flag in ({}, {"overwrite": True}):
        with pytest.raises(InputError, match="is not a flexpkm sweep"):
            run_sweep(small_spec(2, 2), other, engine=Serial(), **flag)  # type: ignore[arg-type]
    assert (other / "notes.txt").read_text() == "keep"
    assert not list(tmp_path.glob(".*")), "staging directories left behind"


def test_resume_recomputes_only_what_is_missing(tmp_path: Path) -> None:
    spec = small_spec(3, 3, q_hi=0.06)
    ref = tmp_path / "ref.zarr"
    run_sweep(spec, ref, engine=Serial(), block_points=2)
    out = tmp_path / "cut.zarr"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, engine=_StopAfter(3), block_points=2)
    st = open_sweep(out)["status"].values
    # blocks (1, 2): q1 row 0 as 2 + 1 points, then 2 points of row 1
    np.testing.assert_array_equal(st != -1, [[1, 1, 1], [1, 1, 0], [0, 0, 0]])
    # a second attempt without --resume refuses; with it, only the rest is computed
    with pytest.raises(InputError, match="--resume"):
        run_sweep(spec, out, engine=Serial(), block_points=2)
    s = run_sweep(spec, out, engine=Serial(), resume=True, block_points=5)
    assert s.computed == 9 - 5
    assert s.done == 9
    assert_same_results(open_sweep(out).load(), open_sweep(ref).load())
    again = run_sweep(spec, out, engine=Serial(), resume=True)
    assert again.computed == 0


def test_resume_of_a_missing_store_starts_afresh(tmp_path: Path) -> None:
    s = run_sweep(small_spec(1, 2), tmp_path / "new.zarr", engine=Serial(), resume=True)
    assert (s.points, s.done, s.computed) == (2, 2, 2)


def test_bad_run_arguments(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="either resume or overwrite"):
        run_sweep(small_spec(1, 1), tmp_path / "x.zarr", resume=True, overwrite=True)
    with pytest.raises(InputError, match="spec must be a SweepSpec"):
        run_sweep("spec", tmp_path / "x.zarr")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="tcp://HOST:PORT"):
        Dask(address="localhost")
    with pytest.raises(InputError, match="workers"):
        ProcessPool(workers=0)


@pytest.mark.slow
def test_serial_pool_and_dask_give_the_same_dataset(tmp_path: Path) -> None:
    spec = small_spec(4, 3, q_hi=0.06)
    results = {}
    for name, engine in (
        ("serial", Serial()),
        ("pool", ProcessPool(workers=2)),
        ("dask", Dask(n_workers=2)),
    ):
        out = tmp_path / f"{name}.zarr"
        s = run_sweep(spec, out, engine=engine, block_points=2)
        assert s.done == 12
        assert s.engine.startswith(name)
        results[name] = open_sweep(out).load()
    assert_same_results(results["pool"], results["serial"])
    assert_same_results(results["dask"], results["serial"])
    json.dumps(results["serial"].attrs)  # the provenance is plain JSON


def test_pool_workers_start_with_single_threaded_blas(monkeypatch: pytest.MonkeyPatch) -> None:
    """While the pool starts its workers, the BLAS/OpenMP thread counts are 1 unless the
    user set them (the workers read them at import); the driver's environment is restored."""
    from flexpkm.sweep import engines

    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    monkeypatch.setenv("OMP_NUM_THREADS", "3")
    with engines._worker_environment():
        assert os.environ["OPENBLAS_NUM_THREADS"] == "1"
        assert os.environ["OMP_NUM_THREADS"] == "3"  # the user's choice stands
    assert "OPENBLAS_NUM_THREADS" not in os.environ
    assert os.environ["OMP_NUM_THREADS"] == "3"
