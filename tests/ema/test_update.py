"""Model updating from a test: pairing, modal damping, parameters and their identifiability.

The truth is a model with known values (``structure.servo_stiffness = 2e7 N/m`` for the
prototype III, the smart link's own file); its virtual test is identified automatically
and the updating must recover the values from a wrong start (issue 11 acceptance: a joint
stiffness within 2 %).  Identifiability is checked against what the residuals can know: a
value the frequencies do not depend on (the modal damping), and two values that one
frequency cannot separate (a rank-deficient sensitivity matrix, Friswell & Mottershead
1995, section 7.3).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexpkm.analysis.modal import mac
from flexpkm.ema import (
    Channel,
    MachineSetup,
    ModalTable,
    SmartLinkSetup,
    compare_modes,
    estimate_frf,
    identify_modes,
    model_value,
    read_modal_table,
    simulate_machine_test,
    simulate_smartlink_test,
    update_damping,
    update_parameters,
    write_model_toml,
    write_uff_modes,
)
from flexpkm.errors import DataFileError, InputError, ModelFileError
from flexpkm.models import load_model, with_overrides

P3 = load_model("prototype3", kind="pkm")
TRUE_SERVO = 2.0e7  # [N/m] the joint stiffness the virtual test is made with
BAND = (2 * np.pi * 20.0, 2 * np.pi * 800.0)
SETUP = MachineSetup("Home", points=("tcp", "C"))


@pytest.fixture(scope="module")
def machine_fit() -> ModalTable:
    """Hammer along x, y, z at the tool tip, triaxial accelerometers at the tool tip and the
    platform centre, 5 hits each, 2 % noise (thesis section 3.2.3, records of 2 s)."""
    truth = with_overrides(P3, {"structure.servo_stiffness": TRUE_SERVO})
    test = simulate_machine_test(
        truth,
        SETUP,
        hits=[("tcp", "x"), ("tcp", "y"), ("tcp", "z")],
        n_hits=5,
        duration=2.0,
        noise=0.02,
        seed=11,
    )
    return identify_modes(estimate_frf(test.records), BAND).modes


def _table(omega: np.ndarray, shapes: np.ndarray, zeta: float = 0.02) -> ModalTable:
    dofs = [Channel(k + 1, 3, "displacement") for k in range(shapes.shape[0])]
    return ModalTable(omega, np.full(omega.size, zeta), shapes, dofs)


def test_compare_modes_pairs_by_mac_and_handles_repeated_modes() -> None:
    rng = np.random.default_rng(0)
    phi = np.linalg.qr(rng.standard_normal((6, 4)))[0]
    model = _table(np.array([10.0, 20.0, 20.0, 35.0]), phi)
    # the test saw mode 4, a combination of the repeated pair, and mode 1 (in that order)
    mix = phi[:, 1] * 0.6 + phi[:, 2] * 0.8
    test = _table(np.array([10.1, 19.9, 34.0]), np.stack([phi[:, 0], mix, phi[:, 3]], axis=1))
    cmp = compare_modes(test, model)
    assert cmp.test_index.tolist() == [0, 1, 2]
    assert cmp.model_index[[0, 2]].tolist() == [0, 3] and cmp.model_index[1] in (1, 2)
    np.testing.assert_allclose(cmp.mac, 1.0, atol=1e-12)  # subspace MAC of the pair
    assert cmp.repeated[1] == (1, 2)
    np.testing.assert_allclose(cmp.freq_error, [10 / 10.1 - 1, 20 / 19.9 - 1, 35 / 34 - 1])
    assert cmp.unpaired_model_in_band.tolist() == []  # the pair counts as seen
    d = cmp.to_dict()
    assert d["pairs"][1]["repeated_with"] and len(d["mac_matrix"]) == 3
    # a test shape orthogonal to every model shape pairs with nothing
    lone = np.linalg.svd(phi.T)[2][-1]
    cmp2 = compare_modes(_table(np.array([12.0]), lone[:, None]), model)
    assert cmp2.n_pairs == 0 and cmp2.unpaired_test.tolist() == [0]
    other = ModalTable([10.0], [0.02], np.ones((1, 1)), [Channel(9, 1, "displacement")])
    with pytest.raises(InputError, match="no counterpart"):
        compare_modes(other, model)


def test_updating_recovers_the_joint_stiffness_of_the_virtual_test(
    machine_fit: ModalTable,
) -> None:
    """Issue 11 acceptance: within 2 % (measured: 0.01 %), from half and from twice it."""
    for start in (0.5 * TRUE_SERVO, 2.0 * TRUE_SERVO):
        model = with_overrides(P3, {"structure.servo_stiffness": start})
        up = update_parameters(model, machine_fit, SETUP, {"structure.servo_stiffness": None})
        assert abs(up.value[0] / TRUE_SERVO - 1) < 0.02, up.value
        assert up.determined[0] and up.std[0] < 0.01
        assert model_value(up.model, "structure.servo_stiffness") == pytest.approx(up.value[0])
        assert up.after.n_pairs >= 6 and np.all(np.abs(up.after.freq_error) < 0.005)
        assert np.abs(up.before.freq_error).max() > 0.05  # the start was far off
    d = up.to_dict()
    assert d["parameters"][0]["key"] == "structure.servo_stiffness"
    assert d["rank"] == 1 and d["determined_combinations"][0]["std"] == pytest.approx(up.std[0])


def test_identifiability_of_a_value_the_frequencies_do_not_see(machine_fit: ModalTable) -> None:
    model = with_overrides(P3, {"structure.servo_stiffness": 1.5e7})
    up = update_parameters(
        model, machine_fit, SETUP, {"structure.servo_stiffness": None, "damping.zeta": None}
    )
    assert abs(up.value[0] / TRUE_SERVO - 1) < 0.02
    assert up.determined.tolist() == [True, False] and up.rank == 1
    assert np.isinf(up.std[1]) and up.value[1] == pytest.approx(0.03)  # untouched
    assert "do not depend" in up.statements[1]


def test_one_frequency_cannot_separate_two_values() -> None:
    """The smart link's first mode only (a 10-100 Hz band): its frequency depends on the
    beam's modulus and on the tip mass; one residual fixes one combination of the two."""
    link = load_model("smartlink", kind="smartlink")
    test = simulate_smartlink_test(link, n_averages=2, duration=4.0, noise=0.01, seed=2)
    frf = estimate_frf(test.records, force_window_on=False, reject_double_hits=False)
    fit = identify_modes(frf, (2 * np.pi * 10, 2 * np.pi * 100)).modes
    assert fit.n_modes == 1
    up = update_parameters(
        link, fit, SmartLinkSetup(), {"beam.youngs_modulus": None, "tip.mass": None}
    )
    assert up.rank == 1 and not up.determined.any()
    assert abs(up.correlation[0, 1]) > 0.99
    assert all("correlated with" in s for s in up.statements)
    # the determined direction: omega_1^2 ~ E / m, so d ln E = d ln m keeps it
    v = up.directions[:, 0]
    assert v[0] * v[1] < 0


def test_frf_residual_identifies_damping_and_tip_mass() -> None:
    link = load_model("smartlink", kind="smartlink")
    test = simulate_smartlink_test(link, n_averages=3, duration=8.0, noise=0.02, seed=5)
    frf = estimate_frf(test.records, force_window_on=False, reject_double_hits=False)
    fit = identify_modes(frf, (2 * np.pi * 10, 2 * np.pi * 1000)).modes
    start = with_overrides(link, {"damping.zeta": 0.02, "tip.mass": 1.1 * link.tip.mass})
    up = update_parameters(
        start,
        fit,
        SmartLinkSetup(),
        {"damping.zeta": None, "tip.mass": None},
        residuals=("frf",),
        frf=frf.band(2 * np.pi * 10, 2 * np.pi * 1000),
    )
    truth = np.array([link.damping.zeta, link.tip.mass])
    np.testing.assert_allclose(up.value, truth, rtol=0.02)
    assert up.determined.all()


def test_damping_update_gives_the_model_the_test_damping(machine_fit: ModalTable) -> None:
    model = with_overrides(P3, {"structure.servo_stiffness": TRUE_SERVO, "damping.zeta": 0.05})
    du = update_damping(model, machine_fit, SETUP)
    after = du.after
    assert after.n_pairs >= 6
    np.testing.assert_allclose(
        after.model.zeta[after.model_index], machine_fit.zeta[after.test_index], rtol=1e-12
    )
    # the test's damping is the truth's 3 % (the model file's value) within 10 %
    np.testing.assert_allclose(machine_fit.zeta[after.test_index], 0.03, rtol=0.1)
    # the members of a repeated pair both take it; unseen modes keep the model's 5 %
    z = np.asarray(model_value(du.model, "damping.zeta"))
    assert z[0] == z[1] and du.updated[0] and du.updated[1]
    assert z[2] == 0.05 and not du.updated[2]  # 170.8 Hz: the platform twist, unseen at tcp, C
    assert du.to_dict()["updated_modes"][:2] == [1, 2]
    with pytest.raises(InputError, match="mac_min"):
        update_damping(model, machine_fit, SETUP, mac_min=1.5)


def test_update_parameters_validation(machine_fit: ModalTable) -> None:
    with pytest.raises(InputError, match="no key"):
        update_parameters(P3, machine_fit, SETUP, {"structure.nothing": 1.0})
    with pytest.raises(InputError, match="give a start value"):
        update_parameters(P3, machine_fit, SETUP, {"structure.servo_stiffness": None})
    with pytest.raises(InputError, match="> 0"):
        update_parameters(P3, machine_fit, SETUP, {"structure.rail_stiffness": -1.0})
    with pytest.raises(InputError, match="residuals"):
        update_parameters(P3, machine_fit, SETUP, {"masses.platform_spindle": None}, residuals="x")
    with pytest.raises(InputError, match="needs the measured FRFs"):
        update_parameters(
            P3, machine_fit, SETUP, {"masses.platform_spindle": None}, residuals=("frf",)
        )
    with pytest.raises(InputError, match="outside its bounds"):
        update_parameters(
            P3,
            machine_fit,
            SETUP,
            {"masses.platform_spindle": None},
            bounds={"masses.platform_spindle": (2.0, 3.0)},
        )


def test_model_toml_and_modal_table_files(machine_fit: ModalTable, tmp_path: Path) -> None:
    model = with_overrides(P3, {"structure.servo_stiffness": TRUE_SERVO, "damping.zeta": [0.02]})
    path = write_model_toml(tmp_path / "updated.toml", model, header=["from a test"])
    assert path.read_text(encoding="utf-8").startswith("# from a test\n")
    assert load_model(path, kind="pkm") == model
    assert [p.name for p in tmp_path.iterdir()] == ["updated.toml"]  # no temporary left
    with pytest.raises(InputError, match="loaded model"):
        write_model_toml(tmp_path / "x.toml", {"kind": "pkm"})
    # the JSON of ema fit and UFF 55 shapes read back as modal tables
    import json

    (tmp_path / "fit.json").write_text(json.dumps(machine_fit.to_dict()), encoding="utf-8")
    back = read_modal_table(tmp_path / "fit.json")
    np.testing.assert_allclose(back.omega, machine_fit.omega, rtol=1e-15)
    np.testing.assert_array_equal(back.shapes, machine_fit.shapes)
    uff = read_modal_table(write_uff_modes(tmp_path / "m.uff", machine_fit))
    # UFF 55 stores 6 significant digits (E13.5, see flexpkm.ema.io)
    np.testing.assert_allclose(uff.freq_hz, machine_fit.freq_hz, rtol=1e-5)
    # UFF 55 holds X, Y, Z of each node; the comparison uses what was measured
    c_json = compare_modes(back, SETUP.predict(model))
    c_uff = compare_modes(uff, SETUP.predict(model))
    np.testing.assert_allclose(c_uff.mac, c_json.mac, atol=1e-4)
    assert float(np.asarray(mac(uff.shapes[:6, :1], back.shapes[:, :1]))[0, 0]) > 0.9999
    (tmp_path / "bad.json").write_text("{not json", encoding="utf-8")
    with pytest.raises(DataFileError, match="bad.json"):
        read_modal_table(tmp_path / "bad.json")
    (tmp_path / "old.json").write_text(json.dumps({"modes": []}), encoding="utf-8")
    with pytest.raises(DataFileError, match="dof_channels"):
        read_modal_table(tmp_path / "old.json")
    with pytest.raises(DataFileError, match="must be .json"):
        read_modal_table(path)
    with pytest.raises(ModelFileError):
        with_overrides(P3, {"damping.zeta": [1.5]})  # what update_damping relies on
