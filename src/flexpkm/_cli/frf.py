"""``flexpkm frf``: Cartesian receptance matrix at the tool tip (Figs 3.8-3.14 style)."""

from __future__ import annotations

from typing import Annotated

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
    print_table,
)

#: Highest ``--fmax-hz`` accepted [Hz].  The Euler-Bernoulli FE models of the prototypes
#: are meaningful up to a few kHz (thesis Figs 3.8-3.14 stop at 1 kHz), and far above it
#: the receptance's omega**2 overflows.
MAX_FMAX_HZ = 1.0e6

#: Most frequencies ``--n-freq`` may ask for: the 3x3 JSON then holds 360 000 numbers
#: (~12 MB) and the direct route 20 000 sparse solves (~10 s on one core); peaks and the
#: minimum stiffness are located exactly at any grid size, so a finer grid adds nothing
#: to them.
MAX_N_FREQ = 20_000


def register(app: typer.Typer) -> None:
    """Add the ``frf`` command to ``app``."""

    @app.command("frf")
    @handle_errors
    @machine_options
    def frf_cmd(
        machine: MachineArgs,
        fmax_hz: Annotated[
            float, typer.Option("--fmax-hz", help="Highest frequency [Hz].")
        ] = 1000.0,
        n_freq: Annotated[
            int,
            typer.Option(
                "--n-freq",
                help=f"Number of frequencies of the FRF, 2..{MAX_N_FREQ} (peaks and minima "
                "are located exactly, whatever the grid).",
            ),
        ] = 1000,
        modes: Annotated[
            int,
            typer.Option(
                "--modes",
                help="Modes in the modal superposition, 1..2000 (the residual compliance "
                "of the others is added).",
            ),
        ] = 30,
        method: Annotated[
            str,
            typer.Option(
                "--method",
                help="modal (eq. 3.2, modal damping, with residual compliance) or direct "
                "(eq. 3.3, Rayleigh damping fitted to the mean modal ratio).",
            ),
        ] = "modal",
        point: Annotated[str, typer.Option("--point", help="Output point.")] = "tcp",
        rotations: Annotated[
            bool, typer.Option("--rotations", help="6x6 FRF with rotations (rad/(N m)).")
        ] = False,
        plot: PlotOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Receptance H (3x3 m/N, or 6x6) at the tool tip, its peaks and minimum dynamic stiffness.

        Thesis eqs. (3.2)-(3.3), section 3.1, Figs 3.8-3.14.
        """
        import numpy as np

        from flexpkm._validation import check_choice, check_int, check_positive
        from flexpkm.analysis.dynamic_stiffness import (
            frf_direct,
            frf_modal,
            rayleigh_coefficients,
        )
        from flexpkm.analysis.modal import modal_analysis

        fmax = check_positive("--fmax-hz", fmax_hz)
        if fmax > MAX_FMAX_HZ:
            from flexpkm.errors import InputError

            raise InputError(
                f"--fmax-hz must be <= {MAX_FMAX_HZ:g} Hz (the machines' FE models are "
                f"meaningful up to a few kHz), got {fmax:g}"
            )
        nf = check_int("--n-freq", n_freq, lo=2, hi=MAX_N_FREQ)
        nm = check_int("--modes", modes, lo=1, hi=2000)
        check_choice("--method", method, ("modal", "direct"))
        if plot is not None:
            from pathlib import Path

            from flexpkm.errors import InputError

            if Path(plot).suffix.lower() not in {".png", ".pdf", ".svg", ".jpg", ".jpeg"}:
                raise InputError(f"--plot must end in .png, .pdf, .svg or .jpg, got {plot!r}")
        omega = 2.0 * np.pi * np.linspace(fmax / nf, fmax, nf)
        with busy("assembling and solving the modes"):
            fe, head = machine_fe(machine)
            res = modal_analysis(fe, nm)
        if method == "modal":
            with busy("modal FRF"):
                # the static residual of the truncated modes makes the FRF exact at low
                # frequency (a mechanism has no static compliance: then without it)
                frf = frf_modal(
                    res, omega, point=point, rotations=rotations, residual=res.rigid_modes == 0
                )
        else:
            # Rayleigh damping with the mean modal ratio at the first mode and at fmax
            ab = rayleigh_coefficients(
                float(np.mean(res.zeta)), float(res.omega[0]), float(omega[-1])
            )
            with Progress("direct FRF (one sparse solve per frequency)", nf) as bar:
                frf = frf_direct(
                    fe,
                    omega,
                    point=point,
                    rotations=rotations,
                    rayleigh=ab,
                    modes_hz=res.freq_hz,
                    progress=lambda k: bar.advance(k - bar.done),
                )
        if plot:
            from flexpkm.plotting import new_figure, save_figure

            fig, axes = new_figure(1, 2, size=(11.0, 4.2))
            frf.plot(axes[0])
            f = frf.freq_hz
            for i, j in ((0, 1), (0, 2), (1, 2)):
                a, b = frf.labels[i], frf.labels[j]
                axes[1].semilogy(f, np.abs(frf.H[i, j]), label=f"H_{a}{b}")
            axes[1].set_xlabel("frequency [Hz]")
            axes[1].set_ylabel("cross receptance |H| [m/N]")
            axes[1].grid(True, which="both", alpha=0.3)
            axes[1].legend()
            title = head.get("frame") or f"{head['model']} {head['configuration']['name']}"
            fig.suptitle(f"{title}: tool-tip FRF")
            try:
                save_figure(fig, plot)
            except OSError as exc:
                from flexpkm.errors import InputError

                raise InputError(f"--plot: cannot write {plot!r}: {exc}") from None
        if json_out:
            print_json({**head, **frf.to_dict()})
            return
        kmin = frf.min_dynamic_stiffness()
        peaks = frf.compliance_peaks()
        rows = []
        for d in frf.labels:
            top = peaks[d][0] if peaks[d] else (float("nan"), float("nan"))
            unit = "N/m" if len(d) == 1 else "N m/rad"
            rows.append([d, f"{kmin[d]:.5g} {unit}", f"{top[0]:.2f}", f"{top[1]:.4g}"])
        print_table(
            f"tool-tip FRF ({frf.method}"
            + (", with residual compliance" if frf.residual else "")
            + f"), 0-{fmax:g} Hz",
            ["direction", "min dynamic stiffness", "highest peak [Hz]", "|H| at peak [m/N]"],
            rows,
        )
        typer.echo("natural frequencies [Hz]: " + ", ".join(f"{v:.2f}" for v in frf.modes_hz[:10]))
