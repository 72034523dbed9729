"""The control report section builds (quick mode) and shows the thesis comparison."""

from __future__ import annotations

from pathlib import Path

from flexpkm.report import ReportContext
from flexpkm.report.sections import s05_control


def test_section_builds(tmp_path: Path) -> None:
    sec = s05_control.build(ReportContext(out_dir=tmp_path, quick=True))
    assert s05_control.ORDER == 50
    for fig in sec.figures:
        assert (tmp_path / fig).stat().st_size > 1000
    for scheme in ("standard-irc", "resonance-shifted-irc", "modified-irc"):
        assert scheme in sec.body_html
    assert "Against the thesis" in sec.body_html
