"""``flexpkm shapes``: natural frequencies of the admissible shape functions of a PKM link."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from flexpkm._cli._common import (
    JsonOption,
    PlotOption,
    Progress,
    SetOption,
    handle_errors,
    parse_float_list,
    print_json,
    print_table,
)

#: Most results (families x mass ratios) one call computes and prints.
MAX_RECORDS = 100_000
_CHUNK = 2000


def _joined(parts: list[Any]) -> Any:
    """One ShapeSweep from the sweeps of consecutive chunks of the mass ratios."""
    import dataclasses

    import numpy as np

    from flexpkm._validation import readonly

    if len(parts) == 1:
        return parts[0]
    return dataclasses.replace(
        parts[0],
        mass_ratios=readonly(np.concatenate([p.mass_ratios for p in parts])),
        beta_l=readonly(np.vstack([p.beta_l for p in parts])),
    )


def register(app: typer.Typer) -> None:
    """Add the ``shapes`` command to ``app``."""

    @app.command("shapes")
    @handle_errors
    def shapes_cmd(
        shape: Annotated[
            list[str] | None,
            typer.Option(
                "--shape",
                help="Shape family (repeatable) or 'all': pinned-free, pinned-pinned, "
                "pinned-fixed, pinned-mass, fixed-free, fixed-pinned, fixed-fixed, fixed-mass.",
            ),
        ] = None,
        mass_ratio: Annotated[
            str | None,
            typer.Option(
                "--mass-ratio",
                help="r = (m_platform + m_spindle)/(n m_link): value, comma list, "
                "logspace:1e-3:1e2:200 or linspace:LO:HI:N (default: the model's r).",
            ),
        ] = None,
        rotary_inertia_ratio: Annotated[
            float,
            typer.Option(
                "--rotary-inertia-ratio", help="j = J / (m_link L^2) [-] at the platform end."
            ),
        ] = 0.0,
        modes: Annotated[int, typer.Option("--modes", help="Number of flexible modes.")] = 4,
        model: Annotated[
            str, typer.Option("--model", help="Embedded PKM model name or TOML file.")
        ] = "mmt",
        set_: SetOption = None,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Frequency parameters beta L and frequencies [Hz] of the link shape functions.

        Thesis ch. 2.1.4, eq. (2.37)-(2.42), Figs 2.7-2.10.
        """

        from flexpkm._validation import check_int, check_nonnegative
        from flexpkm.beams.shapes import MAX_RATIO, SHAPES, LinkProperties, shape_sweep
        from flexpkm.errors import InputError
        from flexpkm.models import load_model

        if plot is not None and not plot.strip():
            raise InputError("--plot must name a file (.png, .pdf, .svg or .jpg), got ''")
        if plot and not plot.lower().endswith((".png", ".pdf", ".svg", ".jpg", ".jpeg")):
            raise InputError(f"--plot must end in .png, .pdf, .svg or .jpg, got {plot!r}")
        names: list[str] = []
        for s in shape or ["all"]:
            for part in s.split(","):
                part = part.strip()
                if part == "all":
                    names += [n for n in SHAPES if n not in names]
                elif part not in SHAPES:
                    raise InputError(
                        f"--shape must be all or one of {', '.join(SHAPES)}; got {part!r}"
                    )
                elif part not in names:
                    names.append(part)
        n_modes = check_int("--modes", modes, lo=1, hi=50)
        j = check_nonnegative("--rotary-inertia-ratio", rotary_inertia_ratio)
        mdl = load_model(model, set_ or (), kind="pkm")
        link = LinkProperties.from_model(mdl)
        if mass_ratio is None:
            ratios = [float(mdl.mass_ratio)]
        else:
            ratios = parse_float_list("--mass-ratio", mass_ratio)
        if any(r < 0 for r in ratios):
            raise InputError(f"--mass-ratio values must be >= 0, got {mass_ratio!r}")
        if any(r > MAX_RATIO for r in ratios):
            raise InputError(
                f"--mass-ratio values must be <= {MAX_RATIO:g} (beyond, the platform end is "
                f"locked: use the -pinned family), got {mass_ratio!r}"
            )
        n_records = len(names) * len(ratios)
        if n_records > MAX_RECORDS:
            raise InputError(
                f"--shape/--mass-ratio: {len(names)} families x {len(ratios)} mass ratios = "
                f"{n_records} results, at most {MAX_RECORDS} (about "
                f"{MAX_RECORDS * (120 + 40 * n_modes) / 1e6:.0f} MB of JSON); split the range"
            )
        sweeps = []
        with Progress("shape functions", n_records) as bar:
            for n in names:
                parts = []
                for k in range(0, len(ratios), _CHUNK):  # chunks give the same roots
                    chunk = ratios[k : k + _CHUNK]
                    parts.append(shape_sweep(n, chunk, n_modes, rotary_inertia_ratio=j))
                    bar.advance(len(chunk))
                sweeps.append(_joined(parts))
        if plot:
            from flexpkm.plotting import save_figure
            from flexpkm.plotting.shapes import shape_frequency_figure

            fig = shape_frequency_figure(
                sweeps,
                link,
                modes=list(range(min(n_modes, 2))),
                title=f"link of model {mdl.name}: L = {link.length:g} m",
            )
            save_figure(fig, plot)
        records = [rec for sw in sweeps for rec in sw.records(link)]
        if json_out:
            print_json(
                {
                    "model": mdl.name,
                    "link": {
                        "length_m": link.length,
                        "mass_kg": link.mass,
                        "bending_stiffness_N_m2": link.EI,
                    },
                    "results": records,
                }
            )
            return
        print_table(
            f"shape functions of the {mdl.name} link (L = {link.length:g} m, "
            f"m_link = {link.mass * 1e3:.2f} g, j = {j:g})",
            [
                "shape",
                "r [-]",
                "rigid modes",
                *(f"beta_L_{k + 1} [-]" for k in range(n_modes)),
                *(f"f_{k + 1} [Hz]" for k in range(n_modes)),
            ],
            [
                [
                    rec["shape"],
                    f"{rec['mass_ratio']:.4g}",
                    str(rec["rigid_modes"]),
                    *(f"{b:.6f}" for b in rec["beta_L"]),
                    *(f"{f:.1f}" for f in rec["natural_freq_hz"]),
                ]
                for rec in records
            ],
        )
        if plot:
            typer.echo(f"figure written to {plot}", err=True)
