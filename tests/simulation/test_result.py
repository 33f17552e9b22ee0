"""Tests of zrm_pin.simulation.result: the observation pass and the run's summary."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.planning import LinePath
from zrm_pin.simulation import observe, simulate
from zrm_pin.timing import quintic

Q_A = np.array([1.75, 2.95, 3.90])


@pytest.fixture(scope="module")
def arms():
    return {"exact": Arm.exact(), "table-i": Arm.table_i()}


@pytest.mark.parametrize("design", ["exact", "table-i"])
def test_observation_pass_equals_the_robot_methods(arms, design):
    """The simulation's vectorized closure gaps and tip equal Robot.closure_gaps and tree_end_effector per state."""
    robot = arms[design].robot
    rng = np.random.default_rng(3)
    n = 200
    th = rng.uniform(-3, 3, (n, 3)) @ robot.S.T + 1e-6 * rng.standard_normal((n, 9))  # slightly open closures
    gaps, tip = observe(robot, th)
    for k in range(n):
        assert gaps[k] == pytest.approx(robot.closure_gaps(th[k]).max(), abs=1e-15)
        np.testing.assert_allclose(tip[k], robot.tree_end_effector(th[k]), rtol=0, atol=1e-15)


def test_summary_figures_are_those_of_the_sampled_run(arms):
    """Every summary figure is the stated reduction of the run's arrays (uncapped: no saturation)."""
    res = simulate(arms["table-i"], quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 0.5))
    s = res.summary()
    np.testing.assert_array_equal(res.dynamic_wrench, res.wrench - res.static_wrench)
    assert s["duration"] == res.t[-1] - res.t[0]
    assert s["peak_base_moment"] == np.abs(res.wrench[:, 5]).max()
    assert s["peak_dynamic_base_moment"] == np.abs(res.dynamic_wrench[:, 5]).max()
    assert s["peak_dynamic_base_force"] == np.linalg.norm(res.dynamic_wrench[:, :2], axis=1).max()
    assert s["static_base_force"] == np.linalg.norm(res.static_wrench[0, :2])
    assert s["max_constraint_violation"] == res.closure_violation.max()
    assert s["max_tracking_error"] == np.abs(res.q - res.q_ref).max()
    assert s["peak_torque"] == np.abs(res.tau).max(axis=0).tolist()
    assert s["start_point"] == res.end_effector[0].tolist() and s["end_point"] == res.end_effector[-1].tolist()
    assert res.tau_max is None and s["torque_saturated"] is False and s["torque_excess"] == 0.0
    np.testing.assert_array_equal(res.tau, res.tau_wanted)


def test_summary_states_the_goal_and_the_verdict(arms):
    """The goal figures are the stated reductions of the run, and the verdict's keys come with it."""
    traj = quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 0.5)
    res = simulate(arms["table-i"], traj)
    s = res.summary()
    q_goal = traj.sample(np.array([traj.duration]))[0][0]
    np.testing.assert_array_equal(res.q_goal, q_goal)
    np.testing.assert_allclose(res.goal_point, arms["table-i"].robot.end_effector(q_goal), rtol=0, atol=0)
    assert s["goal_point"] == res.goal_point.tolist()
    assert s["goal_tip_error"] == np.hypot(*(res.end_effector[-1] - res.goal_point))
    assert s["goal_joint_error"] == np.abs(res.q[-1] - q_goal).max()
    assert s["goal_reached"] is (s["goal_tip_error"] <= s["goal_tip_tolerance"]
                                 and s["goal_joint_error"] <= s["goal_joint_tolerance"])
    assert s["reactionless"] is res.reaction.reactionless is False  # off the plane, on Table I
    assert s["reactionless_reasons"] == [r._asdict() for r in res.reaction.reasons]
    assert s["reaction_causes"]["tracking_error"] == s["max_tracking_error"]
    assert s["reaction_causes"]["dynamic_moment"] == s["peak_dynamic_base_moment"]
