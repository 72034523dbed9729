"""``flexpkm simulate``: tool-tip time response of a PKM, or the spin-up link."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from flexpkm._cli._common import (
    JsonOption,
    MachineArgs,
    PlotOption,
    handle_errors,
    machine_joints,
    machine_options_for,
    machine_pose,
    parse_float_list,
    print_json,
)
from flexpkm._cli._output import Table, busy
from flexpkm.errors import FlexpkmError, InputError


def _shapes(option: str, text: str) -> list[tuple[str, int]]:
    """``family:mode,family:mode`` → ``[(family, mode), ...]`` (the option named on error)."""
    from flexpkm.dynamics import ShapeChoice

    out: list[tuple[str, int]] = []
    items = [s.strip() for s in text.split(",")] if text.strip() else []
    for item in items:
        fam, sep, mode = item.partition(":")
        if not sep:
            raise InputError(f"{option}: expected family:mode items, got {item!r}")
        try:
            m = int(mode)
        except ValueError:
            raise InputError(f"{option}: mode number must be an integer, got {mode!r}") from None
        try:
            c = ShapeChoice(fam.strip(), m)
        except FlexpkmError as exc:
            raise InputError(f"{option}: {exc}") from None
        out.append((c.family, c.mode))
    return out


def _named(option: str, func: Any, *args: Any, **kwargs: Any) -> Any:
    """Call ``func``; an input error names the option."""
    try:
        return func(*args, **kwargs)
    except InputError as exc:
        raise type(exc)(f"{option}: {exc}") from None


def _check_time_grid(t_end: float, dt: float) -> tuple[float, float]:
    """``--t-end`` and ``--dt`` checked by their option names (the output grid's size
    bounded by :data:`flexpkm.dynamics.response.MAX_SAMPLES`)."""
    import math

    from flexpkm.dynamics.response import MAX_SAMPLES

    if not (math.isfinite(t_end) and t_end > 0):
        raise InputError(f"--t-end must be a finite time > 0 [s], got {t_end!r}")
    if not (math.isfinite(dt) and dt > 0):
        raise InputError(f"--dt must be a finite step > 0 [s], got {dt!r}")
    if dt > t_end:
        raise InputError(f"--dt must be <= --t-end ({t_end:g} s), got {dt:g} s")
    n = math.floor(t_end / dt * (1.0 + 1e-9)) + 1
    if n > MAX_SAMPLES:
        raise InputError(
            f"--t-end/--dt: {t_end:g} s at a {dt:g} s step is {n} output samples, at most "
            f"{MAX_SAMPLES} (raise --dt or shorten --t-end)"
        )
    return t_end, dt


def register(app: typer.Typer) -> None:
    """Add the ``simulate`` command to ``app``."""

    @app.command("simulate")
    @handle_errors
    @machine_options_for("mmt")  # the thesis simulates the mMT (section 2.2.3)
    def simulate_cmd(
        machine: MachineArgs,
        link: Annotated[
            str | None,
            typer.Option("--link", help="A single-link model (kind = 'link') instead of a PKM."),
        ] = None,
        mass_ratio: Annotated[
            float | None,
            typer.Option(
                "--mass-ratio",
                help="Mass ratio r [-]: platform mass = n r m_link (default: the model's).",
            ),
        ] = None,
        out_of_plane: Annotated[
            str,
            typer.Option("--out-of-plane", help="Out-of-plane shape functions family:mode,..."),
        ] = "fixed-mass:1,fixed-mass:2",
        in_plane: Annotated[
            str, typer.Option("--in-plane", help="In-plane shape functions family:mode,...")
        ] = "pinned-pinned:1,pinned-pinned:2",
        impulse: Annotated[
            str | None,
            typer.Option("--impulse", help="Tool-tip impulse Ix,Iy,Iz [N s] at t = 0."),
        ] = None,
        trajectory: Annotated[
            str | None,
            typer.Option(
                "--trajectory",
                help="CSV of actuated joints against time (t_s, theta1_deg|_rad, q1_m, ...).",
            ),
        ] = None,
        t_end: Annotated[
            float | None, typer.Option("--t-end", help="End time [s] (0.1; link: 20).")
        ] = None,
        dt: Annotated[
            float | None, typer.Option("--dt", help="Output step [s] (1e-4; link: 0.01).")
        ] = None,
        gravity: Annotated[
            bool, typer.Option("--gravity/--no-gravity", help="Gravity along -z.")
        ] = True,
        damping: Annotated[
            float, typer.Option("--damping", help="Modal damping ratio of the links [-].")
        ] = 0.0,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Tool-tip elastic deviation after an impulse or during a trajectory.

        Thesis ch. 2 (assumed-mode PKM, eq. 2.33; section 2.2.3, Figs 2.11-2.16).
        With --link: the spin-up beam (Kane, Ryan & Banerjee 1987).
        """
        from flexpkm.models import load_model

        if link is not None:
            from flexpkm.dynamics.spinup import SpinupBeam, simulate_spinup

            te, step = _check_time_grid(
                20.0 if t_end is None else t_end, 0.01 if dt is None else dt
            )
            lm = load_model(link, machine.set_ or (), kind="link")
            beam = SpinupBeam.from_model(lm)
            with busy("integrating the spin-up"):
                spin = simulate_spinup(
                    beam,
                    t_end=te,
                    dt=step,
                )
            if plot:
                from flexpkm.plotting import save_figure

                ax = spin.plot(label="stiffened" if beam.stiffening else "linear")
                save_figure(ax.figure, plot)
            if json_out:
                print_json(spin.to_dict())
                return
            typer.echo(
                f"{lm.name}: largest |tip deflection| {spin.max_abs_deflection:.6g} m"
                + (" (diverged)" if spin.diverged else "")
            )
            return
        from flexpkm._validation import check_real
        from flexpkm.dynamics import (
            ToolImpulse,
            pkm_dynamics,
            read_trajectory_csv,
            simulate,
        )
        from flexpkm.kinematics import machine_from_model

        if machine.frame is not None:
            raise InputError("--frame: simulate takes a PKM model (--model) or --link")
        te, step = _check_time_grid(0.1 if t_end is None else t_end, 1e-4 if dt is None else dt)
        zeta = check_real("--damping", damping, lo=0.0, hi=1.0, hi_open=True)
        mdl = load_model(machine.model_name, machine.set_ or (), kind="pkm")
        joints = pose = None
        if machine.joints is not None:
            joints = machine_joints(mdl, machine.joints)
        if machine.pose is not None:
            pose = machine_pose(mdl, machine.pose)
        outs = _shapes("--out-of-plane", out_of_plane)
        ins = _shapes("--in-plane", in_plane)
        if mass_ratio is not None and not mass_ratio >= 0:
            raise InputError(f"--mass-ratio must be >= 0, got {mass_ratio!r}")
        imp = None
        if impulse is not None:
            v = parse_float_list("--impulse", impulse)
            if len(v) != 3:
                raise InputError(f"--impulse needs 3 values Ix,Iy,Iz [N s], got {len(v)}")
            import numpy as np

            imp = ToolImpulse(np.array(v))
        traj = None
        if trajectory is not None:
            names = machine_from_model(mdl).actuated_names
            traj = _named("--trajectory", read_trajectory_csv, trajectory, names)
        dyn = pkm_dynamics(
            mdl,
            machine.config,
            joints=joints,
            pose=pose,
            out_of_plane=outs,
            in_plane=ins,
            mass_ratio=mass_ratio,
            gravity=gravity,
            zeta=zeta,
        )
        with busy("integrating"):
            res = simulate(
                dyn,
                t_end=te,
                dt=step,
                impulse=imp,
                trajectory=traj,
            )
        if plot:
            from flexpkm.plotting import save_figure

            ax = res.plot()
            save_figure(ax.figure, plot)
        if json_out:
            print_json(res.to_dict())
            return
        table = Table(title=f"{mdl.name}: elastic tool-tip deviation ({dyn.n_elastic} modal dof)")
        for col in ("axis", "peak [µm]", "final [µm]"):
            table.add_column(col, justify="right")
        d = res.tcp_elastic
        for k, c in enumerate("xyz"):
            table.add_row(c, f"{1e6 * abs(d[k]).max():.4g}", f"{1e6 * d[k, -1]:.4g}")
        table.print()
        typer.echo("linearised modes [Hz]: " + ", ".join(f"{f:.1f}" for f in res.linear_freq_hz))
        drift = res.energy_drift_rel
        if drift is not None:
            typer.echo(f"energy drift (relative): {drift:.3g}")
