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

from flexpkm.errors import FlexpkmError

app = typer.Typer(
    name="flexpkm",
    help="Structural dynamics, dynamic stiffness and vibration control of PKMs with "
    "flexible links.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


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


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``flexpkm`` console script."""
    try:
        app(args=argv, prog_name="flexpkm", standalone_mode=True)
    except FlexpkmError as exc:
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)


if __name__ == "__main__":  # pragma: no cover
    main()
