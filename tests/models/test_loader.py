"""Model-file loader: embedded defaults, overrides, and clear errors for bad input."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import pytest
import tomli_w
from hypothesis import given
from hypothesis import strategies as st

from flexpkm.errors import ModelFileError
from flexpkm.models import embedded_models, load_model, load_raw, model_to_dict
from tests.cli_helpers import run_cli


def test_embedded_models_present() -> None:
    assert {"mmt", "smartlink"} <= set(embedded_models())


def test_mmt_values_and_link_mass() -> None:
    m = load_model("mmt")
    # Table 2.1 with the diameters swapped back (outer 16 mm, inner 12 mm).
    assert m.link.outer_diameter == 0.016 and m.link.inner_diameter == 0.012
    # Link mass [D] in shared/parameters.md: 7850 pi/4 (0.016^2 - 0.012^2) 0.23 = 0.15882 kg.
    assert m.link_mass == pytest.approx(7850 * math.pi / 4 * (0.016**2 - 0.012**2) * 0.23)
    assert m.link_mass == pytest.approx(0.15882, rel=1e-4)
    # Mass ratio of the real machine r = 0.158 / (3 m_link) = 0.332 (parameters.md).
    assert m.mass_ratio == pytest.approx(0.332, rel=2e-3)


def test_smartlink_loads() -> None:
    m = load_model("smartlink")
    assert len(m.pzt) == 3
    assert m.tip.mass == pytest.approx(0.0132)  # Thesis ch. 4.3: 13.2 g


def test_overrides_apply_and_validate() -> None:
    m = load_model("mmt", ["link.length=0.3", "materials.steel.youngs_modulus=200e9"])
    assert m.link.length == 0.3
    assert m.link_material.youngs_modulus == 200e9
    s = load_model("smartlink", ["pzt.2.center=0.0812"])
    assert s.pzt[1].center == 0.0812


def test_models_are_frozen() -> None:
    m = load_model("mmt")
    with pytest.raises(Exception, match="frozen"):
        m.link.length = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("override", "fragment"),
    [
        ("link.lenght=0.3", "unknown --set key 'link.lenght'"),
        ("link.length=-1", "link.length"),
        ("link.length=nan", "link.length"),
        ("pzt.9.center=1", "pzt.9"),
        ("nonsense", "dotted.key=value"),
        ("link.length=", "missing value"),
        ("link.length.x=1", "link.length"),
        # TOML booleans are not numbers (pydantic alone would read true as 1.0)
        ("link.length=true", "link.length: input should be a number, not a boolean"),
        ("materials.steel.density=false", "not a boolean"),
        ("structure.rail_stiffness=true", "structure.rail_stiffness: input should be a number"),
        ("kinematics.chain_angles_deg=[true, 120, 240]", "not a boolean"),
        ("structure.link_elements=true", "not a boolean"),
    ],
)
def test_bad_overrides_name_the_key(override: str, fragment: str) -> None:
    model = "smartlink" if override.startswith("pzt") else "mmt"
    with pytest.raises(ModelFileError, match=fragment.replace(".", r"\.")):
        load_model(model, [override])


def test_booleans_only_where_the_schema_has_one() -> None:
    kin = load_model("mmt", ["kinematics.adjustable_radius=true"]).kinematics
    assert kin is not None and kin.adjustable_radius is True


def test_incomplete_file_names_missing_key(tmp_path: Path) -> None:
    raw, _ = load_raw("mmt")
    del raw["link"]["length"]
    p = tmp_path / "m.toml"
    p.write_text(_dump(raw))
    with pytest.raises(ModelFileError, match="missing key 'link.length'"):
        load_model(p)


def test_unknown_kind_and_missing_file(tmp_path: Path) -> None:
    p = tmp_path / "m.toml"
    p.write_text('kind = "robot"\n')
    with pytest.raises(ModelFileError, match="kind must be one of"):
        load_model(p)
    with pytest.raises(ModelFileError, match="neither an embedded model"):
        load_model(tmp_path / "absent.toml")
    p.write_text("kind = [unclosed\n")
    with pytest.raises(ModelFileError, match="not valid TOML"):
        load_model(p)


def test_cli_model_show_json_and_error() -> None:
    res = run_cli("model", "show", "mmt", "--json", "--set", "link.length=0.25")
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["model"]["link"]["length"] == 0.25
    assert data["model"] == model_to_dict(load_model("mmt", ["link.length=0.25"]))
    bad = run_cli("model", "show", "mmt", "--set", "link.nope=1")
    assert bad.exit_code == 2
    assert "unknown --set key 'link.nope'" in bad.stderr
    assert "Traceback" not in bad.stderr + bad.stdout


def _dump(obj: dict) -> str:
    """Write a raw model dict back to TOML (tomli-w, a test extra)."""
    return tomli_w.dumps(obj)


def test_dump_roundtrip() -> None:
    for name in ("mmt", "smartlink"):
        raw, _ = load_raw(name)
        assert tomllib.loads(_dump(raw)) == raw


_values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-10, 10),
    st.text(max_size=5),
    st.booleans(),
    st.lists(st.floats(-1, 1), max_size=3),
)


@given(
    model=st.sampled_from(["mmt", "smartlink"]),
    data=st.data(),
)
def test_fuzz_loader_never_crashes(
    model: str, data: st.DataObject, tmp_path_factory: pytest.TempPathFactory
) -> None:
    """Replacing or deleting any leaf gives either a valid model or a ModelFileError."""
    raw, _ = load_raw(model)
    leaves: list[tuple[list[str | int], object]] = []

    def walk(path: list[str | int], node: object) -> None:
        if isinstance(node, dict):
            for k, v in node.items():
                walk([*path, k], v)
        elif isinstance(node, list) and node and isinstance(node[0], dict):
            for i, v in enumerate(node):
                walk([*path, i], v)
        else:
            leaves.append((path, node))

    walk([], raw)
    path, _ = data.draw(st.sampled_from(leaves))
    parent: object = raw
    for p in path[:-1]:
        parent = parent[p]  # type: ignore[index]
    old = parent[path[-1]]  # type: ignore[index]
    new: object = None
    if data.draw(st.booleans()):
        new = parent[path[-1]] = data.draw(_values)  # type: ignore[index]
    else:
        del parent[path[-1]]  # type: ignore[union-attr, attr-defined]
    f = tmp_path_factory.mktemp("fuzz") / "m.toml"
    f.write_text(_dump(raw))
    # a NaN, or a boolean where the file had none, is never a valid value
    must_fail = (isinstance(new, float) and math.isnan(new)) or (
        isinstance(new, bool) and not isinstance(old, bool)
    )
    try:
        load_model(f)
    except ModelFileError as exc:
        assert str(exc).startswith("model file")
    else:
        assert not must_fail, (path, new)


@given(text=st.text(max_size=200))
def test_fuzz_garbage_text(text: str, tmp_path_factory: pytest.TempPathFactory) -> None:
    f = tmp_path_factory.mktemp("fuzz") / "g.toml"
    f.write_text(text, encoding="utf-8")
    try:
        load_model(f)
    except ModelFileError:
        pass
