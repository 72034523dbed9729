"""Milling stability: bad input gets one clear error naming the argument; model files."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from flexpkm.analysis.chatter import (
    MillingProcess,
    ToolTipFRF,
    milling_from_model,
    process_from_model,
    sdm_lobes,
    stability_lobes,
    tool_tip_system,
    zoa_lobes,
)
from flexpkm.errors import InputError, ModelFileError
from flexpkm.models import load_model
from flexpkm.systems import ModalSystem

SYSTEM = tool_tip_system([2 * math.pi * 922.0], [0.011], [0.03993], ["x"])
PROCESS = MillingProcess(2, 6e8, 2e8, 0.05, "down")


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"teeth": 0}, "teeth"),
        ({"tangential_coefficient": 0.0}, "tangential_coefficient"),
        ({"tangential_coefficient": -6e8}, "tangential_coefficient"),
        ({"normal_coefficient": -1.0}, "normal_coefficient"),
        ({"radial_immersion": 0.0}, "radial_immersion"),
        ({"radial_immersion": 1.2}, "radial_immersion"),
        ({"radial_immersion": math.nan}, "radial_immersion"),
        ({"direction": "climb"}, "direction"),
        ({"helix_angle": -0.1}, "helix_angle"),
        ({"helix_angle": 0.5}, "diameter"),
    ],
)
def test_process_rejects_bad_values(kwargs: dict, name: str) -> None:
    args = {
        "teeth": 2,
        "tangential_coefficient": 6e8,
        "normal_coefficient": 2e8,
        "radial_immersion": 0.5,
    } | kwargs
    with pytest.raises(InputError, match=name):
        MillingProcess(**args)


@given(st.one_of(st.floats(max_value=0.0), st.floats(min_value=1.0, exclude_min=True)))
def test_immersion_outside_unit_interval_is_rejected(value: float) -> None:
    with pytest.raises(InputError, match="radial_immersion"):
        MillingProcess(2, 6e8, 2e8, value)


@given(st.floats(min_value=1e-6, max_value=1.0))
def test_immersion_inside_unit_interval_is_accepted(value: float) -> None:
    p = MillingProcess(2, 6e8, 2e8, value, "up")
    assert 0.0 <= p.entry_angle < p.exit_angle <= math.pi


def test_no_modes_is_an_error() -> None:
    with pytest.raises(InputError, match="at least one mode"):
        tool_tip_system([], [], [], [])


def test_mode_arguments_are_checked() -> None:
    with pytest.raises(InputError, match="modal_mass"):
        tool_tip_system([1000.0], [0.01], [-1.0], ["x"])
    with pytest.raises(InputError, match="direction"):
        tool_tip_system([1000.0], [0.01], [1.0], ["z"])
    with pytest.raises(InputError, match="direction"):
        tool_tip_system([1000.0, 2000.0], [0.01], [1.0, 1.0], ["x"])


@pytest.mark.parametrize("rpm", [[6000.0, 5000.0], [5000.0, 5000.0], [], [-100.0, 100.0]])
def test_rpm_must_be_positive_and_increasing(rpm: list[float]) -> None:
    for func in (zoa_lobes, sdm_lobes):
        with pytest.raises(InputError, match="rpm"):
            func(SYSTEM, PROCESS, rpm)


def test_sdm_needs_a_damped_modal_model() -> None:
    frf = ToolTipFRF.from_system(SYSTEM, np.linspace(100.0, 20000.0, 500))
    with pytest.raises(InputError, match="ModalSystem"):
        sdm_lobes(frf, PROCESS, [5000.0])
    undamped = tool_tip_system([5000.0], [0.0], [1.0], ["x"])
    with pytest.raises(InputError, match="zeta"):
        sdm_lobes(undamped, PROCESS, [5000.0])


def test_dynamics_must_be_a_two_by_two_receptance() -> None:
    three = ModalSystem([5000.0], [0.01], [[1.0, 0.0, 0.0]], [[1.0], [0.0], [0.0]])
    with pytest.raises(InputError, match="2 outputs"):
        zoa_lobes(three, PROCESS, [5000.0])
    velocity = ModalSystem([5000.0], [0.01], [[1.0, 0.0]], [[1.0], [0.0]], Cv_modal=[[1.0], [0.0]])
    with pytest.raises(InputError, match="receptance"):
        sdm_lobes(velocity, PROCESS, [5000.0])
    with pytest.raises(InputError, match="dynamics"):
        zoa_lobes(np.eye(2), PROCESS, [5000.0])


def test_method_options_are_checked() -> None:
    with pytest.raises(InputError, match="method"):
        stability_lobes(SYSTEM, PROCESS, [5000.0], method="fdm")
    with pytest.raises(InputError, match="sdm"):
        stability_lobes(SYSTEM, PROCESS, [5000.0], method="zoa", steps=10)
    with pytest.raises(InputError, match="steps"):
        sdm_lobes(SYSTEM, PROCESS, [5000.0], steps=0)
    with pytest.raises(InputError, match="depth_max"):
        sdm_lobes(SYSTEM, PROCESS, [5000.0], depth_start=1e-3, depth_max=1e-4)
    with pytest.raises(InputError, match="scan_ratio"):
        sdm_lobes(SYSTEM, PROCESS, [5000.0], scan_ratio=1.0)


def test_sampled_frf_is_checked() -> None:
    with pytest.raises(InputError, match="omega"):
        ToolTipFRF([2.0, 1.0], np.zeros((2, 2, 2)))
    with pytest.raises(InputError, match="H"):
        ToolTipFRF([1.0, 2.0], np.zeros((2, 2, 3)))


# --- model files --------------------------------------------------------------------


def test_embedded_benchmark_model() -> None:
    m = load_model("milling_1dof", kind="milling")
    process, system = milling_from_model(m)
    # Insperger and Stepan (2004) / Ding et al. (2010): the benchmark's values
    assert (process.teeth, process.direction) == (2, "down")
    assert process.tangential_coefficient == 6e8 and process.normal_coefficient == 2e8
    assert process.radial_immersion == 0.05
    np.testing.assert_allclose(system.omega, [2 * math.pi * 922.0])
    np.testing.assert_allclose(system.zeta, [0.011])
    # receptance 1 / (m (wn^2 - w^2)) at w = 0: 1 / k along x only
    h0 = system.frf(np.array([1e-9]))[:, :, 0]
    np.testing.assert_allclose(h0.real, [[1 / (0.03993 * (2 * math.pi * 922.0) ** 2), 0], [0, 0]])


def test_helix_and_units_of_the_model_file() -> None:
    m = load_model(
        "milling_1dof",
        ["cutting.helix_angle_deg=30", "cutting.diameter=0.02", "mode.1.direction='y'"],
    )
    process, system = milling_from_model(m)
    assert process.helix_angle == pytest.approx(math.pi / 6)
    assert process.diameter == 0.02
    assert system.C_modal[1, 0] != 0 and system.C_modal[0, 0] == 0


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("cutting.tangential_coefficient=-6e8", "cutting.tangential_coefficient"),
        ("cutting.normal_coefficient=0", "cutting.normal_coefficient"),
        ("cutting.radial_immersion=1.5", "cutting.radial_immersion"),
        ("cutting.radial_immersion=0", "cutting.radial_immersion"),
        ("cutting.direction='side'", "cutting.direction"),
        ("cutting.helix_angle_deg=30", "cutting.diameter"),
        ("mode.1.zeta=0", "mode.1.zeta"),
        ("mode.1.direction='z'", "mode.1.direction"),
        ("cutting.teeth=true", "cutting.teeth"),
    ],
)
def test_bad_model_file_values(override: str, key: str) -> None:
    with pytest.raises(ModelFileError, match=key.replace(".", r"\.")):
        load_model("milling_1dof", [override])


def test_a_file_without_modes_holds_the_cut_only() -> None:
    # a milling file may leave the structure to a machine model or a measurement: it
    # loads, gives the process, and asking it for the tool-tip modes is the clear error
    cut = load_model("milling_1dof", ["mode=[]"])
    assert cut.mode == []
    process = process_from_model(cut)
    assert process == milling_from_model(load_model("milling_1dof"))[0]
    with pytest.raises(InputError, match=r"at least one \[\[mode\]\]"):
        milling_from_model(cut)
    pkm_cut = load_model("milling_pkm", kind="milling")
    assert pkm_cut.mode == [] and process_from_model(pkm_cut).radial_immersion == 0.5


def test_milling_from_model_checks_its_argument() -> None:
    with pytest.raises(InputError, match="MillingModel"):
        milling_from_model(load_model("smartlink"))  # type: ignore[arg-type]
    with pytest.raises(InputError, match="MillingModel"):
        process_from_model(load_model("smartlink"))  # type: ignore[arg-type]
