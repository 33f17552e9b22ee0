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
