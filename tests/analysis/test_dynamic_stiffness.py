"""TCP receptance and dynamic stiffness: reciprocity, modal = direct, static limit, SDOF.

References: Maxwell-Betti reciprocity (symmetric M, C, K give H = Hᵀ); thesis eqs.
(3.2)-(3.3) (modal superposition and direct harmonic solution agree when every mode is
kept and damping is classical); static limit H(0) = P K^-1 Pᵀ; single-dof receptance
peak |H|max = 1 / (2 zeta sqrt(1 - zeta^2) k) at omega_n sqrt(1 - 2 zeta^2)
(Ewins 2000, section 2.2; Chopra 4th ed. eq. 3.2.13).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from flexpkm.analysis.dynamic_stiffness import (
    FRFResult,
    frf_direct,
    frf_modal,
    rayleigh_coefficients,
)
from flexpkm.analysis.modal import modal_analysis
from flexpkm.errors import InputError
from flexpkm.fem import Frame, OutputPoint, PointMass, Support, assemble
from tests.fem._helpers import member, random_frame

RAYLEIGH = (20.0, 2e-6)


@settings(max_examples=15)
@given(st.integers(0, 10_000), st.booleans())
def test_reciprocity_and_modal_equals_direct(seed: int, rotations: bool) -> None:
    fe = assemble(random_frame(seed, joints=True, springs=True))
    modes = modal_analysis(fe, fe.n_dof, rayleigh=RAYLEIGH)  # every mode
    w1 = modes.omega[0]
    w = np.array([0.3, 0.9, 1.0, 1.1, 2.5, 7.0]) * w1
    Hm = frf_modal(modes, w, rotations=rotations).H
    Hd = frf_direct(fe, w, rotations=rotations, rayleigh=RAYLEIGH).H
    n = 6 if rotations else 3
    assert Hm.shape == Hd.shape == (n, n, w.size)
    scale = np.abs(Hd).max()
    np.testing.assert_allclose(Hm, np.swapaxes(Hm, 0, 1), atol=1e-12 * scale)
    np.testing.assert_allclose(Hd, np.swapaxes(Hd, 0, 1), atol=1e-9 * scale)
    np.testing.assert_allclose(Hm, Hd, atol=1e-7 * scale)


def test_static_limit_equals_static_compliance() -> None:
    fe = assemble(random_frame(3, springs=True))
    modes_all = modal_analysis(fe, fe.n_dof)
    assert modes_all.rigid_modes == 0
    static = fe.static_compliance("tcp", dofs=3)
    zero = np.array([0.0])
    scale = np.abs(static).max()
    np.testing.assert_allclose(frf_direct(fe, zero).H[:, :, 0], static, atol=1e-10 * scale)
    np.testing.assert_allclose(
        frf_modal(modes_all, zero).H[:, :, 0].real, static, atol=1e-8 * scale
    )
    # truncated modes + residual compliance: exact at omega = 0 by construction, and far
    # better than plain truncation below the first resonance
    few = modal_analysis(fe, 3)
    np.testing.assert_allclose(
        frf_modal(few, zero, residual=True).H[:, :, 0].real, static, atol=1e-10 * scale
    )
    w = np.array([0.5 * few.omega[0]])
    ref = frf_direct(fe, w, rayleigh=None).H
    # compare undamped: recompute modes without damping
    few0 = few.with_damping(0.0)
    e_plain = np.abs(frf_modal(few0, w).H - ref).max()
    e_resid = np.abs(frf_modal(few0, w, residual=True).H - ref).max()
    assert e_resid < 0.1 * e_plain


@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
def test_static_limit_of_a_cantilever_equals_the_closed_form(theory: str) -> None:
    """Tip compliance of a cantilever: L^3 / (3 EI) (+ L / (kappa G A) with shear) along y,
    L^3 / (3 E Iy) (+ ...) along z and L / (E A) along x (Timoshenko & Gere, *Mechanics of
    Materials*, cantilever with end load).  The frame elements are exact in statics, so
    H(0) of both FRF routes must match to round-off — an independent reference."""
    from tests.fem._helpers import FLAT, STEEL

    L = 0.5
    fe = assemble(member(L, theory=theory, n_sub=3))
    E, G, A = STEEL.youngs_modulus, STEEL.G, FLAT.area
    ky, kz = FLAT.shear_areas(STEEL.poisson_ratio)
    shear = theory == "timoshenko"
    expected = np.diag(
        [
            L / (E * A),
            L**3 / (3 * E * FLAT.iz) + (L / (G * ky) if shear else 0.0),
            L**3 / (3 * E * FLAT.iy) + (L / (G * kz) if shear else 0.0),
        ]
    )
    zero = np.array([0.0])
    scale = expected.max()
    np.testing.assert_allclose(
        frf_direct(fe, zero, point="tip").H[:, :, 0].real, expected, atol=1e-10 * scale
    )
    modes = modal_analysis(fe, fe.n_dof)
    np.testing.assert_allclose(
        frf_modal(modes, zero, point="tip").H[:, :, 0].real, expected, atol=1e-8 * scale
    )


def sdof(k: float, m: float, zeta: float) -> Frame:
    """One node on springs to ground in all six dofs, carrying a rigid body."""
    return Frame(
        np.zeros((3, 1)),
        point_masses=(PointMass(0, m, inertia=[1e-3, 1e-3, 1e-3]),),
        supports=(
            Support(
                0,
                "all",
                stiffness={"ux": k, "uy": 2 * k, "uz": 3 * k, "rx": 1.0, "ry": 1.0, "rz": 1.0},
            ),
        ),
        outputs=(OutputPoint("tcp", 0),),
        zeta=zeta,
    )


def test_sdof_peak_and_minimum_dynamic_stiffness() -> None:
    k, m, zeta = 4e6, 2.5, 0.03
    fe = assemble(sdof(k, m, zeta))
    modes = modal_analysis(fe, 6)
    wn = math.sqrt(k / m)
    wp = wn * math.sqrt(1 - 2 * zeta**2)
    w = np.sort(np.concatenate([np.linspace(0.0, 3 * wn, 2001), [wp]]))
    res = frf_modal(modes, w)
    kmin = res.min_dynamic_stiffness()
    # closed form of a single mode: k_min = 2 zeta sqrt(1 - zeta^2) k at the damped peak,
    # in every direction, although y's and z's peaks fall between grid points (located)
    for d, kd in (("x", k), ("y", 2 * k), ("z", 3 * k)):
        assert kmin[d] == pytest.approx(2 * zeta * math.sqrt(1 - zeta**2) * kd, rel=1e-9)
    ks = res.dynamic_stiffness()
    assert ks.shape == (3, w.size)
    assert np.all(ks.min(axis=1) >= np.array([kmin["x"], kmin["y"], kmin["z"]]) * (1 - 1e-12))
    peaks = res.compliance_peaks()
    assert peaks["x"][0][0] == pytest.approx(wp / (2 * math.pi), rel=1e-9)
    for d, kd in (("y", 2 * k), ("z", 3 * k)):
        wpd = math.sqrt(kd / m) * math.sqrt(1 - 2 * zeta**2)
        assert peaks[d][0][0] == pytest.approx(wpd / (2 * math.pi), rel=1e-7)
    assert res.H[0, 1].max() == 0.0  # uncoupled directions
    np.testing.assert_allclose(res.H[0, 0, 0], 1.0 / k)


def test_to_dict_layout_and_plot(tmp_path: Path) -> None:
    fe = assemble(member(0.5, left="fixed", right="free"))
    modes = modal_analysis(fe, 6)
    w = 2 * np.pi * np.linspace(1.0, 2000.0, 50)
    res = frf_modal(modes, w, point="tip")
    d = res.to_dict()
    assert set(d) >= {
        "freq_hz",
        "receptance_m_per_N",
        "natural_freq_hz",
        "min_dynamic_stiffness_N_per_m",
        "compliance_peaks",
    }
    assert "rotational" not in d
    assert set(d["receptance_m_per_N"]) == {a + b for a in "xyz" for b in "xyz"}
    zz = d["receptance_m_per_N"]["zz"]
    assert set(d["receptance_m_per_N"]["xy"]) == {"re", "im"} and len(zz["re"]) == 50
    assert set(d["min_dynamic_stiffness_N_per_m"]) == {"x", "y", "z"}
    np.testing.assert_allclose(d["freq_hz"], res.freq_hz)
    np.testing.assert_allclose(d["natural_freq_hz"], modes.freq_hz)
    top = d["compliance_peaks"]["z"][0]
    assert 1.0 / top["receptance_abs_m_per_N"] == pytest.approx(
        d["min_dynamic_stiffness_N_per_m"]["z"], rel=1e-12
    )
    json.dumps(d)
    six = frf_modal(modes, w, point="tip", rotations=True)
    assert six.H.shape == (6, 6, 50)
    d6 = six.to_dict()
    assert set(d6["min_dynamic_stiffness_N_per_m"]) == {"x", "y", "z"}
    rot = d6["rotational"]
    assert set(rot["min_dynamic_stiffness_N_m_per_rad"]) == {"rx", "ry", "rz"}
    assert len(rot["receptance_rad_per_N_m"]) == 9 and len(rot["receptance_m_per_N_m"]) == 9
    from flexpkm.plotting import new_figure, save_figure

    fig, ax = new_figure()
    assert res.plot(ax) is ax
    save_figure(fig, tmp_path / "frf.png")
    assert (tmp_path / "frf.png").stat().st_size > 0
    with pytest.raises(InputError, match="direction must be one of"):
        res.plot(ax, directions=["w"])


def test_rigid_modes_in_modal_frf() -> None:
    """A free-free member: below the first flexible mode the receptance is mass-like
    (negative real, ~ -1/(m w^2) along the axis for a rigid body)."""
    frame = member(0.5, left="free", right="free")
    fe = assemble(frame)
    modes = modal_analysis(fe, 6)
    assert modes.rigid_modes == 6
    w = np.array([0.05 * modes.omega[0]])
    res = frf_modal(modes, w, point="tip")
    mass = sum(e.material.density * e.section.area * 0.5 for e in frame.elements)
    assert res.H[0, 0, 0].real == pytest.approx(-1.0 / (mass * w[0] ** 2), rel=1e-3)
    with pytest.raises(InputError, match="residual compliance needs a supported structure"):
        frf_modal(modes, w, point="tip", residual=True)
    ref = frf_direct(fe, w, point="tip")
    np.testing.assert_allclose(res.H.real, ref.H.real, rtol=1e-2, atol=1e-9 * np.abs(ref.H).max())


def test_bad_frequency_input() -> None:
    fe = assemble(member(0.5))
    modes = modal_analysis(fe, 3)
    with pytest.raises(InputError, match="omega must be >= 0"):
        frf_modal(modes, [-1.0, 2.0], point="tip")
    with pytest.raises(InputError, match="omega must have 1 dimension"):
        frf_direct(fe, [[1.0]], point="tip")
    with pytest.raises(InputError, match="at least one frequency"):
        frf_modal(modes, [], point="tip")
    with pytest.raises(InputError, match="unknown output point 'tcp'"):
        frf_modal(modes, [1.0])
    with pytest.raises(TypeError, match="unexpected keyword"):
        frf_modal(modes, [1.0], point="tip", zeta=0.1)
    assert isinstance(frf_modal(modes, [1.0], point="tip"), FRFResult)
    with pytest.raises(InputError, match="^rotations must be True or False"):
        frf_modal(modes, [1.0], point="tip", rotations="yes")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="^point must be"):
        frf_direct(fe, [1.0], point=3)  # type: ignore[arg-type]
    for bad in ((math.nan, 0.0), ("a", 0.0), (1.0, 2.0, 3.0), (-1.0, 0.0), (math.inf, 0.0)):
        with pytest.raises(InputError, match="^rayleigh"):
            frf_direct(fe, [1.0], point="tip", rayleigh=bad)  # type: ignore[arg-type]


def test_rayleigh_coefficients_hit_zeta_at_both_frequencies() -> None:
    """Chopra (2012) eq. 11.4.9: zeta_r = alpha/(2 w) + beta w/2 equals zeta at w1 and w2,
    and is below it in between (the minimum is at sqrt(w1 w2))."""
    zeta, w1, w2 = 0.03, 2 * math.pi * 80.0, 2 * math.pi * 1000.0
    a, b = rayleigh_coefficients(zeta, w1, w2)
    ratio = lambda w: a / (2 * w) + b * w / 2  # noqa: E731
    assert ratio(w1) == pytest.approx(zeta, rel=1e-12)
    assert ratio(w2) == pytest.approx(zeta, rel=1e-12)
    assert ratio(math.sqrt(w1 * w2)) < zeta
    # the modal route with these coefficients reproduces the same ratios
    fe = assemble(member(0.5))
    modes = modal_analysis(fe, 3, rayleigh=(a, b))
    np.testing.assert_allclose(modes.zeta, ratio(modes.omega), rtol=1e-12)
    for args, name in (
        ((-0.1, w1, w2), "zeta"),
        ((0.03, 0.0, w2), "omega_1"),
        ((0.03, w1, math.nan), "omega_2"),
        ((1.0, w1, w2), "zeta"),
    ):
        with pytest.raises(InputError, match=f"^{name}"):
            rayleigh_coefficients(*args)


def test_systems_interop_matches_frf_functions() -> None:
    """FEModel.to_system (direct, with the joint dashpots) and ModalResult.to_system
    (modal) give the same receptance as frf_direct / frf_modal."""
    frame = random_frame(11, springs=True)
    fe = assemble(frame)
    modes = modal_analysis(fe, 10)
    w = np.linspace(0.2, 3.0, 7) * modes.omega[0]
    H2 = fe.system("tcp").frf(w)
    np.testing.assert_allclose(
        H2[:6, :6], frf_direct(fe, w, rotations=True).H, rtol=1e-9, atol=1e-12 * np.abs(H2).max()
    )
    Hm = modes.to_system("tcp").frf(w)
    np.testing.assert_allclose(
        Hm, frf_modal(modes, w, rotations=True).H, rtol=1e-9, atol=1e-12 * np.abs(Hm).max()
    )


def test_joint_dashpot_modal_share_tracks_direct_solution() -> None:
    """Light dashpots on a jointed member: the diagonal modal approximation
    zeta_r += phi_rᵀ C phi_r / (2 omega_r) reproduces the direct FRF peaks closely."""
    X = np.array([[0.0, 0.3, 0.3, 0.6], [0.0] * 4, [0.0] * 4])
    from flexpkm.fem import Element, Joint, circular_tube
    from tests.fem._helpers import STEEL

    tube = circular_tube(0.02, 0.016)
    frame = Frame(
        X,
        elements=(Element((0, 1), tube, STEEL), Element((2, 3), tube, STEEL)),
        joints=(Joint(1, 2, "spherical", stiffness=2e3, damping=0.2),),
        supports=(Support(0),),
        outputs=(OutputPoint("tcp", 3),),
        zeta=0.0,
    )
    fe = assemble(frame)
    modes = modal_analysis(fe, fe.n_dof)
    assert np.all(modes.zeta_discrete >= 0) and modes.zeta_discrete.max() > 1e-3
    np.testing.assert_allclose(modes.zeta, modes.zeta_discrete)
    w = modes.omega[0] * np.linspace(0.8, 1.2, 401)
    hd = np.abs(frf_direct(fe, w).H[1, 1])
    hm = np.abs(frf_modal(modes, w).H[1, 1])
    assert hm.max() == pytest.approx(hd.max(), rel=2e-2)
    assert w[np.argmax(hm)] == pytest.approx(w[np.argmax(hd)], rel=2e-3)
    # switched off, the modal model is undamped and its peak far higher
    plain = modal_analysis(fe, fe.n_dof, discrete_damping=False)
    assert np.all(plain.zeta == 0.0)


@settings(max_examples=8)
@given(st.integers(0, 10_000), st.sampled_from([0.3, 3.0]))
def test_stiffness_scaling_maps_the_frf(seed: int, s: float) -> None:
    """Every stiffness times s: H_s(sqrt(s) w) = H(w) / s (same modal damping).

    Every mode is kept: a truncation inside a repeated pair would pick different vectors of
    the pair's eigenspace in the two models."""
    fe1, fe2 = assemble(random_frame(seed)), assemble(random_frame(seed, e_scale=s))
    m1 = modal_analysis(fe1, fe1.n_dof)
    m2 = modal_analysis(fe2, fe2.n_dof)
    w = np.linspace(0.1, 2.0, 9) * m1.omega[0]
    H1 = frf_modal(m1, w).H
    H2 = frf_modal(m2, np.sqrt(s) * w).H
    np.testing.assert_allclose(H2 * s, H1, rtol=1e-7, atol=1e-9 * np.abs(H1).max())


@pytest.mark.parametrize(
    ("name", "config"), [("mmt", "Offset"), ("prototype2", "CC"), ("prototype3", "AA")]
)
def test_machine_models_reciprocal_and_modal_equals_direct(name: str, config: str) -> None:
    """Eqs. (3.2) and (3.3) agree on the whole-machine models (rigid links, slaved joint
    nodes, rail springs), 6×6 with rotations, in an asymmetric configuration."""
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.models import load_model

    fe = assemble(machine_frame(load_model(name), config).frame)
    ab = rayleigh_coefficients(0.03, 2 * math.pi * 50.0, 2 * math.pi * 1000.0)
    modes = modal_analysis(fe, fe.n_dof, rayleigh=ab)
    w = 2 * math.pi * np.linspace(5.0, 1000.0, 60)
    Hd = frf_direct(fe, w, rotations=True, rayleigh=ab).H
    Hm = frf_modal(modes, w, rotations=True).H
    scale = np.abs(Hd).max()
    np.testing.assert_allclose(Hd, np.swapaxes(Hd, 0, 1), atol=1e-10 * scale)
    np.testing.assert_allclose(Hm, Hd, atol=1e-9 * scale)


def test_exact_minimum_sdof_closed_form() -> None:
    """Single dof: k_min = 2 zeta sqrt(1 - zeta^2) k at omega_n sqrt(1 - 2 zeta^2), in each
    of the three directions (stiffness k, 2k, 3k), without any grid (Ewins 2000, 2.2)."""
    from flexpkm.analysis.dynamic_stiffness import min_dynamic_stiffness_exact

    k, m, zeta = 4e6, 2.5, 0.03
    modes = modal_analysis(assemble(sdof(k, m, zeta)), 6)
    wn = math.sqrt(k / m)
    res = min_dynamic_stiffness_exact(modes, (0.0, 3.0 * math.sqrt(3.0) * wn), n_grid=7)
    assert res.labels == ("x", "y", "z")
    for i, kk in enumerate((k, 2 * k, 3 * k)):
        assert res.k_min[i] == pytest.approx(2 * zeta * math.sqrt(1 - zeta**2) * kk, rel=1e-9)
        wp = math.sqrt(kk / m) * math.sqrt(1 - 2 * zeta**2)
        assert res.omega[i] == pytest.approx(wp, rel=1e-6)
        assert res.peak[i] == pytest.approx(1.0 / res.k_min[i])
    assert res.as_dict()["x"] == res.k_min[0]
    assert set(res.to_dict()) == {"min_dynamic_stiffness", "peak_freq_hz", "band_hz"}
    np.testing.assert_allclose(res.freq_hz, res.omega / (2 * math.pi))
    # a band below the resonance: the maximum sits at its upper edge (monotone |H|)
    low = min_dynamic_stiffness_exact(modes, (0.0, 0.5 * wn))
    assert low.omega[0] == pytest.approx(0.5 * wn, rel=1e-9)
    assert low.k_min[0] == pytest.approx(
        abs(k - m * (0.5 * wn) ** 2 + 1j * 2 * zeta * math.sqrt(k * m) * 0.5 * wn), rel=1e-9
    )


@pytest.mark.slow
def test_exact_minimum_against_a_dense_grid_prototype2_bb() -> None:
    """Issue 15: ``frf --model prototype2 --config BB`` gives 276 kN/m (z) at 1000 points and
    262 kN/m at 20 000; the exact locator must agree with a 40 000-point evaluation within
    0.1 % and never exceed it (the grid can only miss the top of a peak)."""
    from flexpkm.analysis.dynamic_stiffness import min_dynamic_stiffness_exact
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.models import load_model

    fe = assemble(machine_frame(load_model("prototype2", kind="pkm"), "BB").frame)
    modes = modal_analysis(fe, 30)
    band = (2 * np.pi * 1.0, 2 * np.pi * 1000.0)

    def grid_min(n: int) -> NDArray[np.float64]:  # 1 / max |H_dd| read off an n-point grid
        H = frf_modal(modes, np.linspace(*band, n)).H
        return 1.0 / np.abs(np.diagonal(H)).max(axis=0)

    dense, coarse = grid_min(40_000), grid_min(1000)
    exact = min_dynamic_stiffness_exact(modes, band, rotations=True)
    assert exact.labels == ("x", "y", "z", "rx", "ry", "rz")
    for i in range(3):
        assert exact.k_min[i] == pytest.approx(dense[i], rel=1e-3)
        assert exact.k_min[i] <= dense[i] * (1 + 1e-12)
    assert coarse[2] > 1.04 * exact.k_min[2]  # the grid error issue 15 reports
    # an FRF result on the coarse grid reports the located minimum, not its grid's
    located = frf_modal(modes, np.linspace(*band, 1000)).min_dynamic_stiffness()
    for i, d in enumerate("xyz"):
        assert located[d] == pytest.approx(exact.k_min[i], rel=1e-9)
    # the refined peak is a stationary point of |H_dd| (central difference)
    H = frf_modal(modes, exact.omega[2] * np.array([1 - 1e-6, 1.0, 1 + 1e-6])).H
    mag = np.abs(H[2, 2])
    assert mag[1] >= mag[0] and mag[1] >= mag[2]


def test_exact_minimum_rejects_bad_input() -> None:
    from flexpkm.analysis.dynamic_stiffness import min_dynamic_stiffness_exact

    modes = modal_analysis(assemble(sdof(4e6, 2.5, 0.03)), 6)
    with pytest.raises(InputError, match="omega_lo < omega_hi"):
        min_dynamic_stiffness_exact(modes, (10.0, 10.0))
    with pytest.raises(InputError, match="^band"):
        min_dynamic_stiffness_exact(modes, (-1.0, 10.0))
    with pytest.raises(InputError, match="^n_grid"):
        min_dynamic_stiffness_exact(modes, (0.0, 10.0), n_grid=1)
    with pytest.raises(InputError, match="^xtol"):
        min_dynamic_stiffness_exact(modes, (0.0, 10.0), xtol=0.0)
    with pytest.raises(InputError, match="modal must be a ModalResult"):
        min_dynamic_stiffness_exact("modes", (0.0, 10.0))  # type: ignore[arg-type]
