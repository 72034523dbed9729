"""Controllability of the smart link's PZT pairs (thesis section 4.2-4.3, Fig. 4.8)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexpkm.analysis.controllability import (
    controllability_sweep,
    smartlink_gramians,
)
from flexpkm.errors import InputError
from flexpkm.models import load_model
from flexpkm.piezo import build_smartlink
from flexpkm.systems.gramians import (
    controllability_gramian,
    controllability_index,
    lyapunov_residual,
)

SMART = load_model("smartlink", kind="smartlink")


def test_smartlink_gramians_residual_and_modal_diagonal() -> None:
    link = build_smartlink(SMART, n_modes=10)
    ss = link.system.to_state_space()
    for t in (math.inf, 0.05):
        w, wo = smartlink_gramians(link, horizon=t)
        assert w.shape == (3, 20, 20) and wo.shape == (3, 10, 10)
        for j in range(3):
            assert float(lyapunov_residual(ss.A, ss.B[:, [j]], w[j], horizon=t)) < 1e-10
    # infinite horizon, [omega eta, eta'] coordinates: diagonal b^2 / (4 zeta omega)
    w, _ = smartlink_gramians(link, horizon=math.inf)
    scale = np.concatenate([link.omega, np.ones(10)])
    for j in range(3):
        wb = w[j] * np.outer(scale, scale)
        b = link.system.B_modal[:, j]
        expected = np.concatenate([b**2 / (4 * link.zeta * link.omega)] * 2)
        assert np.allclose(np.diag(wb), expected, rtol=1e-9)


def test_smartlink_superposition_eq_4_23() -> None:
    link = build_smartlink(SMART, n_modes=3)
    w, wo = smartlink_gramians(link)
    ss_all = controllability_gramian(*_ab(link), horizon=link.horizon)
    assert np.allclose(w.sum(axis=0), ss_all, rtol=1e-10, atol=1e-14 * np.abs(ss_all).max())
    sw = controllability_sweep(SMART, [1.0])
    assert sw.state_index_all[0, 0] == pytest.approx(float(controllability_index(w.sum(axis=0))))
    assert sw.output_index_all[0, 0] == pytest.approx(float(controllability_index(wo.sum(axis=0))))


def _ab(link: object) -> tuple[np.ndarray, np.ndarray]:
    ss = link.system.to_state_space()  # type: ignore[attr-defined]
    return ss.A, ss.B


def _fig_4_8_trends(idx: np.ndarray) -> list[bool]:
    """The five Fig. 4.8 statements for indices ``(n_scales, 3)`` on scales 0, 1, ..., 10x:
    pair 1 falls monotonically; pair 2 stays below its 0x value and is lower at 10x than
    at 1x; pair 3 gains from 0x to 1x and then falls."""
    return [
        bool(np.all(np.diff(idx[:, 0]) < 0)),
        bool(np.all(idx[1:, 1] < idx[0, 1])),
        bool(idx[-1, 1] < idx[1, 1]),
        bool(idx[1, 2] > idx[0, 2]),
        bool(idx[-1, 2] < idx[1, 2]),
    ]


def test_fig_4_8_trends_with_tuned_settings() -> None:
    """Thesis Fig. 4.8 / section 4.3.2: pairs 1 and 2 lose controllability as the tip
    mass grows, pair 3 gains from 0x to 1x.

    NOTE: the thesis's horizon and output point are lost; the model file's horizon 0.05 s
    and output point L/4 were *chosen* (on the first [E] plant) so that these trends
    appear.  With the preferred [E] plant (issue 10 item 0, not retuned) they no longer all
    appear: the output-index trends still do, but pair 2's STATE index rises above its 0x
    value (up to 1.18 x at 2x tip mass) before it falls -- Fig. 4.8a's pair-2 trend is not
    reproduced.  This pins what the embedded settings give; it is not evidence for the
    model.
    """
    scales = np.linspace(0.0, 10.0, 11)
    sw = controllability_sweep(SMART, scales)
    assert sw.horizon == 0.05 and sw.position == pytest.approx(SMART.beam.length / 4, rel=1e-3)
    assert _fig_4_8_trends(sw.state_index[0]) == [True, False, True, True, True]
    assert _fig_4_8_trends(sw.output_index[0]) == [True] * 5
    pair2 = sw.state_index[0][:, 1] / sw.state_index[0][0, 1]
    assert pair2.max() == pytest.approx(1.18, abs=0.01) and scales[np.argmax(pair2)] == 2.0


def test_fig_4_8_trends_window_of_the_tuned_settings() -> None:
    """Where the trends hold with the preferred plant: no horizon gives all five state-index
    trends (t = 0.01 s: pair 3 does not gain from 0x to 1x; t >= 0.02 s: pair 2 rises above
    its 0x value; t >= 0.5 s also pair 2 at 10x above 1x); the output-index trends at L/4
    hold for 0.02 s <= t <= 0.5 s (t = inf: pair 2 rises), not at L/2 (pair 2) nor at the
    tip (pair 3 does not gain)."""
    scales = np.linspace(0.0, 10.0, 11)
    state = {
        t: _fig_4_8_trends(controllability_sweep(SMART, scales, horizon=t).state_index[0])
        for t in (0.01, 0.02, 0.1, 0.5)
    }
    assert state[0.01] == [True, True, True, False, True]
    assert state[0.02] == [True, False, True, False, True]
    assert state[0.1] == [True, False, True, True, True]
    assert state[0.5] == [True, False, False, True, True]
    for t in (0.02, 0.5):
        out = controllability_sweep(SMART, scales, horizon=t)
        assert _fig_4_8_trends(out.output_index[0]) == [True] * 5
    out_inf = controllability_sweep(SMART, scales, horizon=math.inf)
    assert _fig_4_8_trends(out_inf.output_index[0]) == [True, False, True, True, True]
    length = SMART.beam.length
    mid = controllability_sweep(SMART, scales, position=length / 2)
    assert _fig_4_8_trends(mid.output_index[0]) == [True, False, True, True, True]
    tip = controllability_sweep(SMART, scales, position=length)
    assert _fig_4_8_trends(tip.output_index[0]) == [True, True, True, False, True]


def test_fig_4_8_infinite_horizon_differs_for_pair_2() -> None:
    """With the infinite-horizon Gramian, eigenvalues of the [eta, eta'] Gramian scale like
    b^2/(4 zeta omega^3); the falling frequencies win over the falling slopes for pair 2,
    whose state index then *rises* with tip mass."""
    sw = controllability_sweep(SMART, [0.0, 1.0, 4.0, 10.0], horizon=math.inf)
    st_idx = sw.state_index[0]
    assert st_idx[-1, 1] > st_idx[0, 1]
    assert np.all(np.diff(st_idx[:, 0]) < 0)  # pair 1 still falls


def test_parameter_map_sweep() -> None:
    # numpy values must work like a list (they were once formatted into TOML as
    # "np.float64(0.1)" and failed)
    sw = controllability_sweep(
        SMART, [0.0, 1.0], parameter="pzt.3.center", values=np.array([0.1215, 0.13, 0.14])
    )
    assert sw.state_index.shape == (3, 2, 3) and sw.output_index_all.shape == (3, 2)
    assert sw.omega.shape == (3, 2, 3)
    # moving pair 3 towards the tip changes its controllability and the frequencies
    assert not np.allclose(sw.omega[0], sw.omega[2])
    assert not np.allclose(sw.state_index[0, :, 2], sw.state_index[2, :, 2], rtol=0.1, atol=0)
    d = sw.to_dict()
    assert d["parameter"] == "pzt.3.center" and len(d["values"]) == 3
    with pytest.raises(InputError, match="values"):
        controllability_sweep(SMART, [1.0], parameter="pzt.3.center", values=[math.nan])
    with pytest.raises(InputError, match="together"):
        controllability_sweep(SMART, [1.0], parameter="pzt.3.center")
    # a value the model rejects (pair 3 off the beam end) is recorded, not fatal, and the
    # other values are what they are alone
    mixed = controllability_sweep(
        SMART, [0.0, 1.0], parameter="pzt.3.center", values=[0.1215, 0.155, 0.14]
    )
    assert mixed.feasible.tolist() == [True, False, True]
    assert mixed.reasons[1].startswith("invalid_model: ") and "pzt.3" in mixed.reasons[1]
    assert np.all(np.isnan(mixed.state_index[1])) and np.all(np.isnan(mixed.omega[1]))
    np.testing.assert_array_equal(mixed.state_index[[0, 2]], sw.state_index[[0, 2]])
    np.testing.assert_array_equal(mixed.omega[[0, 2]], sw.omega[[0, 2]])
    rec = mixed.to_dict()["feasibility"][1]
    assert rec["reason"] == "invalid_model" and rec["value"] == 0.155 and not rec["feasible"]
    assert sw.reasons == () and sw.feasible.all() and sw.to_dict()["n_infeasible"] == 0
    marker = mixed.plot().get_lines()[-1]  # the infeasible value: a dotted vertical line
    assert marker.get_label() == "infeasible" and list(marker.get_xdata()) == [0.155, 0.155]


def test_parameter_map_plot_draws_one_curve_per_pair_and_tip_mass() -> None:
    sweep = controllability_sweep(
        SMART, [0.0, 1.0], parameter="beam.thickness", values=[0.0018, 0.002, 0.0022]
    )
    ax = sweep.plot()
    lines = ax.get_lines()
    assert len(lines) == 2 * 3  # 2 tip masses x 3 pairs
    np.testing.assert_allclose(lines[0].get_xdata(), [0.0018, 0.002, 0.0022])
    np.testing.assert_allclose(lines[0].get_ydata(), sweep.state_index[:, 0, 0])
    assert "beam.thickness" in ax.get_xlabel()
