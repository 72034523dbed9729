"""The HTML report (``flexpkm report``): one section per capability, opened by a summary of
every thesis number or claim the sections address, ours beside it and the status computed.

Each module of :mod:`flexpkm.report.sections` defines ``ORDER`` (int), ``TITLE`` (str)
and ``build(ctx) -> Section``; they are discovered and rendered in ``ORDER``.  Every
number a section shows comes from a public library function that a test also calls.

Claims
------
A section states what it compares with the thesis as data, not prose: ``Section.claims``
holds one :class:`Claim` per thesis number or statement.  The claim carries the thesis's
value, ours, a stated tolerance and a note; its :attr:`Claim.status` — ``"reproduced"``,
``"differs"`` or ``"not yet"`` — is *computed* from them, never typed in.  Four kinds:

``"value"``
    a thesis number; reproduced when ``|ours - thesis| <= tolerance`` (``relative=True``:
    ``tolerance * |thesis|``).
``"bound"``
    a thesis upper bound ("within 15.2 %"); reproduced when ``ours <= thesis + tolerance``.
``"trend"``
    a thesis statement; ``ours`` is the computed boolean "it holds here", ``detail`` the
    numbers it was computed from.
``"ranking"``
    labels compared position by position (an ordering, or the winners of several
    contests); reproduced when ours equals the thesis's.

``ours = None`` (or NaN) means "not yet": addressed but not computed (e.g. a quick build
that skips the configuration).  ``fitted=True`` marks a thesis number that was used to fit
an [E] parameter: it is reproduced by construction, and the summary says so.

``Section.reductions`` lists what ``--quick`` makes smaller (:class:`Reduction`); the
report labels each such section and the summary.  Each section's claims are also shown
at its end ("Against the thesis", :func:`claims_html`).

Adding a section
----------------
A new module ``flexpkm/report/sections/s09_ema.py``::

    from flexpkm.report import Claim, Reduction, ReportContext, Section, table_html

    ORDER = 90
    TITLE = "Experimental modal analysis (ch. 3.2.3)"
    N_AVERAGES = Reduction("averaged hammer hits", full=5, quick=2)


    def build(ctx: ReportContext) -> Section:
        n_avg = ctx.pick(N_AVERAGES)
        result = ...  # a public library function (a test calls it too)
        claims = (
            Claim(
                ref="Table 3.3, Home",
                thesis=104.9,
                ours=float(result.freq_hz[0]),
                unit="Hz",
                tolerance=0.10,
                relative=True,
                note="[E] dimensions; no bolted-interface model",
            ),
            Claim(
                ref="section 3.2.3: damping mostly at the joints",
                thesis="~90 % of the damping from interfacial slip",
                ours=bool(result.joint_share > 0.5),
                kind="trend",
                detail=f"joint share {result.joint_share:.0%}",
            ),
        )
        body = "<p>...</p>" + table_html(["mode", "f [Hz]"], rows)
        return Section(TITLE, body, ("s09_ema.png",), claims=claims, reductions=(N_AVERAGES,))

A section with no claims is listed in the summary as "no thesis numbers addressed".
"""

from __future__ import annotations

import html
import importlib
import math
import pkgutil
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Generic, Literal, TypeVar

from flexpkm._io import write_json, write_text
from flexpkm._validation import describe
from flexpkm.errors import InputError

__all__ = [
    "CLAIM_KINDS",
    "STATUSES",
    "Claim",
    "Reduction",
    "ReportContext",
    "Section",
    "build_report",
    "claims_html",
    "section_modules",
    "summary_html",
    "table_html",
]

T = TypeVar("T")

ClaimKind = Literal["value", "bound", "trend", "ranking"]
#: The kinds of :class:`Claim`.
CLAIM_KINDS: tuple[str, ...] = ("value", "bound", "trend", "ranking")
#: The statuses a claim can have, in the order the summary counts them.
STATUSES: tuple[str, ...] = ("reproduced", "differs", "not yet")


def _num(v: float) -> str:
    return f"{v:.5g}"


@dataclass(frozen=True)
class Claim:
    """A thesis number or statement that a report section addresses, and ours beside it.

    Attributes
    ----------
    ref : str
        Where in the thesis (``"Table 2.3, first out-of-plane"``).
    thesis : float, str or tuple of str
        The thesis's number (``value``, ``bound``), statement (``trend``) or labels
        (``ranking``).
    ours : float, bool, tuple of str or None
        Our number (NaN or None: not computed), whether the statement holds here (a
        computed boolean), or our labels.
    kind : {"value", "bound", "trend", "ranking"}
        How ``status`` is computed (see the module docstring).
    unit : str
        Unit of ``thesis`` and ``ours`` (``value``, ``bound``; ``"%"`` reads a tolerance
        as percentage points).
    tolerance : float, optional
        Required for ``value`` and ``bound`` (>= 0, in ``unit``, or a fraction of
        ``|thesis|`` when ``relative``); not allowed otherwise.
    relative : bool
        ``tolerance`` is relative to ``|thesis|``.
    note : str
        Why it differs, or how the comparison was made.
    detail : str
        The numbers behind a ``trend`` boolean (shown beside it).
    fitted : bool
        The thesis number was used to fit an [E] parameter: agreement by construction.

    References
    ----------
    Thesis (the section, table or figure named in ``ref``).
    """

    ref: str
    thesis: float | str | tuple[str, ...]
    ours: float | bool | tuple[str, ...] | None
    kind: ClaimKind = "value"
    unit: str = ""
    tolerance: float | None = None
    relative: bool = False
    note: str = ""
    detail: str = ""
    fitted: bool = False

    def __post_init__(self) -> None:
        if self.kind not in CLAIM_KINDS:
            raise InputError(f"kind must be one of {', '.join(CLAIM_KINDS)}, got {self.kind!r}")
        if not isinstance(self.ref, str) or not self.ref.strip():
            raise InputError(f"ref must name the thesis table/figure/section, got {self.ref!r}")
        if self.kind in ("value", "bound"):
            if isinstance(self.thesis, (str, bytes, tuple, list, bool)):
                raise InputError(
                    f"thesis must be a number for a {self.kind} claim, got {describe(self.thesis)}"
                )
            object.__setattr__(self, "thesis", float(self.thesis))
            if self.tolerance is None:
                raise InputError(f"tolerance must be given for a {self.kind} claim ({self.ref})")
            tol = float(self.tolerance)
            if not math.isfinite(tol) or tol < 0:
                raise InputError(
                    f"tolerance must be finite and >= 0, got {describe(self.tolerance)}"
                )
            object.__setattr__(self, "tolerance", tol)
            if self.ours is not None:
                if isinstance(self.ours, (str, tuple, list)):
                    raise InputError(f"ours must be a number or None, got {describe(self.ours)}")
                object.__setattr__(self, "ours", float(self.ours))
            return
        if self.tolerance is not None:
            raise InputError(
                f"tolerance is for value and bound claims, got {describe(self.tolerance)}"
            )
        if self.kind == "trend":
            if not isinstance(self.thesis, str):
                raise InputError(f"thesis must be the statement (str), got {describe(self.thesis)}")
            if self.ours is not None:
                if isinstance(self.ours, (str, tuple, list)):
                    raise InputError(
                        f"ours must be a computed boolean or None, got {describe(self.ours)}"
                    )
                object.__setattr__(self, "ours", bool(self.ours))
            return
        # ranking
        if isinstance(self.thesis, str) or not isinstance(self.thesis, (tuple, list)):
            raise InputError(f"thesis must be a sequence of labels, got {describe(self.thesis)}")
        object.__setattr__(self, "thesis", tuple(str(v) for v in self.thesis))
        if self.ours is not None:
            if isinstance(self.ours, str) or not isinstance(self.ours, (tuple, list)):
                raise InputError(
                    f"ours must be a sequence of labels or None, got {describe(self.ours)}"
                )
            object.__setattr__(self, "ours", tuple(str(v) for v in self.ours))

    # --- the computed status ------------------------------------------------------
    @property
    def computed(self) -> bool:
        """Whether ``ours`` is there (not None, not NaN)."""
        if self.ours is None:
            return False
        return not (isinstance(self.ours, float) and not math.isfinite(self.ours))

    @property
    def allowed(self) -> float | None:
        """The absolute tolerance [unit] of a value or bound claim."""
        if self.tolerance is None:
            return None
        assert isinstance(self.thesis, float)
        return self.tolerance * abs(self.thesis) if self.relative else self.tolerance

    @property
    def difference(self) -> float | None:
        """``ours - thesis`` [unit] of a computed value or bound claim, else None."""
        if self.kind not in ("value", "bound") or not self.computed:
            return None
        assert isinstance(self.ours, float) and isinstance(self.thesis, float)
        return self.ours - self.thesis

    @property
    def status(self) -> str:
        """``"reproduced"``, ``"differs"`` or ``"not yet"``, computed from the numbers."""
        if not self.computed:
            return "not yet"
        if self.kind in ("value", "bound"):
            d, tol = self.difference, self.allowed
            assert d is not None and tol is not None
            ok = abs(d) <= tol if self.kind == "value" else d <= tol
        elif self.kind == "trend":
            ok = bool(self.ours)
        else:
            ok = self.ours == self.thesis
        return "reproduced" if ok else "differs"

    # --- text of the summary ------------------------------------------------------
    def _with_unit(self, v: float) -> str:
        if self.unit == "%":
            return f"{_num(v)} %"
        return f"{_num(v)} {self.unit}".rstrip()

    def thesis_text(self) -> str:
        """The thesis column."""
        if isinstance(self.thesis, float):
            return ("≤ " if self.kind == "bound" else "") + self._with_unit(self.thesis)
        if isinstance(self.thesis, tuple):
            return " / ".join(self.thesis)
        return self.thesis

    def ours_text(self) -> str:
        """The ours column."""
        if not self.computed:
            return "—"
        if self.kind == "trend":
            word = "holds" if self.ours else "does not hold"
            return f"{word} ({self.detail})" if self.detail else word
        if isinstance(self.ours, tuple):
            return " / ".join(self.ours)
        assert isinstance(self.ours, float)
        return self._with_unit(self.ours)

    def difference_text(self) -> str:
        """The difference column: ours − thesis (and relative), or what differs."""
        d = self.difference
        if d is not None:
            assert isinstance(self.thesis, float)
            if self.unit == "%":
                return f"{d:+.3g} points"
            rel = f" ({100.0 * d / self.thesis:+.3g} %)" if self.thesis != 0 else ""
            return f"{d:+.3g} {self.unit}".rstrip() + rel
        if self.kind == "ranking" and self.computed:
            a, b = self.thesis, self.ours
            assert isinstance(a, tuple) and isinstance(b, tuple)
            n = max(len(a), len(b))
            k = sum(1 for i in range(n) if i >= len(a) or i >= len(b) or a[i] != b[i])
            return f"{k} of {n} differ" if k else "none"
        return "—"

    def tolerance_text(self) -> str:
        """The tolerance column."""
        if self.tolerance is None:
            return {"trend": "computed boolean", "ranking": "exact"}.get(self.kind, "—")
        side = "+" if self.kind == "bound" else "±"
        if self.relative:
            return f"{side}{100.0 * self.tolerance:g} % (relative)"
        if self.unit == "%":
            return f"{side}{self.tolerance:g} points"
        return f"{side}{self.tolerance:g} {self.unit}".rstrip()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (NaN as null), with the computed status and difference."""
        ours: Any = self.ours if self.computed else None
        return {
            "ref": self.ref,
            "kind": self.kind,
            "thesis": list(self.thesis) if isinstance(self.thesis, tuple) else self.thesis,
            "ours": list(ours) if isinstance(ours, tuple) else ours,
            "unit": self.unit,
            "tolerance": self.tolerance,
            "relative": self.relative,
            "note": self.note,
            "detail": self.detail,
            "fitted": self.fitted,
            "difference": self.difference,
            "status": self.status,
        }


@dataclass(frozen=True)
class Reduction(Generic[T]):
    """One sweep that ``--quick`` makes smaller (labelled in the report).

    Attributes
    ----------
    what : str
        What is reduced, with its unit (``"mass ratios of the FE sweep"``).
    full, quick : object
        The value of the full and of the quick build (None reads "all").
    """

    what: str
    full: T
    quick: T

    @staticmethod
    def _fmt(v: Any) -> str:
        if v is None:
            return "all"
        if isinstance(v, float):
            return f"{v:g}"
        if isinstance(v, (tuple, list)):
            return ", ".join(Reduction._fmt(x) for x in v)
        return str(v)

    def text(self) -> str:
        """``"what: quick (full report: full)"``."""
        return f"{self.what}: {self._fmt(self.quick)} (full report: {self._fmt(self.full)})"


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
    claims : tuple of Claim
        The thesis numbers and statements the section addresses (the summary's rows).
    reductions : tuple of Reduction
        What the quick build makes smaller in this section.
    """

    title: str
    body_html: str
    figures: tuple[str, ...] = ()
    claims: tuple[Claim, ...] = ()
    reductions: tuple[Reduction[Any], ...] = ()


@dataclass(frozen=True)
class ReportContext:
    """What a section builder receives: the output directory and options."""

    out_dir: Path
    quick: bool = False
    """Smaller sweeps (for tests); each section lists them as ``Section.reductions``."""
    options: dict[str, Any] = field(default_factory=dict)

    def figure_path(self, name: str) -> Path:
        """Path of a figure file inside the report directory."""
        return self.out_dir / name

    def pick(self, reduction: Reduction[T]) -> T:
        """``reduction.quick`` in a quick build, else ``reduction.full``."""
        return reduction.quick if self.quick else reduction.full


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


_STATUS_CLASS = {"reproduced": "ok", "differs": "differs", "not yet": "notyet"}
_CLAIM_HEAD = (
    "thesis reference",
    "thesis",
    "ours",
    "difference",
    "tolerance",
    "status",
    "why it differs / how compared",
)


def _claim_row(c: Claim, first: str = "") -> str:
    """One ``<tr>`` of a claims table (``first``: an HTML cell prepended, e.g. the section)."""
    st = c.status
    label = "reproduced — by fitting, not a test" if st == "reproduced" and c.fitted else st
    cells = (c.ref, c.thesis_text(), c.ours_text(), c.difference_text(), c.tolerance_text())
    return (
        f"<tr class='{_STATUS_CLASS[st]}'>{first}"
        + "".join(f"<td>{html.escape(v)}</td>" for v in cells)
        + f"<td class='status'>{html.escape(label)}</td>"
        + f"<td>{html.escape(c.note)}</td></tr>"
    )


def claims_html(claims: Sequence[Claim]) -> str:
    """A section's own table of its claims (the summary's rows without the section column)."""
    thead = "".join(f"<th>{h}</th>" for h in _CLAIM_HEAD)
    rows = "".join(_claim_row(c) for c in claims)
    return f"<table class='claims'><thead><tr>{thead}</tr></thead><tbody>{rows}</tbody></table>"


def summary_html(entries: Sequence[tuple[str, str, Section]], *, quick: bool = False) -> str:
    """The summary table: every claim of every section, one row each.

    Parameters
    ----------
    entries : sequence of (anchor, heading, Section)
        The sections in report order; ``anchor`` is the id of the section on the page.
    quick : bool
        Label the summary (and the sections with reductions) as a quick build.

    Returns
    -------
    str
        An HTML fragment: a count line and ``<table id="summary-table">``; a section
        without claims has one row "no thesis numbers addressed".
    """
    counts = dict.fromkeys(STATUSES, 0)
    n_fitted = 0
    n_empty = 0
    rows = []
    for anchor, heading, sec in entries:
        tag = " <span class='quick'>(quick)</span>" if quick and sec.reductions else ""
        link = f'<a href="#{html.escape(anchor)}">{html.escape(heading)}</a>{tag}'
        if not sec.claims:
            n_empty += 1
            rows.append(
                f"<tr class='noclaims'><td>{link}</td>"
                f"<td colspan='{len(_CLAIM_HEAD)}'>no thesis numbers addressed</td></tr>"
            )
            continue
        for k, c in enumerate(sec.claims):
            counts[c.status] += 1
            if c.status == "reproduced" and c.fitted:
                n_fitted += 1
            first = f"<td class='sec' rowspan='{len(sec.claims)}'>{link}</td>" if k == 0 else ""
            rows.append(_claim_row(c, first))
    n = sum(counts.values())
    fitted = f" ({n_fitted} of them by fitting an [E] parameter to it)" if n_fitted else ""
    line = (
        f"<p class='counts'>{n} thesis numbers and statements: "
        f"<b>{counts['reproduced']} reproduced</b>{fitted}, <b>{counts['differs']} differ</b>, "
        f"<b>{counts['not yet']} not yet</b> computed; {n_empty} section(s) address no thesis "
        "number. Every status is computed from the two numbers and the stated tolerance "
        "(a trend from a computed boolean).</p>"
    )
    if quick:
        line += (
            "<p class='quick'>Quick build: the numbers below come from the smaller sweeps "
            "of the sections marked (quick); statuses may change in the full report "
            "(<code>make report</code>).</p>"
        )
    thead = "".join(f"<th>{h}</th>" for h in ("section", *_CLAIM_HEAD))
    return (
        f"{line}<table id='summary-table' class='claims'><thead><tr>{thead}</tr></thead>"
        f"<tbody>{''.join(rows)}</tbody></table>"
    )


_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
h1 { border-bottom: 2px solid #446; } h2 { border-bottom: 1px solid #aab; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccd; padding: 0.25em 0.6em; text-align: right; }
th { background: #eef; } td:first-child { text-align: left; }
img { max-width: 100%; } .note { color: #555; font-size: 0.9em; }
table.claims td { text-align: left; vertical-align: top; } table.claims { font-size: 0.85em; }
tr.ok td.status { background: #dff3df; } tr.differs td.status { background: #f8dcdc; }
tr.notyet td.status { background: #e8e8e8; } tr.noclaims td { color: #666; }
.quick { background: #fff3c4; padding: 0.3em 0.6em; border-left: 4px solid #d9a400; }
"""


def build_report(
    out_dir: str | Path = "report",
    *,
    quick: bool = False,
    only: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> Path:
    """Build the HTML report and return the path of ``index.html``.

    The page opens with the summary of every section's claims (:func:`summary_html`);
    the same claims, with their computed statuses, go to ``claims.json`` beside it.

    Parameters
    ----------
    out_dir : str or Path
        Directory for ``index.html``, ``claims.json`` and the PNG figures (created if
        needed).
    quick : bool
        Use smaller sweeps (tests); the page, the summary and every section that reduces
        a sweep say so.
    only : sequence of str, optional
        Build only the sections whose module name is listed.
    progress : callable, optional
        Called with each section title before it is built.

    Raises
    ------
    InputError
        If ``out_dir`` is empty or an existing file, or ``only`` names an unknown section.
    """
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
    entries: list[tuple[str, str, Section]] = []
    record = []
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
        heading = f"{i}. {sec.title}"
        entries.append((anchor, heading, sec))
        record.append(
            {
                "section": i,
                "module": short,
                "title": sec.title,
                "claims": [c.to_dict() for c in sec.claims],
                "quick_reductions": [r.text() for r in sec.reductions],
            }
        )
        toc.append(f'<li><a href="#{anchor}">{html.escape(sec.title)}</a></li>')
        label = ""
        if quick:
            if sec.reductions:
                items = "".join(f"<li>{html.escape(r.text())}</li>" for r in sec.reductions)
                label = (
                    "<div class='quick'>Quick build — smaller than the full report:"
                    f"<ul>{items}</ul></div>"
                )
            else:
                label = (
                    "<p class='quick'>Quick build: this section does not list which of its "
                    "sweeps are smaller; its numbers may differ from the full report.</p>"
                )
        against = f"<h3>Against the thesis</h3>{claims_html(sec.claims)}" if sec.claims else ""
        parts.append(
            f'<section id="{anchor}"><h2>{html.escape(heading)}</h2>{label}'
            f'{sec.body_html}{against}<p class="note">Built in {dt:.2f} s.</p></section>'
        )
    from flexpkm import __version__

    kind = " (quick build)" if quick else ""
    banner = (
        "<p class='quick'><b>Quick build</b> (<code>flexpkm report --quick</code>): smaller "
        "sweeps, listed at the top of each section that uses them; the numbers are not the "
        "full report's (<code>make report</code>).</p>"
        if quick
        else ""
    )
    page = (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>flexpkm report{kind}</title>"
        f"<style>{_CSS}</style></head><body><h1>flexpkm report{kind}</h1>"
        f"<p class='note'>flexpkm {__version__}; generated {time.strftime('%Y-%m-%d %H:%M')} "
        f"on the embedded default models.</p>{banner}"
        "<section id='summary'><h2>Summary: the thesis's numbers and ours</h2>"
        f"{summary_html(entries, quick=quick)}</section>"
        f"<ul>{''.join(toc)}</ul>{''.join(parts)}</body></html>\n"
    )
    write_json(out / "claims.json", {"quick": quick, "sections": record})
    return write_text(out / "index.html", page)
