"""The shape-function report section builds quickly and shows the library's numbers."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexpkm.beams import LinkProperties, shape_modes
from flexpkm.models import load_model
from flexpkm.report import ReportContext
from flexpkm.report.sections import s01_shapes


def test_section_builds(tmp_path: Path) -> None:
    sec = s01_shapes.build(ReportContext(out_dir=tmp_path, quick=True))
    assert sec.title == s01_shapes.TITLE
    assert s01_shapes.ORDER == 10
    for f in sec.figures:
        assert (tmp_path / f).stat().st_size > 1000
    assert "1170.3" in sec.body_html
    assert "1698.8" in sec.body_html
    link = LinkProperties.from_model(load_model("mmt"))
    f = shape_modes("fixed-fixed", link, n_modes=1).freq_hz[0]
    assert f"{f:.1f}" in sec.body_html
    # the statement in the text: 200 GPa reproduces the thesis's values
    link200 = LinkProperties.from_model(load_model("mmt", ["materials.steel.youngs_modulus=200e9"]))
    assert shape_modes("fixed-fixed", link200, n_modes=1).freq_hz[0] == pytest.approx(
        1698.8, rel=1e-5
    )
    assert shape_modes("fixed-pinned", link200, n_modes=1).freq_hz[0] == pytest.approx(
        1170.3, rel=5e-4
    )
