"""Tests of zrm_pin.planning.selfmotion: the self-motion of a point, on the grid and between its samples."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.errors import PlanningError
from zrm_pin.limits import DEFAULT_LIMITS, Limits
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant
from zrm_pin.planning.selfmotion import self_motion

ARM = Arm.table_i()
A = (0.50, 0.50)



_WIDE = Limits(alpha1=(0.05, 2 * math.pi - 0.05), alpha2=(0.05, 2 * math.pi - 0.05), margin=0.05)


def test_self_motion_pieces_are_on_the_point():
    """Every sample of every self-motion piece maps to the point and lies inside the limits."""
    pieces = self_motion(ARM, A, n=500)
    assert pieces
    for piece in pieces:
        assert np.abs(forward_kinematics(ARM, piece.q) - A).max() < 1e-12
        assert np.all(DEFAULT_LIMITS.slack_relative(piece.alpha1, piece.alpha2) > -1e-9)
        assert np.allclose(piece.b, pose_constant(ARM, piece.q))
        assert piece.b_range[0] <= piece.b.min() + 1e-15 and piece.b_range[1] >= piece.b.max() - 1e-15


def test_an_unreachable_point_carries_its_radius_and_the_reachable_range():
    """A point beyond the arm's reach is refused with the point, its radius as the value and the reachable radii as
    the bounds, which it lies outside; a point on the base axis carries the point."""
    far = (1.5, -0.9)
    with pytest.raises(PlanningError, match="unreachable") as err:
        self_motion(ARM, far)
    e = err.value
    assert e.point == far and e.limit == "radius"
    assert e.value == pytest.approx(math.hypot(*far), abs=1e-15)
    assert (e.lower, e.upper) == ARM.reachable_radii
    assert not e.lower <= e.value <= e.upper
    with pytest.raises(PlanningError, match="base axis") as err:
        self_motion(ARM, (0.0, 0.0))
    assert err.value.point == (0.0, 0.0) and err.value.limit is None


def test_fast_mod_and_grid_slack_equal_numpy_to_the_bit():
    """The fast remainder mod pi on [0, 4 pi) and the grid slack equal np.mod and Limits.slack_relative to the bit."""
    from zrm_pin.planning._selfmotion_grid import _mod_pi_below_4pi, slack_on_grid

    rng = np.random.default_rng(3)
    pi, two_pi = math.pi, 2 * math.pi
    edges = np.array([0.0, pi, two_pi, 3 * pi, np.nextafter(pi, 0), np.nextafter(two_pi, 0),
                      np.nextafter(4 * pi, 0), 1e-300, 5e-324])
    t = np.concatenate([rng.uniform(0, 4 * pi, 20000), edges, [math.nan]])
    np.testing.assert_array_equal(_mod_pi_below_4pi(t), np.mod(t, pi))
    for limits in (DEFAULT_LIMITS, _WIDE, Limits(alpha1=(0.0, two_pi), alpha2=(0.0, two_pi), margin=0.0)):
        a1 = np.concatenate([np.linspace(*limits.alpha1, 3001), [pi, two_pi - 1e-12]])
        a1 = np.clip(a1, *limits.alpha1)
        a2 = np.mod(rng.uniform(-2 * two_pi, 2 * two_pi, a1.size), two_pi)
        a2[:4] = [0.0, pi, two_pi, math.nan]
        grid = ARM.with_limits(limits).alpha1_terms(a1)
        np.testing.assert_array_equal(slack_on_grid(limits, grid, a2), limits._slack(a1, a2))  # NaN in a2 too
        np.testing.assert_array_equal(limits._slack(a1[1:], a2[1:])[3:], limits.slack_relative(a1[4:], a2[4:]))


def test_turning_points_inserted_like_a_fresh_grid():
    """Grid arrays with turning points inserted equal those evaluated on the merged grid, bit for bit."""
    from zrm_pin.planning._selfmotion_grid import _insert_turning

    base = ARM.alpha1_grid(2001)
    a1 = base.a1
    cases = [[0.5 * (a1[3] + a1[4])], [0.7 * a1[10] + 0.3 * a1[11], 0.5 * (a1[1500] + a1[1501])],
             [float(a1[7])], [0.5 * (a1[3] + a1[4])] * 2]  # the last two hit a grid value or repeat
    for extra in cases:
        grid, turning = _insert_turning(ARM, base, extra)
        ref = ARM.alpha1_terms(np.unique(np.concatenate([a1, extra])))
        for got, want in zip(grid, ref, strict=True):
            np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(grid.a1[turning], np.unique(extra))


# points where the default grid (n = 2001) used to miss a piece that n = 16001 finds, found by searching random
# points: an island narrower than the grid spacing, a q1 wrap between a refined end and the grid, a run of one
# boundary sample at an alpha1 limit (default limits); the same at the lower limit and islands on both branches
# (wide limits)
_SUB_GRID_POINTS = [
    (DEFAULT_LIMITS, (0.2701493327630384, -0.10586851046879901)),
    (DEFAULT_LIMITS, (-0.19864992357309508, 0.4900037653270271)),
    (DEFAULT_LIMITS, (0.4368254077425211, -1.16546174025832)),
    (_WIDE, (0.10967340070478637, 0.23961802162750956)),
    (_WIDE, (-0.09267818012689712, -0.2477184277057826)),
]


def _random_points(seed: int, limits: Limits, n: int) -> list[tuple[float, float]]:
    # uniform in radius and angle over the reachable annulus; 2 cm off the base axis, where the self-motion is a
    # tiny loop whose turning points (|c| = 1 nearly tangent) are only known to about 1e-8 rad
    rmin, rmax = ARM.with_limits(limits).reachable_radii
    rng = np.random.default_rng(seed)
    r, th = rng.uniform(max(rmin, 0.02), rmax, n), rng.uniform(-math.pi, math.pi, n)
    return [(float(x), float(y)) for x, y in zip(r * np.cos(th), r * np.sin(th), strict=True)]


def _pieces_or_none(pt, limits, n=2001):
    try:
        return sorted(self_motion(ARM.with_limits(limits), pt, n=n), key=lambda p: (p.branch, float(p.alpha1[0])))
    except PlanningError:
        return []


def test_default_grid_finds_the_pieces_of_a_fine_grid():
    """On seeded random points and on points the grid used to miss, self_motion finds the pieces n = 16001 finds,
    with the same b ranges (1e-11 rad)."""
    cases = [(lim, pt) for lim in (DEFAULT_LIMITS, _WIDE) for pt in _random_points(0, lim, 100)]
    for limits, pt in cases + _SUB_GRID_POINTS:
        got, ref = _pieces_or_none(pt, limits), _pieces_or_none(pt, limits, n=16001)
        assert [p.branch for p in got] == [p.branch for p in ref], pt
        for p, r in zip(got, ref, strict=True):
            assert abs(p.alpha1[0] - r.alpha1[0]) <= 1e-9 and abs(p.alpha1[-1] - r.alpha1[-1]) <= 1e-9, pt
            # the extrema of b between samples are refined into the pieces: both grids give the same b range
            assert p.b_range == pytest.approx(r.b_range, abs=1e-11), pt


@pytest.mark.parametrize(("limits", "pt"), _SUB_GRID_POINTS)
def test_sub_grid_pieces_are_admissible_and_reach_ik(limits, pt):
    """Every piece, also those narrower than the grid, is on the point, admissible, q1 in (-pi, pi], and IK finds it."""
    pieces = self_motion(ARM.with_limits(limits), pt)
    spacing = (limits.alpha1[1] - limits.alpha1[0]) / 2000
    assert any(p.alpha1[-1] - p.alpha1[0] < spacing for p in pieces)
    for p in pieces:
        assert np.all(np.diff(p.alpha1) > 0)
        assert np.abs(forward_kinematics(ARM, p.q) - pt).max() < 1e-12
        assert np.all(limits.slack_relative(p.alpha1, p.alpha2) >= -1e-12)
        assert np.all(p.q[:, 0] > -math.pi - 1e-12) and np.all(p.q[:, 0] <= math.pi + 1e-12)
        assert np.allclose(p.b, pose_constant(ARM, p.q), atol=1e-12, rtol=0)
        b = 0.5 * (p.b_range[0] + p.b_range[1])
        sols = ik_on_plane(ARM.with_limits(limits), pt, b)
        assert any(s.branch == p.branch and p.alpha1[0] - 1e-12 <= s.alpha1 <= p.alpha1[-1] + 1e-12 for s in sols)


def test_fast_mod_2pi_equals_numpy_to_the_bit():
    """The branch's remainder mod 2 pi on [-2 pi, 2 pi) equals np.mod to the bit, signed zeros and NaN included."""
    from zrm_pin.planning._selfmotion_grid import _mod_2pi_from_minus_2pi

    two_pi = 2 * math.pi
    edges = [-two_pi, np.nextafter(-two_pi, 0), -math.pi, -1e-17, -5e-324, -0.0, 0.0, 5e-324, math.pi,
             np.nextafter(two_pi, 0), math.nan]
    t = np.concatenate([np.random.default_rng(4).uniform(-two_pi, two_pi, 20000), edges])
    np.testing.assert_array_equal(_mod_2pi_from_minus_2pi(t).view(np.int64), np.mod(t, two_pi).view(np.int64))


def test_kept_curves_are_handed_out_as_copies():
    """Changing the pieces self_motion returns changes nothing the arm keeps: the next call equals a fresh one."""
    arm = Arm.exact()
    first = self_motion(arm, A)
    first[0].q[:] = 0.0
    first.clear()
    again = self_motion(arm, A)
    arm.curves.clear()
    fresh = self_motion(arm, A)
    assert len(again) == len(fresh)
    for x, y in zip(again, fresh, strict=True):
        np.testing.assert_array_equal(x.q, y.q)
        assert x.b_range == y.b_range


def test_extrema_of_b_are_samples_of_their_piece():
    """Every extremum of b along a piece (found by dense sampling between its samples) is matched by a sample, so
    the b range is that of the samples; and the sample count is bounded, stated in the error."""
    from zrm_pin._checks import MAX_SAMPLES

    for limits, pt in [(lim, p) for lim in (DEFAULT_LIMITS, _WIDE) for p in _random_points(5, lim, 25)]:
        for p in _pieces_or_none(pt, limits):
            assert p.b_range == (p.b.min(), p.b.max())
            fine = np.linspace(p.alpha1[0], p.alpha1[-1], 20001)[1:-1]
            b = p.at(fine)[1]
            assert b.min() >= p.b_range[0] - 1e-12 and b.max() <= p.b_range[1] + 1e-12, pt
    with pytest.raises(PlanningError, match=f"at most {MAX_SAMPLES} alpha1 samples"):
        self_motion(ARM, A, n=MAX_SAMPLES + 1)
    assert self_motion(ARM, A, n=MAX_SAMPLES)
