"""Tests of zrm_pin.timing: quintic and TOPPRA timings of joint paths."""

from __future__ import annotations

import dataclasses
import functools
import logging

import numpy as np
import pytest

from zrm_pin.errors import TimingError
from zrm_pin.model.analytic import gravity_coefficients, inverse_dynamics, mass_matrix, mass_matrix_diagonal
from zrm_pin.model.design import solve_balance
from zrm_pin.model.parameters import TABLE_I, Params
from zrm_pin.planning import LinePath
from zrm_pin.timing import (
    QUINTIC_FLOOR,
    TORQUE_TOLERANCE,
    Trajectory,
    matched_quintic,
    max_limit_excess,
    peak_torques,
    quintic,
    sampled_torques,
    time_optimal,
)

#: Dense samples used by the tests themselves (not the count time_optimal checks with).
N_TEST = 4999


def exact_design(p: Params) -> Params:
    """Return ``p`` with the lc of Eq. (10) nearest to its own lc."""
    return solve_balance(p, near=p.lc)


def idyn(p: Params):
    """Return the analytic inverse dynamics of ``p`` as a (q, qd, qdd) -> tau callable."""
    return functools.partial(inverse_dynamics, p)


#: Table I with link 1's CM moved to its joint: motor 1 must hold about 15 N m against gravity.
UNBALANCED = dataclasses.replace(TABLE_I, lc=(0.0,) + TABLE_I.lc[1:])


class WavyPath:
    """A curved test path: a line plus a sine bump, q = q0 + s d + a sin(w s)."""

    dof = 3
    path_interval = np.array([0.0, 1.0])

    def __init__(self, q0, q1, a, w):
        self.q0 = np.asarray(q0, float)
        self.d = np.asarray(q1, float) - self.q0
        self.a = np.asarray(a, float)
        self.w = float(w)

    def __call__(self, s, order=0):
        s = np.atleast_1d(np.asarray(s, float))[:, None]
        if order == 0:
            return self.q0 + s * self.d + self.a * np.sin(self.w * s)
        if order == 1:
            return self.d + self.a * self.w * np.cos(self.w * s)
        return -self.a * self.w**2 * np.sin(self.w * s)


def random_lines(seed: int, count: int):
    """Yield ``count`` random lines and torque limits [N m] from a seeded generator."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q0 = rng.uniform(-np.pi, np.pi, 3)
        yield LinePath(q0, q0 + rng.uniform(-1.5, 1.5, 3)), rng.uniform(0.5, 3.0, 3)


@pytest.fixture(autouse=True)
def _quiet_toppra():
    """Silence toppra's warnings during the tests."""
    logger = logging.getLogger("toppra")
    level = logger.level
    logger.setLevel(logging.ERROR)
    yield
    logger.setLevel(level)


# --------------------------------------------------------------------------- quintic


def test_quintic_rest_to_rest():
    """A quintic trajectory starts and ends at rest at the path's end points and lasts its duration."""
    path = LinePath([0.1, 2.0, -1.0], [1.2, 1.5, 0.3])
    traj = quintic(path, 1.5)
    assert traj.duration == 1.5
    q, qd, qdd = traj.sample([0.0, 1.5, 2.0, -1.0])
    np.testing.assert_allclose(q[0], path.q_start, atol=1e-15)
    np.testing.assert_allclose(q[1], path.q_goal, atol=1e-15)
    np.testing.assert_allclose(q[2], path.q_goal, atol=1e-15)  # held after T
    np.testing.assert_allclose(q[3], path.q_start, atol=1e-15)  # held before 0
    assert np.all(qd == 0.0) and np.all(qdd == 0.0)
    t = traj.dense_times(1001)
    assert t[0] == 0.0 and t[-1] == 1.5 and len(t) == 1001
    assert len(traj.dense_times(per_second=100)) == 151
    s = traj.s(t)
    assert np.all(np.diff(s) >= 0) and s[-1] == 1.0
    # peak path acceleration 10/sqrt(3) / T^2 and peak velocity 15/8 / T
    assert np.max(traj.sdd(t)) == pytest.approx(10 / np.sqrt(3) / 1.5**2, rel=1e-5)
    assert np.max(traj.sd(t)) == pytest.approx(15 / 8 / 1.5, rel=1e-6)


def test_quintic_derivatives_consistent():
    """The quintic's qd and qdd are the time derivatives of its q (central differences)."""
    traj = quintic(WavyPath([0, 1, 2], [1, 0, 2.5], [0.2, -0.1, 0.3], 5.0), 2.0)
    t = np.linspace(0.1, 1.9, 50)
    h = 1e-5
    q_p, qd_p, _ = traj.sample(t + h)
    q_m, qd_m, _ = traj.sample(t - h)
    _, qd, qdd = traj.sample(t)
    np.testing.assert_allclose((q_p - q_m) / (2 * h), qd, atol=1e-8)
    np.testing.assert_allclose((qd_p - qd_m) / (2 * h), qdd, atol=1e-6)


@pytest.mark.parametrize("duration", [0.0, -1.0, float("nan"), float("inf"), "x", None])
def test_quintic_bad_duration(duration):
    """A non-finite or non-positive duration raises TimingError."""
    with pytest.raises(TimingError, match="duration"):
        quintic(LinePath([0, 0, 0], [1, 1, 1]), duration)


# --------------------------------------------------------------------------- TOPPRA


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
    assert traj.info["attempts"] >= 2  # the first, 11-point solution overshot and was refined
    assert traj.info["history"][0][2] > TORQUE_TOLERANCE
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
            assert slow.info["peak_ratio"] == pytest.approx(1.0, abs=1e-6)
            assert fast.duration < 0.95 * slow.duration


def test_matched_quintic_hits_target():
    """matched_quintic returns the quintic whose worst peak torque ratio to the target is 1."""
    inv = idyn(UNBALANCED)
    path = LinePath([0.2, 1.9, 3.0], [1.0, 1.2, 2.0])
    target = np.array([20.0, 1.0, 1.5])
    traj = matched_quintic(path, target, inv)
    peaks = peak_torques(traj, inv, n=N_TEST)
    assert np.max(peaks / target) == pytest.approx(1.0, abs=1e-5)
    assert max_limit_excess(quintic(path, 0.99 * traj.duration), inv, target, n=N_TEST) > 0.0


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


def test_base_moment_zero_on_plane():
    """Along any timing of a line on the reactionless plane the exact design's base moment is ~0."""
    params = exact_design(TABLE_I)
    assert np.max(np.abs(gravity_coefficients(params))) < 1e-12
    H = mass_matrix(params, [0.3, 1.1, 2.5])
    assert np.max(np.abs(H - np.diag(np.diag(H)))) < 1e-12
    h = mass_matrix_diagonal(params)
    lam = np.array([1.0, h[1] / h[0], h[2] / h[0]])
    inv = idyn(params)
    rng = np.random.default_rng(2)
    for _ in range(2):
        q0 = rng.uniform(-np.pi, np.pi, 3)
        d = rng.normal(size=3)
        d -= lam * (lam @ d) / (lam @ lam)  # in the plane lam . q = b
        path = LinePath(q0, q0 + 1.2 * d / np.linalg.norm(d))
        b = lam @ q0
        for traj in (quintic(path, 1.5), time_optimal(path, [2.0, 0.5, 0.5], inv)):
            t, tau = sampled_torques(traj, inv, n=2001)
            q, _, _ = traj.sample(t)
            assert np.max(np.abs(q @ lam - b)) < 1e-12
            assert np.max(np.abs(tau.sum(axis=1))) < 1e-10 * np.max(np.abs(tau))


def test_limits_that_never_bind_are_refused():
    """Limits so large that toppra's own speed cap sets the duration raise TimingError, not a wrong optimum."""
    path, tau = next(random_lines(seed=7, count=1))
    inv = idyn(TABLE_I)
    assert time_optimal(path, 1e3 * tau, inv).duration < time_optimal(path, tau, inv).duration  # still binding
    with pytest.raises(TimingError, match="no limit binds"):
        time_optimal(path, 1e9 * tau, inv)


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


def test_trajectory_is_exported_type():
    """quintic and time_optimal both return Trajectory objects with the duration of their scaling."""
    path = LinePath([0, 1, 2], [1, 0, 2])
    for traj in (quintic(path, 2.0), time_optimal(path, [1.0, 1.0, 1.0], idyn(TABLE_I), grid_points=21)):
        assert isinstance(traj, Trajectory)
        assert traj.duration == traj.scaling.duration > 0


def _toppra_cases():
    """Yield (constraints factory, path, grid) triples covering torque, velocity and infeasible problems."""
    import toppra.constraint as tconstraint

    from zrm_pin.model.analytic import InverseDynamicsFunction
    from zrm_pin.timing import _batch_torque_constraint, _checked_inverse_dynamics, _toppra_path

    inv = _checked_inverse_dynamics(InverseDynamicsFunction(UNBALANCED))
    interp = tconstraint.DiscretizationType.Interpolation

    def torque(lim, batch=True):
        kind = _batch_torque_constraint() if batch else tconstraint.JointTorqueConstraint
        return lambda: [kind(inv, np.column_stack([-np.asarray(lim), lim]), np.zeros(3),
                             discretization_scheme=interp)]

    def with_velocity(lim, vel):
        return lambda: torque(lim)() + [tconstraint.JointVelocityConstraint(np.column_stack([-vel, vel]))]

    wavy = _toppra_path(WavyPath([0.3, 1.0, -0.5], [1.0, 0.2, 0.4], [0.4, -0.3, 0.2], 9.0))
    for path, tau in random_lines(seed=21, count=3):
        tau = tau + np.array([20.0, 0.0, 0.0])
        yield torque(tau), _toppra_path(path), 31
        yield torque(tau, batch=False), _toppra_path(path), 11
        yield with_velocity(tau, np.array([0.3, 0.2, 0.4])), _toppra_path(path), 51
    yield torque([22.0, 1.5, 1.0]), wavy, 21
    yield torque([22.0, 1.5, 1.0]), wavy, 201
    yield torque([1e-3, 1.0, 1.0]), wavy, 21  # cannot hold the arm: no timing


def test_seidel_toppra_equals_toppra():
    """time_optimal's TOPPRA, built without the solver search, gives stock toppra's results bit for bit."""
    import toppra.algorithm as talgo

    from zrm_pin.timing import _seidel_toppra

    failures = 0
    for make, path, n in _toppra_cases():
        grid = np.linspace(0.0, 1.0, n)
        ref = talgo.TOPPRA(make(), path, gridpoints=grid, solver_wrapper="seidel",
                           parametrizer="ParametrizeConstAccel")
        ours = _seidel_toppra()(make(), path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        out_ref, out_ours = ref.compute_trajectory(0.0, 0.0), ours.compute_trajectory(0.0, 0.0)
        assert ours.problem_data.return_code == ref.problem_data.return_code
        assert (out_ref is None) == (out_ours is None)
        if out_ref is None:
            failures += 1
            continue
        np.testing.assert_array_equal(ours.problem_data.K, ref.problem_data.K)
        np.testing.assert_array_equal(ours.problem_data.sd_vec, ref.problem_data.sd_vec)
        np.testing.assert_array_equal(ours.problem_data.sdd_vec, ref.problem_data.sdd_vec)
        assert out_ours.duration == out_ref.duration
        np.testing.assert_array_equal(ours.compute_controllable_sets(0.1, 0.2), ref.compute_controllable_sets(0.1, 0.2))
    assert failures == 1  # the infeasible case failed in both


@pytest.mark.parametrize("batched", [True, False], ids=["batch", "per-state"])
def test_reported_excess_is_max_limit_excess(batched):
    """time_optimal's reported torque and velocity excess equal max_limit_excess and |qd| / vel_max on its samples."""
    from zrm_pin.model.analytic import InverseDynamicsFunction

    inv = InverseDynamicsFunction(UNBALANCED) if batched else idyn(UNBALANCED)
    path, tau = next(random_lines(seed=13, count=1))
    tau = tau + np.array([20.0, 0.0, 0.0])
    vmax = np.array([0.4, 0.3, 0.5])
    traj = time_optimal(path, tau, inv, vel_max=vmax, grid_points=21)
    t = traj.dense_times(traj.info["n_check"])
    assert traj.info["torque_excess"] == max_limit_excess(traj, inv, tau, times=t)
    _, qd, _ = traj.sample(t)
    assert traj.info["velocity_excess"] == max(0.0, float(np.max(np.max(np.abs(qd), axis=0) / vmax)) - 1.0)
