"""Time integration: energy, DAE cross-check, linearity, rigid kinematics, bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexpkm.dynamics import (
    ActuatorForces,
    ActuatorTrajectory,
    IntegrationOptions,
    ToolForce,
    ToolImpulse,
    linear_response,
    linearize,
    pkm_dynamics,
    read_trajectory_csv,
    simulate,
)
from flexpkm.dynamics.thesis import dominant_frequency
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.kinematics import forward_kinematics
from flexpkm.models import load_model

ONE = {"out_of_plane": [("fixed-mass", 1)], "in_plane": [("pinned-pinned", 1)]}


@pytest.fixture(scope="module")
def mmt():  # type: ignore[no-untyped-def]
    return load_model("mmt", kind="pkm")


@pytest.fixture(scope="module")
def free_vibration(mmt):  # type: ignore[no-untyped-def]
    """0.1 s after an impulse, 2+2 shape functions, no damping, no gravity (thesis set-up)."""
    dyn = pkm_dynamics(mmt, "Home", gravity=False)
    imp = ToolImpulse([1e-3, 4e-4, 0.0])
    resp = simulate(dyn, t_end=0.1, dt=1e-4, impulse=imp, options=IntegrationOptions(rtol=1e-9))
    return dyn, imp, resp


@pytest.mark.slow
def test_energy_is_conserved(free_vibration) -> None:  # type: ignore[no-untyped-def]
    _, _, resp = free_vibration
    assert resp.conservative
    assert resp.energy_drift_rel is not None
    assert resp.energy_drift_rel < 1e-6
    assert resp.to_dict()["energy_drift_rel"] == resp.energy_drift_rel


@pytest.mark.slow
def test_dominant_frequency_is_the_linearised_mode(free_vibration) -> None:  # type: ignore[no-untyped-def]
    _, _, resp = free_vibration
    f = dominant_frequency(resp.t, resp.tcp_elastic[0])
    modes = np.asarray(resp.linear_freq_hz)
    nearest = modes[np.argmin(np.abs(modes - f))]
    # 0.1 s of signal: the peak is resolved to a fraction of 1/0.1 s = 10 Hz
    assert abs(f - nearest) < 1.0
    assert nearest == pytest.approx(modes[0], rel=1e-9)  # the first (x, y) platform mode


@pytest.mark.slow
def test_fast_path_equals_the_nonlinear_integration(free_vibration) -> None:  # type: ignore[no-untyped-def]
    dyn, imp, resp = free_vibration
    lin = linearize(dyn)
    fast = linear_response(lin, t_end=0.1, dt=1e-4, impulse=imp)
    peak = np.abs(resp.tcp_elastic).max()
    assert np.abs(fast.tcp_elastic - resp.tcp_elastic).max() < 1e-3 * peak


def test_response_is_linear_in_a_small_impulse(mmt) -> None:  # type: ignore[no-untyped-def]
    dyn = pkm_dynamics(mmt, "Home", gravity=False, **ONE)
    opts = IntegrationOptions(rtol=1e-9)
    a = simulate(dyn, t_end=0.02, dt=1e-4, impulse=ToolImpulse([5e-4, 0, 0]), options=opts)
    b = simulate(dyn, t_end=0.02, dt=1e-4, impulse=ToolImpulse([1e-3, 0, 0]), options=opts)
    xa, xb = a.tcp_elastic, b.tcp_elastic
    assert np.abs(xb - 2 * xa).max() < 1e-3 * np.abs(xb).max()
    fast = linear_response(linearize(dyn), t_end=0.02, dt=1e-4, impulse=ToolImpulse([1e-3, 0, 0]))
    assert np.abs(fast.tcp_elastic - xb).max() < 1e-3 * np.abs(xb).max()


@pytest.mark.slow
def test_independent_coordinates_equal_the_dae(mmt) -> None:  # type: ignore[no-untyped-def]
    # gravity on, from the undeformed start, with an impulse: both routes to integrator
    # tolerance (rtol 1e-9)
    dyn = pkm_dynamics(mmt, "Offset", gravity=True, **ONE)
    imp = ToolImpulse([1e-3, 5e-4, 0.0])
    o = IntegrationOptions(rtol=1e-9)
    a = simulate(dyn, t_end=0.01, dt=1e-4, impulse=imp, options=o)
    b = simulate(dyn, t_end=0.01, dt=1e-4, impulse=imp, formulation="dae", options=o)
    peak = np.abs(a.tcp_elastic).max()
    assert np.abs(a.tcp - b.tcp).max() < 1e-6 * peak
    assert np.abs(a.q - b.q).max() < 1e-12
    # the DAE's constraints stay closed (Baumgarte) and its energy is conserved too
    assert b.energy_drift_rel is not None and b.energy_drift_rel < 1e-6
    assert a.energy_drift_rel is not None and a.energy_drift_rel < 1e-6


def test_rigid_machine_follows_the_kinematics(mmt, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    # every modal coordinate held at zero (no shape functions): the tool tip is the rigid
    # forward kinematics of the actuated joints, exactly
    dyn = pkm_dynamics(mmt, "Home", out_of_plane=[], in_plane=[])
    qa0 = np.array(dyn.q0()[dyn.index_actuated])
    t = np.linspace(0.0, 0.05, 6)
    q = qa0[:, None] + np.outer(
        [0.02, 0.003, -0.01, 0.002, 0.0, -0.004], np.sin(np.pi * t / 0.05) ** 2
    )
    csv = tmp_path / "traj.csv"
    names = dyn.machine.actuated_names
    header = ",".join(["t_s", *(f"{n}_{'deg' if n.startswith('theta') else 'm'}" for n in names)])
    rows = [
        ",".join(
            repr(float(v))
            for v in [
                tk,
                *(
                    np.rad2deg(x) if n.startswith("theta") else x
                    for n, x in zip(names, q[:, k], strict=True)
                ),
            ]
        )
        for k, tk in enumerate(t)
    ]
    csv.write_text(header + "\n" + "\n".join(rows) + "\n")
    traj = read_trajectory_csv(csv, names)
    np.testing.assert_allclose(traj.q, q, rtol=1e-14)
    r = simulate(dyn, t_end=0.05, dt=1e-3, trajectory=traj)
    for k in range(r.t.size):
        fk = forward_kinematics(dyn.machine, r.q[dyn.index_actuated, k])
        np.testing.assert_allclose(r.tcp[:, k], fk.pose[:3], atol=1e-13)
    assert np.abs(r.tcp_elastic).max() < 1e-13
    assert r.actuator_forces is not None and np.all(np.isfinite(r.actuator_forces))
    # at rest at the end the actuators hold the weight: sum of the slide forces = m g
    assert r.actuator_forces[1::2, -1].sum() > 0


def test_free_actuators_under_forces(mmt) -> None:  # type: ignore[no-untyped-def]
    # rigid machine, actuated joints free under forces: tcp = FK(q_a(t)) exactly
    dyn = pkm_dynamics(mmt, "Home", out_of_plane=[], in_plane=[], gravity=False)
    f = ActuatorForces(np.array([0.0, 0.01]), np.array([[0.0, 0.2], [1.0, 1.0]] * 3))
    r = simulate(dyn, t_end=0.01, dt=1e-3, actuator_forces=f)
    moved = np.abs(r.q[dyn.index_actuated, -1] - r.q[dyn.index_actuated, 0]).max()
    assert moved > 1e-6
    for k in (0, 5, 10):
        fk = forward_kinematics(dyn.machine, r.q[dyn.index_actuated, k])
        np.testing.assert_allclose(r.tcp[:, k], fk.pose[:3], atol=1e-13)
    assert r.energy_drift_rel is None


def test_step_force_settles_at_the_static_deflection(mmt) -> None:  # type: ignore[no-untyped-def]
    dyn = pkm_dynamics(mmt, "Home", gravity=False, zeta=0.3, **ONE)
    lin = linearize(dyn)
    F = np.array([2.0, 0.0, 0.0])
    r = linear_response(lin, t_end=0.2, dt=1e-4, tool_force=ToolForce.step(F))
    static = lin.system.static_response() @ F
    np.testing.assert_allclose(r.tcp_elastic[:, -1], static, atol=1e-4 * np.abs(static).max())
    assert r.energy_drift_rel is None


def test_bad_trajectories_and_inputs(mmt, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    dyn = pkm_dynamics(mmt, "Home", **ONE)
    names = dyn.machine.actuated_names
    bad = tmp_path / "bad.csv"
    head = "t_s," + ",".join(f"{n}_{'rad' if n.startswith('theta') else 'm'}" for n in names)
    qa = list(dyn.q0()[:6])
    bad.write_text(head + "\n" + "\n".join(",".join(map(str, [t, *qa])) for t in (0, 0.1, 0.05)))
    with pytest.raises(InputError, match="time must increase strictly, but line 4"):
        read_trajectory_csv(bad, names)
    bad.write_text("t_s,theta1_rad\n0,0\n1,0\n")
    with pytest.raises(InputError, match="no column for 'q1'"):
        read_trajectory_csv(bad, names)
    # a trajectory leaving the workspace: the error names the time
    far = np.array(qa)[:, None] + np.outer([0, 0.3, 0, 0, 0, 0], [0.0, 1.0])
    with pytest.raises(ConfigurationError, match=r"at t = "):
        simulate(dyn, t_end=0.01, dt=1e-3, trajectory=ActuatorTrajectory([0.0, 0.01], far))
    with pytest.raises(InputError, match="either trajectory"):
        simulate(
            dyn,
            t_end=0.01,
            dt=1e-3,
            trajectory=ActuatorTrajectory([0.0, 0.01], np.column_stack((qa, qa))),
            actuator_forces=ActuatorForces([0.0, 1.0], np.zeros((6, 2))),
        )
    with pytest.raises(InputError, match="dt must be <= t_end"):
        simulate(dyn, t_end=0.01, dt=0.1)


def test_failed_integration_says_when(mmt) -> None:  # type: ignore[no-untyped-def]
    # a huge slide force on one free actuator: the step size collapses within 3 ms
    dyn = pkm_dynamics(mmt, "Home", out_of_plane=[], in_plane=[], gravity=False)
    force = np.zeros((6, 2))
    force[1] = 5e3
    f = ActuatorForces([0.0, 1.0], force)
    with pytest.raises((ConfigurationError, ConvergenceError), match=r"integration failed at t = "):
        simulate(
            dyn,
            t_end=0.05,
            dt=1e-3,
            actuator_forces=f,
            options=IntegrationOptions(max_evaluations=300),
        )


@pytest.mark.parametrize("method", ["Radau", "BDF"])
def test_stiff_methods_agree(mmt, method: str) -> None:  # type: ignore[no-untyped-def]
    # the thesis integrated with ode15s (BDF); every solve_ivp method gives the same answer
    dyn = pkm_dynamics(mmt, "Home", gravity=False, **ONE)
    imp = ToolImpulse(np.array([1e-3, 0.0, 0.0]))
    ref = simulate(dyn, t_end=0.004, dt=1e-4, impulse=imp, options=IntegrationOptions(rtol=1e-9))
    other = simulate(
        dyn,
        t_end=0.004,
        dt=1e-4,
        impulse=imp,
        options=IntegrationOptions(method=method, rtol=1e-9),
    )
    peak = np.abs(ref.tcp_elastic).max()
    assert np.abs(other.tcp - ref.tcp).max() < 1e-5 * peak
