"""``flexpkm lobes``: milling stability lobe diagram (chatter).

The cut comes from a milling model file (``--milling``); the tool-tip dynamics from one
of three sources, exactly one per run:

* the file's ``[[mode]]`` tables (no machine option, no ``--frf``);
* a machine model in a configuration (any of the shared machine options ``--model``,
  ``--config``, ``--joints``, ``--pose``, ``--frame``): the FE modes' tool-tip receptance
  in the plane of the cut; the file's ``[[mode]]`` tables, if any, are then unused;
* a measured FRF file (``--frf``, UFF 58): the zero-order method on the measured 2 x 2 FRF,
  the semi-discretisation on a modal model identified from it.

``--set`` overrides are routed by their first key: ``cutting.*`` and ``mode*`` go to the
milling file, any other key to the machine model (or to the milling file when there is no
machine).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, Any

import typer

from flexpkm._cli._common import (
    JsonOption,
    MachineArgs,
    PlotOption,
    Progress,
    busy,
    handle_errors,
    machine_fe,
    machine_options,
    print_json,
)

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.chatter import MillingProcess, StabilityLobes
    from flexpkm.systems import ModalSystem

#: Most spindle speeds ``--rpm`` may ask for.
MAX_SPEEDS = 20_000
#: The cut used with a machine or a measured FRF when ``--milling`` is not given.
DEFAULT_CUT = "milling_pkm"
#: First keys of ``--set`` that belong to the milling file.
MILLING_KEYS = ("cutting", "mode", "name", "description")
#: Machine options that select the tool-tip structure from a machine model.
MACHINE_OPTIONS = ("model", "config", "joints", "pose", "frame")


def parse_rpm_range(text: str) -> list[float]:
    """Parse ``--rpm FROM:TO:N`` into N equally spaced speeds [rpm], FROM < TO, N >= 2."""
    import numpy as np

    from flexpkm.errors import InputError

    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        lo, hi, count = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise InputError(f"--rpm expects FROM:TO:N (e.g. 5000:25000:200), got {text!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo <= 0:
        raise InputError(f"--rpm: FROM and TO must be finite speeds > 0, got {text!r}")
    if lo >= hi:
        raise InputError(f"--rpm range is reversed or empty: FROM must be < TO, got {text!r}")
    if not 2 <= count <= MAX_SPEEDS:
        raise InputError(f"--rpm: N must be between 2 and {MAX_SPEEDS}, got {count}")
    return [float(v) for v in np.linspace(lo, hi, count)]


def split_overrides(overrides: list[str] | None, machine: bool) -> tuple[list[str], list[str]]:
    """Route ``--set`` items: ``(to the milling file, to the machine model)``."""
    from flexpkm.models import parse_override

    milling: list[str] = []
    other: list[str] = []
    for item in overrides or ():
        key, _ = parse_override(item)
        (milling if key[0] in MILLING_KEYS or not machine else other).append(item)
    return milling, other


def _given(ctx: typer.Context, name: str) -> bool:
    """Whether the option ``name`` was typed (or set in the environment), not defaulted."""
    source = ctx.get_parameter_source(name)
    return source is not None and source.name != "DEFAULT"


#: Largest estimated time of a lobe diagram [s] and memory of one speed's matrices [bytes]
#: accepted by ``flexpkm lobes`` (see :func:`sdm_cost`).
MAX_SDM_TIME_S = 1800.0
MAX_SDM_POINT_BYTES = 1 << 30


def sdm_cost(n_state: int, steps: Any) -> tuple[float, float]:
    """Rough time [s] of an SDM lobe diagram and the memory [bytes] of its largest speed.

    ``n_state`` = 2 x modes of the tool tip, ``steps`` the discretisation number of each
    speed.  Memory: the step exponentials and the monodromy matrix of one speed,
    ``8 (3 m s^2 + 4 d^2)`` with ``s = n + 4`` and ``d = n + 2 (m + 1)`` (as batched in
    :mod:`flexpkm.analysis.chatter.sdm`).  Time: ``2e-6 d^2 n / 2`` s per speed, measured
    on one core for the 1-DOF benchmark (0.013 s at m = 40, 1.3 s at m = 400).
    """
    import numpy as np

    m = np.asarray(steps, dtype=float)
    d = n_state + 2.0 * (m + 1.0)
    side = n_state + 4.0
    mem = float(np.max(8.0 * (3.0 * m * side**2 + 4.0 * d**2)))
    return float(np.sum(2e-6 * d**2 * max(1.0, n_state / 2.0))), mem


def check_zoa_budget(n_modes: int, n_speeds: int, *, limit_s: float = MAX_SDM_TIME_S) -> None:
    """Refuse up front a ZOA run estimated above ``limit_s`` (default
    :data:`MAX_SDM_TIME_S`): roughly 5 ms per speed and mode (measured on one core: ~1 s
    per speed for prototype III's 198 modes at low speeds, where the lobes cross most
    often)."""
    from flexpkm.errors import InputError

    est = 5e-3 * n_speeds * max(n_modes, 1)
    if est > limit_s:
        raise InputError(
            f"--rpm/--modes: ZOA over {n_speeds} speeds with {n_modes} modes would take roughly "
            f"{_duration(est)} (limit {_duration(limit_s)}); use fewer speeds or modes"
        )


def _duration(seconds: float) -> str:
    return f"{seconds / 60:.0f} min" if seconds >= 120 else f"{seconds:.0f} s"


def check_sdm_budget(
    dynamics: Any,
    process: Any,
    speeds: list[float],
    steps: int | None,
    *,
    steps_option: str | None = "--steps",
    limit_s: float = MAX_SDM_TIME_S,
) -> None:
    """Refuse up front an SDM run above :data:`MAX_SDM_TIME_S` or
    :data:`MAX_SDM_POINT_BYTES`, naming the options and the estimate (``steps_option``
    None: the command has no option for the steps)."""
    import numpy as np

    from flexpkm.analysis.chatter import discretisation_steps
    from flexpkm.errors import InputError

    if steps is None:
        m = discretisation_steps(dynamics, process, np.asarray(speeds))
    else:
        m = np.full(len(speeds), steps)
    n_state = 2 * int(dynamics.n_modes)
    t, mem = sdm_cost(n_state, m)
    what = f"{len(speeds)} speeds (--rpm), {n_state // 2} modes, up to {int(np.max(m))} steps"
    st = "" if steps_option is None else f"{steps_option}/"
    fewer = "--modes" if steps_option is None else f"{steps_option} or --modes"
    if mem > MAX_SDM_POINT_BYTES:
        raise InputError(
            f"{st}--modes: SDM with {what} needs about {mem / 2**30:.1f} GiB per speed "
            f"(limit {MAX_SDM_POINT_BYTES / 2**30:.0f} GiB); use fewer {fewer}"
        )
    if t > limit_s:
        raise InputError(
            f"--rpm{'' if steps_option is None else '/' + steps_option}: SDM with {what} "
            f"would take roughly {_duration(t)} (limit {_duration(limit_s)}); use "
            f"fewer speeds{'' if steps_option is None else ' or steps'}, or --method zoa"
        )


#: Spindle speeds per call of the library (and per progress step) for a tool tip of one
#: mode: bounds the memory of the vectorised ZOA (speeds x crossings x modes: 1.2 GiB for
#: 200 speeds of prototype III's 198 modes) and of the SDM batches.
SPEED_CHUNK = {"zoa": 200, "sdm": 10}


def speed_chunk(method: str, n_modes: int) -> int:
    """Speeds per library call: :data:`SPEED_CHUNK`, fewer for many modes (ZOA)."""
    if method == "zoa":
        return max(1, min(SPEED_CHUNK["zoa"], 2000 // max(int(n_modes), 1)))
    return SPEED_CHUNK[method]


def _lobes_in_chunks(
    dynamics: Any,
    process: Any,
    speeds: list[float],
    *,
    method: str,
    steps: int | None,
    depth_max: float | None,
) -> StabilityLobes:
    """:func:`stability_lobes` over ``speeds`` in chunks, with progress on stderr, then
    its minimum located between the speeds (:func:`refine_lobe_minimum`, on the joined
    diagram, so that a lobe bottom at a chunk boundary is found as well).

    Each speed's critical depth is found on its own, so the chunks join exactly.
    """
    import dataclasses

    import numpy as np

    from flexpkm._validation import readonly
    from flexpkm.analysis.chatter import refine_lobe_minimum, stability_lobes

    size = speed_chunk(method, int(getattr(dynamics, "n_modes", 1)))
    parts = []
    with Progress(f"stability lobes ({method}, spindle speeds)", len(speeds)) as bar:
        for i in range(0, len(speeds), size):
            chunk = speeds[i : i + size]
            parts.append(
                stability_lobes(
                    dynamics,
                    process,
                    chunk,
                    method=method,
                    steps=steps,
                    depth_max=None if depth_max is None else depth_max * 1e-3,
                    refine_min=False,
                )
            )
            bar.advance(len(chunk))

    def cat(name: str) -> Any:
        return readonly(np.concatenate([getattr(p, name) for p in parts]))

    joined = dataclasses.replace(
        parts[0],
        rpm=cat("rpm"),
        critical_depth=cat("critical_depth"),
        kind=tuple(k for p in parts for k in p.kind),
        chatter_frequency=cat("chatter_frequency"),
        multiplier=cat("multiplier"),
        steps=None if parts[0].steps is None else cat("steps"),
    )
    with busy("locating the lowest critical depth between the speeds"):
        return refine_lobe_minimum(dynamics, process, joined, steps=steps)


def _pose_of(head: dict[str, Any]) -> list[float] | None:
    """The tool pose ``(x, y, z [m], a, b, c [rad])`` of a machine header, None for a frame."""
    cfg = head.get("configuration")
    if not cfg:
        return None
    p = cfg["pose"]
    return [p["x_m"], p["y_m"], p["z_m"], *(math.radians(p[f"{k}_deg"]) for k in "abc")]


def _modal_summary(system: ModalSystem) -> dict[str, Any]:
    from flexpkm.analysis.chatter import residual_share

    return {
        "n_modes": system.n_modes,
        "natural_freq_hz": (system.omega / (2 * math.pi)).tolist(),
        "zeta": system.zeta.tolist(),
        "residual_compliance": bool(system.D.any()),
        "residual_share": residual_share(system),
    }


def _machine_dynamics(
    machine: MachineArgs, *, method: str, n_modes: int, point: str, feed_deg: float
) -> tuple[ModalSystem, dict[str, Any]]:
    """The tool-tip model of the machine in its configuration, and the JSON header."""
    from flexpkm.analysis.chatter import cutting_axes, tool_tip_system_from_fe
    from flexpkm.analysis.modal import modal_analysis

    fe, head = machine_fe(machine)
    modal = modal_analysis(fe, n_modes)
    pose = _pose_of(head)
    if pose is not None:
        axes = cutting_axes(pose, math.radians(feed_deg))
    else:  # a plain frame: the base axes, the feed turned about z
        from flexpkm.analysis.chatter import rotation_about_z

        axes = rotation_about_z(math.radians(feed_deg))
    system = tool_tip_system_from_fe(modal, point=point, residual=method == "zoa", axes=axes)
    info = {"machine": head, "tool_tip": {**_modal_summary(system), "cutting_axes": axes.tolist()}}
    return system, info


def _measured_dynamics(
    path: str, *, method: str, node: int | None, band: str | None
) -> tuple[Any, dict[str, Any], list[str]]:
    """The measured 2 x 2 FRF (zoa) or the modal model fitted to it (sdm)."""

    from flexpkm.analysis.chatter import (
        receptance_fit_error,
        tool_tip_frf,
        tool_tip_node,
        tool_tip_system_from_modal_constants,
    )
    from flexpkm.ema import Channel, FRFData, identify_modes, read_frf

    data = read_frf(path).to_form("receptance")
    outs = [(c.node, c.direction) for c in data.outputs]
    ins = [(c.node, c.direction) for c in data.inputs]
    tip = tool_tip_node(outs, ins, node=node)
    measured = tool_tip_frf(data.omega, data.H, outs, ins, node=tip)
    info: dict[str, Any] = {"frf": {"file": path, "node": tip, **data.to_dict()}}
    notes = []
    if method == "zoa":
        if band is not None:
            from flexpkm.errors import InputError

            raise InputError("--band applies to --method sdm with --frf only (the modal fit)")
        if data.window_decay > 0:
            notes.append(
                f"the FRF carries an exponential window (decay {data.window_decay:g} 1/s): "
                "its added damping makes the zero-order depths optimistic; --method sdm "
                "fits the modes with the window removed"
            )
        return measured, info, notes
    from flexpkm._cli.ema import parse_band

    fit_band = (
        (float(measured.omega[0]), float(measured.omega[-1])) if band is None else parse_band(band)
    )
    xy = [Channel(tip, d, "displacement") for d in (1, 2)]
    forces = [Channel(tip, d, "force") for d in (1, 2)]
    sub = FRFData(
        measured.H,
        measured.omega,
        xy,
        forces,
        "receptance",
        window_decay=data.window_decay,
        source=data.source,
    )
    fit = identify_modes(sub, fit_band)
    modes = fit.modes
    assert modes.modal_constants is not None  # identify_modes always gives them
    channels = [(tip, 1), (tip, 2)]
    system = tool_tip_system_from_modal_constants(
        modes.omega, modes.zeta, modes.modal_constants, channels, channels, name=path
    )
    error = receptance_fit_error(system, measured, band=fit_band, window_decay=data.window_decay)
    info["fit"] = {
        **fit.to_dict(),
        "receptance_fit_error": error,
        "fit_band_hz": [fit_band[0] / (2 * math.pi), fit_band[1] / (2 * math.pi)],
    }
    info["tool_tip"] = _modal_summary(system)
    notes.append(
        f"semi-discretisation on {system.n_modes} mode(s) identified in "
        f"{fit_band[0] / (2 * math.pi):.4g}-{fit_band[1] / (2 * math.pi):.4g} Hz; the real-mode "
        f"model reproduces the measured 2 x 2 FRF there to {100 * error:.3g} % (relative RMS)"
    )
    return system, info, notes


def _title(source: str, info: dict[str, Any], milling: str, process: MillingProcess) -> str:
    if source == "machine":
        head = info["machine"]
        where = head.get("frame") or f"{head['model']} {head['configuration']['name']}"
    elif source == "frf":
        where = f"{info['frf']['file']} (node {info['frf']['node']})"
    else:
        where = milling
    return (
        f"{where}: {process.direction}-milling, a/D = {process.radial_immersion:g}, "
        f"{process.teeth} teeth"
    )


def _print_table(title: str, lobes: StabilityLobes, method: str) -> None:
    from flexpkm._cli._output import Table

    depth = lobes.critical_depth
    table = Table(title=f"{title}: lobe minima ({method})")
    for col in ("spindle speed [rpm]", "critical depth [mm]", "kind"):
        table.add_column(col, justify="right")
    for i in range(depth.size):
        lower_left = i == 0 or depth[i] <= depth[i - 1]
        lower_right = i == depth.size - 1 or depth[i] <= depth[i + 1]
        if lower_left and lower_right and math.isfinite(depth[i]):
            table.add_row(f"{lobes.rpm[i]:.0f}", f"{depth[i] * 1e3:.4g}", lobes.kind[i])
    table.print()


def register(app: typer.Typer) -> None:
    """Add the ``lobes`` command to ``app``."""

    @app.command("lobes")
    @handle_errors
    @machine_options
    def lobes_cmd(
        ctx: typer.Context,
        machine: MachineArgs,
        milling: Annotated[
            str | None,
            typer.Option(
                "--milling",
                help="Milling model: the cut, and the tool-tip modes unless a machine or "
                f"--frf gives them (embedded name or file; default {DEFAULT_CUT} with a "
                "machine or --frf).",
            ),
        ] = None,
        frf: Annotated[
            str | None,
            typer.Option("--frf", help="Measured tool-tip FRFs (UFF 58) instead of modes."),
        ] = None,
        frf_node: Annotated[
            int | None,
            typer.Option("--frf-node", help="Tool-tip node of --frf (default: the only one)."),
        ] = None,
        band: Annotated[
            str | None,
            typer.Option(
                "--band",
                help="--frf with --method sdm: band FMIN:FMAX [Hz] of the modal fit "
                "(default: all the data).",
            ),
        ] = None,
        modes: Annotated[
            int,
            typer.Option("--modes", help="Machine: FE modes of the tool-tip model."),
        ] = 12,
        point: Annotated[
            str, typer.Option("--point", help="Machine: tool-tip output point.")
        ] = "tcp",
        feed_deg: Annotated[
            float,
            typer.Option(
                "--feed-deg",
                help="Machine: feed direction in the base x-y plane [deg] from x.",
            ),
        ] = 0.0,
        rpm: Annotated[
            str, typer.Option("--rpm", help="Spindle speeds FROM:TO:N [rpm].")
        ] = "5000:25000:200",
        method: Annotated[
            str,
            typer.Option(
                "--method", help="sdm (semi-discretisation, time domain) or zoa (zero order)."
            ),
        ] = "sdm",
        steps: Annotated[
            int | None,
            typer.Option("--steps", help="SDM steps per tooth pass (default: automatic)."),
        ] = None,
        depth_max_mm: Annotated[
            float | None,
            typer.Option("--depth-max-mm", help="SDM: largest depth scanned [mm]."),
        ] = None,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Critical axial depth of cut over spindle speed (stability lobes).

        Zero-order approximation (Altintas and Budak 1995) or first-order
        semi-discretisation (Insperger and Stepan 2004).  The cut comes from a milling
        model file (kind = "milling"); the tool-tip dynamics from its mode tables, from
        a machine model in a configuration (--model/--config/--joints/--pose/--frame, the
        FE modes in the plane of the cut, normal to the tool axis), or from measured FRFs
        (--frf, UFF 58).  --set cutting.*/mode* keys go to the milling file, others to the
        machine.
        """
        from flexpkm._validation import check_choice, check_int, check_positive, check_real
        from flexpkm.analysis.chatter import (
            METHODS,
            milling_from_model,
            process_from_model,
        )
        from flexpkm.errors import InputError
        from flexpkm.models import load_model

        speeds = parse_rpm_range(rpm)
        check_choice("--method", method, METHODS)
        m = None if steps is None else check_int("--steps", steps, lo=1, hi=2000)
        top = None if depth_max_mm is None else check_positive("--depth-max-mm", depth_max_mm)
        if method == "zoa" and (m is not None or top is not None):
            raise InputError("--steps and --depth-max-mm apply to --method sdm only")
        if plot is not None:
            from pathlib import Path

            if Path(plot).suffix.lower() not in {".png", ".pdf", ".svg", ".jpg", ".jpeg"}:
                raise InputError(f"--plot must end in .png, .pdf, .svg or .jpg, got {plot!r}")
        on_machine = any(_given(ctx, name) for name in MACHINE_OPTIONS)
        if frf is not None and on_machine:
            raise InputError(
                "--frf and the machine options (--model/--config/--joints/--pose/--frame) "
                "both give the tool-tip dynamics; choose one"
            )
        if frf is None and frf_node is not None:
            raise InputError("--frf-node applies to --frf only")
        if frf is None and band is not None:
            raise InputError("--band applies to --frf only")
        nm = check_int("--modes", modes, lo=1, hi=500)
        feed = check_real("--feed-deg", feed_deg)
        if not on_machine and any(_given(ctx, n) for n in ("modes", "point", "feed_deg")):
            raise InputError("--modes, --point and --feed-deg apply to a machine model only")
        to_milling, to_machine = split_overrides(machine.set_, on_machine)
        if milling is None:
            if not on_machine and frf is None:
                raise InputError(
                    "give --milling FILE (the cut and its [[mode]] tables), or take the "
                    "tool-tip structure from a machine (--model/--config/--pose) or --frf"
                )
            milling = DEFAULT_CUT
        model = load_model(milling, to_milling, kind="milling")
        notes: list[str] = []
        with busy("tool-tip dynamics"):
            dynamics: Any
            info: dict[str, Any] = {}
            if on_machine:
                import dataclasses

                source = "machine"
                process = process_from_model(model)
                dynamics, info = _machine_dynamics(
                    dataclasses.replace(machine, set_=to_machine),
                    method=method,
                    n_modes=nm,
                    point=point,
                    feed_deg=feed,
                )
            elif frf is not None:
                source = "frf"
                process = process_from_model(model)
                dynamics, info, notes = _measured_dynamics(
                    frf, method=method, node=frf_node, band=band
                )
            else:
                source = "milling"
                process, dynamics = milling_from_model(model)
                info = {"tool_tip": _modal_summary(dynamics)}
            if source != "milling" and model.mode:
                notes.append(
                    f"the {len(model.mode)} [[mode]] table(s) of {model.name} are unused: the "
                    f"tool-tip dynamics come from the {source}"
                )
            if method == "sdm":
                check_sdm_budget(dynamics, process, speeds, m)
            else:
                check_zoa_budget(int(getattr(dynamics, "n_modes", 1)), len(speeds))
        lobes = _lobes_in_chunks(dynamics, process, speeds, method=method, steps=m, depth_max=top)
        title = _title(source, info, model.name, process)
        if plot:
            from flexpkm.plotting import new_figure, save_figure

            fig, ax = new_figure()
            lobes.plot(ax)
            ax.set_title(f"{title} ({method})")
            try:
                save_figure(fig, plot)
            except OSError as exc:
                raise InputError(f"--plot: cannot write {plot!r}: {exc}") from None
        for note in notes:
            typer.echo(f"note: {note}", err=True)
        if json_out:
            print_json(
                {"source": source, "milling": model.name, **info, "notes": notes, **lobes.to_dict()}
            )
            return
        _print_table(title, lobes, method)
        if math.isfinite(lobes.min_critical_depth):
            typer.echo(
                f"min critical depth {lobes.min_critical_depth * 1e3:.4g} mm at "
                f"{lobes.rpm_of_min:.0f} rpm"
            )
        else:
            typer.echo("stable at every speed up to the largest depth scanned")
