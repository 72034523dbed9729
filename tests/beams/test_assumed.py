"""Assumed-mode matrices and shape integrals against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexpkm.beams import (
    Beam,
    EndCondition,
    Segment,
    assumed_mode_matrices,
    geometric_stiffness,
    solve_modes,
)
from flexpkm.errors import InputError


def test_mass_normalised_modes_give_identity() -> None:
    beam = Beam(
        (Segment(0.3, 2.0, 1.0), Segment(0.2, 5.0, 3.0), Segment(0.4, 1.0, 0.5)),
        EndCondition.fixed(),
        EndCondition(translational_stiffness=30.0, mass=0.4, rotary_inertia=0.01),
    )
    modes = solve_modes(beam, 6)
    mats = assumed_mode_matrices(modes)
    np.testing.assert_allclose(mats.mass, np.eye(6), atol=1e-12)
    np.testing.assert_allclose(
        mats.stiffness, np.diag(modes.omega**2), atol=1e-11 * modes.omega[-1] ** 2
    )
    assert mats.mass.shape == (6, 6)
    assert not mats.mass.flags.writeable


def test_cantilever_integrals_closed_form() -> None:
    # phi_n = (cosh bx - cos bx - s_n (sinh bx - sin bx)) / sqrt(m L), s_n = (sinh - sin) /
    # (cosh + cos) at lam = bL; int_0^L phi_n^hat^2 = L, int phi_n = 2 s_n / (b sqrt(m L)),
    # phi_n(L) = 2 (-1)^(n+1) / sqrt(m L) (Blevins 1979, Table 8-1; signs: tip positive).
    L, EI, m = 0.8, 3.0, 2.0
    beam = Beam((Segment(L, EI, m),), EndCondition.fixed(), EndCondition.free())
    modes = solve_modes(beam, 5)
    mats = assumed_mode_matrices(modes)
    lam = np.sqrt(modes.omega) * (m / EI) ** 0.25 * L
    b = lam / L
    s = (np.sinh(lam) - np.sin(lam)) / (np.cosh(lam) + np.cos(lam))
    sign = (-1.0) ** np.arange(5)  # tip-positive convention flips every other textbook mode
    np.testing.assert_allclose(mats.int_phi, sign * 2 * s / (b * math.sqrt(m * L)), rtol=1e-10)
    np.testing.assert_allclose(mats.int_m_phi, m * mats.int_phi, rtol=1e-13)
    np.testing.assert_allclose(mats.right_values[0], 2 / math.sqrt(m * L), rtol=1e-10)
    np.testing.assert_allclose(mats.left_values[:2], 0.0, atol=1e-10)
    # int phi''^2 = omega^2 / EI (mass-normalised) and int phi phi = I / m
    np.testing.assert_allclose(
        mats.int_ddphi_ddphi, np.diag(modes.omega**2) / EI, atol=1e-9 * modes.omega[-1] ** 2
    )
    np.testing.assert_allclose(mats.int_phi_phi, np.eye(5) / m, atol=1e-12)


def test_polynomial_shapes_exact() -> None:
    # phi1 = x^2, phi2 = x^3 on a two-segment beam with a tip mass, inertia and springs
    L1, L2 = 0.4, 0.6
    beam = Beam(
        (Segment(L1, 2.0, 1.5), Segment(L2, 2.0, 1.5)),
        EndCondition.fixed(),
        EndCondition(
            translational_stiffness=7.0, rotational_stiffness=3.0, mass=0.5, rotary_inertia=0.2
        ),
    )

    def p2(x: np.ndarray, d: int) -> np.ndarray:
        return [x**2, 2 * x, 2 + 0 * x, 0 * x][d]

    def p3(x: np.ndarray, d: int) -> np.ndarray:
        return [x**3, 3 * x**2, 6 * x, 6 + 0 * x][d]

    mats = assumed_mode_matrices([p2, p3], beam, n_gauss=4)
    L, m, EI = 1.0, 1.5, 2.0
    # exact integrals of monomials
    np.testing.assert_allclose(mats.int_phi, [L**3 / 3, L**4 / 4], rtol=1e-14)
    np.testing.assert_allclose(mats.int_x_phi, [L**4 / 4, L**5 / 5], rtol=1e-14)
    np.testing.assert_allclose(
        mats.int_phi_phi, [[L**5 / 5, L**6 / 6], [L**6 / 6, L**7 / 7]], rtol=1e-14
    )
    np.testing.assert_allclose(
        mats.int_dphi_dphi, [[4 * L**3 / 3, 6 * L**4 / 4], [6 * L**4 / 4, 9 * L**5 / 5]], rtol=1e-14
    )
    np.testing.assert_allclose(
        mats.int_ddphi_ddphi, [[4 * L, 6 * L**2], [6 * L**2, 12 * L**3]], rtol=1e-14
    )
    tip = np.array([1.0, 1.0])
    dtip = np.array([2.0, 3.0])
    M_ref = m * np.array(mats.int_phi_phi) + 0.5 * np.outer(tip, tip) + 0.2 * np.outer(dtip, dtip)
    K_ref = (
        EI * np.array(mats.int_ddphi_ddphi) + 7.0 * np.outer(tip, tip) + 3.0 * np.outer(dtip, dtip)
    )
    np.testing.assert_allclose(mats.mass, M_ref, rtol=1e-14)
    np.testing.assert_allclose(mats.stiffness, K_ref, rtol=1e-14)
    np.testing.assert_allclose(mats.right_values[3], [0.0, 6.0])
    d = mats.to_dict()
    assert len(d["mass"]) == 2


def test_rayleigh_ritz_upper_bound() -> None:
    # Ritz with x^2, x^3 on a cantilever: eigenvalues bound the exact ones from above
    import scipy.linalg

    beam = Beam((Segment(1.0, 1.0, 1.0),), EndCondition.fixed(), EndCondition.free())
    mats = assumed_mode_matrices(
        [lambda x, d: [x**2, 2 * x, 2 + 0 * x][d], lambda x, d: [x**3, 3 * x**2, 6 * x][d]],
        beam,
    )
    w2 = scipy.linalg.eigh(mats.stiffness, mats.mass, eigvals_only=True)
    exact = solve_modes(beam, 1).omega[0] ** 2
    assert exact <= w2[0] <= exact * 1.01


def test_bad_input() -> None:
    beam = Beam((Segment(1.0, 1.0, 1.0),), EndCondition.fixed(), EndCondition.free())
    with pytest.raises(InputError, match="beam is required"):
        assumed_mode_matrices([lambda x, d: x])
    with pytest.raises(InputError, match="callable"):
        assumed_mode_matrices([1.0], beam)  # type: ignore[list-item]
    with pytest.raises(InputError, match="shape"):
        assumed_mode_matrices([lambda x, d: np.ones(3)], beam)
    with pytest.raises(InputError, match="n_gauss"):
        assumed_mode_matrices(solve_modes(beam, 1), n_gauss=0)


def _sines(L: float, n: int):  # type: ignore[no-untyped-def]
    """sin(k pi x / L), k = 1..n, as shape callables (value, slope, curvature)."""

    def make(k: int):  # type: ignore[no-untyped-def]
        a = k * math.pi / L
        return lambda x, d: [np.sin(a * x), a * np.cos(a * x), -a * a * np.sin(a * x)][d]

    return [make(k) for k in range(1, n + 1)]


def test_geometric_stiffness_of_a_uniform_axial_force() -> None:
    # pinned-pinned, sin(k pi x/L), uniform P: K_G = diag((k pi/L)^2 P L/2) (int cos^2 = L/2;
    # cos k, cos l orthogonal); the Euler load P = pi^2 EI/L^2 makes K - P K_G singular
    # (Timoshenko & Gere, Theory of Elastic Stability, 2nd ed. (1961) sec. 2.1).
    L, EI, m, P = 0.7, 3.0, 1.2, 40.0
    beam = Beam((Segment(L, EI, m),), EndCondition.pinned(), EndCondition.pinned())
    shapes = _sines(L, 4)
    kg = geometric_stiffness(shapes, P, beam)
    k = np.arange(1, 5) * math.pi / L
    np.testing.assert_allclose(kg, np.diag(k**2 * P * L / 2), atol=1e-12 * P * k[-1] ** 2 * L)
    assert not kg.flags.writeable
    K = assumed_mode_matrices(shapes, beam).stiffness
    p_euler = math.pi**2 * EI / L**2
    np.testing.assert_allclose(
        np.linalg.eigvalsh(K - p_euler * geometric_stiffness(shapes, 1.0, beam))[0],
        0.0,
        atol=1e-9 * K[0, 0],
    )
    # the solver's mass-normalised modes sqrt(2/(m L)) sin: K_G scales by 2/(m L); the
    # default Gauss rule and a constant callable give the same
    modes = solve_modes(beam, 3)
    np.testing.assert_allclose(
        geometric_stiffness(modes, lambda x: np.full(x.shape, P)),
        np.diag(k[:3] ** 2 * P / m),
        atol=1e-10 * P * k[2] ** 2 / m,
    )


def test_geometric_stiffness_of_a_linear_axial_force() -> None:
    # N = P0 (1 - x/L) on sin(pi x/L), sin(2 pi x/L): K_G11 = P0 (pi/L)^2 L/4,
    # K_G22 = P0 (2 pi/L)^2 L/4, K_G12 = 20 P0/(9 L) (int x cos(a x) cos(b x) in closed form:
    # int_0^L x cos(k pi x/L) dx = (L/(k pi))^2 ((-1)^k - 1)); over two unequal segments
    L, P0 = 1.3, 5.0
    beam = Beam(
        (Segment(0.5, 1.0, 1.0), Segment(0.8, 2.0, 3.0)),
        EndCondition.pinned(),
        EndCondition.pinned(),
    )
    kg = geometric_stiffness(_sines(L, 2), lambda x: P0 * (1 - x / L), beam)
    a = math.pi / L
    expected = np.array(
        [[P0 * a * a * L / 4, 20 * P0 / (9 * L)], [20 * P0 / (9 * L), P0 * 4 * a * a * L / 4]]
    )
    np.testing.assert_allclose(kg, expected, rtol=1e-12)


def test_geometric_stiffness_bad_input() -> None:
    beam = Beam((Segment(1.0, 1.0, 1.0),), EndCondition.pinned(), EndCondition.pinned())
    shapes = _sines(1.0, 1)
    with pytest.raises(InputError, match="axial_force must be finite"):
        geometric_stiffness(shapes, math.inf, beam)
    with pytest.raises(InputError, match=r"axial_force\(x\) must return finite values of shape"):
        geometric_stiffness(shapes, lambda x: np.ones(3), beam)
    with pytest.raises(InputError, match="non-finite"):
        geometric_stiffness(shapes, lambda x: np.full(x.shape, np.nan), beam)
    with pytest.raises(InputError, match="beam is required"):
        geometric_stiffness(shapes, 1.0)
