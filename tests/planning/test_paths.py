"""Tests of zrm_pin.planning.paths: joint lines, via splines and Cartesian lines on a plane."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.errors import PlanningError
from zrm_pin.limits import DEFAULT_LIMITS, angles_from_relative
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant
from zrm_pin.planning.paths import LinePath, via_spline
from zrm_pin.planning.reach import endpoints

ARM = Arm.table_i()
A = (0.50, 0.50)
B = (0.55, 0.90)



def test_via_spline_stays_on_plane():
    """A via spline through points of one plane stays on it exactly, with derivatives tangent to it."""
    e = endpoints(ARM, A, B, 2.4)
    mid = ik_on_plane(ARM, (0.62, 0.72), 2.4)[0].q
    sp = via_spline(ARM, [e.q_start, mid, e.q_goal])
    s = np.linspace(0, 1, 501)
    assert np.abs(pose_constant(ARM, sp.q(s)) - 2.4).max() < 1e-12
    assert np.abs(pose_constant(ARM, sp.dq(s))).max() < 1e-12
    assert np.abs(pose_constant(ARM, sp.ddq(s))).max() < 1e-12
    assert np.allclose(sp.q(0.0), e.q_start) and np.allclose(sp.q(1.0), e.q_goal)
    assert np.allclose(forward_kinematics(ARM, sp.q(sp.knots[1])), (0.62, 0.72), atol=1e-12)
    sp.check_limits(DEFAULT_LIMITS)


def test_via_spline_rejects_mixed_planes():
    """Via points on different planes raise PlanningError giving the b spread."""
    qa = ik_on_plane(ARM, A, 2.4)[0].q
    qb = ik_on_plane(ARM, B, 2.5)[0].q
    with pytest.raises(PlanningError, match="different planes"):
        via_spline(ARM, [qa, qb])
    with pytest.raises(PlanningError, match="shape"):
        via_spline(ARM, [qa])


def test_cartesian_line_tracks_line_on_plane():
    """The Cartesian-line path is straight in x-y, on the plane, and its derivatives are consistent."""
    from zrm_pin.planning import cartesian_line

    qa, _ = endpoints(ARM, A, B, 2.4)
    path = cartesian_line(ARM, qa, B)
    s = np.linspace(0, 1, 101)
    p = forward_kinematics(ARM, path.q(s))
    expected = np.array(A) + s[:, None] * (np.array(B) - np.array(A))
    assert np.abs(p - expected).max() < 1e-12
    assert np.abs(pose_constant(ARM, path.q(s)) - 2.4).max() < 1e-12
    h = 1e-6
    sm = np.linspace(0.1, 0.9, 5)
    assert np.allclose((path.q(sm + h) - path.q(sm - h)) / (2 * h), path.dq(sm), atol=1e-7)
    assert np.allclose((path.dq(sm + h) - path.dq(sm - h)) / (2 * h), path.ddq(sm), atol=1e-6)
    assert path.q(0.5).shape == (3,)


def test_cartesian_line_reports_where_it_fails():
    """A line that leaves the limits raises PlanningError naming the limit, s and the point."""
    from zrm_pin.planning import cartesian_line

    qa, _ = endpoints(ARM, A, B, 2.4)
    with pytest.raises(PlanningError, match=r"at s = 0\.\d+, point \("):
        cartesian_line(ARM, qa, (1.2, 0.3))
    bad = angles_from_relative(0.0, 2.0, math.pi)
    with pytest.raises(PlanningError, match="outside the limits"):
        cartesian_line(ARM, bad, B)


@pytest.mark.parametrize("goal", [(1.2, 0.3), (0.2, 0.9), (0.1, 0.5)], ids=["alpha2", "alpha1", "O-P-U-T"])
def test_a_line_that_meets_a_joint_limit_carries_the_limit_and_where(goal):
    """A straight line stopped by a joint limit carries s, the tip point of the line at s, the plane, and the
    configuration there, which is on the plane, reaches that point and breaks the limit the error names."""
    from zrm_pin.planning import cartesian_line

    qa, _ = endpoints(ARM, A, B, 2.4)
    with pytest.raises(PlanningError, match="reaches a joint limit") as err:
        cartesian_line(ARM, qa, goal)
    e = err.value
    assert 0.0 < e.s < 1.0 and e.b == pytest.approx(2.4, abs=1e-12)
    np.testing.assert_allclose(e.point, np.add(A, e.s * np.subtract(goal, A)), atol=1e-12)
    q = np.array(e.q)
    np.testing.assert_allclose(forward_kinematics(ARM, q), e.point, atol=1e-9)
    assert abs(pose_constant(ARM, q) - 2.4) < 1e-12
    assert not ARM.limits.admits(q) and ARM.limits.breach(q) == (e.joint, e.value, e.lower, e.upper)
    assert f"({ARM.limits.violation(q)})" in str(e)


def test_a_start_or_path_outside_the_limits_carries_the_configuration_and_the_limit():
    """cartesian_line's start outside the limits and JointPath.check_limits carry the configuration at fault and
    the limit it breaks (its relative angle and bounds), where the message names them."""
    from zrm_pin.limits import relative_angles
    from zrm_pin.planning import cartesian_line

    bad = angles_from_relative(0.0, 2.0, math.pi)
    with pytest.raises(PlanningError, match="outside the limits") as err:
        cartesian_line(ARM, bad, B)
    e = err.value
    assert e.q == tuple(bad) and e.joint == "alpha2"
    assert (e.value, e.lower, e.upper) == pytest.approx((math.pi, *DEFAULT_LIMITS.alpha2))
    line = LinePath([1.75, 2.95, 3.90], [1.6, 3.3, 3.95])
    with pytest.raises(PlanningError, match="the path leaves the limits") as err:
        line.check_limits(DEFAULT_LIMITS, 101)
    e = err.value
    np.testing.assert_array_equal(e.q, line.q(e.s))
    a1, a2 = relative_angles(e.q, wrap=True)
    assert e.value == {"alpha1": a1, "alpha2": a2}[e.joint] and not e.lower <= e.value <= e.upper
    assert f"at s = {e.s:.4f}: {e.joint} = {e.value:.4f}" in str(e)


def test_paths_reject_bad_s():
    """Path parameters outside [0, 1] or non-finite raise PlanningError."""
    line = LinePath([0, 1, 2], [1, 2, 3])
    for s in (-0.5, 1.5, float("nan")):
        with pytest.raises(PlanningError, match=r"\[0, 1\]"):
            line.q(s)
