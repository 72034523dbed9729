"""Experimental modal analysis: test files, FRF estimation, automatic modal identification.

Pipeline::

    hits = read_time_records("hammer.uff")              # or simulate_hammer_test(system)
    frf = estimate_frf(hits, exp_window_end=0.05)       # H1 + coherence, hits averaged
    fit = identify_modes(frf, (2 * pi * 10, 2 * pi * 800))
    fit.modes.to_dict()                                 # {"modes": [...], "n_averages": 5}

A virtual test of a model, and the model updated from a test::

    setup = MachineSetup("Home", points=("tcp", "C"))   # or SmartLinkSetup()
    test = simulate_machine_test(model, setup, hits=[("tcp", "x"), ("tcp", "z")])
    write_uff_time("hammer.uff", test.records)          # simulate_smartlink_test: a chirp
    compare_modes(fit.modes, setup.predict(model))      # MAC and frequency table
    update_damping(model, fit.modes, setup).model       # the test's modal damping
    update_parameters(model, fit.modes, setup, {"structure.servo_stiffness": None})

Array contract: time records ``(n_signals, n_t)`` per hit, FRFs ``(n_out, n_in, n_freq)``,
mode shapes ``(n_dof, n_modes)``; SI units, rad/s.

References
----------
Thesis section 3.2.3 (hammer tests, multimode fit, modal damping), section 4.3.1
(smart-link damping from the peaks); Ewins, *Modal Testing*, 2nd ed., 2000.
"""

from flexpkm.ema.frf import (
    detect_double_hit,
    detect_overload,
    estimate_frf,
    exponential_window,
    force_window,
)
from flexpkm.ema.identify import (
    ModalIdentification,
    StabilisationChart,
    identify_modes,
    lsfd,
    mode_complexity,
)
from flexpkm.ema.io import (
    UFFContents,
    channel_from_name,
    read_csv,
    read_frf,
    read_lvm,
    read_modal_table,
    read_tdms,
    read_time_records,
    read_uff,
    write_model_toml,
    write_uff_frf,
    write_uff_modes,
    write_uff_time,
)
from flexpkm.ema.records import (
    FRF_FORMS,
    QUANTITIES,
    Channel,
    FRFData,
    ModalTable,
    TimeRecords,
    convert_frf,
)
from flexpkm.ema.sdof import SDOFEstimate, circle_fit, half_power, peak_picking
from flexpkm.ema.setups import (
    MachineSetup,
    ModalPrediction,
    SmartLinkSetup,
    VirtualTest,
    parse_direction,
    simulate_machine_test,
    simulate_smartlink_test,
)
from flexpkm.ema.update import (
    RESIDUALS,
    DampingUpdate,
    ModeComparison,
    ParameterUpdate,
    compare_modes,
    model_value,
    update_damping,
    update_parameters,
)
from flexpkm.ema.virtual import half_sine, simulate_hammer_test

__all__ = [
    "FRF_FORMS",
    "QUANTITIES",
    "RESIDUALS",
    "Channel",
    "DampingUpdate",
    "FRFData",
    "MachineSetup",
    "ModalIdentification",
    "ModalPrediction",
    "ModalTable",
    "ModeComparison",
    "ParameterUpdate",
    "SDOFEstimate",
    "SmartLinkSetup",
    "StabilisationChart",
    "TimeRecords",
    "UFFContents",
    "VirtualTest",
    "channel_from_name",
    "circle_fit",
    "compare_modes",
    "convert_frf",
    "detect_double_hit",
    "detect_overload",
    "estimate_frf",
    "exponential_window",
    "force_window",
    "half_power",
    "half_sine",
    "identify_modes",
    "lsfd",
    "mode_complexity",
    "model_value",
    "parse_direction",
    "peak_picking",
    "read_csv",
    "read_frf",
    "read_lvm",
    "read_modal_table",
    "read_tdms",
    "read_time_records",
    "read_uff",
    "simulate_hammer_test",
    "simulate_machine_test",
    "simulate_smartlink_test",
    "update_damping",
    "update_parameters",
    "write_model_toml",
    "write_uff_frf",
    "write_uff_modes",
    "write_uff_time",
]
