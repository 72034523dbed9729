"""``flexpkm rt``: build and run the closed loop as a real-time C program (issue 13)."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from flexpkm._cli._common import JsonOption, SetOption, handle_errors, parse_float_list, print_json
from flexpkm.errors import InputError, StabilityError

_SCHEMES = ("standard-irc", "resonance-shifted-irc", "modified-irc")
_PLANTS = ("pkm-link", "table51")
_TABLE_5_2 = "T52-Home,T52-AA,T52-BB,T52-CC"


def _family(
    plant: str,
    model: str | None,
    set_: list[str] | None,
    configs: str | None,
    link: int | None,
    pair: int,
) -> tuple[Any, list[str]]:
    """The plant family the options describe, and its plants' names."""
    from flexpkm.control import table51_family

    if plant == "table51":
        for opt, given in (
            ("--model", model is not None),
            ("--set", bool(set_)),
            ("--configs", configs is not None),
            ("--link", link is not None),
        ):
            if given:
                raise InputError(f"{opt} applies to --plant pkm-link only, got --plant table51")
        fam = table51_family()
        return fam, [f"plant {i}" for i in range(fam.n_plants)]
    from flexpkm.models import load_model
    from flexpkm.piezo.machine_link import pkm_link_family

    mdl = load_model("prototype3_smartlink" if model is None else model, set_ or (), kind="pkmlink")
    names = [c.strip() for c in (_TABLE_5_2 if configs is None else configs).split(",")]
    if not all(names):
        raise InputError(f"--configs expects a comma list of configuration names, got {configs!r}")
    plants = pkm_link_family(mdl, names, pair=pair, link=link)
    return plants.family, list(plants.configurations)


def register(app: typer.Typer) -> None:
    """Add the ``rt`` command to ``app``."""

    @app.command("rt")
    @handle_errors
    def rt_cmd(
        scheme: Annotated[
            str,
            typer.Option("--scheme", help="standard-irc | resonance-shifted-irc | modified-irc."),
        ] = "modified-irc",
        plant: Annotated[
            str,
            typer.Option(
                "--plant",
                help="pkm-link (the smart link in the machine over --configs) or table51.",
            ),
        ] = "pkm-link",
        model: Annotated[
            str | None,
            typer.Option(
                "--model", help="PKM-link model (kind pkmlink) [default: prototype3_smartlink]."
            ),
        ] = None,
        set_: SetOption = None,
        configs: Annotated[
            str | None,
            typer.Option(
                "--configs",
                help=f"Configurations of the plant set [default: {_TABLE_5_2} (Table 5.2)].",
            ),
        ] = None,
        config: Annotated[
            str | None,
            typer.Option(
                "--config", help="The configuration simulated in the loop [default: the first]."
            ),
        ] = None,
        link: Annotated[
            int | None, typer.Option("--link", help="Smart link number (1-based).")
        ] = None,
        pair: Annotated[int, typer.Option("--pair", help="PZT pair (1-based).")] = 1,
        target_modes: Annotated[
            str | None,
            typer.Option(
                "--target-modes",
                help="Targeted modes (1-based) [default: 3 (the bending set) for pkm-link, "
                "1,3 for table51].",
            ),
        ] = None,
        fs_hz: Annotated[float, typer.Option("--fs-hz", help="Controller rate [Hz].")] = 4000.0,
        aa_cutoff_hz: Annotated[
            float,
            typer.Option(
                "--aa-cutoff-hz", help="4-pole Bessel anti-aliasing cut-off [Hz] (0: none)."
            ),
        ] = 2500.0,
        duration: Annotated[
            float, typer.Option("--duration", help="Length of each run [s].")
        ] = 2.0,
        mode: Annotated[
            str, typer.Option("--mode", help="Wait of the timed run: sleep | busy.")
        ] = "sleep",
        chirp_hz: Annotated[
            str | None,
            typer.Option(
                "--chirp-hz",
                help="Disturbance chirp band f0,f1 [Hz] [default: 0 to 0.475 fs; the thesis's "
                "0,1000 does not reach the bending set].",
            ),
        ] = None,
        amplitude: Annotated[
            float, typer.Option("--amplitude", help="Chirp amplitude [V] (thesis: 1.5).")
        ] = 1.5,
        no_fifo: Annotated[
            bool, typer.Option("--no-fifo", help="Do not ask for SCHED_FIFO.")
        ] = False,
        no_mlock: Annotated[bool, typer.Option("--no-mlock", help="Do not ask for mlockall.")] = (
            False
        ),
        deterministic_only: Annotated[
            bool,
            typer.Option("--deterministic-only", help="Skip the timed run (free runs only)."),
        ] = False,
        emit: Annotated[
            str | None,
            typer.Option(
                "--emit",
                help="Also write the controller + plant C library (sources, libflexpkm_rt.a) "
                "for an own target to DIR.",
            ),
        ] = None,
        k: Annotated[
            float | None, typer.Option("--k", help="IRC gain k [rad/s] (skips tuning).")
        ] = None,
        p: Annotated[float | None, typer.Option("--p", help="IRC pole p [rad/s].")] = None,
        delta: Annotated[
            float | None, typer.Option("--delta", help="IRC feed-through delta [V/V].")
        ] = None,
        shift_gain: Annotated[
            float | None, typer.Option("--shift-gain", help="Fixed K of the shifted schemes [-].")
        ] = None,
        json_out: JsonOption = False,
    ) -> None:
        """Run the sampled closed loop as a real-time C program (thesis section 5.4.2).

        The controller is the scheme tuned on the sampled loop at --fs-hz
        (flexpkm.control.compare_schemes) and exported as its C header; the plant
        simulator is the exact ZOH discretisation of the --config plant with the Bessel
        filter.  Reports latency, deadline misses, compute time, the difference of the
        deterministic run to the Python loop and the measured vs predicted attenuation.
        """
        from rich.console import Console

        from flexpkm._validation import check_choice, check_int, check_real
        from flexpkm.control import IRCController, compare_schemes
        from flexpkm.control.discrete import check_fs_hz
        from flexpkm.control.runtime import build_library, find_compiler, run_rt, sampled_loop
        from flexpkm.control.study import EvaluationOptions

        check_choice("--scheme", scheme, _SCHEMES)
        check_choice("--plant", plant, _PLANTS)
        check_choice("--mode", mode, ("sleep", "busy"))
        fs = check_fs_hz(fs_hz, "--fs-hz")
        dur = check_real("--duration", duration, lo=0.0, lo_open=True, hi=600.0)
        aa = check_real("--aa-cutoff-hz", aa_cutoff_hz, lo=0.0)
        cutoff = None if aa == 0.0 else aa
        j = check_int("--pair", pair, lo=1)
        find_compiler()  # a missing compiler is one clear error before any design work
        chirp = None
        if chirp_hz is not None:
            band = parse_float_list("--chirp-hz", chirp_hz)
            if len(band) != 2:
                raise InputError(f"--chirp-hz expects f0,f1, got {chirp_hz!r}")
            chirp = (band[0], band[1])
        err = Console(stderr=True)
        with err.status("building the plant family ..."):
            family, names = _family(plant, model, set_, configs, link, j)
        if config is None:
            idx = family.nominal
        elif config in names:
            idx = names.index(config)
        else:
            raise InputError(f"--config {config!r} is not one of --configs ({', '.join(names)})")
        default_targets = "3" if plant == "pkm-link" else "1,3"
        values = parse_float_list("--target-modes", target_modes or default_targets)
        if any(v != int(v) for v in values):
            raise InputError(f"--target-modes must be integers, got {target_modes!r}")
        targets = [check_int("--target-modes", int(v), lo=1, hi=family.n_modes) for v in values]
        controller = None
        if k is not None or p is not None or delta is not None:
            if k is None or p is None or delta is None:
                raise InputError("--k, --p and --delta must be given together (or none)")
            controller = IRCController("standard-irc", k, p, delta)
        with err.status(f"designing {scheme} at {fs:g} Hz ..."):
            study = compare_schemes(
                family,
                [scheme],
                target_modes=targets,
                fs_hz=fs,
                evaluation=EvaluationOptions(
                    fmax_hz=min(0.5 * fs, 2.0 * float(family.omega[:, max(targets) - 1].max())),
                    aa_cutoff_hz=cutoff,
                ),
                controller=controller,
                shift_gain=shift_gain,
            )
        result = study.schemes[0]
        if not bool(result.discrete_stable[idx]):
            raise StabilityError(
                f"the sampled loop of {scheme} at {fs:g} Hz is unstable for {names[idx]!r}: "
                "running it would diverge (raise --fs-hz or give --k/--p/--delta)"
            )
        loop = sampled_loop(result.discrete, family, idx, aa_cutoff_hz=cutoff)
        bands = {
            f"mode{t}": (
                0.85 * float(family.omega[idx, t - 1]) / (2 * 3.141592653589793),
                1.15 * float(family.omega[idx, t - 1]) / (2 * 3.141592653589793),
            )
            for t in targets
        }
        with err.status(f"running {dur:g} s at {fs:g} Hz ({mode}) ..."):
            report = run_rt(
                loop,
                duration_s=dur,
                mode=mode,
                chirp_hz=chirp,
                amplitude=amplitude,
                bands_hz=bands,
                fifo_priority=0 if no_fifo else 80,
                lock_memory=not no_mlock,
                timed=not deterministic_only,
            )
        emitted = None
        if emit is not None:
            if not emit.strip():
                raise InputError("--emit expects a directory, got an empty string")
            lib = build_library(loop, emit)
            emitted = str(lib.library or lib.directory)
        out = report.to_dict()
        out["scheme"] = scheme
        out["configuration"] = names[idx]
        out["controller"] = result.controller.to_dict()
        out["emitted"] = emitted
        if json_out:
            print_json(out)
        else:
            _print_table(out)
        for w in out["warnings"]:
            typer.echo(f"warning: {w}", err=True)


def _print_table(out: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"flexpkm rt: {out['scheme']} on {out['configuration']}")
    table.add_column("quantity")
    table.add_column("value")
    lat = out["latency_us"]
    rows = [
        ("rate", f"{out['fs_hz']:g} Hz, {out['steps']} steps ({out['mode']})"),
        ("deadline misses", str(out["deadline_misses"])),
        (
            "wake-up latency p50 / p99 / max",
            "-" if lat is None else f"{lat['p50']:.1f} / {lat['p99']:.1f} / {lat['max']:.1f} us",
        ),
        (
            "compute per step",
            f"{out['compute_ns_per_step']:.0f} ns (budget {out['budget_ns'] / 1e3:.0f} us)",
        ),
        ("max |y_C - y_Python|", f"{out['max_abs_diff_vs_python']:.3g} V"),
        ("SCHED_FIFO / mlockall", f"{out['sched_fifo']} / {out['mlockall']}"),
    ]
    for name, rec in out["attenuation_db"].items():
        m, p = rec["measured"], rec["predicted"]
        rows.append(
            (
                f"attenuation {name} measured / predicted",
                "not excited" if m is None else f"{m:.3f} / {p:.3f} dB",
            )
        )
    for r in rows:
        table.add_row(*r)
    Console().print(table)
