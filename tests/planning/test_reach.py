"""Tests of zrm_pin.planning.reach: whether a motion joins two points (Fig. 3), the plane and end configurations."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings

from zrm_pin import Arm
from zrm_pin.errors import PlanningError, ZrmError
from zrm_pin.limits import DEFAULT_LIMITS, Limits, angles_from_relative
from zrm_pin.motion import plan
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant
from zrm_pin.planning.paths import LinePath
from zrm_pin.planning.pieces import plane_pieces, turn_period
from zrm_pin.planning.reach import choose_plane, endpoints, reach
from zrm_pin.planning.selfmotion import pose_constant_range

from ..conftest import ALPHA, EXACT, PROPERTY, Q1, config_within_limits

ARM = Arm.table_i()
A = (0.50, 0.50)
B = (0.55, 0.90)
TWO_PI = 2 * math.pi

#: Limit sets of the brute-force comparison: the default (its O-P-U-T band cuts pairs apart), link 9 on the
#: other side, and wide limits with eight pieces.
LIMIT_SETS = {
    "default": DEFAULT_LIMITS,
    "alpha2 above pi": Limits(alpha1=(0.2, math.pi - 0.2), alpha2=(math.pi + 0.2, TWO_PI - 0.2)),
    "wide": Limits(alpha1=(0.05, TWO_PI - 0.05), alpha2=(0.05, TWO_PI - 0.05), margin=0.1),
}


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


def test_b_2_4_joins_both_points():
    """The plane b = 2.4 rad is in the b intervals of A and of B, in their overlap, and a motion joins them on it."""
    r = reach(ARM, A, B)
    for ivs in (r.b_start, r.b_goal, r.overlap, r.connected_b):
        assert any(lo < 2.4 < hi for lo, hi in ivs)
    assert pose_constant_range(ARM, A) == r.b_start
    assert r.connected_b == r.overlap and r.separated_b == []
    assert "reachable" in r.summary() and "not" not in r.summary()


def test_reach_agrees_with_ik_at_both_ends():
    """Inside the connected interval both points have IK in its piece; just outside the overlap one has none."""
    r = reach(ARM, A, B)
    (c,) = r.connected
    pieces = plane_pieces(ARM)
    for b in np.linspace(c.lo + 1e-6, c.hi - 1e-6, 7):
        for pt in (A, B):
            assert c.piece in {pieces[int(pieces.of_configurations(s.q))].label for s in ik_on_plane(ARM, pt, b)}
    lo, hi = r.overlap[0]
    for b in (lo - 1e-3, hi + 1e-3):
        with pytest.raises(PlanningError):
            ik_on_plane(ARM, A, b)
            ik_on_plane(ARM, B, b)
    # q1_start is the q1 of the start's solutions on the connected planes
    q1s = [s.q[0] for b in np.linspace(c.lo, c.hi, 9) for s in ik_on_plane(ARM, A, b)]
    (q_lo, q_hi), = r.q1_start
    assert min(q1s) == pytest.approx(q_lo, abs=1e-9) and max(q1s) == pytest.approx(q_hi, abs=1e-9)


def test_unreachable_pair_reports_b_sets():
    """Points with no common plane give reachable=False and choose_plane says which b sets fail, in plain numbers."""
    far = (0.9, 0.1)
    r = reach(ARM, B, far)
    assert not r.reachable and r.overlap == [] and r.q1_start == [] and r.connected == []
    assert "do not overlap" in r.summary()
    with pytest.raises(PlanningError, match=r"b intervals .* do not overlap") as err:
        choose_plane(ARM, B, far)
    assert "np." not in str(err.value) and "(0.9, 0.1) m" in str(err.value)


def test_choose_plane_is_feasible():
    """choose_plane returns a b inside a connected interval with a one-line reason."""
    b, why = choose_plane(ARM, A, B)
    r = reach(ARM, A, B)
    assert any(c.lo < b < c.hi for c in r.connected)
    assert "\n" not in why and "rad" in why and "piece 001" in why


def test_endpoints_on_plane_and_in_one_piece():
    """endpoints returns configurations at A and B on b = 2.4 joined by an admissible joint line."""
    e = endpoints(ARM, A, B, 2.4)
    qa, qb = e
    assert np.abs(forward_kinematics(ARM, qa) - A).max() < 1e-12
    assert np.abs(forward_kinematics(ARM, qb) - B).max() < 1e-12
    assert e.piece == "001"
    line = LinePath(qa, qb)
    s = np.linspace(0, 1, 201)
    assert np.abs(pose_constant(ARM, line.q(s)) - 2.4).max() < 1e-12
    assert np.all(DEFAULT_LIMITS.admits(line.q(s)))
    assert np.allclose(line.dq(s), qb - qa) and np.all(line.ddq(s) == 0)


def test_endpoints_picks_the_nearest_pair_in_one_piece():
    """Among all IK pairs on the plane in a common piece, endpoints returns the one nearest in joint space."""
    arm = EXACT.with_limits(LIMIT_SETS["wide"])
    pieces = plane_pieces(arm)
    b = choose_plane(arm, A, B)[0]
    e = endpoints(arm, A, B, b)
    pairs = [(float(np.linalg.norm(g.q - s.q)), s, g) for s in ik_on_plane(arm, A, b) for g in ik_on_plane(arm, B, b)
             if pieces.of_configurations(s.q) == pieces.of_configurations(g.q)]
    assert len(pairs) >= 1
    d, s, g = min(pairs, key=lambda t: t[0])
    assert float(np.linalg.norm(e.q_goal - e.q_start)) == pytest.approx(d, abs=1e-12)


def test_other_limits_change_the_answer():
    """With link 9 folding the other way (alpha2 > pi) the paper's plane b = 2.4 no longer serves A and B alike."""
    r = reach(ARM.with_limits(LIMIT_SETS["alpha2 above pi"]), A, B)
    assert not any(lo < 2.4 < hi for lo, hi in r.overlap)


def test_reach_whose_overlap_edge_is_next_to_the_q1_wrap():
    """reach() answers for two points whose common b range ends next to q1 = pi."""
    ps = forward_kinematics(EXACT, angles_from_relative(1.0, 1.0, 1.0))
    pg = forward_kinematics(EXACT, angles_from_relative(0.875, 1.0, 0.9375))
    assert reach(EXACT, ps, pg).reachable


@settings(PROPERTY, max_examples=150)
@given(q1s=Q1, a1s=ALPHA, a2s=ALPHA, q1g=Q1, a1g=ALPHA, a2g=ALPHA)
def test_reach_intervals_agree_with_ik_on_random_pairs(q1s, a1s, a2s, q1g, a1g, a2g):
    """Each point's own b is in its intervals; in the middle of each connection both points have IK in its piece."""
    qs, qg = config_within_limits(q1s, a1s, a2s, 0.01), config_within_limits(q1g, a1g, a2g, 0.01)
    ps, pg = forward_kinematics(EXACT, qs), forward_kinematics(EXACT, qg)
    r = reach(EXACT, ps, pg)
    for own, ranges in ((float(pose_constant(EXACT, qs)), r.b_start), (float(pose_constant(EXACT, qg)), r.b_goal)):
        assert any(lo - 1e-9 <= own <= hi + 1e-9 for lo, hi in ranges)
    assert r.reachable == bool(r.connected)
    assert all(any(lo - 1e-12 <= c.lo and c.hi <= hi + 1e-12 for lo, hi in r.overlap) for c in r.connected)
    pieces = plane_pieces(EXACT)
    period = turn_period(EXACT)
    for c in r.connected:
        b = 0.5 * (c.lo + c.hi)
        at_s = {pieces[int(pieces.of_configurations(s.q))].label for s in ik_on_plane(EXACT, ps, b)}
        at_g = {pieces[int(pieces.of_configurations(s.q))].label for s in ik_on_plane(EXACT, pg, b - c.turns * period)}
        assert c.piece in at_s and c.piece in at_g


# --------------------------------------------------------------------------- brute force


@cache
def _arm(name: str) -> Arm:
    return EXACT.with_limits(LIMIT_SETS[name])


def _random_point(arm: Arm, rng: np.random.Generator) -> np.ndarray:
    """The tip of a random admissible configuration: q1, alpha1, alpha2 uniform (alpha kept 0.01 rad inside)."""
    lim = arm.limits
    while True:
        a1, a2 = rng.uniform(*lim.alpha1), rng.uniform(*lim.alpha2)
        if lim.slack_relative(a1, a2) > 0.01:
            return forward_kinematics(arm, angles_from_relative(rng.uniform(-math.pi, math.pi), a1, a2))


def _brute_force(arm: Arm, ps, pg, per_interval: int = 12) -> bool:
    """Whether some straight joint line on a common plane stays admissible (sampled densely), with no pieces.

    The planes are scanned over every common interval of the two points' b ranges (the goal's shifted by whole
    turns); at each, every IK pair (the goal's configuration turned back onto the plane) is tried.
    """
    period = turn_period(arm)
    s = np.linspace(0.0, 1.0, 401)[:, None]
    r_s, r_g = pose_constant_range(arm, ps), pose_constant_range(arm, pg)
    for lo_s, hi_s in r_s:
        for lo_g, hi_g in r_g:
            for k in range(-2, 3):
                lo, hi = max(lo_s, lo_g + k * period), min(hi_s, hi_g + k * period)
                if lo >= hi:
                    continue
                for b in lo + (hi - lo) * (np.arange(per_interval) + 0.5) / per_interval:
                    try:
                        sols_s = ik_on_plane(arm, ps, b)
                        sols_g = ik_on_plane(arm, pg, b - k * period)
                    except ZrmError:
                        continue
                    for a in sols_s:
                        for g in sols_g:
                            qg = g.q + TWO_PI * k
                            if np.all(arm.limits.admits(a.q + s * (qg - a.q))):
                                return True
    return False


@pytest.mark.parametrize("name", list(LIMIT_SETS))
def test_reach_agrees_with_a_brute_force_search_and_plan(name):
    """reach is right on random pairs: a line found by brute force means reachable, reachable means plan succeeds
    with an admissible line on the plane, unreachable means plan fails; some pairs share planes but not pieces."""
    arm = _arm(name)
    rng = np.random.default_rng(2024)
    seen = {"joined": 0, "separated": 0, "apart": 0, "found": 0}
    for _ in range(40):
        ps, pg = _random_point(arm, rng), _random_point(arm, rng)
        r = reach(arm, ps, pg)
        found = _brute_force(arm, ps, pg)
        seen["found"] += found
        if found:
            assert r.reachable, f"brute force joins {ps} and {pg} but reach says: {r.summary()}"
        if r.reachable:
            seen["joined"] += 1
            m = plan(arm, ps, pg)
            assert np.all(arm.limits.admits(m.q))
            assert np.ptp(pose_constant(arm, m.q)) < 1e-9
            assert np.abs(forward_kinematics(arm, m.q[[0, -1]]) - [ps, pg]).max() < 1e-9
        else:
            seen["separated" if r.overlap else "apart"] += 1
            with pytest.raises(PlanningError):
                plan(arm, ps, pg)
    # the sample holds every kind of pair, and the brute force finds most of the joined ones
    assert seen["joined"] and seen["apart"]
    assert seen["found"] >= 0.9 * seen["joined"]
    if name == "default":
        assert seen["separated"] >= 4  # the O-P-U-T band cuts pairs apart


def _separated_pair(arm: Arm):
    """A seeded random pair that shares planes but lies in different pieces on all of them."""
    rng = np.random.default_rng(8)
    for _ in range(400):
        ps, pg = _random_point(arm, rng), _random_point(arm, rng)
        r = reach(arm, ps, pg)
        if r.overlap and not r.reachable:
            return ps, pg, r
    raise AssertionError("no separated pair in 400 draws")


def test_separated_pair_is_explained_and_refused():
    """A pair sharing planes but not pieces: reach, choose_plane and endpoints say so, naming pieces and the band."""
    ps, pg, r = _separated_pair(EXACT)
    assert r.start_pieces and r.goal_pieces and not set(r.start_pieces) & set(r.goal_pieces)
    text = r.summary()
    assert "O-P-U-T" in text and "another plane does not help" in text and "margin" in text
    with pytest.raises(PlanningError, match="no reactionless motion joins") as err:
        choose_plane(EXACT, ps, pg)
    assert "add via points" not in str(err.value)
    b = 0.5 * sum(r.overlap[0])
    with pytest.raises(PlanningError, match=r"lies only in piece .* only in piece") as err:
        endpoints(EXACT, ps, pg, b)
    assert "O-P-U-T" in str(err.value) and "np." not in str(err.value)


def test_endpoints_on_a_plane_that_does_not_join_carry_the_planes_that_would():
    """Endpoints refused on a plane whose pieces do not join the points carry the start, the plane and the planes
    that join them: endpoints succeeds in the middle of each, and none holds the refused plane; for a separated
    pair no plane would, and the planes are none."""
    rng = np.random.default_rng(12)
    arm = _arm("wide")
    for _ in range(400):
        ps, pg = _random_point(arm, rng), _random_point(arm, rng)
        r = reach(arm, ps, pg)
        if r.reachable and r.separated_b:
            break
    lo, hi = max(r.separated_b, key=lambda iv: iv[1] - iv[0])
    b = 0.5 * (lo + hi)
    with pytest.raises(PlanningError, match="would work") as err:
        endpoints(arm, ps, pg, b)
    e = err.value
    assert e.point == tuple(ps) and e.b == b and e.b_ranges
    assert not any(a <= b <= z for a, z in e.b_ranges)
    for a, z in e.b_ranges:
        assert endpoints(arm, ps, pg, 0.5 * (a + z)).piece
    ps, pg, r = _separated_pair(EXACT)
    with pytest.raises(PlanningError, match="no plane would") as err:
        endpoints(EXACT, ps, pg, 0.5 * sum(r.overlap[0]))
    assert err.value.b_ranges == ()


def test_a_motion_may_turn_motor_1_past_pi():
    """A pair joined only after a full turn: the goal's configuration has q1 beyond pi, and the line is admissible."""
    rng = np.random.default_rng(4)
    period = turn_period(EXACT)
    for _ in range(400):
        ps, pg = _random_point(EXACT, rng), _random_point(EXACT, rng)
        r = reach(EXACT, ps, pg)
        if r.connected and all(c.turns for c in r.connected):
            break
    else:
        raise AssertionError("no pair joined only across q1 = pi in 400 draws")
    c = max(r.connected, key=lambda c: c.hi - c.lo)
    b = 0.5 * (c.lo + c.hi)
    with pytest.raises(PlanningError):  # in the (-pi, pi] representation the goal is on another plane
        ik_on_plane(EXACT, pg, b)
    e = endpoints(EXACT, ps, pg, b)
    assert abs(e.q_goal[0]) > math.pi
    assert np.abs(forward_kinematics(EXACT, e.q_goal) - pg).max() < 1e-12
    assert pose_constant(EXACT, e.q_goal) == pytest.approx(b, abs=1e-12)
    s = np.linspace(0, 1, 401)[:, None]
    assert np.all(EXACT.limits.admits(e.q_start + s * (e.q_goal - e.q_start)))
    assert period == pytest.approx(TWO_PI * EXACT.lam.sum())


def test_partly_connected_pair_says_where_no_motion_exists():
    """When only some common planes join the points, the summary gives the others as separated."""
    rng = np.random.default_rng(12)
    arm = _arm("wide")
    for _ in range(400):
        ps, pg = _random_point(arm, rng), _random_point(arm, rng)
        r = reach(arm, ps, pg)
        if r.reachable and r.separated_b:
            break
    else:
        raise AssertionError("no partly connected pair in 400 draws")
    assert "different pieces" in r.summary()
    lo, hi = max(r.separated_b, key=lambda iv: iv[1] - iv[0])
    with pytest.raises(PlanningError, match="would work"):
        endpoints(arm, ps, pg, 0.5 * (lo + hi))
