"""Linearisation: systems objects, mode normalisation, FRF invariants, FE convergence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexpkm.dynamics import linearize, pkm_dynamics
from flexpkm.dynamics.fe_check import fe_convergence
from flexpkm.errors import ConfigurationError
from flexpkm.models import load_model
from flexpkm.systems import ModalSystem, SecondOrderSystem


@pytest.fixture(scope="module")
def lin():  # type: ignore[no-untyped-def]
    dyn = pkm_dynamics(load_model("mmt", kind="pkm"), "Offset", gravity=True, zeta=0.02)
    return linearize(dyn)


def test_systems_objects_and_modes(lin) -> None:  # type: ignore[no-untyped-def]
    assert isinstance(lin.system, SecondOrderSystem)
    assert isinstance(lin.modes, ModalSystem)
    np.testing.assert_allclose(lin.shapes.T @ lin.M @ lin.shapes, np.eye(lin.n_dof), atol=1e-10)
    np.testing.assert_allclose(
        lin.shapes.T @ lin.K @ lin.shapes, np.diag(lin.omega**2), atol=1e-6 * lin.omega.max() ** 2
    )
    # the links' modal damping (0.02 of each bare link mode) projected on the machine's
    # modes: the undamped platform and joints lower it, never above the links' ratio much
    assert np.all(lin.zeta > 0.0) and np.all(lin.zeta < 0.03)
    assert lin.modes.n_modes == lin.n_dof == 12


def test_frf_reciprocity_and_modal_sum(lin) -> None:  # type: ignore[no-untyped-def]
    w = 2 * np.pi * np.array([50.0, 150.0, 400.0])
    H = lin.frf(w)
    assert H.shape == (3, 3, 3)
    np.testing.assert_allclose(H, np.swapaxes(H, 0, 1), rtol=1e-9, atol=1e-15)
    # static limit: the modal sum of the undamped compliances equals Cp K^-1 B
    static = lin.system.static_response()
    modal = np.einsum(
        "or,r,ir->oi", lin.tcp_matrix @ lin.shapes, 1 / lin.omega**2, lin.tcp_matrix @ lin.shapes
    )
    np.testing.assert_allclose(modal, static, rtol=1e-8, atol=1e-14)


def test_gravity_equilibrium_and_free_actuators() -> None:
    model = load_model("mmt", kind="pkm")
    dyn = pkm_dynamics(
        model,
        "Offset",
        gravity=True,
        out_of_plane=[("fixed-mass", 1)],
        in_plane=[("pinned-pinned", 1)],
    )
    lin = linearize(dyn)
    # the static sag is small and balanced: no residual force at the equilibrium
    from flexpkm.dynamics._reduced import Reduced

    red = Reduced(dyn, actuators="locked", q_start=lin.q)
    f = red.static_force(0.0, np.array(lin.q[dyn.index_elastic]))
    assert np.abs(f).max() < 1e-9 * np.abs(dyn.stiffness @ lin.q[dyn.index_elastic]).max()
    # free actuators under constant holding forces: gravity makes the mechanism unstable
    with pytest.raises(ConfigurationError, match="unstable"):
        linearize(dyn, actuators="free")
    nog = pkm_dynamics(
        model,
        "Offset",
        gravity=False,
        out_of_plane=[("fixed-mass", 1)],
        in_plane=[("pinned-pinned", 1)],
    )
    free = linearize(nog, actuators="free")
    held = linearize(nog)
    assert free.n_dof == nog.n_actuated + nog.n_elastic
    assert np.sum(free.omega == 0.0) == nog.n_actuated  # the six mechanism modes
    # holding the six actuators is six constraints: the held modes interlace with the
    # free ones, 0 = w_k(free) <= w_k(held) <= w_(k+6)(free) (Cauchy interlacing)
    flex = free.omega[free.omega > 0]
    assert np.all(held.omega <= flex * (1 + 1e-9))


@pytest.mark.slow
def test_fe_convergence_table() -> None:
    conv = fe_convergence(load_model("mmt", kind="pkm"), n_shapes=(1, 2, 4, 6), n_compare=6)
    err = np.abs(conv.error_percent)
    assert len(conv.plane) == 12
    for k in range(err.shape[0]):
        e = err[k][~np.isnan(err[k])]
        # nested bases (Rayleigh–Ritz): the error never grows as shape functions are added
        assert np.all(np.diff(e) <= 1e-6), (conv.plane[k], conv.index[k], e)
    out = np.array([p == "out-of-plane" for p in conv.plane])
    # converged: out-of-plane modes to 0.05 %, in-plane to the FE link's axial/rotary
    # effects (< 2.5 %)
    assert np.all(err[out, -1] < 0.05)
    assert np.all(err[~out, -1] < 2.5)
    assert not math.isnan(conv.to_dict()["amm_freq_hz"][0][0])
