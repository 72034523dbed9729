"""First checks of the frame FE engine (fuller tests in the other files of tests/fem)."""

from __future__ import annotations

import numpy as np

from flexpkm.analysis.modal import modal_analysis
from flexpkm.fem import Element, Frame, Material, Support, assemble, circular_tube

# Cantilever beta_n L (Blevins, Formulas for Natural Frequency and Mode Shape, Table 8-1, case 3).
BETA_L_CANTILEVER = (1.875104068711961, 4.694091132974175)


def test_cantilever_euler_bernoulli_first_two_modes() -> None:
    L = 0.23
    steel = Material(200e9, 7850.0, 0.29)
    sec = circular_tube(0.016, 0.012)
    frame = Frame(
        np.array([[0.0, L], [0.0, 0.0], [0.0, 0.0]]),
        elements=(Element((0, 1), sec, steel, theory="euler-bernoulli"),),
        supports=(Support(0),),
    )
    modes = modal_analysis(assemble(frame), 4)
    exact = (np.array(BETA_L_CANTILEVER) / L) ** 2 * np.sqrt(
        steel.youngs_modulus * sec.iz / (steel.density * sec.area)
    )
    # bending modes come in pairs (round section): modes 0,1 and 2,3
    np.testing.assert_allclose(modes.omega[[0, 2]], exact, rtol=1e-3)
    assert modes.rigid_modes == 0
