"""The progress bars of zrm's long commands: a tqdm bar on stderr, drawn on a terminal or when asked.

:func:`progress_bar` counts the items done of a total (a sweep's designs, a robustness analysis's runs);
:func:`step_bar` advances one labelled step at a time (the sections of ``zrm reproduce``). Either is drawn
only when stderr is a terminal, unless it is forced on or off; a bar drawn off a terminal ends its line
when it closes (its frames end in a carriage return), so that what is printed next starts a line of its own.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import Any

__all__ = ["progress_bar", "step_bar"]


@contextlib.contextmanager
def _bar(desc: str, unit: str, total: int | None, enabled: bool | None) -> Iterator[Any]:
    """Yield a tqdm bar on stderr, drawn when ``enabled`` (None: when stderr is a terminal)."""
    from tqdm import tqdm

    terminal = sys.stderr.isatty() if hasattr(sys.stderr, "isatty") else False
    drawn = terminal if enabled is None else enabled
    try:
        with tqdm(total=total, desc=desc, unit=unit, disable=not drawn, leave=False) as bar:
            yield bar
    finally:
        if drawn and not terminal:  # frames end in a carriage return: end the line, so the next one is its own
            with contextlib.suppress(OSError, ValueError):
                sys.stderr.write("\n")
                sys.stderr.flush()


@contextlib.contextmanager
def progress_bar(desc: str, unit: str, enabled: bool | None = None) -> Iterator[Callable[[int, int], None]]:
    """Yield a ``progress(done, total)`` callback drawing a tqdm bar on stderr, only when stderr is a terminal.

    Args:
        desc: The bar's label.
        unit: What it counts (``"design"``).
        enabled: Force the bar on or off; None: on when stderr is a terminal.
    """
    with _bar(desc, unit, None, enabled) as bar:

        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        yield progress


@contextlib.contextmanager
def step_bar(desc: str, unit: str, total: int, enabled: bool | None = None) -> Iterator[Callable[[str], None]]:
    """Yield a ``step(label)`` callback that advances a tqdm bar on stderr by one step, showing ``label``.

    Args:
        desc: The bar's label.
        unit: What a step is (``"step"``).
        total: The steps.
        enabled: Force the bar on or off; None: on when stderr is a terminal.
    """
    with _bar(desc, unit, total, enabled) as bar:

        def step(label: str) -> None:
            bar.set_postfix_str(label)
            bar.update()

        yield step
