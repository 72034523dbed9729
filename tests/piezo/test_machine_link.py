"""The smart link inside the machine (thesis section 5.4.2): plant, limits, collocation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla

from flexpkm.beams import EndCondition, solve_modes
from flexpkm.errors import ConfigurationError, InputError, ModelFileError
from flexpkm.fem import Element, Frame, Material, PointMass, Support, assemble, generic_section
from flexpkm.kinematics.pprs import joints_vector
from flexpkm.models import load_model, with_overrides
from flexpkm.piezo import build_smartlink, smartlink_beam, tip_properties
from flexpkm.piezo.machine_link import (
    build_pkm_link,
    insert_smart_link,
    pkm_link_family,
    pkm_link_frame,
    plant_from_frame,
)

MODEL = load_model("prototype3_smartlink", kind="pkmlink")
SMART = load_model("smartlink", kind="smartlink")
#: Table 5.2 [T] (thesis section 5.4.2) under the model file's names.
TABLE_5_2 = ("T52-Home", "T52-AA", "T52-BB", "T52-CC")


@pytest.fixture(scope="module")
def family() -> object:
    return pkm_link_family(MODEL, TABLE_5_2)


# ------------------------------------------------------------ limits: piezo's smart link


def test_free_tip_frame_equals_the_clamped_smart_link_of_piezo() -> None:
    """The FE smart link, clamped at x = 0 with piezo's tip mass at x = L, is
    ``piezo.build_smartlink`` (exact stepped-beam solver): frequencies and every residue
    of the 3 x 3 plant to 1e-6 (Euler-Bernoulli, 2 mm elements; FE error ~ h^4)."""
    ref = build_smartlink(SMART, n_modes=3)
    length = SMART.beam.length
    mass, inertia = tip_properties(SMART, 1.0)
    frame = Frame(
        np.array([[0.0, length], [0.0, 0.0], [0.0, 0.0]]),
        elements=(
            Element(
                (0, 1),
                generic_section(1e-4, 1e-9, 1e-9, 1e-9),
                Material(70e9, 2700.0),
                theory="euler-bernoulli",
                name="beam",
            ),
        ),
        point_masses=(PointMass(1, mass, np.eye(3) * inertia),),
        supports=(Support(0),),
        node_names=("base", "tip"),
    )
    slf = insert_smart_link(frame, "beam", SMART, bending_axis="z", element_length=0.002)
    plant = plant_from_frame(slf, fmax_hz=1000.0)
    res = plant.system.residues
    bending = np.flatnonzero(np.abs(res[0, 0]) > 1e-9 * np.abs(res[0, 0]).max())[:3]
    np.testing.assert_allclose(plant.omega[bending], ref.omega, rtol=1e-6)
    scale = np.abs(ref.residues).max(axis=(0, 1))
    assert np.all(np.abs(res[:, :, bending] - ref.residues) <= 1e-6 * scale)


def _clamped_pinned_reference(link: object, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Independent: piezo's stepped beam of the link, pinned at x = L, solved by the exact
    dynamic-stiffness solver; residues from the slopes as in ``build_smartlink``."""
    beam = dataclasses.replace(smartlink_beam(link), right=EndCondition.pinned())
    modes = solve_modes(beam, n)
    slk = build_smartlink(link, n_modes=1)  # the coefficients and spans of piezo
    d_act = np.diff(
        modes.evaluate(slk.actuator_spans.ravel(), derivative=1).reshape(-1, 2, n), axis=1
    )
    d_sen = np.diff(
        modes.evaluate(slk.sensor_spans.ravel(), derivative=1).reshape(-1, 2, n), axis=1
    )
    b = slk.actuator_coefficients[:, None] * d_act[:, 0, :]
    c = slk.sensor_gain * slk.sensor_coefficients[:, None] * d_sen[:, 0, :]
    return np.asarray(modes.omega[:n]), np.einsum("jr,kr->jkr", c, b)


def test_machine_with_rigid_ends_equals_the_clamped_pinned_smart_link() -> None:
    """Housings clamped, the smart link's revolute locked and the platform held: the
    link is clamped at its revolute and pinned at its spherical joint, and its plant is
    piezo's stepped beam with those ends (1e-6), whatever the rest of the machine."""
    model = with_overrides(MODEL, {"element_length": 0.002})
    slf = pkm_link_frame(model, "T52-AA", theory="euler-bernoulli", rigid_columns=True)
    joints = tuple(
        dataclasses.replace(jt, released=(), stiffness=None) if jt.name == "revolute 1" else jt
        for jt in slf.frame.joints
    )
    frame = dataclasses.replace(
        slf.frame, joints=joints, supports=(*slf.frame.supports, Support("C"))
    )
    plant = plant_from_frame(dataclasses.replace(slf, frame=frame), fmax_hz=13_000.0)
    res = plant.system.residues
    seen = np.flatnonzero(np.abs(res[0, 0]) > 1e-9 * np.abs(res[0, 0]).max())[:3]
    omega, ref = _clamped_pinned_reference(model.link, 3)
    np.testing.assert_allclose(plant.omega[seen], omega, rtol=1e-6)
    assert np.all(plant.link_strain_fraction[seen] > 1 - 1e-9)
    scale = np.abs(ref).max(axis=(0, 1))
    assert np.all(np.abs(res[:, :, seen] - ref) <= 1e-6 * scale)


# ---------------------------------------------------------------- collocation


@pytest.mark.parametrize("config", TABLE_5_2)
def test_collocated_in_every_configuration(config: str) -> None:
    """Each pair senses over its actuator (the preferred ch. 4 set): B = C^T up to a
    positive factor, so every residue is >= 0, the transmission zeros of the FE model
    (Cauchy: eigenvalues on the sensor's null space) interlace its poles, and the phase of
    the modal plant with its static correction stays in (-180, 0) deg over the band."""
    slf = pkm_link_frame(MODEL, config)
    fe = assemble(slf.frame)
    b, c = slf.ports(fe)
    K, M = fe.K.toarray(), fe.M.toarray()
    lam_max = (2 * np.pi * 3000.0) ** 2
    poles = sla.eigh(K, M, eigvals_only=True, subset_by_value=(0.0, lam_max))
    plant = build_pkm_link(MODEL, config)
    for j in range(slf.n_pairs):
        ratio = b[:, j] / np.linalg.norm(b[:, j]) - c[j] / np.linalg.norm(c[j])
        assert np.max(np.abs(ratio)) < 1e-12
        assert np.all(plant.residues(j + 1) >= -1e-14 * plant.residues(j + 1).max())
        null = sla.null_space(c[[j]])
        zeros = sla.eigh(
            null.T @ K @ null, null.T @ M @ null, eigvals_only=True, subset_by_value=(0.0, lam_max)
        )
        n = min(zeros.size, poles.size - 1)
        tol = 1e-9 * lam_max  # a mode the pair does not see: its zero cancels its pole
        assert np.all(poles[:n] <= zeros[:n] + tol)
        assert np.all(zeros[:n] <= poles[1 : n + 1] + tol)
        w = 2 * np.pi * np.linspace(1.0, 3000.0, 3001)
        g = plant.collocated_system(j + 1).frf(w)[0, 0]
        assert np.all(g.imag < 0)


# ------------------------------------------------------------ the fit to Fig. 5.13


def test_mode_sets_fall_in_the_ranges_of_fig_5_13(family: object) -> None:
    """Fig. 5.13 [T]: sets at 153-229 Hz, 368-465 Hz and 1296-1342 Hz over Table 5.2's
    configurations (the fitted model file, ``tests/reference/pkmlink_fit.py``)."""
    assert family.set_names == ("joint 1", "joint 2", "bending")
    assert np.all(family.inside_thesis_ranges())
    spread = family.spread()
    # the first set moves with the configuration (the links' angles to their revolutes),
    # the rail-carriage set hardly at all; the bending set by a few per cent
    assert spread[0] > 0.15 > 0.05 > spread[2] > spread[1]
    bending = family.set_index[:, 2]
    fractions = [p.link_strain_fraction[i] for p, i in zip(family.plants, bending, strict=True)]
    assert min(fractions) > 0.5  # the bending set is the smart link's own mode


def test_family_static_correction(family: object) -> None:
    """The family's G(0) is the FE model's exact static gain C K^-1 B (residual flexibility
    of every mode left out in the feed-through D >= 0)."""
    fam = family.family
    g0 = np.array([p.static_gain[0, 0] for p in family.plants])
    np.testing.assert_allclose(fam.dc_gain(), g0, rtol=1e-12)
    assert np.all(fam.feedthrough > 0)  # the left-out modes' residues are >= 0
    assert fam.is_collocated()
    assert fam.n_modes == 3 and fam.nominal == 0
    bare = pkm_link_family(MODEL, TABLE_5_2[:1], static_correction=False)
    assert bare.family.n_modes == 3 and np.all(bare.family.feedthrough == 0)
    assert bare.family.dc_gain()[0] < 0.5 * g0[0]  # the three sets carry < half of G(0)


def test_plots_delegate(family: object) -> None:
    assert family.plot() is not None
    assert family.plants[0].plot(pair=2) is not None


def test_damping_by_modal_strain_energy() -> None:
    plant = build_pkm_link(MODEL, "T52-Home")
    zl, zo = MODEL.zeta_link, MODEL.zeta_machine
    s = plant.link_strain_fraction
    np.testing.assert_allclose(plant.zeta, s * zl + (1 - s) * zo, rtol=1e-12)
    same = with_overrides(MODEL, {"link.damping.zeta": zo})
    np.testing.assert_allclose(build_pkm_link(same, "T52-Home").zeta, zo, rtol=1e-12)


def test_joints_and_pose_give_the_named_configuration() -> None:
    named = build_pkm_link(MODEL, "T52-AA")
    joints = joints_vector([15.0, -15.0, 15.0], [0.0, 0.0, -0.020])  # Table 5.2 [T]
    by_joints = build_pkm_link(MODEL, joints=joints)
    np.testing.assert_allclose(by_joints.omega, named.omega, rtol=1e-10)
    np.testing.assert_allclose(by_joints.residues(), named.residues(), rtol=1e-8, atol=1e-12)
    assert named.configuration is not None
    by_pose = build_pkm_link(MODEL, pose=named.configuration.state.pose)
    np.testing.assert_allclose(by_pose.omega, named.omega, rtol=1e-8)


# ------------------------------------------------------------------ bad input


def test_bad_input() -> None:
    with pytest.raises(ConfigurationError, match="unknown configuration 'XX'"):
        build_pkm_link(MODEL, "XX")
    with pytest.raises(InputError, match="link 2 of 'prototype3_smartlink' is not a smart link"):
        build_pkm_link(MODEL, "T52-Home", link=2)
    with pytest.raises(InputError, match="link must be <= 3"):
        build_pkm_link(MODEL, "T52-Home", link=4)
    with pytest.raises(InputError, match="model must be a PKMLinkModel"):
        build_pkm_link(SMART, "T52-Home")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="no flexible mode below"):
        build_pkm_link(MODEL, "T52-Home", fmax_hz=1.0)
    with pytest.raises(InputError, match="pair must be <= 3"):
        pkm_link_family(MODEL, ["T52-Home"], pair=4)
    with pytest.raises(InputError, match="at least one configuration"):
        pkm_link_family(MODEL, [])
    with pytest.raises(ModelFileError, match="link.beam.length must equal machine.link.length"):
        with_overrides(MODEL, {"link.beam.length": 0.2})
    with pytest.raises(ModelFileError, match="chain must be a chain of the machine"):
        with_overrides(MODEL, {"chain": 5})
    with pytest.raises(ConfigurationError, match="no mode of set 'bending'"):
        pkm_link_family(
            with_overrides(MODEL, {"mode_sets.3.search_hz": [6000.0, 7000.0]}), ["T52-Home"]
        )
