"""PKM model-file tables used by the kinematics and the machine FE model: clear errors."""

from __future__ import annotations

import pytest

from flexpkm.errors import ModelFileError
from flexpkm.models import load_model


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("kinematics.chain_angles_deg=[0.0, 120.0]", "chain_angles_deg must have n_chains"),
        ("kinematics.slide_range=[0.4, 0.3]", "lo < hi"),
        ("kinematics.home_pose=[0.0, 0.0]", "home_pose must have 6 values"),
        ('kinematics.slide="diagonal"', "kinematics.slide"),
        ('structure.columns.1.material="wood"', "material must name a table"),
        ('structure.columns.1.shape="tube"', "outer_diameter"),
        ("structure.rail_stiffness=-1.0", "structure.rail_stiffness"),
        # inf is not 'rigid' here: the FE supports are springs (None already means rigid
        # for the servo and the bearings); it was an FE error naming node F1, not the key
        ("structure.rail_stiffness=inf", "structure.rail_stiffness: input should be a finite"),
        ("structure.rail_rotational_stiffness=inf", "structure.rail_rotational_stiffness"),
        ("structure.servo_stiffness=inf", "structure.servo_stiffness: input should be a finite"),
        ("structure.revolute_stiffness=inf", "structure.revolute_stiffness"),
        ("kinematics.chain_angles_deg=[inf, 120.0, 240.0]", "chain_angles_deg.1"),
        ("kinematics.platform_angles_deg=[0.0, -inf, 240.0]", "platform_angles_deg.2"),
        # d**4 overflowed in the FE section (OverflowError traceback)
        ("link.outer_diameter=1e300", "link.outer_diameter must be <= 1000 m"),
        ("structure.columns.1.width=1e300", "width must be <= 1000 m"),
        ("configurations.1.slide=[0.3, 0.3]", "slide"),
    ],
)
def test_bad_pkm_tables_are_named(override: str, message: str) -> None:
    with pytest.raises(ModelFileError, match=message):
        load_model("mmt", [override])


PKM_MODELS = (
    "mmt",
    "prototype2",
    "prototype3",
    "prototype3_simplified",
    "arch_3pprs",
    "arch_eclipse",
    "arch_alizade",
    "arch_glozman",
)


def test_configuration_needs_joints_or_pose() -> None:
    with pytest.raises(ModelFileError, match="either slide"):
        load_model("prototype3", ["configurations.1.pose=[0.0, 0.0, 0.3, 0.0, 0.0, 0.0]"])


def test_all_embedded_pkm_models_load() -> None:
    for name in PKM_MODELS:
        m = load_model(name)
        assert m.kinematics is not None and m.structure is not None
        assert m.configurations[0].name == "Home"


@pytest.mark.parametrize("name", [*PKM_MODELS, "portal_frame"])
def test_every_estimated_value_says_how(name: str) -> None:
    """Issue 3: dimensions the thesis does not give are recorded with a comment saying how
    they were estimated.  Every ``[E]`` tag must come with an explanation on its line (the
    comment or note text without the tag and punctuation, at least a few words)."""
    import re
    from importlib.resources import files

    text = files("flexpkm.models").joinpath("data", f"{name}.toml").read_text()
    bare = []
    for k, line in enumerate(text.splitlines(), 1):
        if "[E" not in line:
            continue
        comment = line.split("#", 1)[1] if "#" in line else line.split("=", 1)[-1]
        words = re.findall(r"[A-Za-z]{2,}", comment.replace("[E]", ""))
        if len(words) < 2:
            bare.append(f"{name}.toml:{k}: {line.strip()}")
    assert not bare, "[E] without an explanation:\n" + "\n".join(bare)
