"""``flexpkm report``: the main job, an HTML report on the embedded defaults."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.console import Console

from flexpkm._cli._common import JsonOption, busy, handle_errors, print_json


def register(app: typer.Typer) -> None:
    """Add the ``report`` command to ``app``."""

    @app.command("report")
    @handle_errors
    def report_cmd(
        out: Annotated[str, typer.Option("--out", help="Output directory.")] = "report",
        quick: Annotated[
            bool,
            typer.Option(
                "--quick", help="Smaller sweeps (the page and each section say what is smaller)."
            ),
        ] = False,
        only: Annotated[
            list[str] | None, typer.Option("--only", help="Build only this section (repeatable).")
        ] = None,
        json_out: JsonOption = False,
    ) -> None:
        """Write report/index.html: a summary of the thesis claims, then one section per
        capability (claims.json beside it holds the summary's numbers and statuses)."""
        import json
        from pathlib import Path

        from flexpkm.errors import InputError
        from flexpkm.report import STATUSES, build_report, section_modules

        # the options checked here, by their names (the library names its own arguments)
        if not out.strip():
            raise InputError("--out must name a directory, got ''")
        if Path(out).exists() and not Path(out).is_dir():
            raise InputError(f"--out must be a directory, but {out!r} is an existing file")
        known = [m.__name__.rsplit(".", 1)[-1] for m in section_modules()]
        unknown = [name for name in only or () if name not in known]
        if unknown:
            raise InputError(
                f"--only: unknown section(s) {', '.join(map(repr, unknown))}; "
                f"known: {', '.join(known)}"
            )
        console = Console(stderr=True)
        if console.is_terminal:
            with console.status("building report") as status:
                path = build_report(
                    out, quick=quick, only=only, progress=lambda t: status.update(f"building: {t}")
                )
        else:  # a log or a pipe: one line per section, and a line every few seconds
            with busy("building report"):
                path = build_report(
                    out,
                    quick=quick,
                    only=only,
                    progress=lambda t: console.print(
                        f"building: {t}", highlight=False, markup=False
                    ),
                )
        data = json.loads((path.parent / "claims.json").read_text(encoding="utf-8"))
        found = [c["status"] for sec in data["sections"] for c in sec["claims"]]
        if json_out:
            print_json(
                {
                    "index": str(path),
                    "claims_file": str(path.parent / "claims.json"),
                    "quick": quick,
                    "sections": [
                        {"module": sec["module"], "title": sec["title"]} for sec in data["sections"]
                    ],
                    "claims": {st: found.count(st) for st in STATUSES},
                }
            )
            return
        words = {"reproduced": "reproduced", "differs": "differ", "not yet": "not yet"}
        tally = ", ".join(f"{found.count(st)} {words[st]}" for st in STATUSES)
        kind = " (quick build)" if quick else ""
        console.print(f"report written to {path}{kind}; thesis claims: {tally}")
