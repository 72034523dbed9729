"""Assumed-mode basis of a link: shape choices, integrals, the end mass counted once."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from flexpkm.beams import SHAPES, LinkProperties, shape_modes
from flexpkm.dynamics import MAX_MODE_NUMBER, ShapeChoice, link_basis
from flexpkm.errors import InputError

LINK = LinkProperties(0.23, 451.0, 0.69)


@given(st.text(max_size=12))
def test_unknown_family_is_named(name: str) -> None:
    if name in SHAPES:
        return
    with pytest.raises(InputError, match="shape family must be one of"):
        ShapeChoice(name, 1)


@pytest.mark.parametrize("mode", [0, -1, MAX_MODE_NUMBER + 1, 1.5, True])
def test_bad_mode_number(mode: object) -> None:
    with pytest.raises(InputError, match="mode number"):
        ShapeChoice("fixed-mass", mode)  # type: ignore[arg-type]


def test_family_of_the_wrong_plane_and_duplicates() -> None:
    with pytest.raises(InputError, match="in-plane family"):
        link_basis(LINK, [("pinned-pinned", 1)], [])
    with pytest.raises(InputError, match="twice"):
        link_basis(LINK, [("fixed-mass", 1), ("fixed-mass", 1)], [])


def test_exact_modes_give_their_own_frequencies() -> None:
    # Rayleigh–Ritz with the exact clamped-free modes of the bare link reproduces them:
    # beta L = 1.8751, 4.6941 (Blevins, Formulas for Natural Frequency, Table 8-1).
    b = link_basis(LINK, [("fixed-free", 1), ("fixed-free", 2)], [])
    M, K = b.gram[2:, 2:], b.stiffness
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    beta_l = np.sqrt(np.sqrt(lam) / LINK.omega_scale)
    np.testing.assert_allclose(beta_l, [1.875104, 4.694091], rtol=2e-6)


def test_gram_matrix_and_end_values() -> None:
    b = link_basis(
        LINK, [("fixed-mass", 1), ("fixed-pinned", 1)], [("pinned-pinned", 2)], mass_ratio=0.7
    )
    m = LINK.mass
    np.testing.assert_allclose(b.gram[:2, :2], [[m, m * 0.115], [m * 0.115, m * 0.23**2 / 3]])
    assert np.all(np.linalg.eigvalsh(b.gram) > 0)
    np.testing.assert_allclose(np.abs(b.shapes(np.linspace(0, 0.23, 801))).max(axis=0), 1.0, 1e-4)
    # pinned / fixed right ends carry no end displacement
    assert abs(b.tip_values[1]) < 1e-12 and abs(b.tip_values[2]) < 1e-12
    assert abs(b.tip_values[0]) > 0.5
    # the planes are not coupled elastically
    assert b.stiffness[0, 2] == 0.0 and b.stiffness[1, 2] == 0.0


def test_mass_family_counts_the_end_mass_once() -> None:
    # The solver's fixed-mass mode is mass-normalised *with* the end mass; the basis keeps
    # only the link's own mass: int m phi^2 = 1 - r m_link phi(L)^2 for the unscaled shape.
    r = 2.0
    modes = shape_modes("fixed-mass", LINK, r, 0.0, 1)
    b = link_basis(LINK, [("fixed-mass", 1)], [], mass_ratio=r)
    phi_l = float(modes.derivatives([LINK.length])[0][0, 0])
    own = b.gram[2, 2] / b.scale[0] ** 2
    np.testing.assert_allclose(own, 1.0 - r * LINK.mass * phi_l**2, rtol=1e-10)


def test_modal_damping_gives_the_ratio() -> None:
    # per plane (the planes' shapes multiply orthogonal directions: no mass coupling)
    b = link_basis(LINK, [("fixed-free", 1), ("fixed-mass", 2)], [], mass_ratio=0.5)
    D = b.modal_damping(0.02)
    M, K = b.gram[2:, 2:], b.stiffness
    lam, V = np.linalg.eig(np.linalg.solve(M, K))
    for k in range(2):
        v = V[:, k].real
        zeta = (v @ D @ v) / (2 * np.sqrt(lam[k].real) * (v @ M @ v))
        assert zeta == pytest.approx(0.02, rel=1e-8)
