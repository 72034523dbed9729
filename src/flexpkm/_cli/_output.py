"""What the CLI prints: JSON documents, tables that stay readable at any width, progress.

* JSON (``--json``): every command prints ONE object (never a bare list), with
  ``"schema_version"`` first; non-finite numbers are ``null`` (JSON has no infinity) and
  the document says in a ``*_note`` key what a ``null`` stands for where it matters.
  With ``--json`` an error is also printed as ``{"schema_version": ..., "error": ...}``
  on stdout, besides the one line on stderr.  The schemas are in ``docs/schemas/``.
* Tables: rendered by rich when they fit the console; otherwise (a pipe at 80 columns,
  a narrow terminal) as one block of ``column: value`` lines per row, so that no number
  is ever cut.
* Progress: on stderr, a rich bar on a terminal; elsewhere (a log, a pipe) one line every
  few seconds with the count, the rate and the time left, so a long run never looks dead.
"""

from __future__ import annotations

import json
import math
import sys
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from types import TracebackType
from typing import Any

from rich.console import Console
from rich.measure import Measurement
from rich.table import Table as RichTable

from flexpkm._io import to_jsonable

#: Version of the JSON documents the commands print (``docs/schemas/``).
JSON_SCHEMA_VERSION = 1


def json_ready(obj: Any) -> Any:
    """``obj`` as plain JSON data: numpy converted, NaN and +-inf as ``None``."""

    def fix(x: Any) -> Any:
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {str(k): fix(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [fix(v) for v in x]
        return x

    return fix(to_jsonable(obj))


def json_document(payload: Mapping[str, Any]) -> dict[str, Any]:
    """The printed document: ``{"schema_version": ..., **payload}`` (JSON-ready)."""
    if not isinstance(payload, Mapping):
        raise TypeError(f"a command's JSON is one object, got {type(payload).__name__}")
    body = json_ready(dict(payload))
    body.pop("schema_version", None)
    return {"schema_version": JSON_SCHEMA_VERSION, **body}


def print_json(payload: Mapping[str, Any]) -> None:
    """Print a command's JSON document on stdout (see :func:`json_document`)."""
    sys.stdout.write(json.dumps(json_document(payload), indent=2, allow_nan=False) + "\n")


def print_json_error(message: str) -> None:
    """The JSON form of an error (printed on stdout with ``--json``, next to stderr's line)."""
    sys.stdout.write(
        json.dumps({"schema_version": JSON_SCHEMA_VERSION, "error": message}, indent=2) + "\n"
    )


def print_table(
    title: str,
    columns: Sequence[str],
    rows: Sequence[Sequence[str]],
    *,
    console: Console | None = None,
) -> None:
    """Print a table on stdout, whole numbers guaranteed at any width.

    Parameters
    ----------
    title : str
        Table title.
    columns : sequence of str
        Column headers (with units, e.g. ``"freq [Hz]"``).
    rows : sequence of sequence of str
        Cells, already formatted.
    console : rich Console, optional
        Where to print (default: stdout).
    """
    from rich.markup import escape

    con = console if console is not None else Console()
    if len(rows) > _RICH_ROWS:
        _plain_table(con, title, columns, rows)
        return
    table = RichTable(title=escape(title))  # "[Hz]" is a unit here, not rich markup
    for col in columns:
        table.add_column(escape(col), overflow="fold", no_wrap=True)
    for row in rows:
        if len(row) != len(columns):  # pragma: no cover - a programming error
            raise ValueError(f"row of {len(row)} cells for {len(columns)} columns")
        table.add_row(*(escape(str(c)) for c in row))
    # the width the table wants without squeezing (measured with no width limit)
    need = Measurement.get(con, con.options.update(max_width=10**6), table).maximum
    if need <= con.width:
        con.print(table)
        return
    # Too wide: one record per row, "column: value", never cut.
    out = [title] if title else []
    for i, row in enumerate(rows, start=1):
        out.append(f"-- row {i}")
        out.extend(f"  {c}: {v}" for c, v in zip(columns, row, strict=True))
    con.print("\n".join(out), soft_wrap=True, highlight=False, markup=False)


#: Above this many rows a table is printed as plain aligned text (rich lays out every row
#: before printing, which takes minutes for 10^5 rows).
_RICH_ROWS = 2000


def _plain_table(
    con: Console, title: str, columns: Sequence[str], rows: Sequence[Sequence[str]]
) -> None:
    widths = [max(len(c), *(len(str(r[i])) for r in rows)) for i, c in enumerate(columns)]
    if sum(widths) + 2 * (len(widths) - 1) > con.width:
        lines = [title] if title else []
        for i, row in enumerate(rows, start=1):
            lines.append(f"-- row {i}")
            lines.extend(f"  {c}: {v}" for c, v in zip(columns, row, strict=True))
    else:

        def fmt(cells: Sequence[str]) -> str:
            return "  ".join(str(c).rjust(w) for c, w in zip(cells, widths, strict=True))

        lines = [title, fmt(columns), "  ".join("-" * w for w in widths)]
        lines.extend(fmt(r) for r in rows)
    con.file.write("\n".join(lines) + "\n")


def _stderr() -> Console:
    return Console(stderr=True)


def progress_interval_s() -> float:
    """Seconds between two progress lines off a terminal: 3, or ``FLEXPKM_PROGRESS_INTERVAL_S``
    (a log that wants more or fewer lines; the tests use 1)."""
    import os

    try:
        value = float(os.environ.get("FLEXPKM_PROGRESS_INTERVAL_S", "3"))
    except ValueError:
        return 3.0
    return value if math.isfinite(value) and value > 0 else 3.0


class Progress:
    """Progress of ``total`` steps on stderr (a bar on a terminal, periodic lines elsewhere).

    Use as a context manager and call :meth:`advance` after each step.
    """

    def __init__(self, description: str, total: int, *, interval_s: float | None = None) -> None:
        self.description = description
        self.total = max(int(total), 0)
        self.done = 0
        self.interval_s = progress_interval_s() if interval_s is None else float(interval_s)
        self._console = _stderr()
        self._t0 = 0.0
        self._last = 0.0
        self._bar: Any = None
        self._task: Any = None

    def __enter__(self) -> Progress:
        self._t0 = self._last = time.perf_counter()
        if self._console.is_terminal:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                TextColumn,
                TimeRemainingColumn,
            )
            from rich.progress import Progress as RichProgress

            self._bar = RichProgress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[rate]}"),
                TimeRemainingColumn(),
                console=self._console,
                transient=True,
            )
            self._bar.__enter__()
            self._task = self._bar.add_task(self.description, total=self.total, rate="")
        return self

    def _rate(self) -> tuple[float, float]:
        dt = max(time.perf_counter() - self._t0, 1e-9)
        rate = self.done / dt
        left = (self.total - self.done) / rate if rate > 0 else math.inf
        return rate, left

    def advance(self, n: int = 1) -> None:
        """Record ``n`` more finished steps."""
        self.done += int(n)
        rate, left = self._rate()
        if self._bar is not None:
            self._bar.update(self._task, completed=self.done, rate=f"{rate:.3g}/s")
            return
        now = time.perf_counter()
        if now - self._last >= self.interval_s and self.done < self.total:
            self._last = now
            eta = f"{left:.0f} s left" if math.isfinite(left) else "time left unknown"
            self._console.print(
                f"{self.description}: {self.done}/{self.total} ({rate:.3g}/s, {eta})",
                highlight=False,
                markup=False,
            )

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._bar is not None:
            self._bar.__exit__(exc_type, exc, tb)
        elapsed = time.perf_counter() - self._t0
        if exc_type is None and elapsed >= self.interval_s:
            self._console.print(
                f"{self.description}: {self.done}/{self.total} done in {elapsed:.1f} s",
                highlight=False,
                markup=False,
            )


@contextmanager
def busy(description: str, *, interval_s: float | None = None) -> Iterator[None]:
    """A step of unknown length: a spinner on a terminal; elsewhere a line every
    ``interval_s`` seconds while it runs (and how long it took), nothing if it is quick."""
    console = _stderr()
    if console.is_terminal:
        with console.status(description):
            yield
        return
    interval_s = progress_interval_s() if interval_s is None else interval_s
    stop = threading.Event()
    t0 = time.perf_counter()

    def tick() -> None:
        while not stop.wait(interval_s):
            console.print(
                f"{description} (running, {time.perf_counter() - t0:.0f} s)",
                highlight=False,
                markup=False,
            )

    thread = threading.Thread(target=tick, daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()
        elapsed = time.perf_counter() - t0
        if elapsed >= interval_s:
            console.print(f"{description}: done in {elapsed:.1f} s", highlight=False, markup=False)


class Table:
    """A table collected row by row and printed with :func:`print_table` (the subset of
    ``rich.table.Table`` the commands use; its cells are plain text, never rich markup)."""

    def __init__(self, title: str = "") -> None:
        self.title = title
        self.columns: list[str] = []
        self.rows: list[list[str]] = []

    def add_column(self, header: str, **_style: Any) -> None:
        """Add a column (styling keywords of rich are accepted and ignored)."""
        self.columns.append(str(header))

    def add_row(self, *cells: Any) -> None:
        """Add a row of already formatted cells."""
        self.rows.append([str(c) for c in cells])

    def print(self, console: Console | None = None) -> None:
        """Print it (see :func:`print_table`)."""
        print_table(self.title, self.columns, self.rows, console=console)
