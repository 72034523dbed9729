"""Tables stay readable piped, in a log and in a narrow terminal (issue 15 item 3): the same
command prints the same numbers, whole, at 80 columns as at 400 (a too wide table becomes
``column: value`` records instead of cut cells)."""

from __future__ import annotations

import re
from collections import Counter

import pytest

from tests.cli_helpers import run_cli

NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")

#: Commands that print a table, as a user would type them (the README's examples).
TABLE_COMMANDS = [
    ("shapes", "--shape", "fixed-mass", "--mass-ratio", "0.01,1", "--modes", "4"),
    ("modes", "--model", "mmt", "--modes", "4"),
    ("frf", "--model", "prototype2", "--config", "BB", "--n-freq", "200"),
    ("model", "show", "mmt"),
    ("smartlink", "--tip-mass-scale", "1,4", "--pair", "1"),
    ("smartlink", "--modes", "6"),
    ("control", "--scheme", "standard-irc"),
    ("simulate", "--t-end", "0.005"),
    ("redundancy", "architectures"),
    ("redundancy", "roll", "--roll", "-5:5:3", "--modes", "8", "--branches", "model"),
    ("lobes", "--milling", "milling_1dof", "--rpm", "8000:20000:7"),
    ("ema", "simulate-test", "--hits", "2", "--duration", "1"),
]


BORDER = set("┏┓┗┛┡┩└┘━─┳┻╇┴┬┼╋ ")


def _numbers(text: str) -> Counter[str]:
    """The numbers a reader sees as data: table cells and record values (not the headers,
    which records repeat, nor the row labels records add), plus every other line."""
    found: Counter[str] = Counter()
    records = "-- row " in text
    for line in text.splitlines():
        if set(line) <= BORDER or "┃" in line:  # table borders and the header row
            continue
        if records and line.startswith("-- row "):
            continue
        if records and line.startswith("  ") and ": " in line:
            line = line.split(": ", 1)[1]
        found.update(NUMBER.findall(line))
    return found


@pytest.mark.parametrize("args", TABLE_COMMANDS, ids=[" ".join(a[:3]) for a in TABLE_COMMANDS])
def test_every_number_whole_at_80_columns(args: tuple[str, ...], monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("COLUMNS", "400")
    wide = run_cli(*args)
    monkeypatch.setenv("COLUMNS", "80")
    narrow = run_cli(*args)
    assert wide.exit_code == 0 and narrow.exit_code == 0, narrow.stderr
    assert "…" not in narrow.stdout, "a cell was cut"
    assert _numbers(narrow.stdout) == _numbers(wide.stdout)
    assert _numbers(wide.stdout), "no number printed"
