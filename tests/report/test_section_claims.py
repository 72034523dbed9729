"""The claims of the workspace, EMA and chatter sections: each status follows from the
section's computed numbers (perturbed here past the stated thresholds), never typed in.

The inputs are synthetic stand-ins for what ``build`` passes to each section's ``_claims``
(a sweep's statistics, a modal comparison, the lobes' minima), so these tests run without
building the sections; ``tests/report/test_report.py`` checks the built report's
recorded statuses against the same rule. Reference values: the 1-DOF benchmark of
Insperger and Stépán (2004) (the model file ``milling_1dof``) and the closed form of its
absolute limit, ``2 k zeta (1 +- zeta) / |K0_xx|`` (Altintas and Budak 1995; the same
formula, written out independently, in tests/analysis/test_chatter_zoa.py).
"""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from flexpkm.report import Claim
from flexpkm.report.sections import s07_workspace, s09_ema, s11_chatter


def _by_ref(claims: list[Claim], text: str) -> Claim:
    (c,) = [c for c in claims if text in c.ref]
    return c


# --- s07: configuration dependence over the slice -----------------------------------
def _stats(k_ratio: float, f_ratio: float) -> dict[str, Any]:
    var = {
        "min_dynamic_stiffness": {d: {"min": 1e6, "max": 1e6 * k_ratio} for d in "xyz"},
        "dominant_frequency": {d: {"min": 100.0, "max": 100.0 * f_ratio} for d in "xyz"},
    }
    return {"variables": var}


def test_workspace_trends_follow_the_spread_of_the_maps() -> None:
    amp, freq = "varies over the workspace", "and the peak frequencies"
    strong = s07_workspace._claims(_stats(1.5, 1.2), (50.0, 80.0))
    assert {c.status for c in strong} == {"reproduced"}
    flat = s07_workspace._claims(_stats(1.05, 1.005), (50.0, 50.1))  # below 10 % and 1 %
    assert _by_ref(flat, amp).status == "differs"
    assert _by_ref(flat, freq).status == "differs"
    # the amplitude spread alone decides the first, the frequency spread the second
    mixed = s07_workspace._claims(_stats(1.2, 1.005), (50.0, 50.1))
    assert _by_ref(mixed, amp).status == "reproduced"
    assert _by_ref(mixed, freq).status == "differs"
    assert all(c.kind == "trend" for c in strong)


# --- s09: the virtual hammer test ----------------------------------------------------
def _pair(t: int, f_test: float, f_model: float, z_test: float, z_model: float) -> dict[str, Any]:
    return {
        "test_mode": t,
        "test_freq_hz": f_test,
        "model_freq_hz": f_model,
        "freq_error": f_model / f_test - 1.0,
        "test_zeta": z_test,
        "model_zeta": z_model,
    }


def _ema_claims(
    f_test: list[float], *, f_shift: float = 0.0, z_shift: float = 0.0, k_shift: float = 0.0
) -> list[Claim]:
    modes = SimpleNamespace(freq_hz=np.array(f_test))
    vs_truth = {
        t + 1: _pair(t + 1, f, f * (1 + f_shift), 0.02 * (1 + z_shift), 0.02)
        for t, f in enumerate(f_test)
    }
    after = SimpleNamespace(to_dict=lambda: {"pairs": list(vs_truth.values())})
    stiffness = s09_ema.TRUE_SERVO_STIFFNESS * (1 + k_shift)
    return s09_ema._claims(modes, vs_truth, after, stiffness)


def test_ema_trends_follow_the_identification_errors() -> None:
    f_test = [84.0, 84.2, 300.0]
    good = _ema_claims(f_test, f_shift=0.002, z_shift=0.05, k_shift=0.01)
    freq, zeta, upd = (
        _by_ref(good, "identifies the natural frequencies"),
        _by_ref(good, "identifies the modal damping"),
        _by_ref(good, "updated from the experiments"),
    )
    assert (freq.status, zeta.status, upd.status) == ("reproduced",) * 3
    bad_f = _ema_claims(f_test, f_shift=0.02)  # 2 % > the 1 % threshold
    assert _by_ref(bad_f, "identifies the natural frequencies").status == "differs"
    assert _by_ref(bad_f, "updated from the experiments").status == "differs"
    bad_z = _ema_claims(f_test, z_shift=0.3)  # 30 % > 20 %
    assert _by_ref(bad_z, "identifies the modal damping").status == "differs"
    bad_k = _ema_claims(f_test, k_shift=-0.08)  # 8 % > 5 %
    assert _by_ref(bad_k, "updated from the experiments").status == "differs"


def test_ema_fig_3_15_claims_use_the_identified_modes() -> None:
    # repeated pairs count once; the 2nd mode is the identified one near 157 Hz, if any
    assert s09_ema.distinct_hz([84.0, 84.3, 160.0, 466.0]) == [84.0, 160.0, 466.0]
    seen = _ema_claims([84.0, 84.3, 160.0, 466.0])
    first = _by_ref(seen, "1st mode")
    second = _by_ref(seen, "2nd mode")
    assert first.ours == 84.0 and first.status == "reproduced" and first.fitted
    assert second.ours == 160.0 and second.status == "reproduced"
    # numeric: past the 10 % tolerance the status flips
    assert first.allowed is not None and isinstance(first.thesis, float)
    assert dataclasses.replace(first, ours=first.thesis - 1.01 * first.allowed).status == "differs"
    unseen = _ema_claims([84.0, 84.3, 466.0])  # the yaw moves neither sensor point
    assert _by_ref(unseen, "2nd mode").status == "not yet"
    assert "cannot see" in _by_ref(unseen, "2nd mode").note


# --- s11: the benchmark and prototype III --------------------------------------------
def test_closed_form_limit_of_the_benchmark() -> None:
    from flexpkm.analysis.chatter import milling_from_model, zoa_absolute_limit
    from flexpkm.models import load_model

    # Insperger and Stepan (2004): k = m wn^2 with m = 0.03993 kg, 922 Hz, zeta = 0.011;
    # slotting with 2 teeth: K0_xx = (N / 2 pi) [Kn pi / 2] (sin^2 vanishes at 0 and pi)
    process, system = milling_from_model(
        load_model("milling_1dof", ["cutting.radial_immersion=1"], kind="milling")
    )
    k = 0.03993 * (2 * math.pi * 922.0) ** 2
    k0 = 2 / (2 * math.pi) * 2e8 * math.pi / 2
    expected = 2 * k * 0.011 * (1 + 0.011) / k0
    assert s11_chatter.altintas_budak_limit(system, process) == pytest.approx(expected, rel=1e-6)
    assert zoa_absolute_limit(system, process).depth == pytest.approx(expected, rel=1e-6)


def _chatter_claims(
    lim_factor: float = 1.0,
    slot: tuple[float, float] = (0.30, 0.32),
    low: tuple[float, float, str, int] = (1.8, 1.6, "flip", 15),
    spread: float = 2.0,
    roll: float = 1.5,
) -> list[Claim]:
    limits = {1.0: (0.3e-3, 0.3e-3 * lim_factor), 0.05: (1.8e-3, 1.8e-3)}
    minima = {1.0: (*slot, "hopf", 0), 0.05: low}
    return s11_chatter._claims(limits, minima, spread, roll)


def test_chatter_claims_follow_their_numbers() -> None:
    assert {c.status for c in _chatter_claims()} == {"reproduced"}
    # numeric: the library's limit off the closed form by more than 1e-6
    lim = _by_ref(_chatter_claims(lim_factor=1 + 1e-4), "a/D = 1")
    assert lim.kind == "value" and lim.status == "differs"
    # trends
    assert _by_ref(_chatter_claims(slot=(0.30, 0.36)), "agree in slotting").status == "differs"
    no_flip = _chatter_claims(low=(1.8, 1.8, "hopf", 0))
    assert _by_ref(no_flip, "flip lobes").status == "differs"
    flat = _chatter_claims(spread=1.05, roll=1.02)
    assert _by_ref(flat, "configuration").status == "differs"
    assert _by_ref(flat, "redundant roll").status == "differs"


def test_chirp_claims_follow_the_identified_modes() -> None:
    # Table 5.1 (1x tip mass) in rad/s: 222.63, 1787.1, 5188
    w = np.array(s09_ema.TABLE_5_1_OMEGA)
    pairs = [_pair(r + 1, f, f, 0.0101, 0.01) for r, f in enumerate(w / (2 * np.pi))]
    good = s09_ema._chirp_claims(pairs, 0.01)
    assert {c.status for c in good} == {"reproduced"}
    table = [c for c in good if c.ref.startswith("Table 5.1")]
    assert [c.ours for c in table] == pytest.approx(list(w))
    assert all(c.fitted for c in table)
    # omega_2 1.5 % off: the value claim flips, the identification trends do not
    off = [dict(e) for e in pairs]
    off[1]["test_freq_hz"] *= 1.015
    moved = s09_ema._chirp_claims(off, 0.01)
    assert _by_ref(moved, "omega_2").status == "differs"
    assert _by_ref(moved, "omega_1").status == "reproduced"
    # a damping 30 % off the truth's
    damped = s09_ema._chirp_claims([{**e, "test_zeta": 0.013} for e in pairs], 0.01)
    assert _by_ref(damped, "chirp test identifies the modal damping").status == "differs"
    # a mode the test missed: its Table 5.1 row is not computed
    assert _by_ref(s09_ema._chirp_claims(pairs[:2], 0.01), "omega_3").status == "not yet"
