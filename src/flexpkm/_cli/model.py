"""``flexpkm model``: list and show model files."""

from __future__ import annotations

from typing import Annotated

import typer

from flexpkm._cli._common import JsonOption, SetOption, handle_errors, print_json, print_table
from flexpkm.models import embedded_models, infinite_keys, load_model, model_to_dict


def register(app: typer.Typer) -> None:
    """Add the ``model`` command group to ``app``."""
    group = typer.Typer(help="List and show model files.", no_args_is_help=True)

    @group.command("list")
    @handle_errors
    def list_cmd(json_out: JsonOption = False) -> None:
        """List the embedded default models."""
        names = embedded_models()
        if json_out:
            print_json({"models": names})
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
        loaded = load_model(model, set_ or ())
        resolved = model_to_dict(loaded)
        if json_out:
            print_json(
                {
                    "model": resolved,
                    "infinite_keys": infinite_keys(loaded),
                    "infinite_keys_note": "these values are infinite (JSON null above)",
                }
            )
            return
        rows: list[list[str]] = []

        def walk(prefix: str, node: object) -> None:
            if isinstance(node, dict):
                for k, v in node.items():
                    walk(f"{prefix}.{k}" if prefix else str(k), v)
            elif isinstance(node, list) and node and isinstance(node[0], dict):
                for i, v in enumerate(node, start=1):
                    walk(f"{prefix}.{i}", v)
            else:
                rows.append([prefix, "inf" if node is None and prefix in inf else repr(node)])

        inf = set(infinite_keys(loaded))

        walk("", resolved)
        print_table(
            f"model {model} (SI units; angles in degrees where named _deg)", ["key", "value"], rows
        )

    app.add_typer(group, name="model")
