"""``flexpkm ema``: virtual tests, hammer-test files to FRFs and modal tables, and the model
updated from a test, without a GUI.

Every number comes from :mod:`flexpkm.ema` (``simulate_machine_test``,
``simulate_smartlink_test``, ``estimate_frf``, ``identify_modes``, ``update_parameters``,
``update_damping``); this module only resolves files and model names, parses the
command line's degrees and Hz, and prints.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from flexpkm._cli._common import (
    JsonOption,
    MachineArgs,
    PlotOption,
    busy,
    handle_errors,
    machine_joints,
    machine_options,
    machine_pose,
    print_json,
)

if TYPE_CHECKING:  # pragma: no cover
    from pydantic import BaseModel

    from flexpkm.ema import FRFData, MachineSetup, SmartLinkSetup, TimeRecords

FilesArgument = Annotated[
    list[Path],
    typer.Argument(help="Test files: UFF (58 time records or FRFs), .csv, .lvm or .tdms."),
]
ExpOption = Annotated[
    float | None,
    typer.Option(
        "--exp-window",
        help="End value [-] of an exponential window on all channels (e.g. 0.05); its damping "
        "is removed from the identified modes.",
    ),
]
EstimatorOption = Annotated[
    str, typer.Option("--estimator", help="FRF estimator: H1 (output noise) or H2 (input noise).")
]
NoForceWindowOption = Annotated[
    bool,
    typer.Option(
        "--no-force-window",
        help="Random or chirp excitation: no force window and no double-hit check.",
    ),
]
KeepOption = Annotated[
    bool, typer.Option("--keep-bad-hits", help="Average double hits and overloads too.")
]


def parse_band(text: str) -> tuple[float, float]:
    """``"FMIN:FMAX"`` [Hz] -> ``(omega_lo, omega_hi)`` [rad/s]."""
    from flexpkm.errors import InputError

    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        lo, hi = float(parts[0]), float(parts[1])
    except ValueError:
        raise InputError(f"--band expects FMIN:FMAX in Hz, e.g. 10:800, got {text!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi <= 1e6):
        raise InputError(f"--band needs 0 <= FMIN < FMAX <= 1e6 Hz, got {text!r}")
    return 2 * math.pi * lo, 2 * math.pi * hi


def _read_hits(files: list[Path]) -> list[TimeRecords]:
    from flexpkm.ema import read_time_records

    hits: list[TimeRecords] = []
    for f in files:
        hits.extend(read_time_records(f))
    return hits


def _frf_of(
    files: list[Path],
    *,
    estimator: str,
    exp_window: float | None,
    no_force_window: bool,
    keep_bad_hits: bool,
) -> FRFData:
    """FRFs of the files: a UFF file of FRFs as it is, else estimated from time records."""
    from flexpkm.ema import estimate_frf, read_uff
    from flexpkm.errors import InputError

    if exp_window is not None and not (math.isfinite(exp_window) and 0 < exp_window <= 1):
        raise InputError(f"--exp-window must be in (0, 1], got {exp_window!r}")
    if estimator not in ("H1", "H2"):
        raise InputError(f"--estimator must be H1 or H2, got {estimator!r}")
    uff_frfs = []
    for f in files:
        if f.suffix.lower() in (".uff", ".unv", ".uf", ".58", ".58b"):
            contents = read_uff(f)
            if contents.frf is not None:
                uff_frfs.append(contents.frf)
    if uff_frfs:
        if len(files) > 1:
            raise InputError("give one UFF file of FRFs, or time-record files only")
        return uff_frfs[0]
    with busy("estimating the FRFs"):
        hits = _read_hits(files)
        return estimate_frf(
            hits,
            estimator=estimator,
            force_window_on=not no_force_window,
            exp_window_end=exp_window,
            reject_double_hits=not (keep_bad_hits or no_force_window),
            reject_overloads=not keep_bad_hits,
        )


def _check_plot(plot: str | None) -> None:
    from flexpkm.errors import InputError

    if plot is not None and Path(plot).suffix.lower() not in {".png", ".pdf", ".svg", ".jpg"}:
        raise InputError(f"--plot must end in .png, .pdf, .svg or .jpg, got {plot!r}")


SmartlinkOption = Annotated[
    str | None,
    typer.Option(
        "--smartlink",
        help="A smart-link model (embedded name, e.g. smartlink, or file) instead of the PKM "
        "(--set applies to it; --config/--joints/--pose do not).",
    ),
]
PointsOption = Annotated[
    str,
    typer.Option(
        "--points",
        help="Measured frame points, comma list (UFF node k = k-th point), each in X, Y, Z: "
        "tcp (tool tip), C (platform centre), H1.. (housings), S1.. (link ends).",
    ),
]
ModesOption = Annotated[
    int | None, typer.Option("--modes", help="Model modes (default 30 PKM, 6 smart link).")
]
TipMassOption = Annotated[
    float, typer.Option("--tip-mass-scale", help="Smart link: tip mass / nominal [-].")
]


def _setup_and_model(
    machine: MachineArgs,
    smartlink: str | None,
    points: str,
    modes: int | None,
    tip_mass_scale: float,
) -> tuple[BaseModel, MachineSetup | SmartLinkSetup]:
    """The model the options name and the setup of the test on it."""
    from flexpkm.ema import MachineSetup, SmartLinkSetup
    from flexpkm.errors import InputError
    from flexpkm.models import load_model

    if machine.frame is not None:
        raise InputError("--frame is not a test setup: give a PKM (--model) or --smartlink")
    overrides = machine.set_ or ()
    if smartlink is not None:
        if machine.config is not None or machine.joints is not None or machine.pose is not None:
            raise InputError("--smartlink takes no --config, --joints or --pose")
        link = load_model(smartlink, overrides, kind="smartlink")
        return link, SmartLinkSetup(tip_mass_scale, 6 if modes is None else modes)
    mdl = load_model(machine.model_name, overrides, kind="pkm")
    joints = pose = None
    if machine.joints is not None:
        joints = tuple(machine_joints(mdl, machine.joints))
    if machine.pose is not None:
        pose = tuple(machine_pose(mdl, machine.pose))
    pts = tuple(p.strip() for p in points.split(","))
    if any(not p for p in pts):
        raise InputError(f"--points expects a comma list of point names, got {points!r}")
    setup = MachineSetup(
        machine.config, joints, pose, points=pts, n_modes=30 if modes is None else modes
    )
    return mdl, setup


def _parse_hit(text: str) -> tuple[str, str]:
    from flexpkm.ema import parse_direction
    from flexpkm.errors import InputError

    point, sep, direction = text.rpartition(":")
    if not sep or not point.strip():
        raise InputError(f"--hit expects POINT:DIRECTION, e.g. tcp:x or tcp:-z, got {text!r}")
    try:
        parse_direction(direction)
    except InputError as exc:
        raise InputError(f"--hit {text!r}: {exc}") from None
    return point.strip(), direction.strip()


def _parse_identify(items: list[str], model: BaseModel) -> dict[str, float | None]:
    """``KEY`` or ``KEY=START`` (SI) -> {key: start or None}."""
    from flexpkm.ema import model_value
    from flexpkm.errors import InputError

    out: dict[str, float | None] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not key:
            raise InputError(f"--identify expects KEY or KEY=START, got {item!r}")
        model_value(model, key)
        if sep:
            try:
                out[key] = float(value)
            except ValueError:
                raise InputError(
                    f"--identify {key}: start value must be a number, got {value!r}"
                ) from None
        else:
            out[key] = None
    return out


def _comparison_table(title: str, cmp: Any) -> Any:
    from flexpkm._cli._output import Table

    table = Table(title=title)
    for col in ("test", "f test [Hz]", "model", "f model [Hz]", "error [%]", "MAC", "zeta test"):
        table.add_column(col, justify="right")
    for e in cmp.to_dict()["pairs"]:
        table.add_row(
            str(e["test_mode"]),
            f"{e['test_freq_hz']:.3f}",
            str(e["model_mode"]),
            f"{e['model_freq_hz']:.3f}",
            f"{100 * e['freq_error']:+.3f}",
            f"{e['mac']:.3f}",
            f"{100 * e['test_zeta']:.3f} %",
        )
    return table


#: Largest virtual test held in memory [bytes] (every record of every channel, float64).
MAX_TEST_BYTES = 1 << 30


def _check_record_size(hits: int, duration: float, fs_hz: float, n_channels: int) -> None:
    """``--hits`` x ``--duration`` x ``--fs-hz`` checked by their names, before any work."""
    from flexpkm.errors import InputError

    if not (math.isfinite(fs_hz) and fs_hz > 0):
        raise InputError(f"--fs-hz must be > 0 [Hz], got {fs_hz!r}")
    if not (math.isfinite(duration) and duration > 0):
        raise InputError(f"--duration must be > 0 [s], got {duration!r}")
    n_t = round(duration * fs_hz)
    if not 16 <= n_t <= 50_000_000:
        raise InputError(
            f"--duration x --fs-hz must give 16 .. 5e7 samples per record, got {n_t} "
            f"({duration:g} s at {fs_hz:g} Hz)"
        )
    size = max(int(hits), 1) * n_t * n_channels * 8
    if size > MAX_TEST_BYTES:
        raise InputError(
            f"--hits/--duration/--fs-hz: {hits} records of {n_t} samples x {n_channels} "
            f"channels hold about {size / 2**30:.1f} GiB (limit {MAX_TEST_BYTES / 2**30:.0f} GiB); "
            "use fewer --hits or a shorter --duration"
        )


def register(app: typer.Typer) -> None:
    """Add the ``ema`` command group to ``app``."""
    group = typer.Typer(
        help="Experimental modal analysis: virtual tests, test files to FRFs and modal "
        "tables, the model updated from a test.",
        no_args_is_help=True,
    )

    @group.command("frf")
    @handle_errors
    def frf_cmd(
        files: FilesArgument,
        out: Annotated[
            Path | None, typer.Option("--out", help="Write the FRFs + coherence as UFF 58.")
        ] = None,
        binary: Annotated[bool, typer.Option("--binary", help="UFF 58b (binary).")] = False,
        estimator: EstimatorOption = "H1",
        exp_window: ExpOption = None,
        no_force_window: NoForceWindowOption = False,
        keep_bad_hits: KeepOption = False,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Estimate FRFs and coherence from hammer time records (averaged over hits).

        Thesis section 3.2.3 (5 averaged hits); Bendat & Piersol 2010 (H1, H2, coherence).
        """
        import numpy as np

        from flexpkm.ema import write_uff_frf

        _check_plot(plot)
        if out is not None and out.suffix.lower() not in (".uff", ".unv"):
            from flexpkm.errors import InputError

            raise InputError(f"--out must end in .uff or .unv, got {str(out)!r}")
        frf = _frf_of(
            files,
            estimator=estimator,
            exp_window=exp_window,
            no_force_window=no_force_window,
            keep_bad_hits=keep_bad_hits,
        )
        if out is not None:
            write_uff_frf(out, frf, binary=binary)
        if plot is not None:
            from flexpkm.plotting import save_figure
            from flexpkm.plotting.ema import frf_figure

            save_figure(frf_figure(frf), plot)
        data = frf.to_dict()
        if frf.coherence is not None:
            coh = np.asarray(frf.coherence)[:, :, 1:]
            data["coherence_mean"] = float(np.mean(coh))
        data["out"] = None if out is None else str(out)
        if json_out:
            print_json(data)
            return
        typer.echo(
            f"{frf.n_out} responses x {frf.n_in} reference(s), {frf.n_freq} lines up to "
            f"{frf.freq_hz[-1]:g} Hz, {frf.form}, {frf.n_averages} averages"
        )
        for line in frf.rejected:
            typer.echo(f"rejected: {line}")
        if out is not None:
            typer.echo(f"wrote {out}")

    @group.command("fit")
    @handle_errors
    def fit_cmd(
        files: FilesArgument,
        band: Annotated[
            str, typer.Option("--band", help="Frequency band FMIN:FMAX [Hz], e.g. 10:800.")
        ],
        max_order: Annotated[
            int | None,
            typer.Option("--max-order", help="Highest model order (default 64 / references)."),
        ] = None,
        shapes_out: Annotated[
            Path | None,
            typer.Option("--shapes-out", help="Write the identified shapes as UFF 55."),
        ] = None,
        estimator: EstimatorOption = "H1",
        exp_window: ExpOption = None,
        no_force_window: NoForceWindowOption = False,
        keep_bad_hits: KeepOption = False,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Identify the modes in a band automatically (pLSCF, stabilisation, LSFD).

        Time records are turned into FRFs first (as ``flexpkm ema frf``); a UFF file of FRFs
        is fitted as it is.  Thesis section 3.2.3 (multimode fit, modal damping).
        """
        from flexpkm._cli._output import Table
        from flexpkm.ema import identify_modes, write_uff_modes
        from flexpkm.errors import InputError

        _check_plot(plot)
        w_band = parse_band(band)
        frf = _frf_of(
            files,
            estimator=estimator,
            exp_window=exp_window,
            no_force_window=no_force_window,
            keep_bad_hits=keep_bad_hits,
        )
        kw: dict[str, Any] = {}
        if max_order is not None:
            if not 3 <= max_order <= 400:
                raise InputError(f"--max-order must be in 3..400, got {max_order}")
            step = 2 if frf.n_in == 1 else 1
            kw["orders"] = list(range(2, max_order + 1, step))
        orders = kw.get("orders")
        with busy(f"identifying modes (model orders up to {orders[-1] if orders else 'default'})"):
            result = identify_modes(frf, w_band, **kw)
        if shapes_out is not None:
            write_uff_modes(shapes_out, result.modes)
        if plot is not None:
            from flexpkm.plotting import save_figure
            from flexpkm.plotting.ema import fit_figure

            save_figure(fit_figure(result), plot)
        if json_out:
            print_json(result.to_dict())
            return
        m = result.modes
        table = Table(title=f"modes in {band} Hz ({m.n_averages or '?'} averages)")
        for col in ("mode", "f [Hz]", "zeta [%]", "quality", "recon. err", "MAC nb", "complexity"):
            table.add_column(col, justify="right")
        d = m.to_dict()
        for e in d["modes"]:
            table.add_row(
                str(e["mode"]),
                f"{e['natural_freq_hz']:.3f}",
                f"{100 * e['zeta']:.3f}",
                f"{e['quality']:.2f}",
                f"{e['reconstruction_error']:.3f}",
                f"{e['mac_neighbour']:.2f}",
                f"{e['complexity']:.3f}",
            )
        table.print()
        for line in frf.rejected:
            typer.echo(f"rejected: {line}")

    @group.command("simulate-test")
    @handle_errors
    @machine_options
    def simulate_cmd(
        machine: MachineArgs,
        smartlink: SmartlinkOption = None,
        points: PointsOption = "tcp",
        hit: Annotated[
            list[str] | None,
            typer.Option(
                "--hit",
                help="Hammer position and direction POINT:DIR, e.g. tcp:x, tcp:-z "
                "(repeatable; default the first point along x).",
            ),
        ] = None,
        pzt: Annotated[int, typer.Option("--pzt", help="Smart link: driven PZT pair.")] = 1,
        tip_mass_scale: TipMassOption = 1.0,
        hits: Annotated[
            int, typer.Option("--hits", help="Hits per position (chirp periods): averages.")
        ] = 5,
        noise: Annotated[
            float, typer.Option("--noise", help="Sensor noise / channel RMS [-] (0.02 = 2 %).")
        ] = 0.02,
        noise_floor: Annotated[
            float,
            typer.Option("--noise-floor", help="Sensor noise floor / largest channel's RMS [-]."),
        ] = 1e-3,
        double_hit: Annotated[
            list[int] | None,
            typer.Option("--double-hit", help="Hit number (1-based) that bounces (repeatable)."),
        ] = None,
        fs_hz: Annotated[float, typer.Option("--fs-hz", help="Sampling rate [Hz].")] = 10_000.0,
        duration: Annotated[float, typer.Option("--duration", help="Record length [s].")] = 8.0,
        fmax_hz: Annotated[
            float, typer.Option("--fmax-hz", help="Smart link: chirp end frequency [Hz].")
        ] = 1000.0,
        quantity: Annotated[
            str,
            typer.Option("--quantity", help="Sensors: acceleration, velocity or displacement."),
        ] = "acceleration",
        modes: ModesOption = None,
        seed: Annotated[int, typer.Option("--seed", help="Seed of amplitudes and noise.")] = 0,
        out: Annotated[
            Path | None, typer.Option("--out", help="Write the time records as UFF 58.")
        ] = None,
        binary: Annotated[bool, typer.Option("--binary", help="UFF 58b (binary).")] = False,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Virtual test of a model: hammer hits on a PKM configuration, or a chirp on a PZT.

        Thesis section 3.2.3 (hammer on the platform, accelerometers, 10 kHz, 8 s, 5 hits)
        and section 4.3.1 (chirp 0-1000 Hz on a PZT actuator, the sensors' voltages).
        """
        from flexpkm._validation import check_int
        from flexpkm.ema import simulate_machine_test, simulate_smartlink_test, write_uff_time
        from flexpkm.errors import InputError

        _check_plot(plot)
        check_int("--hits", hits, lo=1)
        if out is not None and out.suffix.lower() not in (".uff", ".unv"):
            raise InputError(f"--out must end in .uff or .unv, got {str(out)!r}")
        mdl, setup = _setup_and_model(machine, smartlink, points, modes, tip_mass_scale)
        n_channels = 4 if smartlink is not None else 3 * len(points.split(",")) + 3
        # records: --hits per hammer position (one position by default), one chirp each
        n_refs = 1 if smartlink is not None or not hit else len(hit)
        _check_record_size(hits * n_refs, duration, fs_hz, n_channels)
        if smartlink is not None:
            if hit or double_hit:
                raise InputError("--hit and --double-hit are for a hammer test, not --smartlink")
            if not (math.isfinite(fmax_hz) and fmax_hz > 0):
                raise InputError(f"--fmax-hz must be > 0, got {fmax_hz!r}")
            with busy(f"simulating {hits} chirp record(s)"):
                test = simulate_smartlink_test(
                    mdl,  # type: ignore[arg-type]
                    setup,  # type: ignore[arg-type]
                    actuator=pzt,
                    n_averages=hits,
                    fs=fs_hz,
                    duration=duration,
                    band=(0.0, 2 * math.pi * fmax_hz),
                    noise=noise,
                    noise_floor=noise_floor,
                    seed=seed,
                )
        else:
            with busy(f"simulating {hits} hit(s) per reference"):
                test = simulate_machine_test(
                    mdl,  # type: ignore[arg-type]
                    setup,  # type: ignore[arg-type]
                    hits=None if not hit else [_parse_hit(h) for h in hit],
                    quantity=quantity,
                    n_hits=hits,
                    fs=fs_hz,
                    duration=duration,
                    noise=noise,
                    noise_floor=noise_floor,
                    double_hits=[k - 1 for k in (double_hit or [])],
                    seed=seed,
                )
        if out is not None:
            write_uff_time(out, test.records, binary=binary)
        if plot is not None:
            from flexpkm.plotting import save_figure

            save_figure(test.plot().figure, plot)
        data = test.to_dict()
        data["out"] = None if out is None else str(out)
        if json_out:
            print_json(data)
            return
        typer.echo(
            f"{test.excitation} test of {data['model']}: {data['n_records']} records x "
            f"{len(data['channels'])} channels x {data['n_t']} samples at {data['fs_hz']:g} Hz"
        )
        typer.echo("nodes: " + ", ".join(f"{k} = {v}" for k, v in data["nodes"].items()))
        typer.echo(
            "model modes [Hz]: "
            + ", ".join(f"{f:.2f}" for f in data["truth"]["natural_freq_hz"][:12])
        )
        if out is not None:
            typer.echo(f"wrote {out}")

    @group.command("update")
    @handle_errors
    @machine_options
    def update_cmd(
        machine: MachineArgs,
        table_file: Annotated[
            Path,
            typer.Argument(
                help="Modal table: the JSON of 'flexpkm ema fit --json' or UFF 55 shapes."
            ),
        ],
        smartlink: SmartlinkOption = None,
        points: PointsOption = "tcp",
        tip_mass_scale: TipMassOption = 1.0,
        identify: Annotated[
            list[str] | None,
            typer.Option(
                "--identify",
                help="Model key to identify, KEY or KEY=START (SI), e.g. "
                "structure.servo_stiffness=1e7 (repeatable).",
            ),
        ] = None,
        residuals: Annotated[
            str,
            typer.Option("--residuals", help="Comma list of frequency, shape, frf."),
        ] = "frequency",
        frf_file: Annotated[
            Path | None,
            typer.Option("--frf", help="UFF file of the measured FRFs (for the frf residual)."),
        ] = None,
        band: Annotated[
            str | None,
            typer.Option("--band", help="FRF residual band FMIN:FMAX [Hz]."),
        ] = None,
        no_damping: Annotated[
            bool, typer.Option("--no-damping", help="Do not take the test's modal damping.")
        ] = False,
        mac_min: Annotated[
            float, typer.Option("--mac-min", help="Smallest MAC of a mode pair [-].")
        ] = 0.8,
        modes: ModesOption = None,
        out: Annotated[
            Path | None, typer.Option("--out", help="Write the updated model as TOML.")
        ] = None,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Update a model from a modal table: identified parameters, then modal damping.

        Thesis section 3.2.3 (the FE model takes the modal damping of the tests) and 6.2
        (joint stiffness and damping from experiments).
        """

        from flexpkm.ema import (
            RESIDUALS,
            read_frf,
            read_modal_table,
            update_damping,
            update_parameters,
            write_model_toml,
        )
        from flexpkm.errors import InputError

        _check_plot(plot)
        if out is not None and out.suffix.lower() != ".toml":
            raise InputError(f"--out must end in .toml, got {str(out)!r}")
        kinds = tuple(r.strip() for r in residuals.split(",") if r.strip())
        if not kinds or any(k not in RESIDUALS for k in kinds):
            raise InputError(
                f"--residuals must be a comma list of {', '.join(RESIDUALS)}, got {residuals!r}"
            )
        if "frf" in kinds and (frf_file is None or band is None):
            raise InputError("--residuals frf needs --frf FILE and --band FMIN:FMAX")
        if "frf" not in kinds and frf_file is not None:
            raise InputError("--frf is used by --residuals frf only")
        w_band = None if band is None else parse_band(band)
        if not identify and no_damping:
            raise InputError("nothing to update: give --identify KEY and/or drop --no-damping")
        mdl, setup = _setup_and_model(machine, smartlink, points, modes, tip_mass_scale)
        params = _parse_identify(identify or [], mdl)
        table = read_modal_table(table_file)
        frf = None
        if frf_file is not None and w_band is not None:
            frf = read_frf(frf_file).band(*w_band)
        data: dict[str, Any] = {
            "model": getattr(mdl, "name", ""),
            "setup": setup.to_dict(),
            "table": str(table_file),
        }
        updated = mdl
        header = [f"updated by flexpkm ema update from {table_file}"]
        first = last = up = None
        if params:
            up = update_parameters(
                mdl, table, setup, params, residuals=kinds, frf=frf, mac_min=mac_min
            )
            updated = up.model
            data["identification"] = up.to_dict()
            first, last = up.before, up.after
            for p in up.to_dict()["parameters"]:
                header.append(
                    f"{p['key']} = {p['value']:.6g} (start {p['start']:.6g}, "
                    f"+-{100 * p['std_rel']:.3g} % 1 sigma): {p['statement']}"
                )
        if not no_damping:
            du = update_damping(updated, table, setup, mac_min=mac_min)
            updated = du.model
            data["damping"] = du.to_dict()
            first = first or du.before
            last = du.after
            header.append(
                "damping.zeta from the test for model modes "
                + ", ".join(str(m) for m in data["damping"]["updated_modes"])
            )
        assert first is not None and last is not None
        data["before"], data["after"] = first.to_dict(), last.to_dict()
        if out is not None:
            write_model_toml(out, updated, header=header)
        if plot is not None:
            from flexpkm.plotting import save_figure

            save_figure(up.plot() if up is not None else last.plot().figure, plot)
        data["out"] = None if out is None else str(out)
        if json_out:
            print_json(data)
            return
        _comparison_table("test against the start model", first).print()
        _comparison_table("test against the updated model", last).print()
        for line in header[1:]:
            typer.echo(line)
        if out is not None:
            typer.echo(f"wrote {out}")

    app.add_typer(group, name="ema")
