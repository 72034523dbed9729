"""Every CLI example of the README and every ``e.g.`` value of an option's ``--help`` runs
exactly as printed (issue 15 items 1 and 6: an example that fails is the first thing a new
user hits)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from tests.cli.test_help import COMMANDS
from tests.cli_helpers import run_cli

README = Path(__file__).parents[2] / "README.md"

#: Examples not run here, and why (each must still appear in the README).
SKIP = {
    "flexpkm report": "the full report takes minutes; tests/report builds it quick",
    "flexpkm sweep show/plot": "names two commands; tests/sweep runs both",
    "flexpkm model show NAME|FILE --json": "a usage pattern, not a command",
    "flexpkm sweep surrogate --from-sweep xy.zarr --out em.npz": (
        "reads the store of the sweep example; tests/sweep/test_training.py runs it"
    ),
    "flexpkm sweep path --path tool.csv --surrogate em.npz": (
        "reads the emulator above and a tool path; tests/cli/test_redundancy.py runs path"
    ),
}


def readme_examples() -> list[str]:
    """``flexpkm ...`` lines of the README's sh blocks and inline code, as printed."""
    text = README.read_text(encoding="utf-8")
    found: list[str] = []
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S):
        for line in block.splitlines():
            line = line.split("  #")[0].strip()
            if line.startswith("flexpkm "):
                found.append(line)
    for code in re.findall(r"`(flexpkm [^`]+)`", text):
        found.append(code.replace("\\|", "|").strip())
    return list(dict.fromkeys(found))


EXAMPLES = readme_examples()


def test_the_readme_has_examples_and_the_skips_exist() -> None:
    assert len(EXAMPLES) >= 10
    assert set(SKIP) <= set(EXAMPLES), set(SKIP) - set(EXAMPLES)


@pytest.mark.parametrize("line", [e for e in EXAMPLES if e not in SKIP])
def test_readme_example_runs_as_printed(
    line: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # relative files (--plot x.png, --out out/, examples/...) resolve from the checkout
    monkeypatch.chdir(README.parent)
    argv = shlex.split(line)[1:]
    argv = [_into(tmp_path, a) for a in argv]
    res = run_cli(*argv)
    assert res.exit_code == 0, f"{line}\n{res.stderr}"
    assert "Traceback" not in res.stderr


def _into(tmp: Path, arg: str) -> str:
    """An output file of an example goes to ``tmp`` (the checkout stays clean)."""
    if re.fullmatch(r"[\w.-]+\.(png|pdf|svg|uff|zarr|toml)", arg) and not Path(arg).exists():
        return str(tmp / arg)
    if arg.endswith("/") and not Path(arg).exists():
        return str(tmp / arg)
    return arg


def help_examples() -> list[tuple[str, str, str]]:
    """``(command, option, value)`` of every ``e.g. VALUE`` in an option's help that names
    a whole value (``KEY=VALUES`` or a range ``kind:a:b:n``)."""
    out = []
    for path, cmd in COMMANDS:
        if any(getattr(p, "required", False) for p in cmd.params):
            continue  # needs a file argument: tests/ema and tests/sweep run those
        for param in cmd.params:
            helptext = " ".join((getattr(param, "help", None) or "").split())
            pattern = r"e\.g\. ([\w.]+=[\w.:]+|(?:lin|log)space:[\w.:\-]+)"
            for value in re.findall(pattern, helptext):
                out.append((" ".join(path), param.opts[0], value.rstrip(".")))
    return out


HELP_EXAMPLES = help_examples()


def test_help_examples_are_found() -> None:
    assert ("smartlink", "--sweep", "pzt.3.center=linspace:0.125:0.14:4") in HELP_EXAMPLES


@pytest.mark.parametrize(("command", "option", "value"), HELP_EXAMPLES)
def test_help_example_runs(command: str, option: str, value: str) -> None:
    res = run_cli(*command.split(), option, value, "--json")
    assert res.exit_code == 0, f"flexpkm {command} {option} {value}: {res.stderr}"
