"""Fixtures of the timing tests."""

from __future__ import annotations

import logging

import pytest


@pytest.fixture(autouse=True)
def _quiet_toppra():
    """Silence toppra's warnings during the tests."""
    logger = logging.getLogger("toppra")
    level = logger.level
    logger.setLevel(logging.ERROR)
    yield
    logger.setLevel(level)
