"""The layout docs/architecture.md states: module and function sizes, and the layers' import direction."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "zrm_pin"

#: The planar arm's layers, which the general multibody layer stands below.
PLANAR = ("arm", "model", "planning", "simulation", "show", "cli", "report", "bench", "sweep", "motion",
          "reaction", "cases", "robustness", "crosscheck", "limits")


def _modules() -> list[Path]:
    return sorted(SRC.rglob("*.py"))


def _imports(path: Path) -> set[str]:
    """The zrm_pin modules a file imports (relative imports resolved), at any depth of the file."""
    package = path.relative_to(SRC.parent).with_suffix("").parts[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = list(package[: len(package) - node.level + 1]) if node.level else []
            name = ".".join(base + ([node.module] if node.module else []))
            out |= {name} | {f"{name}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return {n for n in out if n.startswith("zrm_pin")}


def test_no_module_is_over_500_lines():
    """Every source module holds at most 500 lines."""
    long = {str(p.relative_to(SRC)): n for p in _modules() if (n := p.read_text().count("\n")) > 500}
    assert not long


def test_no_function_is_over_100_lines():
    """Every function and method, docstring included, holds at most 100 lines."""
    long = {}
    for p in _modules():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.end_lineno is not None:
                size = node.end_lineno - node.lineno + 1
                if size > 100:
                    long[f"{p.relative_to(SRC)}:{node.name}"] = size
    assert not long


def test_the_multibody_layer_imports_nothing_of_the_planar_arm():
    """multibody/ stands below the planar arm: none of its modules imports a planar layer."""
    found = {}
    for p in sorted((SRC / "multibody").rglob("*.py")):
        bad = {n for n in _imports(p) if n.split(".")[1] in PLANAR}
        if bad:
            found[p.name] = sorted(bad)
    assert not found


def test_the_import_resolver_sees_a_planar_import():
    """The check above can fail: the resolver finds a relative import of the arm written in a package module."""
    probe = SRC / "multibody" / "body.py"
    assert "zrm_pin.errors" in _imports(probe)
    assert {n.split(".")[1] for n in _imports(SRC / "motion.py")} & set(PLANAR)
