"""``flexpkm control``: robust IRC designs over a plant set, judged on the sampled loop."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from flexpkm._cli._common import (
    JsonOption,
    PlotOption,
    SetOption,
    busy,
    handle_errors,
    parse_float_list,
    print_json,
)
from flexpkm.errors import InputError

_SCHEMES = ("standard-irc", "resonance-shifted-irc", "modified-irc")

#: Largest memory of the confirmation sample accepted up front [bytes].
MAX_CHECK_BYTES = 1 << 30


def check_confirmation_sample(n_check: int, modes: int | None) -> None:
    """Refuse a ``--n-check`` whose frequency responses would not fit in memory: each
    member holds up to ~256 frequencies x max(10, modes) complex values in about 4 arrays
    at once (measured: one (20004, 231, 10) complex array of 705 MiB for the PKM-link set,
    (100004, 49, 10) for the smart link)."""
    per = 256 * max(10, modes or 3) * 16 * 4
    est = n_check * per
    if est > MAX_CHECK_BYTES:
        most = MAX_CHECK_BYTES // per
        raise InputError(
            f"--n-check: {n_check} members of the confirmation sample need about "
            f"{est / 2**30:.1f} GiB (limit {MAX_CHECK_BYTES / 2**30:.0f} GiB, at most {most} "
            f"at {max(10, modes or 3)} modes)"
        )


_PLANTS = ("smartlink", "table51", "ranges", "pkm-link")
#: Thesis Table 5.2's configurations (the vibration-control experiments).
TABLE_5_2 = "T52-Home,T52-AA,T52-BB,T52-CC"


def pkm_link_plants(
    model: str | None, set_: list[str] | None, configs: str | None, link: int | None, pair: int
) -> Any:
    """The PKM-link plant family the CLI options describe (``--model``, ``--set``,
    ``--configs``, ``--link``, ``--pair``).

    ``--model`` names a ``kind = "pkmlink"`` model; a machine model ``X`` with an embedded
    smart-link variant ``X_smartlink`` stands for it (``prototype3`` ->
    ``prototype3_smartlink``).
    """
    from flexpkm._validation import check_int
    from flexpkm.models import embedded_models, load_model
    from flexpkm.piezo.machine_link import pkm_link_family

    name = "prototype3_smartlink" if model is None else model
    if name in embedded_models() and f"{name}_smartlink" in embedded_models():
        name = f"{name}_smartlink"
    mdl = load_model(name, set_ or (), kind="pkmlink")
    names = [c.strip() for c in (TABLE_5_2 if configs is None else configs).split(",")]
    if not all(names):
        raise InputError(f"--configs expects a comma list of configuration names, got {configs!r}")
    if len(set(names)) != len(names):
        raise InputError(f"--configs must name distinct configurations, got {configs!r}")
    j = check_int("--pair", pair, lo=1, hi=len(mdl.link.pzt))
    return pkm_link_family(mdl, names, pair=j, link=link)


def _pair_of(name: str, text: str, lo: float, *, hi: float | None = None) -> tuple[float, float]:
    """``"a,b"`` with ``lo <= a <= b (<= hi)``, named by the CLI option."""
    vals = parse_float_list(name, text)
    if len(vals) != 2:
        raise InputError(f"{name} expects two values LO,HI, got {text!r}")
    a, b = vals
    if a > b:
        raise InputError(f"{name} expects LO <= HI, got {text!r}")
    if a < lo or (hi is not None and b > hi):
        top = "" if hi is None else f" and <= {hi:g}"
        raise InputError(f"{name} values must be >= {lo:g}{top}, got {text!r}")
    return a, b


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
                help="smartlink (the model's pair over a continuous tip-mass range), table51 "
                "(the box of thesis Table 5.1: each omega_r, F_r between its 1x and 4x "
                "values), ranges (a box from --plant-ranges) or pkm-link (the smart link "
                "inside the machine, one member per --configs configuration).",
            ),
        ] = "smartlink",
        plant_ranges: Annotated[
            Path | None,
            typer.Option(
                "--plant-ranges",
                help="TOML/JSON ranges file ([nominal], [heavy], [damping]; see "
                "examples/my_ranges.toml).",
            ),
        ] = None,
        zeta_range: Annotated[
            str | None,
            typer.Option(
                "--zeta-range",
                help="Damping range of every mode LO,HI [default: 0.005,0.02; a ranges "
                "file's own].",
            ),
        ] = None,
        model: Annotated[
            str | None,
            typer.Option(
                "--model",
                help="Smart-link model name or TOML file [default: smartlink]; with --plant "
                "pkm-link a pkmlink model [default: prototype3_smartlink; prototype3 stands "
                "for it].",
            ),
        ] = None,
        configs: Annotated[
            str | None,
            typer.Option(
                "--configs",
                help=f"pkm-link: configurations of the set [default: {TABLE_5_2} (Table 5.2)].",
            ),
        ] = None,
        link: Annotated[
            int | None,
            typer.Option("--link", help="pkm-link: the smart link's number (1-based)."),
        ] = None,
        set_: SetOption = None,
        tip_mass_scale: Annotated[
            str | None,
            typer.Option(
                "--tip-mass-scale",
                help="Tip-mass range LO,HI (multiples of the nominal; every value between "
                "is a member) [default: 1,4].",
            ),
        ] = None,
        pair: Annotated[
            int | None, typer.Option("--pair", help="PZT pair (1-based) [default: 1].")
        ] = None,
        modes: Annotated[
            int | None, typer.Option("--modes", help="Modes of the smart-link plant [default: 3].")
        ] = None,
        no_static_correction: Annotated[
            bool,
            typer.Option(
                "--no-static-correction",
                help="Smart link: drop the quasi-static term of the modes above --modes.",
            ),
        ] = False,
        target_modes: Annotated[
            str | None,
            typer.Option(
                "--target-modes",
                help="Targeted modes (1-based), e.g. 1,3 [default: 1,3; pkm-link: 3, the "
                "bending set].",
            ),
        ] = None,
        fs_hz: Annotated[float, typer.Option("--fs-hz", help="Controller sample rate [Hz].")] = (
            4000.0
        ),
        delay_samples: Annotated[
            int, typer.Option("--delay-samples", help="Computation delay [samples].")
        ] = 1,
        aa_cutoff_hz: Annotated[
            float, typer.Option("--aa-cutoff-hz", help="4-pole Bessel anti-aliasing cut-off [Hz].")
        ] = 2500.0,
        method: Annotated[
            str, typer.Option("--method", help="Discretisation: zoh | tustin | prewarp.")
        ] = "prewarp",
        mu: Annotated[
            float, typer.Option("--mu", help="QFT robust-stability bound on |T| [-].")
        ] = 1.2,
        n_check: Annotated[
            int, typer.Option("--n-check", help="Random members of the confirmation sample.")
        ] = 400,
        seed: Annotated[int, typer.Option("--seed", help="Seed of the confirmation sample.")] = 0,
        shift_gain: Annotated[
            float | None, typer.Option("--shift-gain", help="Given K of the shifted schemes [-].")
        ] = None,
        k: Annotated[
            float | None, typer.Option("--k", help="Given IRC gain k [rad/s] (no tuning).")
        ] = None,
        p: Annotated[float | None, typer.Option("--p", help="Given IRC pole p [rad/s].")] = None,
        delta: Annotated[
            float | None, typer.Option("--delta", help="Given feed-through delta [V/V].")
        ] = None,
        no_rate_search: Annotated[
            bool,
            typer.Option(
                "--no-rate-search",
                help="Skip the search for the lowest rate at which unattained modes can be "
                "attenuated (and the comparison there).",
            ),
        ] = False,
        mimo: Annotated[
            bool,
            typer.Option(
                "--mimo",
                help="Instead: pairs 2 and 3, all pairs together (decentralised, "
                "centralised) and the non-collocated tip output (smart link only).",
            ),
        ] = False,
        export: Annotated[
            str | None,
            typer.Option("--export", help="Write <scheme>.json (SOS) and <scheme>.h to DIR."),
        ] = None,
        require_stable: Annotated[
            bool,
            typer.Option(
                "--require-stable",
                help="Fail (exit 2) unless every design is stable for the whole set.",
            ),
        ] = False,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Robust IRC designs over a plant SET, judged on the sampled loop (thesis ch. 5).

        Each scheme is tuned for the worst-case attenuation of the target modes over the
        whole set in the sampled loop (ZOH, delay, Bessel filter) and its stability over
        the set is established (continuous: guaranteed; sampled: zero exclusion on a
        template, confirmed on --n-check random members and the vertices).  A plant's own
        options with another --plant are an error, never ignored.
        """

        from flexpkm._validation import check_choice, check_int, check_real
        from flexpkm.control import (
            IRCController,
            SampledLoop,
            TuningOptions,
            check_fs_hz,
            check_sample_rate,
            compare_schemes,
            evaluate_design,
            export_c_header,
            export_json,
            load_plant_ranges,
            smartlink_tip_mass_set,
            table51_box,
        )
        from flexpkm.control.discrete import METHODS
        from flexpkm.control.pkm_link import design_pkm_link
        from flexpkm.control.sampled import check_sampling
        from flexpkm.control.study import MAX_MU

        schemes = list(_SCHEMES) if scheme == "all" else [scheme]
        for s in schemes:
            if s not in _SCHEMES:
                raise InputError(f"--scheme must be one of {', '.join(_SCHEMES)} or all; got {s!r}")
        default_targets = "3" if plant == "pkm-link" else "1,3"
        values = parse_float_list(
            "--target-modes", default_targets if target_modes is None else target_modes
        )
        if any(v != int(v) for v in values):
            raise InputError(f"--target-modes must be integers, got {target_modes!r}")
        targets = [int(v) for v in values]
        if len(set(targets)) != len(targets):
            raise InputError(f"--target-modes must be distinct modes, got {target_modes!r}")
        fs = check_fs_hz(fs_hz, "--fs-hz")
        nd = check_int("--delay-samples", delay_samples, lo=0, hi=20)
        fc = check_real("--aa-cutoff-hz", aa_cutoff_hz, lo=0.0, lo_open=True, hi=1e9)
        check_real("--mu", mu, lo=0.5, hi=MAX_MU)
        check_choice("--method", method, METHODS)
        nc = check_int("--n-check", n_check, lo=0, hi=100_000)
        check_confirmation_sample(nc, modes)
        sd = check_int("--seed", seed, lo=0)
        out_dir = None
        if export is not None:
            if not export.strip():
                raise InputError("--export expects a directory, got an empty string")
            out_dir = Path(export)
        if plant_ranges is not None:
            if plant not in ("smartlink", "ranges") or (plant == "smartlink" and _given_smartlink(
                set_, model, tip_mass_scale, pair, modes, no_static_correction
            )):  # fmt: skip
                raise InputError(f"--plant-ranges is a --plant ranges option, got --plant {plant}")
            plant = "ranges"
        check_choice("--plant", plant, _PLANTS)
        if plant == "ranges" and plant_ranges is None:
            raise InputError("--plant ranges needs --plant-ranges FILE")
        both = ("smartlink", "pkm-link")
        _reject_unused(
            plant,
            {
                "--set": (both, bool(set_)),
                "--model": (both, model is not None),
                "--tip-mass-scale": (("smartlink",), tip_mass_scale is not None),
                "--pair": (both, pair is not None),
                "--modes": (("smartlink",), modes is not None),
                "--no-static-correction": (("smartlink",), no_static_correction),
                "--mimo": (("smartlink",), mimo),
                "--configs": (("pkm-link",), configs is not None),
                "--link": (("pkm-link",), link is not None),
            },
        )
        zr = None if zeta_range is None else _pair_of("--zeta-range", zeta_range, 0.0, hi=0.999)
        if zr is not None and zr[0] <= 0:
            raise InputError(f"--zeta-range values must be > 0, got {zeta_range!r}")
        plant_set: Any
        plants: Any = None
        if plant == "pkm-link":
            from flexpkm.control.pkm_link import configuration_set

            with busy("computing the PKM-link plants per configuration ..."):
                plants = pkm_link_plants(model, set_, configs, link, 1 if pair is None else pair)
            plant_set = configuration_set(plants, zeta_range=zr)
            if n_check == 400 and plant_set.finite:
                nc = 0  # a finite set's vertices are all its members (random draws repeat)
        elif plant == "table51":
            plant_set = table51_box() if zr is None else table51_box(zr)
        elif plant == "ranges":
            plant_set = load_plant_ranges(plant_ranges)
            if zr is not None:
                from flexpkm.control import BoxSet

                plant_set = BoxSet(
                    plant_set.omega_range,
                    plant_set.residue_range,
                    zr,
                    nominal_omega=plant_set.nominal_omega,
                    nominal_residues=plant_set.nominal_residues,
                    nominal_zeta=[min(max(v, zr[0]), zr[1]) for v in plant_set.nominal_zeta],
                    feedthrough_range=plant_set.feedthrough_range,
                    nominal_feedthrough=plant_set.nominal_feedthrough,
                    name=plant_set.name,
                    source=plant_set.source,
                    references=plant_set.references,
                )
        else:
            from flexpkm.models import load_model
            from flexpkm.piezo import MAX_TIP_MASS_SCALE

            mdl = load_model("smartlink" if model is None else model, set_ or (), kind="smartlink")
            sr = (1.0, 4.0)
            if tip_mass_scale is not None:
                sr = _pair_of("--tip-mass-scale", tip_mass_scale, 0.0, hi=MAX_TIP_MASS_SCALE)
            j = check_int("--pair", 1 if pair is None else pair, lo=1, hi=len(mdl.pzt))
            nm = check_int("--modes", 3 if modes is None else modes, lo=1, hi=40)
            if mimo:
                _run_mimo(mdl, SampledLoop(fs, nd, 4, fc), TuningOptions(n_check=nc, seed=sd),
                          json_out)  # fmt: skip
                return
            with busy("computing the smart-link plants ..."):
                plant_set = smartlink_tip_mass_set(
                    mdl,
                    pair=j,
                    scale_range=sr,
                    zeta_range=(0.005, 0.02) if zr is None else zr,
                    n_modes=nm,
                    static_correction=not no_static_correction,
                )
        for t in targets:
            check_int("--target-modes", t, lo=1, hi=plant_set.n_modes)
        loop = SampledLoop(fs, nd, 4, fc)
        check_sample_rate(loop, plant_set, targets, name="--fs-hz")
        if plants is not None:
            check_sampling(plant_set.family, fs, name="--fs-hz")
        opts = TuningOptions(method=method, n_check=nc, seed=sd)
        from flexpkm.control.irc import MAX_PARAMETER

        if shift_gain is not None:
            check_real("--shift-gain", shift_gain, lo=0.0, lo_open=True, hi=MAX_PARAMETER)
            if schemes == ["standard-irc"]:
                raise InputError(
                    "--shift-gain applies to the resonance-shifted and modified schemes, "
                    "got --scheme standard-irc"
                )
        gains: tuple[float, float, float] | None = None
        if k is not None or p is not None or delta is not None:
            if k is None or p is None or delta is None:
                raise InputError("--k, --p and --delta must be given together (or none)")
            gains = (
                # k = 0 is the open loop; beyond MAX_PARAMETER no realisable controller
                check_real("--k", k, lo=0.0, lo_open=True, hi=MAX_PARAMETER),
                check_real("--p", p, lo=0.0, hi=MAX_PARAMETER),
                check_real("--delta", delta, lo=-MAX_PARAMETER, hi=MAX_PARAMETER),
            )
            if shift_gain is None and schemes != ["standard-irc"]:
                raise InputError(
                    "given gains for the shifted schemes need --shift-gain (or use "
                    "--scheme standard-irc)"
                )
        elif shift_gain is not None:
            raise InputError("--shift-gain is a given-design option: use it with --k, --p, --delta")
        if gains is not None:
            K = 0.0 if shift_gain is None else float(shift_gain)
            with busy(f"evaluating {len(schemes)} design(s) on {plant_set.name} ..."):
                evals = [
                    evaluate_design(
                        IRCController(s, *gains, 0.0 if s == "standard-irc" else K),
                        plant_set,
                        targets,
                        loop=loop,
                        options=opts,
                    )
                    for s in schemes
                ]
            result: Any = {
                "plant_set": plant_set.to_dict(),
                "designs": [e.to_dict() for e in evals],
            }
            discretes = [(e.controller.scheme, e.discrete) for e in evals]
            stable = [(e.controller.scheme, e.stable_for_all_plants) for e in evals]
            study = None
        elif plants is not None:
            with busy(
                f"tuning {len(schemes)} scheme(s) on the sampled loop over {plant_set.name} ..."
            ):
                pkm = design_pkm_link(
                    plants,
                    schemes=schemes,
                    target_modes=targets,
                    loop=loop,
                    options=opts,
                    zeta_range=zr,
                    scheme="modified-irc" if "modified-irc" in schemes else schemes[0],
                    rate_search=not no_rate_search,
                )
            study = pkm.comparison
            result = pkm.to_dict()
            discretes = [(d.controller.scheme, d.evaluation.discrete) for d in study.designs]
            stable = [
                (d.controller.scheme, d.evaluation.stable_for_all_plants) for d in study.designs
            ]
        else:
            with busy(
                f"tuning {len(schemes)} scheme(s) on the sampled loop over {plant_set.name} ..."
            ):
                study = compare_schemes(
                    plant_set,
                    schemes,
                    target_modes=targets,
                    loop=loop,
                    options=opts,
                    rate_search=not no_rate_search,
                    mu=mu,
                )
            result = study.to_dict()
            discretes = [(d.controller.scheme, d.evaluation.discrete) for d in study.designs]
            stable = [
                (d.controller.scheme, d.evaluation.stable_for_all_plants) for d in study.designs
            ]
        if out_dir is not None:
            from flexpkm._io import atomic_file_set

            try:  # the whole set or nothing: written aside, then moved into --export
                with atomic_file_set(out_dir) as tmp:
                    for name_s, dctrl in discretes:
                        name = name_s.replace("-", "_")
                        export_json(dctrl, tmp / f"{name}.json")
                        export_c_header(dctrl, tmp / f"{name}.h", name=name)
            except OSError as exc:
                raise InputError(f"--export: cannot write to {str(export)!r}: {exc}") from None
        if plot is not None:
            if study is None:
                raise InputError("--plot draws the tuned comparison: omit --k, --p, --delta")
            from flexpkm.plotting.control import save_study_plot

            try:
                save_study_plot(study, plot)
            except OSError as exc:
                raise InputError(f"--plot: cannot write {plot!r}: {exc}") from None
        bad = [s for s, ok in stable if not ok]
        if require_stable and bad:
            raise InputError(
                f"--require-stable: {', '.join(bad)} not established stable for the whole set"
            )
        if json_out:
            print_json(result)
        else:
            _print_tables(result)
        for s, ok in stable:
            if not ok:
                typer.echo(
                    f"warning ({s}): NOT established stable for the whole set (see stability)",
                    err=True,
                )


def _given_smartlink(*opts: Any) -> bool:
    return any(bool(o) for o in opts)


def _reject_unused(plant: str, given: dict[str, tuple[tuple[str, ...], bool]]) -> None:
    """Raise for an option given with a ``--plant`` that does not use it (never ignore one)."""
    for opt, (owners, is_given) in given.items():
        if is_given and plant not in owners:
            raise InputError(
                f"{opt} applies to --plant {' or '.join(owners)} only, got --plant {plant}"
            )


def _fmt(v: Any, spec: str = ".3g") -> str:
    return "-" if v is None else format(v, spec)


def _print_tables(result: dict[str, Any]) -> None:
    """Rich tables: one row per design, then the findings."""
    from rich.console import Console

    from flexpkm._cli._output import Table
    from flexpkm.control.irc import gains_text

    console = Console()
    ps = result["plant_set"]
    blocks = [("", result.get("designs", []))]
    at = result.get("at_attainable_rate")
    if at:
        blocks.append((f" at {at['sampled_loop']['fs_hz']:.0f} Hz", at["designs"]))
    for suffix, designs in blocks:
        if not designs:
            continue
        fs = designs[0]["sampled_loop"]["fs_hz"]
        table = Table(
            title=f"IRC over {ps['name']} ({ps['type']}), sampled loop {fs:.0f} Hz{suffix}"
        )
        for col in (
            "scheme",
            "gains",
            "DC loop gain (continuous guaranteed)",
            "sampled loop",
            "worst-case attenuation sampled [dB] (continuous)",
            "physical |S| max [dB]",
        ):
            table.add_column(col)
        for d in designs:
            att = ", ".join(
                f"{m} {v['sampled_db']['worst_case']:.2f} ({v['continuous_db']['worst_case']:.2f})"
                for m, v in d["attenuation_db"].items()
            )
            st = d["stability"]
            samp = "stable" if st["sampled"]["stable"] else "UNSTABLE"
            if "sampled_gain_margin" in d:
                samp += f", GM {_fmt(d['sampled_gain_margin'])}"
            table.add_row(
                d["scheme"],
                gains_text(d["gains"]),
                f"{st['continuous']['dc_loop_gain']:.3f} "
                f"({'yes' if st['continuous']['guaranteed'] else 'NO'})",
                samp,
                att,
                f"{d['physical_sensitivity']['sampled']['S']['peak_db']:.1f}",
            )
        table.print(console)
    for key, rows in result.get("pkm_link", {}).get("mode_tables", {}).items():
        _print_mode_table(console, key, rows)
    for f in result.get("findings", []):
        console.print(f"- {f}")
    for f in result.get("pkm_link", {}).get("findings", []):
        console.print(f"- {f}")


def _print_mode_table(console: Any, key: str, rows: list[dict[str, Any]]) -> None:
    """The open- and closed-loop modes of every configuration (issue 13 item 5)."""
    from flexpkm._cli._output import Table

    where = {"at_fs": "at --fs-hz", "at_rate": "at the lowest rate that works"}.get(key, key)
    table = Table(title=f"PKM-link modes per configuration, sampled loop {where}")
    for col in (
        "configuration",
        "mode",
        "open-loop f [Hz]",
        "open-loop zeta",
        "closed-loop f [Hz]",
        "closed-loop zeta",
        "attenuation sampled [dB] (continuous)",
    ):
        table.add_column(col)
    for r in rows:
        for m in r["modes"]:
            ol, cl = m["open_loop"], m["closed_loop"]
            table.add_row(
                r["configuration"],
                f"{m['mode']} ({m['name']})",
                f"{ol['freq_hz']:.1f}",
                f"{ol['zeta']:.4f}",
                f"{cl['freq_hz']:.1f}",
                f"{cl['zeta']:.4f}",
                f"{m['attenuation_db']:.2f} ({m['continuous_attenuation_db']:.2f})",
            )
    table.print(console)


def _run_mimo(mdl: Any, loop: Any, opts: Any, json_out: bool) -> None:
    from rich.console import Console

    from flexpkm.control.mimo import mimo_study

    with busy("MIMO and non-collocated study ..."):
        st = mimo_study(mdl, loop=loop, options=opts)
    if json_out:
        print_json(st.to_dict())
        return
    for f in st.statements():
        Console().print(f"- {f}")
