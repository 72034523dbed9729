"""Report section 6 (coupled dynamics) renders in quick mode with its three figures."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexpkm.report import build_report


@pytest.mark.slow
def test_dynamics_section_renders(tmp_path: Path) -> None:
    index = build_report(tmp_path / "rep", quick=True, only=["s06_dynamics"])
    page = index.read_text(encoding="utf-8")
    assert "Coupled rigid-flexible dynamics" in page
    for name in ("s06_thesis_sets.png", "s06_fe_convergence.png", "s06_spinup.png"):
        assert (index.parent / name).is_file()
    # The Figs 2.14-2.16 statement is a computed claim: its row must say reproduced.
    row = page[page.index("Figs 2.14–2.16 (set 2)") :]
    row = row[: row.index("</tr>")]
    assert "holds (" in row and "reproduced" in row
