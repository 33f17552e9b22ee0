"""Tests of zrm_pin.planning.reach: the planes two points share (Fig. 3), the plane and end configurations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings

from zrm_pin import Arm
from zrm_pin.errors import PlanningError, ZrmError
from zrm_pin.limits import DEFAULT_LIMITS, Limits, angles_from_relative
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant
from zrm_pin.planning.paths import LinePath
from zrm_pin.planning.reach import choose_plane, endpoints, reach
from zrm_pin.planning.selfmotion import pose_constant_range

from ..conftest import ALPHA, EXACT, PROPERTY, Q1, config_within_limits

ARM = Arm.table_i()
A = (0.50, 0.50)
B = (0.55, 0.90)



def test_paper_q1_between_1_6_and_1_9():
    """The initial q1 at A from which B is reachable is about [1.6, 1.9] rad, as the paper says."""
    r = reach(ARM, A, B)
    assert r.reachable
    assert len(r.q1_start) == 1
    lo, hi = r.q1_start[0]
    assert abs(lo - 1.6) < 0.05 and abs(hi - 1.9) < 0.05
    # Read the other way round, the q1 at B: a different range; B never has q1 above 1.754 rad.
    back = reach(ARM, B, A)
    assert back.overlap == r.overlap
    assert back.q1_start[0][1] < 1.76


def test_b_2_4_contains_both_points():
    """The plane b = 2.4 rad is in the b intervals of A and of B, hence in their overlap."""
    r = reach(ARM, A, B)
    for ivs in (r.b_start, r.b_goal, r.overlap):
        assert any(lo < 2.4 < hi for lo, hi in ivs)
    assert pose_constant_range(ARM, A) == r.b_start


def test_reach_agrees_with_ik_at_both_ends():
    """Inside the overlap both points have IK solutions on the plane; just outside one of them has none."""
    r = reach(ARM, A, B)
    lo, hi = r.overlap[0]
    for b in np.linspace(lo + 1e-6, hi - 1e-6, 7):
        assert ik_on_plane(ARM, A, b) and ik_on_plane(ARM, B, b)
    for b in (lo - 1e-3, hi + 1e-3):
        with pytest.raises(PlanningError):
            ik_on_plane(ARM, A, b)
            ik_on_plane(ARM, B, b)
    # q1_start is the q1 of the start's solutions on the shared planes
    q1s = [s.q[0] for b in np.linspace(lo, hi, 9) for s in ik_on_plane(ARM, A, b)]
    (q_lo, q_hi), = r.q1_start
    assert min(q1s) == pytest.approx(q_lo, abs=1e-9) and max(q1s) == pytest.approx(q_hi, abs=1e-9)


def test_unreachable_pair_reports_b_sets():
    """Points with no common plane give reachable=False and choose_plane says which b sets fail."""
    far = (0.9, 0.1)
    r = reach(ARM, B, far)
    assert not r.reachable and r.overlap == [] and r.q1_start == []
    with pytest.raises(PlanningError, match=r"b intervals .* do not overlap"):
        choose_plane(ARM, B, far)


def test_choose_plane_is_feasible():
    """choose_plane returns a b inside the overlap with a one-line reason."""
    b, why = choose_plane(ARM, A, B)
    r = reach(ARM, A, B)
    assert any(lo < b < hi for lo, hi in r.overlap)
    assert "\n" not in why and "rad" in why


def test_endpoints_on_plane_and_line_admissible():
    """endpoints returns configurations at A and B on b = 2.4 joined by an admissible joint line."""
    e = endpoints(ARM, A, B, 2.4)
    qa, qb = e
    assert np.abs(forward_kinematics(ARM, qa) - A).max() < 1e-12
    assert np.abs(forward_kinematics(ARM, qb) - B).max() < 1e-12
    assert e.line_admissible
    line = LinePath(qa, qb)
    s = np.linspace(0, 1, 201)
    assert np.abs(pose_constant(ARM, line.q(s)) - 2.4).max() < 1e-12
    assert np.all(DEFAULT_LIMITS.admits(line.q(s)))
    assert np.allclose(line.dq(s), qb - qa) and np.all(line.ddq(s) == 0)


def test_other_limits_change_the_answer():
    """With link 9 folding the other way (alpha2 > pi) the paper's plane b = 2.4 no longer serves A and B alike."""
    other = Limits(alpha1=(0.2, math.pi - 0.2), alpha2=(math.pi + 0.2, 2 * math.pi - 0.2))
    r = reach(ARM.with_limits(other), A, B)
    assert not any(lo < 2.4 < hi for lo, hi in r.overlap)


def test_reach_whose_overlap_edge_is_next_to_the_q1_wrap():
    """reach() answers for two points whose common b range ends next to q1 = pi."""
    ps = forward_kinematics(EXACT, angles_from_relative(1.0, 1.0, 1.0))
    pg = forward_kinematics(EXACT, angles_from_relative(0.875, 1.0, 0.9375))
    assert reach(EXACT, ps, pg).reachable


@settings(PROPERTY, max_examples=250)
@given(q1s=Q1, a1s=ALPHA, a2s=ALPHA, q1g=Q1, a1g=ALPHA, a2g=ALPHA)
def test_reach_agrees_with_ik_on_random_pairs(q1s, a1s, a2s, q1g, a1g, a2g):
    """reach() says a plane is common exactly where IK finds both ends on it; its b ranges hold each point's own b."""
    qs, qg = config_within_limits(q1s, a1s, a2s, 0.01), config_within_limits(q1g, a1g, a2g, 0.01)
    ps, pg = forward_kinematics(EXACT, qs), forward_kinematics(EXACT, qg)
    r = reach(EXACT, ps, pg)
    for own, ranges in ((float(pose_constant(EXACT, qs)), r.b_start), (float(pose_constant(EXACT, qg)), r.b_goal)):
        assert any(lo - 1e-9 <= own <= hi + 1e-9 for lo, hi in ranges)
    assert r.reachable == bool(r.overlap)
    for lo, hi in r.overlap:
        b = 0.5 * (lo + hi)
        for pt in (ps, pg):
            sols = ik_on_plane(EXACT, pt, b)
            assert all(np.abs(forward_kinematics(EXACT, s.q) - pt).max() < 1e-10 for s in sols)
    # a plane outside the start's ranges (below the lowest, 0.05 rad off) has no IK solution at the start
    b_out = r.b_start[0][0] - 0.05
    with pytest.raises(ZrmError, match="would work"):
        ik_on_plane(EXACT, ps, b_out)
    if not r.reachable:  # then no plane of the start's (sampled) holds the goal
        for lo, hi in r.b_start:
            with pytest.raises(ZrmError):
                ik_on_plane(EXACT, pg, 0.5 * (lo + hi))
