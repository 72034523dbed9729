"""Editing frame members and joints: stepped members, joint springs."""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.analysis.modal import modal_analysis
from flexpkm.errors import InputError
from flexpkm.fem import Element, Frame, Joint, Material, Support, assemble, rectangle
from flexpkm.fem.members import member_length, split_member, with_joint_stiffness

STEEL = Material(205e9, 7850.0, 0.29)
SEC = rectangle(0.02, 0.01)


def _cantilever(n_sub: int = 12) -> Frame:
    return Frame(
        np.array([[0.0, 0.3], [0.0, 0.0], [0.0, 0.0]]),
        elements=(Element(("root", "tip"), SEC, STEEL, n_sub=n_sub, name="arm"),),
        supports=(Support(0),),
        node_names=("root", "tip"),
    )


def test_split_into_equal_parts_is_the_same_member() -> None:
    """Splitting a member into segments of its own section changes nothing: the same mesh
    gives the same modes (to round-off)."""
    frame = _cantilever()
    ref = modal_analysis(assemble(frame), 6).omega
    split = split_member(
        frame, "arm", [0.0, 0.1, 0.25, 0.3], [(SEC, STEEL)] * 3, element_length=0.025
    )
    assert split.nodes == ("root", "arm:1", "arm:2", "tip")
    assert [e.n_sub for e in split.frame.elements] == [4, 6, 2]
    np.testing.assert_allclose(modal_analysis(assemble(split.frame), 6).omega, ref, rtol=1e-10)
    np.testing.assert_allclose(split.frame.nodes[:, 2], [0.1, 0.0, 0.0])
    assert member_length(split.frame, 1) == pytest.approx(0.15)


def test_a_stiffer_segment_raises_the_frequencies() -> None:
    frame = _cantilever()
    ref = modal_analysis(assemble(frame), 2).omega
    thick = rectangle(0.02, 0.015)
    split = split_member(frame, 0, [0.0, 0.1, 0.3], [(thick, STEEL), (SEC, STEEL)])
    assert np.all(modal_analysis(assemble(split.frame), 2).omega > ref)


def test_split_member_bad_input() -> None:
    frame = _cantilever()
    with pytest.raises(InputError, match="stations must run from 0"):
        split_member(frame, "arm", [0.0, 0.2], [(SEC, STEEL)])
    with pytest.raises(InputError, match="strictly ascending"):
        split_member(frame, "arm", [0.0, 0.2, 0.1, 0.3], [(SEC, STEEL)] * 3)
    with pytest.raises(InputError, match="one entry per segment"):
        split_member(frame, "arm", [0.0, 0.1, 0.3], [(SEC, STEEL)])
    with pytest.raises(InputError, match="exactly one member"):
        split_member(frame, "nope", [0.0, 0.3], [(SEC, STEEL)])
    with pytest.raises(InputError, match="already used"):
        split_member(
            split_member(frame, "arm", [0.0, 0.1, 0.3], [(SEC, STEEL)] * 2).frame,
            1,
            [0.0, 0.1, 0.2],
            [(SEC, STEEL)] * 2,
            node_prefix="arm:",
        )


def test_joint_stiffness_closes_a_mechanism() -> None:
    """A pinned (revolute) arm is a mechanism; a spring k on the hinge gives the rigid
    rocking mode omega^2 = k / J_root (J = m L^2 / 3 of the uniform arm) when the arm is
    much stiffer than the spring (here 700 times: 0.07 % low)."""
    nodes = np.array([[0.0, 0.0, 0.3], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    frame = Frame(
        nodes,
        elements=(Element((1, 2), SEC, STEEL, name="arm"),),
        joints=(Joint(0, 1, "revolute", [0.0, 0.0, 1.0], name="hinge"),),
        supports=(Support(0),),
        node_names=("ground", "root", "tip"),
    )
    assert modal_analysis(assemble(frame), 1).rigid_modes == 1
    k = 5.0
    sprung = with_joint_stiffness(frame, ["hinge"], "rx", k)
    modes = modal_analysis(assemble(sprung), 1)
    assert modes.rigid_modes == 0
    mass = STEEL.density * SEC.area * 0.3
    assert modes.omega[0] == pytest.approx(np.sqrt(k / (mass * 0.3**2 / 3)), rel=1e-3)
    with pytest.raises(InputError, match="unknown joint"):
        with_joint_stiffness(frame, ["knee"], "rx", k)
    with pytest.raises(InputError, match="does not release 'ry'"):
        with_joint_stiffness(frame, ["hinge"], "ry", k)
    with pytest.raises(InputError, match="stiffness must be >= 0"):
        with_joint_stiffness(frame, ["hinge"], "rx", -1.0)
