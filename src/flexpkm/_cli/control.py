"""``flexpkm control``: design and compare the IRC schemes on a plant family (issue 5)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from flexpkm._cli._common import (
    JsonOption,
    PlotOption,
    SetOption,
    handle_errors,
    parse_float_list,
    print_json,
)
from flexpkm.errors import InputError

_SCHEMES = ("standard-irc", "resonance-shifted-irc", "modified-irc")


def register(app: typer.Typer) -> None:
    """Add the ``control`` command to ``app``."""

    @app.command("control")
    @handle_errors
    def control_cmd(
        scheme: Annotated[
            str,
            typer.Option(
                "--scheme", help="standard-irc | resonance-shifted-irc | modified-irc | all."
            ),
        ] = "all",
        plant: Annotated[
            str,
            typer.Option(
                "--plant",
                help="table51 (the 1x/4x plants of Table 5.1), ranges (Table 5.1 ranges "
                "varied independently) or smartlink (the model over --tip-mass-scale).",
            ),
        ] = "table51",
        plant_ranges: Annotated[
            Path | None,
            typer.Option("--plant-ranges", help="TOML/JSON file of ranges ([nominal], [heavy])."),
        ] = None,
        n_plants: Annotated[
            int | None,
            typer.Option(
                "--n-plants",
                help="Ranges: grid levels per parameter, 1..12 (or random samples, "
                "1..10000) [default: 2].",
            ),
        ] = None,
        sampling: Annotated[
            str | None,
            typer.Option("--sampling", help="Ranges sampling: grid | random [default: grid]."),
        ] = None,
        seed: Annotated[
            int | None, typer.Option("--seed", help="Seed for --sampling random [default: 0].")
        ] = None,
        model: Annotated[
            str | None,
            typer.Option(
                "--model", help="Smart-link model name or TOML file [default: smartlink]."
            ),
        ] = None,
        set_: SetOption = None,
        tip_mass_scale: Annotated[
            str | None,
            typer.Option("--tip-mass-scale", help="Tip-mass scales, e.g. 1,4 [default: 1,4]."),
        ] = None,
        pair: Annotated[
            int | None, typer.Option("--pair", help="PZT pair (1-based) [default: 1].")
        ] = None,
        target_modes: Annotated[
            str, typer.Option("--target-modes", help="Targeted modes (1-based), e.g. 1,3.")
        ] = "1,3",
        fs_hz: Annotated[float, typer.Option("--fs-hz", help="Controller sample rate [Hz].")] = (
            4000.0
        ),
        method: Annotated[
            str, typer.Option("--method", help="Discretisation: zoh | tustin | prewarp.")
        ] = "prewarp",
        mu: Annotated[
            float,
            typer.Option(
                "--mu", help="QFT robust-stability bound on |T| [-] (1.2 = 1.6 dB), 0.5..1000."
            ),
        ] = 1.2,
        shift_gain: Annotated[
            float | None,
            typer.Option(
                "--shift-gain",
                help="Fixed resonance-shift gain K of the shifted schemes [-] (> 0).",
            ),
        ] = None,
        k: Annotated[
            float | None,
            typer.Option(
                "--k", help="IRC gain k [rad/s] (skips the tuning; with --p and --delta)."
            ),
        ] = None,
        p: Annotated[float | None, typer.Option("--p", help="IRC pole p [rad/s].")] = None,
        delta: Annotated[
            float | None,
            typer.Option(
                "--delta",
                help="IRC feed-through delta [V/V] (< -G(0) for unconditional stability).",
            ),
        ] = None,
        export: Annotated[
            str | None,
            typer.Option("--export", help="Write <scheme>.json (SOS) and <scheme>.h to DIR."),
        ] = None,
        require_stable: Annotated[
            bool, typer.Option("--require-stable", help="Fail (exit 2) on an unstable design.")
        ] = False,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Tune the IRC schemes and compare robustness (QFT) and attenuation (thesis ch. 5).

        A plant's own options are an error with another --plant (never silently ignored):
        --model, --set, --tip-mass-scale, --pair belong to smartlink; --n-plants,
        --sampling, --seed to ranges (Table 5.1 is the fixed pair-1 plant).
        """
        from rich.console import Console

        from flexpkm._validation import check_choice, check_int, check_real
        from flexpkm.control import (
            EvaluationOptions,
            IRCController,
            compare_schemes,
            export_c_header,
            export_json,
            load_plant_ranges,
            table51_family,
        )
        from flexpkm.control.discrete import METHODS, check_fs_hz
        from flexpkm.control.plants import MAX_RANDOM_PLANTS
        from flexpkm.control.study import MAX_MU

        err = Console(stderr=True)
        schemes = list(_SCHEMES) if scheme == "all" else [scheme]
        for s in schemes:
            if s not in _SCHEMES:
                raise InputError(f"--scheme must be one of {', '.join(_SCHEMES)} or all; got {s!r}")
        values = parse_float_list("--target-modes", target_modes)
        if any(v != int(v) for v in values):
            raise InputError(f"--target-modes must be integers, got {target_modes!r}")
        targets = [int(v) for v in values]
        if len(set(targets)) != len(targets):
            raise InputError(f"--target-modes must be distinct modes, got {target_modes!r}")
        fs = check_fs_hz(fs_hz, "--fs-hz")
        out_dir = None
        if export is not None:
            if not export.strip():
                raise InputError("--export expects a directory, got an empty string")
            out_dir = Path(export)
        if plant_ranges is not None:
            if plant not in ("table51", "ranges"):
                raise InputError(f"--plant-ranges is a --plant ranges option, got --plant {plant}")
            plant = "ranges"
        if plant not in ("table51", "ranges", "smartlink"):
            raise InputError(f"--plant must be table51, ranges or smartlink; got {plant!r}")
        _reject_unused(
            plant,
            {
                "--set": ("smartlink", bool(set_)),
                "--model": ("smartlink", model is not None),
                "--tip-mass-scale": ("smartlink", tip_mass_scale is not None),
                "--pair": ("smartlink", pair is not None),
                "--n-plants": ("ranges", n_plants is not None),
                "--sampling": ("ranges", sampling is not None),
                "--seed": ("ranges", seed is not None),
            },
        )
        if plant == "table51":
            family = table51_family()
        elif plant == "ranges":
            smp = check_choice("--sampling", "grid" if sampling is None else sampling, _SAMPLING)
            n = check_int(
                "--n-plants",
                2 if n_plants is None else n_plants,
                lo=1,
                hi=12 if smp == "grid" else MAX_RANDOM_PLANTS,
            )
            if seed is not None and smp != "random":
                raise InputError("--seed applies to --sampling random only (a grid is not random)")
            s0 = check_int("--seed", 0 if seed is None else seed, lo=0)
            family = load_plant_ranges(plant_ranges, n=n, sampling=smp, seed=s0)
        else:
            from flexpkm._cli.smartlink import parse_tip_mass_scales
            from flexpkm.models import load_model
            from flexpkm.piezo import collocated_family

            mdl = load_model("smartlink" if model is None else model, set_ or (), kind="smartlink")
            scales = parse_tip_mass_scales("1,4" if tip_mass_scale is None else tip_mass_scale)
            j = check_int("--pair", 1 if pair is None else pair, lo=1, hi=len(mdl.pzt))
            with err.status("computing the smart-link plants ..."):
                family = collocated_family(mdl, scales, pair=j)
        for t in targets:
            check_int("--target-modes", t, lo=1, hi=family.n_modes)
        check_real("--mu", mu, lo=0.5, hi=MAX_MU)
        check_choice("--method", method, METHODS)
        if shift_gain is not None:
            check_real("--shift-gain", shift_gain, lo=0.0, lo_open=True)
            if schemes == ["standard-irc"]:
                raise InputError(
                    "--shift-gain applies to the resonance-shifted and modified schemes, "
                    "got --scheme standard-irc"
                )
        controller = None
        if k is not None or p is not None or delta is not None:
            if k is None or p is None or delta is None:
                raise InputError("--k, --p and --delta must be given together (or none)")
            check_real("--k", k, lo=0.0, lo_open=True)  # k = 0 is the open loop
            check_real("--p", p, lo=0.0)
            check_real("--delta", delta)
            controller = IRCController("standard-irc", k, p, delta)
        with err.status(f"designing {len(schemes)} scheme(s) on {family.n_plants} plants ..."):
            study = compare_schemes(
                family,
                schemes,
                target_modes=targets,
                fs_hz=fs,
                evaluation=EvaluationOptions(mu=mu, method=method),
                controller=controller,
                shift_gain=shift_gain,
                require_stable=require_stable,
            )
        if out_dir is not None:
            for r in study.schemes:
                name = r.controller.scheme.replace("-", "_")
                try:
                    export_json(r.discrete, out_dir / f"{name}.json")
                    export_c_header(r.discrete, out_dir / f"{name}.h", name=name)
                except OSError as exc:
                    raise InputError(f"--export: cannot write to {str(export)!r}: {exc}") from None
        if plot is not None:
            from flexpkm.plotting.control import save_study_plot

            try:
                save_study_plot(study, plot)
            except OSError as exc:
                raise InputError(f"--plot: cannot write {plot!r}: {exc}") from None
        if json_out:
            print_json({"schemes": [r.to_dict() for r in study.schemes]})
            _print_warnings(study)
            return
        _print_table(study)
        _print_warnings(study)


_SAMPLING = ("grid", "random")


def _reject_unused(plant: str, given: dict[str, tuple[str, bool]]) -> None:
    """Raise for an option given with a ``--plant`` that does not use it (never ignore one)."""
    for opt, (owner, is_given) in given.items():
        if is_given and plant != owner:
            what = (
                "Table 5.1 is the fixed pair-1 plant of the thesis"
                if plant == "table51"
                else "the ranges file fixes the plants"
                if plant == "ranges"
                else "the smart-link model fixes the plants"
            )
            raise InputError(f"{opt} applies to --plant {owner} only ({what}), got --plant {plant}")


def _print_table(study: object) -> None:
    from flexpkm._cli._output import Table
    from flexpkm.control import ControlStudy

    if not isinstance(study, ControlStudy):  # pragma: no cover
        return
    fam = study.family
    table = Table(title=f"IRC schemes on {fam.name} ({fam.n_plants} plants)")
    for col in (
        "scheme",
        "gains",
        "stable range",
        "all stable",
        "attenuation (worst) [dB]",
        "max |T| [dB]",
        "sampled loop",
    ):
        table.add_column(col)
    for r in study.schemes:
        d = r.to_dict()
        gains = ", ".join(f"{k}={v:.4g}" for k, v in d["gains"].items())
        rng = d["stable_gain_range"]
        att = ", ".join(f"{k} {v:.1f}" for k, v in d["attenuation_db"].items())
        table.add_row(
            d["scheme"],
            gains,
            f"{d['stable_gain']} in ({rng[0]:.4g}, {rng[1]:.4g})",
            str(d["stable_for_all_plants"]),
            att,
            f"{max(d['worst_case_T_db']):.2f}",
            "stable" if d["discrete"]["stable_for_all_plants"] else "UNSTABLE",
        )
    table.print()


def _print_warnings(study: object) -> None:
    """Every design warning (instability, sample rate, eq. 5.4) on stderr, also with --json."""
    from flexpkm.control import ControlStudy

    if not isinstance(study, ControlStudy):  # pragma: no cover
        return
    for r in study.schemes:
        for w in r.warnings:
            typer.echo(f"warning ({r.controller.scheme}): {w}", err=True)
