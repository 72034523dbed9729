"""Small sweeps shared by the sweep tests (a few points, few modes: fast)."""

from __future__ import annotations

from typing import Any

import numpy as np

from flexpkm.models import load_model
from flexpkm.sweep import Axis, JointGrid, SweepSpec, TCPResponse

#: The analysis of the small sweeps: 8 modes, 100 frequencies (``--modes 8 --n-freq 100``).
ANALYSIS = TCPResponse(n_modes=8, n_freq=100)


def small_spec(n_q: int = 3, n_theta: int = 3, q_hi: float = 0.05) -> SweepSpec:
    """Prototype III over q1 x theta1; q1 runs beyond its +-0.04 m limit when q_hi > 0.04."""
    return SweepSpec(
        load_model("prototype3"),
        JointGrid(
            (
                Axis("q1", np.linspace(-0.02, q_hi, n_q), "m"),
                Axis("theta1", np.deg2rad(np.linspace(-10.0, 10.0, n_theta)), "rad"),
            )
        ),
        analysis=ANALYSIS,
    )


def data_of(ds: Any) -> dict[str, np.ndarray]:
    """Every variable and coordinate of a sweep Dataset as numpy arrays."""
    out = {str(k): np.asarray(v.values) for k, v in ds.data_vars.items()}
    out.update({f"coord:{k}": np.asarray(v.values) for k, v in ds.coords.items()})
    return out


def assert_same_results(a: Any, b: Any) -> None:
    """Two sweep Datasets hold bit-for-bit the same values, coordinates and specification."""
    da, db = data_of(a), data_of(b)
    assert set(da) == set(db)
    for k in da:
        assert da[k].dtype == db[k].dtype, k
        np.testing.assert_array_equal(da[k], db[k], err_msg=k, strict=True)
    assert a.attrs["fingerprint"] == b.attrs["fingerprint"]
    assert a.attrs["spec"] == b.attrs["spec"]
