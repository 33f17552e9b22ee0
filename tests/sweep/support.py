"""A space file shared by the sweep-space tests, and how they write one."""

from __future__ import annotations

import os

FOUR_VARIABLES = """
[vary]                  # name = [low, high]; names as in a parameter file
l1 = [0.40, 0.60]       # lengths tied to l1 by a parallelogram follow it
l5 = [0.36, 0.56]
l9 = [0.25, 0.40]
m9 = [0.15, 0.40]       # m1..m9, I1..I9, l1..l9, payload
"""


def write_space(folder, text: str, name: str = "space.toml") -> str:
    """Write ``text`` as the space file ``name`` in ``folder``; return its path."""
    path = os.path.join(folder, name)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return path
