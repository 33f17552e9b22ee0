"""Execute the tutorial notebooks in place, so that the stored copies show their current outputs.

Run from the repository root (the kernel imports ``zrm_pin`` from the environment, e.g. ``PYTHONPATH=src``)::

    python notebooks/render.py                  # every notebooks/0*.ipynb, in order
    python notebooks/render.py notebooks/03_simulation.ipynb

Each notebook runs from top to bottom in a fresh ``python3`` kernel started in the notebooks folder (as nbmake runs
it), and is written back only when every cell ran without error: a failing notebook is reported and left as it was.
The per-cell timing metadata that Jupyter adds is dropped, so that a re-run changes only what the cells show.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

#: The folder of the tutorial notebooks.
HERE = Path(__file__).resolve().parent

#: Longest a single cell may run [s] (the slowest cell of the tutorials takes well under a minute).
CELL_TIMEOUT = 1200


def notebooks() -> list[Path]:
    """Return the tutorial notebooks, in their reading order."""
    return sorted(HERE.glob("[0-9][0-9]_*.ipynb"))


def execute(path: Path, timeout: int = CELL_TIMEOUT) -> nbformat.NotebookNode:
    """Run every code cell of a notebook in order in a new kernel, and return the executed notebook.

    Args:
        path: The notebook file.
        timeout: Longest a cell may run [s].

    Raises:
        CellExecutionError: A cell raised; the message names it.
    """
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
    return nb


def write(nb: nbformat.NotebookNode, path: Path) -> None:
    """Write a notebook all-or-nothing: to a temporary file in its folder, renamed over ``path``."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            nbformat.write(nb, f)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def main(argv: list[str] | None = None) -> int:
    """Execute the notebooks given (default: all of them) in place; return 1 if any failed, else 0."""
    parser = argparse.ArgumentParser(description="Execute the tutorial notebooks in place (stored outputs).")
    parser.add_argument("paths", nargs="*", type=Path, help="notebooks to run (default: every notebooks/0*.ipynb)")
    parser.add_argument("--timeout", type=int, default=CELL_TIMEOUT, help="longest a cell may run [s]")
    args = parser.parse_args(argv)
    failed = []
    for path in args.paths or notebooks():
        start = time.perf_counter()
        try:
            nb = execute(path, args.timeout)
        except CellExecutionError as exc:
            failed.append(path)
            print(f"{path}: FAILED, left unchanged\n{exc}", file=sys.stderr)
            continue
        write(nb, path)
        print(f"{path}: executed in {time.perf_counter() - start:.1f} s, "
              f"{path.stat().st_size / 1024:.0f} kB written")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
