"""Integration with the smart-link model: the tip-mass set is Table 5.1's plant."""

from __future__ import annotations

import numpy as np

from flexpkm.control import smartlink_tip_mass_set, table51_family
from flexpkm.models import load_model

SMART = load_model("smartlink", kind="smartlink")


def test_set_ends_reproduce_table_5_1() -> None:
    # parameters.md (preferred [E] set): frequencies within 0.72 %, residues within 1.1 %
    labels, ref = smartlink_tip_mass_set(SMART, static_correction=False).reference_members()
    assert labels == ("1x", "4x")
    t51 = table51_family()
    np.testing.assert_allclose(ref.omega, t51.omega, rtol=7.25e-3)
    np.testing.assert_allclose(ref.residues, t51.residues, rtol=1.1e-2)
    assert ref.is_collocated()
    # residues fall with tip mass as in Table 5.1
    assert np.all(ref.residues[1] < ref.residues[0])
