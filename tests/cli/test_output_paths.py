"""An output path in a directory that does not exist is refused by its option, and nothing
is created (issue 15 item 6: ``--plot typo/dir/x.png`` used to create ``typo/dir``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexpkm._cli._common import OUTPUT_OPTIONS
from tests.cli.test_help import COMMANDS
from tests.cli_helpers import run_cli

CASES = [
    ("shapes", "--plot", "typo/dir/x.png"),
    ("frf", "--plot", "typo/dir/x.png"),
    ("smartlink", "--plot", "typo/dir/x.png"),
    ("lobes", "--plot", "typo/dir/x.png"),
    ("report", "--out", "typo/dir"),
    ("ema simulate-test", "--out", "typo/dir/x.uff"),
    ("control", "--export", "typo/dir/"),
    ("sweep run", "--out", "typo/dir/s.zarr"),
    ("redundancy surrogate", "--out", "typo/dir/em.npz"),
]


@pytest.mark.parametrize(("command", "option", "value"), CASES)
def test_missing_directory_is_refused_and_not_created(
    command: str, option: str, value: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    res = run_cli(*command.split(), option, value)
    assert res.exit_code == 2, res.stderr
    assert res.stderr.startswith(f"error: {option}: directory ") and "does not exist" in res.stderr
    assert not (tmp_path / "typo").exists()


def test_every_output_option_is_checked() -> None:
    """Every option of a command that names its output is in OUTPUT_OPTIONS."""
    outputs = {"--plot", "--out", "--export", "--shapes-out"}
    seen = {p.opts[0] for _, cmd in COMMANDS for p in cmd.params if p.opts[0] in outputs}
    assert seen <= set(OUTPUT_OPTIONS.values())
    assert seen == set(OUTPUT_OPTIONS.values())
