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

#: Files the samples read, made once in a temporary directory ``{tmp}`` before them, in
#: order: ``(args, None)`` runs ``flexpkm ARGS``; ``(args, name)`` also keeps its ``--json``
#: stdout in ``{tmp}/name``; ``(None, (name, text))`` writes a file.
SETUP: list[tuple[list[str] | None, Any]] = [
    (None, ("path.csv", "x,y,z,a_deg,b_deg\n0.002,0,0.302,2,0\n0,0.002,0.302,0,2\n")),
    (
        [
            "ema", "simulate-test", "--model", "prototype3", "--config", "Home",
            "--set", "structure.servo_stiffness=2e7", "--points", "tcp,C", "--hit", "tcp:x",
            "--hit", "tcp:z", "--hits", "2", "--duration", "1", "--seed", "7",
            "--out", "{tmp}/hammer.uff", "--binary",
        ],
        None,
    ),
    (["ema", "fit", "{tmp}/hammer.uff", "--band", "20:800", "--json"], "fit.json"),
    (
        [
            "sweep", "run", "--grid", "x=-0.02:0.02:2,y=-0.02:0.02:2,z=0.3",
            "--out", "{tmp}/s.zarr", "--serial", "--modes", "6", "--n-freq", "50", "--quiet",
        ],
        None,
    ),
    (["redundancy", "surrogate", "--n", "8", "--modes", "6", "--out", "{tmp}/em.npz"], None),
    (
        [
            "sweep", "run", "--analysis", "chatter", "--grid", "x=-0.01:0.01:2,y=-0.01:0.01:2",
            "--rpm", "3000:9000:6", "--modes", "4", "--out", "{tmp}/c.zarr", "--serial", "--quiet",
        ],
        None,
    ),
]  # fmt: skip

#: command path -> sample argument lists (each run with --json, after :data:`SETUP`).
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
    "smartlink": [
        ["smartlink", "--tip-mass-scale", "1,4", "--pair", "1"],
        # -1: an infeasible value, recorded with its reason
        ["smartlink", "--tip-mass-scale", "0,1", "--sweep", "beam.thickness=0.0018,-1,0.002"],
    ],
    "report": [["report", "--quick", "--only", "s01_shapes", "--out", "{tmp}/report"]],
    "simulate": [
        [
            "simulate", "--model", "mmt", "--out-of-plane", "fixed-mass:1",
            "--in-plane", "pinned-pinned:1", "--impulse", "1e-3,0,0", "--t-end", "0.002",
            "--dt", "1e-4", "--no-gravity",
        ],
        ["simulate", "--link", "spinup", "--t-end", "2", "--dt", "0.5"],
    ],
    "redundancy roll": [
        ["redundancy", "roll", "--roll", "-5:5:3", "--modes", "6", "--branches", "model"]
    ],
    "redundancy path": [
        ["redundancy", "path", "--path", "{tmp}/path.csv", "--roll", "-10:10:3", "--modes", "6"],
        [
            "redundancy", "path", "--path", "{tmp}/path.csv", "--roll", "-10:10:3",
            "--modes", "6", "--surrogate", "{tmp}/em.npz",
        ],
    ],
    "redundancy surrogate": [
        ["redundancy", "surrogate", "--n", "8", "--modes", "6", "--out", "{tmp}/em2.npz"],
        ["redundancy", "surrogate", "--from-sweep", "{tmp}/s.zarr"],
    ],
    "sweep path": [
        [
            "sweep", "path", "--path", "{tmp}/path.csv", "--roll", "-10:10:3",
            "--modes", "6", "--surrogate", "{tmp}/em.npz",
        ],
    ],
    "sweep surrogate": [
        ["sweep", "surrogate", "--from-sweep", "{tmp}/s.zarr"],
        ["sweep", "surrogate", "--n", "8", "--modes", "6"],
    ],
    "redundancy architectures": [
        ["redundancy", "architectures", "--models", "arch_3pprs,arch_eclipse", "--modes", "6"]
    ],
    "redundancy fidelity": [["redundancy", "fidelity", "--modes", "6"]],
    "lobes": [
        ["lobes", "--milling", "milling_1dof", "--rpm", "8000:20000:7", "--method", "zoa"],
        ["lobes", "--model", "prototype3", "--config", "Home", "--rpm", "5000:6000:3",
         "--modes", "6", "--method", "zoa"],
    ],
    "ema frf": [["ema", "frf", "{tmp}/hammer.uff", "--out", "{tmp}/frf.uff"]],
    "ema fit": [["ema", "fit", "{tmp}/hammer.uff", "--band", "20:800"]],
    "ema simulate-test": [
        [
            "ema", "simulate-test", "--smartlink", "smartlink", "--pzt", "2", "--hits", "1",
            "--duration", "1", "--out", "{tmp}/chirp.uff",
        ]
    ],
    "ema update": [
        [
            "ema", "update", "{tmp}/fit.json", "--model", "prototype3", "--config", "Home",
            "--points", "tcp,C", "--identify", "structure.servo_stiffness=1e7",
            "--out", "{tmp}/updated.toml",
        ]
    ],
    "sweep run": [
        [
            "sweep", "run", "--grid", "x=-0.02:0.02:2,z=0.3", "--out", "{tmp}/s2.zarr",
            "--serial", "--modes", "6", "--n-freq", "50", "--quiet",
        ],
        [
            "sweep", "run", "--analysis", "chatter", "--grid", "x=-0.02:0.02:2",
            "--rpm", "3000:9000:6", "--modes", "4", "--out", "{tmp}/c2.zarr", "--serial",
            "--quiet",
        ],
    ],
    "sweep show": [["sweep", "show", "{tmp}/s.zarr"], ["sweep", "show", "{tmp}/c.zarr"]],
    "sweep plot": [
        ["sweep", "plot", "{tmp}/s.zarr", "--out", "{tmp}/map.png"],
        ["sweep", "plot", "{tmp}/c.zarr", "--out", "{tmp}/cmap.png"],
    ],
    "control": [
        ["control", "--scheme", "standard-irc", "--n-check", "30", "--no-rate-search"],
        [
            "control", "--plant", "table51", "--scheme", "modified-irc", "--k", "200",
            "--p", "0", "--delta", "-0.25", "--shift-gain", "0.2", "--n-check", "20",
        ],
    ],
    "rt": [["rt", "--plant", "table51", "--duration", "0.5", "--deterministic-only"]],
}  # fmt: skip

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
    "_N_per_m2": "N/m^2",
    "_db": "dB",
    "_v": "V",
    "_v_per_v": "V/V",
    "_m_rad2_per_v_s2": "m rad^2/(V s^2)",
    "_us": "us",
    "_ns": "ns",
}


#: Keys whose value is a count, a label code or a ratio (no unit by nature), exactly or by
#: suffix/prefix; ``docs/json.md`` lists them.  Every other number needs a unit suffix on
#: its key or on a key above it (``"min_dynamic_stiffness_N_per_m": {"x": ...}``).
DIMENSIONLESS_KEYS = frozenset(
    {
        "schema_version", "zeta", "rigid_modes", "mode", "node", "direction", "orders",
        "pairs", "branch", "teeth", "rank", "size", "points", "done", "infeasible",
        "beta_L", "quality", "complexity", "stability", "reconstruction_error",
        "mac_neighbour", "mac", "mac_matrix", "mac_min", "calibration", "cutting_axes",
        "jacobian_condition", "spearman", "cost_ratio", "radial_immersion", "shape",
        "variation", "correlation", "singular_values", "residual_rms", "test_mode",
        "model_mode", "updated_modes", "repeated_with", "test_zeta", "model_zeta",
        "claims", "softest_direction_agreement", "freq_error", "std_rel", "coherence_mean",
        "K", "mu", "delta_d", "order", "aa_order", "delay_samples", "controller_sections",
        "rounds", "tuned_modes", "target_modes", "pair", "steps", "deadline_misses",
        "nominal_loop_violations", "zeta_range", "tip_mass_scale_range",
        "steady_state_residual", "dc_loop_gain", "tip_mass_scales", "modes_with_sign_change",
    }
)  # fmt: skip
DIMENSIONLESS_SUFFIXES = ("_ratio", "_fraction", "_share", "_index", "_index_all", "_scale",
                          "_rel", "_count", "_rel_error", "_rel_error_median",
                          "_gain_margin", "spectral_radius")  # fmt: skip
DIMENSIONLESS_PREFIXES = ("n_", "fraction_", "largest_stable_K")

#: Values of a model-file parameter named beside them (``"parameter"``/``"key"``, e.g.
#: ``--sweep beam.thickness=...``, ``ema update --identify structure.servo_stiffness``):
#: in that model-file entry's SI unit, which the model-file format documents.
MODEL_PARAMETER_KEYS = frozenset(
    {"values", "value", "start", "std", "identifiable_std", "directions", "ln_coefficients",
     "damping"}
)  # fmt: skip

#: Keys whose name is fixed elsewhere, per command, with their unit (the schema states it,
#: ``docs/json.md`` lists them): in ``control`` the digital filter coefficients ``b``, ``a``,
#: ``sos`` [-] (pure numbers, under the names ``scipy.signal.sosfilt``/``lfilter`` and the
#: ``--export`` file use); in ``rt`` the four timing and verification keys issue 13 names
#: verbatim, which carry their unit as a word rather than a suffix.  Only in that command.
KEYS_WITH_DOCUMENTED_UNIT: dict[str, dict[str, str]] = {
    "control": {"a": "-", "b": "-", "sos": "-"},
    "rt": {
        "compute_ns_per_step": "ns", "compute_ns_per_step_free": "ns",
        "max_abs_diff_vs_python": "V", "timed_vs_deterministic_max_diff": "V",
    },
}  # fmt: skip

#: Documents that mirror a file rather than a computation: ``model show`` prints the model
#: file (its keys and SI units are the model-file format's), ``sweep show/plot`` the Zarr
#: store's variables and coordinates, each stated with its ``units`` attribute.
MIRRORS = frozenset({"model show", "sweep show", "sweep plot"})


def is_dimensionless(key: str) -> bool:
    """Whether ``key`` names a count, a label code or a ratio."""
    return (
        key in DIMENSIONLESS_KEYS
        or key.endswith(DIMENSIONLESS_SUFFIXES)
        or key.startswith(DIMENSIONLESS_PREFIXES)
    )


def keys_without_unit(doc: Any, path: tuple[str, ...] = (), command: str = "") -> set[str]:
    """Dotted paths of the numbers in ``doc`` that no key on their path gives a unit (nor
    :data:`KEYS_WITH_DOCUMENTED_UNIT` for ``command``)."""
    out: set[str] = set()
    known = KEYS_WITH_DOCUMENTED_UNIT.get(command, {})
    if isinstance(doc, dict):
        for k, v in doc.items():
            out |= keys_without_unit(v, (*path, str(k)), command)
    elif isinstance(doc, list):
        for v in doc:
            out |= keys_without_unit(v, path, command)
    elif (
        isinstance(doc, (int, float))
        and not isinstance(doc, bool)
        and not any(
            unit_of(k) or is_dimensionless(k) or k in MODEL_PARAMETER_KEYS or k in known
            for k in path
        )
    ):
        out.add(".".join(path))
    return out


def unit_of(key: str) -> str | None:
    """The unit a key's suffix names (longest match), or None."""
    if key == "rpm" or key.endswith("_rpm"):
        return "rev/min"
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


def infer(samples: list[Any], key: str = "", command: str = "") -> dict[str, Any]:
    """A schema every sample satisfies."""
    types = {_type(s) for s in samples}
    if "integer" in types and "number" in types:
        types.discard("integer")
    out: dict[str, Any] = {}
    unit = unit_of(key) or KEYS_WITH_DOCUMENTED_UNIT.get(command, {}).get(key)
    if unit:
        out["description"] = f"[{unit}]"
    objects = [s for s in samples if isinstance(s, dict)]
    arrays = [s for s in samples if isinstance(s, list)]
    if objects:
        keys = sorted({k for o in objects for k in o})
        # a mapping keyed by data (directions, names) rather than a record: many keys of
        # one shape -- described by additionalProperties
        out["properties"] = {k: infer([o[k] for o in objects if k in o], k, command) for k in keys}
        out["required"] = [k for k in keys if all(k in o for o in objects)]
    if arrays:
        items = [v for a in arrays for v in a]
        if items:
            out["items"] = infer(items, key, command)
    out["type"] = sorted(types) if len(types) > 1 else types.pop()
    return out


def schema_for(command: str, outputs: list[dict[str, Any]]) -> dict[str, Any]:
    """The document schema of ``command`` from its sample outputs."""
    body = infer(outputs, "", command)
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


def run(args: list[str], tmp: Path | None = None) -> dict[str, Any]:
    """``flexpkm ARGS --json`` in-process (``{tmp}`` in an argument: the setup directory)."""
    from tests.cli_helpers import run_cli

    args = [a.replace("{tmp}", str(tmp)) for a in args]
    res = run_cli(*args, *([] if "--json" in args else ["--json"]))
    if res.exit_code != 0:
        raise RuntimeError(f"flexpkm {' '.join(args)}: exit {res.exit_code}: {res.stderr}")
    data = json.loads(res.stdout)
    if not isinstance(data, dict):
        raise RuntimeError(f"flexpkm {' '.join(args)} printed a {type(data).__name__}")
    return data


def setup(tmp: Path) -> Path:
    """Make the files of :data:`SETUP` in ``tmp``; return ``tmp``."""
    from tests.cli_helpers import run_cli

    for args, what in SETUP:
        if args is None:
            name, text = what
            (tmp / name).write_text(text, encoding="utf-8")
            continue
        res = run_cli(*(a.replace("{tmp}", str(tmp)) for a in args))
        if res.exit_code != 0:
            raise RuntimeError(f"setup flexpkm {' '.join(args)}: {res.stderr}")
        if what is not None:
            (tmp / what).write_text(res.stdout, encoding="utf-8")
    return tmp


def path_of(command: str) -> Path:
    """The schema file of a command path (``"model show"`` -> ``model_show.json``)."""
    return OUT / f"{command.replace(' ', '_')}.json"


def main() -> int:
    import tempfile

    only = set(sys.argv[1:])
    OUT.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as name:
        tmp = setup(Path(name))
        for command, samples in SAMPLES.items():
            if only and command not in only:
                continue
            schema = schema_for(command, [run(a, tmp) for a in samples])
            path_of(command).write_text(json.dumps(schema, indent=1) + "\n", encoding="utf-8")
            print(command, file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
