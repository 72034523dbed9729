"""``flexpkm sweep run/show/plot``: JSON, files, and one clear error (exit 2) for bad input."""

from __future__ import annotations

import json
import socket
from pathlib import Path

import numpy as np
import pytest

from flexpkm.sweep import open_sweep, sweep_statistics, workspace_map
from tests.cli_helpers import run_cli

SMALL = ("--modes", "8", "--n-freq", "100", "--quiet")


def _run(*args: str) -> object:
    return run_cli("sweep", "run", *args, *SMALL)


def _error_line(res: object) -> str:
    assert res.exit_code == 2, (res.stdout, res.stderr)  # type: ignore[attr-defined]
    err: str = res.stderr  # type: ignore[attr-defined]
    assert err.startswith("error:"), err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    return err


def test_run_show_plot(tmp_path: Path) -> None:
    out = tmp_path / "xy.zarr"
    res = _run(
        "--grid",
        "x=-0.03:0.03:3,y=-0.02:0.02:2,z=0.3",
        "--roll",
        "0:10:2",
        "--out",
        str(out),
        "--serial",
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    summary = json.loads(res.stdout)
    assert set(summary) == {"schema_version", "points", "done", "infeasible", "elapsed_s", "out"}
    assert summary["points"] == summary["done"] == 12
    ds = open_sweep(out)
    assert ds["status"].dims == ("x", "y", "z", "c")
    np.testing.assert_allclose(ds["c"].values, np.deg2rad([0.0, 10.0]))
    assert ds["c"].attrs["units"] == "rad"
    shown = run_cli("sweep", "show", str(out), "--json")
    assert shown.exit_code == 0, shown.stderr
    info = json.loads(shown.stdout)
    stats = sweep_statistics(ds)
    assert info["status"] == stats["status"]
    assert info["variables"]["min_dynamic_stiffness"]["x"]["min"] == pytest.approx(
        stats["variables"]["min_dynamic_stiffness"]["x"]["min"], rel=0, abs=0
    )
    assert info["dims"]["c"]["size"] == 2
    assert run_cli("sweep", "show", str(out)).exit_code == 0
    png = tmp_path / "map.png"
    plotted = run_cli("sweep", "plot", str(out), "--out", str(png), "--at", "c=10", "--json")
    assert plotted.exit_code == 0, plotted.stderr
    meta = json.loads(plotted.stdout)
    assert (meta["x"], meta["y"]) == ("x", "y")
    assert meta["at"]["c"] == pytest.approx(np.deg2rad(10.0))
    assert png.stat().st_size > 1000
    m = workspace_map(ds, "min_dynamic_stiffness", "y", at={"c": np.deg2rad(10.0)})
    assert m.dims == ("y", "x")
    ok = ds["status"].isel(z=0, c=1).transpose("y", "x").values == 0
    np.testing.assert_array_equal(np.isfinite(m.values), ok)


def test_pose_file_and_parameter_axis(tmp_path: Path) -> None:
    f = tmp_path / "poses.csv"
    f.write_text("x,y,z,a,b,c\n0,0,0.30,0,0,0\n# comment\n0.01 0 0.30 5 0 0\n")
    out = tmp_path / "p.zarr"
    res = _run(
        "--poses",
        str(f),
        "--roll",
        "-10:10:3",
        "--set",
        "link.outer_diameter=0.02:0.022:2",
        "--out",
        str(out),
        "--serial",
        "--json",
    )
    assert res.exit_code == 0, res.stderr
    ds = open_sweep(out)
    assert ds["status"].dims == ("link.outer_diameter", "point", "c")
    np.testing.assert_allclose(ds["requested_pose"].values[1], [0.01, 0, 0.3, np.deg2rad(5), 0, 0])
    np.testing.assert_allclose(
        ds["pose"].values[0, 1, 0], [0.01, 0, 0.3, np.deg2rad(5), 0, -np.deg2rad(10)]
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--grid", ""), "--grid"),
        (("--grid", "q1=0:1"), "FROM:TO:N"),
        (("--grid", "q1=0:1:x"), "N must be an integer"),
        (("--grid", "q1=0:0.01:0"), "N must be in"),
        (("--grid", "q1"), "NAME=FROM:TO:N"),
        (("--grid", "q1=0:0.01:2,,theta1=0"), "--grid"),
        (("--grid", "q9=0:0.01:2"), "unknown joint or pose coordinate 'q9'"),
        (("--grid", "q1=0:0.01:2,x=0"), "not both"),
        (("--grid", "q1=0:0.01:2,q1=0"), "twice"),
        (("--grid", "q1=0:nan:2"), "finite"),
        (("--grid", "q1=0:0.01:2", "--roll", "0:1:2"), "--roll needs"),
        ((), "exactly one of --grid and --poses"),
        (("--poses", "/nonexistent/poses.csv"), "no such file"),
        (("--grid", "q1=0:0.01:2", "--serial", "--workers", "2"), "one engine option"),
        (("--grid", "q1=0:0.01:2", "--scheduler", "localhost"), "tcp://HOST:PORT"),
        (("--grid", "q1=0:0.01:2", "--model", "nope"), "nope"),
        (("--grid", "q1=0:0.01:2", "--rpm", "1000:2000:5"), "--rpm: not an option of"),
        (("--grid", "q1=0:0.01:2", "--analysis", "lobes"), "--analysis must be one of"),
    ],
)
def test_bad_input_is_one_line_exit_2(tmp_path: Path, args: tuple[str, ...], message: str) -> None:
    err = _error_line(_run(*args, "--out", str(tmp_path / "o.zarr")))
    assert message in err
    assert not (tmp_path / "o.zarr").exists()


def test_bad_pose_file(tmp_path: Path) -> None:
    f = tmp_path / "bad.csv"
    f.write_text("0 0 0.3 0 0\n")
    assert "has 5 values" in _error_line(_run("--poses", str(f), "--out", str(tmp_path / "o.zarr")))
    f.write_text("x y z\n")
    assert "no pose" in _error_line(_run("--poses", str(f), "--out", str(tmp_path / "o.zarr")))


def test_out_holding_another_sweep_or_anything_else(tmp_path: Path) -> None:
    out = tmp_path / "s.zarr"
    assert _run("--grid", "q1=0:0.01:2", "--out", str(out), "--serial").exit_code == 0
    stamp = (out / ".zattrs").read_bytes()
    err = _error_line(_run("--grid", "q1=0:0.01:3", "--out", str(out), "--serial", "--resume"))
    assert "holds a different sweep" in err
    err = _error_line(_run("--grid", "q1=0:0.01:2", "--out", str(out), "--serial"))
    assert "already holds a sweep" in err
    assert (out / ".zattrs").read_bytes() == stamp
    f = tmp_path / "file.txt"
    f.write_text("keep")
    assert "not a flexpkm sweep" in _error_line(
        _run("--grid", "q1=0:0.01:2", "--out", str(f), "--serial", "--overwrite")
    )
    assert f.read_text() == "keep"
    assert "not a flexpkm sweep" in _error_line(run_cli("sweep", "show", str(tmp_path)))


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_unreachable_scheduler(tmp_path: Path) -> None:
    addr = f"tcp://127.0.0.1:{_closed_port()}"
    err = _error_line(
        _run(
            "--grid",
            "q1=0:0.01:2",
            "--out",
            str(tmp_path / "o.zarr"),
            "--scheduler",
            addr,
            "--scheduler-timeout",
            "2",
        )
    )
    assert "cannot reach the Dask scheduler" in err
    assert addr in err


def test_plot_bad_input(tmp_path: Path) -> None:
    out = tmp_path / "q.zarr"
    assert _run("--grid", "q1=0:0.01:2", "--out", str(out), "--serial").exit_code == 0
    png = str(tmp_path / "m.png")
    assert "two dimensions" in _error_line(run_cli("sweep", "plot", str(out), "--out", png))
    assert ".png" in _error_line(run_cli("sweep", "plot", str(out), "--out", "m.txt"))
    assert "variable must be" in _error_line(
        run_cli("sweep", "plot", str(out), "--out", png, "--variable", "zeta")
    )


def test_chatter_sweep_run_show_plot(tmp_path: Path) -> None:
    """``--analysis chatter``: each point is the machine's chatter limit at that pose alone
    (``configuration_stability`` with the same cut, speeds and modes); show and plot read
    its one-value-per-point variables."""
    from flexpkm.analysis.chatter import configuration_stability, process_from_model
    from flexpkm.models import load_model

    out = tmp_path / "c.zarr"
    args = ("--grid", "x=-0.01:0.01:2,y=-0.01:0.01:2,z=0.3", "--rpm", "3000:9000:8", "--modes", "6")
    res = run_cli(
        "sweep", "run", "--analysis", "chatter", *args, "--out", str(out), "--serial",
        "--quiet", "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    ds = open_sweep(out)
    assert ds.attrs["spec"]["analysis"]["name"] == "chatter_stability"
    assert ds.attrs["spec"]["analysis"]["method"] == "zoa"
    pose = np.asarray(ds["pose"].values)[1, 0, 0]
    alone = configuration_stability(
        load_model("prototype3"),
        pose=pose,
        process=process_from_model(load_model("milling_pkm", kind="milling")),
        rpm=np.linspace(3000.0, 9000.0, 8),
        n_modes=6,
    )
    assert float(ds["min_critical_depth"].values[1, 0, 0]) == alone.min_critical_depth
    assert float(ds["rpm_of_min"].values[1, 0, 0]) == alone.rpm_of_min
    shown = run_cli("sweep", "show", str(out), "--json")
    assert shown.exit_code == 0, shown.stderr
    depth = json.loads(shown.stdout)["variables"]["min_critical_depth"]
    assert depth["units"] == "m"
    assert depth["all"]["min"] == float(np.nanmin(ds["min_critical_depth"].values))
    plotted = run_cli("sweep", "plot", str(out), "--out", str(tmp_path / "c.png"), "--json")
    assert plotted.exit_code == 0, plotted.stderr
    assert json.loads(plotted.stdout)["variable"] == "min_critical_depth"
    assert (tmp_path / "c.png").stat().st_size > 0
    m = workspace_map(ds, "min_critical_depth")
    assert m.dims == ("y", "x") and m.attrs["units"] == "m"
    np.testing.assert_array_equal(m.values.T, np.asarray(ds["min_critical_depth"].values)[:, :, 0])
    bad = run_cli(
        "sweep", "run", "--analysis", "chatter", *args, "--n-freq", "50",
        "--out", str(tmp_path / "d.zarr"),
    )  # fmt: skip
    assert "--n-freq: not an option of --analysis chatter" in _error_line(bad)
