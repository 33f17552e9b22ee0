"""Tests of zrm_pin.spatial.home: reaction-free lines from a home, the ball check and the home search."""

from __future__ import annotations

import numpy as np

from zrm_pin.spatial.home import RADIUS, SIGMA_FLOOR, ball_check, lines_from, sphere
from zrm_pin.spatial.kinematics import reaction_rows, tip


def test_sphere_directions_are_unit_and_spread():
    """The lattice's directions are unit vectors whose mean is near zero (spread over the whole sphere)."""
    d = sphere(64)
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    assert np.linalg.norm(d.mean(axis=0)) < 0.02


def test_lines_follow_the_line_and_stay_reaction_free(arm):
    """Every solved point is on its straight line (1e-12 m), and its joints moved only within the reaction-free
    set (C (q - home) = 0): qd3 = 0, h1.qd1 = 0, h2.qd2 = 0 along the whole line."""
    dirs = sphere(10)
    lines = lines_from(arm.design, arm.home.q, dirs, RADIUS, 10)
    assert lines.solved.all()
    p0 = tip(arm.design, arm.home.q)
    for k in range(11):
        assert np.abs(tip(arm.design, lines.q[k]) - (p0 + dirs * RADIUS * k / 10)).max() < 1e-12
    assert np.abs((lines.q - arm.home.q) @ reaction_rows(arm.design).T).max() < 1e-13


def test_the_default_home_reaches_every_direction(arm):
    """From the default home every sampled 0.1 m line is admissible, above the conditioning floor, solved to 1e-12 m."""
    c = arm.home.check
    assert c.ok and c.radius == RADIUS and c.square >= SIGMA_FLOOR and c.slack >= 0 and c.residual < 1e-12
    assert c.first_failure is None


def test_a_ball_too_large_says_where_it_fails(arm):
    """A radius the arm cannot reach fails, and its first failure names a direction and a distance."""
    c = ball_check(arm.design, arm.home.q, radius=0.4, directions=16, steps=20)
    assert not c.ok and c.admissible < c.directions
    assert c.first_failure is not None and "fails" in c.first_failure and " m from home" in c.first_failure


def test_a_home_search_without_candidates_says_so(arm):
    """With too few samples to keep any, the home search raises one line asking for more."""
    import pytest

    from zrm_pin.errors import PlanningError
    from zrm_pin.spatial.home import find_home

    with pytest.raises(PlanningError, match="give more samples"):
        find_home(arm.design, samples=0)
