"""``flexpkm modes``: natural frequencies of a PKM in a configuration (or of a plain frame)."""

from __future__ import annotations

from typing import Annotated

import typer

from flexpkm._cli._common import (
    JsonOption,
    MachineArgs,
    busy,
    handle_errors,
    machine_fe,
    machine_options,
    print_json,
    print_table,
    warn,
)


def register(app: typer.Typer) -> None:
    """Add the ``modes`` command to ``app``."""

    @app.command("modes")
    @handle_errors
    @machine_options
    def modes_cmd(
        machine: MachineArgs,
        modes: Annotated[int, typer.Option("--modes", help="Number of flexible modes.")] = 10,
        json_out: JsonOption = False,
    ) -> None:
        """Natural frequencies, damping, dominant part and direction of each mode.

        Thesis ch. 3.2-3.3 (whole-machine FE modes, Figs 3.11, 3.15).
        """
        from flexpkm._validation import check_int
        from flexpkm.analysis.modal import modal_analysis

        n = check_int("--modes", modes, lo=1, hi=500)
        with busy("assembling and solving"):
            fe, head = machine_fe(machine)
            res = modal_analysis(fe, n)
        notes = []
        if res.n_modes < n:
            notes.append(
                f"asked for {n} modes; the model has {res.n_modes} flexible modes "
                f"({fe.n_dof} dof, {res.rigid_modes} rigid-body/mechanism)"
            )
        low = [f for f in res.freq_hz if f < 1.0]
        if low:
            notes.append(
                f"{len(low)} flexible mode(s) below 1 Hz (lowest {min(low):.3g} Hz): a "
                "mechanism or a configuration close to a singularity"
            )
        for note in notes:
            warn(note)
        if json_out:
            print_json({**head, "n_dof": fe.n_dof, **res.to_dict(), "warnings": notes})
            return
        title = head.get("frame") or f"{head['model']} {head['configuration']['name']}"
        groups = res.groups
        rows = []
        for k in range(res.n_modes):
            g = res.dominant_group[k]
            share = float(res.strain_energy[groups.index(g), k]) if g in groups else 0.0
            d = res.dominant_direction[k]
            dshare = float(res.direction["xyz".index(d), k]) if d in "xyz" else 0.0
            rows.append(
                [
                    str(k + 1),
                    f"{res.freq_hz[k]:.2f}",
                    f"{res.zeta[k]:.3f}",
                    g,
                    f"{100 * share:.0f} %",
                    f"{d} ({100 * dshare:.0f} %)" if d in "xyz" else d,
                ]
            )
        print_table(
            f"modes of {title} ({fe.n_dof} dof, {res.rigid_modes} rigid)",
            [
                "mode",
                "freq [Hz]",
                "zeta [-]",
                "dominant part",
                "strain share",
                "direction (kinetic share)",
            ],
            rows,
        )
