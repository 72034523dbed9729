"""Kinematics of the 3×PPRS family: IK/FK round trips, errors, Jacobians vs finite differences.

References: closed-form IK of shared/parameters.md (mMT); loop-closure FK (Merlet 2006, ch. 4).
Every reference here is an invariant (round trip, finite differences, closure residual).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.kinematics import (
    configuration_or_first,
    forward_kinematics,
    inverse_kinematics,
    jacobians,
    machine_from_model,
    pose_from_degrees,
    resolve_configuration,
)
from flexpkm.models import load_model

MODELS = ("mmt", "prototype2", "prototype3", "arch_eclipse", "arch_alizade", "arch_glozman")


@pytest.fixture(scope="module", params=MODELS)
def machine(request: pytest.FixtureRequest):  # type: ignore[no-untyped-def]
    return machine_from_model(load_model(request.param))


def _random_poses(machine, rng, n):  # type: ignore[no-untyped-def]
    """Poses around home: +-5 mm, +-8 mm in z, +-4 deg in every angle."""
    home = machine.home
    for _ in range(n):
        d = np.concatenate(
            [rng.uniform(-5e-3, 5e-3, 2), rng.uniform(-8e-3, 8e-3, 1), rng.uniform(-0.07, 0.07, 3)]
        )
        yield home + d


def _wide_poses(machine, rng, n):  # type: ignore[no-untyped-def]
    """Poses over the workspace: +-30 mm in x, y, z, +-14 deg in every angle (many are
    unreachable; the reachable ones must round-trip from the default FK guess)."""
    for _ in range(n):
        yield machine.home + np.concatenate(
            [rng.uniform(-0.03, 0.03, 3), rng.uniform(-0.25, 0.25, 3)]
        )


@pytest.mark.parametrize("poses", ["near-home", "workspace"])
def test_ik_fk_round_trip(machine, poses: str) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(3)
    done = 0
    gen = (
        _random_poses(machine, rng, 25) if poses == "near-home" else _wide_poses(machine, rng, 200)
    )
    for pose in gen:
        try:
            st_ik = inverse_kinematics(machine, pose)
        except ConfigurationError:
            continue  # outside the joint ranges: not a reachable pose
        st_fk = forward_kinematics(machine, st_ik.actuated)
        assert np.max(np.abs(st_fk.pose[:3] - pose[:3])) < 1e-9
        assert np.max(np.abs(st_fk.pose[3:] - pose[3:])) < 1e-9
        np.testing.assert_allclose(st_fk.passive, st_ik.passive, atol=1e-9)
        done += 1
    assert done >= 15


def test_loop_closure_and_link_length(machine) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(5)
    done = 0
    for pose in _random_poses(machine, rng, 10):
        try:
            s = inverse_kinematics(machine, pose)
        except ConfigurationError:
            continue
        done += 1
        S = machine.platform_joint_positions(pose)
        for i, ch in enumerate(machine.chains):
            np.testing.assert_allclose(ch.tip_position(s.joints[i]), S[:, i], atol=1e-12)
            pts = s.joint_points[i]
            # a strut chain ends in its prismatic joint: its link is |tip| + q long
            ext = s.joints[i][2] if ch.joints[2].kind == "P" else 0.0
            assert math.isclose(
                float(np.linalg.norm(pts[:, -1] - pts[:, 2])),
                float(np.linalg.norm(ch.tip)) + ext,
                rel_tol=1e-12,
            )
    assert done >= 5


def test_mmt_closed_form_matches_parameters_md() -> None:
    """theta_i = atan2(S_iy, S_ix), z_i = S_iz + sqrt(L^2 - (R_b - rho_i)^2) (parameters.md)."""
    model = load_model("mmt")
    m = machine_from_model(model)
    pose = m.home + np.array([0.003, -0.002, 0.01, 0.0, 0.0, 0.0])
    s = inverse_kinematics(m, pose)
    S = m.platform_joint_positions(pose)
    L, Rb = model.link.length, model.geometry.base_radius
    for i in range(3):
        rho = math.hypot(S[0, i], S[1, i])
        theta = math.atan2(S[1, i], S[0, i]) - math.radians(model.kinematics.chain_angles_deg[i])
        theta = (theta + math.pi) % (2 * math.pi) - math.pi
        z = S[2, i] + math.sqrt(L * L - (Rb - rho) ** 2)
        assert math.isclose(s.actuated[2 * i], theta, abs_tol=1e-12)
        assert math.isclose(s.actuated[2 * i + 1], z, rel_tol=1e-12)
    # home: links 56.3 deg below horizontal (parameters.md: R_b - r_p = 0.1275 m)
    h = inverse_kinematics(m, m.home)
    expected = -math.degrees(math.acos(0.1275 / 0.23))
    np.testing.assert_allclose(np.rad2deg(h.passive), expected, atol=1e-9)


def test_newton_ik_equals_closed_form(machine) -> None:  # type: ignore[no-untyped-def]
    """The registered closed forms (PPRS, strut) and the generic per-chain Newton agree."""
    # prototype II's chains swivel about their own posts: no closed form, Newton only
    # the Alizade reading's chains are actuated struts (their own closed form)
    expected = {"prototype2": None, "arch_alizade": "RRPS strut"}.get(machine.name, "PPRS")
    names = [None if s is None else s.name for s in machine.closed_form_solvers]
    assert names == [expected] * machine.n_chains
    rng = np.random.default_rng(11)
    for pose in _random_poses(machine, rng, 5):
        closed = inverse_kinematics(machine, pose)
        newton = inverse_kinematics(machine, pose, closed_form=False)
        np.testing.assert_allclose(newton.actuated, closed.actuated, atol=1e-9)
        np.testing.assert_allclose(newton.passive, closed.passive, atol=1e-9)


def test_unreachable_pose_raises() -> None:
    m = machine_from_model(load_model("mmt"))
    with pytest.raises(ConfigurationError, match="unreachable"):
        inverse_kinematics(m, m.home + np.array([0.4, 0, 0, 0, 0, 0]))


def test_joint_range_raises() -> None:
    m = machine_from_model(load_model("mmt"))
    with pytest.raises(ConfigurationError, match="outside its range"):
        inverse_kinematics(m, m.home + np.array([0, 0, 0.1, 0, 0, 0]))
    q = inverse_kinematics(m, m.home).actuated.copy()
    q[1] = 1.0  # slide far beyond the column
    with pytest.raises(ConfigurationError, match=r"= 1 m is outside its range \[0.25, 0.39\] m"):
        forward_kinematics(m, q)
    q = inverse_kinematics(m, m.home).actuated.copy()
    q[0] = math.radians(40.0)  # rail angles are reported in degrees, like the CLI takes them
    with pytest.raises(ConfigurationError, match=r"= 40 deg is outside its range \[-30, 30\] deg"):
        forward_kinematics(m, q)


def test_singular_configurations_raise() -> None:
    # platform joint on the rail axis: rail angle undefined
    m = machine_from_model(load_model("mmt"))
    pose = m.home.copy()
    pose[0] = -m.platform_points[0, 0]  # puts joint 1 on the z-axis
    with pytest.raises(ConfigurationError, match="singular"):
        inverse_kinematics(m, pose, check_limits=False)
    # prototype III: vertical link = revolute axis x link parallel to the radial slide
    model = load_model("prototype3")
    m3 = machine_from_model(model)
    h = model.kinematics.revolute_height + model.link.length
    z_tcp = h - m3.platform_points[2, 0]
    with pytest.raises(ConfigurationError, match="singular|unreachable"):
        inverse_kinematics(m3, [0, 0, z_tcp, 0, 0, 0], check_limits=False)
    # just below it the configuration is regular, but the slide rates dq/dx blow up
    s = inverse_kinematics(m3, [0, 0, z_tcp - 1e-4, 0, 0, 0], check_limits=False)
    near = np.abs(jacobians(m3, s).active[1::2]).max()
    assert near > 10 * np.abs(jacobians(m3, m3.home).active[1::2]).max()


def test_fk_without_assembly_raises() -> None:
    m = machine_from_model(load_model("prototype3"))
    q = inverse_kinematics(m, m.home).actuated.copy()
    q[1::2] = [1.0, 1.0, 1.0]  # revolutes 1.2 m out: 0.23 m links cannot reach the platform
    with pytest.raises((ConvergenceError, ConfigurationError)):
        forward_kinematics(m, q, check_limits=False)


def _fd(f, x, h=1e-7):  # type: ignore[no-untyped-def]
    cols = []
    for k in range(x.size):
        dx = np.zeros_like(x)
        dx[k] = h
        cols.append((f(x + dx) - f(x - dx)) / (2 * h))
    return np.column_stack(cols)


def test_jacobians_vs_finite_differences(machine) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(7)
    pose = next(iter(_random_poses(machine, rng, 1)))
    pose = machine.home + 0.3 * (pose - machine.home)
    J = jacobians(machine, pose)
    fa = _fd(lambda x: inverse_kinematics(machine, x).actuated, pose)
    fp = _fd(lambda x: inverse_kinematics(machine, x).passive, pose)
    np.testing.assert_allclose(J.active, fa, atol=1e-6 * np.abs(fa).max())
    np.testing.assert_allclose(J.passive, fp, atol=1e-6 * max(np.abs(fp).max(), 1))
    q0 = inverse_kinematics(machine, pose).actuated
    ff = _fd(lambda q: forward_kinematics(machine, q, guess=pose).pose, q0)
    np.testing.assert_allclose(J.forward, ff, atol=1e-5 * np.abs(ff).max())
    np.testing.assert_allclose(J.forward @ J.active, np.eye(6), atol=1e-9)


def test_table_configurations_resolve() -> None:
    """Every thesis configuration (Tables 3.1, 3.2) assembles and reproduces its joints."""
    for name in ("prototype2", "prototype3"):
        model = load_model(name)
        for c in model.configurations:
            r = resolve_configuration(model, c.name)
            np.testing.assert_allclose(r.theta_deg, c.theta_deg, atol=1e-9)
            np.testing.assert_allclose(r.slide, c.slide, atol=1e-12)
            if name == "prototype2":  # posts adjusted radially so that the platform is level
                assert abs(r.state.pose[3]) < 1e-12 and abs(r.state.pose[4]) < 1e-12


def test_resolve_by_pose_and_joints_agree() -> None:
    model = load_model("prototype3")
    r1 = resolve_configuration(model, "BB")
    r2 = resolve_configuration(model, pose=r1.state.pose)
    np.testing.assert_allclose(r2.state.actuated, r1.state.actuated, atol=1e-10)
    j = np.column_stack([r1.theta, r1.slide]).ravel()  # theta1 [rad], q1 [m], ...
    r3 = resolve_configuration(model, joints=j)
    np.testing.assert_allclose(r3.state.pose, r1.state.pose, atol=1e-10)
    np.testing.assert_allclose(r1.theta_deg, np.rad2deg(r1.theta), rtol=1e-15)


def test_configuration_or_first() -> None:
    model = load_model("prototype3")
    first = configuration_or_first(model)
    assert first.name == model.configurations[0].name
    np.testing.assert_array_equal(
        first.state.actuated, resolve_configuration(model, first.name).state.actuated
    )
    assert configuration_or_first(model, first) is first  # a solved one as it is
    assert configuration_or_first(model, "BB").name == "BB"
    j = np.column_stack([first.theta, first.slide]).ravel()
    np.testing.assert_allclose(
        configuration_or_first(model, joints=j).state.pose, first.state.pose, atol=1e-10
    )
    with pytest.raises(InputError, match="at most one of config, joints, pose"):
        configuration_or_first(model, "BB", joints=j)
    with pytest.raises(ConfigurationError, match="defines no configurations"):
        configuration_or_first(model.model_copy(update={"configurations": []}))


def test_three_axis_machine_takes_a_tool_position() -> None:
    """A 3-axis machine (mmt) is given x, y, z; its orientation is that of home."""
    model = load_model("mmt")
    m = machine_from_model(model)
    xyz = [0.002, 0.001, 0.13]
    np.testing.assert_array_equal(m.complete_pose(xyz), [*xyz, *m.home[3:]])
    r = resolve_configuration(model, pose=xyz)
    np.testing.assert_array_equal(r.state.pose, [*xyz, *m.home[3:]])
    # a 5-axis machine with a redundant roll needs every coordinate (c is explicit)
    m3 = machine_from_model(load_model("prototype3"))
    with pytest.raises(InputError, match="pose needs 6 values .* got 3"):
        m3.complete_pose(xyz)
    with pytest.raises(InputError, match="pose needs 6 values .* got 5"):
        m.complete_pose([0.0] * 5)


def test_bad_input() -> None:
    model = load_model("mmt")
    m = machine_from_model(model)
    with pytest.raises(InputError, match="pose"):
        inverse_kinematics(m, [0, 0, 0.1])
    with pytest.raises(InputError, match="actuated"):
        forward_kinematics(m, [0.0] * 5)
    with pytest.raises(ConfigurationError, match="unknown configuration"):
        resolve_configuration(model, "ZZ")
    with pytest.raises(InputError, match="exactly one"):
        resolve_configuration(model, "Home", pose=[0, 0, 0.1, 0, 0, 0])
    # non-numeric input: an InputError naming the argument, not numpy's ValueError
    with pytest.raises(InputError, match="^pose must be 6"):
        inverse_kinematics(m, "abc")
    with pytest.raises(InputError, match="^actuated must be 6"):
        forward_kinematics(m, ["a"] * 6)
    with pytest.raises(InputError, match="^pose must be 6"):
        pose_from_degrees([0, 0, "x", 0, 0, 0])
    with pytest.raises(InputError, match="^joints must be 6 finite"):
        resolve_configuration(model, joints=[0, "q", 0, 0, 0, 0])
    with pytest.raises(InputError, match="^joints must be 6 finite .* got a value that is not"):
        resolve_configuration(model, joints=[0, math.nan, 0, 0, 0, 0])
    with pytest.raises(InputError, match=r"^joints must be 6 finite values \(theta1, q1, .* got 2"):
        resolve_configuration(model, joints=[0.1, 0.3])
    with pytest.raises(InputError, match="continuation_steps"):
        forward_kinematics(m, inverse_kinematics(m, m.home).actuated, continuation_steps=())
    with pytest.raises(InputError, match="^config must be a configuration name"):
        resolve_configuration(model, 3)  # type: ignore[arg-type]


@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=6, max_size=6))
def test_pose_validation_never_crashes(values: list[float]) -> None:
    m = machine_from_model(load_model("mmt"))
    try:
        inverse_kinematics(m, values)
    except (InputError, ConfigurationError):
        pass


def test_pose_from_degrees() -> None:
    np.testing.assert_allclose(
        pose_from_degrees([1, 2, 3, 90, 0, -180])[3:], [math.pi / 2, 0, -math.pi]
    )


@pytest.mark.parametrize(
    "override",
    ["link.length=1e300", "link.length=1e20", "geometry.tool_length=1e300",
     "kinematics.revolute_height=-1e10", "geometry.platform_radius=1e200"],
)  # fmt: skip
def test_absurd_geometry_is_an_input_error_naming_the_key(override: str) -> None:
    # link.length=1e300 made LAPACK's SVD fail (LinAlgError) inside the inverse kinematics
    from flexpkm.kinematics.pprs import MAX_LENGTH

    mdl = load_model("prototype3", [override])
    with pytest.raises(InputError, match=f"{override.split('=')[0]} must be within"):
        machine_from_model(mdl)
    with pytest.raises(InputError, match=f"{MAX_LENGTH:g} m"):
        resolve_configuration(mdl, "Home")


def test_non_finite_chain_geometry_is_a_configuration_error() -> None:
    # a chain built directly (bypassing machine_from_model's bound) with a link of 1e300 m:
    # every entry point reports the degenerate geometry, none warns or raises LinAlgError
    import dataclasses

    m = machine_from_model(load_model("prototype3"))
    bad = dataclasses.replace(m.chains[0], tip=np.array([-1e300, 0.0, 0.0]))
    m2 = dataclasses.replace(m, chains=(bad, *m.chains[1:]))
    qa = inverse_kinematics(m, m.home).actuated
    for call in (
        lambda: inverse_kinematics(m2, m2.home),
        lambda: forward_kinematics(m2, qa),
        lambda: jacobians(m2, m2.home),
    ):
        with pytest.raises(ConfigurationError, match="not finite"):
            call()
