"""The control report section builds (quick mode) and restates the thesis comparison."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexpkm.report import ReportContext
from flexpkm.report.sections import s05_control


@pytest.mark.slow
def test_section_builds(tmp_path: Path) -> None:
    sec = s05_control.build(ReportContext(out_dir=tmp_path, quick=True))
    assert s05_control.ORDER == 50
    for fig in sec.figures:
        assert (tmp_path / fig).stat().st_size > 1000
    for scheme in ("standard-irc", "resonance-shifted-irc", "modified-irc"):
        assert scheme in sec.body_html
    for text in (
        "Against the thesis",
        "Sampled loop",
        "decentralised",
        "centralised",
        "non-collocated",
        "Table 5.1's box",
    ):
        assert text in sec.body_html
