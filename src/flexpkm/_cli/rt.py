"""``flexpkm rt``: build and run the closed loop as a real-time C program (issue 13)."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from flexpkm._cli._common import (
    JsonOption,
    SetOption,
    busy,
    handle_errors,
    parse_float_list,
    print_json,
)
from flexpkm._cli.control import TABLE_5_2, pkm_link_plants
from flexpkm.errors import InputError, StabilityError

#: Most controller steps of one ``flexpkm rt`` run: the closed, open and timed runs and the
#: Python reference each keep their signals (about :data:`RT_ARRAYS` float64 of the run's
#: length; measured: a (2400, 250000) array at 600 s, 1 MHz), about 1 GiB here.
RT_ARRAYS = 12
MAX_RT_STEPS = 1.0e7

_SCHEMES = ("standard-irc", "resonance-shifted-irc", "modified-irc")
_PLANTS = ("smartlink", "table51", "pkm-link")


def _plant_set(
    plant: str,
    model: str | None,
    set_: list[str] | None,
    configs: str | None,
    link: int | None,
    pair: int | None,
) -> Any:
    """The plant set the options describe (a plant's own options with another --plant are
    an error)."""
    from flexpkm.control import smartlink_tip_mass_set, table51_box
    from flexpkm.control.pkm_link import configuration_set

    own = {
        "--model": ("smartlink", "pkm-link"),
        "--set": ("smartlink", "pkm-link"),
        "--pair": ("smartlink", "pkm-link"),
        "--configs": ("pkm-link",),
        "--link": ("pkm-link",),
    }
    given = {
        "--model": model is not None,
        "--set": bool(set_),
        "--pair": pair is not None,
        "--configs": configs is not None,
        "--link": link is not None,
    }
    for opt, owners in own.items():
        if given[opt] and plant not in owners:
            raise InputError(
                f"{opt} applies to --plant {' or '.join(owners)} only, got --plant {plant}"
            )
    if plant == "table51":
        return table51_box()
    if plant == "smartlink":
        from flexpkm._validation import check_int
        from flexpkm.models import load_model

        mdl = load_model("smartlink" if model is None else model, set_ or (), kind="smartlink")
        j = check_int("--pair", 1 if pair is None else pair, lo=1, hi=len(mdl.pzt))
        return smartlink_tip_mass_set(mdl, pair=j)
    plants = pkm_link_plants(model, set_, configs, link, 1 if pair is None else pair)
    return configuration_set(plants)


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
                help="smartlink (the [E] smart link over 1x-4x tip mass; the loop runs the "
                "1x plant), table51 (the box of Table 5.1; its nominal) or pkm-link (the "
                "smart link in the machine over --configs; the loop runs --config).",
            ),
        ] = "smartlink",
        model: Annotated[
            str | None,
            typer.Option(
                "--model",
                help="smartlink: smart-link model [default: smartlink]; pkm-link: pkmlink "
                "model [default: prototype3_smartlink; prototype3 stands for it].",
            ),
        ] = None,
        set_: SetOption = None,
        configs: Annotated[
            str | None,
            typer.Option(
                "--configs",
                help=f"pkm-link: configurations of the plant set [default: {TABLE_5_2}].",
            ),
        ] = None,
        config: Annotated[
            str | None,
            typer.Option(
                "--config",
                help="pkm-link: the configuration simulated in the loop [default: the first].",
            ),
        ] = None,
        link: Annotated[
            int | None, typer.Option("--link", help="pkm-link: smart link number (1-based).")
        ] = None,
        pair: Annotated[
            int | None, typer.Option("--pair", help="PZT pair (1-based) [default: 1].")
        ] = None,
        target_modes: Annotated[
            str | None,
            typer.Option(
                "--target-modes",
                help="Targeted modes (1-based) [default: 3 (the bending set) for pkm-link, "
                "1,3 otherwise].",
            ),
        ] = None,
        fs_hz: Annotated[float, typer.Option("--fs-hz", help="Controller rate [Hz].")] = 4000.0,
        aa_cutoff_hz: Annotated[
            float,
            typer.Option(
                "--aa-cutoff-hz", help="4-pole Bessel anti-aliasing cut-off [Hz] (0: none)."
            ),
        ] = 2500.0,
        n_check: Annotated[
            int,
            typer.Option(
                "--n-check",
                help="Random members confirming the design (continuous sets; a finite "
                "pkm-link set checks every member).",
            ),
        ] = 100,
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
            float | None,
            typer.Option("--shift-gain", help="K [-] of the shifted schemes with --k/--p/--delta."),
        ] = None,
        json_out: JsonOption = False,
    ) -> None:
        """Run the sampled closed loop as a real-time C program (thesis section 5.4.2).

        The controller is the scheme tuned for the worst-case sampled attenuation over the
        plant set (flexpkm.control.tune_robust), or the given --k/--p/--delta evaluated
        over it, exported as its C header; the plant simulator is the exact ZOH
        discretisation (control.sampled) of the simulated plant with the Bessel filter.
        Reports latency, deadline misses, compute time, the difference of the
        deterministic run to the Python loop and the measured vs predicted attenuation.
        """
        import numpy as np

        from flexpkm._validation import check_choice, check_int, check_real
        from flexpkm.control import (
            IRCController,
            SampledLoop,
            TuningOptions,
            check_fs_hz,
            check_sample_rate,
            evaluate_design,
            tune_robust,
        )
        from flexpkm.control.runtime import build_library, find_compiler, run_rt, sampled_loop
        from flexpkm.control.sampled import check_sampling

        check_choice("--scheme", scheme, _SCHEMES)
        check_choice("--plant", plant, _PLANTS)
        check_choice("--mode", mode, ("sleep", "busy"))
        fs = check_fs_hz(fs_hz, "--fs-hz")
        dur = check_real("--duration", duration, lo=0.0, lo_open=True, hi=600.0)
        n_steps = dur * fs
        if n_steps > MAX_RT_STEPS:
            raise InputError(
                f"--duration/--fs-hz: {dur:g} s at {fs:g} Hz is {n_steps:.3g} steps; the runs "
                f"keep ~{RT_ARRAYS} signals of that length ({8 * RT_ARRAYS * n_steps / 2**30:.1f} "
                f"GiB), at most {MAX_RT_STEPS:.0f} steps"
            )
        aa = check_real("--aa-cutoff-hz", aa_cutoff_hz, lo=0.0)
        nc = check_int("--n-check", n_check, lo=0, hi=100_000)
        cutoff = None if aa == 0.0 else aa
        if config is not None and plant != "pkm-link":
            raise InputError(f"--config applies to --plant pkm-link only, got --plant {plant}")
        find_compiler()  # a missing compiler is one clear error before any design work
        chirp = None
        if chirp_hz is not None:
            band = parse_float_list("--chirp-hz", chirp_hz)
            if len(band) != 2:
                raise InputError(f"--chirp-hz expects f0,f1, got {chirp_hz!r}")
            chirp = (band[0], band[1])

        with busy("building the plant set ..."):
            pset = _plant_set(plant, model, set_, configs, link, pair)
        if plant == "pkm-link":
            family, names = pset.family, list(pset.labels)
            if config is None:
                idx = family.nominal
            elif config in names:
                idx = names.index(config)
            else:
                raise InputError(
                    f"--config {config!r} is not one of --configs ({', '.join(names)})"
                )
        else:
            family, names, idx = pset.nominal(), ["nominal"], 0
        default_targets = "3" if plant == "pkm-link" else "1,3"
        values = parse_float_list(
            "--target-modes", default_targets if target_modes is None else target_modes
        )
        if any(v != int(v) for v in values):
            raise InputError(f"--target-modes must be integers, got {target_modes!r}")
        targets = [check_int("--target-modes", int(v), lo=1, hi=pset.n_modes) for v in values]
        loop_cfg = SampledLoop(fs, 1, 4, cutoff)
        check_sample_rate(loop_cfg, pset, targets, name="--fs-hz")
        check_sampling(family, fs, name="--fs-hz")
        opts = TuningOptions(n_check=0 if getattr(pset, "finite", False) else nc)
        if k is not None or p is not None or delta is not None:
            if k is None or p is None or delta is None:
                raise InputError("--k, --p and --delta must be given together (or none)")
            K = 0.0 if shift_gain is None else check_real("--shift-gain", shift_gain, lo=0.0)
            if scheme == "standard-irc" and K != 0.0:
                raise InputError("--shift-gain applies to the shifted schemes")
            given = IRCController(scheme, k, p, delta, K)
            with busy(f"evaluating {scheme} at {fs:g} Hz ..."):
                ev = evaluate_design(given, pset, targets, loop=loop_cfg, options=opts)
            controller = given
        else:
            if shift_gain is not None:
                raise InputError(
                    "--shift-gain is a given-design option: use it with --k, --p, --delta"
                )
            with busy(f"tuning {scheme} on the sampled loop at {fs:g} Hz ..."):
                design = tune_robust(pset, scheme, targets, loop=loop_cfg, options=opts)
            ev, controller = design.evaluation, design.controller
        loop = sampled_loop(ev.discrete, family, idx, aa_cutoff_hz=cutoff)
        rho = float(np.max(np.abs(np.linalg.eigvals(_closed(ev, family, idx)))))
        if rho >= 1.0:
            raise StabilityError(
                f"the sampled loop of {scheme} at {fs:g} Hz is unstable for {names[idx]!r} "
                f"(spectral radius {rho:.4f}): running it would diverge (raise --fs-hz or "
                "give other --k/--p/--delta)"
            )
        bands = {
            f"mode{t}": (
                0.85 * float(family.omega[idx, t - 1]) / (2 * np.pi),
                1.15 * float(family.omega[idx, t - 1]) / (2 * np.pi),
            )
            for t in targets
        }
        with busy(f"running {dur:g} s at {fs:g} Hz ({mode}) ..."):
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
        out["plant"] = plant
        out["plant_set"] = pset.to_dict()
        out["configuration"] = names[idx]
        out["controller"] = controller.to_dict()
        out["stable_for_all_plants"] = ev.stable_for_all_plants
        out["worst_case_sampled_attenuation_db"] = {
            f"mode{t}": ev.worst(t)[0] for t in ev.target_modes
        }
        out["emitted"] = emitted
        if json_out:
            print_json(out)
        else:
            _print_table(out)
        for w in out["warnings"]:
            typer.echo(f"warning: {w}", err=True)


def _closed(ev: Any, family: Any, idx: int) -> Any:
    """Closed-loop state matrix of member ``idx`` (control.sampled's one assembly)."""
    from flexpkm.control.sampled import closed_loop_matrices, sample_plants

    sp = sample_plants(family, ev.loop)
    return closed_loop_matrices(sp, ev.discrete, [idx])[0]


def _print_table(out: dict[str, Any]) -> None:
    from flexpkm._cli._output import Table

    table = Table(title=f"flexpkm rt: {out['scheme']} on {out['plant']} ({out['configuration']})")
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
        ("stable for the whole set", str(out["stable_for_all_plants"])),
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
    table.print()
