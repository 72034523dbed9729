"""The whole report (``flexpkm report``): every section renders, figures exist, the summary
of the thesis claims comes first and its statuses follow from the numbers, quick labels,
bad input."""

from __future__ import annotations

import dataclasses
import html
import json
import re
import stat
from pathlib import Path
from typing import Any

import pytest

from flexpkm.errors import InputError
from flexpkm.report import Claim, build_report, section_modules
from tests.cli_helpers import run_cli


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_report(tmp_path_factory.mktemp("quick") / "rep", quick=True)


@pytest.mark.slow
def test_quick_report_renders_every_section(quick_report: Path) -> None:
    index = quick_report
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


def _claim(d: dict[str, Any]) -> Claim:
    """A Claim rebuilt from its claims.json entry (the recorded inputs, not the status)."""
    keep = {f.name for f in dataclasses.fields(Claim)}
    return Claim(**{k: v for k, v in d.items() if k in keep})


@pytest.mark.slow
def test_quick_report_opens_with_the_summary_of_every_section(quick_report: Path) -> None:
    page = quick_report.read_text(encoding="utf-8")
    first_table = page.index("<table")
    assert page.startswith("<table id='summary-table'", first_table), "the first table"
    assert first_table < page.index('<section id="s1">'), "the summary is not first"
    summary = page[first_table : page.index("</table>", first_table)]
    data = json.loads((quick_report.parent / "claims.json").read_text(encoding="utf-8"))
    assert data["quick"] is True
    assert len(data["sections"]) == len(section_modules())
    statuses = re.findall(r"<td class='status'>([^<]*)</td>", summary)
    recorded = []
    for sec in data["sections"]:
        # every section is listed, with or without claims
        assert f'href="#s{sec["section"]}">{sec["section"]}. ' in summary, sec["title"]
        if not sec["claims"]:
            continue
        for d in sec["claims"]:
            # the status follows from the recorded numbers and tolerance
            assert _claim(d).status == d["status"], d["ref"]
            recorded.append(d["status"])
    assert [s.split(" — ")[0] for s in statuses] == recorded
    n_empty = sum(not sec["claims"] for sec in data["sections"])
    assert summary.count("no thesis numbers addressed") == n_empty
    # the sections of this worktree all address the thesis (s04/s05 are being reworked)
    with_claims = {sec["module"] for sec in data["sections"] if sec["claims"]}
    assert {"s01_shapes", "s02_fe_accuracy", "s03_prototypes", "s06_dynamics"} <= with_claims
    assert "s08_redundancy" in with_claims


@pytest.mark.slow
def test_quick_report_says_it_is_quick(quick_report: Path) -> None:
    page = quick_report.read_text(encoding="utf-8")
    assert "<title>flexpkm report (quick build)</title>" in page
    assert "<h1>flexpkm report (quick build)</h1>" in page
    summary = page[page.index("<section id='summary'>") : page.index("</section>")]
    assert "Quick build" in summary
    data = json.loads((quick_report.parent / "claims.json").read_text(encoding="utf-8"))
    for sec in data["sections"]:
        start = page.index(f'<section id="s{sec["section"]}">')
        body = page[start : page.index("</section>", start)]
        assert "Quick build" in body, sec["title"]
        for text in sec["quick_reductions"]:  # what is smaller, in the section itself
            assert html.escape(text) in body


def test_full_build_is_not_labelled_quick(tmp_path: Path) -> None:
    index = build_report(tmp_path / "rep", only=["s01_shapes"])
    page = index.read_text(encoding="utf-8")
    assert "quick" not in page[page.index("</style>") :].lower()
    assert "id='summary-table'" in page
    data = json.loads((index.parent / "claims.json").read_text(encoding="utf-8"))
    assert data["quick"] is False and [s["module"] for s in data["sections"]] == ["s01_shapes"]


def test_cli_report_tallies_the_claims(tmp_path: Path) -> None:
    res = run_cli("report", "--quick", "--only", "s01_shapes", "--out", str(tmp_path / "r"))
    assert res.exit_code == 0, res.stderr
    data = json.loads((tmp_path / "r" / "claims.json").read_text(encoding="utf-8"))
    n_ok = sum(c["status"] == "reproduced" for s in data["sections"] for c in s["claims"])
    assert "(quick build)" in res.stderr
    assert f"{n_ok} reproduced" in res.stderr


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
