"""The stiffness emulator of thesis section 6.2 (scikit-learn Gaussian processes).

References and invariants: every training row is an FE evaluation (pose_stiffness); the
objective is the smallest predicted k_min over the directions; a save/load round trip
reproduces the predictions exactly (same data and hyperparameters); at the centred, level
pose of prototype III the roll is a rigid rotation (tests/analysis/test_redundancy.py), so an
emulator trained over the roll alone must reproduce a constant; the held-out error is
recomputed from the predictions.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from flexpkm.analysis.emulator import (
    StiffnessEmulator,
    load_emulator,
    sample_training_set,
    train_emulator,
)
from flexpkm.analysis.redundancy import pose_stiffness, roll_path
from flexpkm.errors import DependencyMissingError, InputError
from flexpkm.models import load_model

pytest.importorskip("sklearn")

BOX = (0.005, 0.005, 0.005, math.radians(4.0), math.radians(4.0), math.radians(15.0))


@pytest.fixture(scope="module")
def emulator() -> StiffnessEmulator:
    data = sample_training_set(load_model("prototype3"), 40, half_ranges=BOX, n_modes=12, seed=1)
    return train_emulator(data, test_fraction=0.25, seed=1)


def test_training_rows_are_fe_evaluations(emulator: StiffnessEmulator) -> None:
    data = emulator.data
    assert data.n == 40 and data.poses.shape == (40, 6) and data.k_min.shape == (40, 3)
    assert np.all(np.abs(data.poses - data.centre) <= np.asarray(BOX) + 1e-15)
    for row in (0, 17):
        ref = pose_stiffness(load_model("prototype3"), data.poses[row], n_modes=12)
        np.testing.assert_allclose(data.k_min[row], ref.k_min, rtol=1e-12)
        np.testing.assert_allclose(data.modes_hz[row], ref.modes_hz[: data.modes_hz.shape[1]])
    assert emulator.train_index.size == 30 and emulator.error is not None
    assert emulator.error.n_test == 10


def test_predictions_objective_and_held_out_error(emulator: StiffnessEmulator) -> None:
    X = emulator.data.poses
    k, f = emulator.predict_stiffness(X)
    obj, dom = emulator.predict(X)
    assert k.shape == f.shape == (40, 3) and obj.shape == dom.shape == (40,)
    np.testing.assert_allclose(obj, k.min(axis=1))
    j = np.argmin(k, axis=1)
    np.testing.assert_allclose(dom, f[np.arange(40), j])
    # the reported held-out error is the one of these predictions
    test = np.setdiff1d(np.arange(40), emulator.train_index)
    fe = emulator.data.k_min[test]
    rel = np.abs(obj[test] / fe[np.arange(test.size), np.argmin(fe, axis=1)] - 1.0)
    assert emulator.error is not None
    assert emulator.error.objective_median == pytest.approx(float(np.median(rel)))
    assert emulator.error.objective_max == pytest.approx(float(rel.max()))
    d = emulator.to_dict()
    assert d["n_train"] == 30 and d["held_out_error"]["n_test"] == 10
    assert emulator.contains(X).all()
    assert not emulator.contains(emulator.data.centre[None, :] + 2 * np.asarray(BOX)).any()
    with pytest.raises(InputError, match="X must be"):
        emulator.predict(np.zeros((2, 5)))


def test_save_load_round_trip(emulator: StiffnessEmulator, tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "em.npz"
    emulator.save(path)
    again = load_emulator(path)
    X = emulator.data.poses[:7] + 1e-4
    for a, b in zip(again.predict(X), emulator.predict(X), strict=True):
        np.testing.assert_array_equal(a, b)
    assert again.error == emulator.error and again.name == emulator.name
    (tmp_path / "bad.npz").write_bytes(b"not an archive")
    with pytest.raises(InputError, match="cannot read an emulator"):
        load_emulator(tmp_path / "bad.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(InputError, match="not a flexpkm emulator"):
        load_emulator(tmp_path / "other.npz")


def test_roll_only_at_the_centred_pose_is_constant() -> None:
    model = load_model("prototype3")
    centre = [0.0, 0.0, 0.30, 0.0, 0.0, 0.0]
    data = sample_training_set(
        model, 8, centre=centre, half_ranges=(0, 0, 0, 0, 0, math.radians(25.0)), n_modes=8
    )
    assert np.ptp(data.k_min[:, 0]) <= 1e-9 * data.k_min[0, 0]  # the rigid rotation
    em = train_emulator(data, test_fraction=0.0)
    obj, _ = em.predict([[0.0, 0.0, 0.30, 0.0, 0.0, math.radians(c)] for c in (-20.0, 3.0, 11.0)])
    np.testing.assert_allclose(obj, data.k_min[0].min(), rtol=1e-5)
    assert em.error is None


def test_path_optimiser_uses_the_surrogate(emulator: StiffnessEmulator) -> None:
    model = load_model("prototype3")
    c = emulator.data.centre
    poses = np.array([c, c + np.array([0.003, 0.0, 0.0, 0.0, math.radians(2.0), 0.0])])
    g = np.deg2rad([-10.0, 0.0, 10.0])
    res = roll_path(
        model, poses, roll_grid=g, max_roll_step=math.radians(10.0), surrogate=emulator, n_modes=12
    )
    X = np.repeat(poses, 3, axis=0)
    X[:, 5] = np.tile(g, 2)
    np.testing.assert_allclose(res.table.ravel(), emulator.predict(X)[0])
    assert res.source == emulator.name and res.fe_objective is not None
    for k in range(2):  # the surrogate's choice checked by the FE model
        ref = pose_stiffness(model, res.poses[k], n_modes=12).objective
        assert res.fe_objective[k] == pytest.approx(ref, rel=1e-12)
    # a roll outside the emulator's box is evaluated by the FE model instead
    wide = roll_path(
        model,
        poses[:1],
        roll_grid=np.deg2rad([0.0, 20.0]),
        max_roll_step=1.0,
        surrogate=emulator,
        n_modes=12,
    )
    assert "fe (1 cells outside its box)" in wide.source
    ref = pose_stiffness(model, [*poses[0, :5], math.radians(20.0)], n_modes=12).objective
    assert wide.table[0, 1] == pytest.approx(ref, rel=1e-12)


def test_missing_scikit_learn_is_a_dependency_error(monkeypatch: pytest.MonkeyPatch) -> None:
    data = sample_training_set(load_model("prototype3"), 4, half_ranges=BOX, n_modes=6)
    monkeypatch.setitem(sys.modules, "sklearn.gaussian_process", None)
    with pytest.raises(DependencyMissingError, match=r"flexpkm\[ml\]"):
        train_emulator(data)
    with pytest.raises(InputError, match="test_fraction"):
        train_emulator(data, test_fraction=1.0)
