"""Closed-loop FRFs, attenuation and time responses (thesis Figs 5.6, 5.7, 5.15)."""

from __future__ import annotations

import numpy as np
import pytest

import control
from flexpkm.control import (
    IRCController,
    chirp,
    closed_loop_frf,
    table51_family,
    time_response,
)
from flexpkm.errors import InputError

C = IRCController("standard-irc", 2100.0, 22.0, -0.089)


def test_attenuation_is_peak_ratio() -> None:
    fam = table51_family()
    cl = closed_loop_frf(C, fam)
    assert cl.attenuation_db.shape == (2, 3)
    # independent: peak ratio in the mode-1 band on a dense linear grid
    w = np.linspace(222.63 / np.sqrt(2), 222.63 * np.sqrt(2), 20001)
    dense = closed_loop_frf(C, fam.subset([0]), w)
    ref = 20 * np.log10(np.abs(dense.open_loop[0]).max() / np.abs(dense.closed_loop[0]).max())
    assert cl.attenuation_db[0, 0] == pytest.approx(ref, abs=0.05)
    assert cl.worst_case_T_db().shape == cl.omega.shape


def test_zero_gain_gives_no_attenuation() -> None:
    fam = table51_family()
    cl = closed_loop_frf(C.with_(k=0.0), fam)
    np.testing.assert_allclose(cl.closed_loop, cl.open_loop, rtol=1e-12)
    assert np.max(np.abs(cl.attenuation_db)) < 0.1


def test_chirp_amplitude_and_span() -> None:
    t = np.linspace(0, 1, 20001)
    d = chirp(t)
    assert np.max(d) - np.min(d) == pytest.approx(3.0, abs=1e-3)  # 3 V peak to peak


def test_time_response_chirp_reduces_rms_and_checks_voltage() -> None:
    fam = table51_family()
    tr = time_response(C, fam, duration=0.5, fs_hz=20000.0, f1_hz=1000.0)
    assert tr.signals.shape == (4, tr.t.shape[0])
    assert tr.rms_reduction_db() > 0.0
    # independent: python-control's feedback + forced_response on the same chirp
    _ss = fam.state_space(0)
    A, B, Cm = _ss.A, _ss.B, _ss.C
    num, den = C.feedback_tf()
    T = control.feedback(control.ss(A, B, Cm, 0), control.tf(num, den))
    ref = control.forced_response(T, tr.t, tr.signals[0]).outputs
    np.testing.assert_allclose(tr.signals[2], ref, rtol=1e-6, atol=1e-6 * np.max(np.abs(ref)))
    assert not tr.exceeds_limit
    tight = time_response(C, fam, duration=0.5, fs_hz=20000.0, voltage_limit=1e-3)
    assert tight.exceeds_limit
    assert tight.to_dict()["peak_control_voltage_v"] > 1e-3


def test_impulse_response_decays_faster_with_control() -> None:
    fam = table51_family()
    tr = time_response(C, fam, signal="impulse", duration=0.3, fs_hz=20000.0, amplitude=1e-3)
    tail = tr.t > 0.15
    assert np.max(np.abs(tr.signals[2, tail])) < 0.2 * np.max(np.abs(tr.signals[1, tail]))


def test_time_response_validation() -> None:
    fam = table51_family()
    with pytest.raises(InputError, match="signal"):
        time_response(C, fam, signal="step")
    with pytest.raises(InputError, match="duration"):
        time_response(C, fam, duration=-1.0)
