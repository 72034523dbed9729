"""Shape-function accuracy study (thesis section 2.2.2) and the report sections 2 and 3.

References: the whole-machine FE link modes must converge to the exact single-link
frequencies of ``flexpkm.beams`` (fixed-pinned out of plane, pinned-pinned in plane) when
the platform becomes immobile (r -> inf) with rigid columns and Euler–Bernoulli links —
an independent computation (dynamic-stiffness beam solver vs frame FE); eq. (2.45) is
recomputed from the returned fields.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from flexpkm.analysis.modal import modal_analysis
from flexpkm.analysis.shape_accuracy import classify_link_modes, shape_function_accuracy
from flexpkm.beams.shapes import LinkProperties, shape_sweep
from flexpkm.errors import InputError
from flexpkm.fem import assemble
from flexpkm.fem.pkm import link_mass_ratio_model, machine_frame
from flexpkm.models import load_model


def test_immobile_platform_limit_matches_exact_link_modes() -> None:
    model = load_model("mmt")
    link = LinkProperties.from_model(model)
    mf = machine_frame(
        link_mass_ratio_model(model, 1e5),
        "Home",
        rigid_columns=True,
        theory="euler-bernoulli",
        link_elements=16,
    )
    c = classify_link_modes(mf, modal_analysis(assemble(mf.frame), 30))
    fp = shape_sweep("fixed-pinned", [1.0], 1).freq_hz(link)[0, 0]
    pp = shape_sweep("pinned-pinned", [1.0], 2).freq_hz(link)[0]
    assert math.isclose(c.frequency("out-of-plane", 2), fp, rel_tol=2e-4)
    assert math.isclose(c.frequency("in-plane", 1), pp[0], rel_tol=2e-4)
    assert math.isclose(c.frequency("in-plane", 2), pp[1], rel_tol=2e-4)
    # each family holds one mode per link
    for plane in ("in-plane", "out-of-plane"):
        orders = [int(o) for p, o in zip(c.plane, c.order, strict=True) if p == plane]
        assert orders[:6] == [1, 1, 1, 2, 2, 2]


def test_accuracy_study_fields_are_consistent() -> None:
    model = load_model("mmt")
    r = np.array([0.01, 1.0])
    res = shape_function_accuracy(model, r, rigid_columns=True, n_modes=24)
    assert res.targets[0] == "first out-of-plane"
    assert len(res.classifications) == 2
    for t in range(4):
        fe = res.fe_freq_hz[t]
        assert np.all(np.isfinite(fe))
        err = np.abs(res.shape_freq_hz[t] - fe) / fe * 100  # eq. (2.45)
        np.testing.assert_allclose(res.error_percent[t], err)
        for k in range(r.size):
            best = res.candidates[t][int(np.argmin(err[:, k]))]
            assert res.recommended[t][k] == best
    # heavier platform: lower first out-of-plane link mode (Fig. 2.7 trend)
    assert res.fe_freq_hz[0, 1] < res.fe_freq_hz[0, 0]
    # thesis section 2.2.2 / Table 2.3: pinned-pinned is best for both in-plane modes
    assert set(res.recommended[2]) == {"first pinned-pinned"}
    assert set(res.recommended[3]) == {"second pinned-pinned"}
    assert set(res.recommended[0]) == {"first fixed-mass"}
    rows = res.table()
    assert {row["mode"] for row in rows} == set(res.targets)
    d = res.to_dict()
    assert len(d["fe_freq_hz"]) == 4 and d["table"] == rows
    # the figure draws the candidates and the FE curve of the chosen target
    ax = res.plot(2)
    lines = {ln.get_label(): ln.get_ydata() for ln in ax.get_lines()}
    np.testing.assert_array_equal(lines["FE (whole machine)"], res.fe_freq_hz[2])
    for c, label in enumerate(res.candidates[2]):
        np.testing.assert_array_equal(lines[label], res.shape_freq_hz[2][c])


def test_accuracy_study_bad_input() -> None:
    model = load_model("mmt")
    with pytest.raises(InputError, match="mass_ratios"):
        shape_function_accuracy(model, [-1.0])
    with pytest.raises(InputError, match="mass_ratios"):
        shape_function_accuracy(model, [])
    with pytest.raises(InputError, match="n_modes"):
        shape_function_accuracy(model, [1.0], n_modes=3)
    with pytest.raises(InputError, match="PKMModel"):
        shape_function_accuracy(load_model("smartlink"), [1.0])


@pytest.mark.slow
def test_report_sections_quick(tmp_path: Path) -> None:
    from flexpkm.report import ReportContext
    from flexpkm.report.sections import s02_fe_accuracy, s03_prototypes

    ctx = ReportContext(out_dir=tmp_path, quick=True)
    s2 = s02_fe_accuracy.build(ctx)
    assert "Table 2.3" in s2.body_html and "14.9" in s2.body_html
    s3 = s03_prototypes.build(ctx)
    assert "104.9" in s3.body_html and "157 Hz" in s3.body_html
    for name in (*s2.figures, *s3.figures):
        assert (tmp_path / name).stat().st_size > 1000
