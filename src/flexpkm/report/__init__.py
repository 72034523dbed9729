"""The HTML report (``flexpkm report``): one section per capability.

Each module of :mod:`flexpkm.report.sections` defines ``ORDER`` (int), ``TITLE`` (str)
and ``build(ctx) -> Section``; they are discovered and rendered in ``ORDER``.  Every
number a section shows comes from a public library function that a test also calls.
"""

from __future__ import annotations

import html
import importlib
import pkgutil
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from flexpkm._io import write_text


@dataclass(frozen=True)
class Section:
    """A rendered report section.

    Attributes
    ----------
    title : str
        Section heading.
    body_html : str
        HTML fragment (paragraphs, tables, ``<img>`` tags referring to figure files).
    figures : tuple of str
        File names of the figures written into the report directory.
    """

    title: str
    body_html: str
    figures: tuple[str, ...] = ()


@dataclass(frozen=True)
class ReportContext:
    """What a section builder receives: the output directory and options."""

    out_dir: Path
    quick: bool = False
    """Smaller sweeps (for tests)."""
    options: dict[str, Any] = field(default_factory=dict)

    def figure_path(self, name: str) -> Path:
        """Path of a figure file inside the report directory."""
        return self.out_dir / name


def section_modules() -> list[Any]:
    """The section modules in report order."""
    import flexpkm.report.sections as pkg

    mods = [
        importlib.import_module(f"flexpkm.report.sections.{m.name}")
        for m in pkgutil.iter_modules(pkg.__path__)
        if not m.name.startswith("_")
    ]
    return sorted(mods, key=lambda m: (getattr(m, "ORDER", 1000), m.__name__))


def table_html(header: Sequence[str], rows: Sequence[Sequence[Any]], *, fmt: str = "{:.4g}") -> str:
    """Render a simple HTML table; floats formatted with ``fmt``."""

    def cell(v: Any) -> str:
        if isinstance(v, float):
            return html.escape(fmt.format(v))
        return html.escape(str(v))

    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
h1 { border-bottom: 2px solid #446; } h2 { border-bottom: 1px solid #aab; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccd; padding: 0.25em 0.6em; text-align: right; }
th { background: #eef; } td:first-child { text-align: left; }
img { max-width: 100%; } .note { color: #555; font-size: 0.9em; }
"""


def build_report(
    out_dir: str | Path = "report",
    *,
    quick: bool = False,
    only: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> Path:
    """Build the HTML report and return the path of ``index.html``.

    Parameters
    ----------
    out_dir : str or Path
        Directory for ``index.html`` and the PNG figures (created if needed).
    quick : bool
        Use smaller sweeps (tests).
    only : sequence of str, optional
        Build only the sections whose module name is listed.
    progress : callable, optional
        Called with each section title before it is built.

    Raises
    ------
    InputError
        If ``out_dir`` is empty or an existing file, or ``only`` names an unknown section.
    """
    from flexpkm.errors import InputError

    if not str(out_dir).strip():
        raise InputError("out_dir must name a directory, got ''")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"out_dir must be a directory, but {str(out_dir)!r} is an existing file")
    if only is not None:
        if isinstance(only, str):
            only = [only]
        known = [m.__name__.rsplit(".", 1)[-1] for m in section_modules()]
        unknown = [name for name in only if name not in known]
        if unknown:
            raise InputError(
                f"only: unknown section(s) {', '.join(map(repr, unknown))}; "
                f"known: {', '.join(known)}"
            )
    out.mkdir(parents=True, exist_ok=True)
    ctx = ReportContext(out_dir=out, quick=quick)
    parts = []
    toc = []
    for i, mod in enumerate(section_modules(), start=1):
        short = mod.__name__.rsplit(".", 1)[-1]
        if only is not None and short not in only:
            continue
        if progress is not None:
            progress(getattr(mod, "TITLE", short))
        t0 = time.perf_counter()
        sec: Section = mod.build(ctx)
        dt = time.perf_counter() - t0
        anchor = f"s{i}"
        toc.append(f'<li><a href="#{anchor}">{html.escape(sec.title)}</a></li>')
        parts.append(
            f'<section id="{anchor}"><h2>{i}. {html.escape(sec.title)}</h2>'
            f'{sec.body_html}<p class="note">Built in {dt:.2f} s.</p></section>'
        )
    from flexpkm import __version__

    page = (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>flexpkm report</title>"
        f"<style>{_CSS}</style></head><body><h1>flexpkm report</h1>"
        f"<p class='note'>flexpkm {__version__}; generated {time.strftime('%Y-%m-%d %H:%M')} "
        "on the embedded default models.</p>"
        f"<ul>{''.join(toc)}</ul>{''.join(parts)}</body></html>\n"
    )
    return write_text(out / "index.html", page)
