"""The thesis's comparison restated for the sampled loop over a plant set (issue 10 item 4)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flexpkm._io import to_jsonable
from flexpkm.control import (
    IRCController,
    TuningOptions,
    compare_schemes,
    sampled_gain_margin,
    smartlink_tip_mass_set,
)
from flexpkm.control.sampled import SampledLoop
from flexpkm.errors import InputError
from flexpkm.models import load_model

SMART = load_model("smartlink", kind="smartlink")


@pytest.fixture(scope="module")
def cmp():  # type: ignore[no-untyped-def]
    return compare_schemes(smartlink_tip_mass_set(SMART), options=TuningOptions(n_check=60))


@pytest.mark.slow
def test_comparison_on_the_sampled_loop(cmp) -> None:  # type: ignore[no-untyped-def]
    ds = {d.controller.scheme: d for d in cmp.designs}
    assert all(d.evaluation.stable_for_all_plants for d in cmp.designs)
    # the resonance-shifted and modified schemes are one family of physical controllers:
    # tuned each for itself they give the same K_fb
    w = np.geomspace(1.0, np.pi * 4000.0, 300)
    a = ds["resonance-shifted-irc"].controller.feedback_frf(w)
    b = ds["modified-irc"].controller.feedback_frf(w)
    assert np.max(np.abs(a - b)) / np.max(np.abs(b)) < 1e-4
    # the modified family contains the standard one
    assert ds["modified-irc"].objective_db >= ds["standard-irc"].objective_db - 1e-6
    # mode 3 is not attainable at 4 kHz; a higher rate is found and designed at
    assert [r.mode for r in cmp.rates] == [3]
    assert 4000.0 < cmp.rates[0].fs_hz < 8000.0
    assert cmp.rate_loop is not None and len(cmp.designs_at_rate) == 3
    # the thesis's procedure: resonance-shifted stable for K below a finite limit, the
    # modified one for every K (continuous, exact); both limited in the sampled loop
    th = cmp.thesis
    assert th is not None
    assert np.isfinite(th.K_continuous["resonance-shifted-irc"])
    assert np.isinf(th.K_continuous["modified-irc"])
    assert all(np.isfinite(v) and v > 0 for v in th.K_sampled.values())
    text = " ".join(cmp.findings)
    assert "same family of controllers" in text and "Mode 3 cannot be attenuated" in text


@pytest.mark.slow
def test_comparison_json_has_no_infinite_strings(cmp) -> None:  # type: ignore[no-untyped-def]
    d = cmp.to_dict()
    s = json.dumps(to_jsonable(d), allow_nan=False)  # raises on NaN/inf
    assert '"inf"' not in s
    th = d["thesis_procedure"]
    assert th["largest_stable_K_continuous"]["modified-irc"] is None and "null" in th["note"]
    rec = d["designs"][0]
    for key in ("physical_sensitivity", "stability", "attenuation_db", "qft_loop"):
        assert key in rec
    assert "Not the physical loop" in rec["qft_loop"]["definition"]
    assert rec["plant_set"]["type"] == "tip-mass family"


def test_gain_margin_of_the_sampled_loop() -> None:
    st = smartlink_tip_mass_set(SMART)
    fam = st.vertices()
    c = IRCController("standard-irc", 240.0, 0.0, -0.26)
    g = sampled_gain_margin(c, fam, SampledLoop())
    assert 1.0 < g < 64.0
    from flexpkm.control import discretise
    from flexpkm.control.sampled import closed_loop_spectral_radius, sample_plants

    sp = sample_plants(fam)

    def rho(f: float) -> float:
        cc = IRCController("standard-irc", 240.0 * f, 0.0, -0.26 / f)
        return float(np.max(closed_loop_spectral_radius(sp, discretise(cc, 4000.0))))

    assert rho(g * 0.995) < 1.0 < rho(g * 1.005)


def test_bad_arguments() -> None:
    st = smartlink_tip_mass_set(SMART)
    with pytest.raises(InputError, match="scheme"):
        compare_schemes(st, ["lqg"])
    with pytest.raises(InputError, match="at least one"):
        compare_schemes(st, [])
    with pytest.raises(InputError, match="mu"):
        compare_schemes(st, mu=1e300)


@pytest.mark.slow
def test_qft_panel_ties_template_bound_and_loop_by_colour(cmp) -> None:  # type: ignore[no-untyped-def]
    """The Nichols panel (Fig. 5.8): per drawn frequency the template, its robust-stability
    bound and the nominal loop's point share one colour, and the loop line never jumps
    across the chart (its phase is broken where it leaves (-360, 0])."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.colors import to_rgba

    fig = cmp.plot()
    ax = fig.axes[0]
    lines = ax.get_lines()
    points = [ln for ln in lines if ln.get_marker() == "."]
    rings = [ln for ln in lines if ln.get_marker() == "o"]
    assert len(points) == len(rings) >= 2
    assert len({to_rgba(ln.get_color()) for ln in points}) == len(points)
    for p, r in zip(points, rings, strict=True):
        assert to_rgba(p.get_color()) == to_rgba(r.get_color())
    (loop,) = [ln for ln in lines if ln.get_label() == "nominal QFT loop"]
    ph = np.asarray(loop.get_xdata(), dtype=float)
    seg = np.diff(ph)
    assert np.all(np.abs(seg[np.isfinite(seg)]) <= 180.0)
    assert np.nanmin(ph) > -360.0 and np.nanmax(ph) <= 0.0


def test_qft_t_peak_is_located_not_read_off_the_grid() -> None:
    """The QFT-loop |T| peak is refined between grid points: never below a 40 000-point
    evaluation of the same loop and within 0.01 dB of it (issue 10: peaks read on a
    600-point grid were off by up to 0.33 dB)."""
    from flexpkm.control.irc import IRCController
    from flexpkm.control.study import qft_view

    fam = smartlink_tip_mass_set(SMART).design_template()
    c = IRCController("standard-irc", k=238.7, p=0.0, delta=-0.2611)
    view = qft_view(c, fam, 1)
    w = np.geomspace(float(fam.omega.min()) * 0.3, 2 * np.pi * 1000.0, 40_000)
    lq = c.loop_frf(fam, w)
    dense = 20 * np.log10(np.abs(lq / (1 + lq)).max())
    assert dense - 1e-9 <= view.T_peak_db <= dense + 0.01
