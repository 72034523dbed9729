"""Smart link (thesis ch. 4): stepped beam, electromechanics, plant data, bad input."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from flexpkm.errors import InputError, ModelFileError
from flexpkm.models import load_model
from flexpkm.piezo import (
    actuator_coefficient,
    build_smartlink,
    collocated_family,
    laminate_section,
    sensor_coefficient,
    smartlink_beam,
    tip_properties,
)
from tests.reference.smartlink_fe import fe_modes

SMART = load_model("smartlink", kind="smartlink")

# Table 5.1 [T] (rad/s), see shared/parameters.md.
TABLE_5_1_OMEGA = {1.0: [222.63, 1787.1, 5188.0], 4.0: [129.46, 1533.5, 3803.0]}
TABLE_5_1_F = {1.0: [2206.0, 13645.0, 996162.0], 4.0: [754.7, 3916.2, 243929.0]}


@pytest.fixture(scope="module")
def nominal() -> object:
    return build_smartlink(SMART, n_modes=10)


# ----------------------------------------------------------------- coefficients


def test_laminate_section_closed_forms() -> None:
    # Zero PZT thickness gives the bare beam; parallel-axis theorem for each patch.
    kw = dict(
        beam_youngs_modulus=70e9,
        beam_density=2700.0,
        beam_width=0.02,
        beam_thickness=0.002,
        pzt_youngs_modulus=62e9,
        pzt_density=7800.0,
        pzt_width=0.015,
    )
    ei0, m0 = laminate_section(**kw, pzt_thickness=0.0)
    assert ei0 == pytest.approx(70e9 * 0.02 * 0.002**3 / 12, rel=1e-15)
    assert m0 == pytest.approx(2700 * 0.02 * 0.002, rel=1e-15)
    tp = 0.000267
    ei, m = laminate_section(**kw, pzt_thickness=tp)
    patch = 62e9 * 0.015 * (tp**3 / 12 + tp * (0.001 + tp / 2) ** 2)
    assert ei == pytest.approx(ei0 + 2 * patch, rel=1e-13)
    assert m == pytest.approx(m0 + 2 * 7800 * 0.015 * tp, rel=1e-15)


def test_actuator_and_sensor_coefficients() -> None:
    # C_a = E_p d31 b (t_b + t_p): moment of the blocked stress E_p d31 V / t_p of two
    # patches about the mid-plane (derivation in flexpkm.piezo.coefficients); one driven
    # patch gives half of it.
    ep, d31, b, tb, tp, c = 62e9, -320e-12, 0.0207, 0.002, 0.000267, 26.1e-9
    ca = actuator_coefficient(youngs_modulus=ep, d31=d31, width=b, beam_thickness=tb, thickness=tp)
    z = np.linspace(tb / 2, tb / 2 + tp, 20001)
    moment = 2 * ep * d31 / tp * b * np.trapezoid(z, z)  # per volt, numerical integral
    assert ca == pytest.approx(moment, rel=1e-12)
    assert ca == pytest.approx(-9.310297e-4, rel=1e-6)
    one = actuator_coefficient(
        youngs_modulus=ep, d31=d31, width=b, beam_thickness=tb, thickness=tp, patches=1
    )
    assert one == pytest.approx(moment / 2, rel=1e-12)
    with pytest.raises(InputError, match="patches"):
        actuator_coefficient(
            youngs_modulus=ep, d31=d31, width=b, beam_thickness=tb, thickness=tp, patches=3
        )
    cs = sensor_coefficient(
        youngs_modulus=ep, d31=d31, width=b, beam_thickness=tb, thickness=tp, capacitance=c
    )
    assert cs == pytest.approx(ca / (2 * c), rel=1e-15)
    with pytest.raises(InputError, match="capacitance"):
        sensor_coefficient(
            youngs_modulus=ep, d31=d31, width=b, beam_thickness=tb, thickness=tp, capacitance=0
        )
    with pytest.raises(InputError, match="thickness"):
        actuator_coefficient(youngs_modulus=ep, d31=d31, width=b, beam_thickness=tb, thickness=-1)


# ----------------------------------------------------------------- stepped beam


def test_beam_layout_is_2n_plus_1_segments() -> None:
    beam = smartlink_beam(SMART, merge=False)
    mdl = load_model("smartlink", kind="smartlink")
    assert len(beam.segments) == 2 * len(mdl.pzt) + 1
    assert sum(s.length for s in beam.segments) == pytest.approx(mdl.beam.length, rel=1e-14)
    ends = np.cumsum([s.length for s in beam.segments])
    for p in mdl.pzt:
        assert np.min(np.abs(ends - (p.center + p.length / 2))) < 1e-14
    assert beam.right.mass == pytest.approx(0.0132)
    # J(M) rule of the model file (parameters.md, preferred set): 6.087e-5 M + 2.796e-4 M^2
    assert beam.right.rotary_inertia == pytest.approx(6.087e-5 * 0.0132 + 2.796e-4 * 0.0132**2)
    assert smartlink_beam(SMART, uniform=True).segments.__len__() == 1


def test_zero_thickness_stepped_equals_uniform() -> None:
    """Acceptance: PZT segments of zero thickness -> the uniform beam, to 1e-9."""
    for scale in (0.0, 1.0, 4.0):
        stepped = build_smartlink(
            SMART, tip_mass_scale=scale, n_modes=6, pzt_thickness_scale=0.0, merge=False
        )
        uni = build_smartlink(SMART, tip_mass_scale=scale, n_modes=6, uniform=True)
        assert len(stepped.modes.beam.segments) == 7 and len(uni.modes.beam.segments) == 1
        assert np.allclose(stepped.omega, uni.omega, rtol=1e-9, atol=0)
        x = np.linspace(0, stepped.beam_length, 57)
        for d in (0, 1, 2):
            a = stepped.modes.evaluate(x, derivative=d)
            b = uni.modes.evaluate(x, derivative=d)
            assert np.allclose(a, b, rtol=0, atol=1e-9 * np.abs(b).max())
        assert np.allclose(
            stepped.system.B_modal,
            uni.system.B_modal,
            rtol=0,
            atol=1e-9 * np.abs(uni.system.B_modal).max(),
        )
        assert np.allclose(
            stepped.system.C_modal,
            uni.system.C_modal,
            rtol=0,
            atol=1e-9 * np.abs(uni.system.C_modal).max(),
        )


def _cantilever_tip_roots(mu: float, j: float, n: int) -> np.ndarray:
    """lambda = beta L of a cantilever with tip mass ratio mu = M/(mL), inertia j = J/(mL^3).

    Frequency equation (divided by cosh): 1 + c ch + lam mu (c sh - s ch)
    - lam^3 j (ch s + sh c) + lam^4 mu j (1 - c ch) = 0  (Laura, Pombo & Susemihl,
    J. Sound Vib. 37(2), 1974; reduces to the brief's equation for j = 0 and to
    1 + cos cosh = 0 for mu = j = 0).
    """

    def f(lam: float) -> float:
        c, s, ch, sh = np.cos(lam), np.sin(lam), np.cosh(lam), np.sinh(lam)
        return float(
            (
                1
                + c * ch
                + lam * mu * (c * sh - s * ch)
                - lam**3 * j * (ch * s + sh * c)
                + lam**4 * mu * j * (1 - c * ch)
            )
            / ch
        )

    grid = np.linspace(0.05, (n + 2) * np.pi, 40000)
    vals = np.array([f(g) for g in grid])
    idx = np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))
    return np.array([brentq(f, grid[i], grid[i + 1], xtol=1e-15) for i in idx[:n]])


@pytest.mark.parametrize("scale", [0.0, 1.0, 4.0, 10.0])
def test_single_segment_reproduces_cantilever_with_tip_mass(scale: float) -> None:
    link = build_smartlink(SMART, tip_mass_scale=scale, n_modes=4, uniform=True)
    bm = load_model("smartlink", kind="smartlink").beam
    m = bm.density * bm.width * bm.thickness
    ei = bm.youngs_modulus * bm.width * bm.thickness**3 / 12
    mass, inertia = tip_properties(SMART, scale)
    lam = _cantilever_tip_roots(mass / (m * bm.length), inertia / (m * bm.length**3), 4)
    omega = lam**2 / bm.length**2 * np.sqrt(ei / m)
    assert np.allclose(link.omega, omega, rtol=1e-9)
    if scale == 0.0:  # 1.875104, 4.694091, 7.854757 (Blevins Table 8-1)
        assert np.allclose(lam[:3], [1.875104, 4.694091, 7.854757], atol=1e-6)


def test_stepped_matches_independent_fe(nominal: object) -> None:
    link = nominal
    beam = link.modes.beam
    segs = [(s.length, s.EI, s.mass_per_length) for s in beam.segments]
    om, x, phi = fe_modes(segs, beam.right.mass, beam.right.rotary_inertia, 5, n_elements=100)
    assert np.allclose(link.omega[:5], om, rtol=1e-6)
    # mode shapes and slopes at the FE nodes (sign: positive tip displacement in the FE)
    w = link.mode_shapes(x)[:, :5]
    sgn = np.sign(w[-1])
    assert np.allclose(w * sgn, phi[0::2], atol=1e-5 * np.abs(phi).max())
    assert np.allclose(link.slopes(x)[:, :5] * sgn, phi[1::2], atol=1e-5 * np.abs(phi[1::2]).max())


def test_orthonormal_with_tip_inertia(nominal: object) -> None:
    """Eq. (4.6): sum_i int m_i phi_r phi_s + M phi_r(L) phi_s(L) + J phi_r' phi_s'(L) = delta."""
    link = nominal
    beam = link.modes.beam
    g, wq = np.polynomial.legendre.leggauss(40)
    total = np.zeros((link.n_modes, link.n_modes))
    x0 = 0.0
    for s in beam.segments:
        xq = x0 + (g + 1) * s.length / 2
        phi = link.mode_shapes(xq)
        total += s.mass_per_length * (phi * (wq * s.length / 2)[:, None]).T @ phi
        x0 += s.length
    tip = link.mode_shapes(np.array([link.beam_length]))[0]
    tip_slope = link.slopes(np.array([link.beam_length]))[0]
    total += beam.right.mass * np.outer(tip, tip) + beam.right.rotary_inertia * np.outer(
        tip_slope, tip_slope
    )
    assert np.allclose(total, np.eye(link.n_modes), atol=1e-9)


def test_moment_continuous_and_strain_jumps(nominal: object) -> None:
    # Fig. 4.6: phi'' jumps at the PZT ends by EI_bare / EI_pzt; EI phi'' is continuous.
    link = nominal
    segs = smartlink_beam(SMART).segments
    ends = np.cumsum([s.length for s in segs])[:-1]
    eps = 1e-9
    for k, xe in enumerate(ends):
        # one-sided limits, linearly extrapolated to the interface (the moment's slope,
        # the shear force, would otherwise enter as 2 eps M')
        left = 2 * link.modal_strains(np.array([xe - eps]))[0]
        left -= link.modal_strains(np.array([xe - 2 * eps]))[0]
        right = 2 * link.modal_strains(np.array([xe + eps]))[0]
        right -= link.modal_strains(np.array([xe + 2 * eps]))[0]
        assert np.allclose(segs[k].EI * left, segs[k + 1].EI * right, rtol=1e-5, atol=1e-8)
    with pytest.raises(InputError, match="x must lie"):
        link.mode_shapes(np.array([1.0]))


# ----------------------------------------------------------------- electromechanics


def test_b_and_c_from_slope_differences(nominal: object) -> None:
    link = nominal
    mdl = load_model("smartlink", kind="smartlink")
    for j, p in enumerate(mdl.pzt):
        a = link.slopes(np.array([p.center - p.length / 2, p.center + p.length / 2]))
        s = link.slopes(np.array([p.center - p.sensor_length / 2, p.center + p.sensor_length / 2]))
        assert np.allclose(link.system.B_modal[:, j], link.actuator_coefficients[j] * (a[1] - a[0]))
        assert np.allclose(
            link.system.C_modal[j], mdl.sensor.gain * link.sensor_coefficients[j] * (s[1] - s[0])
        )


def test_frf_state_space_and_python_control_agree(nominal: object) -> None:
    """Eq. (4.17) by modal sum == eq. (4.16) state space (both orderings) == control."""
    link = nominal
    w = np.linspace(10.0, 30000.0, 301)
    ms = link.system
    h = ms.frf(w)
    assert h.shape == (3, 3, w.size)
    # eq. (4.17) written out: sum_r F_r / (w_r^2 - w^2 + 2 i zeta_r w_r w)
    den = link.omega[:, None] ** 2 - w**2 + 2j * (link.zeta * link.omega)[:, None] * w
    direct = np.einsum("oir,rf->oif", link.residues, 1.0 / den)
    assert np.allclose(direct, h, rtol=1e-12, atol=1e-14 * np.abs(h).max())
    for states in ("stacked", "blocks"):
        ss = ms.to_state_space(states=states)
        assert np.allclose(ss.frf(w), h, rtol=1e-9, atol=1e-12 * np.abs(h).max())
    sys_c = ms.to_state_space().to_control()
    resp = sys_c(1j * w[::50])  # python-control evaluates the transfer matrix at s
    assert np.allclose(resp, h[:, :, ::50], rtol=1e-8, atol=1e-12 * np.abs(h).max())
    # truly collocated identical pairs: C_modal = (g C_s / C_a) B_modal^T, so the transfer
    # matrix is symmetric (reciprocity G_ij = G_ji) and the diagonal residues are positive
    np.testing.assert_allclose(h, np.swapaxes(h, 0, 1), rtol=1e-12, atol=1e-14 * np.abs(h).max())
    assert np.all(link.residues[np.arange(3), np.arange(3), :3] > 0)


@pytest.mark.parametrize("pair", [1, 2, 3])
def test_collocated_interlacing(nominal: object, pair: int) -> None:
    """Acceptance: poles and zeros of G_jj interlace over the first three modes and the
    residues there share one sign.  Zeros of the undamped G_jj (10 modes) located by the
    sign changes of sum_r F_r / (w_r^2 - w^2) between consecutive poles."""
    link = nominal
    f = link.residues[pair - 1, pair - 1]
    om = link.omega
    assert np.all(f[:3] > 0)
    for r in range(3):
        lo, hi = om[r] * (1 + 1e-6), om[r + 1] * (1 - 1e-6)
        g = lambda w: float(np.sum(f / (om**2 - w**2)))  # noqa: E731
        assert g(lo) < 0 < g(hi), f"no zero between modes {r + 1} and {r + 2}"
        z = brentq(g, lo, hi)
        assert om[r] < z < om[r + 1]


def test_true_collocation_keeps_every_residue_positive(nominal: object) -> None:
    """The sensor is the pair's second transducer over the actuator's span (preferred [E]
    set), so F_r = g C_a C_s (phi_r'(x2) - phi_r'(x1))^2 >= 0 for EVERY mode (the first [E]
    set, a 10 mm centre electrode, had a negative residue at mode 10 of pair 2)."""
    link = nominal
    mdl = load_model("smartlink", kind="smartlink")
    assert all(p.actuating_patches == 1 and p.sensor_length == p.length for p in mdl.pzt)
    ratio = link.sensor_gain * link.sensor_coefficients / link.actuator_coefficients
    for j in range(3):
        b = link.system.B_modal[:, j]
        np.testing.assert_allclose(link.residues[j, j], ratio[j] * b**2, rtol=1e-12)
        assert np.all(link.residues[j, j] > 0)


# ----------------------------------------------------------------- Table 5.1


def test_table_5_1_twelve_numbers() -> None:
    """Acceptance (issue 10 item 0): the preferred [E] set (parameters.md) reproduces all
    twelve numbers of thesis Table 5.1 for pair 1: the six frequencies within 0.72 % (the
    largest error, mode 1 at 1x, is 0.7204 %) and the six residues within 1.1 % with the
    model's one sensor gain; that gain is the least-squares (in log) optimum, i.e. the
    geometric mean of the six thesis/model residue ratios, to its four printed digits."""
    fam = collocated_family(SMART, [1.0, 4.0], pair=1)
    w_t = np.array([TABLE_5_1_OMEGA[1.0], TABLE_5_1_OMEGA[4.0]])
    f_t = np.array([TABLE_5_1_F[1.0], TABLE_5_1_F[4.0]])
    w_err = np.abs(fam.omega / w_t - 1)
    assert w_err.max() < 0.007205
    assert w_err.max() == pytest.approx(0.0072037, abs=1e-6)  # 1x mode 1: 224.23 vs 222.63
    f_err = np.abs(fam.residues / f_t - 1)
    assert f_err.max() < 0.011
    # parameters.md quotes 1x 2229, 13590, 996225; 4x 747.8, 3928, 243836 and frequencies
    # 224.23, 1780.5, 5201.3; 129.06, 1531.6, 3796.7 (from the unrounded fit; the file's
    # parameters are rounded to 4-5 digits: the residues are 0.034 % apart at most)
    quoted = np.array([[2229.0, 13590.0, 996225.0], [747.8, 3928.0, 243836.0]])
    np.testing.assert_allclose(fam.residues, quoted, rtol=4e-4)
    quoted_w = np.array([[224.23, 1780.5, 5201.3], [129.06, 1531.6, 3796.7]])
    np.testing.assert_allclose(fam.omega, quoted_w, rtol=1e-4)
    geo = float(np.exp(np.mean(np.log(f_t / fam.residues))))
    assert geo == pytest.approx(1.0, abs=5e-5)  # the file's gain 4.846 is the optimum


def test_table_5_1_numbers_from_independent_fe() -> None:
    """The same twelve numbers from the independent Hermite FE of tests/reference (slopes
    are nodal unknowns there, the transducer ends are nodes): frequencies and residues
    agree with the exact stepped-beam solver to 1e-6."""
    from tests.reference.smartlink_fe import fe_collocated_residues

    for scale in (1.0, 4.0):
        link = build_smartlink(SMART, tip_mass_scale=scale, n_modes=3)
        beam = link.modes.beam
        segs = [(s.length, s.EI, s.mass_per_length) for s in beam.segments]
        coef = link.sensor_gain * link.sensor_coefficients[0] * link.actuator_coefficients[0]
        om, res = fe_collocated_residues(
            segs, beam.right.mass, beam.right.rotary_inertia, link.actuator_spans[0], coef, 3
        )
        np.testing.assert_allclose(om, link.omega, rtol=1e-6)
        np.testing.assert_allclose(res, link.residues[0, 0], rtol=1e-6)


def test_collocated_family_contract() -> None:
    fam = collocated_family(SMART, np.array([0.0, 1.0, 4.0]), pair=2, n_modes=4)
    assert fam.omega.shape == (3, 4) and fam.residues.shape == (3, 4) and fam.zeta.shape == (3, 4)
    assert fam.parameter.tolist() == [0.0, 1.0, 4.0]
    assert fam.parameter_name == "tip_mass_scale" and fam.name == "smart link pair 2"
    assert fam.nominal == 1  # the plant closest to the nominal 1x tip mass
    for arr in (fam.omega, fam.residues, fam.zeta, fam.parameter):
        assert not arr.flags.writeable
    with pytest.raises(dataclasses.FrozenInstanceError):
        fam.nominal = 0  # type: ignore[misc]
    d = fam.to_dict()
    assert set(d) >= {"name", "n_plants", "nominal_omega", "omega_min", "residues_max", "zeta_min"}
    assert np.all(np.diff(fam.omega[:, 0]) < 0)  # heavier tip, lower first mode
    link = build_smartlink(SMART, tip_mass_scale=4.0, n_modes=4)
    assert np.array_equal(fam.residues[2], link.residues[1, 1])
    np.testing.assert_allclose(
        fam.member(2).frf([100.0])[0, 0], link.system.frf([100.0])[1, 1], rtol=1e-14
    )
    with pytest.raises(InputError, match="pair must be <= 3"):
        collocated_family(SMART, [1.0], pair=4)
    with pytest.raises(InputError, match="pair must be >= 1"):
        collocated_family(SMART, [1.0], pair=0)
    with pytest.raises(InputError, match="tip_mass_scales"):
        collocated_family(SMART, [-1.0])
    with pytest.raises(InputError, match="tip_mass_scales"):
        collocated_family(SMART, [])
    with pytest.raises(InputError, match="SmartLinkModel"):
        collocated_family("smartlink", [1.0])  # type: ignore[arg-type]


def test_damping_per_mode_repeats_last() -> None:
    mdl = load_model("smartlink", ["damping.zeta=[0.02, 0.005]"])
    link = build_smartlink(mdl, n_modes=4)
    assert link.zeta.tolist() == [0.02, 0.005, 0.005, 0.005]


@settings(max_examples=6, deadline=None)
@given(s1=st.floats(0.0, 10.0), ds=st.floats(0.05, 5.0))
def test_heavier_tip_lowers_every_frequency(s1: float, ds: float) -> None:
    # Rayleigh: adding mass and inertia can only lower each natural frequency.
    a = build_smartlink(SMART, tip_mass_scale=s1, n_modes=3)
    b = build_smartlink(SMART, tip_mass_scale=s1 + ds, n_modes=3)
    assert np.all(b.omega < a.omega)


# ----------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("overrides", "fragments"),
    [
        (["pzt.2.center=0.07"], ["pzt.1", "pzt.2", "overlap"]),
        (["pzt.3.center=0.15"], ["pzt.3", "leaves the beam", "pzt.3.center"]),
        (["pzt.1.center=0.01"], ["pzt.1", "leaves the beam"]),
        (["pzt.2.thickness=0"], ["pzt.2.thickness", "greater than 0"]),
        (["pzt.1.thickness=-1e-4"], ["pzt.1.thickness"]),
        (["pzt.3.sensor_length=0.05"], ["pzt.3.sensor_length"]),
        (["pzt.2.width=0.5"], ["pzt.2.width"]),
        (["tip.rotary_inertia=1e-6"], ["tip.rotary_inertia", "polynomial"]),
        (["tip.inertia_rule='fixed'"], ["tip.inertia_coefficients"]),
        (["base.condition='glued'"], ["base.condition"]),
    ],
)
def test_bad_layout_names_pair_and_key(overrides: list[str], fragments: list[str]) -> None:
    with pytest.raises(ModelFileError) as exc:
        load_model("smartlink", overrides)
    for frag in fragments:
        assert frag in str(exc.value)


def test_missing_d31_names_pair(tmp_path: object) -> None:
    from pathlib import Path

    from flexpkm.models import load_raw

    raw, _ = load_raw("smartlink")
    del raw["pzt"][1]["d31"]

    # write a minimal TOML by hand (strings, floats, lists, tables)
    def val(v: object) -> str:
        if isinstance(v, str):
            return '"' + v + '"'
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)

    out = [f"{k} = {val(v)}" for k, v in raw.items() if not isinstance(v, (dict, list))]
    for k, v in raw.items():
        if isinstance(v, dict):
            out.append(f"[{k}]")
            out += [f"{a} = {val(b)}" for a, b in v.items()]
        elif isinstance(v, list):
            for item in v:
                out.append(f"[[{k}]]")
                out += [f"{a} = {val(b)}" for a, b in item.items()]
    p = Path(str(tmp_path)) / "bad.toml"
    p.write_text("\n".join(out) + "\n")
    with pytest.raises(ModelFileError, match=r"missing key 'pzt\.2\.d31'"):
        load_model(p)


def test_other_base_conditions_and_no_tip() -> None:
    # Any end condition is allowed; pinned-free has one rigid mode (not reported).
    pinned = build_smartlink(
        load_model("smartlink", ["base.condition='pinned'"], kind="smartlink"), n_modes=3
    )
    assert pinned.modes.rigid_modes == 1 and np.all(pinned.omega > 0)
    clamped = build_smartlink(SMART, tip_mass_scale=0.0, n_modes=3)
    assert clamped.tip_mass == 0.0 and clamped.tip_inertia == 0.0
    with pytest.raises(InputError, match="tip_mass_scale"):
        build_smartlink(SMART, tip_mass_scale=-1.0)
    with pytest.raises(InputError, match="n_modes"):
        build_smartlink(SMART, n_modes=0)
    with pytest.raises(InputError, match="SmartLinkModel"):
        build_smartlink(load_model("mmt", kind="pkm"))  # type: ignore[arg-type]
    with pytest.raises(ModelFileError, match="kind"):
        load_model("mmt", kind="smartlink")


@settings(max_examples=40, deadline=None)
@given(
    centers=st.lists(st.floats(-0.05, 0.25), min_size=3, max_size=3),
    lengths=st.lists(st.floats(-0.01, 0.08), min_size=3, max_size=3),
)
def test_property_layout_valid_or_named_error(centers: list[float], lengths: list[float]) -> None:
    """Any layout either loads (pairs on the beam, no overlap) or raises one
    ModelFileError naming a pair (``pzt.<i>``)."""
    ov = [f"pzt.{i + 1}.center={c!r}" for i, c in enumerate(centers)]
    ov += [f"pzt.{i + 1}.length={v!r}" for i, v in enumerate(lengths)]
    try:
        mdl = load_model("smartlink", ov)
    except ModelFileError as exc:
        assert "pzt." in str(exc)
        return
    spans = sorted((p.center - p.length / 2, p.center + p.length / 2) for p in mdl.pzt)
    assert spans[0][0] >= -1e-12 and spans[-1][1] <= mdl.beam.length + 1e-12
    assert all(b[0] >= a[1] - 1e-12 for a, b in itertools.pairwise(spans))
    assert all(p.sensor_length <= p.length + 1e-12 for p in mdl.pzt)


@settings(max_examples=10, deadline=None)
@given(
    gaps=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
    lengths=st.lists(st.floats(0.2, 1.0), min_size=3, max_size=3),
)
def test_property_valid_layouts_build_2n_plus_1_beams(
    gaps: list[float], lengths: list[float]
) -> None:
    """Layouts built to fit (gaps >= 0) load, give 2N+1 segments minus zero gaps, keep
    the total length and mass, and solve with a consistent root count."""
    base = load_model("smartlink", kind="smartlink")
    length, width = base.beam.length, base.beam.width
    total = sum(gaps) + sum(lengths)
    g = [x / total * length for x in gaps]
    ls = [x / total * length for x in lengths]
    ov, x = [], 0.0
    for i in range(3):
        x += g[i]
        ov += [f"pzt.{i + 1}.center={x + ls[i] / 2!r}", f"pzt.{i + 1}.length={ls[i]!r}"]
        ov += [f"pzt.{i + 1}.sensor_length={min(0.01, ls[i])!r}"]
        x += ls[i]
    mdl = load_model("smartlink", ov)
    beam = smartlink_beam(mdl, merge=False)
    tol = 1e-12 * length
    assert len(beam.segments) == 3 + sum(gi > tol for gi in g)
    assert sum(s.length for s in beam.segments) == pytest.approx(length, rel=1e-12)
    m_expected = sum(
        laminate_section(
            beam_youngs_modulus=70e9, beam_density=2700.0, beam_width=width,
            beam_thickness=0.002, pzt_youngs_modulus=62e9, pzt_density=7800.0,
            pzt_width=width, pzt_thickness=0.000267,
        )[1] * li for li in ls
    ) + 2700.0 * width * 0.002 * sum(g)  # fmt: skip
    assert sum(s.mass_per_length * s.length for s in beam.segments) == pytest.approx(
        m_expected, rel=1e-9
    )
    link = build_smartlink(mdl, n_modes=3)
    assert np.all(np.diff(link.omega) > 0)


def test_plot_and_to_dict(nominal: object) -> None:
    import json

    ax = nominal.plot(derivative=2)  # type: ignore[attr-defined]
    assert len(ax.get_lines()) == 10
    d = nominal.to_dict()  # type: ignore[attr-defined]
    json.dumps(d)
    assert len(d["omega_rad_s"]) == 10 and len(d["residues"]) == 3


@pytest.mark.parametrize("scale", [1e300, 1e7, float("inf"), float("nan"), -1.0])
def test_tip_mass_scale_outside_the_accurate_range_is_an_input_error(scale: float) -> None:
    # 1e300 overflowed in the polynomial inertia rule (OverflowError); above 1e6 the
    # tip-mass-dominated residues lose their accuracy (see MAX_TIP_MASS_SCALE)
    from flexpkm.piezo.smartlink import MAX_TIP_MASS_SCALE

    assert MAX_TIP_MASS_SCALE == 1e6
    with pytest.raises(InputError, match="tip_mass_scale"):
        tip_properties(SMART, scale)
    with pytest.raises(InputError, match="tip_mass_scale"):
        collocated_family(SMART, [1.0, scale])


def test_tip_mass_scale_at_the_bound_is_accepted() -> None:
    mdl = load_model("smartlink", kind="smartlink")
    mass, inertia = tip_properties(mdl, 1e6)
    assert mass == pytest.approx(1e6 * mdl.tip.mass)
    # the embedded polynomial rule J = 6.087e-5 M + 2.796e-4 M^2 (parameters.md)
    assert inertia == pytest.approx(6.087e-5 * mass + 2.796e-4 * mass**2)


def test_overflowing_tip_inertia_is_an_error_not_an_overflow() -> None:
    # a model whose tip mass makes J(M) overflow is rejected when loaded (ModelFileError
    # naming the key), and inertia_at raises InputError for such a mass
    with pytest.raises(ModelFileError, match="tip"):
        load_model("smartlink", ["tip.mass=1e300"], kind="smartlink")
    tip = load_model("smartlink", kind="smartlink").tip
    with pytest.raises(InputError, match="not a finite number"):
        tip.inertia_at(1e200)
    with pytest.raises(InputError, match="tip mass"):
        tip.inertia_at(float("nan"))
    fixed = tip.model_copy(update={"inertia_rule": "proportional", "rotary_inertia": 1e300,
                                   "inertia_coefficients": None})  # fmt: skip
    with pytest.raises(InputError, match="not a finite number"):
        fixed.inertia_at(1e300)


def test_static_correction_gives_the_exact_static_gains() -> None:
    """The static gains of the clamped link (closed form: internal moment C_a V on the
    actuator's span only, statically determinate) are what the full modal series converges
    to; the static correction makes every truncation reproduce them exactly at DC, whatever
    the tip mass.  Pairs do not couple statically (disjoint spans)."""
    from flexpkm.piezo import static_tip_deflection

    full = build_smartlink(SMART, n_modes=200)
    g = full.static_gain
    assert g is not None
    np.testing.assert_allclose(g, np.diag(np.diag(g)), atol=0)
    part = np.einsum(
        "ir,rj->ij", full.system.C_modal, full.system.B_modal / full.omega[:, None] ** 2
    )
    np.testing.assert_allclose(part, g, rtol=0, atol=0.01 * g.max())  # 1/n convergence
    for scale in (0.0, 1.0, 4.0):
        link = build_smartlink(SMART, tip_mass_scale=scale, n_modes=3, static_correction=True)
        np.testing.assert_allclose(link.system.frf([0.0])[:, :, 0].real, g, rtol=0, atol=1e-14)
    # tip deflection per actuator volt: the modal series converges fast to the closed form
    phi = full.mode_shapes(np.array([full.beam_length]))[0]
    series = phi @ (full.system.B_modal / full.omega[:, None] ** 2)
    closed = static_tip_deflection(full.modes.beam, full.actuator_spans, full.actuator_coefficients)
    np.testing.assert_allclose(series, closed, rtol=1e-7)
    with pytest.raises(InputError, match="clamped base"):
        build_smartlink(
            load_model("smartlink", ["base.condition='pinned'"], kind="smartlink"),
            static_correction=True,
        )
