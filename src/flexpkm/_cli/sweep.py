"""``flexpkm sweep``: configuration sweeps into a Zarr store, their summary and maps.

The group is the module-level :data:`sweep_app`; a subcommand is one decorated function::

    @sweep_app.command("path")
    @handle_errors
    def path_cmd(...) -> None: ...

(in this module, or in another ``flexpkm._cli`` module that imports :data:`sweep_app`).
The helpers :func:`parse_grid`, :func:`parse_range`, :func:`read_pose_file` and
:func:`engine_from_options` turn command-line text (metres and degrees) into the
library's SI objects.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from flexpkm._cli._common import (
    JsonOption,
    ModelOption,
    SetOption,
    handle_errors,
    print_json,
)
from flexpkm.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.kinematics import ParallelMachine
    from flexpkm.sweep import Axis, Engine, JointGrid, PoseGrid

sweep_app = typer.Typer(
    help="Configuration sweeps: dynamic stiffness over the workspace (Zarr results).",
    no_args_is_help=True,
)

_POSE_DEG = ("a", "b", "c")
_POSE_M = ("x", "y", "z")
#: Most values one ``FROM:TO:N`` range may ask for.
MAX_RANGE = 1_000_000


def register(app: typer.Typer) -> None:
    """Add the ``sweep`` command group to ``app``; its ``path`` and ``surrogate`` are those
    of ``flexpkm redundancy`` (the emulator trains on a sweep with ``--from-sweep``)."""
    from flexpkm._cli.redundancy import add_commands

    if not any(c.name == "path" for c in sweep_app.registered_commands):
        add_commands(sweep_app, ("path", "surrogate"))
    app.add_typer(sweep_app, name="sweep")


# ---- parsing ------------------------------------------------------------------------------


def _number(what: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{what}: expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{what}: values must be finite, got {text!r}")
    return v


def parse_range(what: str, text: str) -> list[float]:
    """``"FROM:TO:N"`` (N equally spaced values) or ``"VALUE"`` → a list of floats."""
    import numpy as np

    parts = text.strip().split(":")
    if len(parts) == 1:
        return [_number(what, parts[0])]
    if len(parts) != 3:
        raise InputError(f"{what}: expected FROM:TO:N or a value, got {text!r}")
    lo, hi = _number(what, parts[0]), _number(what, parts[1])
    try:
        n = int(parts[2])
    except ValueError:
        raise InputError(f"{what}: N must be an integer, got {parts[2]!r} in {text!r}") from None
    if not 1 <= n <= MAX_RANGE:
        raise InputError(f"{what}: N must be in 1..{MAX_RANGE}, got {n} in {text!r}")
    return [float(v) for v in np.linspace(lo, hi, n)]


def _is_range(text: str) -> bool:
    parts = text.strip().split(":")
    if len(parts) != 3:
        return False
    try:
        float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        return False
    return True


def parse_grid(text: str, machine: ParallelMachine) -> JointGrid | PoseGrid:
    """``--grid "q1=-0.02:0.02:21,theta1=-15:15:31"`` → a joint or pose grid (SI).

    Names are the machine's actuated joints (revolutes in degrees, slides in metres) or
    the pose coordinates ``x, y, z`` [m], ``a, b, c`` [deg] — not both kinds at once.
    """
    import numpy as np

    from flexpkm.sweep import Axis, JointGrid, PoseGrid

    items = [t for t in text.split(",")]
    if not text.strip() or any(not t.strip() for t in items):
        raise InputError(f"--grid: expected NAME=FROM:TO:N[,NAME=...], got {text!r}")
    kinds = {
        name: ch.joints[k].kind
        for name, (ch, k) in zip(
            machine.actuated_names,
            ((ch, k) for ch in machine.chains for k in range(ch.n_joints) if ch.joints[k].actuated),
            strict=True,
        )
    }
    axes: list[Axis] = []
    seen: set[str] = set()
    for item in items:
        if "=" not in item:
            raise InputError(f"--grid: expected NAME=FROM:TO:N, got {item.strip()!r}")
        name, spec = (s.strip() for s in item.split("=", 1))
        if name in seen:
            raise InputError(f"--grid names {name!r} twice")
        seen.add(name)
        values = np.array(parse_range(f"--grid {name}", spec))
        if name in kinds:
            deg = kinds[name] == "R"
            axes.append(Axis(name, np.deg2rad(values) if deg else values, "rad" if deg else "m"))
        elif name in _POSE_M + _POSE_DEG:
            deg = name in _POSE_DEG
            axes.append(Axis(name, np.deg2rad(values) if deg else values, "rad" if deg else "m"))
        else:
            raise InputError(
                f"--grid: unknown joint or pose coordinate {name!r}; {machine.name!r} has the "
                f"joints {', '.join(machine.actuated_names)} and the pose coordinates "
                "x, y, z, a, b, c"
            )
    joint = [a.name in kinds for a in axes]
    if all(joint):
        return JointGrid(tuple(axes))
    if any(joint):
        raise InputError("--grid: give either joints or pose coordinates, not both")
    return PoseGrid(tuple(axes))


def read_pose_file(path: str, machine: ParallelMachine) -> Any:
    """Poses from a text file: one per line, ``x, y, z [m], a, b, c [deg]`` → ``(n, 6)`` SI.

    Commas or blanks separate the values; ``#`` starts a comment; a first line that is not
    numeric is a header.  A 3-axis machine also takes ``x, y, z`` lines (the orientation
    of its home pose).
    """
    import numpy as np

    from flexpkm.kinematics import pose_from_degrees

    p = Path(path)
    if not p.is_file():
        raise InputError(f"--poses: no such file {path!r}")
    rows: list[Any] = []
    for k, line in enumerate(p.read_text(encoding="utf-8").splitlines(), start=1):
        body = line.split("#", 1)[0].replace(",", " ").split()
        if not body:
            continue
        try:
            vals = [float(v) for v in body]
        except ValueError:
            if not rows and k == 1:
                continue  # header
            raise InputError(f"--poses {path}: line {k} is not numbers: {line.strip()!r}") from None
        if len(vals) == 3:
            rows.append(machine.complete_pose(vals))
        elif len(vals) == 6:
            rows.append(pose_from_degrees(vals))
        else:
            raise InputError(
                f"--poses {path}: line {k} has {len(vals)} values; expected x, y, z [m], "
                "a, b, c [deg] (or x, y, z for a 3-axis machine)"
            )
    if not rows:
        raise InputError(f"--poses {path}: the file holds no pose")
    return np.array(rows, dtype=float)


def engine_from_options(
    *,
    serial: bool,
    workers: int | None,
    dask_local: int | None,
    scheduler: str | None,
    timeout_s: float = 10.0,
) -> Engine:
    """The engine the options name (default: a process pool on every CPU)."""
    from flexpkm.sweep import Dask, ProcessPool, Serial

    given = [
        n
        for n, v in (
            ("--serial", serial or None),
            ("--workers", workers),
            ("--dask-local", dask_local),
            ("--scheduler", scheduler),
        )
        if v is not None
    ]
    if len(given) > 1:
        raise InputError(f"give one engine option, got {', '.join(given)}")
    if serial:
        return Serial()
    if dask_local is not None:
        return Dask(n_workers=dask_local)
    if scheduler is not None:
        return Dask(address=scheduler, timeout_s=timeout_s)
    return ProcessPool(workers=workers)


def _single_thread_blas() -> None:
    """Many small solves in parallel processes: one BLAS thread each (unless set)."""
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


#: The cut of ``--analysis chatter`` when ``--milling`` is not given (as ``flexpkm lobes``
#: on a machine) and its default speeds (the report's prototype III range, 100 speeds).
DEFAULT_CUT = "milling_pkm"
DEFAULT_RPM = "2000:20000:100"
ANALYSES = ("tcp", "chatter")


def _point_analysis(
    name: str, model: Any, *, modes: int | None, tcp: dict[str, Any], chatter: dict[str, Any]
) -> Any:
    """The per-point analysis of ``sweep run`` from its options (SI inside).

    Options of the other analysis are refused by name rather than ignored.
    """
    import math

    from flexpkm._validation import check_choice, check_int, check_real

    kind = check_choice("--analysis", name, ANALYSES)
    other = chatter if kind == "tcp" else tcp
    given = [opt for opt, v in other.items() if v is not None]
    if given:
        raise InputError(f"{', '.join(given)}: not an option of --analysis {kind}")
    if kind == "tcp":
        from flexpkm.sweep import TCPResponse

        fmax, nf = tcp["--fmax-hz"], tcp["--n-freq"]
        return TCPResponse(
            n_modes=check_int("--modes", 30 if modes is None else modes, lo=1, hi=2000),
            fmax_hz=1000.0 if fmax is None else fmax,
            n_freq=1000 if nf is None else nf,
        )
    from flexpkm._cli.lobes import parse_rpm_range
    from flexpkm.analysis.chatter import METHODS, process_from_model
    from flexpkm.models import load_model
    from flexpkm.sweep import ChatterStability

    speeds = parse_rpm_range(chatter["--rpm"] or DEFAULT_RPM)
    meth = check_choice("--method", chatter["--method"] or "zoa", METHODS)
    feed = check_real("--feed-deg", 0.0 if chatter["--feed-deg"] is None else chatter["--feed-deg"])
    nm = check_int("--modes", 12 if modes is None else modes, lo=1, hi=2000)
    process = process_from_model(load_model(chatter["--milling"] or DEFAULT_CUT, kind="milling"))
    analysis = ChatterStability(
        process, tuple(speeds), method=meth, n_modes=nm, feed_angle=math.radians(feed)
    )
    _check_chatter_point(model, analysis)
    return analysis


#: Memory of the vectorised zero-order solution per spindle speed and mode [bytes]
#: (1.2 GiB measured for 200 speeds of prototype III's 198 modes, see ``flexpkm lobes``),
#: and the most one sweep point may take.
ZOA_BYTES_PER_SPEED_MODE = 1.2 * 2**30 / (200 * 198)
MAX_POINT_BYTES = 1 << 30
#: Longest estimated time of one chatter point [s]: a sweep shows progress point by point,
#: so one point must not sit for minutes (``flexpkm lobes`` runs one diagram for 30 min).
MAX_POINT_S = 120.0


def _check_chatter_point(model: Any, analysis: Any) -> None:
    """Refuse up front a chatter analysis whose one point would exceed the memory limit of
    ``flexpkm lobes`` (a point evaluates every speed at once) or take more than
    :data:`MAX_POINT_S`; the SDM estimate uses the tool-tip model of the machine's home
    configuration."""
    from flexpkm._cli.lobes import check_sdm_budget, check_zoa_budget

    n_speeds, nm = len(analysis.rpm), analysis.n_modes
    if analysis.method == "zoa":
        check_zoa_budget(nm, n_speeds, limit_s=MAX_POINT_S)
        mem = ZOA_BYTES_PER_SPEED_MODE * n_speeds * nm
        if mem > MAX_POINT_BYTES:
            raise InputError(
                f"--rpm/--modes: the zero-order solution of {n_speeds} speeds with {nm} modes "
                f"needs about {mem / 2**30:.1f} GiB per point (limit "
                f"{MAX_POINT_BYTES / 2**30:.0f} GiB); use fewer speeds or modes"
            )
        return
    from flexpkm.analysis.chatter import cutting_axes, tool_tip_system_from_fe
    from flexpkm.analysis.modal import modal_analysis
    from flexpkm.fem import assemble
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.kinematics import machine_from_model

    mf = machine_frame(model, pose=machine_from_model(model).home)
    modal = modal_analysis(assemble(mf.frame), nm)
    axes = cutting_axes(mf.configuration.state.pose, analysis.feed_angle)
    system = tool_tip_system_from_fe(modal, point=analysis.point, residual=False, axes=axes)
    check_sdm_budget(
        system, analysis.process, list(analysis.rpm), None, steps_option=None, limit_s=MAX_POINT_S
    )


# ---- commands -----------------------------------------------------------------------------


@sweep_app.command("run")
@handle_errors
def run_cmd(
    out: Annotated[str, typer.Option("--out", help="Result store DIR.zarr.")],
    model: ModelOption = "prototype3",
    set_: SetOption = None,
    grid: Annotated[
        str | None,
        typer.Option(
            "--grid",
            help="NAME=FROM:TO:N,... over joints (theta [deg], q [m]) or pose coordinates "
            "(x, y, z [m], a, b, c [deg]); others stay at home.",
        ),
    ] = None,
    poses: Annotated[
        str | None,
        typer.Option("--poses", help="File of poses x,y,z [m],a,b,c [deg], one per line."),
    ] = None,
    roll: Annotated[
        str | None, typer.Option("--roll", help="Roll angles c [deg] FROM:TO:N (poses only).")
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Continue the sweep in --out (same sweep).")
    ] = False,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace a sweep already in --out.")
    ] = False,
    serial: Annotated[bool, typer.Option("--serial", help="Compute in this process.")] = False,
    workers: Annotated[
        int | None, typer.Option("--workers", help="Local process pool of N workers (default).")
    ] = None,
    dask_local: Annotated[
        int | None, typer.Option("--dask-local", help="Start a Dask LocalCluster of N workers.")
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", help="Join a Dask cluster at tcp://HOST:PORT.")
    ] = None,
    scheduler_timeout: Annotated[
        float,
        typer.Option("--scheduler-timeout", help="Seconds to wait for the scheduler [s]."),
    ] = 10.0,
    batch: Annotated[
        int, typer.Option("--batch", help="Points per task, write and resume unit.")
    ] = 32,
    analysis: Annotated[
        str,
        typer.Option(
            "--analysis",
            help="tcp: modes and tool-tip dynamic stiffness (as 'flexpkm frf'); chatter: the "
            "minimum critical depth of cut over --rpm (as 'flexpkm lobes' on the machine).",
        ),
    ] = "tcp",
    modes: Annotated[
        int | None,
        typer.Option(
            "--modes", help="Modes in the modal superposition [default: 30 tcp, 12 chatter]."
        ),
    ] = None,
    fmax_hz: Annotated[
        float | None,
        typer.Option("--fmax-hz", help="tcp: highest frequency [Hz] [default: 1000]."),
    ] = None,
    n_freq: Annotated[
        int | None, typer.Option("--n-freq", help="tcp: number of frequencies [default: 1000].")
    ] = None,
    milling: Annotated[
        str | None,
        typer.Option(
            "--milling",
            help=f"chatter: milling model of the cut (embedded name or file) "
            f"[default: {DEFAULT_CUT}].",
        ),
    ] = None,
    rpm: Annotated[
        str | None,
        typer.Option(
            "--rpm", help=f"chatter: spindle speeds FROM:TO:N [rpm] [default: {DEFAULT_RPM}]."
        ),
    ] = None,
    method: Annotated[
        str | None,
        typer.Option("--method", help="chatter: zoa (zero order) or sdm [default: zoa]."),
    ] = None,
    feed_deg: Annotated[
        float | None,
        typer.Option(
            "--feed-deg", help="chatter: feed direction in the base x-y plane [deg] [default: 0]."
        ),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
    json_out: JsonOption = False,
) -> None:
    """Modes and tool-tip dynamic stiffness, or the chatter limit, at every configuration of
    a grid or pose list.

    Every point is what ``flexpkm frf`` (or, with --analysis chatter, the machine's
    stability lobes) gives for that configuration alone; infeasible points are recorded
    with a reason.  Thesis ch. 3.3, section 6.2.
    """
    import numpy as np

    from flexpkm.kinematics import machine_from_model
    from flexpkm.models import load_model
    from flexpkm.sweep import Axis, PoseGrid, PoseList, SweepSpec, run_sweep

    if (grid is None) == (poses is None):
        raise InputError("give exactly one of --grid and --poses")
    fixed: list[str] = []
    params: list[Axis] = []
    for item in set_ or ():
        key, sep, value = item.partition("=")
        if sep and _is_range(value):
            params.append(
                Axis(key.strip(), np.array(parse_range(f"--set {key}", value)), "model-file units")
            )
        else:
            fixed.append(item)
    mdl = load_model(model, fixed, kind="pkm")
    point_analysis = _point_analysis(
        analysis,
        mdl,
        modes=modes,
        tcp={"--fmax-hz": fmax_hz, "--n-freq": n_freq},
        chatter={"--milling": milling, "--rpm": rpm, "--method": method, "--feed-deg": feed_deg},
    )
    machine = machine_from_model(mdl)
    configs: Any
    if grid is not None:
        configs = parse_grid(grid, machine)
        if roll is not None:
            if not isinstance(configs, PoseGrid):
                raise InputError("--roll needs --poses or a pose --grid (x, y, z, a, b, c)")
            if "c" in configs.dims:
                raise InputError("--roll and a 'c' axis in --grid: give the roll angles once")
            c = Axis("c", np.deg2rad(parse_range("--roll", roll)), "rad")
            configs = PoseGrid((*configs.axes, c))
    else:
        assert poses is not None
        c_axis = None if roll is None else Axis("c", np.deg2rad(parse_range("--roll", roll)), "rad")
        configs = PoseList(read_pose_file(poses, machine), c_axis)
    spec = SweepSpec(mdl, configs, tuple(params), point_analysis)
    engine = engine_from_options(
        serial=serial,
        workers=workers,
        dask_local=dask_local,
        scheduler=scheduler,
        timeout_s=scheduler_timeout,
    )
    _single_thread_blas()
    if quiet:
        summary = run_sweep(
            spec, out, engine=engine, resume=resume, overwrite=overwrite, block_points=batch
        )
    else:
        summary = _with_progress(spec, out, engine, resume, overwrite, batch)
    if json_out:
        print_json(summary.to_dict())
        return
    typer.echo(
        f"{summary.points} points ({summary.done} done, {summary.infeasible} infeasible; "
        f"{summary.computed} computed now by {summary.engine} in {summary.seconds:.1f} s) "
        f"-> {summary.out}"
    )


def _with_progress(
    spec: Any, out: str, engine: Any, resume: bool, overwrite: bool, batch: int
) -> Any:
    """:func:`run_sweep` with progress on stderr: the points of this run (a resumed run's
    earlier points are not part of its rate), a bar on a terminal, lines in a log."""
    from contextlib import ExitStack

    from flexpkm._cli._output import Progress, busy
    from flexpkm.sweep import run_sweep

    with ExitStack() as stack:
        setup = stack.enter_context(ExitStack())
        setup.enter_context(busy(f"sweep of {spec.n_points} points: preparing the store"))
        state: dict[str, Any] = {}

        def update(done: int, total: int) -> None:
            if "bar" not in state:  # the first call: the store is ready
                setup.close()
                state["first"] = done
                state["bar"] = stack.enter_context(Progress("sweep (points)", total - done))
                return
            bar = state["bar"]
            bar.advance(done - state["first"] - bar.done)

        return run_sweep(
            spec,
            out,
            engine=engine,
            resume=resume,
            overwrite=overwrite,
            block_points=batch,
            progress=update,
        )


@sweep_app.command("show")
@handle_errors
def show_cmd(
    store: Annotated[str, typer.Argument(help="Result store DIR.zarr.")],
    json_out: JsonOption = False,
) -> None:
    """Dimensions, status counts and the range of the dynamic stiffness of a sweep."""
    from rich.console import Console

    from flexpkm._cli._output import Table
    from flexpkm.sweep import open_sweep, point_dims, sweep_statistics

    ds = open_sweep(store)
    stats = sweep_statistics(ds)
    dims = {}
    for d in point_dims(ds):
        v = ds[d].values
        dims[d] = {
            "size": int(v.size),
            "min": float(v.min()),
            "max": float(v.max()),
            "units": ds[d].attrs.get("units", ""),
        }
    info = {
        "out": store,
        "model": ds.attrs["spec"]["model"]["name"],
        "flexpkm_version": ds.attrs.get("flexpkm_version"),
        "fingerprint": ds.attrs.get("fingerprint"),
        "dims": dims,
        **stats,
    }
    if json_out:
        print_json(info)
        return
    con = Console()
    con.print(f"sweep of {info['model']} in {store}: {stats['points']} points")
    t = Table(title="dimensions")
    for col in ("dimension", "size", "min", "max", "units"):
        t.add_column(col, justify="right")
    for d, v in dims.items():
        t.add_row(d, str(v["size"]), f"{v['min']:.6g}", f"{v['max']:.6g}", v["units"])
    t.print(con)
    con.print(", ".join(f"{k}: {n}" for k, n in stats["status"].items() if n))
    t = Table(title="over the computed points")
    for col in ("variable", "direction", "min", "median", "max", "units"):
        t.add_column(col, justify="right")
    for var, per in stats["variables"].items():
        for d, s in per.items():
            if d == "units":
                continue
            t.add_row(
                var, d, f"{s['min']:.4g}", f"{s['median']:.4g}", f"{s['max']:.4g}", per["units"]
            )
    t.print(con)


def _parse_at(text: str | None, ds: Any) -> dict[str, float]:
    """``--at "z=0.3,c=10"`` (m and deg, as --grid) → SI values by dimension."""
    import numpy as np

    if text is None:
        return {}
    out: dict[str, float] = {}
    for item in text.split(","):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError(f"--at: expected NAME=VALUE[,NAME=VALUE], got {text!r}")
        v = _number(f"--at {name}", value)
        units = ds[name].attrs.get("units", "") if name in ds.coords else ""
        out[name] = float(np.deg2rad(v)) if units == "rad" else v
    return out


@sweep_app.command("plot")
@handle_errors
def plot_cmd(
    store: Annotated[str, typer.Argument(help="Result store DIR.zarr.")],
    out: Annotated[str, typer.Option("--out", help="Figure file (.png, .pdf, .svg).")],
    variable: Annotated[
        str | None,
        typer.Option(
            "--variable",
            help="min_dynamic_stiffness, dominant_frequency or peak_compliance (one panel "
            "per direction); a chatter sweep: min_critical_depth, rpm_of_min or "
            "zoa_absolute_limit [default: the first the sweep has].",
        ),
    ] = None,
    x: Annotated[str | None, typer.Option("--x", help="Dimension along the map's x.")] = None,
    y: Annotated[str | None, typer.Option("--y", help="Dimension along the map's y.")] = None,
    at: Annotated[
        str | None,
        typer.Option("--at", help="Other dimensions' values NAME=V,... (m, deg as --grid)."),
    ] = None,
    json_out: JsonOption = False,
) -> None:
    """Maps of a sweep variable over two dimensions, one panel per direction x, y, z (one
    panel for a chatter sweep's variables)."""
    from flexpkm.plotting import save_figure
    from flexpkm.plotting.sweep import plot_workspace_maps
    from flexpkm.sweep import MAP_VARIABLES, SCALAR_MAP_VARIABLES, open_sweep, workspace_map

    if Path(out).suffix.lower() not in {".png", ".pdf", ".svg", ".jpg", ".jpeg"}:
        raise InputError(f"--out must end in .png, .pdf, .svg or .jpg, got {out!r}")
    ds = open_sweep(store)
    if variable is None:
        variable = next((v for v in (*MAP_VARIABLES, *SCALAR_MAP_VARIABLES) if v in ds), "")
    where = _parse_at(at, ds)
    try:
        if variable in SCALAR_MAP_VARIABLES:
            maps = [workspace_map(ds, variable, x=x, y=y, at=where)]
        else:
            maps = [workspace_map(ds, variable, d, x=x, y=y, at=where) for d in ("x", "y", "z")]
    except InputError as exc:  # name the option, not the API argument
        raise InputError(str(exc).replace("variable must", "--variable must")) from None
    fig = plot_workspace_maps(maps, title=f"{ds.attrs['spec']['model']['name']}: {variable}")
    save_figure(fig, out)
    if json_out:
        print_json(
            {
                "out": out,
                "variable": variable,
                "x": maps[0].dims[1],
                "y": maps[0].dims[0],
                "at": maps[0].attrs["at"],
            }
        )
