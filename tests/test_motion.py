"""Tests of zrm_pin.motion: plan() from two points to a checked trajectory."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm, ChoiceError, PlanningError, TimingError
from zrm_pin.model import analytic
from zrm_pin.motion import plan
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant


@pytest.fixture(scope="module")
def design():
    """The exact design."""
    return Arm.exact()


def test_plan_hits_both_points_on_one_plane(design):
    """The planned motion starts and ends at the points and keeps lambda . q = b."""
    arm = design
    m = plan(arm, (0.5, 0.5), (0.55, 0.9), b=2.4)
    np.testing.assert_allclose(forward_kinematics(arm, m.q[0]), (0.5, 0.5), atol=1e-12)
    np.testing.assert_allclose(forward_kinematics(arm, m.q[-1]), (0.55, 0.9), atol=1e-12)
    assert np.abs(pose_constant(arm, m.q) - 2.4).max() < 1e-12
    assert m.summary()["peak_base_moment"] < 1e-10


def test_sampled_torques_are_the_appendix_torques(design):
    """The torques plan() reports equal the corrected Appendix A dynamics at every sample."""
    arm = design
    p = arm.params
    m = plan(arm, (0.5, 0.5), (0.55, 0.9), timing="toppra")
    for k in range(0, len(m.t), 97):
        np.testing.assert_allclose(m.tau[k], analytic.inverse_dynamics(p, m.q[k], m.qd[k], m.qdd[k]), atol=1e-10)
    assert np.all(np.abs(m.tau).max(axis=0) <= m.tau_max * 1.005)
    assert m.trajectory.duration < 1.5


def test_plan_refuses_bad_requests(design):
    """Unknown timing, torque limits without TOPPRA and planes off range are clear errors."""
    arm = design
    with pytest.raises(ChoiceError, match="quintic, toppra"):
        plan(arm, (0.5, 0.5), (0.55, 0.9), timing="fast")
    with pytest.raises(TimingError, match="--timing toppra"):
        plan(arm, (0.5, 0.5), (0.55, 0.9), tau_max=(1, 1, 1))
    with pytest.raises(PlanningError, match="would work"):
        plan(arm, (0.5, 0.5), (0.55, 0.9), b=1.0)


def test_plan_takes_an_arm():
    """plan() refuses anything but an Arm with one line saying what to give."""
    with pytest.raises(PlanningError, match="Arm.exact"):
        plan(Arm.exact().params, (0.5, 0.5), (0.55, 0.9))  # type: ignore[arg-type]


def test_plan_summary_keeps_its_keys_and_adds_the_verdict():
    """A plan's summary keeps the figures it had and adds the verdict, its static moment from the robot."""
    arm = Arm.table_i()
    m = plan(arm, (0.5, 0.5), (0.55, 0.9))
    s = m.summary()
    old = {"b", "reason", "q_start", "q_goal", "timing", "duration", "peak_torque", "peak_base_moment", "tau_max",
           "samples"}
    assert old | {"reactionless", "reactionless_tolerance", "reactionless_reasons", "reaction_causes"} == set(s)
    S = arm.robot.S
    wrench, static = arm.robot.tree_wrenches(m.q @ S.T, m.qd @ S.T, m.qdd @ S.T)
    np.testing.assert_array_equal(m.wrench, wrench)
    np.testing.assert_array_equal(m.static_wrench, static)
    assert s["reaction_causes"]["gravity_moment"] == np.abs(static[:, 5]).max()
    assert s["reactionless"] is False and m.warnings == (m.reaction.text,)


def test_bad_durations_are_shown_as_plain_numbers(design):
    """A bad numpy duration is named by its value in seconds, not by a Python repr."""
    with pytest.raises(TimingError, match=r"duration = -1 s must be") as err:
        plan(design, (0.5, 0.5), (0.55, 0.9), duration=np.float64(-1.0))
    assert "np." not in str(err.value)


def test_summary_peaks_are_the_peaks_of_the_samples():
    """The summary's peak base moment is the largest |n_z| over the samples, and equals the largest |tau1 + tau2 +
    tau3| (the motors, all on the base axis, are the only moment about O); the peak torques are the per-motor
    maxima; the duration and sample count are the trajectory's."""
    m = plan(Arm.table_i(), (0.5, 0.5), (0.55, 0.9))  # Table I as printed: a small moment that varies
    s = m.summary()
    motors = np.abs(m.tau.sum(axis=1))
    assert s["peak_base_moment"] == np.abs(m.wrench[:, 5]).max()
    assert s["peak_base_moment"] == pytest.approx(motors.max(), abs=1e-13)
    assert s["peak_base_moment"] > 1.5 * motors.mean()  # the peak, not a mean, is what would be read
    assert s["peak_torque"] == [float(np.abs(m.tau[:, j]).max()) for j in range(3)]
    assert s["duration"] == m.trajectory.duration and s["samples"] == len(m.t) == len(m.q)
    assert m.t[0] == 0.0 and m.t[-1] == pytest.approx(m.trajectory.duration, abs=1e-12)
