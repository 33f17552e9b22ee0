"""Tests of zrm_pin.timing.optimal_law: TOPPRA timings under torque and velocity limits, checked densely."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from zrm_pin import Arm, analytic
from zrm_pin.errors import TimingError
from zrm_pin.limits import DEFAULT_LIMITS, angles_from_relative
from zrm_pin.model.analytic import InverseDynamicsFunction
from zrm_pin.model.parameters import TABLE_I
from zrm_pin.planning import LinePath
from zrm_pin.planning.kinematics import pose_constant
from zrm_pin.timing import (
    DENSE_CHECK_SAMPLES,
    MAX_ATTEMPTS,
    QUINTIC_FLOOR,
    TORQUE_TOLERANCE,
    UNBOUND_MARGIN,
    TimeOptimalAttempt,
    TimeOptimalReport,
    matched_quintic,
    max_limit_excess,
    peak_torques,
    time_optimal,
)

from ..conftest import ALPHA, EXACT, PROPERTY, Q1, config_within_limits, on_plane
from .support import N_TEST, UNBALANCED, WavyPath, assert_clean_error, exact_design, idyn, random_lines


@pytest.mark.parametrize("params", [TABLE_I, UNBALANCED], ids=["table1", "unbalanced"])
def test_toppra_keeps_torque_limits(params):
    """TOPPRA trajectories of random lines keep the torque limits within 0.5 % under dense sampling."""
    inv = idyn(params)
    for path, tau in random_lines(seed=7, count=3):
        tau = tau + (np.array([20.0, 0.0, 0.0]) if params is UNBALANCED else 0.0)
        traj = time_optimal(path, tau, inv)
        assert traj.kind == "toppra"
        excess = max_limit_excess(traj, inv, tau, n=N_TEST)
        assert excess <= TORQUE_TOLERANCE
        assert np.max(peak_torques(traj, inv, n=N_TEST) / tau) > 0.99  # some motor works at its limit
        q, qd, _ = traj.sample([0.0, traj.duration])
        np.testing.assert_allclose(q, [path.q_start, path.q_goal], atol=1e-12)
        assert np.all(qd == 0.0)


def test_toppra_curved_path_refined():
    """On a curved path with a coarse grid TOPPRA refines until dense torques stay within 0.5 %."""
    path = WavyPath([0.3, 1.0, -0.5], [1.0, 0.2, 0.4], [0.4, -0.3, 0.2], 9.0)
    tau = np.array([1.5, 0.8, 1.0])
    traj = time_optimal(path, tau, idyn(TABLE_I), grid_points=11)
    assert traj.report.attempts >= 2  # the first, 11-point solution overshot and was refined
    assert traj.report.history[0].torque_excess > TORQUE_TOLERANCE
    assert max_limit_excess(traj, idyn(TABLE_I), tau, n=20001) <= TORQUE_TOLERANCE


def test_toppra_keeps_velocity_limits():
    """With a velocity limit that binds, TOPPRA keeps |qd| within 0.5 % of it and takes longer."""
    inv = idyn(TABLE_I)
    path, tau = next(random_lines(seed=11, count=1))
    free = time_optimal(path, tau, inv)
    _, qd_free, _ = free.sample(free.dense_times(N_TEST))
    vmax = 0.5 * np.max(np.abs(qd_free), axis=0)
    traj = time_optimal(path, tau, inv, vel_max=vmax)
    _, qd, _ = traj.sample(traj.dense_times(N_TEST))
    ratio = np.max(np.abs(qd), axis=0) / vmax
    assert np.max(ratio) <= 1 + TORQUE_TOLERANCE
    assert np.max(ratio) > 0.99
    assert traj.duration > 1.2 * free.duration  # trapezoid vs bang-bang at half the peak rate: 1.25
    assert max_limit_excess(traj, inv, tau, n=N_TEST) <= TORQUE_TOLERANCE


def test_toppra_follows_path_exactly_and_matches_toppra_output():
    """The TOPPRA trajectory is path(s(t)) and equals toppra's own ParametrizeConstAccel output."""
    path, tau = next(random_lines(seed=5, count=1))
    traj = time_optimal(path, tau, idyn(TABLE_I))
    t = traj.dense_times(777)
    q, qd, qdd = traj.sample(t)
    np.testing.assert_array_equal(q, path(traj.s(t)))
    ref = traj.toppra_trajectory
    assert ref.duration == pytest.approx(traj.duration, rel=1e-12)
    inside = t[:-1]
    np.testing.assert_allclose(q[:-1], ref(inside, 0), atol=1e-10)
    np.testing.assert_allclose(qd[:-1], ref(inside, 1), atol=1e-9)
    np.testing.assert_allclose(qdd[:-1], ref(inside, 2), atol=1e-8)


def test_toppra_faster_than_quintic_at_same_peak_torque():
    """TOPPRA is faster than the quintic with the same peak torques (Table I and an unbalanced arm)."""
    for params, extra in ((TABLE_I, 0.0), (UNBALANCED, 20.0)):
        inv = idyn(params)
        for path, tau in random_lines(seed=3, count=2):
            tau = tau + np.array([extra, 0.0, 0.0])
            fast = time_optimal(path, tau, inv)
            slow = matched_quintic(path, peak_torques(fast, inv), inv)
            assert slow.report.peak_ratio == pytest.approx(1.0, abs=1e-6)
            assert fast.duration < 0.95 * slow.duration


def test_g0_ratio_at_quintic_floor():
    """Without gravity a TOPPRA line takes sqrt(4/5.7735) = 0.83236 of the matched quintic's time, not less."""
    cases = [
        (dataclasses.replace(exact_design(TABLE_I), g=0.0), 1e-9),  # H exactly constant and diagonal
        (dataclasses.replace(TABLE_I, g=0.0), 1e-4),  # Table I's rounded lc leave h_ij ~ 1e-5 kg m^2
    ]
    for params, slack in cases:
        inv = idyn(params)
        for path, tau in random_lines(seed=1, count=2):
            fast = time_optimal(path, tau, inv)
            slow = matched_quintic(path, peak_torques(fast, inv), inv)
            ratio = fast.duration / slow.duration
            assert QUINTIC_FLOOR * (1 - slack) <= ratio <= QUINTIC_FLOOR * 1.03


def test_limits_of_any_size_bind():
    """Limits 1e3 to 1e12 times a motion's bind: past TOPPRA_MAXX toppra is solved in a slowed time, so in space the
    duration scales exactly as 1 / sqrt of the limits, and with gravity (9e5 N m and up failed before) they hold."""
    path, tau = next(random_lines(seed=7, count=1))
    space = idyn(dataclasses.replace(TABLE_I, g=0.0))
    base = time_optimal(path, tau, space).duration
    for k in (1e3, 1e6, 1e9, 1e12):
        traj = time_optimal(path, k * tau, space)
        assert traj.duration == pytest.approx(base / math.sqrt(k), rel=1e-6)
        assert 1.0 - UNBOUND_MARGIN <= float(np.max(peak_torques(traj, space) / (k * tau))) <= 1.0 + TORQUE_TOLERANCE
    gravity = idyn(TABLE_I)
    for k in (1e6, 1e9):
        traj = time_optimal(path, k * tau, gravity)
        ratio = float(np.max(peak_torques(traj, gravity) / (k * tau)))
        assert 1.0 - UNBOUND_MARGIN <= ratio <= 1.0 + TORQUE_TOLERANCE


def test_holding_torque_infeasible_names_motor():
    """A torque limit below the holding torque at the path start raises TimingError naming the motor."""
    inv = idyn(UNBALANCED)
    path = LinePath([0.0, 1.5, 3.0], [0.5, 1.0, 2.5])
    hold = abs(inv(path.q_start, np.zeros(3), np.zeros(3))[0])
    assert hold > 10.0
    with pytest.raises(TimingError, match=r"motor 1 needs 1\d\.\d+ N m .* tau_max\[0\] = 5 N m"):
        time_optimal(path, [5.0, 2.0, 2.0], inv)


def test_holding_torque_infeasible_inside_path():
    """A path whose middle needs more holding torque than the limit raises TimingError naming the motor."""
    inv = idyn(UNBALANCED)
    path = LinePath([1.4, 1.5, 3.0], [-1.4, 1.0, 2.5])  # cos q1 is small at the ends, 1 in the middle
    hold_mid = abs(inv(path(0.5), np.zeros(3), np.zeros(3))[0])
    with pytest.raises(TimingError, match="motor 1"):
        time_optimal(path, [0.3 * hold_mid, 5.0, 5.0], inv, grid_points=51)


@pytest.mark.parametrize("batched", [True, False], ids=["batch", "per-state"])
def test_holding_torque_infeasible_inside_path_is_named_with_either_dynamics(batched):
    """The mid-path holding failure names motor 1, its torque and the point alike with batched or per-state dynamics."""
    inv = InverseDynamicsFunction(UNBALANCED) if batched else idyn(UNBALANCED)
    path = LinePath([1.4, 1.5, 3.0], [-1.4, 1.0, 2.5])
    with pytest.raises(TimingError, match=r"^no timing: motor 1 needs 15\.21 N m to hold still at s = 0\.500 "):
        time_optimal(path, [3.0, 5.0, 5.0], inv, grid_points=51)


def test_a_motor_that_cannot_hold_still_is_carried_with_its_torque_and_limit():
    """At the path start and in its middle the refusal carries the motor, the holding torque the dynamics give at
    the configuration carried (the path's at the s carried), and the limit below it."""
    inv = idyn(UNBALANCED)
    start_path = LinePath([0.0, 1.5, 3.0], [0.5, 1.0, 2.5])
    mid_path = LinePath([1.4, 1.5, 3.0], [-1.4, 1.0, 2.5])
    for path, tau, s in ((start_path, [5.0, 2.0, 2.0], 0.0), (mid_path, [3.0, 5.0, 5.0], 0.5)):
        with pytest.raises(TimingError, match="motor 1 needs") as err:
            time_optimal(path, tau, inv, grid_points=51)
        e = err.value
        assert e.motor == 0 and e.upper == tau[0] and e.s == s
        np.testing.assert_array_equal(e.q, path(s))
        assert e.value == pytest.approx(abs(inv(path(s), np.zeros(3), np.zeros(3))[0]), rel=1e-12)
        assert e.value > e.upper
        assert f"motor {e.motor + 1} needs {e.value:.4g} N m" in str(e)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tau_max": [1.0, -1.0, 1.0]}, r"tau_max\[1\]"),
        ({"tau_max": [1.0, float("nan"), 1.0]}, r"tau_max\[1\]"),
        ({"tau_max": [1.0, 1.0]}, "three limits"),
        ({"vel_max": [1.0, 0.0, 1.0]}, r"vel_max\[1\]"),
        ({"grid_points": 3}, "grid_points"),
        ({"inverse_dynamics": "rnea"}, "callable"),
    ],
)
def test_time_optimal_bad_inputs(kwargs, match):
    """Invalid limits, grid sizes or dynamics callables raise TimingError naming the input."""
    args = {"path": LinePath([0, 1, 2], [1, 0, 2]), "tau_max": [1.0, 1.0, 1.0],
            "inverse_dynamics": idyn(TABLE_I)} | kwargs
    with pytest.raises(TimingError, match=match):
        time_optimal(**args)


def test_time_optimal_still_path():
    """A path that does not move raises TimingError."""
    with pytest.raises(TimingError, match="does not move"):
        time_optimal(LinePath([0, 1, 2], [0, 1, 2]), [1.0, 1.0, 1.0], idyn(TABLE_I))


@pytest.mark.parametrize("batched", [True, False], ids=["batch", "per-state"])
def test_reported_excess_is_max_limit_excess(batched):
    """time_optimal's reported torque and velocity excess equal max_limit_excess and |qd| / vel_max on its samples."""
    inv = InverseDynamicsFunction(UNBALANCED) if batched else idyn(UNBALANCED)
    path, tau = next(random_lines(seed=13, count=1))
    tau = tau + np.array([20.0, 0.0, 0.0])
    vmax = np.array([0.4, 0.3, 0.5])
    traj = time_optimal(path, tau, inv, vel_max=vmax, grid_points=21)
    t = traj.dense_times(traj.report.n_check)
    assert traj.report.torque_excess == max_limit_excess(traj, inv, tau, times=t)
    _, qd, _ = traj.sample(t)
    assert traj.report.velocity_excess == max(0.0, float(np.max(np.max(np.abs(qd), axis=0) / vmax)) - 1.0)


def test_report_is_typed_and_tells_the_accepted_attempt():
    """time_optimal's report is a frozen TimeOptimalReport whose last history entry is the accepted attempt."""
    path = WavyPath([0.3, 1.0, -0.5], [1.0, 0.2, 0.4], [0.4, -0.3, 0.2], 9.0)
    traj = time_optimal(path, [1.5, 0.8, 1.0], idyn(TABLE_I), grid_points=11)
    report = traj.report
    assert isinstance(report, TimeOptimalReport)
    assert not hasattr(traj, "info")
    assert 2 <= report.attempts == len(report.history) <= MAX_ATTEMPTS
    assert all(isinstance(a, TimeOptimalAttempt) for a in report.history)
    assert report.history[-1] == (report.grid_points, report.backoff, report.torque_excess, report.velocity_excess)
    assert [a.grid_points for a in report.history] == [10 * 2**k + 1 for k in range(report.attempts)]
    assert report.history[0].backoff == 0.0 < report.backoff
    assert report.n_check == max(DENSE_CHECK_SAMPLES, 10 * (report.grid_points - 1) + 1)
    assert report.torque_excess <= TORQUE_TOLERANCE and report.velocity_excess == 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        report.attempts = 1
    assert time_optimal(path, [1.5, 0.8, 1.0], idyn(TABLE_I), grid_points=201, n_check=3001).report.n_check == 3001


# --------------------------------------------------------------------------- property test on random lines



@settings(PROPERTY, max_examples=50)
@given(q1=Q1, a1=ALPHA, a2=ALPHA, a1g=ALPHA, a2g=ALPHA,
       tau=st.tuples(*[st.floats(0.05, 3.0)] * 3))
def test_toppra_keeps_torque_limits_on_random_lines(q1, a1, a2, a1g, a2g, tau):
    """TOPPRA on a random admissible joint line of a plane keeps each motor within 0.5 % of its limit (10^4 samples)."""
    arm = EXACT
    qs = config_within_limits(q1, a1, a2, 0.01)
    qg = on_plane(float(pose_constant(arm, qs)), a1g, a2g)
    assume(np.abs(qg - qs).max() > 0.05)
    s = np.linspace(0.0, 1.0, 401)[:, None]
    assume(bool(np.all(DEFAULT_LIMITS.admits(qs + s * (qg - qs)))))
    robot = arm.robot
    traj = time_optimal(LinePath(qs, qg), tau, robot.inverse_dynamics)
    assert math.isfinite(traj.duration) and traj.duration > 0
    peaks = peak_torques(traj, robot.inverse_dynamics, n=10_001)
    assert np.all(peaks <= 1.005 * np.asarray(tau)), (peaks, tau)
    assert max(peaks / np.asarray(tau)) > 0.9  # time-optimal: some motor works near its limit
    q, qd, _ = traj.sample(np.array([0.0, traj.duration]))
    np.testing.assert_allclose(q, [qs, qg], atol=1e-12)
    np.testing.assert_allclose(qd, 0.0, atol=1e-9)


def test_time_optimal_with_batch_dynamics_equals_per_call_dynamics():
    """TOPPRA and the matched quintic give the same durations with vectorized and with per-state dynamics."""
    import functools

    from zrm_pin.model import analytic
    from zrm_pin.planning.reach import endpoints
    from zrm_pin.timing import TORQUE_TOLERANCE, matched_quintic, peak_torques, quintic

    arm = Arm.table_i()
    line = LinePath(*endpoints(arm, (0.50, 0.50), (0.55, 0.90), 2.4))
    per_call = functools.partial(analytic.inverse_dynamics, arm.params)
    batched = analytic.InverseDynamicsFunction(arm.params)
    tau = peak_torques(quintic(line, 1.5), per_call)
    np.testing.assert_allclose(peak_torques(quintic(line, 1.5), batched), tau, rtol=1e-13)
    a = time_optimal(line, tau, per_call, grid_points=51)
    b = time_optimal(line, tau, batched, grid_points=51)
    assert b.duration == pytest.approx(a.duration, rel=1e-12)
    assert b.report is not None and b.report.torque_excess <= TORQUE_TOLERANCE
    qa = matched_quintic(line, tau, per_call)
    qb = matched_quintic(line, tau, batched)
    assert qb.duration == pytest.approx(qa.duration, rel=1e-12)


def test_exact_design_lines_are_time_optimal_at_the_first_try_and_keep_the_limits():
    """On the exact design (H constant and diagonal, no gravity torque) TOPPRA's first solve is accepted: its
    dense torques (Appendix A) reach the binding limit within 0.5 % and never exceed any limit."""
    arm = EXACT
    rng = np.random.default_rng(17)
    done = 0
    while done < 5:
        qs = angles_from_relative(rng.uniform(-3, 3), *rng.uniform(0.3, 2.8, 2))
        qg = on_plane(float(pose_constant(arm, qs)), *rng.uniform(0.3, 2.8, 2))
        s = np.linspace(0.0, 1.0, 401)[:, None]
        if np.abs(qg - qs).max() < 0.1 or not np.all(DEFAULT_LIMITS.admits(qs + s * (qg - qs))):
            continue
        tau = rng.uniform(0.05, 3.0, 3)
        traj = time_optimal(LinePath(qs, qg), tau, arm.robot.inverse_dynamics)
        assert traj.report.attempts == 1 and traj.report.backoff == 0.0
        q, qd, qdd = traj.sample(np.linspace(0.0, traj.duration, 20_001))
        ratio = np.abs(analytic.inverse_dynamics_batch(arm.params, q, qd, qdd)).max(axis=0) / tau
        assert ratio.max() <= 1.0 + 1e-9  # never above a limit
        assert ratio.max() >= 1.0 - TORQUE_TOLERANCE  # and at the binding one: the limits handed to toppra are tau
        done += 1


#: Bad arguments of time_optimal: (class, what, the arguments changed, words the message must hold).
BAD_TOPPRA = [
    ("wrong object", "path 42", {"path": 42}, ["path"]),
    ("wrong object", "dynamics as text", {"inverse_dynamics": "rnea"}, ["callable"]),
    ("wrong shape", "two limits", {"tau_max": [1.0, 1.0]}, ["tau_max", "three limits"]),
    ("wrong shape", "limits as rows", {"tau_max": np.ones((2, 3))}, ["tau_max"]),
    ("wrong shape", "dynamics of two torques", {"inverse_dynamics": lambda q, qd, qdd: np.zeros(2)}, ["three torques"]),
    ("complex", "complex limit", {"tau_max": np.array([1 + 1j, 1, 1])}, ["tau_max", "complex"]),
    ("complex", "complex rate limit", {"vel_max": [1j, 1, 1]}, ["vel_max", "complex"]),
    ("complex", "complex torques", {"inverse_dynamics": lambda q, qd, qdd: np.zeros(3) + 1j}, ["complex"]),
    ("NaN or infinite", "NaN limit", {"tau_max": [1.0, float("nan"), 1.0]}, ["tau_max[1]"]),
    ("NaN or infinite", "scalar NaN limit", {"tau_max": float("nan")}, ["tau_max"]),
    ("NaN or infinite", "NaN rate limit", {"vel_max": [np.nan, 1.0, 1.0]}, ["vel_max[0]"]),
    ("NaN or infinite", "NaN torques", {"inverse_dynamics": lambda q, qd, qdd: np.full(3, np.nan)}, ["not finite"]),
    ("NaN or infinite", "NaN torques away from rest",
     {"inverse_dynamics": lambda q, qd, qdd: np.where(np.abs(qdd).max() > 0, np.nan, 0.0) + np.zeros(3)},
     ["not finite"]),
    ("text or flag", "limits as text", {"tau_max": "high"}, ["tau_max", "text"]),
    ("text or flag", "float grid", {"grid_points": 50.0}, ["grid_points"]),
    ("text or flag", "boolean grid", {"grid_points": True}, ["grid_points"]),
    ("out of range", "negative limit", {"tau_max": [1.0, -1.0, 1.0]}, ["tau_max[1]"]),
    ("out of range", "zero rate limit", {"vel_max": [1.0, 0.0, 1.0]}, ["vel_max[1]"]),
    ("out of range", "three grid points", {"grid_points": 3}, ["grid_points"]),
    ("out of range", "a billion grid points", {"grid_points": 10**9}, ["grid_points", "at most"]),
    ("out of range", "a billion check samples", {"n_check": 10**9}, ["n_check", "at most"]),
]


@pytest.mark.parametrize(("kind", "what", "change", "words"), BAD_TOPPRA, ids=[f"{k}: {w}" for k, w, *_ in BAD_TOPPRA])
def test_bad_time_optimal_inputs_are_refused_in_one_line(kind, what, change, words):
    """Every bad argument of time_optimal raises TimingError naming it and the fix (NaN torques too)."""
    args = {"path": LinePath([0, 1, 2], [1, 0, 2]), "tau_max": [1.0, 1.0, 1.0],
            "inverse_dynamics": idyn(TABLE_I)} | change
    with pytest.raises(TimingError) as err:
        time_optimal(**args)
    assert_clean_error(err.value, *words)


@pytest.mark.parametrize("coulomb, viscous", [(0.05, 0.0), (0.0, 0.5), (0.05, 0.05), (0.0, 2.0)])
def test_friction_is_held_within_the_limits(coulomb, viscous):
    """With joint friction the rigid torques plus the friction bind the limits (Coulomb exact, viscous by the
    tangent bound), so the motion is slower than without; the dense check measures the full friction."""
    from zrm_pin.model.hardware import Friction
    from zrm_pin.simulation.friction import tree_coefficients
    from zrm_pin.timing import MotorFriction, with_friction

    arm = Arm.exact().with_friction(Friction(coulomb, viscous))
    path = LinePath([1.753, 3.68, 2.281], [1.583, 4.12, 3.203])
    f = MotorFriction(arm.robot.S, *tree_coefficients(arm, arm.friction))
    tau = np.ones(3)
    bare = time_optimal(path, tau, arm.robot.inverse_dynamics)
    traj = time_optimal(path, tau, arm.robot.inverse_dynamics, friction=f)
    ratio = float(np.max(peak_torques(traj, with_friction(arm.robot.inverse_dynamics, f)) / tau))
    assert 1.0 - UNBOUND_MARGIN <= ratio <= 1.0 + TORQUE_TOLERANCE
    assert traj.duration > bare.duration
    rigid = peak_torques(traj, arm.robot.inverse_dynamics)  # friction opposes the accelerating and helps the braking
    assert np.max(np.abs(rigid - peak_torques(traj, with_friction(arm.robot.inverse_dynamics, f)))) > 0.01


def test_coulomb_friction_that_leaves_nothing_is_named():
    """Coulomb friction and gravity that take a motor's whole limit at some point are the error's reason."""
    from zrm_pin.model.hardware import Friction
    from zrm_pin.simulation.friction import tree_coefficients
    from zrm_pin.timing import MotorFriction

    arm = Arm.exact().with_friction(Friction(0.2, 0.0))  # motor 1 feels 5 x 0.2 N m on this path
    path = LinePath([1.753, 3.68, 2.281], [1.583, 4.12, 3.203])
    f = MotorFriction(arm.robot.S, *tree_coefficients(arm, arm.friction))
    with pytest.raises(TimingError, match=r"motor 1 needs 1 N m for the joints' Coulomb friction and gravity alone"):
        time_optimal(path, np.ones(3), arm.robot.inverse_dynamics, friction=f)


def test_coulomb_friction_that_leaves_nothing_carries_the_motor_torque_and_limit():
    """The Coulomb refusal carries the motor, the s and configuration of the path, and the gravity plus Coulomb
    torque there, at the motor's limit."""
    from zrm_pin.model.hardware import Friction
    from zrm_pin.simulation.friction import tree_coefficients
    from zrm_pin.timing import MotorFriction

    arm = Arm.exact().with_friction(Friction(0.2, 0.0))
    path = LinePath([1.753, 3.68, 2.281], [1.583, 4.12, 3.203])
    f = MotorFriction(arm.robot.S, *tree_coefficients(arm, arm.friction))
    with pytest.raises(TimingError, match="Coulomb friction and gravity alone") as err:
        time_optimal(path, np.ones(3), arm.robot.inverse_dynamics, friction=f)
    e = err.value
    np.testing.assert_array_equal(e.q, path(e.s))
    z = np.zeros(3)
    held = arm.robot.inverse_dynamics(path(e.s), z, z) + f.coulomb_along(path(np.array([e.s]), 1))[0]
    assert e.motor == 0 and e.upper == 1.0
    assert e.value == pytest.approx(abs(held[0]), rel=1e-9) and e.value >= e.upper * (1 - 1e-9)
