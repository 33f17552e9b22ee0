"""Tests of zrm_pin.motion: plan() from two points to a checked trajectory."""

from __future__ import annotations

import re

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


def test_toppra_plan_with_batched_dynamics_is_the_per_state_plan_bit_for_bit(design, monkeypatch):
    """The time-optimal plan, whose timing evaluates the dynamics a grid at a time, has the very duration,
    samples, torques and wrenches of the same plan with the dynamics called one state at a time."""
    from zrm_pin import motion
    from zrm_pin.model.robot import Robot

    fast = plan(design, (0.5, 0.5), (0.55, 0.9), timing="toppra", tau_max=(0.5, 0.2, 0.3))
    monkeypatch.setattr(motion, "_batched", lambda robot: robot.inverse_dynamics)
    monkeypatch.setattr(Robot, "inverse_dynamics_rows", lambda self, q, qd, qdd: np.array(
        [self.inverse_dynamics(*s) for s in zip(q, qd, qdd, strict=True)]))
    slow = plan(design, (0.5, 0.5), (0.55, 0.9), timing="toppra", tau_max=(0.5, 0.2, 0.3))
    assert fast.trajectory.duration == slow.trajectory.duration
    for name in ("t", "q", "qd", "qdd", "tau", "wrench"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name)), name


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
    """A plan's summary keeps the figures it had and adds the verdict (its static moment from the robot), the method
    and path, and the base moment's momentum and gravity parts."""
    arm = Arm.table_i()
    m = plan(arm, (0.5, 0.5), (0.55, 0.9))
    s = m.summary()
    old = {"b", "reason", "q_start", "q_goal", "timing", "duration", "peak_torque", "peak_base_moment", "tau_max",
           "samples"}
    assert old | {"reactionless", "reactionless_tolerance", "reactionless_rounding_floor", "reactionless_reasons",
                  "reaction_causes", "method", "path",
                  "peak_momentum_moment", "peak_gravity_moment"} == set(s)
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


# -- reaction null-space planning (method "rns") ------------------------------------------------------------------

POINT_A, POINT_B = (0.50, 0.50), (0.55, 0.90)


@pytest.fixture(scope="module")
def table_i_space():
    """Table I as printed, gravity off."""
    return Arm.table_i().without_gravity()


@pytest.fixture(scope="module")
def loaded_space():
    """The exact design carrying 0.5 kg not re-balanced, gravity off."""
    from zrm_pin import Payload

    return Arm.exact().with_payload(Payload(0.5)).without_gravity()


@pytest.mark.parametrize("which", ["table_i_space", "loaded_space"])
@pytest.mark.parametrize("timing", ["quintic", "toppra"])
def test_rns_cartesian_line_puts_no_moment_on_the_base_where_the_plane_does(which, timing, request):
    """On an arm that is not decoupled the plane's Cartesian line loads the base, the rns line (quintic or TOPPRA)
    keeps the peak base moment below 1e-9 N m, and its tip still runs from A to B on the straight line."""
    arm = request.getfixturevalue(which)
    plane = plan(arm, POINT_A, POINT_B, path="cartesian", timing=timing)
    rns = plan(arm, POINT_A, POINT_B, method="rns", timing=timing)
    s_plane, s_rns = plane.summary(), rns.summary()
    assert s_plane["peak_base_moment"] > 1e-6 and s_plane["reactionless"] is False
    assert s_rns["peak_base_moment"] <= 1e-9 and s_rns["reactionless"] is True
    assert (s_rns["method"], s_rns["path"]) == ("rns", "cartesian")
    tip = forward_kinematics(arm, rns.q)
    d = np.subtract(POINT_B, POINT_A)
    along = (tip - POINT_A) @ d / (d @ d)
    np.testing.assert_allclose(tip, np.add(POINT_A, along[:, None] * d), atol=1e-9)
    np.testing.assert_allclose(tip[[0, -1]], [POINT_A, POINT_B], atol=1e-9)
    k = np.array([arm.robot.momentum_row(q) for q in rns.q[::50]])
    assert np.abs(np.sum(k * rns.qd[::50], axis=1)).max() < 1e-12 * max(1.0, np.abs(rns.qd).max())
    if timing == "toppra":
        assert np.all(np.abs(rns.tau) <= rns.tau_max * (1 + 1e-3))


def test_rns_moment_recomputed_from_appendix_a_is_zero(loaded_space):
    """The base moment of the rns plan, -1^T (H qdd + V) from Appendix A with the payload, is at rounding level along
    the samples, where the same formula gives the plane plan's (non-zero) Pinocchio moment."""
    arm = loaded_space
    p, payload = arm.params, arm.payload

    def appendix_moment(m):
        return np.array([-analytic.inverse_dynamics(p, q, qd, qdd, payload).sum()
                         for q, qd, qdd in zip(m.q[::10], m.qd[::10], m.qdd[::10], strict=True)])

    rns = plan(arm, POINT_A, POINT_B, method="rns")
    plane = plan(arm, POINT_A, POINT_B, path="cartesian")
    assert np.abs(appendix_moment(rns)).max() < 1e-9
    np.testing.assert_allclose(appendix_moment(plane), plane.wrench[::10, 5], atol=1e-9)
    assert np.abs(plane.wrench[:, 5]).max() > 1e-3


def test_rns_and_the_plane_cartesian_line_agree_on_the_exact_design():
    """On the exact design the rns tip line and the plane's Cartesian line (IK continuation) agree to 1e-8 rad and
    the rns line stays on the plane."""
    arm = Arm.exact().without_gravity()
    rns = plan(arm, POINT_A, POINT_B, method="rns", b=2.4)
    on_plane = plan(arm, POINT_A, POINT_B, method="plane", path="cartesian", b=2.4)
    np.testing.assert_array_equal(rns.t, on_plane.t)
    assert np.abs(rns.q - on_plane.q).max() < 1e-8
    assert np.abs(pose_constant(arm, rns.q) - 2.4).max() < 1e-9


def test_summary_splits_the_moment_into_momentum_and_gravity_parts():
    """With gravity, peak_momentum_moment and peak_gravity_moment are the peaks of -dL/dt and of the static moment,
    and together they bound the peak base moment."""
    arm = Arm.exact()
    from zrm_pin import Payload

    m = plan(arm.with_payload(Payload(0.5)), POINT_A, POINT_B, method="rns")
    s = m.summary()
    gravity = m.static_wrench[:, 5]
    assert s["peak_gravity_moment"] == np.abs(gravity).max() > 1e-2
    assert s["peak_momentum_moment"] == np.abs(m.wrench[:, 5] - gravity).max() < 1e-9
    assert s["peak_base_moment"] <= s["peak_momentum_moment"] + s["peak_gravity_moment"] + 1e-15
    assert s["reactionless"] is False


def test_rns_refuses_a_joint_path_and_a_plane_method_refuses_q_start():
    """rns has no joint path and the plane method takes no q_start: each refused in one line saying what to give."""
    arm = Arm.exact()
    with pytest.raises(PlanningError, match="path 'cartesian'") as err:
        plan(arm, POINT_A, POINT_B, method="rns", path="joint")
    assert "\n" not in str(err.value)
    with pytest.raises(PlanningError, match="q_start applies to method 'rns'"):
        plan(arm, POINT_A, POINT_B, q_start=(1.0, 2.0, 3.0))
    with pytest.raises(ChoiceError):
        plan(arm, POINT_A, POINT_B, method="nullspace")


def test_rns_start_configuration_must_reach_the_start(table_i_space):
    """A q_start whose tip is not the start point is refused in one line naming both points and the miss."""
    arm = table_i_space
    q0 = plan(arm, POINT_A, POINT_B, method="rns").q_start
    with pytest.raises(PlanningError, match=r"reaches \(0\.5000, 0\.5000\) m, 0\.01 m from the start point "
                       r"\(0\.5100, 0\.5000\) m") as err:
        plan(arm, (0.51, 0.50), POINT_B, method="rns", q_start=q0)
    assert "\n" not in str(err.value)
    ok = plan(arm, POINT_A, POINT_B, method="rns", q_start=q0)
    np.testing.assert_allclose(ok.q[0], q0, atol=1e-12)


def test_csv_headers_state_their_units_and_the_columns_are_the_samples(design):
    """Every header of Motion.csv() is ``name [unit]`` with the SI unit of its quantity, and each column read back
    by its name is the motion's samples (angles in rad, rates in rad/s, torques and moments in N m)."""
    m = plan(design, (0.5, 0.5), (0.55, 0.9), b=2.4)
    lines = m.csv().splitlines()
    heads = lines[0].split(",")
    parsed = [re.fullmatch(r"([a-z_0-9]+) \[([^\]]+)\]", h) for h in heads]
    assert all(parsed), heads
    names = [p.group(1) for p in parsed]
    units = dict(p.groups() for p in parsed)
    expected = {"t": "s", "q": "rad", "qd": "rad/s", "qdd": "rad/s^2", "tau": "N m", "f": "N", "n": "N m"}
    for name, unit in units.items():
        assert unit == expected[name.rstrip("123xyz")], (name, unit)
    data = np.loadtxt(lines[1:], delimiter=",")
    column = {name: data[:, i] for i, name in enumerate(names)}
    np.testing.assert_allclose(column["t"], m.t, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(column["q2"], m.q[:, 1], rtol=1e-11)
    np.testing.assert_allclose(column["tau3"], m.tau[:, 2], rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(column["fy"], m.wrench[:, 1], rtol=1e-11, atol=1e-15)
