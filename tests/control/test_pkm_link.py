"""One controller for the PKM-link configurations, judged in the sampled loop."""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.control import (
    DiscreteController,
    IRCController,
    discrete_loop,
    discretise,
    table51_family,
)
from flexpkm.control.pkm_link import (
    design_pkm_link,
    hold_delay_phase_deg,
    sample_rate_study,
    sampled_attenuation_db,
)
from flexpkm.errors import InputError
from flexpkm.models import load_model
from flexpkm.piezo.machine_link import pkm_link_family

TABLE_5_2 = ("T52-Home", "T52-AA", "T52-BB", "T52-CC")


def test_hold_and_delay_phase() -> None:
    """ZOH (half a sample) + one sample: 360 f 1.5 / fs; at 0.65 of Nyquist ~175 deg
    (shared/parameters.md [D])."""
    np.testing.assert_allclose(hold_delay_phase_deg([1300.0], 4000.0), [175.5])
    np.testing.assert_allclose(hold_delay_phase_deg([1000.0], 8000.0, 0), [22.5])
    with pytest.raises(InputError, match="delay_samples"):
        hold_delay_phase_deg([1.0], 4000.0, -1)


@pytest.mark.filterwarnings("ignore:Badly conditioned filter coefficients")  # the zero controller
def test_sampled_attenuation_against_control_discrete_loop() -> None:
    """Independent: control.discrete_loop's FRF of the closed loop and of the open loop
    (a zero controller) give the same attenuation on the same grid."""
    fam = table51_family()
    dctrl = discretise(IRCController("modified-irc", 1290.0, 193.0, -0.15, 0.5), 4000.0)
    att, stable = sampled_attenuation_db(dctrl, fam, (1, 2))
    zero = DiscreteController(b=np.zeros(2), a=np.array([1.0, 0.0]), fs_hz=4000.0, method="zoh")
    for i in range(fam.n_plants):
        closed, opened = discrete_loop(dctrl, fam, i), discrete_loop(zero, fam, i)
        assert stable[i] == closed.stable
        for k, t in enumerate((1, 2)):
            w = np.linspace(0.85, 1.15, 1500) * fam.omega[i, t - 1]
            ref = 20 * np.log10(np.abs(opened.frf(w)).max() / np.abs(closed.frf(w)).max())
            assert att[i, k] == pytest.approx(ref, abs=1e-9)


@pytest.mark.slow
def test_the_thesis_set_up_cannot_damp_the_bending_set_a_faster_loop_can() -> None:
    """At 4 kHz the bending set (~1.3 kHz, 0.65 of Nyquist) costs ~178 deg of hold and
    delay: the continuous IRC designs are unstable or amplify the set in the sampled loop
    in every configuration; the same design at 8 kHz (AA filter 0.625 fs) attenuates it."""
    model = load_model("prototype3_smartlink", kind="pkmlink")
    fam = pkm_link_family(model, TABLE_5_2).family
    design = design_pkm_link(fam, fs_hz=4000.0)
    assert design.hold_delay_deg[0] == pytest.approx(178, abs=2)
    for s, r in enumerate(design.study.schemes):
        assert r.stable_for_all_plants  # continuous: IRC on a collocated plant
        att = design.sampled_attenuation[s]
        ok = design.sampled_stable[s]
        assert np.all(~ok | (att[:, 0] < 0))  # unstable or amplifying at 4 kHz
    study = sample_rate_study(design, [4000.0, 8000.0], aa_rule="scaled")
    assert not np.all(study.stable[0]) and np.all(study.stable[1])
    assert np.all(study.sampled_attenuation[1] > 0.9 * study.continuous_attenuation.min())
    assert study.lowest_working_fs_hz == 8000.0
    with pytest.raises(InputError, match="strictly ascending"):
        sample_rate_study(design, [8000.0, 4000.0])
