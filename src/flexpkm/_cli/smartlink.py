"""``flexpkm smartlink``: smart-link frequencies, residues and controllability per tip mass."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

import typer

from flexpkm._cli._common import (
    JsonOption,
    PlotOption,
    SetOption,
    handle_errors,
    parse_float_list,
    print_json,
)
from flexpkm._cli._output import Progress, Table, busy

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.controllability import ControllabilitySweep, SmartLinkStudy
    from flexpkm.models.smartlink import SmartLinkModel

#: Most stepped-beam solves (tip masses x modes, see :func:`solve_cost_s`) one run may ask
#: for: about 5 minutes on one core.  ``linspace:0:10:100000`` at 3 modes would take ~25 min.
MAX_SOLVE_COST_S = 300.0

#: Tip masses solved between two progress updates.
CHUNK = 50


def solve_cost_s(n_points: int, n_modes: int) -> float:
    """Estimated time [s] of ``n_points`` smart-link solves of ``n_modes`` modes (measured
    on one core of the development machine: 15 ms at 3 modes, 70 ms at 40 modes)."""
    return n_points * (0.010 + 0.0015 * n_modes)


def check_solve_budget(
    option: str, n_points: int, n_modes: int, *, per: str = "tip masses"
) -> None:
    """Refuse up front a run above :data:`MAX_SOLVE_COST_S`, naming ``option`` and the
    estimate."""
    from flexpkm.errors import InputError

    est = solve_cost_s(n_points, n_modes)
    if est > MAX_SOLVE_COST_S:
        most = int(MAX_SOLVE_COST_S / solve_cost_s(1, n_modes))
        raise InputError(
            f"{option}: {n_points} {per} at --modes {n_modes} would take about "
            f"{est / 60:.0f} min (limit {MAX_SOLVE_COST_S / 60:.0f} min, i.e. at most {most} "
            f"{per} at {n_modes} modes); split the range into several runs"
        )


def _study(
    mdl: SmartLinkModel,
    scales: list[float],
    *,
    pairs: list[int] | None,
    n_modes: int,
    uniform: bool,
) -> SmartLinkStudy:
    """:func:`smartlink_study` in chunks of :data:`CHUNK` tip masses, with progress."""
    import dataclasses

    import numpy as np

    from flexpkm._validation import readonly
    from flexpkm.analysis.controllability import smartlink_study

    parts = []
    with Progress("solving the smart link (tip masses)", len(scales)) as bar:
        for i in range(0, len(scales), CHUNK):
            chunk = scales[i : i + CHUNK]
            parts.append(smartlink_study(mdl, chunk, pairs=pairs, n_modes=n_modes, uniform=uniform))
            bar.advance(len(chunk))
    if len(parts) == 1:
        return parts[0]

    def cat(name: str) -> Any:
        return readonly(np.concatenate([getattr(p, name) for p in parts]))

    return dataclasses.replace(
        parts[0],
        tip_mass_scale=cat("tip_mass_scale"),
        omega=cat("omega"),
        residues=cat("residues"),
        state_index=cat("state_index"),
        output_index=cat("output_index"),
        links=tuple(link for p in parts for link in p.links),
    )


def parse_tip_mass_scales(text: str) -> list[float]:
    """Parse ``--tip-mass-scale`` and check every value is in [0, MAX_TIP_MASS_SCALE]."""
    from flexpkm.piezo import check_tip_mass_scales

    scales = parse_float_list("--tip-mass-scale", text)
    return [float(v) for v in check_tip_mass_scales(scales, "--tip-mass-scale")]


def register(app: typer.Typer) -> None:
    """Add the ``smartlink`` command to ``app``."""

    @app.command("smartlink")
    @handle_errors
    def smartlink_cmd(
        model: Annotated[
            str, typer.Option("--model", help="Embedded model name or TOML file.")
        ] = "smartlink",
        set_: SetOption = None,
        tip_mass_scale: Annotated[
            str,
            typer.Option(
                "--tip-mass-scale",
                help="Tip mass / nominal: value, comma list, linspace:a:b:n or logspace:a:b:n.",
            ),
        ] = "1",
        pair: Annotated[
            list[int] | None,
            typer.Option("--pair", help="PZT pair to report, 1-based (repeatable; default all)."),
        ] = None,
        uniform: Annotated[
            bool, typer.Option("--uniform", help="Uniform-beam model (PZT mechanics neglected).")
        ] = False,
        modes: Annotated[int, typer.Option("--modes", help="Number of modes.")] = 3,
        sweep_spec: Annotated[
            str | None,
            typer.Option(
                "--sweep",
                help="Controllability map over a model parameter: KEY=VALUES, e.g. "
                "pzt.3.center=linspace:0.125:0.14:4 (VALUES as for --tip-mass-scale); a "
                "value the model rejects is recorded as infeasible with its reason.",
            ),
        ] = None,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Resonances, collocated residues and controllability indices of the smart link.

        Thesis ch. 4 (stepped-beam model, eqs. 4.14-4.23) and Table 5.1.
        """
        import numpy as np

        from flexpkm._validation import check_int
        from flexpkm.analysis.controllability import controllability_sweep, smartlink_study
        from flexpkm.errors import InputError
        from flexpkm.models import load_model

        if plot is not None and not plot.lower().endswith(
            (".png", ".pdf", ".svg", ".jpg", ".jpeg")
        ):
            raise InputError(f"--plot must end in .png, .pdf, .svg or .jpg, got {plot!r}")
        mdl = load_model(model, set_ or (), kind="smartlink")
        scales = parse_tip_mass_scales(tip_mass_scale)
        n_modes = check_int("--modes", modes, lo=1, hi=40)
        pairs = list(pair) if pair else None
        for p in pairs or []:
            if not 1 <= p <= len(mdl.pzt):
                raise InputError(f"--pair must be in 1..{len(mdl.pzt)}, got {p}")
        check_solve_budget("--tip-mass-scale", len(scales), n_modes)
        if sweep_spec is not None:
            key, sep, values_text = sweep_spec.partition("=")
            if not sep or not key.strip() or not values_text.strip():
                raise InputError(f"--sweep expects KEY=VALUES, got {sweep_spec!r}")
            values = parse_float_list("--sweep", values_text)
            check_solve_budget("--sweep", len(values) * len(scales), n_modes, per="map points")
        study = _study(mdl, scales, pairs=pairs, n_modes=n_modes, uniform=uniform)
        cmap = None
        if sweep_spec is not None:
            with busy(f"controllability map over {key.strip()}"):
                cmap = controllability_sweep(
                    mdl,
                    np.asarray(scales),
                    n_modes=n_modes,
                    parameter=key.strip(),
                    values=values,
                    uniform=uniform,
                )
            _refuse_if_nothing_computed(cmap, key.strip())
            if plot:
                from flexpkm.plotting import new_figure, save_figure

                fig, ax = new_figure()
                cmap.plot(ax)
                save_figure(fig, plot)
        elif plot:
            from flexpkm.plotting import save_figure
            from flexpkm.plotting.smartlink import smartlink_figure

            with busy("controllability sweep for the plot"):
                other = smartlink_study(
                    mdl, scales, pairs=pairs, n_modes=n_modes, uniform=not uniform
                )
                sweep = controllability_sweep(
                    mdl, np.linspace(0.0, 10.0, 21), n_modes=n_modes, uniform=uniform
                )
            stepped, unif = (other, study) if uniform else (study, other)
            fig = smartlink_figure(list(stepped.links), list(unif.links), sweep, (pairs or [1])[0])
            try:
                save_figure(fig, plot)
            except OSError as exc:
                raise InputError(f"--plot: cannot write {plot!r}: {exc}") from None
        if json_out:
            print_json(
                {
                    "model": mdl.name,
                    **study.to_dict(),
                    "controllability_map": None if cmap is None else cmap.to_dict(),
                }
            )
            return
        if cmap is not None:
            _print_sweep(cmap, pairs)
            return
        table = Table(title=f"smart link {mdl.name}" + (" (uniform beam)" if uniform else ""))
        table.add_column("tip mass / nominal [-]")
        table.add_column("pair")
        for r in range(n_modes):
            table.add_column(f"omega_{r + 1} [rad/s]")
        for r in range(n_modes):
            table.add_column(f"F_{r + 1} [(V/V)(rad/s)^2]")
        table.add_column("state ctrb. index [-]")
        table.add_column("output ctrb. index [-]")
        for k, s in enumerate(study.tip_mass_scale):
            for i, p in enumerate(study.pairs):
                table.add_row(
                    f"{s:g}",
                    str(p),
                    *[f"{w:.5g}" for w in study.omega[k]],
                    *[f"{f:.5g}" for f in study.residues[k, i]],
                    f"{study.state_index[k, i]:.4g}",
                    f"{study.output_index[k, i]:.4g}",
                )
        table.print()
        if plot:
            typer.echo(f"figure written to {plot}", err=True)


def _refuse_if_nothing_computed(cmap: ControllabilitySweep, key: str) -> None:
    """Exit 2 naming ``--sweep`` when the model rejects every value (one reason: once)."""
    import numpy as np

    from flexpkm.errors import InputError

    if np.any(cmap.feasible):
        return
    points = cmap.points()
    messages = {str(p["message"]) for p in points}
    if len(messages) == 1:
        raise InputError(f"--sweep: {messages.pop()}")
    listed = "; ".join(f"{key}={p['value']:g}: {p['message']}" for p in points[:3])
    more = f"; and {len(points) - 3} more" if len(points) > 3 else ""
    raise InputError(f"--sweep: no value of {key} fits the model: {listed}{more}")


def _print_sweep(result: ControllabilitySweep, pairs: list[int] | None) -> None:
    """Rich table of a controllability map: one row per (parameter value, tip mass); an
    infeasible value gets one row saying so and why, and a summary line counts them."""
    import numpy as np

    table = Table(title=f"state / output controllability index over {result.parameter}")
    table.add_column(str(result.parameter))
    table.add_column("tip mass x")
    shown = pairs or list(range(1, result.state_index.shape[-1] + 1))
    for p in shown:
        table.add_column(f"pair {p} state")
        table.add_column(f"pair {p} output")
    for i, (v, point) in enumerate(zip(result.values, result.points(), strict=True)):
        if not point["feasible"]:
            why = f"infeasible ({point['reason']}): {point['message']}"
            table.add_row(f"{v:g}", "-", why, *["-"] * (2 * len(shown) - 1))
            continue
        for k, s in enumerate(result.tip_mass_scale):
            cells = []
            for p in shown:
                cells.append(f"{result.state_index[i, k, p - 1]:.4g}")
                cells.append(f"{result.output_index[i, k, p - 1]:.4g}")
            table.add_row(f"{v:g}", f"{s:g}", *cells)
    table.print()
    n_bad = int(np.count_nonzero(~result.feasible))
    typer.echo(
        f"{result.values.size} values of {result.parameter}: "
        f"{result.values.size - n_bad} computed, {n_bad} infeasible"
    )
