"""Fixtures shared by the viewer and figure tests."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import load_robot

from .support import DURATION, Q_A, Q_B


@pytest.fixture(scope="module")
def robot():
    """The paper's arm (Table I), loaded once per test module."""
    return load_robot()


@pytest.fixture(scope="module")
def motion():
    """A 1.5 s straight move in joint space from q_A to q_B and a smooth base moment."""
    t = np.linspace(0.0, DURATION, 61)
    s = t / DURATION
    qs = Q_A + np.outer(s, Q_B - Q_A)
    moment = 0.02 * np.sin(2 * np.pi * s)
    return t, qs, moment
