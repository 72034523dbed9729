"""Sweep specifications: validation, the points they define, block shapes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from flexpkm.errors import InputError, ModelFileError
from flexpkm.kinematics import machine_from_model
from flexpkm.models import load_model
from flexpkm.sweep import (
    Axis,
    JointGrid,
    PoseGrid,
    PoseList,
    SweepSpec,
    TCPResponse,
    chunk_shape,
)
from tests.sweep._helpers import small_spec


def test_joint_grid_points_keep_unnamed_joints_at_home() -> None:
    spec = small_spec()
    assert spec.dims == ("q1", "theta1")
    assert spec.shape == (3, 3)
    assert spec.n_points == 9
    home = np.zeros(6)  # Table 3.2: Home is all joints at zero
    p = spec.point((2, 0))
    assert p.pose is None
    assert p.joints is not None
    expect = np.array(home, dtype=float)
    expect[1], expect[0] = 0.05, np.deg2rad(-10.0)  # q1, theta1 (names theta1, q1, ...)
    np.testing.assert_array_equal(p.joints, expect)


def test_pose_grid_and_pose_list_points() -> None:
    model = load_model("prototype3")
    grid = PoseGrid((Axis("x", [0.0, 0.01], "m"), Axis("c", np.deg2rad([0.0, 5.0]), "rad")))
    spec = SweepSpec(model, grid)
    home = machine_from_model(model).home  # the model file's home_pose
    p = spec.point((1, 1))
    assert p.pose is not None
    np.testing.assert_array_equal(p.pose[[1, 2, 3, 4]], home[[1, 2, 3, 4]])
    assert (p.pose[0], p.pose[5]) == (0.01, np.deg2rad(5.0))
    poses = np.array([[0.0, 0.0, 0.3, 0.0, 0.0, 0.0], [0.01, 0.0, 0.3, 0.1, 0.0, 0.2]])
    lst = SweepSpec(model, PoseList(poses, Axis("c", [0.0, 0.3], "rad")))
    assert lst.dims == ("point", "c")
    assert lst.shape == (2, 2)
    q = lst.point((1, 1)).pose
    assert q is not None
    np.testing.assert_array_equal(q, [0.01, 0.0, 0.3, 0.1, 0.0, 0.3])


def test_parameter_axes_come_first_and_apply_overrides() -> None:
    base = small_spec(2, 2)
    spec = SweepSpec(
        base.model,
        base.configurations,
        (Axis("link.outer_diameter", [0.02, 0.022]),),
        base.analysis,
    )
    assert spec.dims == ("link.outer_diameter", "q1", "theta1")
    assert spec.model_at((1, 0, 0)).link.outer_diameter == 0.022
    assert spec.model_at((0, 1, 1)).link.outer_diameter == 0.02
    assert spec.fingerprint != base.fingerprint


def test_fingerprint_is_the_identity_of_the_sweep() -> None:
    a, b = small_spec(), small_spec()
    assert a.fingerprint == b.fingerprint  # equal specifications, equal identity
    assert small_spec(q_hi=0.04).fingerprint != a.fingerprint
    other = SweepSpec(a.model, a.configurations, analysis=TCPResponse(n_modes=9, n_freq=100))
    assert other.fingerprint != a.fingerprint
    assert a.to_dict()["model"]["name"] == "prototype3"


def test_bad_specifications_are_one_clear_error() -> None:
    model = load_model("prototype3")
    with pytest.raises(InputError, match=r"unknown joint 'q7'.*theta1, q1"):
        SweepSpec(model, JointGrid((Axis("q7", [0.0]),)))
    with pytest.raises(InputError, match="at least one axis"):
        JointGrid(())
    with pytest.raises(InputError, match="twice"):
        JointGrid((Axis("q1", [0.0]), Axis("q1", [0.1])))
    with pytest.raises(InputError, match="non-empty"):
        Axis("q1", [])
    with pytest.raises(InputError, match="finite"):
        Axis("q1", [0.0, np.nan])
    with pytest.raises(InputError, match="pose grid axis"):
        PoseGrid((Axis("q1", [0.0]),))
    with pytest.raises(InputError, match=r"shape \(n_points, 6\)"):
        PoseList(np.zeros((2, 5)))
    with pytest.raises(ModelFileError):
        SweepSpec(model, JointGrid((Axis("q1", [0.0]),)), (Axis("link.length", [-1.0]),))
    with pytest.raises(InputError, match="at most"):
        SweepSpec(model, JointGrid(tuple(Axis(n, np.zeros(1000)) for n in ("q1", "q2", "q3"))))


@given(
    shape=st.lists(st.integers(1, 40), min_size=1, max_size=4).map(tuple),
    target=st.integers(1, 200),
)
def test_chunk_shape_tiles_the_sweep(shape: tuple[int, ...], target: int) -> None:
    ch = chunk_shape(shape, target)
    assert len(ch) == len(shape)
    assert all(1 <= c <= n for c, n in zip(ch, shape, strict=True))
    assert math.prod(ch) <= max(target, 1)
    # trailing dimensions are taken whole before a leading one is split
    for k in range(len(shape) - 1):
        if ch[k] > 1:
            assert all(c == n for c, n in zip(ch[k + 1 :], shape[k + 1 :], strict=True))
