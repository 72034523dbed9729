"""Thesis section 2.2.3: the stated trends of the tool-tip responses (Figs 2.11–2.16).

The thesis's statements, checked on our model (the exact fast path; a test below checks
that the nonlinear integration gives the same response).  Two do not hold, and are marked
``xfail`` with the reason (see also the report's section 6).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.dynamics.thesis import THESIS_SETS, thesis_set
from flexpkm.models import load_model


@pytest.fixture(scope="module")
def sets():  # type: ignore[no-untyped-def]
    model = load_model("mmt", kind="pkm")
    return {name: thesis_set(model, name, dt=2e-5) for name in THESIS_SETS}


def test_1a_same_frequency_fixed_mass_larger_amplitude(sets) -> None:  # type: ignore[no-untyped-def]
    r = sets["1a"]
    f = r.frequency_hz
    assert abs(f[0] / f[1] - 1) < 0.01
    amp = r.amplitude
    assert amp[1] > amp[0]  # reference (1st fixed-mass) above 1st fixed-free


@pytest.mark.xfail(
    reason="the end mass is counted once (the platform is a rigid body of its own), so the "
    "shape function only changes the link's Ritz basis: at r = 2/3 fixed-free and fixed-mass "
    "give the same first system mode to 0.1 %; the thesis's marked difference suggests the "
    "end mass was also in the shape function's modal mass",
    strict=True,
)
def test_1b_differ_markedly(sets) -> None:  # type: ignore[no-untyped-def]
    r = sets["1b"]
    f, a = r.frequency_hz, r.amplitude
    assert abs(f[0] / f[1] - 1) > 0.05 or abs(a[0] / a[1] - 1) > 0.1


def test_1c_second_out_of_plane_choice_makes_no_difference(sets) -> None:  # type: ignore[no-untyped-def]
    assert sets["1c"].difference < 0.01


def test_frequency_falls_with_mass_ratio(sets) -> None:  # type: ignore[no-untyped-def]
    f = [sets[n].frequency_hz[1] for n in ("1a", "1b", "1c")]
    assert f[0] > f[1] > f[2]


@pytest.mark.xfail(
    reason="with the same impulse a heavier platform moves less (peak ~ I / sqrt(k m)); the "
    "thesis's growth (2, 16, 400 um) needs an input growing with the platform mass (its weight "
    "from an undeformed start at a configuration where the links carry it in bending); at "
    "the [E] Home pose the axially rigid links carry the weight without a tool-tip sag",
    strict=True,
)
def test_amplitude_rises_with_mass_ratio(sets) -> None:  # type: ignore[no-untyped-def]
    a = [sets[n].amplitude[1] for n in ("1a", "1b", "1c")]
    assert a[0] < a[1] < a[2]


def test_in_plane_choice_changes_the_response_negligibly(sets) -> None:  # type: ignore[no-untyped-def]
    for n in ("2a", "2b", "2c"):
        r = sets[n]
        assert abs(r.amplitude[0] / r.amplitude[1] - 1) < 0.01
        assert abs(r.frequency_hz[0] / r.frequency_hz[1] - 1) < 0.01


def test_estimated_impulse_gives_the_fig_2_11_amplitude(sets) -> None:  # type: ignore[no-untyped-def]
    # [E] the impulse was sized on Fig. 2.11's +-2 um (thesis section 2.2.3)
    assert sets["1a"].amplitude[1] == pytest.approx(2.0e-6, rel=0.05)


@pytest.mark.slow
def test_nonlinear_set_equals_the_fast_path() -> None:
    from flexpkm.dynamics import IntegrationOptions

    model = load_model("mmt", kind="pkm")
    lin = thesis_set(model, "1b", t_end=0.02, dt=1e-4)
    nl = thesis_set(
        model, "1b", method="nonlinear", t_end=0.02, dt=1e-4, options=IntegrationOptions(rtol=1e-8)
    )
    s_lin, s_nl = lin.signals, nl.signals
    assert np.abs(s_lin - s_nl).max() < 1e-3 * np.abs(s_lin).max()
