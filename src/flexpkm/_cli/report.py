"""``flexpkm report``: the main job, an HTML report on the embedded defaults."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.console import Console

from flexpkm._cli._common import JsonOption, handle_errors, print_json


def register(app: typer.Typer) -> None:
    """Add the ``report`` command to ``app``."""

    @app.command("report")
    @handle_errors
    def report_cmd(
        out: Annotated[str, typer.Option("--out", help="Output directory.")] = "report",
        quick: Annotated[bool, typer.Option("--quick", help="Smaller sweeps.")] = False,
        only: Annotated[
            list[str] | None, typer.Option("--only", help="Build only this section (repeatable).")
        ] = None,
        json_out: JsonOption = False,
    ) -> None:
        """Write report/index.html with one section per capability."""
        from pathlib import Path

        from flexpkm.errors import InputError
        from flexpkm.report import build_report, section_modules

        if not out.strip():
            raise InputError("--out must name a directory, got ''")
        target = Path(out)
        if target.exists() and not target.is_dir():
            raise InputError(f"--out must be a directory, but {out!r} is an existing file")
        if only is not None:
            known = [m.__name__.rsplit(".", 1)[-1] for m in section_modules()]
            unknown = [name for name in only if name not in known]
            if unknown:
                raise InputError(
                    f"--only: unknown section(s) {', '.join(map(repr, unknown))}; "
                    f"known: {', '.join(known)}"
                )
        console = Console(stderr=True)
        with console.status("building report") as status:
            path = build_report(
                out, quick=quick, only=only, progress=lambda t: status.update(f"building: {t}")
            )
        if json_out:
            print_json({"index": str(path)})
        else:
            console.print(f"report written to {path}")
