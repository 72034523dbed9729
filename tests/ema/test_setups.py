"""Virtual tests of flexpkm models: the truth they simulate and the records they write.

References: the FE model's modes come from an independent path (``machine_frame`` ->
``assemble`` -> ``modal_analysis``, thesis eq. 3.2); a noise-free hammer FRF must be the
model's accelerance ``-omega^2 C diag(1 / (omega_r^2 - omega^2 + 2 i zeta_r omega_r
omega)) B`` (Ewins 2000, eq. 2.28), a periodic chirp's H1 exactly the model's FRF on its
DFT lines (no leakage, Ewins 2000 section 3.7).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from flexpkm.analysis.modal import modal_analysis
from flexpkm.ema import (
    MachineSetup,
    SmartLinkSetup,
    estimate_frf,
    parse_direction,
    read_time_records,
    simulate_machine_test,
    simulate_smartlink_test,
    write_uff_time,
)
from flexpkm.errors import InputError
from flexpkm.fem import assemble
from flexpkm.fem.frame import OutputPoint
from flexpkm.fem.pkm import machine_frame
from flexpkm.models import load_model

P3 = load_model("prototype3", kind="pkm")
LINK = load_model("smartlink", kind="smartlink")


def test_machine_prediction_is_the_fe_model_at_the_points() -> None:
    setup = MachineSetup("AA", points=("tcp", "C"), n_modes=12)
    pred = setup.predict(P3)
    frame = machine_frame(P3, "AA").frame
    frame = dataclasses.replace(frame, outputs=(*frame.outputs, OutputPoint("C", "C", 3)))
    res = modal_analysis(assemble(frame), 12)
    np.testing.assert_allclose(pred.modes.omega, res.omega, rtol=1e-12)
    full = res.fe.expand(res.shapes)
    rows = [6 * frame.node_index(n) + d for n in ("tcp", "C") for d in range(3)]
    np.testing.assert_allclose(pred.modes.shapes.real, full[rows], atol=1e-12)
    # collocated forces and displacements: the modal constants are symmetric (reciprocity)
    a = pred.modes.modal_constants
    np.testing.assert_allclose(a, np.swapaxes(a, 0, 1), atol=1e-14)
    assert pred.modes.scaled and [c.label for c in pred.modes.dofs][:4] == [
        "1+X",
        "1+Y",
        "1+Z",
        "2+X",
    ]
    assert pred.points == ("tcp", "C")
    assert np.all(pred.zeta_discrete == 0.0)  # the PKM frames have no dashpots


def test_setup_validation() -> None:
    with pytest.raises(InputError, match="its points are"):
        MachineSetup(points=("tcp", "nowhere")).predict(P3)
    with pytest.raises(InputError, match="at most one"):
        MachineSetup("Home", joints=(0, 0, 0, 0, 0, 0))
    with pytest.raises(InputError, match="distinct"):
        MachineSetup(points=("tcp", "tcp"))
    with pytest.raises(InputError, match="PKM model"):
        MachineSetup().predict(LINK)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="smart-link"):
        SmartLinkSetup().predict(P3)  # type: ignore[arg-type]
    assert [parse_direction(d) for d in ("x", "-y", "+z", " Z ")] == [1, -2, 3, 3]
    with pytest.raises(InputError, match="direction"):
        parse_direction("xy")


def test_hammer_frf_is_the_model_accelerance_and_signs_follow_the_direction() -> None:
    setup = MachineSetup("AA", points=("tcp",), n_modes=20)
    test = simulate_machine_test(
        P3,
        setup,
        hits=[("tcp", "x"), ("tcp", "-x")],
        n_hits=1,
        duration=1.0,
        noise=0.0,
        noise_floor=0.0,
    )
    assert [r.source for r in test.records] == [
        "virtual hit 1 at tcp+X",
        "virtual hit 1 at tcp-X",
    ]
    assert [c.direction for c in test.references] == [1, -1]
    frf = estimate_frf(test.records)
    assert frf.n_in == 2 and frf.form == "accelerance"
    w = frf.omega
    band = (w > 2 * np.pi * 20) & (w < 2 * np.pi * 800)
    h = -(w**2) * test.truth.system.frf(w)[:, [0]]  # force along +x at the tcp
    ref = np.abs(h[:, :, band]).max()
    # the converter's anti-aliasing filter leaves aliasing of 4e-5 (measured) of the peak
    assert np.abs(frf.H[:, [0]][:, :, band] - h[:, :, band]).max() < 2e-4 * ref
    # a hit along -x, its force channel pointing -x: the same structure, the sign flipped
    np.testing.assert_allclose(frf.H[:, 1, band], -frf.H[:, 0, band], atol=1e-9 * ref)


def test_machine_test_round_trips_as_uff_58(tmp_path: Path) -> None:
    setup = MachineSetup("Home", points=("tcp", "C"), n_modes=10)
    test = simulate_machine_test(P3, setup, hits=[("C", "z")], n_hits=2, duration=0.5, seed=4)
    path = write_uff_time(tmp_path / "hammer.uff", test.records, binary=True)
    back = read_time_records(path)
    assert len(back) == 2
    for a, b in zip(back, test.records, strict=True):
        np.testing.assert_array_equal(a.data, b.data)  # 58b holds doubles exactly
        assert [(c.node, c.direction, c.quantity) for c in a.channels] == [
            (c.node, c.direction, c.quantity) for c in b.channels
        ]
    assert test.references[0].node == 2  # C is node 2
    d = test.to_dict()
    assert d["nodes"] == {"1": "tcp", "2": "C"} and d["n_records"] == 2
    assert d["truth"]["natural_freq_hz"] == pytest.approx(list(test.truth.modes.freq_hz))
    with pytest.raises(InputError, match="not measured"):
        simulate_machine_test(P3, setup, hits=[("H1", "x")])
    with pytest.raises(InputError, match="twice"):
        simulate_machine_test(P3, setup, hits=[("tcp", "x"), ("tcp", "+x")])


def test_periodic_chirp_h1_is_the_smartlink_frf_exactly() -> None:
    """Noise free, the periodic chirp has no leakage: H1 on the DFT lines is the model's
    actuator -> sensor FRF (eq. 4.17) to round-off."""
    test = simulate_smartlink_test(
        LINK,
        SmartLinkSetup(n_modes=4),
        actuator=2,
        n_averages=1,
        duration=2.0,
        noise=0.0,
        noise_floor=0.0,
    )
    rec = test.records[0]
    assert [c.unit for c in rec.channels] == ["V"] * 4
    assert rec.channels[0].is_force and rec.channels[0].node == 2
    frf = estimate_frf(test.records, force_window_on=False, reject_double_hits=False)
    assert frf.form == "receptance"
    sel = (frf.omega > 2 * np.pi * 5) & (frf.omega < 2 * np.pi * 900)
    h = test.truth.system.frf(frf.omega)[:, [1]]
    scale = np.abs(h[:, :, sel]).max()
    assert np.abs(frf.H[:, :, sel] - h[:, :, sel]).max() < 1e-12 * scale
    # the chirp sweeps the band: its spectrum is flat within the band, small outside
    spec = np.abs(np.fft.rfft(rec.data[0]))
    f = np.fft.rfftfreq(rec.n_t, rec.dt)
    inside = spec[(f > 50) & (f < 950)]
    assert inside.min() > 0.3 * inside.max()
    assert spec[f > 1500].max() < 0.05 * inside.max()


def test_smartlink_test_validation() -> None:
    with pytest.raises(InputError, match="actuator"):
        simulate_smartlink_test(LINK, actuator=4, duration=0.1)
    with pytest.raises(InputError, match="band"):
        simulate_smartlink_test(LINK, fs=1000.0, duration=0.1, band=(0.0, 2 * np.pi * 1000.0))
