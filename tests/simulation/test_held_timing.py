"""Tests of zrm_pin.simulation.held_timing: a near time-optimal timing that keeps the torque limits in closed loop."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm, SimulationError, TimingError, analytic, simulate
from zrm_pin.cases import POINT_B, build_case, cartesian_min_norm_path
from zrm_pin.simulation import Gains, diagnose_overrun, held_time_optimal
from zrm_pin.simulation.held_timing import DEFAULT_TOLERANCE, on_control_clock, peak_torque_ratio
from zrm_pin.timing import peak_torques, quintic

from ..timing.support import assert_clean_error

DT = 1e-3


@pytest.fixture(scope="module")
def line():
    """The exact design's reactionless line and the quintic's peak torques on it (the TOPPRA case's limits)."""
    arm = Arm.exact()
    case = build_case("reactionless", arm)
    return arm, case, peak_torques(case.trajectory, arm.robot.inverse_dynamics)


@pytest.fixture(scope="module")
def held(line):
    """The held timing of that line at the default control period."""
    arm, case, limit = line
    return held_time_optimal(arm, case.trajectory.path, limit, dt=DT)


@pytest.fixture(scope="module")
def curved():
    """Table I as printed (gravity on, H not diagonal): case 1's curved joint path and its quintic's peak torques."""
    arm = Arm.table_i()
    q_a = build_case("reactionless", arm).q_start
    path = cartesian_min_norm_path(arm, q_a, POINT_B)
    return arm, path, peak_torques(quintic(path, 1.5), arm.robot.inverse_dynamics)


def _bang_bang_duration(arm, case, limit):
    """Minimum rest-to-rest time on a straight line with constant diagonal H and no V, G: bang-bang, 2 / sqrt(a)."""
    d = case.q_goal - case.q_start
    h = np.diag(analytic.mass_matrix(arm.params, case.q_start))  # constant on the exact design
    a = np.min(limit / np.abs(h * d))  # the largest path acceleration every motor allows [1/s^2]
    return 2.0 / np.sqrt(a)


def test_toppra_breaks_its_limits_in_closed_loop(held):
    """Simulated in closed loop, TOPPRA's own timing exceeds its torque limits by more than the tolerance."""
    assert peak_torque_ratio(held.toppra_run, held.tau_max) > 1.0 + DEFAULT_TOLERANCE
    assert held.toppra_peak_ratio == peak_torque_ratio(held.toppra_run, held.tau_max)


@pytest.mark.parametrize("backend", ["compiled", "python"])
def test_held_timing_keeps_the_limits_in_closed_loop(line, held, backend):
    """The held timing simulated anew (compiled and Python loops) peaks within 1 % of the limits, and on the plane."""
    arm, _, limit = line
    run = simulate(arm, held.trajectory, dt=DT, backend=backend)
    assert np.max(np.abs(run.tau).max(axis=0) / limit) <= 1.0 + DEFAULT_TOLERANCE
    assert peak_torque_ratio(run, limit) == pytest.approx(held.peak_ratio, abs=1e-12)
    assert np.abs(run.wrench[:, 5]).max() < 1e-10  # still reactionless
    np.testing.assert_allclose(run.q[-1], line[1].q_goal, atol=1e-9)  # and it gets there


def test_held_timing_keeps_the_limits_at_a_divisor_of_its_period(line, held):
    """At half the control period the held timing's acceleration is still constant over each period: within limits."""
    arm, _, limit = line
    assert peak_torque_ratio(simulate(arm, held.trajectory, dt=DT / 2), limit) <= 1.0 + DEFAULT_TOLERANCE


def test_held_timing_is_within_one_period_of_the_bang_bang_optimum(line, held):
    """The held duration is at least TOPPRA's and the bang-bang bound, and at most one control period above both."""
    arm, case, limit = line
    optimum = _bang_bang_duration(arm, case, limit)
    assert held.iterations == 1
    assert held.duration >= held.toppra_duration >= optimum * (1 - 1e-6)
    assert held.duration - optimum <= DT * (1 + 1e-9) + 1e-6 * optimum
    assert held.duration_ratio == pytest.approx(held.duration / held.toppra_duration, rel=1e-15)


def test_held_reference_is_constant_acceleration_over_each_period(held):
    """Within every control period the reference's acceleration is one value (so the held command equals it)."""
    traj = held.trajectory
    n = int(round(traj.duration / DT))
    k = np.arange(n)
    _, _, a0 = traj.sample(k * DT)
    for frac in (0.3, 0.7, 0.999):
        _, _, a = traj.sample((k + frac) * DT)
        np.testing.assert_allclose(a, a0, rtol=0, atol=1e-9 * np.abs(a0).max())


def test_overrun_is_the_feedback_on_the_zero_order_hold_error(line, held):
    """The overrun vanishes with zero gains, shrinks at half the period, and the switch lag predicts it."""
    arm, case, limit = line
    o = diagnose_overrun(arm, held.toppra, limit, dt=DT)
    assert o.closed_loop_ratio == pytest.approx(held.toppra_peak_ratio, abs=1e-12)
    assert o.feedforward_ratio <= 1.0 + 1e-9  # the sampled plan alone keeps the limits
    assert o.half_period_ratio < o.closed_loop_ratio
    # bang-bang on a double integrator with symmetric limits switches at half time
    assert o.switch_time == pytest.approx(held.toppra.duration / 2, rel=1e-3)
    assert o.switch_lag == pytest.approx(np.ceil(o.switch_time / DT) * DT - o.switch_time, abs=1e-12)
    # a torque at the limit, then the jump (twice the limit) times (Kd lag + Kp lag^2 / 2)
    lag, g = o.switch_lag, Gains()
    assert o.predicted_ratio == pytest.approx(1.0 + 2.0 * (g.Kd * lag + g.Kp * lag**2 / 2), rel=1e-3)
    assert o.predicted_ratio == pytest.approx(o.closed_loop_ratio, rel=1e-3)


def test_curved_path_with_gravity_keeps_the_limits(curved):
    """On a curved path of Table I (gravity, coupled H) the held timing also stays within 1 % in closed loop."""
    arm, path, limit = curved
    h = held_time_optimal(arm, path, limit, dt=DT)
    assert peak_torque_ratio(simulate(arm, h.trajectory, dt=DT), limit) <= 1.0 + DEFAULT_TOLERANCE
    assert h.duration_ratio >= 1.0 and h.duration - h.toppra_duration <= DT * (1 + 1e-9)


def test_back_off_iterations_reach_the_tolerance_at_a_slow_clock(curved):
    """At a 20 ms period one held timing overruns; backing the limits off reaches the tolerance, else it raises."""
    arm, path, limit = curved
    dt = 0.02
    with pytest.raises(TimingError, match="exceeds the torque limits"):
        held_time_optimal(arm, path, limit, dt=dt, max_iterations=1)
    h = held_time_optimal(arm, path, limit, dt=dt)
    assert h.iterations > 1 and h.backoff > 0
    assert peak_torque_ratio(simulate(arm, h.trajectory, dt=dt), limit) <= 1.0 + DEFAULT_TOLERANCE


def test_on_control_clock_ends_where_the_path_ends(held):
    """Re-clocking any timing ends at the path's end, at rest, on a whole number of periods."""
    for dt in (1e-3, 7e-4, 0.013):
        traj = on_control_clock(held.toppra, dt)
        n = traj.duration / dt
        assert abs(n - round(n)) < 1e-9 and traj.duration >= held.toppra.duration
        q, qd, _ = traj.sample(np.array([traj.duration]))
        np.testing.assert_allclose(q[0], held.toppra.path(1.0), atol=1e-12)
        np.testing.assert_allclose(qd[0], 0.0, atol=1e-12)


def test_bad_requests_are_refused(line):
    """A tolerance that is not positive, no iterations or a bad period are errors that name the input."""
    arm, case, limit = line
    path = case.trajectory.path
    with pytest.raises(TimingError, match="tolerance"):
        held_time_optimal(arm, path, limit, tolerance=0.0)
    with pytest.raises(TimingError, match="max_iterations"):
        held_time_optimal(arm, path, limit, max_iterations=0)
    with pytest.raises(SimulationError, match="dt"):
        held_time_optimal(arm, path, limit, dt=1.0)
    with pytest.raises(TimingError, match="constant-acceleration"):
        diagnose_overrun(arm, case.trajectory, limit)


#: Bad arguments of the held timing: (class, what, the call on (arm, path, limit, a TOPPRA timing), words).
BAD_HELD = [
    ("wrong object", "robot 42", lambda a, p, l, t: held_time_optimal(42, p, l), SimulationError, ["robot"]),
    ("wrong object", "path 42", lambda a, p, l, t: held_time_optimal(a, 42, l), TimingError, ["path"]),
    ("wrong object", "gains as a tuple", lambda a, p, l, t: held_time_optimal(a, p, l, gains=(1, 2)),
     SimulationError, ["Gains"]),
    ("wrong object", "timing 42", lambda a, p, l, t: diagnose_overrun(a, 42, l), TimingError, ["Trajectory"]),
    ("wrong object", "timing 42 on the clock", lambda a, p, l, t: on_control_clock("fast", DT), TimingError,
     ["Trajectory"]),
    ("wrong object", "run 42", lambda a, p, l, t: peak_torque_ratio(42, l), TimingError, ["SimulationResult"]),
    ("wrong object", "robot for the diagnosis", lambda a, p, l, t: diagnose_overrun(None, t, l), SimulationError,
     ["robot"]),
    ("wrong shape", "two limits", lambda a, p, l, t: held_time_optimal(a, p, l[:2]), TimingError, ["tau_max"]),
    ("wrong shape", "limits as rows", lambda a, p, l, t: diagnose_overrun(a, t, np.ones((2, 3))), TimingError,
     ["tau_max"]),
    ("complex", "complex limit", lambda a, p, l, t: held_time_optimal(a, p, l + 1j), TimingError, ["complex"]),
    ("complex", "complex period", lambda a, p, l, t: on_control_clock(t, 1e-3j), TimingError, ["dt"]),
    ("NaN or infinite", "NaN limit", lambda a, p, l, t: held_time_optimal(a, p, [np.nan, 1, 1]), TimingError,
     ["tau_max[0]"]),
    ("NaN or infinite", "NaN tolerance", lambda a, p, l, t: held_time_optimal(a, p, l, tolerance=np.nan),
     TimingError, ["tolerance"]),
    ("NaN or infinite", "NaN period", lambda a, p, l, t: diagnose_overrun(a, t, l, dt=np.nan), SimulationError,
     ["dt"]),
    ("text or flag", "iterations as text", lambda a, p, l, t: held_time_optimal(a, p, l, max_iterations="5"),
     TimingError, ["max_iterations"]),
    ("out of range", "no iterations", lambda a, p, l, t: held_time_optimal(a, p, l, max_iterations=0),
     TimingError, ["max_iterations"]),
    ("out of range", "a million iterations", lambda a, p, l, t: held_time_optimal(a, p, l, max_iterations=10**6),
     TimingError, ["max_iterations", "at most"]),
    ("out of range", "zero tolerance", lambda a, p, l, t: held_time_optimal(a, p, l, tolerance=0.0), TimingError,
     ["tolerance"]),
    ("out of range", "a 1 s period", lambda a, p, l, t: held_time_optimal(a, p, l, dt=1.0), SimulationError, ["dt"]),
    ("out of range", "a quintic to diagnose", lambda a, p, l, t: diagnose_overrun(a, quintic(p, 1.0), l),
     TimingError, ["constant-acceleration"]),
]


@pytest.mark.parametrize(("kind", "what", "call", "error", "words"), BAD_HELD,
                         ids=[f"{k}: {w}" for k, w, *_ in BAD_HELD])
def test_bad_held_timing_requests_are_refused_in_one_line(line, held, kind, what, call, error, words):
    """The held timing, the diagnosis, the re-clocking and the peak ratio refuse bad arguments, naming them."""
    arm, case, limit = line
    with pytest.raises(error) as err:
        call(arm, case.trajectory.path, limit, held.toppra)
    assert_clean_error(err.value, *words)
