"""Plant sets (issue 10 item 1): the Table 5.1 box, the smart-link tip-mass family, ranges
files, and the largest static gain over each set (thesis eq. 5.2, Table 5.1)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexpkm.control import (
    BoxSet,
    TipMassSet,
    load_plant_ranges,
    smartlink_tip_mass_set,
    table51_box,
    table51_family,
)
from flexpkm.errors import InputError, ModelFileError
from flexpkm.models import load_model, with_overrides
from flexpkm.piezo import build_smartlink
from flexpkm.systems import MAX_RESIDUE, ModalFamily

SMART = load_model("smartlink", kind="smartlink")
EXAMPLES = Path(__file__).parents[2] / "examples"


def test_table51_values_and_dc_gain() -> None:
    fam = table51_family()
    # Thesis Table 5.1 (rad/s)
    assert fam.omega[0].tolist() == [222.63, 1787.1, 5188.0]
    assert fam.residues[1].tolist() == [754.7, 3916.2, 243929.0]
    assert fam.nominal == 0
    # closed form G(0) = sum F_r / omega_r^2; parameters.md [D] quotes 0.086 at 1x
    assert fam.dc_gain()[0] == pytest.approx(0.0858, abs=1e-4)


def test_family_frf_is_eq_5_2_with_per_plant_damping_and_feedthrough() -> None:
    fam = ModalFamily(
        [[222.63, 1787.1], [129.46, 1533.5]],
        [[2206.0, 13645.0], [754.7, 3916.2]],
        [[0.01, 0.005], [0.02, 0.015]],
        feedthrough=[0.1, 0.0],
    )
    w = np.array([10.0, 300.0, 2000.0])
    s = 1j * w
    for i in range(2):
        ref = (
            sum(
                fam.residues[i, r]
                / (s**2 + 2 * fam.zeta[i, r] * fam.omega[i, r] * s + fam.omega[i, r] ** 2)
                for r in range(2)
            )
            + fam.feedthrough[i]
        )
        np.testing.assert_allclose(fam.frf(w)[i], ref, rtol=1e-12)
        for states in ("blocks", "stacked"):
            np.testing.assert_allclose(fam.state_space(i, states).frf(w)[0, 0], ref, rtol=1e-10)
    static = np.sum(fam.residues / fam.omega**2, axis=1) + np.array([0.1, 0.0])
    assert fam.dc_gain() == pytest.approx(static)


def test_box_vertices_and_exact_dc_bound() -> None:
    box = table51_box()
    v = box.vertices()
    assert v.n_plants == 1 + 2**9  # nominal + every corner of (omega, F, zeta) x 3 modes
    b = box.dc_gain_bound()
    # sup G(0) over the box is the vertex (F_max, omega_min): attained, and no random
    # member exceeds it
    assert b.attained and b.value == pytest.approx(float(np.max(v.dc_gain())), rel=1e-14)
    assert b.value == pytest.approx(2206.0 / 129.46**2 + 13645.0 / 1533.5**2 + 996162 / 3803**2)
    assert np.all(box.sample(2000, seed=3).dc_gain() <= b.value * (1 + 1e-14))
    # the number: the box reaches G(0) = 0.206 (the two thesis plants: 0.086, 0.063)
    assert b.value == pytest.approx(0.206, abs=5e-4)
    # members lie in the box
    s = box.sample(500, seed=1)
    for arr, rng in ((s.omega, box.omega_range), (s.residues, box.residue_range)):
        assert np.all(arr >= rng[:, 0]) and np.all(arr <= rng[:, 1])
    assert np.all((s.zeta >= 0.005) & (s.zeta <= 0.02))
    np.testing.assert_array_equal(box.sample(5, seed=2).omega, box.sample(5, seed=2).omega)
    labels, ref = box.reference_members()
    assert labels == ("nominal (1x)", "heavy (4x)")
    np.testing.assert_array_equal(ref.omega, table51_family().omega)


def test_box_validation() -> None:
    with pytest.raises(InputError, match="overlap"):
        BoxSet([[100.0, 200.0], [150.0, 300.0]], [[1.0, 2.0], [1.0, 2.0]])
    with pytest.raises(InputError, match="min <= max"):
        BoxSet([[200.0, 100.0]], [[1.0, 2.0]])
    with pytest.raises(InputError, match="residue_range must be > 0"):
        BoxSet([[100.0, 200.0]], [[-1.0, 2.0]])
    with pytest.raises(InputError, match="outside its range"):
        BoxSet([[100.0, 200.0]], [[1.0, 2.0]], nominal_omega=[300.0])
    with pytest.raises(InputError, match="zeta_range"):
        BoxSet([[100.0, 200.0]], [[1.0, 2.0]], [0.5, 1.5])
    with pytest.raises(InputError, match="residues must be within"):
        ModalFamily([[100.0, 900.0]], [[1.0, 10 * MAX_RESIDUE]], 0.01)


def test_tip_mass_set_static_gain_is_exact_for_every_tip_mass() -> None:
    """With the static correction every member's G(0) is the link's static gain, which does
    not depend on the tip mass (statically determinate cantilever): the bound of the
    continuum is exact.  Checked on tip masses drawn over the range."""
    st = smartlink_tip_mass_set(SMART)
    b = st.dc_gain_bound()
    assert b.attained
    fam = st.sample(6, seed=4, n_masses=6)
    np.testing.assert_allclose(fam.dc_gain(), b.value, rtol=1e-12)
    assert np.all((fam.parameter >= 1.0) & (fam.parameter <= 4.0))
    # the closed form g C_s C_a l / EI of the pair
    link = build_smartlink(SMART)
    ei = link.modes.beam.segments[1].EI
    span = link.actuator_spans[0]
    closed = link.sensor_gain * link.sensor_coefficients[0] * link.actuator_coefficients[0]
    assert b.value == pytest.approx(closed * (span[1] - span[0]) / ei, rel=1e-12)


def test_truncated_static_gains_are_partial_sums_below_the_bound() -> None:
    """Without the static correction G_n(0) = sum_{r<=n} F_r/omega_r^2 is a partial sum of
    non-negative terms converging to the static gain: increasing in n, below the bound at
    every tip mass, within 1 % of it at 200 modes."""
    st = smartlink_tip_mass_set(SMART, static_correction=False)
    b = st.dc_gain_bound()
    assert not b.attained
    fam = st.sample(6, seed=5, n_masses=6)
    assert np.all(fam.dc_gain() < b.value)
    for scale in (1.0, 4.0):
        link = build_smartlink(SMART, tip_mass_scale=scale, n_modes=200)
        part = np.cumsum(link.residues[0, 0] / link.omega**2)
        assert np.all(np.diff(part) > 0) and part[-1] < b.value
        assert part[-1] == pytest.approx(b.value, rel=0.01)
    # the 3-mode model carries 39 % of the static gain at 1x (the rest is above 1000 Hz)
    assert fam.dc_gain()[0] / b.value == pytest.approx(0.393, abs=0.002)


def test_tip_mass_set_members_and_validation() -> None:
    st = smartlink_tip_mass_set(SMART, pair=2, scale_range=(1.0, 2.0), zeta_range=(0.01, 0.02))
    v = st.vertices()
    assert v.n_plants == 1 + 2 * 2**3
    assert sorted(set(v.parameter.tolist())) == [1.0, 2.0]
    assert st.design_template().n_plants == 1 + 18
    with pytest.raises(InputError, match="scales must lie"):
        st.members([3.0], np.full((1, 3), 0.01))
    with pytest.raises(InputError, match="zeta must lie"):
        st.members([1.0], np.full((1, 3), 0.05))
    with pytest.raises(InputError, match="clamped"):
        TipMassSet(load_model("smartlink", ["base.condition='pinned'"], kind="smartlink"))
    centre = with_overrides(SMART, {"pzt.1.sensor_length": 0.01})
    with pytest.raises(InputError, match="not truly collocated"):
        TipMassSet(centre, static_correction=False)
    assert TipMassSet(centre).dc_gain_bound().attained  # fine with the static correction
    with pytest.raises(InputError, match="scale_range"):
        TipMassSet(SMART, scale_range=(4.0, 1.0))
    d = st.to_dict()
    assert d["tip_mass_scale_range"] == [1.0, 2.0] and d["static_correction"] is True


# --------------------------------------------------------------------------- ranges files


def test_ranges_file_json_and_example(tmp_path: Path) -> None:
    p = tmp_path / "r.json"
    p.write_text(
        json.dumps(
            {
                "nominal": {"omega": [100.0, 700.0], "residues": [10.0, 50.0]},
                "heavy": {"omega": [80.0, 600.0], "residues": [5.0, 30.0]},
                "damping": {"zeta": [0.02, 0.02], "zeta_range": [[0.01, 0.03], [0.015, 0.02]]},
            }
        )
    )
    box = load_plant_ranges(p)
    assert box.omega_range.tolist() == [[80.0, 100.0], [600.0, 700.0]]
    assert box.zeta_range.tolist() == [[0.01, 0.03], [0.015, 0.02]]
    assert box.nominal_zeta.tolist() == [0.02, 0.02]
    ex = load_plant_ranges(EXAMPLES / "my_ranges.toml")  # the README's example file
    assert ex.n_modes == 3 and ex.nominal_omega.tolist() == [222.63, 1787.1, 5188.0]


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('[nominal]\nomega = [1.0]\nresidues = [1.0]\n[heavy]\nomega = [2.0]\nresidues = [1.0]\n'
         '[damping]\nzeta = "x"\n', "[damping]: zeta must be a finite number"),
        ('[nominal]\nomega = [1.0, 5.0]\nresidues = [1.0, 1.0]\n[heavy]\nomega = [2.0, 6.0]\n'
         'residues = [1.0, 1.0]\n[damping]\nzeta = [0.01, 0.01, 0.01]\n',
         "zeta has 3 values, expected 2"),
        ('[nominal]\nomega = [1.0, 5.0]\nresidues = [1.0]\n[heavy]\nomega = [2.0, 6.0]\n'
         'residues = [1.0, 1.0]\n', "[nominal]: residues has 1 values, expected 2"),
        ('[nominal]\nomega = [1.0]\nresidues = [1.0]\n[heavy]\nomega = [2.0]\nresidues = [1.0]\n'
         'omegas = [3.0]\n', "unknown key 'omegas' in [heavy]"),
        ('[nominal]\nomega = [1.0]\nresidues = [1.0]\n', "needs a second table"),
        ('[heavy]\nomega = [1.0]\nresidues = [1.0]\n', "needs a [nominal] table"),
        ('[nominal]\nomega = [5.0, 1.0]\nresidues = [1.0, 1.0]\n[heavy]\nomega = [6.0, 2.0]\n'
         'residues = [1.0, 1.0]\n', "omega must be positive and ascending"),
        ('[nominal]\nomega = [1.0]\nresidues = [-1.0]\n[heavy]\nomega = [2.0]\nresidues = [1.0]\n',
         "residues must be > 0"),
        ('[nominal]\nomega = [1.0]\nresidues = [1.0]\n[heavy]\nomega = [nan]\nresidues = [1.0]\n',
         "omega must be finite"),
        ('[nominal]\nomega = [1.0]\nresidues = [true]\n[heavy]\nomega = [2.0]\nresidues = [1.0]\n',
         "residues must be a list of numbers"),
        ('[nominal]\nomega = [1.0]\nresidues = [1.0]\n[heavy]\nresidues = [1.0]\n',
         "[heavy] lacks omega"),
        ('[nominal]\nomega = [1.0]\nresidues = [1.0]\n[heavy]\nomega = [2.0]\nresidues = [1.0]\n'
         '[damping]\nzeta_range = [[0.01, 0.02], [0.01, 0.02]]\n', "zeta_range has 2 rows"),
        ('[nominal]\nomega = [1.0]\nresidues = [1.0]\n[heavy]\nomega = [2.0]\nresidues = [1.0]\n'
         '[damping]\ndampng = 0.1\n', "unknown key 'dampng' in [damping]"),
        ('[nominal]\nomega = [1.0, 2.0]\nresidues = [1.0, 1.0]\n[heavy]\nomega = [2.5, 3.0]\n'
         'residues = [1.0, 1.0]\n', "omega_range of modes 1 and 2 overlap"),
        ("[nominal\nomega = 1", "is not valid"),
        ('x = 1\n[nominal]\nomega = [1.0]\nresidues = [1.0]\n', "top-level 'x' must be a table"),
    ],
)  # fmt: skip
def test_bad_ranges_file_is_one_line_naming_the_entry(
    tmp_path: Path, text: str, fragment: str
) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ModelFileError) as exc:
        load_plant_ranges(p)
    assert fragment in str(exc.value)
    assert "\n" not in str(exc.value)


def test_missing_ranges_file() -> None:
    with pytest.raises(ModelFileError, match="cannot read the plant ranges file"):
        load_plant_ranges("/nonexistent/ranges.toml")
