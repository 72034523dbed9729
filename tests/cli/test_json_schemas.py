"""The ``--json`` of every command validates against its documented schema
(``docs/schemas/``, issue 15 item 7); every document is one object with ``schema_version``
first, no infinity and no NaN; every command has a schema; ``--json`` errors are JSON too."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from tests.cli.test_help import COMMANDS
from tests.cli_helpers import run_cli
from tests.reference import json_schemas as js

CASES = [(cmd, args) for cmd, samples in js.SAMPLES.items() for args in samples]


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The files the samples read (a virtual hammer test, its fit, a sweep store, ...)."""
    return js.setup(tmp_path_factory.mktemp("json_samples"))


def _strings(doc: Any) -> list[str]:
    if isinstance(doc, dict):
        return [s for v in doc.values() for s in _strings(v)]
    if isinstance(doc, list):
        return [s for v in doc for s in _strings(v)]
    return [doc] if isinstance(doc, str) else []


@pytest.mark.parametrize(("command", "args"), CASES, ids=[" ".join(a) for _, a in CASES])
def test_output_validates_against_its_schema(command: str, args: list[str], files: Path) -> None:
    args = [a.replace("{tmp}", str(files)) for a in args]
    res = run_cli(*args, "--json")
    assert res.exit_code == 0, res.stderr
    assert "Infinity" not in res.stdout and "NaN" not in res.stdout
    data = json.loads(res.stdout)
    assert isinstance(data, dict) and next(iter(data)) == "schema_version"
    schema = json.loads(js.path_of(command).read_text(encoding="utf-8"))
    jsonschema.validate(data, schema)
    # null, never a string, for a value JSON cannot hold
    assert not {"inf", "-inf", "nan", "Infinity"} & {s.strip().lower() for s in _strings(data)}
    if command not in js.MIRRORS:
        missing = js.keys_without_unit(data, command=command)
        assert not missing, f"numbers without a unit in their key: {sorted(missing)}"


def test_every_command_has_a_schema_and_samples() -> None:
    missing = [" ".join(p) for p, _ in COMMANDS if " ".join(p) not in js.SAMPLES]
    assert not missing, f"commands without JSON samples/schema: {missing}"
    for command in js.SAMPLES:
        assert js.path_of(command).is_file(), command


def test_schema_rejects_a_changed_layout() -> None:
    schema = json.loads(js.path_of("modes").read_text(encoding="utf-8"))
    data = json.loads(run_cli("modes", "--model", "mmt", "--modes", "2", "--json").stdout)
    jsonschema.validate(data, schema)
    data.pop("natural_freq_hz")
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, schema)


def test_errors_are_json_with_json() -> None:
    res = run_cli("modes", "--model", "nope", "--json")
    assert res.exit_code == 2
    doc = json.loads(res.stdout)
    assert doc["schema_version"] == 1 and "nope" in doc["error"]
    assert res.stderr.startswith("error:") and len(res.stderr.strip().splitlines()) == 1
    bad = run_cli("frf", "--n-freq", "abc", "--json")  # a usage error found by the parser
    assert bad.exit_code == 2 and "error" in json.loads(bad.stdout)


def test_unit_suffixes() -> None:
    assert js.unit_of("freq_hz") == "Hz" and js.unit_of("min_dynamic_stiffness_N_per_m") == "N/m"
    assert js.unit_of("receptance_abs_m_per_N") == "m/N" and js.unit_of("zeta") is None
    assert js.unit_of("min_depth_at_rpm") == "rev/min" and js.is_dimensionless("n_modes")


def test_a_number_without_a_unit_is_found() -> None:
    doc = {"schema_version": 1, "a": {"freq_hz": [1.0]}, "b": [{"stiffness": 2.0}]}
    assert js.keys_without_unit(doc) == {"b.stiffness"}


def test_docs_list_every_schema_and_every_unitless_key() -> None:
    doc = (js.OUT.parent / "json.md").read_text(encoding="utf-8")
    for command in js.SAMPLES:
        assert f"`{command}`" in doc and js.path_of(command).name in doc, command
    for key in (*js.DIMENSIONLESS_KEYS, *js.DIMENSIONLESS_SUFFIXES, *js.MODEL_PARAMETER_KEYS):
        assert f"`{key}`" in doc, key
    for suffix in js.UNITS:
        assert f"`{suffix}`" in doc, suffix
    for command, keys in js.KEYS_WITH_DOCUMENTED_UNIT.items():
        for key in keys:
            assert f"`{key}`" in doc, (command, key)


def test_stored_outputs_have_a_unit_in_every_key() -> None:
    """The stored ``--json`` of every README example (``tests/reference/cli_snapshot``, which
    ``tests/test_cli_snapshot.py`` compares with the live output) covers options the samples
    do not (``control --plant pkm-link``, ``--scheme all``, ``smartlink --sweep`` of a PZT):
    no number there without a unit either."""
    from tests.reference import cli_snapshot as cs

    for path in sorted(cs.HERE.glob("*.json.gz")):
        stored = cs.load(path.name.removesuffix(".json.gz"))
        assert isinstance(stored, dict)
        args = stored["args"]
        command = next((c for c in (" ".join(args[:2]), args[0]) if c in js.SAMPLES), args[0])
        if command in js.MIRRORS:
            continue
        missing = js.keys_without_unit(stored["output"], command=command)
        assert not missing, f"{path.name}: numbers without a unit in their key: {sorted(missing)}"
