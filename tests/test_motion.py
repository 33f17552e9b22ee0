"""Tests of zrm_pin.motion: plan() from two points to a checked trajectory."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import ChoiceError, PlanningError, TimingError, analytic
from zrm_pin.cases import paper_robot
from zrm_pin.kinematics import forward_kinematics, pose_constant
from zrm_pin.motion import plan


@pytest.fixture(scope="module")
def design():
    """The exact design's robot and parameters."""
    return paper_robot("exact")


def test_plan_hits_both_points_on_one_plane(design):
    """The planned motion starts and ends at the points and keeps lambda . q = b."""
    robot, p = design
    m = plan(robot, p, (0.5, 0.5), (0.55, 0.9), b=2.4)
    np.testing.assert_allclose(forward_kinematics(p, m.q[0]), (0.5, 0.5), atol=1e-12)
    np.testing.assert_allclose(forward_kinematics(p, m.q[-1]), (0.55, 0.9), atol=1e-12)
    assert np.abs(pose_constant(p, m.q) - 2.4).max() < 1e-12
    assert m.summary()["peak_base_moment"] < 1e-10


def test_sampled_torques_are_the_appendix_torques(design):
    """The torques plan() reports equal the corrected Appendix A dynamics at every sample."""
    robot, p = design
    m = plan(robot, p, (0.5, 0.5), (0.55, 0.9), timing="toppra")
    for k in range(0, len(m.t), 97):
        np.testing.assert_allclose(m.tau[k], analytic.inverse_dynamics(p, m.q[k], m.qd[k], m.qdd[k]), atol=1e-10)
    assert np.all(np.abs(m.tau).max(axis=0) <= m.tau_max * 1.005)
    assert m.trajectory.duration < 1.5


def test_plan_refuses_bad_requests(design):
    """Unknown timing, torque limits without TOPPRA and planes off range are clear errors."""
    robot, p = design
    with pytest.raises(ChoiceError, match="quintic, toppra"):
        plan(robot, p, (0.5, 0.5), (0.55, 0.9), timing="fast")
    with pytest.raises(TimingError, match="--timing toppra"):
        plan(robot, p, (0.5, 0.5), (0.55, 0.9), tau_max=(1, 1, 1))
    with pytest.raises(PlanningError, match="would work"):
        plan(robot, p, (0.5, 0.5), (0.55, 0.9), b=1.0)
