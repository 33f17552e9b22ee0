"""Fixtures shared by the simulation tests: the two designs, the paper's reactionless motion, and the exact design
in space with its reactionless case (the feedback-law tests)."""

from __future__ import annotations

import pytest

from zrm_pin import Arm, plan
from zrm_pin.cases import build_case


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


@pytest.fixture(scope="module")
def space():
    """The exact design without gravity."""
    return Arm.exact().without_gravity()


@pytest.fixture(scope="module")
def reference(space):
    """The reactionless motion from A = (0.50, 0.50) to B = (0.55, 0.90)."""
    return build_case("reactionless", space).trajectory
