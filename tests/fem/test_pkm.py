"""Whole-machine frame models of the 3×PPRS PKMs (flexpkm.fem.pkm).

References are invariants: kinematic closure of the mesh, mass bookkeeping, Rayleigh's
constraint theorem (adding a constraint never lowers a natural frequency; Courant–Fischer,
e.g. Meirovitch, *Principles and Techniques of Vibrations* (1997) section 5.6), and
convergence of a stiff servo/bearing spring to the locked joint.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flexpkm.analysis.modal import modal_analysis
from flexpkm.errors import ConfigurationError, InputError
from flexpkm.fem import Joint, assemble
from flexpkm.fem.pkm import link_mass_ratio_model, machine_frame
from flexpkm.models import load_model, with_overrides

ARCH = ("arch_3pprs", "arch_eclipse", "arch_alizade", "arch_glozman")


@pytest.mark.parametrize(
    "name", ["mmt", "prototype2", "prototype3", "prototype3_simplified", *ARCH]
)
def test_every_configuration_builds_without_mechanisms(name: str) -> None:
    model = load_model(name, kind="pkm")
    for c in model.configurations:
        mf = machine_frame(model, c.name)
        fe = assemble(mf.frame)
        modes = modal_analysis(fe, 6)
        assert modes.rigid_modes == 0  # supports + joints leave no mechanism
        assert modes.sturm_checked
        fr = mf.frame
        # kinematic closure: link members have exactly the link length (a strut's: the
        # length at q = 0 plus its extension q)
        strut = model.kinematics.slide == "strut"  # type: ignore[union-attr]
        for i in range(1, model.n_chains + 1):
            B = fr.nodes[:, fr.node_index(f"B{i}")]
            S = fr.nodes[:, fr.node_index(f"S{i}")]
            length = model.link.length + (mf.configuration.slide[i - 1] if strut else 0.0)
            assert math.isclose(float(np.linalg.norm(S - B)), length, rel_tol=1e-12)
        tcp = fr.nodes[:, fr.node_index("tcp")]
        np.testing.assert_allclose(tcp, mf.configuration.state.pose[:3], atol=1e-15)


def test_mass_bookkeeping_mmt() -> None:
    """Frame mass = links + columns (beams) + Table 2.2 lumped masses."""
    model = load_model("mmt", kind="pkm")
    mf = machine_frame(model, "Home")
    col = model.structure.columns[0]
    col_mass = model.materials[col.material].density * col.width * col.depth * col.height
    m = model.masses
    expected = (
        3 * model.link_mass
        + 3 * col_mass
        + 3 * (m.circular_actuator + m.vertical_actuator)
        + m.platform_spindle
    )
    assert math.isclose(mf.frame.total_mass, expected, rel_tol=1e-12)
    # the 0.40 m x 30 x 30 mm aluminium column reproduces Table 2.2's 0.976 kg within 0.5 %
    assert abs(col_mass - 0.976) / 0.976 < 0.005


def _freqs(frame, n=8):  # type: ignore[no-untyped-def]
    return modal_analysis(assemble(frame), n).omega


def test_locking_the_spherical_joints_never_lowers_a_frequency() -> None:
    mf = machine_frame(load_model("prototype3", kind="pkm"), "AA")
    free = _freqs(mf.frame)
    locked_joints = tuple(
        dataclasses.replace(j, kind="fixed", released=()) if j.kind == "spherical" else j
        for j in mf.frame.joints
    )
    locked = _freqs(dataclasses.replace(mf.frame, joints=locked_joints))
    assert np.all(locked >= free * (1 - 1e-10))
    assert locked[0] > 1.05 * free[0]  # and the joints matter


def test_stiff_servo_converges_to_locked_slide() -> None:
    base = load_model("prototype3", kind="pkm")
    locked = _freqs(machine_frame(base, "Home").frame)
    prev = None
    for k in (1e8, 1e10, 1e12):
        m = with_overrides(base, {"structure.servo_stiffness": k})
        w = _freqs(machine_frame(m, "Home").frame)
        assert np.all(w <= locked * (1 + 1e-9))  # a spring is softer than a lock
        err = float(np.max(np.abs(w - locked) / locked))
        if prev is not None:
            assert err < prev
        prev = err
    assert prev is not None and prev < 1e-4


def test_bearing_stiffness_converges_to_rigid_joints() -> None:
    base = load_model("mmt", kind="pkm")
    rigid = _freqs(machine_frame(base, "Home").frame)
    stiff = with_overrides(base, {"structure.revolute_stiffness": 1e13})
    w = _freqs(machine_frame(stiff, "Home").frame)
    np.testing.assert_allclose(w, rigid, rtol=1e-4)
    soft_model = with_overrides(base, {"structure.revolute_stiffness": 1e6})
    soft = _freqs(machine_frame(soft_model, "Home").frame)
    assert np.all(soft <= rigid * (1 + 1e-9))


def test_three_fold_symmetry_of_mmt_home() -> None:
    """At the symmetric Home pose the 120-deg symmetry gives repeated frequency pairs."""
    w = _freqs(machine_frame(load_model("mmt", kind="pkm"), "Home").frame, 12)
    rel = np.diff(w) / w[1:]
    assert np.sum(rel < 1e-6) >= 3


def test_link_directions_are_orthonormal() -> None:
    mf = machine_frame(load_model("prototype2", kind="pkm"), "CC")
    for i in range(3):
        a, b = mf.in_plane[:, i], mf.out_of_plane[:, i]
        B = mf.frame.nodes[:, mf.frame.node_index(f"B{i + 1}")]
        S = mf.frame.nodes[:, mf.frame.node_index(f"S{i + 1}")]
        e = (S - B) / np.linalg.norm(S - B)
        np.testing.assert_allclose([a @ a, b @ b, a @ b, a @ e, b @ e], [1, 1, 0, 0, 0], atol=1e-12)


def test_mass_ratio_model() -> None:
    model = load_model("mmt", kind="pkm")
    m2 = link_mass_ratio_model(model, 2.0 / 3.0)
    assert math.isclose(m2.mass_ratio, 2.0 / 3.0, rel_tol=1e-12)
    with pytest.raises(InputError, match="mass_ratio"):
        link_mass_ratio_model(model, -1.0)


def test_bad_configurations() -> None:
    model = load_model("mmt", kind="pkm")
    with pytest.raises(ConfigurationError, match="unknown configuration"):
        machine_frame(model, "ZZ")
    low = with_overrides(model, {"structure.columns.1.height": 0.3})
    with pytest.raises(ConfigurationError, match="outside its column"):
        machine_frame(low, "Home")
    with pytest.raises(ConfigurationError, match="unreachable"):
        machine_frame(model, pose=[0.4, 0, 0.135, 0, 0, 0])
    with pytest.raises(InputError, match="at most one of config, joints, pose"):
        machine_frame(model, "Home", pose=[0.0, 0.0, 0.135])
    with pytest.raises(InputError, match="at most one"):
        machine_frame(model, machine_frame(model).configuration, joints=[0.0] * 6)
    with pytest.raises(InputError, match="theory must be one of"):
        machine_frame(model, "Home", theory="bernoulli")
    with pytest.raises(InputError, match="tcp_dofs must be 3 or 6"):
        machine_frame(model, "Home", tcp_dofs=4)
    with pytest.raises(InputError, match="link_elements must be >= 1"):
        machine_frame(model, "Home", link_elements=-2)


def test_configuration_by_name_joints_or_pose_gives_one_frame() -> None:
    """The three ways to give a configuration (SI joints and pose) build the same mesh."""
    model = load_model("prototype3")
    by_name = machine_frame(model, "AA")
    st = by_name.configuration.state
    by_joints = machine_frame(model, joints=st.actuated)  # theta1 [rad], q1 [m], ...
    by_pose = machine_frame(model, pose=st.pose)  # x, y, z [m], a, b, c [rad]
    for mf in (by_joints, by_pose):
        np.testing.assert_allclose(mf.frame.nodes, by_name.frame.nodes, atol=1e-12)
    # a 3-axis machine takes a tool position with the home orientation
    mmt = load_model("mmt")
    home = machine_frame(mmt, "Home")
    tcp = home.configuration.state.pose[:3]
    np.testing.assert_allclose(machine_frame(mmt, pose=tcp).frame.nodes, home.frame.nodes)


def test_joint_type_is_fem_joint() -> None:
    mf = machine_frame(load_model("mmt", kind="pkm"), "Home")
    kinds = sorted({j.kind for j in mf.frame.joints if isinstance(j, Joint)})
    assert kinds == ["revolute", "spherical"]


@pytest.mark.parametrize("name", ["mmt", "prototype2", "prototype3", *ARCH])
def test_machine_mesh_of_the_model_file_is_converged(name: str) -> None:
    """The mesh of each model file (``link_elements``, ``column_elements``) meets the issue's
    0.1 % criterion for the whole machine: the first 20 modes lie within 0.1 % above those
    of a mesh refined four times (conforming elements: the coarse mesh is an upper bound;
    the h^4 rate of tests/fem/test_convergence.py puts the refined mesh's own error at
    1/256 of the coarse one's)."""
    base = load_model(name, kind="pkm")
    s = base.structure
    assert s is not None
    fine = with_overrides(
        base,
        {
            "structure.link_elements": 4 * s.link_elements,
            "structure.column_elements": 4 * s.column_elements,
        },
    )
    w0 = modal_analysis(assemble(machine_frame(base, "Home").frame), 20)
    w1 = modal_analysis(
        assemble(machine_frame(fine, "Home").frame),
        w0.n_modes,
        complete_clusters=False,
    ).omega
    err = w0.omega / w1 - 1.0
    assert np.all(err > -1e-9), err
    assert err.max() <= 1e-3, err


def test_radial_arm_and_strut_chains() -> None:
    """The Glozman-Shoham reading hangs each revolute on a horizontal arm from a hub on the
    base axis (its mass is the arm's beam mass), the Alizade reading makes the link an
    actuated strut whose servo spring acts along it; a stiff servo converges to the locked
    strut from below (Rayleigh's constraint theorem)."""
    glz = load_model("arch_glozman", kind="pkm")
    mf = machine_frame(glz, "Home")
    fr = mf.frame
    col = glz.structure.columns[0]  # type: ignore[union-attr]
    for i in range(1, 4):
        F = fr.nodes[:, fr.node_index(f"F{i}")]
        H = fr.nodes[:, fr.node_index(f"H{i}")]
        T = fr.nodes[:, fr.node_index(f"T{i}")]
        np.testing.assert_allclose(F, [0.0, 0.0, H[2]], atol=1e-15)  # hub on the axis
        assert math.isclose(float(np.linalg.norm(T - F)), col.height, rel_tol=1e-12)
        assert abs(float(np.cross(T - F, H - F)[2])) < 1e-12  # revolute on the arm
    arm = glz.materials[col.material].density * col.width * col.depth * col.height  # type: ignore[operator]
    m = glz.masses
    expected = 3 * glz.link_mass + 3 * arm + 3 * (m.circular_actuator + m.vertical_actuator)
    assert math.isclose(fr.total_mass, expected + m.platform_spindle, rel_tol=1e-12)
    ali = load_model("arch_alizade", kind="pkm")
    locked = modal_analysis(assemble(machine_frame(ali, "Home").frame), 8).omega
    prev = 0.0
    for k in (1e7, 1e9, 1e12):
        w = modal_analysis(
            assemble(
                machine_frame(with_overrides(ali, {"structure.servo_stiffness": k}), "Home").frame
            ),
            8,
        ).omega
        assert np.all(w <= locked * (1 + 1e-9)) and w[0] >= prev
        prev = float(w[0])
    np.testing.assert_allclose(w, locked, rtol=1e-4)
    mf = machine_frame(with_overrides(ali, {"structure.servo_stiffness": 1e7}), "Home")
    slides = [j for j in mf.frame.joints if j.kind == "prismatic"]
    for j, i in zip(slides, range(1, 4), strict=True):
        B = mf.frame.nodes[:, mf.frame.node_index(f"B{i}")]
        S = mf.frame.nodes[:, mf.frame.node_index(f"S{i}")]
        e = (S - B) / np.linalg.norm(S - B)
        assert abs(abs(float(np.asarray(j.axis) @ e)) - 1.0) < 1e-12  # along the strut
    short = with_overrides(glz, {"structure.columns.1.height": 0.1})
    with pytest.raises(ConfigurationError, match="outside its arm"):
        machine_frame(short, "Home")
