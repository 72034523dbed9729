"""Load, validate and override model files.

References
----------
Thesis Tables 2.1–2.2 (mMT), 4.1–4.2 (smart link); ``shared/parameters.md``.
"""

from __future__ import annotations

import copy
import importlib
import math
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, TypeVar, overload

from pydantic import BaseModel, ValidationError

from flexpkm.errors import ModelFileError

if TYPE_CHECKING:  # the schemas are imported lazily at run time (see KINDS)
    from flexpkm.models.frame import FrameModel
    from flexpkm.models.link import LinkModel
    from flexpkm.models.milling import MillingModel
    from flexpkm.models.pkm import PKMModel
    from flexpkm.models.pkm_link import PKMLinkModel
    from flexpkm.models.smartlink import SmartLinkModel

#: kind -> "module:Class" of its schema (imported lazily).
KINDS: dict[str, str] = {
    "pkm": "flexpkm.models.pkm:PKMModel",
    "smartlink": "flexpkm.models.smartlink:SmartLinkModel",
    "frame": "flexpkm.models.frame:FrameModel",
    "milling": "flexpkm.models.milling:MillingModel",
    "link": "flexpkm.models.link:LinkModel",
    "pkmlink": "flexpkm.models.pkm_link:PKMLinkModel",
}

M = TypeVar("M", bound=BaseModel)


def embedded_models() -> list[str]:
    """Names of the embedded default models (``mmt``, ``smartlink``, ...)."""
    data = resources.files("flexpkm.models") / "data"
    return sorted(p.name[:-5] for p in data.iterdir() if p.name.endswith(".toml"))


def _what(label: str) -> str:
    """``model 'mmt'`` for an embedded model, ``model file 'x.toml'`` for a file."""
    return f"model {label!r}" if label in embedded_models() else f"model file {label!r}"


def _read_source(source: str | Path) -> tuple[str, str]:
    """Return (text, label) for an embedded name or a file path."""
    if isinstance(source, str) and source in embedded_models():
        ref = resources.files("flexpkm.models") / "data" / f"{source}.toml"
        return ref.read_text(encoding="utf-8"), source
    path = Path(source)
    if not path.exists():
        raise ModelFileError(
            f"model {str(source)!r} is neither an embedded model "
            f"({', '.join(embedded_models())}) nor an existing file"
        )
    if path.is_dir():
        raise ModelFileError(f"model {str(source)!r} is a directory, expected a TOML file")
    try:
        return path.read_text(encoding="utf-8"), str(path)
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"model file {str(path)!r} cannot be read: {exc}") from exc


def load_raw(source: str | Path) -> tuple[dict[str, Any], str]:
    """Parse a model file (or embedded default) into a plain dict, without validation."""
    text, label = _read_source(source)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelFileError(f"{_what(label)} is not valid TOML: {exc}") from exc
    return raw, label


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split ``"dotted.key=value"`` into its key path and a TOML-parsed value.

    The value is read as a TOML value (``1e-3``, ``true``, ``[1, 2]``, ``"text"``);
    anything that is not valid TOML is taken as a plain string.  List entries are
    addressed by a 1-based index, as the thesis numbers PZT pairs: ``pzt.1.center``.
    """
    if not isinstance(text, str) or "=" not in text:
        raise ModelFileError(f"--set expects dotted.key=value, got {text!r}")
    key, _, value_text = text.partition("=")
    key = key.strip()
    parts = key.split(".")
    if not key or any(not p.strip() for p in parts):
        raise ModelFileError(f"--set expects dotted.key=value, got {text!r}")
    value_text = value_text.strip()
    if not value_text:
        raise ModelFileError(f"--set {key}: missing value after '='")
    try:
        value: Any = tomllib.loads(f"v = {value_text}")["v"]
    except tomllib.TOMLDecodeError:
        value = value_text
    return [p.strip() for p in parts], value


def apply_overrides(raw: Mapping[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Return a deep copy of ``raw`` with each ``dotted.key=value`` override applied."""
    return _apply(raw, [parse_override(text) for text in overrides], "--set key")


def _apply(
    raw: Mapping[str, Any], items: Sequence[tuple[list[str], Any]], what: str
) -> dict[str, Any]:
    """A deep copy of ``raw`` with each ``(key path, value)`` set; ``what`` names the key kind
    in messages (``"--set key"`` for the CLI's strings)."""
    out: dict[str, Any] = copy.deepcopy(dict(raw))
    for parts, value in items:
        node: Any = out
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            where = ".".join(parts[: depth + 1])
            if isinstance(node, list):
                if not part.isdigit() or not 1 <= int(part) <= len(node):
                    raise ModelFileError(
                        f"unknown {what} {'.'.join(parts)!r}: {where!r} must index a list "
                        f"entry 1..{len(node)}"
                    )
                idx = int(part) - 1
                if last:
                    node[idx] = value
                else:
                    node = node[idx]
            elif isinstance(node, dict):
                if last:
                    node[part] = value
                else:
                    node = node.setdefault(part, {})
            else:
                raise ModelFileError(
                    f"unknown {what} {'.'.join(parts)!r}: {'.'.join(parts[:depth])!r} "
                    "is a value, not a table"
                )
    return out


def _schema_for(kind: Any, label: str) -> type[BaseModel]:
    if kind is None:
        raise ModelFileError(
            f"{_what(label)}: missing key 'kind' (expected one of {', '.join(KINDS)})"
        )
    if not isinstance(kind, str) or kind not in KINDS:
        raise ModelFileError(
            f"{_what(label)}: kind must be one of {', '.join(KINDS)}, got {kind!r}"
        )
    module, _, cls = KINDS[kind].partition(":")
    schema = getattr(importlib.import_module(module), cls)
    if not (isinstance(schema, type) and issubclass(schema, BaseModel)):  # pragma: no cover
        raise TypeError(f"{KINDS[kind]} is not a pydantic model")
    return schema


def _format_errors(
    exc: ValidationError, label: str, overridden: set[str], what: str = "--set key"
) -> str:
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p + 1) if isinstance(p, int) else str(p) for p in err["loc"])
        msg = err["msg"]
        if err["type"] == "value_error" and msg.startswith("Value error, "):
            msg = msg[len("Value error, ") :]  # a validator's own message says it all
        if err["type"] == "extra_forbidden":
            kind = f"unknown {what}" if loc in overridden else "unknown key"
            lines.append(f"{kind} {loc!r}")
            continue
        if err["type"] == "missing":
            lines.append(f"missing key {loc!r}")
            continue
        got = err.get("input")
        if err["type"] in ("model_type", "model_attributes_type", "dict_type"):
            # pydantic says "instance of Beam": the user wrote a value where a table goes
            lines.append(f"{loc}: expected a table of keys ([{loc}] in the file), got {got!r}")
            continue
        lines.append(f"{loc}: {msg[0].lower() + msg[1:]}, got {got!r}" if loc else msg)
    head = f"{_what(label)}: "
    return head + (
        "; ".join(lines)
        if len(lines) <= 3
        else "; ".join(lines[:3]) + f"; and {len(lines) - 3} more"
    )


def validate_raw(
    raw: Mapping[str, Any],
    label: str,
    *,
    overridden: Sequence[str] = (),
    kind: str | None = None,
    what: str = "--set key",
) -> BaseModel:
    """Validate a raw dict against the schema its ``kind`` names."""
    schema = _schema_for(raw.get("kind"), label)
    if kind is not None and raw.get("kind") != kind:
        raise ModelFileError(
            f"model {label!r} is of kind {raw.get('kind')!r}, expected a {kind!r} model"
        )
    try:
        return schema.model_validate(dict(raw))
    except ValidationError as exc:
        raise ModelFileError(_format_errors(exc, label, set(overridden), what)) from None
    except (ValueError, TypeError) as exc:  # validators raising plain errors
        raise ModelFileError(f"{_what(label)}: {exc}") from None


@overload
def load_model(
    source: str | Path, overrides: Iterable[str] = (), *, kind: Literal["pkm"]
) -> PKMModel: ...


@overload
def load_model(
    source: str | Path, overrides: Iterable[str] = (), *, kind: Literal["smartlink"]
) -> SmartLinkModel: ...


@overload
def load_model(
    source: str | Path, overrides: Iterable[str] = (), *, kind: Literal["frame"]
) -> FrameModel: ...


@overload
def load_model(
    source: str | Path, overrides: Iterable[str] = (), *, kind: Literal["milling"]
) -> MillingModel: ...


@overload
def load_model(
    source: str | Path, overrides: Iterable[str] = (), *, kind: Literal["link"]
) -> LinkModel: ...


@overload
def load_model(
    source: str | Path, overrides: Iterable[str] = (), *, kind: Literal["pkmlink"]
) -> PKMLinkModel: ...


@overload
def load_model(
    source: str | Path, overrides: Iterable[str] = (), *, kind: None = None
) -> BaseModel: ...


def load_model(
    source: str | Path, overrides: Iterable[str] = (), *, kind: str | None = None
) -> BaseModel:
    """Load and validate a model file (or an embedded default).

    This is the boundary where names, paths and the CLI's ``--set`` strings are resolved;
    library functions take the model object it returns.

    Parameters
    ----------
    source : str or Path
        An embedded model name (see :func:`embedded_models`) or a path to a TOML model file.
    overrides : iterable of str
        ``"dotted.key=value"`` strings (the CLI's ``--set``), applied before validation.
    kind : str, optional
        Require a model of this kind (``"pkm"``, ``"smartlink"``, ``"frame"``,
        ``"milling"``, ``"pkmlink"``); the return type follows it.

    Returns
    -------
    pydantic model
        The frozen, validated model of the schema its ``kind`` selects.

    Raises
    ------
    ModelFileError
        For unreadable, malformed or incomplete files and unknown override keys; the
        message names the key and what was expected.
    """
    if isinstance(source, BaseModel):
        raise ModelFileError(
            "load_model reads a model name or file; change a loaded model with "
            "flexpkm.models.with_overrides(model, {'dotted.key': value})"
        )
    items = [parse_override(o) for o in overrides]
    raw, label = load_raw(source)
    raw = _apply(raw, items, "--set key")
    keys = [".".join(parts) for parts, _ in items]
    return validate_raw(raw, str(label), overridden=keys, kind=kind)


def _plain(value: Any) -> Any:
    """Plain Python data for a model value (numpy scalars and arrays become floats/lists)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def with_overrides(model: M, overrides: Mapping[str, Any]) -> M:
    """A copy of ``model`` with values replaced by dotted key, validated like a file.

    Parameters
    ----------
    model : pydantic model
        A loaded model (any kind).
    overrides : mapping of str to value
        ``{"pzt.3.center": 0.035, "tip.mass": 0.02}``: dotted keys as in a model file, list
        entries numbered from 1 (as the thesis numbers PZT pairs); values in SI units
        (numpy scalars and arrays are accepted).

    Returns
    -------
    pydantic model
        The same kind of model, revalidated (an invalid value is a :class:`ModelFileError`
        naming the key).

    References
    ----------
    ``shared/parameters.md`` (the [T]/[D]/[E] values a study varies).
    """
    if not isinstance(model, BaseModel):
        raise ModelFileError(f"model must be a loaded model, got {type(model).__name__}")
    if not isinstance(overrides, Mapping):
        raise ModelFileError(
            f"overrides must be a mapping of dotted keys to values, got {type(overrides).__name__}"
        )
    items: list[tuple[list[str], Any]] = []
    for key, value in overrides.items():
        parts = str(key).split(".") if isinstance(key, str) else []
        if not parts or any(not p.strip() for p in parts):
            raise ModelFileError(f"override keys must be dotted.key strings, got {key!r}")
        items.append(([p.strip() for p in parts], _plain(value)))
    raw = _apply(model.model_dump(mode="python"), items, "override key")
    label = str(getattr(model, "name", type(model).__name__))
    keys = [".".join(parts) for parts, _ in items]
    out = validate_raw(raw, label, overridden=keys, what="override key")
    if not isinstance(out, type(model)):  # pragma: no cover - kind is part of the data
        raise ModelFileError(f"override of {label!r} changed its kind")
    return out


def model_to_dict(model: BaseModel) -> dict[str, Any]:
    """Resolved model as plain JSON data (what ``flexpkm model show --json`` prints).

    Values are SI (angles in degrees where a key says ``_deg``); an infinite value (e.g.
    the infinite Gramian horizon) becomes ``None``, as JSON has no infinity -- the keys
    concerned are listed by :func:`infinite_keys`.
    """
    out: dict[str, Any] = _json_clean(model.model_dump(mode="python"))
    return out


def _json_clean(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {str(k): _json_clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_clean(v) for v in x]
    return x


def infinite_keys(model: BaseModel) -> list[str]:
    """Dotted keys (list entries from 1) of the model's infinite values, e.g.
    ``["controllability.horizon"]``."""
    found: list[str] = []

    def walk(prefix: str, x: Any) -> None:
        if isinstance(x, float) and math.isinf(x):
            found.append(prefix)
        elif isinstance(x, dict):
            for k, v in x.items():
                walk(f"{prefix}.{k}" if prefix else str(k), v)
        elif isinstance(x, (list, tuple)):
            for i, v in enumerate(x, start=1):
                walk(f"{prefix}.{i}", v)

    walk("", model.model_dump(mode="python"))
    return found
