"""Tests of zrm_pin.planning.rns: the momentum row and the reaction-free tip line."""

from __future__ import annotations

import re

import numpy as np
import pytest

from zrm_pin import Arm, PlanningError
from zrm_pin.model import analytic
from zrm_pin.planning import cartesian_line, endpoints, forward_kinematics, pose_constant, rns_cartesian_line, rns_rank

POINT_A, POINT_B = (0.50, 0.50), (0.55, 0.90)


@pytest.mark.parametrize("name", ["table-i", "exact"])
def test_the_multibody_momentum_row_is_appendix_a_column_sums(name):
    """The momentum row from Pinocchio's centroidal map equals 1^T H(q) of Appendix A at random configurations."""
    arm = Arm.design(name)
    rng = np.random.default_rng(7)
    for q in rng.uniform(-np.pi, np.pi, (50, 3)):
        np.testing.assert_allclose(arm.robot.momentum_row(q), analytic.mass_matrix(arm.params, q).sum(axis=0),
                                   atol=1e-12)
    if name == "table-i":
        rows = np.array([arm.robot.momentum_row(q) for q in rng.uniform(-np.pi, np.pi, (20, 3))])
        assert np.ptp(rows, axis=0).max() > 1e-6  # Table I as printed: k(q) varies


def test_rns_path_derivatives_are_reaction_free_and_consistent():
    """Along the rns path of Table I, k(q)^T dq/ds = 0, d/ds(k^T dq/ds) = 0 (by finite differences) and dq/ds is
    the derivative of q(s) (by finite differences)."""
    arm = Arm.table_i().without_gravity()
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    path = rns_cartesian_line(arm, q_a, POINT_B, start=POINT_A)
    s = np.linspace(0.02, 0.98, 25)
    eps = 1e-5
    q, dq, ddq = path(s, 0), path(s, 1), path(s, 2)
    k = np.array([arm.robot.momentum_row(x) for x in q])
    assert np.abs(np.sum(k * dq, axis=1)).max() < 1e-14
    np.testing.assert_allclose((path(s + eps, 0) - path(s - eps, 0)) / (2 * eps), dq, atol=1e-7)
    np.testing.assert_allclose((path(s + eps, 1) - path(s - eps, 1)) / (2 * eps), ddq, atol=1e-5)
    dk = np.array([(arm.robot.momentum_row(x + eps * v) - arm.robot.momentum_row(x - eps * v)) / (2 * eps)
                   for x, v in zip(q, dq, strict=True)])
    assert np.abs(np.sum(dk * dq + k * ddq, axis=1)).max() < 1e-8
    assert np.ptp(pose_constant(arm, q)) > 1e-7  # it leaves every plane (by far more than rounding): k(q) varies


def test_rns_line_agrees_with_the_plane_line_on_the_exact_design():
    """On the exact design the rns path equals the plane's Cartesian line (IK continuation) to 1e-8 rad."""
    arm = Arm.exact().without_gravity()
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    s = np.linspace(0.0, 1.0, 201)
    rns = rns_cartesian_line(arm, q_a, POINT_B, start=POINT_A)(s, 0)
    assert np.abs(rns - cartesian_line(arm, q_a, POINT_B)(s, 0)).max() < 1e-8
    np.testing.assert_allclose(forward_kinematics(arm, rns[-1]), POINT_B, atol=1e-10)


def test_a_line_through_a_rank_loss_is_refused_where_it_happens():
    """A line past the fold of the exact design's plane is refused at the s and tip point of the rank loss, near
    where the plane's IK continuation fails, and the rank there is small, well above it at the start."""
    arm = Arm.exact().without_gravity().with_limits(alpha1=(0.01, 6.27), alpha2=(0.01, 6.27), margin=0.0)
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    goal = (1.2, 0.3)
    with pytest.raises(PlanningError, match="rank loss of") as err:
        rns_cartesian_line(arm, q_a, goal)
    text = str(err.value)
    assert "\n" not in text
    s, x, y = (float(v) for v in re.search(r"at s = ([\d.]+), tip point \(([-\d.]+), ([-\d.]+)\)", text).groups())
    np.testing.assert_allclose((x, y), np.add(POINT_A, s * np.subtract(goal, POINT_A)), atol=1e-4)
    with pytest.raises(PlanningError, match="workspace boundary") as plane_err:
        cartesian_line(arm, q_a, goal)
    s_plane = float(re.search(r"at s = ([\d.]+)", str(plane_err.value)).group(1))
    assert abs(s - s_plane) < 0.02
    assert rns_rank(arm, q_a) > 0.05
    before = rns_cartesian_line(arm, q_a, tuple(np.add(POINT_A, 0.9 * s * np.subtract(goal, POINT_A))))
    assert before.sigma_min > 1e-3


def test_a_rank_loss_or_a_joint_limit_is_carried_with_where_it_happens():
    """The rank loss carries the rank_tol it fell below and the singular value below it, at s and the line's point
    there; a joint limit carries the limit and the configuration, which reaches the line's point and breaks it."""
    arm = Arm.exact().without_gravity().with_limits(alpha1=(0.01, 6.27), alpha2=(0.01, 6.27), margin=0.0)
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    goal = (1.2, 0.3)
    for tol in (1e-3, 2e-3):
        with pytest.raises(PlanningError, match="rank loss of") as err:
            rns_cartesian_line(arm, q_a, goal, rank_tol=tol)
        e = err.value
        assert e.limit == "rank_tol" and e.lower == tol and 0 <= e.value < tol and e.q is None
        assert f"at s = {e.s:.4f}, tip point ({e.point[0]:.4f}, {e.point[1]:.4f}) m" in str(e)
        np.testing.assert_allclose(e.point, np.add(POINT_A, e.s * np.subtract(goal, POINT_A)), atol=1e-12)
    table = Arm.table_i()
    q_t = endpoints(table, POINT_A, POINT_B, 2.4).q_start
    with pytest.raises(PlanningError, match="reaches a joint limit") as err:
        rns_cartesian_line(table, q_t, (0.2, 0.9))
    e = err.value
    q = np.array(e.q)
    np.testing.assert_allclose(forward_kinematics(table, q), e.point, atol=1e-8)
    assert table.limits.breach(q) == (e.joint, e.value, e.lower, e.upper) and not e.lower <= e.value <= e.upper


def test_a_start_configuration_off_the_start_point_is_refused():
    """rns_cartesian_line refuses a start configuration that does not reach the start point, in one line."""
    arm = Arm.table_i().without_gravity()
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    with pytest.raises(PlanningError, match=r"from the start point \(0\.5000, 0\.5010\) m") as err:
        rns_cartesian_line(arm, q_a, POINT_B, start=(0.5, 0.501))
    assert "\n" not in str(err.value)


def test_a_start_configuration_off_the_start_point_carries_both():
    """The refused start configuration and the start point it misses are carried as the message gives them."""
    arm = Arm.table_i().without_gravity()
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    with pytest.raises(PlanningError) as err:
        rns_cartesian_line(arm, q_a, POINT_B, start=(0.5, 0.501))
    assert err.value.q == tuple(q_a) and err.value.point == (0.5, 0.501)
    assert np.hypot(*(forward_kinematics(arm, q_a) - err.value.point)) > 1e-4


def _rk4_reference(arm, q0, goal, steps):
    """The line by the project's RK4 step on Pinocchio's momentum row (the fixed-step integration, no harmonics)."""
    from zrm_pin._integrate import rk4_step
    from zrm_pin.planning.rns import DEFAULT_GAIN
    from zrm_pin.planning.rns_rates import line_rate

    p0 = forward_kinematics(arm, q0)
    d = np.subtract(goal, p0)
    s = np.linspace(0.0, 1.0, steps + 1)
    qs = [np.asarray(q0, dtype=float)]
    for k in range(steps):
        qs.append(rk4_step(lambda q, si: line_rate(arm, q, si, p0, d, DEFAULT_GAIN, np.zeros(2))[0], qs[-1], s[k],
                           s[1] - s[0]))
    return s, np.array(qs), p0, d


def test_the_line_is_a_fine_fixed_step_integration_within_1e_11():
    """On Table I the line (DOP853, the row's harmonics) is 4000 RK4 steps on Pinocchio's row within 1e-11 rad at
    every RK4 knot, its tip within 1e-11 m of the straight line at 2001 points, and it ends at B within 1e-11 m, in
    far fewer steps than the 800 it once took."""
    arm = Arm.table_i().without_gravity()
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    path = rns_cartesian_line(arm, q_a, POINT_B, start=POINT_A)
    s_ref, q_ref, p0, d = _rk4_reference(arm, q_a, POINT_B, 4000)
    assert np.abs(path(s_ref, 0) - q_ref).max() <= 1e-11
    s = np.linspace(0.0, 1.0, 2001)
    off = forward_kinematics(arm, path(s, 0)) - p0
    assert np.abs(d[0] * off[:, 1] - d[1] * off[:, 0]).max() / np.hypot(*d) <= 1e-11
    assert np.hypot(*(forward_kinematics(arm, path(1.0, 0)) - POINT_B)) <= 1e-11
    assert np.abs(path.q_knots - path(path.s_knots, 0)).max() == 0.0
    assert 2 <= len(path.s_steps) - 1 < 100 and path.s_steps[0] == 0.0 and path.s_steps[-1] == 1.0


def _arms_with_hardware():
    from zrm_pin import Motors, Payload

    rng = np.random.default_rng(11)
    return {"table-i": Arm.table_i().without_gravity(),
            "payload": Arm.exact(gravity=False).with_payload(Payload(0.5, 2e-3, (0.03, -0.02))),
            "motors": Arm.table_i().without_gravity().with_motors(
                Motors(tuple(rng.uniform(1e-5, 5e-4, 3)), tuple(rng.uniform(5.0, 100.0, 3))))}


@pytest.mark.parametrize("name", ["table-i", "payload", "motors"])
def test_the_harmonic_rates_are_pinocchios_point_by_point(name):
    """With a payload off link 9's axis or geared rotors too, the momentum row's harmonics give Pinocchio's row, the
    ODE's rates and d2q/ds2 (Pinocchio's momentum drift) at random states, and the integrator's float rate is the
    vectorised one, all to rounding."""
    from zrm_pin.planning.rns_rates import HarmonicRates, flow_derivative, line_rate, rates_of

    arm = _arms_with_hardware()[name]
    rng = np.random.default_rng(3)
    q = rng.uniform(-np.pi, np.pi, (40, 3))
    s = rng.uniform(0.0, 1.0, 40)
    p0, d = np.array([0.5, 0.5]), np.array([0.05, 0.4])
    rates = rates_of(arm, p0, d, 1.0, np.zeros(2))
    assert isinstance(rates, HarmonicRates)
    k = np.array([arm.robot.momentum_row(x) for x in q])
    scale = np.abs(k).max()
    np.testing.assert_allclose(rates.matrices(q)[:, 2], k, rtol=0, atol=1e-14 * scale)
    f, A = rates.rates(q, s)
    f_pin = np.array([line_rate(arm, x, si, p0, d, 1.0, np.zeros(2))[0] for x, si in zip(q, s, strict=True)])
    np.testing.assert_allclose(f, f_pin, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(np.array([rates.rate(si, x) for x, si in zip(q, s, strict=True)]), f,
                               rtol=1e-10, atol=1e-12)
    dd = rates.flow(q, f, A)
    dd_pin = np.array([flow_derivative(arm, x, fi, Ai, d, 1.0) for x, fi, Ai in zip(q, f, A, strict=True)])
    np.testing.assert_allclose(dd, dd_pin, rtol=1e-9, atol=1e-10 * np.abs(dd_pin).max())
    assert np.abs(np.einsum("ni,ni->n", k, f)).max() <= 1e-12 * scale * np.abs(f).max()


def test_a_row_that_is_no_first_harmonic_is_evaluated_through_pinocchio(monkeypatch):
    """A momentum row with a second harmonic is not fitted: the line then evaluates the row point by point, and
    keeps that row's momentum k . dq/ds at rounding along the path."""
    from zrm_pin.planning.rns_rates import Rates, rates_of

    arm = Arm.table_i().without_gravity()
    robot = arm.robot
    true_row = robot.momentum_row
    monkeypatch.setattr(robot, "momentum_row", lambda q: true_row(q) + 1e-3 * np.cos(2.0 * (q[1] - q[0])))
    assert robot.momentum_harmonics() is None
    rates = rates_of(arm, np.array([0.5, 0.5]), np.array([0.05, 0.4]), 1.0, np.zeros(2))
    assert type(rates) is Rates
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    path = rns_cartesian_line(arm, q_a, POINT_B, start=POINT_A, rtol=1e-8)
    s = np.linspace(0.0, 1.0, 21)
    k = np.array([robot.momentum_row(x) for x in path(s, 0)])
    assert np.abs(np.sum(k * path(s, 1), axis=1)).max() < 1e-14


def test_the_path_is_the_integrators_dense_output():
    """q(s) is DOP853's own dense output, step by step, to rounding; a dense output without its coefficients (RK45's)
    is fitted through eight points of the step to rounding too."""
    from scipy.integrate import DOP853, RK45
    from scipy.interpolate import PPoly

    from zrm_pin.planning.rns import _step_polynomial

    rng = np.random.default_rng(2)
    for method in (DOP853, RK45):
        solver = method(lambda t, y: np.array([np.cos(3 * t) * y[1], -y[0], 0.5 * y[2] * np.sin(t)]), 0.0,
                        np.array([1.0, 0.3, -2.0]), 2.0, rtol=1e-10, atol=1e-12)
        while solver.status == "running":
            solver.step()
            step = solver.dense_output()
            poly = PPoly(_step_polynomial(step)[:, None, :], np.array([step.t_old, step.t]))
            t = rng.uniform(step.t_old, step.t, 20)
            np.testing.assert_allclose(poly(t), step(t).T, rtol=0, atol=1e-13)


def test_the_kept_evaluation_gives_a_fresh_evaluations_numbers():
    """The path keeps the last s's evaluation: each order asked for in any order, or after other points, is bit for
    bit what a new path of the same line gives."""
    arm = Arm.table_i().without_gravity()
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    s, other = np.linspace(0.0, 1.0, 37), np.array([0.1, 0.7])
    one, two = (rns_cartesian_line(arm, q_a, POINT_B) for _ in range(2))
    first = [one(s, k) for k in (0, 1, 2)]
    second = [two(s, k) for k in (2, 0, 1)]
    for a, b in zip(first, (second[1], second[2], second[0]), strict=True):
        assert np.array_equal(a, b)
    one(other, 1)
    first[1][0] += 1.0  # the caller's arrays are its own
    assert np.array_equal(one(s, 1), second[2]) and np.array_equal(one(0.25, 2), two(np.array([0.25]), 2)[0])


def test_the_smallest_singular_value_is_the_rank_met_at_the_check_points():
    """sigma_min is the smallest rns_rank at the check points and step ends of the line."""
    arm = Arm.table_i().without_gravity()
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    path = rns_cartesian_line(arm, q_a, POINT_B)
    ranks = [rns_rank(arm, q) for q in np.vstack([path.q_knots, path(path.s_steps, 0)])]
    assert path.sigma_min == pytest.approx(min(ranks), rel=1e-12)


@pytest.mark.parametrize("rtol", [0.0, 1e-14, 0.01, float("nan"), "tight"])
def test_a_bad_integration_tolerance_is_refused_in_one_line(rtol):
    """An rtol outside its range, not finite or not a number is refused with a message naming rtol."""
    arm = Arm.table_i().without_gravity()
    q_a = endpoints(arm, POINT_A, POINT_B, 2.4).q_start
    with pytest.raises(PlanningError, match="rtol") as err:
        rns_cartesian_line(arm, q_a, POINT_B, rtol=rtol)
    assert "\n" not in str(err.value)
