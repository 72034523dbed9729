"""``flexpkm model``: list and show model files."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from flexpkm._cli._common import JsonOption, SetOption, handle_errors, print_json
from flexpkm.models import embedded_models, load_model, model_to_dict


def register(app: typer.Typer) -> None:
    """Add the ``model`` command group to ``app``."""
    group = typer.Typer(help="List and show model files.", no_args_is_help=True)

    @group.command("list")
    @handle_errors
    def list_cmd(json_out: JsonOption = False) -> None:
        """List the embedded default models."""
        names = embedded_models()
        if json_out:
            print_json(names)
            return
        for name in names:
            typer.echo(name)

    @group.command("show")
    @handle_errors
    def show_cmd(
        model: Annotated[str, typer.Argument(help="Embedded model name or TOML file.")],
        set_: SetOption = None,
        json_out: JsonOption = False,
    ) -> None:
        """Print the resolved model (defaults filled in, overrides applied)."""
        resolved = model_to_dict(load_model(model, set_ or ()))
        if json_out:
            print_json(resolved)
            return
        table = Table(title=f"model {model}", show_header=True)
        table.add_column("key")
        table.add_column("value")

        def walk(prefix: str, node: object) -> None:
            if isinstance(node, dict):
                for k, v in node.items():
                    walk(f"{prefix}.{k}" if prefix else str(k), v)
            elif isinstance(node, list) and node and isinstance(node[0], dict):
                for i, v in enumerate(node, start=1):
                    walk(f"{prefix}.{i}", v)
            else:
                table.add_row(prefix, repr(node))

        walk("", resolved)
        Console().print(table)

    app.add_typer(group, name="model")
