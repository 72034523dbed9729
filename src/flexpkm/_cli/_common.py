"""Helpers shared by the CLI commands: options, JSON output, error handling."""

from __future__ import annotations

import functools
import json
import sys
from collections.abc import Callable
from typing import Annotated, Any, TypeVar

import typer

from flexpkm._io import to_jsonable
from flexpkm.errors import FlexpkmError, InputError

F = TypeVar("F", bound=Callable[..., Any])

SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a model value: dotted.key=value (repeatable)."),
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print machine-readable JSON.")]
PlotOption = Annotated[
    str | None, typer.Option("--plot", help="Write a figure to FILE (.png, .pdf, .svg).")
]


def handle_errors(func: F) -> F:
    """Turn flexpkm errors and file-system errors into one stderr line and exit status 2.

    ``OSError`` covers the paths a user gives (``--plot``, ``--export``, ``--out``): an
    unwritable or invalid path is bad input, not a bug, so it gets no traceback either.
    """

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except FlexpkmError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(code=2) from None
        except OSError as exc:
            where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
            typer.echo(f"error: cannot access{where}: {exc.strerror or exc}", err=True)
            raise typer.Exit(code=2) from None

    return wrapper  # type: ignore[return-value]


def print_json(obj: Any) -> None:
    """Print ``obj`` as JSON on stdout (numpy values converted, NaN/inf as strings)."""

    def fix(x: Any) -> Any:
        if isinstance(x, float) and (x != x or x in (float("inf"), float("-inf"))):
            return str(x)
        if isinstance(x, dict):
            return {k: fix(v) for k, v in x.items()}
        if isinstance(x, list):
            return [fix(v) for v in x]
        return x

    sys.stdout.write(json.dumps(fix(to_jsonable(obj)), indent=2) + "\n")


#: Most values a ``logspace:``/``linspace:`` option may ask for (a typo such as
#: ``linspace:1:2:100000000`` would otherwise exhaust the memory of a shared machine).
MAX_LIST_LENGTH = 100_000


def parse_float_list(name: str, text: str) -> list[float]:
    """Parse ``"1,4"`` or ``"0.5"`` into floats; ``logspace:a:b:n`` and ``linspace:a:b:n``.

    Empty items (``"1,,2"``) are rejected; a range has 1 … :data:`MAX_LIST_LENGTH` points.
    """
    import numpy as np

    text = text.strip()
    try:
        if text.startswith(("logspace:", "linspace:")):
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
        raise InputError(
            f"{name} expects a number, a comma list or logspace:a:b:n / linspace:a:b:n, "
            f"got {text!r}"
        ) from None
    if not values:
        raise InputError(f"{name} expects at least one value, got {text!r}")
    if any(v != v or v in (float("inf"), float("-inf")) for v in values):
        raise InputError(f"{name} values must be finite, got {text!r}")
    return values


__all__ = [
    "FlexpkmError",
    "JsonOption",
    "PlotOption",
    "SetOption",
    "handle_errors",
    "parse_float_list",
    "print_json",
]
