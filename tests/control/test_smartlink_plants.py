"""Integration with the smart-link model (flexpkm.piezo.collocated_plant_data)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexpkm.control import (
    IRCController,
    PlantFamily,
    compare_schemes,
    smartlink_family,
    stable_gain_range,
    table51_family,
)


@pytest.fixture(scope="module")
def smart() -> PlantFamily:
    return smartlink_family("smartlink", [1.0, 4.0], pair=1)


def test_smartlink_plants_match_table51_frequencies(smart: PlantFamily) -> None:
    # parameters.md: the [E] stepped-beam model reproduces Table 5.1 frequencies within 0.5 %
    np.testing.assert_allclose(smart.omega, table51_family().omega, rtol=6e-3)
    assert smart.is_collocated()
    assert smart.nominal == 0
    assert smart.tip_mass_scale.tolist() == [1.0, 4.0]
    # residues fall with tip mass as in Table 5.1 (the trend, not the lost sensor scale)
    assert np.all(smart.residues[1] < smart.residues[0])


def test_thesis_comparison_on_smartlink_plants(smart: PlantFamily) -> None:
    study = compare_schemes(smart, fs_hz=4000.0)
    std = study.scheme("standard-irc").frf.attenuation_db
    mod = study.scheme("modified-irc").frf.attenuation_db
    # thesis 5.4.1: standard IRC >= 10 dB on mode 1 at 1x and 4x, less on mode 3
    assert np.all(std[:, 0] >= 10.0)
    assert np.all(std[:, 2] < std[:, 0])
    assert np.all(np.abs(mod[:, [0, 2]] - std[:, [0, 2]]) < 1.5)
    assert all(r.stable_for_all_plants and r.discrete_stable.all() for r in study.schemes)


@settings(max_examples=25)
@given(
    w=st.floats(50.0, 5000.0),
    F=st.floats(1.0, 1e6),
    margin=st.floats(1.05, 3.0),
    p=st.floats(0.0, 500.0),
)
def test_standard_irc_single_mode_stable_for_every_gain(
    w: float, F: float, margin: float, p: float
) -> None:
    # With delta < -G(0) the single-mode IRC loop is stable for every k > 0 (Routh:
    # p w^2 + k (|delta| w^2 - F) > 0), so the computed range must be unbounded.
    fam = PlantFamily([[w]], [[F]], 0.01)
    delta = -margin * F / w**2
    rng = stable_gain_range(IRCController("standard-irc", 10.0, p, delta), fam)
    assert rng.reference_stable
    assert rng.hi == np.inf


def test_model_object_overrides_and_zero_tip_mass() -> None:
    # overrides apply to a loaded model object too (they used to be ignored), and a bare
    # beam (0x tip mass) is a valid plant, as in collocated_plant_data
    from flexpkm.models import load_model
    from flexpkm.piezo import collocated_plant_data

    mdl = load_model("smartlink")
    moved = smartlink_family(mdl, [0.0, 1.0], overrides=["pzt.1.center=0.03"])
    ref = collocated_plant_data(load_model("smartlink", ["pzt.1.center=0.03"]), [0.0, 1.0])
    np.testing.assert_array_equal(moved.residues, ref.residues)
    assert not np.allclose(moved.residues, smartlink_family(mdl, [0.0, 1.0]).residues)
    assert moved.nominal == 1
