"""Tests of zrm_pin.multibody.timing: TOPPRA on a path given by its coefficients, any number of joints."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin.errors import TimingError
from zrm_pin.multibody.timing import GridLimits, limit_use, path_motion, time_optimal_grid
from zrm_pin.timing import ConstAccelScaling


def _double_integrator(s: np.ndarray, joints: int = 2, rate: float = 1.0) -> GridLimits:
    """``tau = u`` on each joint (a unit inertia moved along ``q = s``), ``dq/ds = rate``."""
    n = s.size
    return GridLimits(s, np.ones((n, joints)), np.zeros((n, joints)), np.zeros((n, joints)),
                      np.full((n, joints), rate))


def _check_points(grid: np.ndarray) -> np.ndarray:
    return np.unique(np.concatenate([np.linspace(grid[i], grid[i + 1], 6)[:-1] for i in range(grid.size - 1)]
                                    + [[1.0]]))


@pytest.mark.parametrize("effort", [1.0, 4.0, 1e8])
def test_a_double_integrator_is_timed_bang_bang_at_any_size_of_limit(effort):
    """A unit inertia under |tau| <= E crosses the unit path in 2 / sqrt(E) (bang-bang; 1e-3 relative on 101 grid
    points), the effort limit held at every check point, for E from 1 to 1e8 (past toppra's own speed cap)."""
    grid = np.linspace(0.0, 1.0, 101)
    check = _check_points(grid)
    timed = time_optimal_grid(grid, _double_integrator(grid), _double_integrator(check), np.full(2, effort), None)
    duration = path_motion(grid, timed.sd, np.array([1.0]))[2][0]
    assert duration == pytest.approx(2.0 / math.sqrt(effort), rel=1e-3)
    assert timed.effort_use is not None and 0.99 <= timed.effort_use <= 1.0
    assert duration == pytest.approx(ConstAccelScaling(grid, timed.sd).duration, rel=1e-12)


def test_a_velocity_limit_caps_the_path_speed():
    """With |qd| <= V on joints of rate 2 per unit s and a loose effort limit, the path speed never passes V / 2,
    the limit is reached, and the line takes at least 2 / V."""
    grid = np.linspace(0.0, 1.0, 101)
    check = _check_points(grid)
    timed = time_optimal_grid(grid, _double_integrator(grid, rate=2.0), _double_integrator(check, rate=2.0),
                              np.full(2, 100.0), np.full(2, 3.0))
    x, _, t = path_motion(grid, timed.sd, check)
    assert np.sqrt(x).max() <= 1.5 * (1 + 1e-12) and timed.velocity_use == pytest.approx(1.0, abs=1e-6)
    assert t[-1] >= 2.0 / 3.0


def test_path_motion_agrees_with_the_constant_acceleration_scaling():
    """The path speed, acceleration and time at path parameters are those of ConstAccelScaling at that time."""
    grid = np.linspace(0.0, 1.0, 11)
    sd = np.r_[0.0, np.linspace(0.5, 2.0, 9), 0.0]
    s = np.linspace(0.0, 1.0, 57)
    x, u, t = path_motion(grid, sd, s)
    s2, sd2, _ = ConstAccelScaling(grid, sd).evaluate(t)
    np.testing.assert_allclose(s2, s, atol=1e-12)
    np.testing.assert_allclose(sd2, np.sqrt(x), atol=1e-9)
    e, v = limit_use(_double_integrator(s), grid, sd, np.ones(2), np.ones(2))
    assert e == pytest.approx(np.abs(u).max()) and v == pytest.approx(np.sqrt(x).max())


def test_impossible_timings_are_refused_with_the_reason():
    """No limit at all, and an effort limit below what holds the arm still, are refused in one line saying so."""
    grid = np.linspace(0.0, 1.0, 11)
    coef = _double_integrator(grid)
    with pytest.raises(TimingError, match="no velocity or effort limit"):
        time_optimal_grid(grid, coef, coef, None, None)
    held = GridLimits(grid, coef.a, coef.b, np.full((11, 2), 2.0), coef.rates)
    with pytest.raises(TimingError, match=r"joint b needs 2 \(N m or N\) to hold the arm still at s = 0\.0000"):
        time_optimal_grid(grid, held, held, np.full(2, 1.0), None, ["b", "a"])
