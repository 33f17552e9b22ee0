"""Tests of zrm_pin.planning.ik: inverse kinematics on a plane and the Newton solver on it."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from zrm_pin import Arm
from zrm_pin.errors import PlanningError
from zrm_pin.limits import DEFAULT_LIMITS, Limits, angles_from_relative
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant
from zrm_pin.planning.selfmotion import pose_constant_range, self_motion

from ..conftest import ALPHA, EXACT, PROPERTY, Q1, config_within_limits

ARM = Arm.table_i()
A = (0.50, 0.50)
B = (0.55, 0.90)
_WIDE = Limits(alpha1=(0.05, 2 * math.pi - 0.05), alpha2=(0.05, 2 * math.pi - 0.05), margin=0.05)



def test_paper_points_on_b_2_4():
    """b = 2.4 rad lies in the b ranges of both A and B, and IK there hits both exactly."""
    for pt in (A, B):
        ranges = pose_constant_range(ARM, pt)
        assert any(lo < 2.4 < hi for lo, hi in ranges)
        sols = ik_on_plane(ARM, pt, 2.4)
        assert sols
        for s in sols:
            assert np.abs(forward_kinematics(ARM, s.q) - pt).max() < 1e-12
            assert abs(pose_constant(ARM, s.q) - 2.4) < 1e-12
            assert DEFAULT_LIMITS.admits(s.q)
            assert -math.pi < s.q[0] <= math.pi


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    a1=st.floats(0.3, 2.8),
    a2=st.floats(0.3, 2.8),
    q1=st.floats(-3.0, 3.0),
    wide=st.booleans(),
)
def test_ik_hits_point_and_plane(a1, a2, q1, wide):
    """For random admissible poses, IK on their plane returns them among solutions hitting point and plane."""
    limits = _WIDE if wide else DEFAULT_LIMITS
    q0 = angles_from_relative(q1, a1, a2)
    if not limits.admits(q0) or limits.slack_relative(a1, a2) < 1e-3:
        return
    pt = forward_kinematics(ARM, q0)
    b = float(pose_constant(ARM, q0))
    sols = ik_on_plane(ARM.with_limits(limits), pt, b)
    for s in sols:
        assert np.abs(forward_kinematics(ARM, s.q) - pt).max() < 1e-10
        assert abs(pose_constant(ARM, s.q) - b) < 1e-10
        assert limits.slack_relative(s.alpha1, s.alpha2) > -1e-9
    assert min(np.abs(s.q - q0).max() for s in sols) < 1e-8
    assert len({s.label for s in sols}) == len(sols)


def test_ik_errors_are_useful():
    """Unreachable points, bad b and non-finite input raise PlanningError with what would work."""
    with pytest.raises(PlanningError, match=r"reachable radius range \[0\.\d+, 1\.\d+\] m"):
        ik_on_plane(ARM, (2.0, 0.0), 2.4)
    with pytest.raises(PlanningError, match=r"b in \[1\.7\d+, 2\.8\d+\] rad would work"):
        ik_on_plane(ARM, A, 1.0)
    with pytest.raises(PlanningError, match="not finite"):
        ik_on_plane(ARM, (float("nan"), 0.1), 2.4)
    with pytest.raises(PlanningError, match="not finite"):
        ik_on_plane(ARM, A, float("inf"))
    with pytest.raises(PlanningError, match="shape"):
        ik_on_plane(ARM, (0.1, 0.2, 0.3), 2.4)


def test_ik_off_the_range_carries_the_point_the_plane_and_the_planes_that_work():
    """A plane outside the point's pose-constant range is refused with the point, the plane and the b ranges that
    would work: they are the point's pose-constant range, and IK succeeds in the middle of each."""
    with pytest.raises(PlanningError) as err:
        ik_on_plane(ARM, A, 1.0)
    e = err.value
    assert e.point == A and e.b == 1.0
    np.testing.assert_allclose(e.b_ranges, pose_constant_range(ARM, A), rtol=0, atol=1e-12)
    assert not any(lo <= 1.0 <= hi for lo, hi in e.b_ranges)
    for lo, hi in e.b_ranges:
        assert ik_on_plane(ARM, A, 0.5 * (lo + hi))


@pytest.mark.parametrize("q1", [math.pi, 3.140625])
def test_ik_next_to_the_q1_wrap(q1):
    """IK finds a configuration with q1 at or just below pi on its own plane (a piece ends at the wrap there)."""
    q = angles_from_relative(q1, 1.0, 2.0)
    sols = ik_on_plane(EXACT, forward_kinematics(EXACT, q), float(pose_constant(EXACT, q)))
    assert min(np.abs(s.q - q).max() for s in sols) < 1e-9


@settings(PROPERTY, max_examples=450)
@given(q1=Q1, a1=ALPHA, a2=ALPHA)
def test_ik_recovers_random_configurations(q1, a1, a2):
    """IK on a random configuration's own plane returns it (1e-9), and every solution hits point and plane (1e-10)."""
    q = config_within_limits(q1, a1, a2)
    pt, b = forward_kinematics(EXACT, q), float(pose_constant(EXACT, q))
    sols = ik_on_plane(EXACT, pt, b)
    assert min(np.abs(s.q - q).max() for s in sols) < 1e-9
    for s in sols:
        assert np.abs(forward_kinematics(EXACT, s.q) - pt).max() < 1e-10
        assert abs(float(pose_constant(EXACT, s.q)) - b) < 1e-10
        assert DEFAULT_LIMITS.slack_relative(s.alpha1, s.alpha2) > -1e-9


# --------------------------------------------------------------------------- hardening: b at the ends of b ranges

#: Offsets [rad] of the plane from a piece's b range end: at it, and 1e-15 to 1e-9 on either side.
_END_OFFSETS = [0.0] + [s * 10.0**e for e in range(-15, -8) for s in (-1.0, 1.0)]


def _annulus_points(arm, seed, n):
    """Seeded random points over the arm's reachable annulus, 2 cm off the base axis."""
    rmin, rmax = arm.reachable_radii
    rng = np.random.default_rng(seed)
    r, th = rng.uniform(max(rmin, 0.02), rmax, n), rng.uniform(-math.pi, math.pi, n)
    return [(float(x), float(y)) for x, y in zip(r * np.cos(th), r * np.sin(th), strict=True)]


@cache
def _relaxed(limits, tol=1e-9):
    """The limits widened by ``tol`` [rad] on every side: IK keeps its answers within 1e-9 rad of the limits."""
    return Limits(alpha1=(limits.alpha1[0] - tol, limits.alpha1[1] + tol),
                  alpha2=(limits.alpha2[0] - tol, limits.alpha2[1] + tol), margin=limits.margin - tol)


@cache
def _normal(arm):
    """The plane normal from Appendix A's mass matrix, h_ii / h11 (constant on this design), not from arm.lam."""
    from zrm_pin.model.analytic import mass_matrix

    h = np.diag(mass_matrix(arm.params, np.array([0.3, 1.9, 2.2])))
    return h / h[0]


def _check_answers(arm, pt, b, sols):
    """Every answer hits the point (1e-12 m), the plane q . (h_ii / h11) = b (2e-12 rad) and the limits (1e-9)."""
    relaxed, lam = _relaxed(arm.limits), _normal(arm)
    for s in sols:
        assert abs(float(s.q @ lam) - b) <= 2e-12 * max(1.0, abs(b)), (pt, b)
        assert np.abs(forward_kinematics(arm, s.q) - pt).max() < 1e-12, (pt, b)
        assert relaxed.admits(s.q), (pt, b, arm.limits.violation(s.q))


@pytest.mark.parametrize("limits", [DEFAULT_LIMITS, _WIDE], ids=["default", "wide"])
def test_ik_at_and_next_to_the_ends_of_b_ranges(limits):
    """With b at or within 1e-15..1e-9 rad of a piece's b range end (turning points and folds among them), IK
    never lets another error escape: inside a range it finds answers, on point, plane and limits; outside, a
    PlanningError."""
    arm = EXACT.with_limits(limits)
    checked = inside = 0
    for pt in _annulus_points(arm, 11, 10):
        try:
            pieces = self_motion(arm, pt)
        except PlanningError:
            continue
        for piece in pieces:
            for end in piece.b_range:
                for d in _END_OFFSETS:
                    b = end + d
                    covered = any(lo <= b <= hi for lo, hi in (p.b_range for p in pieces))
                    try:
                        sols = ik_on_plane(arm, pt, b)
                    except PlanningError as err:
                        assert not covered, (pt, b, str(err))
                        sols = []
                    assert sols or not covered, (pt, b)
                    _check_answers(arm, pt, b, sols)
                    checked += 1
                    inside += covered
    assert checked > 600 and inside > 300


def test_ik_at_a_turning_point_of_the_paper_arm():
    """The point whose b range ends at a turning point, where scipy's bracket used to fail, solves on both sides."""
    pt = (0.06211721717050896, 0.343027262765906)
    turning = [p for p in self_motion(EXACT, pt) if p.branch == "elbow+"][0].b_range[1]
    for d in (-1e-9, -1e-12, -1e-15, 0.0, 1e-15, 1e-12, 1e-9):
        sols = ik_on_plane(EXACT, pt, turning + d)
        assert sols
        _check_answers(EXACT, pt, turning + d, sols)


@pytest.mark.parametrize("limits", [DEFAULT_LIMITS, _WIDE], ids=["default", "wide"])
def test_every_ik_answer_is_inside_the_limits_and_on_the_plane(limits):
    """On random points and planes (across and beyond each point's b ranges) every answer lies inside the limits
    (Limits.admits, 1e-9 rad) and on the plane (Appendix A's h_ii), and distinct answers differ."""
    arm = EXACT.with_limits(limits)
    rng = np.random.default_rng(12)
    answers = 0
    for pt in _annulus_points(arm, 12, 40):
        try:
            ranges = pose_constant_range(arm, pt)
        except PlanningError:
            continue
        for b in rng.uniform(ranges[0][0] - 0.1, ranges[-1][1] + 0.1, 6):
            try:
                sols = ik_on_plane(arm, pt, float(b))
            except PlanningError:
                continue
            _check_answers(arm, pt, float(b), sols)
            qs = np.array([s.q for s in sols])
            gaps = np.abs(qs[:, None] - qs[None]).max(axis=-1) + np.eye(len(qs))
            assert gaps.min() > 1e-9
            answers += len(sols)
    assert answers > 100
