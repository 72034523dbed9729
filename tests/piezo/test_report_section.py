"""The smart-link report section builds (quick mode) and states the Table 5.1 comparison."""

from __future__ import annotations

from pathlib import Path

from flexpkm.report import ReportContext


def test_section_builds(tmp_path: Path) -> None:
    from flexpkm.report.sections import s04_smartlink

    sec = s04_smartlink.build(ReportContext(out_dir=tmp_path, quick=True))
    assert s04_smartlink.ORDER == 40
    assert "Table 5.1" in sec.body_html and "Fig. 4.8" in sec.body_html
    assert "222.63" in sec.body_html  # thesis value shown next to the model's
    # the Fig. 4.8 settings are declared as tuned, not as an independent reproduction
    assert "<b>tuned</b>" in sec.body_html and "by construction" in sec.body_html
    for name in sec.figures:
        assert (tmp_path / name).stat().st_size > 1000
    assert len(sec.figures) == 4
