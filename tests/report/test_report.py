"""The whole report (``flexpkm report``): every section renders, figures exist, bad input."""

from __future__ import annotations

import re
import stat
from pathlib import Path

import pytest

from flexpkm.errors import InputError
from flexpkm.report import build_report, section_modules
from tests.cli_helpers import run_cli


@pytest.mark.slow
def test_quick_report_renders_every_section(tmp_path: Path) -> None:
    index = build_report(tmp_path / "rep", quick=True)
    page = index.read_text(encoding="utf-8")
    titles = [m.TITLE for m in section_modules()]
    assert len(titles) >= 5  # shapes, FE accuracy, prototypes, smart link, control
    for title in titles:
        assert title.split(":")[0] in page
    figures = re.findall(r'<img[^>]+src="([^"]+)"', page)
    assert figures, "the report shows no figure"
    for name in figures:
        assert (index.parent / name).is_file(), name
    # Atomic writes must not leave the 0600 mode of their temporary files behind.
    assert index.stat().st_mode & stat.S_IRGRP
    assert not list(index.parent.glob(".*")), "temporary files left behind"


def test_report_rejects_bad_arguments(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="unknown section"):
        build_report(tmp_path, only=["nope"])
    f = tmp_path / "file.html"
    f.write_text("keep me")
    with pytest.raises(InputError, match="existing file"):
        build_report(f)
    assert f.read_text() == "keep me"
    with pytest.raises(InputError, match="out_dir"):
        build_report("")


def test_unwritable_plot_path_is_one_line_exit_2(tmp_path: Path) -> None:
    blocker = tmp_path / "not_a_dir"
    blocker.write_text("")
    res = run_cli("shapes", "--shape", "fixed-free", "--plot", str(blocker / "x.png"))
    assert res.exit_code == 2
    assert res.stderr.startswith("error:")
    assert len(res.stderr.strip().splitlines()) == 1
    assert "Traceback" not in res.stderr
