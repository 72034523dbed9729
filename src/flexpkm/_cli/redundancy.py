"""``flexpkm redundancy``: the redundant roll angle, tool paths, the emulator, architectures.

Subcommands (thesis sections 3.3.2, 3.3.3, 6.2 and Fig. 3.16):

* ``roll`` — the roll about the tool axis swept at one pose over every IK branch, with the
  stiffest roll located exactly;
* ``path`` — the stiffest roll per point of a tool path (CSV) under joint limits and a
  roll-rate bound, from the FE model or a trained emulator (``--surrogate FILE``);
* ``surrogate`` — train the stiffness emulator on FE evaluations and report its held-out
  error (``--out FILE.npz`` keeps it for ``path --surrogate``);
* ``architectures`` — the four architectures of section 3.3.2 at Home;
* ``fidelity`` — detailed vs simplified prototype III over the 8 configurations.

Each command body is a function ``<name>_command`` registered by :func:`add_commands`, so
another group (``flexpkm sweep``) can take ``path`` and ``surrogate`` with one call.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Annotated, Any

import typer

from flexpkm._cli._common import (
    JsonOption,
    ModelOption,
    PlotOption,
    SetOption,
    handle_errors,
    parse_float_list,
    print_json,
)
from flexpkm._cli._output import Table, busy
from flexpkm.errors import InputError

ToolPoseOption = Annotated[
    str,
    typer.Option(
        "--pose",
        help=r"Tool pose x,y,z [m],a,b [deg] (a sixth value, the roll, is ignored).",
    ),
]
FmaxOption = Annotated[float, typer.Option("--fmax-hz", help="Top of the band [Hz].")]
ModesOption = Annotated[int, typer.Option("--modes", help="Modes in the superposition.")]
DirectionsOption = Annotated[
    str, typer.Option("--directions", help="Directions of the objective (min over them): xyz.")
]


#: Rough time of one FE evaluation of a configuration (assembly, modes, exact minimum
#: dynamic stiffness) [s]: measured 0.07-0.1 s for prototype III on one core.
FE_EVALUATION_S = 0.1
#: Longest estimated run accepted up front [s], and the most training points of the
#: Gaussian-process emulator (its kernel matrices take ~3 n^2 doubles: ~0.9 GB at 6000).
MAX_RUN_S = 1800.0
MAX_GP_TRAIN = 6000


def check_run_time(option: str, n_evaluations: int, what: str) -> None:
    """Refuse up front a run whose estimate (``n_evaluations`` x :data:`FE_EVALUATION_S`)
    exceeds :data:`MAX_RUN_S`, naming ``option`` and the estimate."""
    est = n_evaluations * FE_EVALUATION_S
    if est > MAX_RUN_S:
        raise InputError(
            f"{option}: {what} = {n_evaluations} FE evaluations would take roughly "
            f"{est / 60:.0f} min (~{FE_EVALUATION_S:g} s each; limit {MAX_RUN_S / 60:.0f} min, "
            f"at most {int(MAX_RUN_S / FE_EVALUATION_S)} evaluations)"
        )


def _model(name: str, overrides: list[str] | None) -> Any:
    from flexpkm.models import load_model

    return load_model(name, overrides or (), kind="pkm")


def _band(fmax_hz: float) -> tuple[float, float]:
    from flexpkm._validation import check_positive

    f = check_positive("--fmax-hz", fmax_hz)
    if f <= 1.0 or f > 1.0e5:
        raise InputError(f"--fmax-hz must be in (1, 1e5] Hz, got {f:g}")
    return (2.0 * math.pi * 1.0, 2.0 * math.pi * f)


def _directions(text: str) -> tuple[str, ...]:
    d = tuple(text.strip().lower())
    if not d or any(c not in "xyz" for c in d) or len(set(d)) != len(d):
        raise InputError(f"--directions must be letters of xyz, each once, got {text!r}")
    return d


def _tool_pose(text: str) -> list[float]:
    v = parse_float_list("--pose", text)
    if len(v) not in (5, 6):
        raise InputError(f"--pose needs x,y,z [m],a,b [deg] (5 or 6 values), got {len(v)}")
    return [v[0], v[1], v[2], math.radians(v[3]), math.radians(v[4]), 0.0]


def _roll_grid(text: str) -> list[float]:
    """``FROM:TO:N`` [deg] → N rolls [rad]."""
    import numpy as np

    parts = text.split(":")
    try:
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3:
            raise ValueError
    except (ValueError, IndexError):
        raise InputError(f"--roll must be FROM:TO:N in degrees, got {text!r}") from None
    if (
        not (math.isfinite(lo) and math.isfinite(hi))
        or n < 1
        or n > 100_000
        or (n > 1 and hi <= lo)
    ):
        raise InputError(
            f"--roll must be FROM:TO:N with FROM < TO and 1 <= N <= 100000, got {text!r}"
        )
    if max(abs(lo), abs(hi)) > 360.0:  # a roll repeats after a turn
        raise InputError(f"--roll must lie within -360..360 deg (one turn), got {text!r}")
    return [float(v) for v in np.deg2rad(np.linspace(lo, hi, n))]


def read_tool_path(path: str) -> Any:
    """Tool poses (n, 6) [m, rad] from a CSV with a header naming ``x, y, z`` [m] and
    ``a_deg, b_deg`` [deg] (a ``c_deg`` column is ignored: the roll is chosen)."""
    import csv

    import numpy as np

    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(line for line in fh if line.strip() and not line.startswith("#")))
    if not rows:
        raise InputError(f"--path {path!r} is empty")
    head = [h.strip().lower() for h in rows[0]]
    need = ("x", "y", "z", "a_deg", "b_deg")
    missing = [k for k in need if k not in head]
    if missing:
        raise InputError(
            f"--path {path!r}: the header must name {', '.join(need)}; missing {', '.join(missing)}"
        )
    cols = [head.index(k) for k in need]
    out = []
    for k, row in enumerate(rows[1:], start=2):
        try:
            v = [float(row[c]) for c in cols]
        except (ValueError, IndexError):
            raise InputError(
                f"--path {path!r} line {k}: expected numbers in {', '.join(need)}"
            ) from None
        if not all(math.isfinite(x) for x in v):
            raise InputError(f"--path {path!r} line {k}: values must be finite")
        out.append([v[0], v[1], v[2], math.radians(v[3]), math.radians(v[4]), 0.0])
    if not out:
        raise InputError(f"--path {path!r} has a header but no poses")
    return np.array(out)


def _save_plot(plot: str | None, draw: Callable[[Any], Any], title: str) -> None:
    if plot is None:
        return
    from flexpkm.plotting import new_figure, save_figure

    fig, ax = new_figure(size=(7.5, 4.5))
    draw(ax)
    fig.suptitle(title)
    try:
        save_figure(fig, plot)
    except OSError as exc:
        raise InputError(f"--plot: cannot write {plot!r}: {exc}") from None


def roll_command(
    model: ModelOption = "prototype3",
    pose: ToolPoseOption = "0.005,0,0.30,5,0",
    roll: Annotated[
        str | None,
        typer.Option("--roll", help="Rolls FROM:TO:N [deg] (default: the feasible range)."),
    ] = None,
    n_rolls: Annotated[int, typer.Option("--n-rolls", help="Rolls over the feasible range.")] = 61,
    branches: Annotated[str, typer.Option("--branches", help="all or model.")] = "all",
    modes: ModesOption = 30,
    fmax_hz: FmaxOption = 1000.0,
    directions: DirectionsOption = "xyz",
    set_: SetOption = None,
    plot: PlotOption = None,
    json_out: JsonOption = False,
) -> None:
    """Sweep the roll about the tool axis at a pose (every IK branch); the stiffest roll.

    Thesis section 3.3.3, Figs 3.19-3.20.
    """
    from flexpkm._validation import check_choice, check_int
    from flexpkm.analysis.redundancy import roll_study

    mdl = _model(model, set_)
    check_choice("--branches", branches, ("all", "model"))
    nm = check_int("--modes", modes, lo=1, hi=500)
    n = check_int("--n-rolls", n_rolls, lo=2, hi=10_000)
    n_roll = n if roll is None else len(_roll_grid(roll))
    n_branch = 1 if branches == "model" else 2**mdl.n_chains
    check_run_time(
        "--n-rolls" if roll is None else "--roll",
        n_roll * n_branch,
        f"{n_roll} rolls x up to {n_branch} branches",
    )
    with busy("sweeping the roll"):
        rs = roll_study(
            mdl,
            _tool_pose(pose),
            rolls=None if roll is None else _roll_grid(roll),
            n_rolls=n,
            branches=branches,
            band=_band(fmax_hz),
            n_modes=nm,
            directions=_directions(directions),
        )
    _save_plot(plot, rs.plot, f"{mdl.name}: minimum dynamic stiffness vs roll")
    if json_out:
        print_json({"model": mdl.name, **rs.to_dict()})
        return
    table = Table(title=f"{mdl.name}: roll about the tool axis (objective = min over {directions})")
    for col in (
        "branch",
        "feasible rolls [deg]",
        "spread k_x",
        "spread k_z",
        "spread f1",
        "spread f2",
    ):
        table.add_column(col, justify="right")
    for k, b in enumerate(rs.branches):
        iv = ", ".join(f"{math.degrees(a):.2f}..{math.degrees(c):.2f}" for a, c in rs.intervals[k])
        v = rs.variation(k)
        cells = [f"{v[key]:.3g}" if v else "-" for key in ("k_x", "k_z", "f1", "f2")]
        table.add_row(str(b), iv or "none", *cells)
    table.print()
    if rs.best is not None:
        typer.echo(
            f"stiffest: roll {math.degrees(rs.best.pose[5]):.4f} deg, branch {rs.best.branch}, "
            f"objective {rs.best.objective:.5g} N/m at {rs.best.dominant_hz:.2f} Hz"
        )


def path_command(
    path: Annotated[str, typer.Option("--path", help="Tool path CSV: x,y,z [m], a_deg, b_deg.")],
    model: ModelOption = "prototype3",
    roll: Annotated[str, typer.Option("--roll", help="Roll grid FROM:TO:N [deg].")] = "-25:25:11",
    max_roll_step_deg: Annotated[
        float, typer.Option("--max-roll-step-deg", help="Largest roll change per point [deg].")
    ] = 10.0,
    surrogate: Annotated[
        str | None,
        typer.Option("--surrogate", help="Emulator file (from 'surrogate --out') instead of FE."),
    ] = None,
    out: Annotated[
        str | None, typer.Option("--out", help="Write the poses with the chosen rolls (CSV).")
    ] = None,
    modes: ModesOption = 30,
    fmax_hz: FmaxOption = 1000.0,
    directions: DirectionsOption = "xyz",
    set_: SetOption = None,
    plot: PlotOption = None,
    json_out: JsonOption = False,
) -> None:
    """The stiffest roll per tool-path point (joint limits, bounded roll rate).

    Thesis sections 3.3.3 and 6.2 (on-line optimisation of the redundant configuration).
    """
    import numpy as np

    from flexpkm._validation import check_int, check_nonnegative
    from flexpkm.analysis.redundancy import roll_path

    mdl = _model(model, set_)
    poses = read_tool_path(path)
    step = math.radians(check_nonnegative("--max-roll-step-deg", max_roll_step_deg))
    nm = check_int("--modes", modes, lo=1, hi=500)
    em = None
    if surrogate is not None:
        from flexpkm.analysis.emulator import load_emulator

        em = load_emulator(surrogate)
        if em.data.model != mdl.name:
            raise InputError(
                f"--surrogate was trained on model {em.data.model!r}, not {mdl.name!r}"
            )
    grid = _roll_grid(roll)
    if em is None:  # the FE at every pose and roll (the surrogate takes microseconds)
        n_poses = len(poses)
        check_run_time("--roll", n_poses * len(grid), f"{n_poses} poses x {len(grid)} rolls")
    with busy("optimising the roll along the path"):
        res = roll_path(
            mdl,
            poses,
            roll_grid=grid,
            max_roll_step=step,
            surrogate=em,
            band=_band(fmax_hz),
            n_modes=nm,
            directions=_directions(directions),
        )
    if out is not None:
        from flexpkm._io import write_text

        lines = ["x,y,z,a_deg,b_deg,c_deg"]
        for x in res.poses:
            a, b, c = np.rad2deg(x[3:])
            lines.append(f"{x[0]:.12g},{x[1]:.12g},{x[2]:.12g},{a:.12g},{b:.12g},{c:.12g}")
        write_text(out, "\n".join(lines) + "\n")
    _save_plot(plot, res.plot, f"{mdl.name}: roll along the tool path")
    if json_out:
        print_json({"model": mdl.name, "path": path, **res.to_dict()})
        return
    table = Table(title=f"{mdl.name}: roll along {path} ({res.source})")
    for col in ("point", "roll [deg]", "objective [N/m]", "FE objective [N/m]"):
        table.add_column(col, justify="right")
    for k, c in enumerate(res.rolls):
        fe = "-" if res.fe_objective is None else f"{res.fe_objective[k]:.5g}"
        table.add_row(str(k), f"{math.degrees(c):.3f}", f"{res.objective[k]:.5g}", fe)
    table.print()
    typer.echo(f"bottleneck: {res.bottleneck:.5g} N/m")


def surrogate_command(
    model: ModelOption = None,
    n: Annotated[
        int | None, typer.Option("--n", help="FE evaluations (feasible poses) [default: 200].")
    ] = None,
    from_sweep: Annotated[
        str | None,
        typer.Option(
            "--from-sweep",
            help="Train on the feasible points of a 'sweep run' store (DIR.zarr) instead of "
            "new FE evaluations; its model, modes and band are the sweep's.",
        ),
    ] = None,
    test_fraction: Annotated[
        float,
        typer.Option(
            "--test-fraction",
            help="Share of the FE points held out to measure the error [-], in (0, 1).",
        ),
    ] = 0.25,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the sampling and split.")] = 0,
    modes: Annotated[
        int | None, typer.Option("--modes", help="Modes in the superposition [default: 20].")
    ] = None,
    fmax_hz: Annotated[
        float | None, typer.Option("--fmax-hz", help="Top of the band [Hz] [default: 1000].")
    ] = None,
    directions: DirectionsOption = "xyz",
    out: Annotated[str | None, typer.Option("--out", help="Keep the emulator (.npz).")] = None,
    set_: SetOption = None,
    json_out: JsonOption = False,
) -> None:
    """Train the stiffness emulator on FE evaluations; report its held-out error.

    Thesis section 6.2 (an emulator of the FE dynamic stiffness for on-line optimisation).
    With --from-sweep the FE evaluations are a sweep's (no new FE run).
    Needs scikit-learn: pip install 'flexpkm[ml]'.
    """
    from flexpkm._validation import check_int, check_real
    from flexpkm.analysis.emulator import TrainingSet, sample_training_set, train_emulator

    dirs = _directions(directions)
    frac = check_real("--test-fraction", test_fraction, lo=0.0, hi=1.0, hi_open=True)
    data: TrainingSet | None = None
    if from_sweep is not None:
        from flexpkm.sweep.training import training_set_from_sweep

        given = [
            opt
            for opt, v in (("--n", n), ("--modes", modes), ("--fmax-hz", fmax_hz), ("--set", set_))
            if v
        ]
        if given:
            raise InputError(
                f"{', '.join(given)}: not used with --from-sweep (the sweep's points, modes and "
                "band are the data)"
            )
        # the Gaussian process's limit, checked before the sweep's results are read
        data = training_set_from_sweep(
            from_sweep, max_points=math.floor(MAX_GP_TRAIN / (1.0 - frac)) + 1
        )
        if model is not None and _model(model, None).name != data.model:
            raise InputError(f"--model {model!r}: the sweep {from_sweep!r} is of {data.model!r}")
        count = data.n
    else:
        count = check_int("--n", 200 if n is None else n, lo=4, hi=100_000)
    n_train = count - round(count * frac)
    if n_train > MAX_GP_TRAIN:
        raise InputError(
            f"{'--from-sweep' if data is not None else '--n'}: {count} points leave {n_train} "
            f"for training; the Gaussian process holds ~3 n^2 doubles "
            f"({3 * 8 * n_train**2 / 2**30:.1f} GiB), at most {MAX_GP_TRAIN} training points"
        )
    if data is None:
        mdl = _model("prototype3" if model is None else model, set_)
        nm = check_int("--modes", 20 if modes is None else modes, lo=1, hi=500)
        band = _band(1000.0 if fmax_hz is None else fmax_hz)
        check_run_time("--n", count, f"{count} poses")
        with busy(f"{count} FE evaluations and the fit"):
            data = sample_training_set(mdl, count, seed=seed, band=band, n_modes=nm)
            em = train_emulator(data, test_fraction=test_fraction, seed=seed, directions=dirs)
    else:
        with busy(f"the fit on {count} sweep points"):
            em = train_emulator(data, test_fraction=test_fraction, seed=seed, directions=dirs)
    if out is not None:
        em.save(out)
    if json_out:
        print_json({**em.to_dict(), "from_sweep": from_sweep, "out": out})
        return
    d = em.to_dict()
    err = d["held_out_error"]
    per_point = d["fe_time_per_point_s"]
    source = (
        f"from the sweep {from_sweep}"
        if from_sweep is not None or not math.isfinite(per_point)
        else f"{per_point:.3f} s per FE point"
    )
    typer.echo(f"{em.name}: {d['n_train']} training points, {source}")
    if err is not None:
        o = err["objective_rel_error"]
        typer.echo(
            f"held-out ({err['n_test']}): objective rel. error median {o['median']:.3g}, "
            f"p90 {o['p90']:.3g}, max {o['max']:.3g}; dominant frequency median "
            f"{err['dominant_hz_rel_error']['median']:.3g}"
        )


def architectures_command(
    models: Annotated[
        str, typer.Option("--models", help="Comma list of PKM models (one sizing rule).")
    ] = "arch_3pprs,arch_eclipse,arch_alizade,arch_glozman",
    config: Annotated[str, typer.Option("--config", help="Configuration in every model.")] = "Home",
    modes: ModesOption = 30,
    fmax_hz: FmaxOption = 1000.0,
    set_: SetOption = None,
    plot: PlotOption = None,
    json_out: JsonOption = False,
) -> None:
    """FRF_xx, FRF_yy, FRF_zz and minimum dynamic stiffness of the architectures at Home.

    Thesis section 3.3.2, Figs 3.17-3.18.
    """
    import numpy as np

    from flexpkm._validation import check_int
    from flexpkm.analysis.machine import compare_architectures

    names = [m.strip() for m in models.split(",") if m.strip()]
    if not names:
        raise InputError(f"--models must name at least one model, got {models!r}")
    mdls = [_model(m, set_) for m in names]
    band = _band(fmax_hz)
    w = np.linspace(band[0], band[1], 1000)
    with busy("FE models of the architectures"):
        cmp = compare_architectures(mdls, config, w, n_modes=check_int("--modes", modes, lo=1))
    if plot is not None:
        from flexpkm.plotting import new_figure, save_figure

        fig, axes = new_figure(1, 3, size=(14.0, 4.0))
        cmp.plot(axes)
        try:
            save_figure(fig, plot)
        except OSError as exc:
            raise InputError(f"--plot: cannot write {plot!r}: {exc}") from None
    if json_out:
        print_json(cmp.to_dict())
        return
    table = Table(title=f"architectures at {config}: minimum dynamic stiffness [N/m]")
    for col in ("architecture", "k_x", "k_y", "k_z", "first mode [Hz]", "mass [kg]"):
        table.add_column(col, justify="right")
    for k, a in enumerate(cmp.architectures):
        table.add_row(
            a,
            *(f"{v:.4g}" for v in cmp.k_min[k]),
            f"{cmp.first_mode_hz[k]:.1f}",
            f"{cmp.total_mass[k]:.2f}",
        )
    table.print()
    for claim, holds in cmp.thesis_claims().items():
        typer.echo(f"thesis: {claim}: {'holds' if holds else 'does not hold'}")


def fidelity_command(
    detailed: Annotated[str, typer.Option("--detailed", help="Detailed model.")] = "prototype3",
    simplified: Annotated[
        str, typer.Option("--simplified", help="Simplified model.")
    ] = "prototype3_simplified",
    modes: ModesOption = 30,
    fmax_hz: FmaxOption = 1000.0,
    json_out: JsonOption = False,
) -> None:
    """Do a detailed and a simplified model rank the configurations alike? (Fig. 3.16)."""
    from flexpkm._validation import check_int
    from flexpkm.analysis.machine import compare_fidelities

    res = compare_fidelities(
        _model(detailed, None),
        _model(simplified, None),
        n_modes=check_int("--modes", modes, lo=1),
        band=_band(fmax_hz),
    )
    if json_out:
        print_json(res.to_dict())
        return
    rho = res.spearman
    typer.echo(
        f"Spearman over {len(res.configurations)} configurations: x {rho[0]:.3f}, y {rho[1]:.3f}, "
        f"z {rho[2]:.3f}; dofs {res.n_dof_detailed} vs {res.n_dof_simplified}; wall time ratio "
        f"{res.cost_ratio:.2f} (one run; make bench measures it)"
    )


COMMANDS: dict[str, Callable[..., None]] = {
    "roll": roll_command,
    "path": path_command,
    "surrogate": surrogate_command,
    "architectures": architectures_command,
    "fidelity": fidelity_command,
}


def add_commands(group: typer.Typer, only: Iterable[str] | None = None) -> None:
    """Register the subcommands (all, or those named in ``only``) on ``group``."""
    for name in COMMANDS if only is None else only:
        group.command(name)(handle_errors(COMMANDS[name]))


def register(app: typer.Typer) -> None:
    """Add the ``redundancy`` command group to ``app``."""
    group = typer.Typer(
        help="Redundant roll angle, tool-path optimisation, stiffness emulator, architectures.",
        no_args_is_help=True,
    )
    add_commands(group)
    app.add_typer(group, name="redundancy")
