"""``flexpkm smartlink``: smart-link frequencies, residues and controllability per tip mass."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console

from flexpkm._cli._common import (
    JsonOption,
    PlotOption,
    SetOption,
    handle_errors,
    parse_float_list,
    print_json,
)
from flexpkm._cli._output import Table

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.controllability import ControllabilitySweep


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
                "pzt.3.center=linspace:0.1:0.14:9 (VALUES as for --tip-mass-scale).",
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
        from flexpkm.errors import InputError, ModelFileError
        from flexpkm.models import load_model, with_overrides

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
        console = Console(stderr=True)
        if sweep_spec is not None:
            key, sep, values_text = sweep_spec.partition("=")
            if not sep or not key.strip() or not values_text.strip():
                raise InputError(f"--sweep expects KEY=VALUES, got {sweep_spec!r}")
            values = parse_float_list("--sweep", values_text)
            try:  # name the option if the key (or a value) does not fit the model
                for v in values:
                    with_overrides(mdl, {key.strip(): v})
            except ModelFileError as exc:
                raise InputError(f"--sweep: {exc}") from None
            with console.status(f"controllability map over {key.strip()}"):
                result = controllability_sweep(
                    mdl,
                    np.asarray(scales),
                    n_modes=n_modes,
                    parameter=key.strip(),
                    values=values,
                    uniform=uniform,
                )
            if plot:
                from flexpkm.plotting import new_figure, save_figure

                fig, ax = new_figure()
                result.plot(ax)
                save_figure(fig, plot)
            if json_out:
                print_json(result.to_dict())
                return
            _print_sweep(result, pairs)
            return
        with console.status("solving the smart link"):
            study = smartlink_study(mdl, scales, pairs=pairs, n_modes=n_modes, uniform=uniform)
        if plot:
            from flexpkm.plotting import save_figure
            from flexpkm.plotting.smartlink import smartlink_figure

            with console.status("controllability sweep for the plot"):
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
            print_json({"results": study.records()})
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
            console.print(f"figure written to {plot}")


def _print_sweep(result: ControllabilitySweep, pairs: list[int] | None) -> None:
    """Rich table of a controllability map: one row per (parameter value, tip mass)."""
    table = Table(title=f"state / output controllability index over {result.parameter}")
    table.add_column(str(result.parameter))
    table.add_column("tip mass x")
    shown = pairs or list(range(1, result.state_index.shape[-1] + 1))
    for p in shown:
        table.add_column(f"pair {p} state")
        table.add_column(f"pair {p} output")
    for i, v in enumerate(result.values):
        for k, s in enumerate(result.tip_mass_scale):
            cells = []
            for p in shown:
                cells.append(f"{result.state_index[i, k, p - 1]:.4g}")
                cells.append(f"{result.output_index[i, k, p - 1]:.4g}")
            table.add_row(f"{v:g}", f"{s:g}", *cells)
    table.print()
