"""Model files: TOML schema (pydantic), loader, ``--set`` overrides and embedded defaults.

A model is named by an embedded default (``mmt``, ``smartlink``, ...) or by a path to a
TOML file.  Every model file has a ``kind`` (``"pkm"``, ``"smartlink"``, ``"frame"``)
that selects its schema.  Models are frozen pydantic objects; change one with
:func:`with_overrides` or ``model.model_copy(update=...)``.
"""

from flexpkm.models.base import ModelBase
from flexpkm.models.loader import (
    apply_overrides,
    embedded_models,
    infinite_keys,
    load_model,
    load_raw,
    model_to_dict,
    parse_override,
    with_overrides,
)

__all__ = [
    "ModelBase",
    "apply_overrides",
    "embedded_models",
    "infinite_keys",
    "load_model",
    "load_raw",
    "model_to_dict",
    "parse_override",
    "with_overrides",
]
