"""Fixtures shared by the viewer and figure tests."""

from __future__ import annotations

import pytest

from zrm_pin import load_robot


@pytest.fixture(scope="module")
def robot():
    """The paper's arm (Table I), loaded once per test module."""
    return load_robot()
