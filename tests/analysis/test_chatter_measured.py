"""Milling stability from a measured tool-tip FRF: channel selection, the zero-order
method on the sampled FRF, a modal model identified from it for the semi-discretisation.

The "measurement" is the exact receptance of a known three-mode, x-y coupled tool tip
(modes along axes turned by 0.4 rad, one channel recorded along -Y), written to a UFF 58
file with :func:`flexpkm.ema.write_uff_frf` and read back — so the reference values are the
same methods on the known modal model: the measured FRF must equal the model's to the
file's precision; the zero-order lobes on the sampled FRF must equal those of the model up
to the linear interpolation between 1 Hz lines; the identified model (pLSCF + LSFD,
:func:`flexpkm.ema.identify_modes`) must reproduce the model's modes and its
semi-discretised lobes.  With noise, the fit error must report the noise level.  An
exponential window of decay sigma makes the data H(i omega + sigma) (Fladung and Rost,
MSSP 11, 1997); the fit error evaluated there must vanish for the true model.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from flexpkm.analysis.chatter import (
    MillingProcess,
    ToolTipFRF,
    receptance_fit_error,
    sdm_lobes,
    tool_tip_frf,
    tool_tip_node,
    tool_tip_system,
    tool_tip_system_from_modal_constants,
    zoa_lobes,
)
from flexpkm.ema import Channel, FRFData, identify_modes, read_frf, write_uff_frf
from flexpkm.errors import InputError
from flexpkm.systems import ModalSystem

NODE = 7
FREQ_HZ = np.linspace(0.0, 2500.0, 2501)  # 1 Hz lines, the DC line included
PROCESS = MillingProcess(4, 6e8, 2e8, 0.5, "down")
RPM = np.linspace(5000.0, 25000.0, 60)


def coupled_tool_tip() -> ModalSystem:
    base = tool_tip_system(
        2 * np.pi * np.array([600.0, 660.0, 1500.0]),
        [0.03, 0.025, 0.02],
        [0.5, 0.6, 2.0],
        ["x", "y", "x"],
    )
    c, s = math.cos(0.4), math.sin(0.4)
    rot = np.array([[c, -s], [s, c]])
    return ModalSystem(base.omega, base.zeta, base.B_modal @ rot.T, rot @ base.C_modal)


SYSTEM = coupled_tool_tip()
XY = [(NODE, 1), (NODE, 2)]


def measurement(h: np.ndarray, *, window_decay: float = 0.0) -> FRFData:
    """Records as a lab would store them: response Y measured along -Y."""
    out = h.copy()
    out[1] *= -1.0
    return FRFData(
        out,
        2 * np.pi * FREQ_HZ,
        [Channel(NODE, 1, "displacement"), Channel(NODE, -2, "displacement")],
        [Channel(NODE, 1, "force"), Channel(NODE, 2, "force")],
        "receptance",
        window_decay=window_decay,
        source="synthetic",
    )


def channels(data: FRFData) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    return [(c.node, c.direction) for c in data.outputs], [
        (c.node, c.direction) for c in data.inputs
    ]


def fit(measured: ToolTipFRF, *, window_decay: float = 0.0) -> ModalSystem:
    sub = FRFData(
        measured.H,
        measured.omega,
        [Channel(NODE, d, "displacement") for d in (1, 2)],
        [Channel(NODE, d, "force") for d in (1, 2)],
        "receptance",
        window_decay=window_decay,
    )
    modes = identify_modes(sub, (float(measured.omega[0]), float(measured.omega[-1]))).modes
    assert modes.modal_constants is not None
    return tool_tip_system_from_modal_constants(
        modes.omega, modes.zeta, modes.modal_constants, XY, XY
    )


@pytest.fixture(scope="module")
def uff_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("frf") / "tooltip.uff"
    write_uff_frf(path, measurement(SYSTEM.frf(2 * np.pi * FREQ_HZ)))
    return path


def test_uff_round_trip_gives_the_signed_two_by_two_receptance(uff_file: Path) -> None:
    data = read_frf(uff_file)
    outs, ins = channels(data)
    assert tool_tip_node(outs, ins) == NODE
    measured = tool_tip_frf(data.omega, data.H, outs, ins)
    assert measured.omega[0] > 0 and measured.omega.size == FREQ_HZ.size - 1  # DC dropped
    exact = SYSTEM.frf(measured.omega)
    np.testing.assert_allclose(measured.H, exact, rtol=0, atol=1e-9 * np.abs(exact).max())


def test_zoa_on_the_sampled_frf_matches_the_modal_model(uff_file: Path) -> None:
    data = read_frf(uff_file)
    measured = tool_tip_frf(data.omega, data.H, *channels(data))
    exact = zoa_lobes(SYSTEM, PROCESS, RPM)
    sampled = zoa_lobes(measured, PROCESS, RPM)
    # linear interpolation between 1 Hz lines (half-power bands of 30-36 Hz)
    np.testing.assert_allclose(sampled.critical_depth, exact.critical_depth, rtol=2e-3)


def test_identified_model_reproduces_the_time_domain_lobes(uff_file: Path) -> None:
    data = read_frf(uff_file)
    measured = tool_tip_frf(data.omega, data.H, *channels(data))
    model = fit(measured)
    np.testing.assert_allclose(model.omega, SYSTEM.omega, rtol=1e-6)
    np.testing.assert_allclose(model.zeta, SYSTEM.zeta, rtol=1e-5)
    assert receptance_fit_error(model, measured) < 1e-6
    rpm = RPM[::6]
    ref = sdm_lobes(SYSTEM, PROCESS, rpm, steps=30).critical_depth
    got = sdm_lobes(model, PROCESS, rpm, steps=30).critical_depth
    np.testing.assert_allclose(got, ref, rtol=1e-5)


def test_fit_error_reports_the_noise_level() -> None:
    rng = np.random.default_rng(14)
    w = 2 * np.pi * FREQ_HZ[1:]
    h = SYSTEM.frf(w)
    level = 0.01
    noise = rng.standard_normal(h.shape) + 1j * rng.standard_normal(h.shape)
    noisy = ToolTipFRF(w, h + level * np.abs(h) * noise / math.sqrt(2))
    model = fit(noisy)
    err = receptance_fit_error(model, noisy)
    assert 0.5 * level < err < 2 * level  # the fit removes the noise, not the modes
    assert receptance_fit_error(model, ToolTipFRF(w, h)) < 0.2 * level
    np.testing.assert_allclose(model.omega, SYSTEM.omega, rtol=1e-3)
    rpm = RPM[::6]
    ref = sdm_lobes(SYSTEM, PROCESS, rpm, steps=30).critical_depth
    np.testing.assert_allclose(
        sdm_lobes(model, PROCESS, rpm, steps=30).critical_depth, ref, rtol=0.01
    )


def test_windowed_data_are_compared_where_they_were_measured() -> None:
    sigma = 40.0  # [1/s]
    w = 2 * np.pi * FREQ_HZ[1:]
    s = 1j * w + sigma
    den = (
        SYSTEM.omega[:, None] ** 2 + s[None, :] ** 2 + 2 * (SYSTEM.zeta * SYSTEM.omega)[:, None] * s
    )
    windowed = ToolTipFRF(w, np.einsum("or,rf,ri->oif", SYSTEM.C_modal, 1 / den, SYSTEM.B_modal))
    assert receptance_fit_error(SYSTEM, windowed, window_decay=sigma) < 1e-12
    assert receptance_fit_error(SYSTEM, windowed) > 0.05
    # the identification removes the window's damping (dzeta = sigma / omega_r)
    model = fit(windowed, window_decay=sigma)
    np.testing.assert_allclose(model.zeta, SYSTEM.zeta, rtol=1e-4)


def test_channel_errors_are_clear() -> None:
    h = np.zeros((2, 2, 3), complex)
    w = np.array([0.0, 1.0, 2.0])
    with pytest.raises(InputError, match="no node with x and y"):
        tool_tip_frf(w, h, [(1, 1), (1, 3)], [(1, 1), (1, 2)])
    with pytest.raises(InputError, match="several nodes"):
        tool_tip_node([(1, 1), (1, 2), (2, 1), (2, 2)], [(1, 1), (1, 2), (2, 1), (2, 2)])
    assert (
        tool_tip_node([(1, 1), (1, 2), (2, 1), (2, 2)], [(1, 1), (1, 2), (2, 1), (2, 2)], node=2)
        == 2
    )
    with pytest.raises(InputError, match="node 5"):
        tool_tip_node(XY, XY, node=5)
    with pytest.raises(InputError, match="shape"):
        tool_tip_frf(w, h, [*XY, (NODE, 3)], XY)
    with pytest.raises(InputError, match="modal_constants"):
        tool_tip_system_from_modal_constants([1.0], [0.01], np.zeros((2, 2, 2)), XY, XY)
    with pytest.raises(InputError, match="band"):
        receptance_fit_error(SYSTEM, ToolTipFRF(w[1:], h[:, :, 1:]), band=(10.0, 20.0))
