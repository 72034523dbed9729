"""Every ``--help`` keeps its units, defaults and formats (issue 15 item 2).

The help is rendered by click in plain mode (``rich_markup_mode=None`` in ``flexpkm.cli``):
rich markup ate every ``[deg]``, ``[m]`` and ``[default: ...]`` and turned the ``:a:`` of
``linspace:a:b:n`` into an emoji.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

import pytest
import typer

from flexpkm.cli import app

# typer vendors its own click: the objects are duck-typed here (commands, params, opts)
ROOT = typer.main.get_command(app)


def _commands(cmd: Any = ROOT, path: tuple[str, ...] = ()) -> Iterator[tuple[tuple[str, ...], Any]]:
    if hasattr(cmd, "commands"):
        for name, sub in sorted(cmd.commands.items()):
            yield from _commands(sub, (*path, name))
    else:
        yield path, cmd


def _is_option(param: Any) -> bool:
    return type(param).__name__ in ("Option", "TyperOption")


def _is_float(param: Any) -> bool:
    return "float" in str(param.bare_type())


COMMANDS = list(_commands())


def _help(path: tuple[str, ...], cmd: Any) -> str:
    ctx = cmd.context_class(cmd, info_name=" ".join(("flexpkm", *path)))
    return " ".join(cmd.get_help(ctx).split())


def test_there_are_commands() -> None:
    names = {" ".join(p) for p, _ in COMMANDS}
    assert {"shapes", "modes", "frf", "smartlink", "control", "model show"} <= names


@pytest.mark.parametrize(("path", "cmd"), COMMANDS, ids=[" ".join(p) for p, _ in COMMANDS])
def test_help_keeps_units_defaults_and_formats(path: tuple[str, ...], cmd: Any) -> None:
    text = _help(path, cmd)
    assert "\\[" not in text, "an escaped bracket shows its backslash"
    for param in cmd.params:
        if not _is_option(param) or param.hidden:
            continue
        declared = " ".join((param.help or "").split())
        for token in re.findall(r"\[[^\]]*\]", declared):
            assert token in text, f"{param.opts[0]}: {token!r} lost from --help"
        for fmt in re.findall(r"\b\w+:\w+:\w+:\w+\b", declared):  # e.g. linspace:a:b:n
            assert fmt in text, f"{param.opts[0]}: {fmt!r} lost from --help"
        default = param.default
        shown = param.show_default
        if (
            shown is not False
            and default is not None
            and default is not False
            and not isinstance(default, (list, tuple))
            and not callable(default)
            and param.opts[0] not in ("--help",)
        ):
            assert f"{param.opts[0]}" in text
            # click writes "[default: X]" (or the option documents its default itself)
            assert "[default:" in text or "default" in declared.lower(), (
                f"{param.opts[0]}: its default {default!r} is not shown"
            )


@pytest.mark.parametrize(("path", "cmd"), COMMANDS, ids=[" ".join(p) for p, _ in COMMANDS])
def test_numeric_options_state_their_unit(path: tuple[str, ...], cmd: Any) -> None:
    """A float option names its unit in brackets ("[Hz]", "[m]", "[-]" for a ratio)."""
    for param in cmd.params:
        if _is_option(param) and _is_float(param):
            declared = param.help or ""
            assert re.search(r"\[[^\]]+\]", declared), (
                f"flexpkm {' '.join(path)} {param.opts[0]}: no [unit] in its help {declared!r}"
            )


def test_version() -> None:
    from flexpkm import __version__
    from tests.cli_helpers import run_cli

    res = run_cli("--version")
    assert res.exit_code == 0 and res.stdout.strip() == f"flexpkm {__version__}"
