"""Tests of the zrm_pin.timing package: its exports and the layers it imports."""

from __future__ import annotations

import ast
from pathlib import Path

import zrm_pin.timing as timing

#: Every name callers use from zrm_pin.timing, with the report types.
PUBLIC = {
    "ConstAccelScaling", "DEFAULT_GRID_POINTS", "DENSE_CHECK_SAMPLES", "MAX_ATTEMPTS", "MatchedQuinticReport",
    "QUINTIC_FLOOR", "QuinticScaling", "TORQUE_TOLERANCE", "TimeOptimalAttempt", "TimeOptimalReport", "Trajectory",
    "UNBOUND_MARGIN", "matched_quintic", "max_limit_excess", "peak_torques", "quintic", "sampled_torques",
    "time_optimal",
}

#: What timing may import from zrm_pin at run time: the errors and the shared input checks, nothing above.
ALLOWED = {"zrm_pin.errors", "zrm_pin._checks"}


def _runtime_imports(path: Path) -> list[tuple[str, int]]:
    """Return the absolute module names ``path`` imports at run time (not under TYPE_CHECKING), with lines."""
    tree = ast.parse(path.read_text())
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skipped.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    names = []
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            names += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                names.append((node.module or "", node.lineno))
            else:
                base = "zrm_pin.timing" if node.level == 1 else "zrm_pin"
                names.append((f"{base}.{node.module}" if node.module else base, node.lineno))
    return names


def test_all_is_sorted_and_complete():
    """__all__ is sorted, names only what the package defines, and keeps every name callers use."""
    assert timing.__all__ == sorted(timing.__all__)
    assert all(hasattr(timing, name) for name in timing.__all__)
    assert set(timing.__all__) >= PUBLIC


def test_timing_imports_nothing_above_it():
    """No timing module imports planning, the arm or the model at run time; only the backend imports toppra."""
    for path in sorted(Path(timing.__file__).parent.glob("*.py")):
        for name, line in _runtime_imports(path):
            if name.startswith("zrm_pin.") and not name.startswith("zrm_pin.timing"):
                assert name in ALLOWED, f"{path.name}:{line} imports {name}"
            if name.startswith("toppra"):
                assert path.name == "_toppra_backend.py", f"{path.name}:{line} imports {name}"
