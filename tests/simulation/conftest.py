"""Fixtures shared by the simulation tests: the two designs and the paper's reactionless motion."""

from __future__ import annotations

import pytest

from zrm_pin import Arm, plan


@pytest.fixture(scope="module")
def exact():
    """Table I made exact."""
    return Arm.exact()


@pytest.fixture(scope="module")
def table():
    """Table I as printed."""
    return Arm.table_i()


@pytest.fixture(scope="module")
def paper(exact):
    """The exact design's reactionless motion from A to B on b = 2.4 rad (1.5 s)."""
    return plan(exact, (0.50, 0.50), (0.55, 0.90), b=2.4).trajectory
