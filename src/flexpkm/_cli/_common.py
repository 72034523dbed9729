"""Helpers shared by the CLI commands: options, JSON output, error handling, the machine.

The option types of a machine FE model (``--model``, ``--config``, ``--joints``,
``--pose``, ``--frame``, ``--set``) are declared once here; a command takes them all with
:func:`machine_options` and builds the model with :func:`machine_fe`.  This is where the
command line's degrees become the library's radians.
"""

from __future__ import annotations

import functools
import inspect
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, Any, NoReturn, TypeVar

import typer

from flexpkm._cli._output import Progress, busy, print_json, print_json_error, print_table
from flexpkm.errors import FlexpkmError, InputError

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.fem import FEModel

F = TypeVar("F", bound=Callable[..., Any])

SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a model value: dotted.key=value (repeatable)."),
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print machine-readable JSON.")]
PlotOption = Annotated[
    str | None, typer.Option("--plot", help="Write a figure to FILE (.png, .pdf, .svg).")
]


def _model_option(default: str) -> Any:
    return Annotated[
        str | None,
        typer.Option(
            "--model",
            help="Embedded PKM model (mmt, prototype2, prototype3, ...) or TOML file "
            f"[default: {default}].",
        ),
    ]


ModelOption = _model_option("prototype3")
ConfigOption = Annotated[
    str | None,
    typer.Option("--config", help="Named configuration (e.g. Home, AA); default the first."),
]
JointsOption = Annotated[
    str | None,
    typer.Option(
        "--joints",
        help="Actuated joints theta1 [deg],q1 [m],theta2,q2,... instead of --config.",
    ),
]
PoseOption = Annotated[
    str | None,
    typer.Option(
        "--pose",
        help="Tool-tip pose x,y,z [m],a,b,c [deg] instead of --config (c = roll about the "
        "tool axis, explicit; 3 values x,y,z for a 3-axis machine).",
    ),
]
FrameOption = Annotated[
    str | None, typer.Option("--frame", help="A plain frame model file (kind = 'frame').")
]


def handle_errors(func: F) -> F:
    """Turn flexpkm errors and file-system errors into one stderr line and exit status 2.

    ``OSError`` covers the paths a user gives (``--plot``, ``--export``, ``--out``): an
    unwritable or invalid path is bad input, not a bug, so it gets no traceback either.
    """

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            check_output_parents(kwargs)
            return func(*args, **kwargs)
        except FlexpkmError as exc:
            fail(str(exc), json_out=bool(kwargs.get("json_out")))
        except BrokenPipeError:
            # the reader went away (``| head``): stop quietly, as Unix tools do
            import os

            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            raise typer.Exit(code=141) from None
        except OSError as exc:
            where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
            fail(
                f"cannot access{where}: {exc.strerror or exc}",
                json_out=bool(kwargs.get("json_out")),
            )

    return wrapper  # type: ignore[return-value]


#: The options that name a file or directory a command writes (parameter -> option).
OUTPUT_OPTIONS = {
    "plot": "--plot",
    "out": "--out",
    "export": "--export",
    "shapes_out": "--shapes-out",
}


def check_output_parents(kwargs: dict[str, Any]) -> None:
    """Refuse an output path whose directory does not exist: ``--plot typo/dir/x.png``
    must not create ``typo/dir`` (a command creates at most the last component, e.g. the
    directory ``--export out/`` names)."""
    from pathlib import Path

    for name, option in OUTPUT_OPTIONS.items():
        value = kwargs.get(name)
        if value is None or value == "" or isinstance(value, bool):
            continue
        parent = Path(str(value)).expanduser().parent
        if parent.exists() and not parent.is_dir():
            raise InputError(f"{option}: {str(parent)!r} is not a directory, got {str(value)!r}")
        if not parent.is_dir():
            raise InputError(
                f"{option}: directory {str(parent)!r} does not exist (create it first), "
                f"got {str(value)!r}"
            )


def fail(message: str, *, json_out: bool = False) -> NoReturn:
    """Exit 2 with ``error: message`` on stderr (and the JSON error object with --json)."""
    if json_out:
        print_json_error(message)
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code=2)


#: Most values a ``logspace:``/``linspace:`` option may ask for (a typo such as
#: ``linspace:1:2:100000000`` would otherwise exhaust the memory of a shared machine).
MAX_LIST_LENGTH = 100_000


def parse_float_list(name: str, text: str, *, ranges: bool = True) -> list[float]:
    """Parse ``"1,4"`` or ``"0.5"`` into floats; ``logspace:a:b:n`` and ``linspace:a:b:n``
    too unless ``ranges`` is False (a pose, joint values: a comma list only).

    Empty items (``"1,,2"``) are rejected; a range has 1 … :data:`MAX_LIST_LENGTH` points.
    """
    import numpy as np

    text = text.strip()
    try:
        if ranges and text.startswith(("logspace:", "linspace:")):
            kind, a, b, n = text.split(":")
            lo, hi, count = float(a), float(b), int(n)
            if count < 1:
                raise ValueError
            if count > MAX_LIST_LENGTH:
                raise InputError(
                    f"{name}: at most {MAX_LIST_LENGTH} points, got {count} in {text!r}"
                )
            if kind == "logspace":
                if lo <= 0 or hi <= 0:
                    raise InputError(f"{name}: logspace bounds must be > 0, got {text!r}")
                return [float(v) for v in np.logspace(np.log10(lo), np.log10(hi), count)]
            return [float(v) for v in np.linspace(lo, hi, count)]
        items = text.split(",")
        if len(items) > 1 and any(not v.strip() for v in items):
            raise InputError(f"{name}: empty item in the comma list {text!r}")
        values = [float(v) for v in items if v.strip()]
    except InputError:
        raise
    except ValueError:
        if not ranges:
            raise InputError(f"{name} expects comma-separated numbers, got {text!r}") from None
        raise InputError(
            f"{name} expects a number, a comma list or logspace:a:b:n / linspace:a:b:n, "
            f"got {text!r}"
        ) from None
    if not values:
        raise InputError(f"{name} expects at least one value, got {text!r}")
    if any(v != v or v in (float("inf"), float("-inf")) for v in values):
        raise InputError(f"{name} values must be finite, got {text!r}")
    return values


@dataclass(frozen=True)
class MachineArgs:
    """The machine options of a command, as typed on the command line.

    Attributes
    ----------
    model : str or None
        PKM model name or file (``--model``; None: the default, prototype3).
    config, joints, pose : str or None
        ``--config`` name; ``--joints`` ``theta1 [deg],q1 [m],...``; ``--pose``
        ``x,y,z [m],a,b,c [deg]`` (or ``x,y,z``).
    frame : str or None
        A plain frame model instead of the PKM (``--frame``).
    set_ : list of str or None
        ``--set dotted.key=value`` overrides of the model.
    """

    model: str | None
    config: str | None
    joints: str | None
    pose: str | None
    frame: str | None
    set_: list[str] | None
    default_model: str = "prototype3"
    """The PKM model when ``--model`` is not given (the command's own default)."""

    @property
    def model_name(self) -> str:
        """``--model``, or the command's default model."""
        return self.default_model if self.model is None else self.model


def _machine_parameters(default_model: str) -> tuple[inspect.Parameter, ...]:
    return tuple(
        inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=default, annotation=kind)
        for name, kind, default in (
            ("model", _model_option(default_model), None),
            ("config", ConfigOption, None),
            ("joints", JointsOption, None),
            ("pose", PoseOption, None),
            ("frame", FrameOption, None),
            ("set_", SetOption, None),
        )
    )


def machine_options_for(default_model: str) -> Callable[[F], F]:
    """:func:`machine_options` with another default ``--model`` (e.g. ``"mmt"``)."""

    def decorate(command: F) -> F:
        params0 = _machine_parameters(default_model)
        own = [
            p.replace(kind=inspect.Parameter.KEYWORD_ONLY)
            for p in inspect.signature(command, eval_str=True).parameters.values()
            if p.name != "machine"
        ]
        names = [p.name for p in params0]

        @functools.wraps(command)
        def wrapper(**kwargs: Any) -> Any:
            values = {name: kwargs.pop(name) for name in names}
            machine = MachineArgs(**values, default_model=default_model)
            return command(machine=machine, **kwargs)

        params = [*params0, *own]
        wrapper.__signature__ = inspect.Signature(params)  # type: ignore[attr-defined]
        wrapper.__annotations__ = {p.name: p.annotation for p in params}
        return wrapper  # type: ignore[return-value]

    return decorate


def machine_options(command: F) -> F:
    """Give ``command`` the machine options; it receives them as ``machine: MachineArgs``.

    The options are added in front of the command's own (the order ``--help`` lists).
    Apply it below :func:`handle_errors`.  The default ``--model`` is prototype3
    (:func:`machine_options_for` sets another).
    """
    return machine_options_for("prototype3")(command)


def machine_pose(mdl: Any, text: str) -> list[float]:
    """``--pose`` of model ``mdl`` in SI: 3 values ``x,y,z [m]`` for a 3-axis machine (or
    6), else 6 ``x,y,z [m],a,b,c [deg]``; a wrong count names what the model takes."""
    from flexpkm.kinematics import machine_from_model

    values = parse_float_list("--pose", text, ranges=False)
    three_axis = tuple(machine_from_model(mdl).independent) == ("x", "y", "z")
    if three_axis and len(values) not in (3, 6):
        raise InputError(
            f"--pose: model {mdl.name!r} (3-axis) takes 3 values x,y,z [m] (or 6 with "
            f"a,b,c [deg]), got {len(values)}"
        )
    if not three_axis and len(values) != 6:
        raise InputError(
            f"--pose: model {mdl.name!r} takes 6 values x,y,z [m],a,b,c [deg], got {len(values)}"
        )
    # the kinematics' own bounds (kinematics.MAX_POSE_COORDINATE) in the option's units
    for name, v in zip("xyz", values[:3], strict=False):
        if abs(v) > 1000.0:
            raise InputError(f"--pose: {name} must lie within -1000..1000 m, got {v:g}")
    for name, v in zip("abc", values[3:], strict=False):
        if abs(v) > 360.0:
            raise InputError(f"--pose: {name} must lie within -360..360 deg (one turn), got {v:g}")
    return pose_to_si(values)


def machine_joints(mdl: Any, text: str) -> list[float]:
    """``--joints`` of model ``mdl`` in SI (``theta_i [deg], q_i [m]`` pairs); a wrong
    count names what the model takes."""
    from flexpkm.kinematics import machine_from_model

    values = parse_float_list("--joints", text, ranges=False)
    names = machine_from_model(mdl).actuated_names
    if len(values) != len(names):
        raise InputError(
            f"--joints: model {mdl.name!r} takes {len(names)} values "
            f"{','.join(names)} (theta [deg], q [m]), got {len(values)}"
        )
    return joints_to_si(values)


def joints_to_si(values: list[float]) -> list[float]:
    """``--joints`` values ``theta1 [deg], q1 [m], theta2, q2, ...`` → ``[rad, m, ...]``."""
    import numpy as np

    v = np.array(values, dtype=float)
    v[0::2] = np.deg2rad(v[0::2])
    return [float(x) for x in v]


def pose_to_si(values: list[float]) -> list[float]:
    """``--pose`` values ``x, y, z [m]`` or ``x, y, z [m], a, b, c [deg]`` → SI."""
    if len(values) == 3:  # a tool position: the library holds the home orientation
        return list(values)
    from flexpkm.kinematics import pose_from_degrees

    return [float(x) for x in pose_from_degrees(values)]


#: Condition number of the active-joint Jacobian above which a configuration is reported
#: as close to a singularity (the embedded configurations lie between 2e2 and 3e3; the
#: kinematics refuses 1e9).
NEAR_SINGULAR_CONDITION = 1.0e5


def machine_fe(machine: MachineArgs) -> tuple[FEModel, dict[str, Any]]:
    """Assemble the FE model the machine options describe; return it and a JSON header.

    ``--frame`` assembles a plain frame model; otherwise the PKM model in the
    configuration given by name, joints or pose (:func:`flexpkm.fem.pkm.machine_frame`),
    with the command line's degrees converted to radians.  The header's
    ``configuration`` carries the condition number of the active-joint Jacobian, and a
    configuration close to a singularity is reported on stderr.

    References
    ----------
    Thesis ch. 3.2 (configuration-dependent FE models of the prototypes); ch. 2.2.1
    (Jacobians).
    """
    from flexpkm.fem import assemble
    from flexpkm.models import load_model

    overrides = machine.set_ or ()
    if machine.frame is not None:
        given = [
            opt
            for opt, v in (
                ("--model", machine.model),
                ("--config", machine.config),
                ("--joints", machine.joints),
                ("--pose", machine.pose),
            )
            if v is not None
        ]
        if given:
            raise InputError(f"--frame takes no {', '.join(given)} (a frame is not a PKM)")
        from flexpkm.fem.from_model import frame_from_model

        fm = load_model(machine.frame, overrides, kind="frame")
        return assemble(frame_from_model(fm)), {"frame": fm.name}
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.kinematics import jacobians, machine_from_model

    mdl = load_model(machine.model_name, overrides, kind="pkm")
    joints = pose = None
    if machine.joints is not None:
        joints = machine_joints(mdl, machine.joints)
    if machine.pose is not None:
        pose = machine_pose(mdl, machine.pose)
    mf = machine_frame(mdl, machine.config, joints=joints, pose=pose)
    cfg = mf.configuration
    cond = jacobians(
        machine_from_model(mdl, revolute_radii=cfg.revolute_radii), cfg.state
    ).active_condition
    if cond > NEAR_SINGULAR_CONDITION:
        warn(
            f"configuration {cfg.name!r} is close to a singularity: the active-joint Jacobian "
            f"has condition number {cond:.3g} (> {NEAR_SINGULAR_CONDITION:g}); expect very "
            "low, mechanism-like modes"
        )
    head = {"model": mdl.name, "configuration": {**cfg.to_dict(), "jacobian_condition": cond}}
    return assemble(mf.frame), head


def warn(message: str) -> None:
    """One ``warning: ...`` line on stderr (also with ``--json``: stdout stays JSON)."""
    typer.echo(f"warning: {message}", err=True)


__all__ = [
    "ConfigOption",
    "FlexpkmError",
    "FrameOption",
    "JointsOption",
    "JsonOption",
    "MachineArgs",
    "ModelOption",
    "PlotOption",
    "PoseOption",
    "Progress",
    "SetOption",
    "busy",
    "fail",
    "handle_errors",
    "joints_to_si",
    "machine_fe",
    "machine_joints",
    "machine_options",
    "machine_options_for",
    "machine_pose",
    "parse_float_list",
    "pose_to_si",
    "print_json",
    "print_json_error",
    "print_table",
    "warn",
]
