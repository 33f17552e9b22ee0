"""The tutorial notebooks are stored executed, and notebooks/render.py executes a notebook in place."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("render", ROOT / "notebooks" / "render.py")
assert _spec is not None and _spec.loader is not None
render = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(render)


@pytest.mark.parametrize("path", render.notebooks(), ids=lambda p: p.name)
def test_notebook_is_stored_executed(path: Path) -> None:
    """Every code cell of a stored notebook ran, in order, in one run, without error, and shows an output."""
    nb = nbformat.read(path, as_version=4)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    assert code, f"{path.name} has no code cell"
    counts = [cell.execution_count for cell in code]
    assert counts == list(range(1, len(code) + 1)), (
        f"{path.name} is not stored as one run from the top (execution counts {counts}); "
        "run python notebooks/render.py")
    errors = [o for cell in code for o in cell.outputs if o.output_type == "error"]
    assert not errors, f"{path.name} is stored with an error output"
    assert code[-1].outputs, f"{path.name}: its last cell (the checks) is stored without its output"


def test_the_ten_tutorials_are_rendered() -> None:
    """The render script finds the ten tutorial notebooks, in their reading order."""
    names = [p.name for p in render.notebooks()]
    assert len(names) == 10 and names == sorted(names) and names[0].startswith("01_") and names[-1].startswith("10_")


def _notebook(tmp_path: Path, *sources: str) -> Path:
    path = tmp_path / "01_tiny.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources]), path)
    return path


def test_render_executes_in_place(tmp_path: Path) -> None:
    """render.main runs every cell of a notebook in order and writes its outputs back into the file."""
    path = _notebook(tmp_path, "x = 6 * 7", "print(x)")
    assert render.main([str(path)]) == 0
    nb = nbformat.read(path, as_version=4)
    assert [c.execution_count for c in nb.cells] == [1, 2]
    assert nb.cells[1].outputs[0].text == "42\n"
    assert all("execution" not in c.metadata for c in nb.cells)


def test_render_leaves_a_failing_notebook_unchanged(tmp_path: Path) -> None:
    """A notebook whose cell raises is reported (exit status 1) and its file is not rewritten."""
    path = _notebook(tmp_path, "print('first')", "raise ValueError('broken cell')")
    before = path.read_bytes()
    assert render.main([str(path)]) == 1
    assert path.read_bytes() == before
    assert not list(tmp_path.glob(".*.tmp"))
