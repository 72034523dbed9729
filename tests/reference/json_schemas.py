"""Write ``docs/schemas/<command>.json``: the JSON Schema of every command's ``--json``.

Each schema is inferred from the outputs of the sample invocations below (properties and
their types; a key is required when every sample has it; a list's items merged over all
its entries) and annotated from the naming rule of the JSON documents: the unit is the
key's suffix (``_hz`` [Hz], ``_m`` [m], ``_deg`` [deg], ...), a key without a unit suffix
is dimensionless or a label.  ``tests/cli/test_json_schemas.py`` validates the commands'
outputs against the committed schemas, so a change of layout must come with its schema.

Run from the repository root after a deliberate change of a command's JSON::

    .venv/bin/python -m tests.reference.json_schemas [COMMAND ...]
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

OUT = Path(__file__).parents[2] / "docs" / "schemas"

#: command path -> sample argument lists (each run with --json).
SAMPLES: dict[str, list[list[str]]] = {
    "shapes": [
        ["shapes", "--shape", "fixed-mass", "--mass-ratio", "1", "--modes", "2"],
        ["shapes", "--shape", "all", "--mass-ratio", "0.01,1", "--rotary-inertia-ratio", "0.01"],
    ],
    "modes": [
        ["modes", "--model", "mmt", "--modes", "3"],
        ["modes", "--frame", "portal_frame", "--modes", "2"],
    ],
    "frf": [
        ["frf", "--model", "prototype2", "--config", "BB", "--n-freq", "20"],
        ["frf", "--model", "mmt", "--method", "direct", "--n-freq", "10", "--rotations"],
    ],
    "model list": [["model", "list"]],
    "model show": [["model", "show", "mmt"], ["model", "show", "smartlink"]],
}

UNITS = {
    "_hz": "Hz",
    "_rad_s": "rad/s",
    "_m": "m",
    "_mm": "mm",
    "_deg": "deg",
    "_rad": "rad",
    "_s": "s",
    "_kg": "kg",
    "_N": "N",
    "_N_per_m": "N/m",
    "_N_m_per_rad": "N m/rad",
    "_m_per_N": "m/N",
    "_rad_per_N_m": "rad/(N m)",
    "_m_per_N_m": "m/(N m)",
    "_N_m2": "N m^2",
    "_rad2_per_s2": "rad^2/s^2",
    "_db": "dB",
    "_v": "V",
    "_us": "us",
    "_ns": "ns",
}


def unit_of(key: str) -> str | None:
    """The unit a key's suffix names (longest match), or None."""
    best = None
    for suffix, unit in UNITS.items():
        if key.endswith(suffix) and (best is None or len(suffix) > len(best[0])):
            best = (suffix, unit)
    return None if best is None else best[1]


def _type(x: Any) -> str:
    if x is None:
        return "null"
    if isinstance(x, bool):
        return "boolean"
    if isinstance(x, int):
        return "integer"
    if isinstance(x, float):
        return "number"
    if isinstance(x, str):
        return "string"
    if isinstance(x, list):
        return "array"
    return "object"


def infer(samples: list[Any], key: str = "") -> dict[str, Any]:
    """A schema every sample satisfies."""
    types = {_type(s) for s in samples}
    if "integer" in types and "number" in types:
        types.discard("integer")
    out: dict[str, Any] = {}
    unit = unit_of(key)
    if unit:
        out["description"] = f"[{unit}]"
    objects = [s for s in samples if isinstance(s, dict)]
    arrays = [s for s in samples if isinstance(s, list)]
    if objects:
        keys = sorted({k for o in objects for k in o})
        # a mapping keyed by data (directions, names) rather than a record: many keys of
        # one shape -- described by additionalProperties
        out["properties"] = {k: infer([o[k] for o in objects if k in o], k) for k in keys}
        out["required"] = [k for k in keys if all(k in o for o in objects)]
    if arrays:
        items = [v for a in arrays for v in a]
        if items:
            out["items"] = infer(items, key)
    out["type"] = sorted(types) if len(types) > 1 else types.pop()
    return out


def schema_for(command: str, outputs: list[dict[str, Any]]) -> dict[str, Any]:
    """The document schema of ``command`` from its sample outputs."""
    body = infer(outputs)
    body["properties"]["schema_version"] = {"const": 1}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": f"https://flexpkm.example/schemas/{command.replace(' ', '_')}.json",
        "title": f"flexpkm {command} --json",
        "description": (
            "Units are in the key names (see docs/json.md); null stands for a value JSON "
            "cannot hold (an infinite gain range end, an unbounded depth)."
        ),
        **body,
    }


def run(args: list[str]) -> dict[str, Any]:
    """``flexpkm ARGS --json`` in-process."""
    from tests.cli_helpers import run_cli

    res = run_cli(*args, "--json")
    if res.exit_code != 0:
        raise RuntimeError(f"flexpkm {' '.join(args)}: exit {res.exit_code}: {res.stderr}")
    data = json.loads(res.stdout)
    if not isinstance(data, dict):
        raise RuntimeError(f"flexpkm {' '.join(args)} printed a {type(data).__name__}")
    return data


def path_of(command: str) -> Path:
    """The schema file of a command path (``"model show"`` -> ``model_show.json``)."""
    return OUT / f"{command.replace(' ', '_')}.json"


def main() -> int:
    only = set(sys.argv[1:])
    OUT.mkdir(parents=True, exist_ok=True)
    for command, samples in SAMPLES.items():
        if only and command not in only:
            continue
        schema = schema_for(command, [run(a) for a in samples])
        path_of(command).write_text(json.dumps(schema, indent=1) + "\n", encoding="utf-8")
        print(command, file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
