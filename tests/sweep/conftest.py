"""Fixtures shared by the sweep-space tests: the four-variable space around Table I."""

from __future__ import annotations

import pytest

from zrm_pin.sweep.space import Space, load_space

from .support import FOUR_VARIABLES, write_space


@pytest.fixture()
def space(tmp_path) -> Space:
    return load_space(write_space(tmp_path, FOUR_VARIABLES))
