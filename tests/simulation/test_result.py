"""Tests of zrm_pin.simulation.result: the observation pass and the run's summary."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from zrm_pin import Arm, SimulationError
from zrm_pin.planning import LinePath
from zrm_pin.simulation import observe, simulate
from zrm_pin.simulation.result import GOAL_JOINT_TOLERANCE, GOAL_TIP_TOLERANCE
from zrm_pin.timing import quintic

from ..timing.support import assert_clean_error
from .support import Q_A, Q_GOAL, other_fold


@pytest.fixture(scope="module")
def arms():
    """The two designs, under limits that take Q_A and Q_GOAL."""
    return {"exact": other_fold(Arm.exact()), "table-i": other_fold(Arm.table_i())}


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
    """Every summary figure is the stated reduction of the run's arrays (uncapped: no saturation, no excess)."""
    res = simulate(arms["table-i"], quintic(LinePath(Q_A, Q_GOAL), 0.5))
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
    assert res.tau_max is None and s["torque_saturated"] is False and s["torque_excess"] is None
    assert res.torque_excess == 0.0
    np.testing.assert_array_equal(res.tau, res.tau_wanted)


def test_summary_states_the_goal_and_the_verdict(arms):
    """The goal figures are the stated reductions of the run, and the verdict's keys come with it."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.5)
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


def test_goal_reached_needs_both_the_tip_and_the_joints(arms):
    """A run reaches its goal only when the tip and every joint are within their tolerances, not one of them."""
    res = simulate(arms["exact"], quintic(LinePath(Q_A, Q_GOAL), 0.5))
    assert res.goal_reached
    tip_off = dataclasses.replace(res, goal_point=res.goal_point + [2 * GOAL_TIP_TOLERANCE, 0.0])
    joint_off = dataclasses.replace(res, q_goal=res.q_goal + [0.0, 0.0, 2 * GOAL_JOINT_TOLERANCE])
    assert tip_off.goal_joint_error <= GOAL_JOINT_TOLERANCE < joint_off.goal_joint_error
    assert joint_off.goal_tip_error <= GOAL_TIP_TOLERANCE < tip_off.goal_tip_error
    for run in (tip_off, joint_off):
        assert not run.goal_reached and run.summary()["goal_reached"] is False
        assert run.goal_text.startswith("missed the goal") and run.goal_text in run.warnings


#: Bad arguments of the observation pass: (class, what, the thetas or robot, words the message must hold).
BAD_OBSERVE = [
    ("wrong object", "robot 42", 42, np.zeros((4, 9)), ["robot"]),
    ("wrong shape", "motor angles for tree angles", None, np.zeros((4, 3)), ["thetas", "N x 9"]),
    ("wrong shape", "one state", None, np.zeros(9), ["thetas", "N x 9"]),
    ("wrong shape", "no state", None, np.zeros((0, 9)), ["thetas"]),
    ("complex", "complex angles", None, np.zeros((4, 9)) + 1j, ["thetas", "complex"]),
    ("NaN or infinite", "NaN angle", None, np.where(np.eye(4, 9) > 0, np.nan, 0.0), ["thetas[0, 0]"]),
    ("text or flag", "angles as text", None, "thetas", ["thetas"]),
]


@pytest.mark.parametrize(("kind", "what", "robot", "thetas", "words"), BAD_OBSERVE,
                         ids=[f"{k}: {w}" for k, w, *_ in BAD_OBSERVE])
def test_bad_observations_are_refused_in_one_line(arms, kind, what, robot, thetas, words):
    """observe refuses what is not a robot and angles that are not finite (N, 9) arrays, naming them."""
    with pytest.raises(SimulationError) as err:
        observe(arms["exact"].robot if robot is None else robot, thetas)
    assert_clean_error(err.value, *words)


def test_observe_takes_the_robot_itself_and_refuses_an_arm(arms):
    """observe takes the robot a public entry unwrapped; an arm is refused in one line that names its robot."""
    arm = arms["exact"]
    with pytest.raises(SimulationError) as err:
        observe(arm, np.zeros((4, 9)))
    assert_clean_error(err.value, "robot is a Arm", ".robot")
