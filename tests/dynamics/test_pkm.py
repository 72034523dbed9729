"""The assumed-mode PKM: Kane's equations against Lagrange's, closures, rigid kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.dynamics import pkm_dynamics
from flexpkm.errors import ConfigurationError, InputError
from flexpkm.kinematics import forward_kinematics
from flexpkm.models import load_model


@pytest.fixture(scope="module")
def mmt():  # type: ignore[no-untyped-def]
    return load_model("mmt", kind="pkm")


@pytest.fixture(scope="module")
def dyn(mmt):  # type: ignore[no-untyped-def]
    return pkm_dynamics(
        mmt,
        "Offset",
        out_of_plane=[("fixed-mass", 1), ("fixed-free", 2)],
        in_plane=[("pinned-mass", 1), ("pinned-pinned", 2)],
        zeta=0.01,
    )


def _fd(f, x, e):  # type: ignore[no-untyped-def]
    return np.array([(f(x + e * u) - f(x - e * u)) / (2 * e) for u in np.eye(x.size)])


def test_inertia_terms_equal_lagranges_equations(dyn) -> None:  # type: ignore[no-untyped-def]
    # h = M' q' - dT/dq with T = q'^T M(q) q' / 2 (Lagrange), by central differences of M:
    # an independent check of every rigid-elastic coupling term of Kane's form.
    rng = np.random.default_rng(7)
    q = np.array(dyn.q0()) + 1e-3 * rng.standard_normal(dyn.n_coordinates)
    qd = rng.standard_normal(dyn.n_coordinates)
    e = 1e-6
    Mdot = (dyn.evaluate(q + e * qd).M - dyn.evaluate(q - e * qd).M) / (2 * e)
    dT = _fd(lambda x: 0.5 * qd @ dyn.evaluate(x).M @ qd, q, e)
    h = dyn.evaluate(q, qd).h
    np.testing.assert_allclose(h, Mdot @ qd - dT, atol=1e-8 * np.abs(h).max())
    # gravity: Q_g = -dV/dq (the elastic and damping parts removed)
    t = dyn.evaluate(q)
    Qg = np.array(t.Q)
    Qg[dyn.index_elastic] += dyn.stiffness @ q[dyn.index_elastic]
    dV = _fd(lambda x: dyn.evaluate(x).energy[1], q, e)
    np.testing.assert_allclose(Qg, -dV, atol=1e-8 * np.abs(Qg).max())


def test_constraint_jacobian_and_acceleration_terms(dyn) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(3)
    q = np.array(dyn.q0()) + 1e-3 * rng.standard_normal(dyn.n_coordinates)
    qd = rng.standard_normal(dyn.n_coordinates)
    t = dyn.evaluate(q, qd)
    J = _fd(lambda x: dyn.evaluate(x, dynamics=False).phi, q, 1e-6).T
    np.testing.assert_allclose(t.phi_q, J, atol=1e-9)
    e = 1e-4  # gamma = -d^2/ds^2 phi(q + s q') (second central difference)
    d2 = (dyn.evaluate(q + e * qd).phi - 2 * t.phi + dyn.evaluate(q - e * qd).phi) / e**2
    np.testing.assert_allclose(-d2, t.gamma, atol=1e-6 * np.abs(t.gamma).max())


def test_mass_matrix_is_symmetric_positive_definite(dyn) -> None:  # type: ignore[no-untyped-def]
    M = dyn.evaluate(dyn.q0()).M
    np.testing.assert_array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0


def test_closure_without_deflection_is_the_rigid_forward_kinematics(dyn) -> None:  # type: ignore[no-untyped-def]
    q = np.array(dyn.q0())
    qa = q[dyn.index_actuated] + np.array([0.05, 0.004, -0.03, -0.002, 0.02, 0.003])
    q[dyn.index_actuated] = qa
    sol = dyn.solve_closure(q)
    fk = forward_kinematics(dyn.machine, qa)
    np.testing.assert_allclose(sol[dyn.index_pose], fk.pose, atol=1e-13)
    np.testing.assert_allclose(sol[dyn.index_passive], fk.passive, atol=1e-13)
    # and with deflected links the closures hold to 1e-15 m
    q[dyn.index_elastic] = 2e-5
    assert np.abs(dyn.evaluate(dyn.solve_closure(q), dynamics=False).phi).max() < 1e-14


def test_bad_input(mmt) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InputError, match="mass_ratio must be >= 0"):
        pkm_dynamics(mmt, mass_ratio=-0.3)
    with pytest.raises(InputError, match="shape family"):
        pkm_dynamics(mmt, out_of_plane=[("fixed-mas", 1)])
    with pytest.raises(InputError, match="out-of-plane"):
        pkm_dynamics(mmt, out_of_plane=[("pinned-pinned", 1)])
    with pytest.raises(ConfigurationError):
        pkm_dynamics(mmt, pose=[0.5, 0.0, 0.1])
    with pytest.raises(InputError, match="per-link"):
        pkm_dynamics(mmt, in_plane=[[("pinned-pinned", 1)], [("pinned-pinned", 1)]])


def test_per_link_shapes_and_mass_ratio(mmt) -> None:  # type: ignore[no-untyped-def]
    d = pkm_dynamics(
        mmt,
        out_of_plane=[[("fixed-mass", 1)], [("fixed-mass", 1), ("fixed-mass", 2)], []],
        in_plane=[("pinned-pinned", 1)],
        mass_ratio=2 / 3,
    )
    assert [b.n_shapes for b in d.links] == [2, 3, 1]
    assert d.n_elastic == 6
    assert d.platform_mass == pytest.approx(2.0 * d.link_mass)
    M = d.evaluate(d.q0()).M
    assert np.linalg.eigvalsh(M).min() > 0


def test_platform_inertia_is_the_models_disc(mmt) -> None:  # type: ignore[no-untyped-def]
    # a solid disc of the platform's radius and thickness and the platform mass n r m_link:
    # m (3 r^2 + t^2)/12 about x, y and m r^2/2 about z (Hibbeler, Dynamics, inside cover)
    d = pkm_dynamics(mmt, mass_ratio=2 / 3)
    m, r, t = 2.0 * d.link_mass, mmt.geometry.platform_radius, mmt.geometry.platform_thickness
    np.testing.assert_allclose(
        d.platform_inertia, np.diag([m * (3 * r * r + t * t) / 12] * 2 + [m * r * r / 2])
    )


@pytest.mark.parametrize("name", ["prototype2", "prototype3"])
def test_prototypes_build_and_close(name: str) -> None:
    model = load_model(name, kind="pkm")
    d = pkm_dynamics(model, "BB")
    q = np.array(d.q0())
    q[d.index_elastic] = 1e-5
    assert np.abs(d.evaluate(d.solve_closure(q), dynamics=False).phi).max() < 1e-14
