"""Claims of the report: every status is computed from the numbers and the stated tolerance.

The thesis values used here are the ones the sections compare with (thesis section 2.2.2:
1170.3 Hz; Table 2.3: 14.9 %); the tests do not depend on them being reproduced, only on
the status following from the numbers.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from flexpkm.errors import InputError
from flexpkm.report import (
    STATUSES,
    Claim,
    Reduction,
    ReportContext,
    Section,
    claims_html,
    summary_html,
)


def _status_cells(page: str) -> list[str]:
    return re.findall(r"<td class='status'>([^<]*)</td>", page)


def _value(**kw: object) -> Claim:
    base: dict[str, object] = dict(
        ref="section 2.2.2, first fixed-pinned link mode",
        thesis=1170.3,
        ours=1170.7,
        unit="Hz",
        tolerance=1e-3,
        relative=True,
    )
    base.update(kw)
    return Claim(**base)  # type: ignore[arg-type]


# --- value and bound claims: the status follows from |ours - thesis| and the tolerance ----
def test_value_claim_flips_when_perturbed_past_its_tolerance() -> None:
    c = _value()
    assert c.allowed == pytest.approx(1e-3 * 1170.3)
    assert c.status == "reproduced"
    inside = dataclasses.replace(c, ours=c.thesis + 0.99 * c.allowed)  # type: ignore[operator]
    outside = dataclasses.replace(c, ours=c.thesis + 1.01 * c.allowed)  # type: ignore[operator]
    below = dataclasses.replace(c, ours=c.thesis - 1.01 * c.allowed)  # type: ignore[operator]
    assert inside.status == "reproduced"
    assert outside.status == "differs"
    assert below.status == "differs"
    assert outside.difference == pytest.approx(1.01 * c.allowed)  # type: ignore[operator]


def test_absolute_tolerance_in_percentage_points() -> None:
    c = Claim(ref="Table 2.3", thesis=14.9, ours=16.8, unit="%", tolerance=2.0)
    assert c.status == "reproduced"
    assert dataclasses.replace(c, ours=16.95).status == "differs"
    assert c.tolerance_text() == "±2 points"
    assert c.difference_text() == "+1.9 points"


def test_bound_claim_only_fails_above() -> None:
    c = Claim(ref="section 2.2.2", thesis=15.2, ours=3.0, kind="bound", unit="%", tolerance=0.0)
    assert c.status == "reproduced"  # far below a bound is fine
    assert dataclasses.replace(c, ours=15.2).status == "reproduced"
    assert dataclasses.replace(c, ours=15.3).status == "differs"


@pytest.mark.parametrize("missing", [None, math.nan])
def test_missing_number_is_not_yet(missing: float | None) -> None:
    c = _value(ours=missing)
    assert c.status == "not yet"
    assert c.difference is None
    assert c.to_dict()["ours"] is None  # null, not NaN, in claims.json


@given(
    thesis=st.floats(-1e6, 1e6, allow_nan=False).filter(lambda v: abs(v) > 1e-3),
    rel=st.floats(1e-4, 0.5),
    factor=st.floats(-3.0, 3.0).filter(lambda f: abs(abs(f) - 1.0) > 1e-6),
)
def test_value_status_is_the_tolerance_test(thesis: float, rel: float, factor: float) -> None:
    c = Claim(
        ref="x",
        thesis=thesis,
        ours=thesis + factor * rel * abs(thesis),
        tolerance=rel,
        relative=True,
    )
    assert c.status == ("reproduced" if abs(factor) < 1.0 else "differs")


# --- trends and rankings: computed booleans and labels ------------------------------------
def test_trend_claim_follows_its_computed_boolean() -> None:
    f = np.array([154.97, 88.72, 11.43])
    holds = bool(f[0] > f[1] > f[2])
    c = Claim(ref="section 2.2.3", thesis="frequency falls with r", ours=holds, kind="trend")
    assert c.status == "reproduced"
    flipped = f[::-1]
    assert dataclasses.replace(c, ours=flipped[0] > flipped[1] > flipped[2]).status == "differs"
    assert dataclasses.replace(c, ours=None).status == "not yet"
    # numpy booleans are normalised
    assert Claim(ref="x", thesis="s", ours=np.bool_(True), kind="trend").ours is True


def test_ranking_claim_compares_labels_in_order() -> None:
    c = Claim(
        ref="Table 3.3",
        thesis=("AA", "Home", "CC", "BB"),
        ours=["AA", "Home", "CC", "BB"],
        kind="ranking",
    )
    assert c.ours == ("AA", "Home", "CC", "BB")
    assert c.status == "reproduced"
    swapped = dataclasses.replace(c, ours=("AA", "Home", "BB", "CC"))
    assert swapped.status == "differs"
    assert swapped.difference_text() == "2 of 4 differ"


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"kind": "guess"}, "kind must be one of"),
        ({"tolerance": None}, "tolerance must be given"),
        ({"tolerance": -1.0}, "tolerance must be finite and >= 0"),
        ({"thesis": "1170"}, "thesis must be a number"),
        ({"ours": "1170"}, "ours must be a number"),
        ({"ref": " "}, "ref must name"),
        ({"kind": "trend", "thesis": "s", "ours": True}, "tolerance is for value and bound"),
        ({"kind": "ranking", "thesis": "AA", "ours": None, "tolerance": None}, "sequence"),
        ({"kind": "trend", "thesis": 1.0, "ours": True, "tolerance": None}, "statement"),
    ],
)
def test_bad_claims_are_refused(kw: dict[str, object], match: str) -> None:
    with pytest.raises(InputError, match=match):
        _value(**kw)


# --- the summary renders what the claims compute --------------------------------------------
def test_summary_lists_every_section_and_its_computed_statuses() -> None:
    good = _value()
    bad = dataclasses.replace(good, ours=1185.3)
    fitted = dataclasses.replace(good, fitted=True)
    secs = [
        ("s1", "1. one", Section("one", "<p/>", claims=(good, bad))),
        ("s2", "2. two", Section("two", "<p/>")),
        ("s3", "3. three", Section("three", "<p/>", claims=(fitted,))),
    ]
    page = summary_html(secs)
    assert page.index("id='summary-table'") < page.index("</table>")
    for anchor, heading, _ in secs:
        assert f'href="#{anchor}">{heading}</a>' in page
    assert "no thesis numbers addressed" in page
    assert _status_cells(page) == ["reproduced", "differs", "reproduced — by fitting, not a test"]
    assert "3 thesis numbers and statements" in page
    assert "2 reproduced" in page and "(1 of them by fitting" in page and "1 differ" in page
    # perturb one value past its tolerance: the rendered status flips
    moved = dataclasses.replace(good, ours=good.thesis * (1 + 1.01e-3))  # type: ignore[operator]
    secs[0] = ("s1", "1. one", Section("one", "<p/>", claims=(moved, bad)))
    assert _status_cells(summary_html(secs))[0] == "differs"
    # and a section's own table has the same rows
    assert _status_cells(claims_html((good, bad))) == ["reproduced", "differs"]


def test_summary_says_quick_only_in_a_quick_build() -> None:
    red = Reduction("mass ratios", full=300, quick=40)
    assert red.text() == "mass ratios: 40 (full report: 300)"
    assert Reduction("configurations", full=None, quick=("Home", "AA")).text() == (
        "configurations: Home, AA (full report: all)"
    )
    secs = [("s1", "1. one", Section("one", "", claims=(_value(),), reductions=(red,)))]
    assert "Quick build" in summary_html(secs, quick=True)
    assert "(quick)" in summary_html(secs, quick=True)
    assert "quick" not in summary_html(secs, quick=False).lower()
    ctx = ReportContext(out_dir=Path("."), quick=True)
    assert ctx.pick(red) == 40
    assert dataclasses.replace(ctx, quick=False).pick(red) == 300
    assert STATUSES == ("reproduced", "differs", "not yet")


# --- a real section: its claims are data computed from the library -------------------------
def test_shape_section_claims_flip_past_their_tolerance(tmp_path: Path) -> None:
    from flexpkm.report.sections import s01_shapes

    sec = s01_shapes.build(ReportContext(out_dir=tmp_path, quick=True))
    values = [c for c in sec.claims if c.kind == "value"]
    assert values, "section 1 states no thesis number"
    assert {c.status for c in values} == {"reproduced", "differs"}  # 200 GPa yes, 205 no
    for c in values:
        assert c.allowed is not None and isinstance(c.thesis, float)
        up = dataclasses.replace(c, ours=c.thesis + 1.01 * c.allowed)
        near = dataclasses.replace(c, ours=c.thesis + 0.99 * c.allowed)
        assert up.status == "differs"
        assert near.status == "reproduced"
    assert sec.reductions, "the quick build of section 1 must say what it reduces"
