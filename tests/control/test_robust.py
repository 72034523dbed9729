"""Robust designs over a plant set (issue 10 items 1-3): the guaranteed DC condition
against dense sampling where it is tight, the tuning on the sampled loop, its
reproducibility under rounding, and its reported numbers against an independent
evaluation."""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.control import (
    IRCController,
    SampledLoop,
    TuningOptions,
    closed_loop_poles,
    dc_loop_gain,
    dc_stability,
    dc_stable_range,
    discrete_loop,
    evaluate_design,
    load_plant_ranges,
    lowest_sample_rate,
    smartlink_tip_mass_set,
    table51_box,
    tune_robust,
)
from flexpkm.errors import InputError
from flexpkm.models import load_model
from flexpkm.systems import ModalFamily
from tests.reference.control_independent_check import attenuation as independent_attenuation

SMART = load_model("smartlink", kind="smartlink")
FAST = TuningOptions(n_check=60)


def _standard(lam: float, g0: float, k: float = 300.0) -> IRCController:
    # pure integrator (p = 0): lambda = G0 k / (k |delta|) = G0 / |delta|
    return IRCController("standard-irc", k, 0.0, -g0 / lam)


def _max_re(c: IRCController, fam: ModalFamily) -> float:
    return float(np.max(closed_loop_poles(c, fam).real))


def test_dc_condition_is_guaranteed_and_tight_on_the_box() -> None:
    """lambda < 1 at the box's sup G(0) is necessary and sufficient (negative-imaginary
    theorem): just below 1 every one of 3000 random members and 512 vertices is stable;
    just above 1 the vertex (F_max, omega_min) is unstable."""
    box = table51_box()
    g0 = box.dc_gain_bound().value
    members = box.vertices().concatenate(box.sample(3000, seed=11))
    for c in (_standard(0.999, g0), IRCController("modified-irc", 900.0, 40.0, -0.2, 3.0)):
        lam = dc_loop_gain(c, g0)
        assert lam < 1 and dc_stability(c, box).guaranteed
        assert _max_re(c, members) < 0
    hot = _standard(1.001, g0)
    assert not dc_stability(hot, box).guaranteed
    v = box.vertices()
    worst = int(np.argmax(v.dc_gain()))
    assert _max_re(hot, v.subset([worst])) > 0
    # the thesis's two plants alone would not see it: both stay stable
    assert _max_re(hot, box.reference_members()[1]) < 0


def test_dc_condition_is_exact_for_every_tip_mass() -> None:
    """With the static correction every tip mass has G(0) = G_static, so the condition is
    tight for EVERY member: lambda = 0.999 keeps all of them stable, 1.001 none."""
    st = smartlink_tip_mass_set(SMART)
    g0 = st.dc_gain_bound().value
    fam = st.sample(20, seed=2, n_masses=10)
    for c in (_standard(0.999, g0), IRCController("resonance-shifted-irc", 500.0, 1.0, -1.0, 2.0)):
        assert dc_stability(c, st).guaranteed
        assert _max_re(c, fam) < 0
    hot = _standard(1.001, g0)
    poles = closed_loop_poles(hot, fam)
    assert np.all(np.max(poles.real, axis=1) > 0)  # every member unstable


@pytest.mark.parametrize(
    ("c", "gain"),
    [
        (IRCController("standard-irc", 300.0, 20.0, -0.15), "k"),
        (IRCController("resonance-shifted-irc", 900.0, 40.0, -0.2, 0.5), "shift_gain"),
        (IRCController("modified-irc", 3000.0, 20.0, -0.1, 3.0), "shift_gain"),
    ],
)
def test_exact_gain_ranges_over_the_box(c: IRCController, gain: str) -> None:
    """The continuous stable range of k (standard) or K (shifted) over the whole box, from
    the DC condition, is exact: 0.5 % inside it every one of 1000 random members and the
    vertices is stable, 0.5 % beyond its finite end the DC vertex is not."""
    box = table51_box()
    g0 = box.dc_gain_bound().value
    name, lo, hi = dc_stable_range(c, g0)
    assert name == gain
    members = box.vertices().concatenate(box.sample(1000, seed=7))
    dc_vertex = box.vertices().subset([int(np.argmax(box.vertices().dc_gain()))])
    for end, inside, outside in ((hi, 0.995, 1.005), (lo, 1.005, 0.995)):
        if not np.isfinite(end) or end == 0.0:
            continue
        assert _max_re(c.with_(**{gain: end * inside}), members) < 0
        assert _max_re(c.with_(**{gain: end * outside}), dc_vertex) > 0
    assert np.isfinite(hi) or np.isfinite(lo)
    d = dc_stability(c, box).to_dict()["stable_gain_range"]
    assert d["range"][1] is None if np.isinf(hi) else d["range"][1] == pytest.approx(hi)


@pytest.fixture(scope="module")
def design():  # type: ignore[no-untyped-def]
    return tune_robust(smartlink_tip_mass_set(SMART), "standard-irc", (1, 3), options=FAST)


@pytest.mark.slow
def test_tuned_design_is_robust_and_its_numbers_are_independent(design) -> None:  # type: ignore[no-untyped-def]
    """The tuned design's sampled loop is stable for every confirmation member, and the
    attenuations it reports for the nominal and the worst-case member match an independent
    evaluation (the cont2discrete state-space loop on a 20 000-point grid of each band)
    within 0.1 dB."""
    ev = design.evaluation
    assert ev.stable_for_all_plants and ev.dc.guaranteed
    assert np.all(ev.spectral_radius < 1.0)
    d = ev.to_dict()
    assert d["stable_for_all_plants"] is True
    assert d["stability"]["sampled"]["n_random"] == 60
    fam = ev.family
    for m in (1, 3):
        j = (1, 3).index(m)
        for i in (fam.nominal, ev.worst(m)[1]):
            a, rho = independent_attenuation(
                d, fam.omega[i], fam.residues[i], fam.zeta[i], float(fam.feedthrough[i]), m
            )
            assert a == pytest.approx(ev.attenuation_db[i, j], abs=0.1)
            assert rho == pytest.approx(ev.spectral_radius[i], abs=1e-10)
    # the thesis's mode-1 claim on its plants (1x, 4x at nominal damping): >= 10 dB
    labels, a_s, _ = ev.reference
    assert labels == ("1x", "4x") and np.all(a_s[:, 0] >= 10.0)
    # mode 3 cannot be attenuated at 4 kHz, and the design says so
    assert design.attainable == {1: True, 3: False}
    assert any("mode 3 cannot be attenuated at 4000 Hz" in n for n in design.notes)
    # item 3: physical sensitivity and where the disturbance is amplified
    sens = d["physical_sensitivity"]["sampled"]
    assert sens["S_at_dc_db"] == pytest.approx(20 * np.log10(1 / (1 - ev.dc.loop_gain)), abs=0.05)
    assert sens["amplified_bands"] and sens["amplified_bands"][0]["band_hz"][0] < 1.0


@pytest.mark.slow
def test_optimiser_estimates_agree_with_the_exact_evaluation(design) -> None:  # type: ignore[no-untyped-def]
    """The tuning works on fixed-grid estimates (parabolic peak interpolation); the worst
    case it reached on the design template agrees with the exact (refined) evaluation of
    the template within 0.05 dB."""
    ev = evaluate_design(
        design.controller,
        smartlink_tip_mass_set(SMART),
        (1, 3),
        options=FAST,
        confirmation=(smartlink_tip_mass_set(SMART).design_template(), np.array(["t"] * 19)),
    )
    j = [design.target_modes.index(m) for m in design.tuned_modes]
    assert float(np.min(ev.attenuation_db[:, j])) == pytest.approx(design.objective_db, abs=0.05)


@pytest.mark.slow
def test_design_does_not_depend_on_rounding() -> None:
    """The redesigned tuning is reproducible: plant data perturbed at 1e-13 (the size of a
    state-ordering change) give the same design to 1e-6, and the confirmation in the
    block-diagonal and the stacked state ordering gives the same spectral radii to 1e-10
    (the issue-8 finding: the old penalised Nelder-Mead search ended at k = 3775 instead of
    2100 for a mere permutation of the states)."""
    box = load_plant_ranges("examples/my_ranges.toml")
    eps = 1.0 + 1e-13
    box2 = box.__class__(
        box.omega_range * eps,
        box.residue_range / eps,
        box.zeta_range,
        nominal_omega=box.nominal_omega * eps,
        nominal_residues=box.nominal_residues / eps,
        nominal_zeta=box.nominal_zeta,
    )
    a = tune_robust(box, "modified-irc", (1, 3), options=FAST)
    b = tune_robust(box2, "modified-irc", (1, 3), options=FAST)
    np.testing.assert_allclose(
        a.controller.feedback_gains, b.controller.feedback_gains, rtol=1e-6, atol=1e-9
    )
    fam = a.evaluation.family
    for i in range(0, fam.n_plants, 97):
        r1 = discrete_loop(a.evaluation.discrete, fam, i, states="blocks").spectral_radius
        r2 = discrete_loop(a.evaluation.discrete, fam, i, states="stacked").spectral_radius
        assert r1 == pytest.approx(r2, abs=1e-10)
        assert r1 == pytest.approx(a.evaluation.spectral_radius[i], abs=1e-10)


@pytest.mark.slow
def test_modified_scheme_contains_the_standard_one(design) -> None:  # type: ignore[no-untyped-def]
    """K = 0 makes the modified law the standard one, so its tuned worst case is never
    below the standard scheme's."""
    mod = tune_robust(smartlink_tip_mass_set(SMART), "modified-irc", (1, 3), options=FAST)
    assert mod.objective_db >= design.objective_db - 1e-6
    assert mod.evaluation.stable_for_all_plants


@pytest.mark.slow
def test_lowest_sample_rate_for_mode_3() -> None:
    """Mode 3 of the smart-link set reaches 3 dB (worst case) only above 4 kHz; the rate
    found attains it and 2 % below it does not."""
    st = smartlink_tip_mass_set(SMART)
    r = lowest_sample_rate(st, 3, "standard-irc", options=FAST)
    assert 4000.0 < r.fs_hz < 8000.0 and r.best_db >= 3.0
    below = lowest_sample_rate(
        st, 3, "standard-irc", loop=SampledLoop(fs_hz=r.fs_hz / 1.03, aa_cutoff_hz=2500.0
                                                 * r.fs_hz / 1.03 / 4000.0),
        options=FAST, fs_max_hz=r.fs_hz / 1.03,
    )  # fmt: skip
    assert not np.isfinite(below.fs_hz)
    assert r.to_dict()["lowest_fs_hz"] == r.fs_hz


def test_evaluation_reports_an_unstable_design() -> None:
    box = load_plant_ranges("examples/my_ranges.toml")
    hot = IRCController("modified-irc", 3000.0, 20.0, -0.3, 50.0)
    ev = evaluate_design(hot, box, options=TuningOptions(n_check=20))
    assert not ev.sampled_stable and not ev.stable_for_all_plants
    assert ev.to_dict()["stable_for_all_plants"] is False
    with pytest.raises(InputError, match="fs_hz must be > 2 x"):
        evaluate_design(hot, box, loop=SampledLoop(fs_hz=1000.0))
    with pytest.raises(InputError, match="TuningOptions"):
        tune_robust(box, options={"n_check": 3})  # type: ignore[arg-type]
    with pytest.raises(InputError, match="PlantSet"):
        tune_robust(box.nominal())  # type: ignore[arg-type]


@pytest.mark.slow
def test_physical_sensitivity_peaks_are_located(design) -> None:  # type: ignore[no-untyped-def]
    """The reported worst-case S and T peaks and each amplification band's maximum and
    edges against a 40 000-point evaluation of the same loops (issue 15: every reported
    peak within 0.1 % of a 40 000-point evaluation; a grid can only under-read a peak)."""
    from flexpkm.control.sampled import controller_frf, sample_plants

    ev = design.evaluation
    fam, loop = ev.family, ev.loop
    sp = sample_plants(fam, loop)
    nd = loop.delay_samples
    w = np.linspace(0.0, 0.999 * loop.nyquist, 40_000)
    L = -controller_frf(ev.discrete, w, nd)[None, :] * sp.frf(w)[0]
    s_env = np.max(np.abs(1 / (1 + L)), axis=0)
    t_env = np.max(np.abs(L / (1 + L)), axis=0)
    sens = ev.sensitivity["sampled"]
    for key, env in (("S", s_env), ("T", t_env)):
        got = 10 ** (sens[key]["peak_db"] / 20)
        assert got >= env.max() * (1 - 1e-9)
        assert got == pytest.approx(env.max(), rel=1e-3)
    hz = w / (2 * np.pi)
    db = 20 * np.log10(s_env)
    for band in sens["amplified_bands"]:
        lo, hi = band["band_hz"]
        inside = (hz >= lo) & (hz <= hi)
        assert 10 ** (band["max_db"] / 20) == pytest.approx(s_env[inside].max(), rel=1e-3)
        assert 10 ** (band["max_db"] / 20) >= s_env[inside].max() * (1 - 1e-9)
        assert lo <= band["at_hz"] <= hi
        # the edges: amplified just inside, not just outside (where the band does not
        # end at the grid's ends)
        step = hz[1] - hz[0]
        assert np.all(db[(hz > lo + step) & (hz < hi - step)] > 0)
        for edge, out in ((lo, lo - step), (hi, hi + step)):
            if 0 < out < hz[-1]:
                assert np.interp(out, hz, db) <= 1e-6, (edge, out)
