"""The layer rule of ``shared/design.md`` beyond what import-linter sees.

``make lint`` runs import-linter (``pyproject.toml``: layers, no cycles, nothing below the
presentation layer imports ``flexpkm.plotting`` except the listed delegates).  This test
pins what those exceptions may be: every import of ``flexpkm.plotting`` in a library layer
sits in a one-line lazy delegate -- a function whose body is (a docstring,) the import and
``return f(...)`` of the imported function -- and every delegate import-linter tolerates
exists (a stale entry would hide a new import).
"""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

ROOT = Path(__file__).parents[1]
SRC = ROOT / "src" / "flexpkm"
PRESENTATION = {"plotting", "report", "_cli", "cli.py"}


def _library_modules() -> list[Path]:
    out = []
    for path in sorted(SRC.rglob("*.py")):
        top = path.relative_to(SRC).parts[0]
        if top not in PRESENTATION:
            out.append(path)
    return out


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports_plotting(node: ast.AST) -> bool:
    if isinstance(node, ast.ImportFrom):
        return (node.module or "").startswith("flexpkm.plotting")
    if isinstance(node, ast.Import):
        return any(a.name.startswith("flexpkm.plotting") for a in node.names)
    return False


def _plotting_imports(tree: ast.AST) -> list[ast.ImportFrom | ast.Import]:
    return [
        n
        for n in ast.walk(tree)
        if isinstance(n, (ast.ImportFrom, ast.Import)) and _imports_plotting(n)
    ]


def _is_delegate(func: ast.FunctionDef) -> bool:
    body = list(func.body)
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        body = body[1:]  # the docstring
    if len(body) != 2:
        return False
    imp, ret = body
    if not (isinstance(imp, ast.ImportFrom) and (imp.module or "").startswith("flexpkm.plotting")):
        return False
    names = {a.asname or a.name for a in imp.names}
    return (
        len(names) == 1
        and isinstance(ret, ast.Return)
        and isinstance(ret.value, ast.Call)
        and isinstance(ret.value.func, ast.Name)
        and ret.value.func.id in names
    )


def _delegates() -> dict[str, set[str]]:
    """Library module -> the plotting modules its delegates import."""
    out: dict[str, set[str]] = {}
    for path in _library_modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        imports = _plotting_imports(tree)
        if not imports:
            continue
        funcs = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]
        ok = {id(f.body[-2]) for f in funcs if _is_delegate(f)}
        bad = [i.lineno for i in imports if id(i) not in ok]
        where = path.relative_to(ROOT)
        assert not bad, f"{where}: flexpkm.plotting imported outside a delegate, line(s) {bad}"
        out[_module_name(path)] = {
            i.module for i in imports if isinstance(i, ast.ImportFrom) and i.module
        }
    return out


def test_plotting_is_imported_only_by_one_line_delegates() -> None:
    assert _delegates()  # the results that plot delegate (smart link, control, beams, ...)


def test_import_linter_tolerates_exactly_the_delegates() -> None:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    contracts = config["tool"]["importlinter"]["contracts"]
    forbidden = next(c for c in contracts if c["type"] == "forbidden")
    listed = {tuple(s.replace(" ", "").split("->")) for s in forbidden["ignore_imports"]}
    actual = {(m, p) for m, ps in _delegates().items() for p in ps}
    assert listed == actual


def test_every_top_level_module_has_a_layer() -> None:
    """A new package must be placed in the layer list (import-linter only checks the
    layers it is given)."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    contracts = config["tool"]["importlinter"]["contracts"]
    layers = next(c for c in contracts if c["type"] == "layers")["layers"]
    named = {n.strip() for layer in layers for n in layer.replace(":", "|").split("|")}
    present = {
        p.stem if p.is_file() else p.name
        for p in SRC.iterdir()
        if (p.is_dir() and (p / "__init__.py").exists())
        or (p.suffix == ".py" and p.name != "__init__.py")
    }
    assert present == named
