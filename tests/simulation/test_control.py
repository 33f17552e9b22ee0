"""Tests of zrm_pin.simulation.control: the computed-torque law, its gains and its torque cap."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm, SimulationError
from zrm_pin.planning import LinePath
from zrm_pin.simulation import ComputedTorque, Gains, closed_loop_acceleration, simulate
from zrm_pin.timing import quintic

from ..timing.support import assert_clean_error
from .support import Q_A, Q_GOAL, other_fold


@pytest.fixture(scope="module")
def exact():
    """The exact design, under limits that take Q_A and Q_GOAL."""
    return other_fold(Arm.exact())


@pytest.fixture(scope="module")
def table():
    return Arm.table_i()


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
    arm = other_fold(Arm.table_i(gravity=False))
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


def test_default_gains_are_the_documented_critically_damped_law():
    """Gains() commands qdd_ref + 40 (qd_ref - qd) + 400 (q_ref - q): the module's Kp = 400 1/s^2, Kd = 40 1/s."""
    rng = np.random.default_rng(5)
    g = Gains()
    for _ in range(20):
        q_ref, qd_ref, qdd_ref, q, qd = rng.normal(size=(5, 3))
        np.testing.assert_allclose(g.command(q_ref, qd_ref, qdd_ref, q, qd),
                                   qdd_ref + 40.0 * (qd_ref - qd) + 400.0 * (q_ref - q), rtol=1e-15, atol=1e-12)
    assert g.Kd**2 == 4.0 * g.Kp  # critically damped, as documented
    assert isinstance(Gains(Kp=np.float32(9.0)).Kp, float)  # kept as floats whatever came in


#: Bad arguments of the law: (class, what, the call, words the message must hold).
BAD_LAW = [
    ("wrong object", "robot 42", lambda r: ComputedTorque(42, Gains()), ["robot"]),
    ("wrong object", "gains as a tuple", lambda r: ComputedTorque(r, (400.0, 40.0)), ["Gains"]),
    ("wrong shape", "q of 2", lambda r: Gains().command(Z3, Z3, Z3, np.zeros(2), Z3), ["q ", "3 values"]),
    ("wrong shape", "q of 9", lambda r: ComputedTorque(r, Gains()).wanted(Z3, Z3, Z3, np.zeros(9), Z3), ["q "]),
    ("wrong shape", "a scalar qd_ref", lambda r: Gains().command(Z3, 1.0, Z3, Q_A, Z3), ["qd_ref"]),
    ("wrong shape", "two caps", lambda r: ComputedTorque(r, Gains(), np.ones(2)), ["tau_max"]),
    ("complex", "complex q", lambda r: ComputedTorque(r, Gains())(Z3, Z3, Z3, Q_A + 1e-3j, Z3), ["q ", "complex"]),
    ("complex", "complex gain", lambda r: Gains(Kp=400.0 + 1j), ["Kp"]),
    ("NaN or infinite", "NaN q", lambda r: Gains().command(Z3, Z3, Z3, np.array([np.nan, 0, 0]), Z3), ["q[0]"]),
    ("NaN or infinite", "NaN qd", lambda r: ComputedTorque(r, Gains())(Z3, Z3, Z3, Q_A, [0, np.inf, 0]), ["qd[1]"]),
    ("NaN or infinite", "NaN qdd_ref", lambda r: ComputedTorque(r, Gains()).wanted(Z3, Z3, [np.nan] * 3, Q_A, Z3),
     ["qdd_ref[0]"]),
    ("NaN or infinite", "NaN gain", lambda r: Gains(Kd=np.nan), ["Kd"]),
    ("NaN or infinite", "infinite gain", lambda r: Gains(Kp=np.inf), ["Kp"]),
    ("NaN or infinite", "NaN cap", lambda r: ComputedTorque(r, Gains(), [1.0, np.nan, 1.0]), ["tau_max[1]"]),
    ("text or flag", "gain as text", lambda r: Gains(Kp="high"), ["Kp"]),
    ("text or flag", "gain as a number in text", lambda r: Gains(Kp="400"), ["Kp"]),
    ("text or flag", "boolean gain", lambda r: Gains(Kd=True), ["Kd"]),
    ("text or flag", "q as text", lambda r: Gains().command(Z3, Z3, Z3, "q", Z3), ["q "]),
    ("out of range", "negative gain", lambda r: Gains(Kp=-1.0), ["Kp", ">= 0"]),
    ("out of range", "negative cap", lambda r: ComputedTorque(r, Gains(), [1.0, -1.0, 1.0]), ["tau_max[1]"]),
]

Z3 = np.zeros(3)


@pytest.mark.parametrize(("kind", "what", "call", "words"), BAD_LAW, ids=[f"{k}: {w}" for k, w, *_ in BAD_LAW])
def test_bad_law_inputs_are_refused_in_one_line(table, kind, what, call, words):
    """Gains, the commanded acceleration and the computed torque refuse bad arguments, naming them."""
    with pytest.raises(SimulationError) as err:
        call(table.robot)
    assert_clean_error(err.value, *words)
