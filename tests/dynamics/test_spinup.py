"""The spin-up beam: stiffened model against a geometrically exact reference."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from flexpkm.dynamics.spinup import SpinupBeam, hub_angle, simulate_spinup
from flexpkm.errors import InputError, ModelFileError
from flexpkm.models import load_model, with_overrides

REF = Path(__file__).parents[1] / "reference" / "dynamics_spinup_reference.json"


@pytest.fixture(scope="module")
def beam() -> SpinupBeam:
    return SpinupBeam.from_model(load_model("spinup", kind="link"))


def test_model_file_holds_the_benchmark_data(beam: SpinupBeam) -> None:
    # Kane, Ryan & Banerjee (1987) / Simo & Vu-Quoc (1986): EA, EI, rho A, Omega, T
    assert math.isclose(beam.EA, 2.8e7)
    assert math.isclose(beam.EI, 1.4e4)
    assert math.isclose(beam.mass_per_length, 1.2)
    assert (beam.length, beam.omega, beam.ramp_time) == (10.0, 6.0, 15.0)


def test_hub_angle_is_smooth_at_the_end_of_the_ramp() -> None:
    a = hub_angle([15.0 - 1e-9, 15.0 + 1e-9], 6.0, 15.0)
    for v in a:
        assert abs(v[1] - v[0]) < 1e-7
    assert a[1][1] == pytest.approx(6.0)


def test_stiffened_model_agrees_with_the_geometrically_exact_reference(beam: SpinupBeam) -> None:
    ref = json.loads(REF.read_text())
    res = simulate_spinup(beam, t_end=20.0, dt=0.01)
    assert not res.diverged
    np.testing.assert_allclose(res.t, ref["t_s"], atol=1e-9)
    v_ref = np.array(ref["tip_deflection_m"])
    err = np.abs(res.tip_deflection[0] - v_ref).max() / np.abs(v_ref).max()
    assert err < 0.02  # issue 9 acceptance
    assert ref["last_refinement_change_rel"] < 0.002  # the reference is converged


def test_linear_model_diverges(beam: SpinupBeam) -> None:
    res = simulate_spinup(beam, t_end=20.0, dt=0.01, stiffening=False)
    assert res.diverged
    assert res.max_abs_deflection == float("inf")
    finite = np.isfinite(res.tip_deflection[0])
    assert 8.0 < res.t[finite][-1] < 15.0  # the rate passes 3.8 rad/s at t ~ 9 s


def test_link_model_validation() -> None:
    m = load_model("spinup", kind="link")
    with pytest.raises(ModelFileError, match="omega_rad_s"):
        with_overrides(m, {"motion.omega_rad_s": -1.0})
    with pytest.raises(ModelFileError, match="kind"):
        load_model("spinup", kind="pkm")
    with pytest.raises(InputError):
        SpinupBeam(10.0, 1.0, 1.0, 1.0, 6.0, 15.0, n_modes=0)


@pytest.mark.slow
def test_exudyn_cross_check(beam: SpinupBeam) -> None:
    pytest.importorskip("exudyn")
    from tests.reference.dynamics_spinup_reference import exudyn_spinup

    v = exudyn_spinup(8, 2e-3)
    res = simulate_spinup(beam, t_end=20.0, dt=0.01)
    assert np.abs(res.tip_deflection[0] - v).max() / np.abs(v).max() < 0.02
