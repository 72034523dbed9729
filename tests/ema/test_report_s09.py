"""The report's EMA section (``s09_ema``): it renders, and its update finds the machine."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from flexpkm.report import build_report
from flexpkm.report.sections import s09_ema


@pytest.mark.slow
def test_ema_section_renders_and_recovers_the_slide_stiffness(tmp_path: Path) -> None:
    index = build_report(tmp_path / "rep", quick=True, only=["s09_ema"])
    page = index.read_text(encoding="utf-8")
    assert s09_ema.TITLE in page
    for name in ("ema_fit.png", "ema_mac.png"):
        assert (index.parent / name).stat().st_size > 0
    row = re.search(
        r"<td>structure\.servo_stiffness \[N/m\]</td><td>([^<]+)</td><td>([^<]+)</td>", page
    )
    assert row is not None
    assert abs(float(row.group(2)) / s09_ema.TRUE_SERVO_STIFFNESS - 1) < 0.02
    assert "determined to" in page and "damping.zeta" in page
