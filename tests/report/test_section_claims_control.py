"""The claims of the smart-link, control and PKM-link sections: each status follows from the
section's computed numbers, perturbed here past the stated thresholds.

Synthetic stand-ins for what each ``build`` passes on; thesis values: Table 5.1 (the
sections' own copy), Fig. 5.13's ranges 153–229, 368–465 and 1296–1342 Hz (parameters.md).
"""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace
from typing import Any

import numpy as np

from flexpkm.report import Claim
from flexpkm.report.sections import s04_smartlink, s05_control, s10_pkm_link


def _by_ref(claims: list[Claim], text: str) -> Claim:
    (c,) = [c for c in claims if text in c.ref]
    return c


# --- s04 -----------------------------------------------------------------------------
T51 = s04_smartlink.TABLE_5_1
OMEGA = np.array([T51[1.0][0], T51[4.0][0]])
RESIDUES = np.array([T51[1.0][1], T51[4.0][1]])
UNIFORM = {1.0: [1.12 * v for v in T51[1.0][0]], 4.0: [1.15 * v for v in T51[4.0][0]]}


def test_table_5_1_claims_flip_past_their_tolerance() -> None:
    claims = s04_smartlink._table_claims(OMEGA * 1.004, RESIDUES * 0.99, UNIFORM)
    table = [c for c in claims if c.ref.startswith("Table 5.1")]
    assert len(table) == 12 and all(c.fitted and c.status == "reproduced" for c in table)
    w1 = _by_ref(claims, "1x: omega_1")
    assert w1.allowed is not None and isinstance(w1.thesis, float)
    assert dataclasses.replace(w1, ours=w1.thesis + 1.01 * w1.allowed).status == "differs"
    # the stepped model no longer closer than the uniform one for mode 2 at 4x
    worse = OMEGA.copy()
    worse[1, 1] *= 1.2
    flipped = s04_smartlink._table_claims(worse, RESIDUES, UNIFORM)
    assert _by_ref(flipped, "closer than the uniform").status == "differs"
    assert _by_ref(flipped, "4x: omega_2").status == "differs"


def test_mode_2_and_collocation_claims_follow_the_residues() -> None:
    good = s04_smartlink._table_claims(OMEGA, RESIDUES, UNIFORM)
    # Table 5.1 itself: F2/w2^2 is 0.115 and 0.099 of the smaller of modes 1 and 3
    assert _by_ref(good, "mode 2 poorly").status == "reproduced"
    assert _by_ref(good, "alternate").status == "reproduced"
    strong2 = RESIDUES.copy()
    strong2[:, 1] *= 3.0  # 0.35 > 0.2
    assert _by_ref(s04_smartlink._table_claims(OMEGA, strong2, UNIFORM), "mode 2").status == (
        "differs"
    )
    negative = RESIDUES.copy()
    negative[1, 2] = -1.0  # not collocated
    assert _by_ref(s04_smartlink._table_claims(OMEGA, negative, UNIFORM), "alternate").status == (
        "differs"
    )


def test_strain_and_fig_4_8_claims() -> None:
    all_true = [True] * 5
    claims = s04_smartlink._shape_claims([1.0, 2.0, 3.0], [1.5, 2.5, 3.5], all_true, all_true, 0.05)
    assert {c.status for c in claims} == {"reproduced"}
    pair2_rises = [True, False, True, True, True]
    mixed = s04_smartlink._shape_claims(
        [1.0, 2.0, 3.0], [1.5, 1.9, 3.5], pair2_rises, all_true, 0.05
    )
    assert _by_ref(mixed, "overestimates the strain").status == "differs"  # mode 2: 1.9 < 2
    assert _by_ref(mixed, "(a) state index: pairs 1 and 2").status == "differs"
    assert _by_ref(mixed, "(b) output index: pairs 1 and 2").status == "reproduced"
    assert _by_ref(mixed, "same trends").status == "differs"
    no_gain = [True, True, True, False, True]
    assert (
        _by_ref(
            s04_smartlink._shape_claims([1.0] * 3, [2.0] * 3, no_gain, all_true, 0.05),
            "(a) state index: pair 3",
        ).status
        == "differs"
    )


def test_fig_4_8_trends_read_the_index_arrays() -> None:
    scales = np.array([0.0, 1.0, 4.0, 10.0])
    idx = np.empty((1, 4, 3))
    idx[0, :, 0] = [4.0, 3.0, 2.0, 1.0]  # pair 1 falls
    idx[0, :, 1] = [4.0, 3.5, 3.0, 2.0]  # pair 2 below its 0x value, 10x below 1x
    idx[0, :, 2] = [1.0, 3.0, 2.0, 0.5]  # pair 3 gains 0x -> 1x, then falls
    sw = SimpleNamespace(tip_mass_scale=scales, state_index=idx, output_index=idx)
    assert s04_smartlink.fig_4_8_trends(sw, "state") == [True] * 5
    idx2 = idx.copy()
    idx2[0, 2, 1] = 5.0  # pair 2 rises above 0x at 4x
    sw2 = SimpleNamespace(tip_mass_scale=scales, state_index=idx2, output_index=idx)
    assert s04_smartlink.fig_4_8_trends(sw2, "state")[1] is False
    assert s04_smartlink.fig_4_8_trends(sw2, "output")[1] is True


# --- s10 -----------------------------------------------------------------------------
RANGES = [(153.0, 229.0), (368.0, 465.0), (1296.0, 1342.0)]
NAMES = ["joint 1", "joint 2", "bending"]


def _s10(freq: np.ndarray, att: float = 3.5) -> list[Claim]:
    inside = np.array(
        [[lo <= f <= hi for f, (lo, hi) in zip(row, RANGES, strict=True)] for row in freq]
    )
    spread = (freq.max(axis=0) - freq.min(axis=0)) / freq.mean(axis=0)
    return s10_pkm_link._claims(
        NAMES, freq, RANGES, inside, spread, {"at 4 kHz": (att, 4000.0)}, 3.0
    )


def test_pkm_link_claims_follow_the_sets() -> None:
    freq = np.array([[200.0, 410.0, 1310.0], [205.0, 412.0, 1320.0]])
    good = _s10(freq)
    assert {c.status for c in good} == {"reproduced"}
    assert all(c.fitted for c in good if c.ref.startswith("Fig. 5.13"))
    out = freq.copy()
    out[1, 2] = 1350.0  # above 1342 Hz
    assert _by_ref(_s10(out), "bending set at").status == "differs"
    moving = freq.copy()
    moving[1, 0] = 228.0  # 13 % spread in the first set
    assert _by_ref(_s10(moving), "low sets").status == "differs"
    assert _by_ref(_s10(freq, att=-0.1), "suppressed").status == "differs"


# --- s05 -----------------------------------------------------------------------------
def _design(scheme: str, a1: float, a3: float, scale: float = 1.0) -> Any:
    ev = SimpleNamespace(
        worst=lambda m: ({1: a1, 3: a3}[m], None),
        reference=(("1x", "4x"), np.array([[10.5, 0.0], [12.0, 0.0]])),
    )
    ctrl = SimpleNamespace(scheme=scheme, feedback_frf=lambda w: scale / (1.0 + 1j * w))
    return SimpleNamespace(controller=ctrl, evaluation=ev)


def _cmp(designs: list[Any], k_mod: float = 0.6, frac: float = 0.95) -> Any:
    th = SimpleNamespace(
        K_sampled={"modified-irc": k_mod, "resonance-shifted-irc": 0.5},
        fraction_lower_qft_T=frac,
        K=0.24,
    )
    return SimpleNamespace(
        designs=designs,
        target_modes=[1, 3],
        loop=SimpleNamespace(fs_hz=4000.0, nyquist=2 * np.pi * 2000.0),
        options=SimpleNamespace(attainable_db=3.0),
        thesis=th,
    )


def test_control_claims_follow_the_attenuations() -> None:
    thesis_like = [
        _design("standard-irc", 12.0, 2.0),
        _design("resonance-shifted-irc", 11.0, 6.0),
        _design("modified-irc", 11.5, 6.5, scale=2.0),
    ]
    good = s05_control.thesis_claims(_cmp(thesis_like))
    assert {c.status for c in good} == {"reproduced"}, [
        c.ref for c in good if c.status != "reproduced"
    ]
    same = [
        _design("standard-irc", 6.0, -1.0),
        _design("resonance-shifted-irc", 6.0, -1.0),
        _design("modified-irc", 6.0, -1.0),
    ]
    bad = s05_control.thesis_claims(_cmp(same, k_mod=0.4, frac=0.6))
    for text in (
        "improves mode 3",
        "attenuated by the proposed",
        "QFT loop",
        "more gains",
        "each tuned",
    ):
        assert _by_ref(bad, text).status == "differs", text
    assert _by_ref(bad, "mode 1 at 1x and 4x").status == "reproduced"  # 10.5, 12 dB
