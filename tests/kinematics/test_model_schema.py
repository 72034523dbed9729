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
        ("configurations.1.slide=[0.3, 0.3]", "slide"),
    ],
)
def test_bad_pkm_tables_are_named(override: str, message: str) -> None:
    with pytest.raises(ModelFileError, match=message):
        load_model("mmt", [override])


def test_configuration_needs_joints_or_pose() -> None:
    with pytest.raises(ModelFileError, match="either slide"):
        load_model("prototype3", ["configurations.1.pose=[0.0, 0.0, 0.3, 0.0, 0.0, 0.0]"])


def test_all_embedded_pkm_models_load() -> None:
    for name in ("mmt", "prototype2", "prototype3"):
        m = load_model(name)
        assert m.kinematics is not None and m.structure is not None
        assert m.configurations[0].name == "Home"
