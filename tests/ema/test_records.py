"""Data types: validation, read-only arrays, FRF form conversions."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from flexpkm.ema import Channel, FRFData, ModalTable, TimeRecords, convert_frf
from flexpkm.errors import InputError


def _frf(h: np.ndarray, w: np.ndarray, form: str = "receptance") -> FRFData:
    return FRFData(h, w, [Channel(1, 3, "displacement")], [Channel(1, 3, "force")], form)


def test_channel_validation_and_label() -> None:
    c = Channel(12, -2, "acceleration")
    assert c.label == "12-Y"
    assert c.unit == "m/s^2"
    assert c.dof == (12, 2)
    assert Channel(3, 5, "velocity").label == "3+rY"
    with pytest.raises(InputError, match="direction"):
        Channel(1, 7, "force")
    with pytest.raises(InputError, match="quantity"):
        Channel(1, 1, "pressure")
    with pytest.raises(InputError, match="calibration"):
        Channel(1, 1, "force", calibration=0.0)
    with pytest.raises(InputError, match="node"):
        Channel(-1, 1, "force")


def test_time_records_readonly_and_nan_named() -> None:
    data = np.zeros((2, 10))
    rec = TimeRecords(data, 1e-3, [Channel(1, 3, "force"), Channel(2, 3, "acceleration")])
    data[0, 0] = 5.0  # the record holds a copy
    assert rec.data[0, 0] == 0.0
    assert not rec.data.flags.writeable
    assert rec.force_index == (0,) and rec.response_index == (1,)
    assert rec.duration == pytest.approx(1e-2)
    bad = np.zeros((2, 10))
    bad[1, 4] = np.nan
    with pytest.raises(InputError, match=r"f\.uff hit 2: time data channel 1 \(2\+Z\).*index 4"):
        TimeRecords(
            bad,
            1e-3,
            [Channel(1, 3, "force"), Channel(2, 3, "acceleration")],
            source="f.uff hit 2",
        )
    with pytest.raises(InputError, match="dt"):
        TimeRecords(np.zeros((1, 4)), 0.0, [Channel(1, 3, "force")])
    with pytest.raises(InputError, match="channels"):
        TimeRecords(np.zeros((2, 4)), 1.0, [Channel(1, 3, "force")])
    # replace validates again
    with pytest.raises(InputError):
        dataclasses.replace(rec, dt=-1.0)


def test_convert_frf_closed_form() -> None:
    """Receptance -> mobility -> accelerance multiplies by i w each (Ewins table 2.1)."""
    w = np.linspace(0.0, 100.0, 11)
    h = 1.0 / (50.0**2 - w**2 + 2j * 0.02 * 50.0 * w)
    mob = convert_frf(h, w, "receptance", "mobility")
    acc = convert_frf(h, w, "receptance", "accelerance")
    np.testing.assert_allclose(mob, 1j * w * h, rtol=1e-15)
    np.testing.assert_allclose(acc, -(w**2) * h, rtol=1e-15)
    back = convert_frf(acc, w, "accelerance", "receptance")
    np.testing.assert_allclose(back[1:], h[1:], rtol=1e-14)
    assert back[0] == 0.0  # undefined at DC, set to 0 as documented


@given(
    st.sampled_from(["receptance", "mobility", "accelerance"]),
    st.sampled_from(["receptance", "mobility", "accelerance"]),
)
def test_convert_frf_round_trip(a: str, b: str) -> None:
    w = np.linspace(1.0, 10.0, 7)
    h = np.exp(1j * w) / w
    np.testing.assert_allclose(convert_frf(convert_frf(h, w, a, b), w, b, a), h, rtol=1e-13)


def test_frf_band_and_errors() -> None:
    w = np.linspace(0.0, 100.0, 101)
    frf = _frf(np.ones((1, 1, 101)), w)
    sub = frf.band(10.0, 20.0)
    assert sub.n_freq == 11 and sub.H.shape == (1, 1, 11)
    with pytest.raises(InputError, match="outside the data"):
        frf.band(10.0, 200.0)
    with pytest.raises(InputError, match="at least 8"):
        frf.band(10.0, 12.0)
    h = np.ones((1, 1, 101), complex)
    h[0, 0, 5] = np.nan
    with pytest.raises(InputError, match=r"FRF output 0 \(1\+Z\)"):
        _frf(h, w)
    with pytest.raises(InputError, match="force"):
        FRFData(
            np.ones((1, 1, 3)),
            [1.0, 2.0, 3.0],
            [Channel(1, 3, "displacement")],
            [Channel(1, 3, "velocity")],
            "receptance",
        )
    with pytest.raises(InputError, match="increasing"):
        _frf(np.ones((1, 1, 3)), np.array([1.0, 1.0, 2.0]))


def test_modal_table_frf_matches_modal_sum() -> None:
    """Synthesis from modal constants equals the modal sum (Ewins eq. 2.28)."""
    from tests.ema._truth import FIVE_F, FIVE_Z, beam_shapes, system

    sysm = system(FIVE_F, FIVE_Z)
    phi = beam_shapes(5)
    A = np.einsum("or,ir->oir", phi, phi[[0]])
    chans = [Channel(o + 1, 3, "displacement") for o in range(4)]
    table = ModalTable(
        2 * np.pi * FIVE_F,
        FIVE_Z,
        phi,
        chans,
        modal_constants=A,
        references=[Channel(1, 3, "force")],
    )
    w = 2 * np.pi * np.linspace(1.0, 500.0, 400)
    np.testing.assert_allclose(table.frf(w), sysm.frf(w), rtol=1e-12, atol=1e-18)
    acc = table.frf(w, "accelerance")
    np.testing.assert_allclose(acc, -(w**2) * sysm.frf(w), rtol=1e-12, atol=1e-14)
    d = table.to_dict()
    assert [m["natural_freq_hz"] for m in d["modes"]] == pytest.approx(list(FIVE_F))
    with pytest.raises(InputError, match="sorted"):
        ModalTable(2 * np.pi * FIVE_F[::-1], FIVE_Z, phi, chans)
