"""Tests of zrm_pin.simulation.control: the computed-torque law, its gains and its torque cap."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm, SimulationError
from zrm_pin.planning import LinePath
from zrm_pin.simulation import ComputedTorque, Gains, closed_loop_acceleration, simulate
from zrm_pin.timing import quintic

Q_A = np.array([1.75, 2.95, 3.90])
Q_GOAL = np.array([1.55, 3.30, 4.20])


@pytest.fixture(scope="module")
def exact():
    return Arm.exact()


@pytest.fixture(scope="module")
def table():
    return Arm.table_i()


@pytest.mark.parametrize(("kwargs", "name"), [({"Kp": -1.0}, "Kp"), ({"Kd": np.nan}, "Kd"), ({"Kp": "high"}, "Kp")])
def test_bad_gains_are_refused(kwargs, name):
    """A gain that is negative, not finite or not a number raises SimulationError naming it."""
    with pytest.raises(SimulationError, match=name):
        Gains(**kwargs)


def test_command_is_the_pd_law_on_the_reference_acceleration():
    """The commanded acceleration is qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q), exactly."""
    rng = np.random.default_rng(0)
    q_ref, qd_ref, qdd_ref, q, qd = rng.normal(size=(5, 3))
    g = Gains(Kp=9.0, Kd=6.0)
    np.testing.assert_array_equal(g.command(q_ref, qd_ref, qdd_ref, q, qd),
                                  qdd_ref + 6.0 * (qd_ref - qd) + 9.0 * (q_ref - q))


@pytest.mark.parametrize("design", ["exact", "table-i"])
def test_wanted_torque_is_the_inverse_dynamics_of_the_command(design):
    """The law's torque is Robot.inverse_dynamics of the commanded acceleration, to rounding."""
    robot = Arm.design(design).robot
    law = ComputedTorque(robot, Gains())
    rng = np.random.default_rng(1)
    for _ in range(20):
        q_ref, q = rng.uniform(-3, 3, (2, 3))
        qd_ref, qdd_ref, qd = rng.uniform(-2, 2, (3, 3))
        a_cmd = law.gains.command(q_ref, qd_ref, qdd_ref, q, qd)
        np.testing.assert_allclose(law.wanted(q_ref, qd_ref, qdd_ref, q, qd), robot.inverse_dynamics(q, qd, a_cmd),
                                   rtol=0, atol=1e-12)


def test_law_torque_makes_the_closed_loop_tree_accelerate_as_commanded(table):
    """Applied to the closed-loop tree, the uncapped law's torque gives the commanded acceleration (exact model)."""
    robot = table.robot
    law = ComputedTorque(robot, Gains())
    rng = np.random.default_rng(2)
    q_ref = Q_A + rng.normal(0.0, 0.05, 3)
    qd_ref, qdd_ref, qd = rng.uniform(-1, 1, (3, 3))
    tau, wanted = law(q_ref, qd_ref, qdd_ref, Q_A, qd)
    np.testing.assert_array_equal(tau, wanted)
    np.testing.assert_allclose(closed_loop_acceleration(robot, Q_A, qd, tau),
                               law.gains.command(q_ref, qd_ref, qdd_ref, Q_A, qd), rtol=0, atol=1e-8)


def test_cap_clips_each_motor_and_keeps_the_wanted_torque(table):
    """With a cap the applied torque is the wanted one clipped to [-cap, cap], motor by motor."""
    cap = np.array([0.01, 1e3, 0.02])
    law = ComputedTorque(table.robot, Gains(), cap)
    tau, wanted = law(Q_A + 0.1, np.zeros(3), np.array([3.0, -2.0, -4.0]), Q_A, np.zeros(3))
    np.testing.assert_array_equal(wanted, ComputedTorque(table.robot, Gains()).wanted(
        Q_A + 0.1, np.zeros(3), np.array([3.0, -2.0, -4.0]), Q_A, np.zeros(3)))
    np.testing.assert_array_equal(tau, np.clip(wanted, -cap, cap))
    assert abs(wanted[0]) > cap[0] and abs(wanted[2]) > cap[2] and tau[1] == wanted[1]


def test_torque_cap_is_reported():
    """Capping the motors below what the path needs clips the torque and says by how much."""
    arm = Arm.table_i(gravity=False)
    traj = quintic(LinePath(Q_A, Q_GOAL), 1.5)
    free = simulate(arm, traj).summary()
    cap = tuple(0.5 * np.array(free["peak_torque"]))
    capped = simulate(arm, traj, tau_max=cap)
    s = capped.summary()
    assert s["torque_saturated"] and s["torque_excess"] > 0.5
    assert np.all(np.abs(capped.tau) <= np.array(cap) + 1e-12)
    assert s["max_tracking_error"] > free["max_tracking_error"]


@pytest.mark.parametrize("fraction", [0.3, 0.8])
def test_capped_torque_reports_saturation_and_excess(exact, fraction):
    """Motors capped below what the path needs clip the torque, and the summary says saturated and by how much."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 1.5)
    free = simulate(exact, traj).summary()
    cap = tuple(fraction * np.asarray(free["peak_torque"]))
    capped = simulate(exact, traj, tau_max=cap)
    s = capped.summary()
    print(f"\ncap at {fraction:.0%} of the need: torque_saturated {s['torque_saturated']}, "
          f"torque_excess {s['torque_excess']:.3f}, tracking error {s['max_tracking_error']:.3e} rad")
    assert s["torque_saturated"] is True
    expected = float(np.max(np.abs(capped.tau_wanted) / np.asarray(cap))) - 1.0
    assert s["torque_excess"] == pytest.approx(expected, rel=1e-12)
    assert s["torque_excess"] >= 1.0 / fraction - 1.0 - 1e-9  # at least what the free run needs over the cap
    assert np.all(np.abs(capped.tau) <= np.asarray(cap) * (1 + 1e-12))
    assert s["max_tracking_error"] > free["max_tracking_error"]


def test_cap_above_the_need_reports_no_saturation(exact):
    """A cap above every torque the path needs changes nothing and reports no saturation."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 1.5)
    free = simulate(exact, traj)
    capped = simulate(exact, traj, tau_max=tuple(2.0 * np.abs(free.tau).max(axis=0)))
    s = capped.summary()
    assert s["torque_saturated"] is False and s["torque_excess"] == 0.0
    np.testing.assert_array_equal(capped.tau, free.tau)
