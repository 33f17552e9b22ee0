"""Tests of zrm_pin.simulation.simulator: simulate() on the paper's motions, its checks and its backends."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin import TABLE_I, Arm, ChoiceError, SimulationError
from zrm_pin.limits import angles_from_relative
from zrm_pin.motion import plan
from zrm_pin.planning import LinePath
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant
from zrm_pin.simulation import Gains, simulate
from zrm_pin.simulation.result import GOAL_JOINT_TOLERANCE, GOAL_TIP_TOLERANCE
from zrm_pin.timing import quintic

Q_A = np.array([1.75, 2.95, 3.90])
Q_GOAL = np.array([1.55, 3.30, 4.20])


def on_plane(arm, q_start, q_goal):
    """Move q_goal's first angle so that it lies on q_start's reactionless plane."""
    q = np.array(q_goal, dtype=float)
    q[0] = arm.lam @ q_start - arm.lam[1:] @ q[1:]
    return q


def on_plane_relative(arm, b, a1, a2):
    """The configuration with relative angles (a1, a2) on the plane b (q1 solved from Eq. 18)."""
    lam = arm.lam
    q1 = (b - lam[1] * a1 - lam[2] * (a1 + a2 - math.pi)) / lam.sum()
    return angles_from_relative(q1, a1, a2)


@pytest.fixture(scope="module")
def exact():
    return Arm.exact()


@pytest.fixture(scope="module")
def table():
    return Arm.table_i()


def test_reactionless_line_puts_no_moment_on_the_base(exact):
    """On the exact design a joint line on the plane gives base moment at noise level, off it a large one."""
    on = simulate(exact.robot, quintic(LinePath(Q_A, on_plane(exact, Q_A, Q_GOAL)), 1.5)).summary()
    off = simulate(exact.robot, quintic(LinePath(Q_A, Q_GOAL), 1.5)).summary()
    assert on["peak_base_moment"] < 1e-10
    assert off["peak_base_moment"] > 1e-2
    for s in (on, off):  # the CM is fixed by design: no dynamic force whatever the path
        assert s["peak_dynamic_base_force"] < 1e-9
        assert s["max_constraint_violation"] < 1e-12
        assert s["static_base_force"] == pytest.approx(sum(TABLE_I.m) * 9.81)


def test_tracking_starts_and_ends_on_the_reference(exact):
    """The simulated arm follows the quintic from its first to its last point within 1e-5 rad."""
    res = simulate(exact.robot, quintic(LinePath(Q_A, Q_GOAL), 1.5))
    np.testing.assert_allclose(res.q[0], Q_A, atol=1e-12)
    np.testing.assert_allclose(res.q[-1], Q_GOAL, atol=1e-5)
    assert res.summary()["max_tracking_error"] < 1e-5
    assert res.t[-1] == pytest.approx(1.5)


def test_an_arm_is_simulated_as_its_robot(table):
    """simulate(arm, ...) is simulate(arm.robot, ...), bit for bit."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.3)
    a, b = simulate(table, traj), simulate(table.robot, traj)
    for field in ("t", "q", "qd", "qdd", "tau", "wrench", "closure_violation", "end_effector"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)


def test_sixty_second_controlled_run_holds_and_stays_closed(exact):
    """A 60 s computed-torque run (the paper's motion, then holding) keeps closures < 1e-9 m and ends on the goal."""
    traj = quintic(LinePath(Q_A, on_plane_relative(exact, float(pose_constant(exact, Q_A)), 1.25, 1.0)), 1.5)
    res = simulate(exact.robot, traj, t_end=60.0, dt=2e-3)
    s = res.summary()
    print(f"\n60 s controlled run: worst closure violation {s['max_constraint_violation']:.3e} m, "
          f"tracking error {s['max_tracking_error']:.3e} rad, peak base moment {s['peak_base_moment']:.3e} N m")
    assert s["duration"] == pytest.approx(60.0)
    assert s["max_constraint_violation"] < 1e-9
    assert s["max_tracking_error"] < 1e-4
    assert s["peak_base_moment"] < 1e-9
    np.testing.assert_allclose(res.q[-1], traj.sample(np.array([traj.duration]))[0][0], atol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [({"dt": 0.0}, "dt"), ({"dt": np.nan}, "dt"), ({"dt": "fast"}, "dt"), ({"tau_max": (1.0, -1.0, 1.0)}, "tau_max"),
     ({"tau_max": (1.0, 0.0, 1.0)}, "positive torques"), ({"tau_max": "high"}, "tau_max"),
     ({"t_end": -1.0}, "positive"), ({"t_end": np.inf}, "t_end"), ({"gains": None, "tau_max": (1.0, 1.0)}, "tau_max"),
     ({"gains": (400.0, 40.0)}, "Gains"), ({"baumgarte": (2500.0,)}, "baumgarte"),
     ({"baumgarte": (-1.0, 100.0)}, "baumgarte"), ({"substeps": 0}, "substeps"), ({"substeps": 2.0}, "substeps"),
     ({"t_end": 3600.0, "dt": 1e-5}, "steps"), ({"substeps": 2, "backend": "compiled"}, "substeps")],
)
def test_bad_simulation_requests_are_refused(table, kwargs, pattern):
    """Bad steps, caps, times, gains, Baumgarte gains and sub-steps raise SimulationError naming the problem."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 1.5)
    with pytest.raises(SimulationError, match=pattern) as err:
        simulate(table.robot, traj, **kwargs)
    assert "np." not in str(err.value) and "array(" not in str(err.value)  # plain numbers, no Python reprs


def test_a_diverging_run_is_refused_by_both_loops(table):
    """Gains far too high for the step make the run diverge: both loops raise SimulationError saying when."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.5)
    for backend in ("compiled", "python"):
        with pytest.raises(SimulationError, match=r"diverged at t = [0-9.]+ s"):
            simulate(table.robot, traj, gains=Gains(Kp=1e9, Kd=1e5), backend=backend)


def test_unknown_backend_is_refused(table):
    """An unknown backend name raises ChoiceError listing the valid ones."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.5)
    with pytest.raises(ChoiceError, match="python"):
        simulate(table.robot, traj, backend="fortran")


@pytest.fixture(scope="module")
def paper_plan(exact):
    """The exact design's reactionless quintic from A to B on b = 2.4 rad and its peak torques [N m]."""
    m = plan(exact, (0.50, 0.50), (0.55, 0.90), b=2.4)
    return m.trajectory, np.abs(m.tau).max(axis=0)


def test_a_capped_run_says_it_missed_the_goal_and_by_how_much(exact, paper_plan):
    """Motors capped at 30 % of the needed torque miss the goal; the errors are those of Eq. (16)'s FK of the end."""
    traj, need = paper_plan
    res = simulate(exact, traj, tau_max=tuple(0.3 * need))
    s = res.summary()
    q_goal = traj.sample(np.array([traj.duration]))[0][0]
    tip = np.linalg.norm(forward_kinematics(exact, res.q[-1]) - forward_kinematics(exact, q_goal))
    assert s["goal_reached"] is False and s["torque_saturated"] is True
    assert s["goal_tip_error"] == pytest.approx(tip, rel=1e-9) and tip > 10 * GOAL_TIP_TOLERANCE
    assert s["goal_joint_error"] == pytest.approx(np.abs(res.q[-1] - q_goal).max(), rel=1e-12)
    np.testing.assert_allclose(s["goal_point"], forward_kinematics(exact, q_goal), atol=1e-12)
    assert s["goal_tip_tolerance"] == GOAL_TIP_TOLERANCE and s["goal_joint_tolerance"] == GOAL_JOINT_TOLERANCE
    line = res.goal_text
    assert line.startswith("missed the goal by") and f"{tip:.3g} m" in line and "\n" not in line
    assert line in res.warnings


def test_an_uncapped_run_reaches_the_goal(exact, paper_plan):
    """Without a cap the run ends within the goal tolerances and warns of nothing."""
    traj, _ = paper_plan
    res = simulate(exact, traj)
    assert res.goal_reached and res.summary()["goal_reached"] is True
    assert res.goal_text.startswith("reached the goal") and res.warnings == ()
    assert res.summary()["reactionless"] is True


def test_proportional_caps_slow_the_line_without_leaving_the_plane(exact, paper_plan):
    """Caps in the ratio of the needed torques clip all motors alike: the run lags but stays reactionless."""
    traj, need = paper_plan
    v = simulate(exact, traj, tau_max=tuple(0.3 * need)).reaction
    assert v.reactionless and v.saturated and v.tracking_error > 1e-2


def test_one_capped_motor_leaves_the_plane_through_feedback(exact, paper_plan):
    """Capping one motor only pushes the run off its plane: the verdict names feedback, not the plan or design."""
    traj, need = paper_plan
    res = simulate(exact, traj, tau_max=tuple(need * [0.3, 10.0, 10.0]))
    v = res.reaction
    b = pose_constant(exact, res.q)
    assert not v.reactionless and [r.cause for r in v.reasons] == ["feedback"]
    assert v.run_off_plane == pytest.approx(np.abs(b - b[0]).max(), rel=1e-9)
    assert v.off_plane < 1e-12 and v.saturated
    assert v.text in res.warnings
