"""``flexpkm modes``: natural frequencies of a PKM in a configuration (or of a plain frame).

The shared option parsing (model, configuration, joints, pose, plain frame) lives here and
is reused by ``flexpkm frf``.
"""

from __future__ import annotations

from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from flexpkm._cli._common import JsonOption, SetOption, handle_errors, parse_float_list, print_json

ModelOption = Annotated[
    str, typer.Option("--model", help="Embedded PKM model (mmt, prototype2, prototype3) or file.")
]
ConfigOption = Annotated[
    str | None,
    typer.Option("--config", help="Named configuration (e.g. Home, AA); default the first."),
]
JointsOption = Annotated[
    str | None,
    typer.Option(
        "--joints", help="Actuated joints theta1 [deg],q1 [m],theta2,q2,... instead of --config."
    ),
]
PoseOption = Annotated[
    str | None,
    typer.Option(
        "--pose",
        help="Tool-tip pose x,y,z [m],a,b,c [deg] instead of --config (c = roll about the tool "
        "axis, explicit; 3 values x,y,z for a 3-axis machine).",
    ),
]
FrameOption = Annotated[
    str | None, typer.Option("--frame", help="A plain frame model file (kind = 'frame').")
]


def build_fe(
    model: str,
    set_: list[str] | None,
    config: str | None,
    joints: str | None,
    pose: str | None,
    frame: str | None,
) -> tuple[Any, dict[str, Any]]:
    """Assemble the FE model the CLI options describe; return it and a JSON-ready header.

    References
    ----------
    Thesis ch. 3.2 (configuration-dependent FE models of the prototypes).
    """
    from flexpkm.errors import InputError
    from flexpkm.fem import assemble
    from flexpkm.models import load_model

    if frame is not None:
        if config is not None or joints is not None or pose is not None:
            raise InputError("--frame takes no --config, --joints or --pose")
        from flexpkm.fem.from_model import frame_from_model

        fm = load_model(frame, set_ or (), kind="frame")
        return assemble(frame_from_model(fm)), {"frame": fm.name}
    if sum(v is not None for v in (config, joints, pose)) > 1:
        raise InputError("give at most one of --config, --joints, --pose")
    from flexpkm.fem.pkm import machine_frame

    mdl = load_model(model, set_ or (), kind="pkm")
    jv = None if joints is None else parse_float_list("--joints", joints)
    pv = None
    if pose is not None:
        pv = parse_float_list("--pose", pose)
        kin = mdl.kinematics
        if len(pv) == 3 and kin is not None and list(kin.independent_pose) == ["x", "y", "z"]:
            pv = pv + list(kin.home_pose[3:])
        elif len(pv) != 6:
            raise InputError(
                f"--pose needs 6 values x,y,z [m],a,b,c [deg] for model {mdl.name!r} "
                f"(3 only for a 3-axis machine), got {len(pv)}"
            )
    mf = machine_frame(mdl, config, joints=jv, pose=pv)
    return assemble(mf.frame), {"model": mdl.name, "configuration": mf.configuration.to_dict()}


def register(app: typer.Typer) -> None:
    """Add the ``modes`` command to ``app``."""

    @app.command("modes")
    @handle_errors
    def modes_cmd(
        model: ModelOption = "prototype3",
        config: ConfigOption = None,
        joints: JointsOption = None,
        pose: PoseOption = None,
        frame: FrameOption = None,
        set_: SetOption = None,
        modes: Annotated[int, typer.Option("--modes", help="Number of flexible modes.")] = 10,
        json_out: JsonOption = False,
    ) -> None:
        """Natural frequencies, damping, dominant part and direction of each mode.

        Thesis ch. 3.2-3.3 (whole-machine FE modes, Figs 3.11, 3.15).
        """
        from flexpkm._validation import check_int
        from flexpkm.analysis.modal import modal_analysis

        n = check_int("--modes", modes, lo=1, hi=500)
        console = Console(stderr=True)
        with console.status("assembling and solving"):
            fe, head = build_fe(model, set_, config, joints, pose, frame)
            res = modal_analysis(fe, n)
        if json_out:
            print_json({**head, **res.to_dict(), "n_dof": fe.n_dof})
            return
        title = head.get("frame") or f"{head['model']} {head['configuration']['name']}"
        table = Table(title=f"modes of {title} ({fe.n_dof} dof, {res.rigid_modes} rigid)")
        for col in ("mode", "freq [Hz]", "zeta", "dominant part", "strain share", "direction"):
            table.add_column(col, justify="right")
        groups = res.groups
        for k in range(res.n_modes):
            g = res.dominant_group[k]
            share = float(res.strain_energy[groups.index(g), k]) if g in groups else 0.0
            d = res.dominant_direction[k]
            dshare = float(res.direction["xyz".index(d), k])
            table.add_row(
                str(k + 1),
                f"{res.freq_hz[k]:.2f}",
                f"{res.zeta[k]:.3f}",
                g,
                f"{100 * share:.0f} %",
                f"{d} ({100 * dshare:.0f} %)",
            )
        Console().print(table)
