"""Tests of zrm_pin.planning: reach, workspace, plane choice, endpoints and paths."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from zrm_pin.errors import PlanningError
from zrm_pin.kinematics import (
    DEFAULT_LIMITS,
    Limits,
    angles_from_relative,
    forward_kinematics,
    plane_normal,
    pose_constant,
    relative_angles,
)
from zrm_pin.parameters import TABLE_I
from zrm_pin.planning import (
    choose_plane,
    endpoints,
    joint_line,
    pose_constant_intervals,
    reach,
    via_spline,
    workspace,
)
from zrm_pin.selfmotion import ik_on_plane

A = (0.50, 0.50)
B = (0.55, 0.90)


@pytest.fixture(scope="module")
def ws24():
    """The reactionless workspace of b = 2.4 rad with default settings."""
    return workspace(TABLE_I, 2.4)


def test_paper_q1_between_1_6_and_1_9():
    """The initial q1 at A from which B is reachable is about [1.6, 1.9] rad, as the paper says."""
    r = reach(TABLE_I, A, B)
    assert r.reachable
    assert len(r.q1_start) == 1
    lo, hi = r.q1_start[0]
    assert abs(lo - 1.6) < 0.05 and abs(hi - 1.9) < 0.05
    # Read the other way round, the q1 at B: a different range; B never has q1 above 1.754 rad.
    back = reach(TABLE_I, B, A)
    assert back.overlap == r.overlap
    assert back.q1_start[0][1] < 1.76


def test_b_2_4_contains_both_points():
    """The plane b = 2.4 rad is in the b intervals of A and of B, hence in their overlap."""
    r = reach(TABLE_I, A, B)
    for ivs in (r.b_start, r.b_goal, r.overlap):
        assert any(lo < 2.4 < hi for lo, hi in ivs)
    assert pose_constant_intervals(TABLE_I, A) == r.b_start


def test_reach_agrees_with_ik_at_both_ends():
    """Inside the overlap both points have IK solutions on the plane; just outside one of them has none."""
    r = reach(TABLE_I, A, B)
    lo, hi = r.overlap[0]
    for b in np.linspace(lo + 1e-6, hi - 1e-6, 7):
        assert ik_on_plane(TABLE_I, A, b) and ik_on_plane(TABLE_I, B, b)
    for b in (lo - 1e-3, hi + 1e-3):
        with pytest.raises(PlanningError):
            ik_on_plane(TABLE_I, A, b)
            ik_on_plane(TABLE_I, B, b)
    # q1_start is the q1 of the start's solutions on the shared planes
    q1s = [s.q[0] for b in np.linspace(lo, hi, 9) for s in ik_on_plane(TABLE_I, A, b)]
    (q_lo, q_hi), = r.q1_start
    assert min(q1s) == pytest.approx(q_lo, abs=1e-9) and max(q1s) == pytest.approx(q_hi, abs=1e-9)


def test_unreachable_pair_reports_b_sets():
    """Points with no common plane give reachable=False and choose_plane says which b sets fail."""
    far = (0.9, 0.1)
    r = reach(TABLE_I, B, far)
    assert not r.reachable and r.overlap == [] and r.q1_start == []
    with pytest.raises(PlanningError, match=r"b intervals .* do not overlap"):
        choose_plane(TABLE_I, B, far)


def test_choose_plane_is_feasible():
    """choose_plane returns a b inside the overlap with a one-line reason."""
    b, why = choose_plane(TABLE_I, A, B)
    r = reach(TABLE_I, A, B)
    assert any(lo < b < hi for lo, hi in r.overlap)
    assert "\n" not in why and "rad" in why


def test_endpoints_on_plane_and_line_admissible():
    """endpoints returns configurations at A and B on b = 2.4 joined by an admissible joint line."""
    e = endpoints(TABLE_I, A, B, 2.4)
    qa, qb = e
    assert np.abs(forward_kinematics(TABLE_I, qa) - A).max() < 1e-12
    assert np.abs(forward_kinematics(TABLE_I, qb) - B).max() < 1e-12
    assert e.line_admissible
    line = joint_line(qa, qb)
    s = np.linspace(0, 1, 201)
    assert np.abs(pose_constant(TABLE_I, line.q(s)) - 2.4).max() < 1e-12
    assert np.all(DEFAULT_LIMITS.admits(line.q(s)))
    assert np.allclose(line.dq(s), qb - qa) and np.all(line.ddq(s) == 0)


def test_workspace_speed_and_area(ws24):
    """10^6 samples of Eq. (19) take well under a second and give a plausible area."""
    t = time.perf_counter()
    ws = workspace(TABLE_I, 2.4, n=1_000_000)
    assert time.perf_counter() - t < 1.0
    assert ws.points.shape[0] > 500_000
    assert 0.6 < ws.area < 0.75
    assert ws.contains([A, B]).all()


def test_workspace_points_are_on_the_plane(ws24):
    """Workspace samples are FK of admissible configurations on the plane b."""
    a1, a2 = ws24.alphas[::5000].T
    q0 = angles_from_relative(0.0, a1, a2)
    # shifting all three angles by d moves b by d (1 + lambda2 + lambda3): put q0 on b = 2.4
    qs = q0 + ((2.4 - pose_constant(TABLE_I, q0)) / plane_normal(TABLE_I).sum())[:, None]
    assert np.allclose(forward_kinematics(TABLE_I, qs), ws24.points[::5000], atol=1e-12)
    assert np.abs(pose_constant(TABLE_I, qs) - 2.4).max() < 1e-12
    assert np.all(DEFAULT_LIMITS.slack_relative(*relative_angles(qs)) > -1e-12)
    assert np.all((qs[:, 0] > -math.pi) & (qs[:, 0] <= math.pi))


@settings(max_examples=400, deadline=None)
@given(x=st.floats(-0.3, 0.8), y=st.floats(-0.3, 1.25))
def test_workspace_raster_agrees_with_ik(ws24, x, y):
    """Away from the boundary (one raster cell), raster membership equals IK solvability on the plane."""
    h = ws24.resolution
    assume(math.hypot(x, y) > 2 * h)  # the base axis O itself is a degenerate point (q1 undetermined)
    offs = np.array([(dx, dy) for dx in (-h, 0, h) for dy in (-h, 0, h)])
    near = ws24.contains(np.array([x, y]) + offs)
    if near.all():
        assert ik_on_plane(TABLE_I, (x, y), 2.4)
    elif not near.any():
        with pytest.raises(PlanningError):
            ik_on_plane(TABLE_I, (x, y), 2.4)


def test_via_spline_stays_on_plane():
    """A via spline through points of one plane stays on it exactly, with derivatives tangent to it."""
    e = endpoints(TABLE_I, A, B, 2.4)
    mid = ik_on_plane(TABLE_I, (0.62, 0.72), 2.4)[0].q
    sp = via_spline(TABLE_I, [e.q_start, mid, e.q_goal])
    s = np.linspace(0, 1, 501)
    assert np.abs(pose_constant(TABLE_I, sp.q(s)) - 2.4).max() < 1e-12
    assert np.abs(pose_constant(TABLE_I, sp.dq(s))).max() < 1e-12
    assert np.abs(pose_constant(TABLE_I, sp.ddq(s))).max() < 1e-12
    assert np.allclose(sp.q(0.0), e.q_start) and np.allclose(sp.q(1.0), e.q_goal)
    assert np.allclose(forward_kinematics(TABLE_I, sp.q(sp.knots[1])), (0.62, 0.72), atol=1e-12)
    sp.check_limits(DEFAULT_LIMITS)


def test_via_spline_rejects_mixed_planes():
    """Via points on different planes raise PlanningError giving the b spread."""
    qa = ik_on_plane(TABLE_I, A, 2.4)[0].q
    qb = ik_on_plane(TABLE_I, B, 2.5)[0].q
    with pytest.raises(PlanningError, match="different planes"):
        via_spline(TABLE_I, [qa, qb])
    with pytest.raises(PlanningError, match="shape"):
        via_spline(TABLE_I, [qa])


def test_cartesian_line_tracks_line_on_plane():
    """The Cartesian-line path is straight in x-y, on the plane, and its derivatives are consistent."""
    from zrm_pin.planning import cartesian_line

    qa, _ = endpoints(TABLE_I, A, B, 2.4)
    path = cartesian_line(TABLE_I, qa, B)
    s = np.linspace(0, 1, 101)
    p = forward_kinematics(TABLE_I, path.q(s))
    expected = np.array(A) + s[:, None] * (np.array(B) - np.array(A))
    assert np.abs(p - expected).max() < 1e-12
    assert np.abs(pose_constant(TABLE_I, path.q(s)) - 2.4).max() < 1e-12
    h = 1e-6
    sm = np.linspace(0.1, 0.9, 5)
    assert np.allclose((path.q(sm + h) - path.q(sm - h)) / (2 * h), path.dq(sm), atol=1e-7)
    assert np.allclose((path.dq(sm + h) - path.dq(sm - h)) / (2 * h), path.ddq(sm), atol=1e-6)
    assert path.q(0.5).shape == (3,)


def test_cartesian_line_reports_where_it_fails():
    """A line that leaves the limits raises PlanningError naming the limit, s and the point."""
    from zrm_pin.planning import cartesian_line

    qa, _ = endpoints(TABLE_I, A, B, 2.4)
    with pytest.raises(PlanningError, match=r"at s = 0\.\d+, point \("):
        cartesian_line(TABLE_I, qa, (1.2, 0.3))
    bad = angles_from_relative(0.0, 2.0, math.pi)
    with pytest.raises(PlanningError, match="outside the limits"):
        cartesian_line(TABLE_I, bad, B)


def test_paths_reject_bad_s():
    """Path parameters outside [0, 1] or non-finite raise PlanningError."""
    line = joint_line([0, 1, 2], [1, 2, 3])
    for s in (-0.5, 1.5, float("nan")):
        with pytest.raises(PlanningError, match=r"\[0, 1\]"):
            line.q(s)


def test_workspace_rejects_bad_input():
    """Non-finite b or a non-positive resolution raise PlanningError."""
    with pytest.raises(PlanningError, match="not finite"):
        workspace(TABLE_I, float("nan"))
    with pytest.raises(PlanningError, match="resolution"):
        workspace(TABLE_I, 2.4, resolution=0.0)


def test_other_limits_change_the_answer():
    """With link 9 folding the other way (alpha2 > pi) the paper's plane b = 2.4 no longer serves A and B alike."""
    other = Limits(alpha1=(0.2, math.pi - 0.2), alpha2=(math.pi + 0.2, 2 * math.pi - 0.2))
    r = reach(TABLE_I, A, B, other)
    assert not any(lo < 2.4 < hi for lo, hi in r.overlap)
