"""What the tests of zrm_pin.files share: the settings of their property tests and two checks."""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import settings

FAST = settings(max_examples=40, deadline=None, derandomize=True)


def names(folder: Path) -> list[str]:
    """Every entry of a folder, hidden ones included."""
    return sorted(os.listdir(folder))


def one_line(exc: BaseException) -> str:
    text = str(exc)
    assert "\n" not in text and text.strip() == text and text, text
    return text
