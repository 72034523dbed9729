"""One controller for the PKM-link configurations: the configuration set and its design."""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.control import (
    ConfigurationSet,
    DiscreteController,
    IRCController,
    SampledLoop,
    TuningOptions,
    discrete_loop,
    evaluate_design,
    table51_family,
)
from flexpkm.control.pkm_link import design_pkm_link, hold_delay_phase_deg
from flexpkm.errors import InputError
from flexpkm.models import load_model
from flexpkm.piezo.machine_link import pkm_link_family
from flexpkm.systems import ModalFamily

TABLE_5_2 = ("T52-Home", "T52-AA", "T52-BB", "T52-CC")

#: Three members: Table 5.1's 1x and 4x plants [T] and a third between them with a
#: feed-through (a made-up member [E]), nominal the second.
FAMILY = ModalFamily(
    np.vstack([table51_family().omega, 0.5 * table51_family().omega.sum(axis=0)]),
    np.vstack([table51_family().residues, 0.5 * table51_family().residues.sum(axis=0)]),
    0.01,
    feedthrough=[0.0, 0.0, 0.01],
    nominal=1,
)


def test_hold_and_delay_phase() -> None:
    """ZOH (half a sample) + one sample: 360 f 1.5 / fs; at 0.65 of Nyquist ~175 deg
    (shared/parameters.md [D])."""
    np.testing.assert_allclose(hold_delay_phase_deg([1300.0], 4000.0), [175.5])
    np.testing.assert_allclose(hold_delay_phase_deg([1000.0], 8000.0, 0), [22.5])
    with pytest.raises(InputError, match="delay_samples"):
        hold_delay_phase_deg([1.0], 4000.0, -1)


def test_configuration_set_is_its_members() -> None:
    """A finite set: sup G(0) is the largest member's (attained), the vertices and the
    template are every member once (nominal first), a sample draws members only."""
    cs = ConfigurationSet(FAMILY, ["a", "b", "c"])
    b = cs.dc_gain_bound()
    assert b.attained and b.value == pytest.approx(float(FAMILY.dc_gain().max()), rel=1e-15)
    v = cs.vertices()
    assert cs.finite and cs.member_labels(v) == ("b", "a", "c")
    np.testing.assert_array_equal(v.omega, FAMILY.omega[[1, 0, 2]])
    np.testing.assert_array_equal(v.feedthrough, FAMILY.feedthrough[[1, 0, 2]])
    assert cs.design_template().n_plants == 3 and cs.nominal().n_plants == 1
    s = cs.sample(50, seed=3)
    assert s.n_plants == 51 and set(cs.member_labels(s)) <= {"a", "b", "c"}
    for i, lab in enumerate(cs.member_labels(s)):
        j = "abc".index(lab)
        np.testing.assert_array_equal(s.omega[i], FAMILY.omega[j])
    assert cs.to_dict()["members"][2]["dc_gain_v_per_v"] == pytest.approx(
        float(FAMILY.dc_gain()[2])
    )


def test_configuration_set_with_a_damping_box() -> None:
    cs = ConfigurationSet(FAMILY, zeta_range=(0.005, 0.02))
    assert not cs.finite
    v = cs.vertices()
    assert v.n_plants == 1 + 3 * 2**FAMILY.n_modes
    assert np.all((v.zeta >= 0.005) & (v.zeta <= 0.02))
    assert cs.dc_gain_bound().value == pytest.approx(float(FAMILY.dc_gain().max()))


def test_configuration_set_bad_input() -> None:
    with pytest.raises(InputError, match="labels must name the 3 members"):
        ConfigurationSet(FAMILY, ["a"])
    bad = ModalFamily([[100.0, 200.0]], [[1.0, -1.0]], 0.01)
    with pytest.raises(InputError, match="residue"):
        ConfigurationSet(bad)
    with pytest.raises(InputError, match="family must be a ModalFamily"):
        ConfigurationSet("x")  # type: ignore[arg-type]


def test_finite_set_certificate_is_every_members_eigenvalues() -> None:
    """evaluate_design on a finite set checks every member: its spectral radii are those
    of the independent control.discrete_loop (cont2discrete) of each member."""
    cs = ConfigurationSet(FAMILY)
    ctrl = IRCController("standard-irc", 400.0, 40.0, -0.3)
    loop = SampledLoop()
    ev = evaluate_design(ctrl, cs, (1, 3), loop=loop, options=TuningOptions(n_check=0))
    assert ev.family.n_plants == 3 and ev.dc.bound.attained
    rho = [
        discrete_loop(ev.discrete, FAMILY, i).spectral_radius
        for i in (int(p) for p in ev.family.parameter)
    ]
    np.testing.assert_allclose(ev.spectral_radius, rho, rtol=1e-9)


@pytest.fixture(scope="module")
def design() -> object:
    model = load_model("prototype3_smartlink", kind="pkmlink")
    return design_pkm_link(pkm_link_family(model, TABLE_5_2), chirp_s=0.5)


@pytest.mark.filterwarnings("ignore:Badly conditioned filter coefficients")  # the zero controller
@pytest.mark.slow
def test_the_thesis_set_up_cannot_damp_the_bending_set_a_faster_loop_can(design: object) -> None:
    """At 4 kHz the bending set (~1.3 kHz, 0.66 of Nyquist) costs ~178 deg of hold and
    delay: no scheme attenuates it by 3 dB over the configurations; the lowest rate that
    does lies between 4 and 8 kHz (the continuous-designed IRC needed 8 kHz, issue 13),
    and there every configuration is attenuated with both stability proofs.  Each
    reported attenuation is rebuilt with control.discrete_loop (cont2discrete of the
    modal state space, an independent discretisation) on a dense grid."""
    cmp = design.comparison
    assert design.hold_delay_deg == pytest.approx(178, abs=2)
    assert not any(d.attainable[3] for d in cmp.designs)
    assert all(d.evaluation.stable_for_all_plants for d in cmp.designs)
    (rate,) = cmp.rates
    assert 4000.0 < rate.fs_hz < 8000.0
    dr = design.design(at_rate=True)
    ev = dr.evaluation
    assert ev.worst(3)[0] >= cmp.options.attainable_db
    cert = design.certificate(at_rate=True)
    assert cert["proof"] is True
    fam = design.plant_set.family
    zero = DiscreteController(
        b=np.zeros(2), a=np.array([1.0, 0.0]), fs_hz=ev.loop.fs_hz, method="zoh"
    )
    table = design.mode_tables["at_rate"]
    assert [t["configuration"] for t in table] == list(TABLE_5_2)
    for i, t in enumerate(table):
        kw = {"aa_cutoff_hz": ev.loop.aa_cutoff_hz}
        closed = discrete_loop(ev.discrete, fam, i, **kw)
        opened = discrete_loop(zero, fam, i, **kw)
        assert closed.stable
        w = np.linspace(1000.0, 1800.0, 8001) * 2 * np.pi
        ref = 20 * np.log10(np.abs(opened.frf(w)).max() / np.abs(closed.frf(w)).max())
        bending = t["modes"][2]
        assert bending["name"] == "bending"
        assert bending["attenuation_db"] == pytest.approx(ref, abs=0.02)
        assert bending["attenuation_db"] > 3.0
    home = design.chirps["at_rate"]
    assert home.configuration == "T52-Home" and not home.exceeds_limit
    out = design.to_dict()["pkm_link"]
    assert set(out["mode_tables"]) == {"at_fs", "at_rate"}
    assert out["lowest_rate_thesis_filter"]["lowest_fs_hz"] >= rate.fs_hz
