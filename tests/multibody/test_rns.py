"""Tests of zrm_pin.multibody.rns: reaction-free straight tip lines of any arm from its URDF."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from zrm_pin import Arm
from zrm_pin.errors import PlanningError
from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.rns import plan_line, tip_line

from ._line_support import PANDA, Q0, TCP, line_goal

ZRM = "urdf/zrm.urdf"


@pytest.fixture(scope="module")
def floating_plans(floating):
    return {m: plan_line(floating, Q0, line_goal(floating), TCP, method=m) for m in ("rns", "min-norm")}


@pytest.fixture(scope="module")
def fixed_plans(fixed):
    return {m: plan_line(fixed, Q0, line_goal(fixed), TCP, method=m) for m in ("rns", "min-norm")}


def _attitude_from_samples(body: Multibody, plan) -> np.ndarray:
    """The base's rotation vector at each sample, from the base angular velocity of the centroidal map alone,
    composed sample to sample (midpoint rates)."""
    omega = np.array([body.base_velocity(q, v)[3:] for q, v in zip(plan.q, plan.vm, strict=True)])
    R = np.eye(3)
    out = [np.zeros(3)]
    for k in range(1, len(plan.t)):
        R = R @ pin.exp3(0.5 * (omega[k - 1] + omega[k]) * (plan.t[k] - plan.t[k - 1]))
        out.append(pin.log3(R))
    return np.array(out)


def test_rns_keeps_a_floating_panda_still_and_min_norm_turns_it(floating, floating_plans):
    """On a 100 kg free base the RNS line keeps the attitude within 1e-9 rad (integrated here from the plan's
    joint motion) and the tip within 1e-6 m of the line; min-norm on the same line turns the base far more."""
    rns, mn = floating_plans["rns"].summary(), floating_plans["min-norm"].summary()
    assert rns["base_attitude_peak"] <= 1e-9 and rns["reactionless"] is True
    assert np.abs(_attitude_from_samples(floating, floating_plans["rns"])).max() <= 1e-9
    assert rns["tip_line_error"] <= 1e-6 and rns["goal_tip_error"] <= 1e-6
    assert mn["tip_line_error"] <= 1e-6
    here = np.linalg.norm(_attitude_from_samples(floating, floating_plans["min-norm"]), axis=1)
    assert mn["base_attitude_peak"] > 1e-3 and mn["reactionless"] is False
    assert abs(here.max() - mn["base_attitude_peak"]) <= 1e-3 * mn["base_attitude_peak"]
    assert "--method rns" in mn["reason"]


def test_the_floating_systems_centre_of_mass_stays_put(floating, floating_plans):
    """Along both lines the system CM (arm and base, base pose as the plan integrated it) moves less than 1e-9 m:
    the base translates as the momentum makes it."""
    for plan in floating_plans.values():
        cm = np.array([pin.centerOfMass(floating.model, floating.data, q) for q in plan.q])
        assert np.abs(cm - cm[0]).max() <= 1e-9
        assert np.linalg.norm(plan.base_position[-1]) > 1e-4  # the base did move


def test_rns_puts_no_moment_on_a_fixed_base_and_min_norm_does(fixed, fixed_plans):
    """On a held base the RNS line keeps the arm's angular momentum about the base origin at zero (centroidal
    momentum moved to the origin, at every sample) and the motion's base moment below 1e-9 N m; min-norm's moment
    is over 1 N m; both keep the tip within 1e-6 m of the line."""
    rns = fixed_plans["rns"]
    for q, vm in zip(rns.q, rns.vm, strict=True):
        v = np.r_[np.zeros(6), vm]
        h = pin.computeCentroidalMomentum(fixed.model, fixed.data, q, v)
        c = pin.centerOfMass(fixed.model, fixed.data, q)
        assert np.linalg.norm(h.angular + np.cross(c, h.linear)) <= 1e-12
    s, mn = rns.summary(), fixed_plans["min-norm"].summary()
    assert s["peak_base_moment"] <= 1e-9 and s["reactionless"] is True
    assert mn["peak_base_moment"] > 1.0 and mn["reactionless"] is False
    assert s["tip_line_error"] <= 1e-6 and mn["tip_line_error"] <= 1e-6
    assert s["peak_gravity_moment"] > 1.0 and "weight" in s["reason"]  # gravity on: the static moment is said


def test_toppra_keeps_the_urdf_limits_on_the_timed_samples(fixed, fixed_plans):
    """The TOPPRA-timed line keeps every moving joint within its URDF velocity and effort limits on the samples
    (torques recomputed here by RNEA), and one of them binds (the timing is time-optimal)."""
    model = fixed.model
    vel = np.array([model.velocityLimit[model.joints[model.getJointId(n)].idx_v] for n in PANDA])
    eff = np.array([model.effortLimit[model.joints[model.getJointId(n)].idx_v] for n in PANDA])
    for plan in fixed_plans.values():
        tau = np.array([pin.rnea(model, fixed.data, q, np.r_[np.zeros(6), v], np.r_[np.zeros(6), a])[6:]
                        for q, v, a in zip(plan.q, plan.vm, plan.am, strict=True)])
        np.testing.assert_allclose(tau, plan.tau, atol=1e-9 * np.abs(tau).max())
        use = max(float(np.max(np.abs(plan.vm) / vel)), float(np.max(np.abs(tau) / eff)))
        assert 0.99 <= use <= 1.0 + 1e-9


def test_the_path_rates_are_the_derivatives_of_the_path(fixed):
    """``dqm/ds`` is the derivative of the integrated ``qm(s)`` and ``d2qm/ds2`` that of ``dqm/ds`` (central
    differences), and the quintic's samples obey ``qd = dq/dt``."""
    line = tip_line(fixed, Q0, line_goal(fixed), TCP)
    h = 1e-4
    for s in (0.1, 0.5, 0.9):
        p = line.point(s)
        np.testing.assert_allclose((line.state(s + h) - line.state(s - h)) / (2 * h), p.f, atol=1e-7)
        np.testing.assert_allclose((line.point(s + h).f - line.point(s - h).f) / (2 * h), p.df, atol=1e-5)
    plan = plan_line(fixed, Q0, line_goal(fixed), TCP, duration=1.0)
    dt = np.diff(plan.t)
    np.testing.assert_allclose(np.diff(plan.qm, axis=0) / dt[:, None], 0.5 * (plan.vm[1:] + plan.vm[:-1]),
                               atol=1e-4)


def test_the_floating_attitude_depends_on_the_path_not_its_timing(floating, floating_plans):
    """min-norm's final base rotation is the same timed by TOPPRA, or by quintics of 1 s and 2 s (to 1e-9 rad)."""
    ref = np.array(floating_plans["min-norm"].summary()["base_rotation_final"])
    for T in (1.0, 2.0):
        s = plan_line(floating, Q0, line_goal(floating), TCP, method="min-norm", duration=T).summary()
        np.testing.assert_allclose(s["base_rotation_final"], ref, atol=1e-9)
        assert s["duration"] == T and s["timing"] == "quintic"


def test_the_planar_arm_through_its_urdf_follows_the_planar_rns_path():
    """urdf/zrm.urdf with j1, j2, j3 (a closed chain; 1 moment row and 2 tip rows of rank out of 6): the joint path
    of the tip line equals the planar RNS path of Table I to 1e-8 rad, and the moments of a quintic on it equal the
    planar plan's (gravity along -y) to 1e-9 relative; a goal off the arm's plane is refused at the start."""
    from zrm_pin.motion import plan
    from zrm_pin.planning.reach import endpoints
    from zrm_pin.planning.rns import rns_cartesian_line

    a, b = (0.5, 0.5), (0.55, 0.9)
    arm = Arm.table_i()
    q0 = endpoints(arm, a, b, 2.4).q_start
    body = Multibody.from_urdf(ZRM, joints=["j1", "j2", "j3"], gravity=False)
    line = tip_line(body, q0, [b[0], b[1], 0.0], "link9", offset=(-0.3, 0.0, 0.0))
    assert (line.rank, line.rows) == (3, 6)
    with pytest.raises(PlanningError, match=r"a direction the point cannot move in .* at s = 0\.0000"):
        tip_line(body, q0, [b[0], b[1], 0.1], "link9", offset=(-0.3, 0.0, 0.0))  # off the arm's plane
    s = np.linspace(0.0, 1.0, 21)
    planar = rns_cartesian_line(arm.without_gravity(), q0, b)(s, 0)
    assert np.abs(np.array([line.state(x) for x in s]) - planar).max() <= 1e-8
    weighed = plan_line(Multibody.from_urdf(ZRM, joints=["j1", "j2", "j3"]), q0, [b[0], b[1], 0.0], "link9",
                        offset=(-0.3, 0.0, 0.0), duration=1.5)
    ours, theirs = weighed.summary(), plan(arm, a, b, method="rns", duration=1.5, q_start=q0).summary()
    np.testing.assert_allclose(ours["q_goal"], theirs["q_goal"], atol=1e-8)
    np.testing.assert_allclose(ours["peak_gravity_moment"], theirs["peak_gravity_moment"], rtol=1e-9)
    np.testing.assert_allclose(np.abs(weighed.wrench[:, 5]).max(), theirs["peak_base_moment"], rtol=1e-9)
    assert ours["peak_base_moment"] <= 1e-9  # the motion's own moment: none


def test_a_six_joint_arm_has_one_rns_motion_and_it_keeps_the_base_still():
    """The UR5 (six joints: six rows, no redundancy left) on a 100 kg free base: the RNS line up keeps the base
    within 1e-9 rad and the tip within 1e-6 m of the line; min-norm turns the base far more."""
    body = Multibody.from_urdf(robot_urdf("ur5"), base="floating", base_mass=100.0, base_inertia=(10.0, 10.0, 10.0),
                               gravity=False)
    qm = np.array([0.0, -1.2, 1.5, -1.5, -1.5, 0.0])
    goal = body.frame_position(body.configuration(qm), "ee_link") + np.array([0.0, 0.0, 0.1])
    rns = plan_line(body, qm, goal, "ee_link").summary()
    mn = plan_line(body, qm, goal, "ee_link", method="min-norm").summary()
    assert (rns["rank"], rns["rows"]) == (6, 6)
    assert rns["base_attitude_peak"] <= 1e-9 and rns["tip_line_error"] <= 1e-6 and rns["goal_tip_error"] <= 1e-6
    assert mn["base_attitude_peak"] > 1e-3


def _three_continuous() -> Multibody:
    """A small spatial arm of three continuous joints (z, y, y) without any <limit>, from URDF text."""
    inertial = ('<inertial><origin xyz="0.15 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" '
                'iyz="0" izz="0.01"/></inertial>')
    links = "".join(f'<link name="{n}">{inertial}</link>' for n in ("base", "a", "b", "c"))
    joints = "".join(f'<joint name="{n}" type="continuous"><parent link="{p}"/><child link="{c}"/><origin xyz="{x} 0 '
                     f'0"/><axis xyz="{axis}"/></joint>'
                     for n, p, c, axis, x in (("j1", "base", "a", "0 0 1", 0.0), ("j2", "a", "b", "0 1 0", 0.3),
                                              ("j3", "b", "c", "0 1 0", 0.3)))
    return Multibody.from_string(f'<robot name="three">{links}{joints}</robot>')


def test_an_arm_without_limits_needs_a_duration_and_its_continuous_joints_follow_the_line():
    """A URDF with no velocity or effort limit is refused by TOPPRA with the fix (a duration); with a quintic, its
    continuous joints (cos, sin in Pinocchio) carry the point along the line within 1e-6 m."""
    from zrm_pin.errors import TimingError

    body = _three_continuous()
    qm = np.array([0.2, 0.3, -0.6])
    goal = body.frame_position(body.configuration(qm), "c") + np.array([0.3, 0.05, 0.05])
    with pytest.raises(TimingError, match="give a duration"):
        plan_line(body, qm, goal, "c", offset=(0.3, 0.0, 0.0), method="min-norm")
    s = plan_line(body, qm, goal, "c", offset=(0.3, 0.0, 0.0), method="min-norm", duration=1.0).summary()
    assert s["tip_line_error"] <= 1e-6 and s["goal_tip_error"] <= 1e-6
    assert s["effort_limit_use"] is None and s["velocity_limit_use"] is None


def test_the_floating_torques_drive_the_free_system_along_the_plan(floating, floating_plans):
    """The torques a floating plan times against are the free system's: applied to the free-flyer model (ABA, no
    base wrench, the base moving as the momentum makes it) they give the plan's joint accelerations (to 1e-8)."""
    model, data = floating.model, floating.data
    plan = floating_plans["rns"]
    for k in range(0, len(plan.t), 25):
        q, vm = plan.q[k], plan.vm[k]
        v = np.r_[floating.base_velocity(q, vm), vm]
        a = pin.aba(model, data, q, v, np.r_[np.zeros(6), plan.tau[k]])
        np.testing.assert_allclose(a[6:], plan.am[k], atol=1e-8 * max(1.0, float(np.abs(plan.am).max())))


def test_planning_a_line_loads_nothing_of_the_planar_arm():
    """A fresh interpreter planning a UR5 line imports no module above the multibody layer (arm, model, planning,
    simulation, show, cli, report)."""
    import subprocess
    import sys

    code = ("import sys, numpy as np\n"
            "from zrm_pin.multibody import Multibody, plan_line, robot_urdf\n"
            "b = Multibody.from_urdf(robot_urdf('ur5'))\n"
            "qm = np.array([0.0, -1.2, 1.5, -1.5, -1.5, 0.0])\n"
            "plan_line(b, qm, b.frame_position(b.configuration(qm), 'ee_link') + [0, 0, 0.1], 'ee_link')\n"
            "print(' '.join(m for m in sys.modules if m.startswith('zrm_pin.')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    loaded = out.stdout.split()
    assert "zrm_pin.multibody.rns" in loaded
    above = ("arm", "model", "planning", "simulation", "show", "cli", "report", "motion", "reaction", "cases")
    assert not [m for m in loaded if m.split(".")[1] in above]


def test_a_prismatic_moving_joint_is_planned_in_metres():
    """With a finger (prismatic) among the Panda's moving joints the RNS line still puts no moment on the held base
    (below 1e-9 N m), the finger stays within its URDF limits, and the CSV heads its columns in m, m/s, m/s^2, N."""
    joints = [*PANDA, "panda_finger_joint1"]
    body = Multibody.from_urdf(robot_urdf("panda"), joints=joints)
    qm = np.r_[Q0, 0.02]
    goal = body.frame_position(body.configuration(qm), "panda_leftfinger") + np.array([0.05, 0.0, 0.0])
    plan = plan_line(body, qm, goal, "panda_leftfinger")
    assert plan.summary()["peak_base_moment"] <= 1e-9 and plan.summary()["tip_line_error"] <= 1e-6
    assert plan.qm[:, -1].min() >= 0.0 and plan.qm[:, -1].max() <= 0.04
    head = plan.csv().splitlines()[0].split(",")
    assert {"q_panda_finger_joint1 [m]", "qd_panda_finger_joint1 [m/s]", "qdd_panda_finger_joint1 [m/s^2]",
            "tau_panda_finger_joint1 [N]", "q_panda_joint1 [rad]", "tau_panda_joint1 [N m]"} <= set(head)


def test_a_bad_timing_request_is_refused_in_one_line(fixed):
    """A TOPPRA grid of fewer than 11 points, or of a float count, and a duration that is not positive are refused
    naming the argument."""
    from zrm_pin.errors import TimingError

    with pytest.raises(TimingError, match="grid_points = 5 must be an integer from 11 to 2001"):
        plan_line(fixed, Q0, line_goal(fixed), TCP, grid_points=5)
    with pytest.raises(TimingError, match="grid_points = 51.0 is a float"):
        plan_line(fixed, Q0, line_goal(fixed), TCP, grid_points=51.0)
    with pytest.raises(TimingError, match="duration = 0 must be finite and > 0"):
        plan_line(fixed, Q0, line_goal(fixed), TCP, duration=0.0)
