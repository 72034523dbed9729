"""The ``flexpkm`` command line: a thin shell over the library.

Each command lives in a module of :mod:`flexpkm._cli` that defines ``register(app)``;
they are discovered here, so adding a command never edits this file.  A flexpkm error
becomes one line on stderr and exit status 2; a traceback is a bug.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

import typer

from flexpkm._cli._output import print_json_error
from flexpkm.errors import FlexpkmError

app = typer.Typer(
    name="flexpkm",
    help="Structural dynamics, dynamic stiffness and vibration control of PKMs with "
    "flexible links.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    # Plain help text: rich markup would eat every "[deg]", "[m]" and "[default: ...]"
    # and turn ":a:" of "linspace:a:b:n" into an emoji.
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        from flexpkm import __version__

        typer.echo(f"flexpkm {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", help="Print the version and exit.", callback=_version, is_eager=True
    ),
) -> None:
    """Structural dynamics, dynamic stiffness and vibration control of PKMs with flexible
    links (SI units; Hz only where an option says so)."""


def _register_all() -> None:
    import flexpkm._cli as pkg

    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"flexpkm._cli.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(app)


_register_all()


def _usage_line(exc: typer.TyperException) -> str:
    """One-line form of a command-line usage error (bad option value, unknown option...)."""
    ctx = getattr(exc, "ctx", None)
    path = getattr(ctx, "command_path", None) or "flexpkm"
    fmt = getattr(exc, "format_message", None)
    msg = fmt() if callable(fmt) else str(exc)
    msg = " ".join(str(msg).split())
    return f"error: {path}: {msg} (see '{path} --help')"


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``flexpkm`` console script.

    Every failure caused by the input — a flexpkm error raised by a command, or a usage
    error found while parsing the command line (an option value of the wrong type, an
    unknown option, a missing argument) — becomes one line on stderr and exit status 2.
    """
    args = sys.argv[1:] if argv is None else list(argv)
    try:
        rv = app(args=args, prog_name="flexpkm", standalone_mode=False)
    except FlexpkmError as exc:
        if "--json" in args:
            print_json_error(str(exc))
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)
    except typer.Abort:
        typer.echo("error: aborted", err=True)
        sys.exit(1)
    except typer.TyperException as exc:
        ctx = getattr(exc, "ctx", None)
        if type(exc).__name__ == "NoArgsIsHelpError" and ctx is not None:
            # a bare group (``flexpkm``, ``flexpkm model``): its help, as before
            typer.echo(ctx.get_help(), err=True)
            sys.exit(2)
        line = _usage_line(exc)
        if "--json" in args:
            print_json_error(line.removeprefix("error: "))
        typer.echo(line, err=True)
        sys.exit(int(getattr(exc, "exit_code", 2)))
    # non-standalone mode returns the exit code of typer.Exit, else the command's value
    sys.exit(rv if isinstance(rv, int) and not isinstance(rv, bool) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
