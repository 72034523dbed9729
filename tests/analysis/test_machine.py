"""Configuration and redundancy FRF studies (thesis Table 3.3, Figs 3.13–3.16, 3.19–3.20).

References: the peak amplitudes and the dominant frequency against a 40 000-point
evaluation of the same modal receptance (recomputed here; issue 15's rule for peaks);
the redundancy study must keep the tool pose and change the joint configuration (IK).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.analysis.dynamic_stiffness import frf_modal
from flexpkm.analysis.machine import configuration_frfs, redundancy_frfs
from flexpkm.analysis.modal import modal_analysis
from flexpkm.errors import InputError
from flexpkm.fem import assemble
from flexpkm.fem.pkm import machine_frame
from flexpkm.kinematics import resolve_configuration
from flexpkm.models import load_model


def test_configuration_frfs_peaks() -> None:
    model = load_model("prototype2")
    w = 2 * np.pi * np.linspace(5.0, 600.0, 400)
    res = configuration_frfs(model, ["Home", "AA"], w, n_modes=20)
    assert res.configurations == ("Home", "AA")
    for k, (name, frf) in enumerate(zip(res.configurations, res.frfs, strict=True)):
        mag = np.abs(np.diagonal(frf.H, axis1=0, axis2=1))
        # located between the frequencies: at or above the grid's maxima, and within
        # 0.1 % of a 40 000-point evaluation of the same modal receptance (issue 15)
        assert np.all(res.peak_amplitude[:, k] >= mag.max(axis=0) * (1 - 1e-12))
        modal = modal_analysis(assemble(machine_frame(model, name).frame), 20)
        dense = frf_modal(modal, 2 * np.pi * np.linspace(5.0, 600.0, 40_000))
        ref = np.abs(np.diagonal(dense.H, axis1=0, axis2=1)).max(axis=0)
        np.testing.assert_allclose(res.peak_amplitude[:, k], ref, rtol=1e-3)
        assert np.all(res.peak_amplitude[:, k] >= ref * (1 - 1e-9))
        j = int(np.argmax(ref))
        assert res.dominant_direction[k] == "xyz"[j]
        f_ref = dense.freq_hz[int(np.argmax(np.abs(dense.H[j, j])))]
        assert res.dominant_hz[k] == pytest.approx(f_ref, rel=1e-3)
        assert res.first_mode_hz[k] == pytest.approx(frf.modes_hz[0])
    assert res.to_dict()["dominant_direction"] == list(res.dominant_direction)
    # distinct modes: a subsequence of the modes with no two within 1e-4 of each other
    for k, frf in enumerate(res.frfs):
        d = res.distinct_modes_hz(k)
        assert set(d) <= set(frf.modes_hz) and d[0] == frf.modes_hz[0]
        assert np.all(np.diff(d) > 1e-4 * d[1:])
        assert all(np.min(np.abs(d - f) / f) <= 1e-4 for f in frf.modes_hz)
    with pytest.raises(InputError, match="k must be in 0..1"):
        res.distinct_modes_hz(2)
    with pytest.raises(InputError, match="no configurations"):
        configuration_frfs(model, [])
    one = configuration_frfs(model, "AA", w, n_modes=20)  # a bare name is one configuration
    assert one.configurations == ("AA",)
    np.testing.assert_allclose(one.peak_amplitude[:, 0], res.peak_amplitude[:, 1])
    with pytest.raises(InputError, match="configurations must be names"):
        configuration_frfs(model, [1, 2], w)  # type: ignore[list-item]
    with pytest.raises(InputError, match="^omega"):
        configuration_frfs(model, ["AA"], [-1.0])
    with pytest.raises(InputError, match="^n_modes"):
        configuration_frfs(model, ["AA"], w, n_modes=0)


def test_redundancy_frfs_same_tool_pose_other_joints() -> None:
    model = load_model("prototype3")
    pose = [0.005, 0.0, 0.30, np.deg2rad(5.0), 0.0, 0.0]  # x, y, z [m], a, b, c [rad]
    rolls = np.deg2rad([-15.0, 15.0])
    w = 2 * np.pi * np.linspace(5.0, 400.0, 100)
    res = redundancy_frfs(model, pose, rolls, w, n_modes=12)
    assert res.configurations == ("c=-15 deg", "c=15 deg")
    a = resolve_configuration(model, pose=[*pose[:5], rolls[0]])
    b = resolve_configuration(model, pose=[*pose[:5], rolls[1]])
    np.testing.assert_allclose(a.state.pose[:5], b.state.pose[:5])  # same tool position/axis
    np.testing.assert_allclose([a.state.pose[5], b.state.pose[5]], rolls, rtol=1e-14)
    assert np.max(np.abs(a.theta_deg - b.theta_deg)) > 5.0  # other joint configuration
    # the roll redistributes the directional dynamic stiffness
    assert not np.allclose(res.peak_amplitude[:, 0], res.peak_amplitude[:, 1], rtol=0.1)
    with pytest.raises(InputError, match="rolls must contain"):
        redundancy_frfs(model, pose, [])


def test_prototype_results_against_the_thesis() -> None:
    """Thesis comparisons that the model files were built to reproduce (their [E] notes):

    * prototype II, Table 3.3: the dominant-mode frequencies rank AA > Home > CC > BB
      (104.9, 130.3, 100.1, 102.3 Hz); the values themselves are not reproduced
      (model: ~77 / 177 / 45 / 69 Hz, [E] dimensions);
    * prototype III, Fig. 3.15: first mode 85 Hz (the platform mass was chosen for it,
      so this checks the fit) and a second, distinct mode at 157 Hz, which is a prediction
      (model: 171 Hz, 9 % high).
    """
    from flexpkm.analysis.machine import configuration_frfs
    from flexpkm.report.sections.s03_prototypes import THESIS_P3_HOME, THESIS_TABLE_3_3

    w = 2 * np.pi * np.linspace(1.0, 400.0, 800)
    p2 = configuration_frfs(load_model("prototype2"), list(THESIS_TABLE_3_3), w)
    ours = dict(zip(p2.configurations, p2.dominant_hz, strict=True))
    assert sorted(ours, key=ours.__getitem__) == sorted(
        THESIS_TABLE_3_3, key=THESIS_TABLE_3_3.__getitem__
    )
    p3 = configuration_frfs(load_model("prototype3"), ["Home"], w)
    f1, f2 = p3.distinct_modes_hz(0)[:2]
    assert f1 == pytest.approx(THESIS_P3_HOME[0], rel=0.02)
    assert 1.0 < f2 / THESIS_P3_HOME[1] < 1.15


ARCHITECTURES = ("arch_3pprs", "arch_eclipse", "arch_alizade", "arch_glozman")


def test_the_architecture_models_follow_one_sizing_rule() -> None:
    """Thesis section 3.3.2 compares the machines for one task; the sizing rule of the model
    files: prototype III's link tube, platform and masses, the same Home, every link at the
    same elevation at Home, and every architecture reaches the whole workspace W."""
    import math

    from flexpkm.analysis.machine import ARCHITECTURE_WORKSPACE, joint_ranges, workspace_poses
    from flexpkm.kinematics import inverse_kinematics, machine_from_model

    p3 = load_model("prototype3")
    for name in ARCHITECTURES:
        m = load_model(name)
        assert (m.link.outer_diameter, m.link.inner_diameter) == (
            p3.link.outer_diameter,
            p3.link.inner_diameter,
        )
        assert m.masses.platform_spindle == p3.masses.platform_spindle
        assert m.geometry.platform_radius == p3.geometry.platform_radius
        machine = machine_from_model(m)
        np.testing.assert_allclose(machine.home, machine_from_model(p3).home)
        home = inverse_kinematics(machine, machine.home)
        np.testing.assert_allclose(np.rad2deg(home.passive), 52.50, atol=0.01)
        W = workspace_poses(machine.home, ARCHITECTURE_WORKSPACE)
        assert W.shape == (3**6, 6)
        for x in W:  # within the joint limits everywhere in W
            inverse_kinematics(machine, x)
        rng = joint_ranges(m, W)
        th = math.radians(m.kinematics.theta_range_deg[1])  # type: ignore[union-attr]
        assert np.all(np.abs(rng[0::2]) <= th)


@pytest.mark.slow
def test_architecture_comparison_at_home() -> None:
    """Invariants of the comparison: each minimum stiffness is the exact one (never above
    the grid's, within 0.1 % of it), x and y agree at the three-fold symmetric Home, the
    rankings order the stiffnesses; the thesis's claims are evaluated, not assumed."""
    from flexpkm.analysis.machine import compare_architectures

    w = 2 * np.pi * np.linspace(1.0, 1000.0, 20_000)
    cmp = compare_architectures([load_model(n) for n in ARCHITECTURES], omega=w)
    assert cmp.architectures == ("3xPPRS", "Eclipse", "Alizade", "Glozman-Shoham")
    for k, frf in enumerate(cmp.frfs):
        grid = frf.min_dynamic_stiffness()
        for i, d in enumerate("xyz"):
            assert cmp.k_min[k, i] <= grid[d] * (1 + 1e-12)
            assert cmp.k_min[k, i] == pytest.approx(grid[d], rel=1e-3)
        assert cmp.k_min[k, 0] == pytest.approx(cmp.k_min[k, 1], rel=1e-9)
    for i, d in enumerate("xyz"):
        order = [cmp.architectures.index(a) for a in cmp.ranking(d)]
        assert np.all(np.diff(cmp.k_min[order, i]) <= 0)
    claims = cmp.thesis_claims()
    assert set(claims) == {
        "3xPPRS stiffest in x",
        "3xPPRS stiffest in y",
        "Eclipse stiffer in z",
        "Alizade stiffer in z",
    }
    d = cmp.to_dict()
    assert d["thesis_claims"] == claims and d["ranking"]["z"] == list(cmp.ranking("z"))
    with pytest.raises(InputError, match="direction must be"):
        cmp.ranking("q")


def test_two_fidelities_rank_the_configurations() -> None:
    """Fig. 3.16: the simplified model (rigid interfaces, one element per member) has far
    fewer dofs; the Spearman coefficient is scipy's on the returned peaks."""
    from scipy.stats import spearmanr

    from flexpkm.analysis.machine import compare_fidelities

    names = ["Home", "AA", "BB", "CC"]
    res = compare_fidelities(
        load_model("prototype3"), load_model("prototype3_simplified"), names, n_modes=12
    )
    assert res.configurations == tuple(names)
    assert res.detailed.shape == res.simplified.shape == (3, 4)
    for i in range(3):
        assert res.spearman[i] == pytest.approx(spearmanr(res.detailed[i], res.simplified[i])[0])
    assert res.n_dof_simplified < res.n_dof_detailed / 2
    assert res.cost_ratio > 0 and set(res.to_dict()["spearman"]) == {"x", "y", "z"}
    with pytest.raises(InputError, match="at least two"):
        compare_fidelities(load_model("prototype3"), load_model("prototype3_simplified"), ["Home"])
