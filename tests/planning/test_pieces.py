"""Tests of zrm_pin.planning.pieces: the admissible pieces of a plane in (alpha1, alpha2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from scipy import ndimage

from zrm_pin import Arm
from zrm_pin.errors import PlanningError
from zrm_pin.limits import DEFAULT_LIMITS, Limits, angles_from_relative
from zrm_pin.planning.kinematics import pose_constant
from zrm_pin.planning.pieces import PlanePieces, plane_pieces, plane_q1, turn_period

from ..conftest import EXACT

TWO_PI = 2 * math.pi

#: Limit sets with one, two and many pieces (the last with all three bands inside the box).
LIMIT_SETS = {
    "default": DEFAULT_LIMITS,
    "alpha2 above pi": Limits(alpha1=(0.2, math.pi - 0.2), alpha2=(math.pi + 0.2, TWO_PI - 0.2)),
    "wide": Limits(alpha1=(0.05, TWO_PI - 0.05), alpha2=(0.05, TWO_PI - 0.05), margin=0.1),
    "one strip": Limits(alpha1=(0.3, 1.2), alpha2=(0.3, 1.2)),
}


def _random_limits(rng: np.random.Generator) -> Limits:
    """Return random limits that leave something admissible."""
    while True:
        lo1, hi1 = np.sort(rng.uniform(0.0, TWO_PI, 2))
        lo2, hi2 = np.sort(rng.uniform(0.0, TWO_PI, 2))
        try:
            return Limits((lo1, hi1), (lo2, hi2), float(rng.uniform(0.03, 0.3)))
        except PlanningError:  # nothing admissible: draw again
            continue


def _grid(limits: Limits, k: int = 700) -> tuple[np.ndarray, np.ndarray]:
    a1 = np.linspace(*limits.alpha1, k)
    a2 = np.linspace(*limits.alpha2, k)
    return np.meshgrid(a1, a2, indexing="ij")


def _check_against_flood_fill(limits: Limits, min_area: float) -> None:
    """Label the admissible grid by flood fill and check it against the pieces."""
    pieces = PlanePieces.from_limits(limits)
    A1, A2 = _grid(limits)
    ok = limits.admits_relative(A1, A2)
    comp, n = ndimage.label(ok)  # 4-connected components of the admissible samples
    idx = pieces.piece_of(A1, A2)
    assert np.array_equal(idx >= 0, ok)  # admissible exactly where in a piece
    seen = {}
    for c in range(1, n + 1):
        ids = np.unique(idx[comp == c])
        assert len(ids) == 1, f"component {c} spans pieces {ids}"
        assert ids[0] >= 0
        assert ids[0] not in seen, "two flood-fill components were given one piece"
        seen[int(ids[0])] = c
    for p in pieces:
        if p.area > min_area:
            assert p.index in seen, f"piece {p.label} ({p.area:.3g} rad^2) was not found by the flood fill"


@pytest.mark.parametrize("name", list(LIMIT_SETS))
def test_pieces_match_a_flood_fill_of_the_admissible_grid(name):
    """Each flood-fill component of the admissible (alpha1, alpha2) grid is one piece, and every piece one component."""
    _check_against_flood_fill(LIMIT_SETS[name], min_area=0.0)


def test_pieces_match_a_flood_fill_for_random_limits():
    """For random limits and margins the pieces are the flood-fill components (pieces too thin for the grid aside)."""
    rng = np.random.default_rng(11)
    for _ in range(12):
        _check_against_flood_fill(_random_limits(rng), min_area=0.02)


@pytest.mark.parametrize("name", list(LIMIT_SETS))
def test_piece_polygons_are_the_admissible_sets(name):
    """Each piece polygon holds exactly its admissible grid samples, its area matches their count, and it is convex."""
    limits = LIMIT_SETS[name]
    pieces = PlanePieces.from_limits(limits)
    A1, A2 = _grid(limits)
    idx = pieces.piece_of(A1, A2)
    cell = (A1[1, 0] - A1[0, 0]) * (A2[0, 1] - A2[0, 0])
    for p in pieces:
        poly = p.polygon
        assert poly.is_valid and poly.area == pytest.approx(p.area, rel=1e-12)
        assert poly.convex_hull.area == pytest.approx(p.area, rel=1e-12)  # convex
        inside = shapely.intersects_xy(poly.buffer(1e-9), A1, A2)
        deep = shapely.intersects_xy(poly.buffer(-1e-6), A1, A2)
        assert np.all(idx[deep] == p.index)
        assert not np.any((idx == p.index) & ~inside)
        # area by counting samples: within one sample row along the perimeter
        assert abs((idx == p.index).sum() * cell - p.area) < poly.length * 1.5 * math.sqrt(cell)
        # the corners lie on the boundary of the admissible set
        assert np.abs(limits.slack_relative(p.vertices[:, 0], p.vertices[:, 1])).max() < 1e-12


def test_straight_lines_stay_in_a_piece():
    """The segment between two points of one piece is admissible everywhere (the pieces are convex)."""
    rng = np.random.default_rng(3)
    limits = LIMIT_SETS["wide"]
    pieces = PlanePieces.from_limits(limits)
    a = rng.uniform(0.0, TWO_PI, (20000, 2))
    i = pieces.piece_of(a[:, 0], a[:, 1])
    s = np.linspace(0.0, 1.0, 101)[:, None]
    tried = 0
    for k in range(len(pieces)):
        pts = a[i == k]
        for p, q in zip(pts[:-1:7], pts[1::7], strict=False):
            line = p + s * (q - p)
            assert np.all(limits.admits_relative(line[:, 0], line[:, 1]))
            tried += 1
    assert tried > 500


def test_margin_zero_is_one_piece():
    """With margin 0 a flat parallelogram is admitted, so the whole limit box is one piece."""
    limits = Limits(alpha1=(0.0, TWO_PI), alpha2=(0.0, TWO_PI), margin=0.0)
    pieces = PlanePieces.from_limits(limits)
    assert len(pieces) == 1 and pieces[0].label == "all"
    A1, A2 = _grid(limits, 200)
    assert np.all(pieces.piece_of(A1, A2) == 0)
    assert pieces[0].area == pytest.approx(TWO_PI**2)


def test_default_pieces_are_split_by_the_o_p_u_t_band():
    """The default limits give two pieces, alpha1 + alpha2 below and above pi, separated by the O-P-U-T band."""
    pieces = plane_pieces(EXACT)
    assert pieces.labels == ["000", "001"]
    (_, _, s0), (_, _, s1) = pieces[0].ranges(), pieces[1].ranges()
    assert s0[1] == pytest.approx(math.pi - 0.1) and s1[0] == pytest.approx(math.pi + 0.1)
    assert "O-P-U-T" in pieces.separation(0, 1) and "O-P-R-Q" not in pieces.separation(0, 1)
    assert "alpha1 + alpha2 in [3.2416" in pieces[1].describe()


def test_piece_of_configurations_and_angle_reduction():
    """Pieces of configurations use their relative angles reduced to [0, 2 pi), as the limits do; NaN is refused."""
    pieces = plane_pieces(EXACT)
    q = angles_from_relative(np.array([0.3, -2.0, 1.0]), np.array([1.0, 2.0, 2.0]), np.array([1.0, 2.0, 1.1]))
    assert pieces.of_configurations(q).tolist() == [0, 1, -1]  # the last: alpha1 + alpha2 = 3.1, in the band
    assert pieces.piece_of(1.0 + TWO_PI, 1.0 - TWO_PI) == 0
    with pytest.raises(PlanningError, match="alpha1 = nan is not finite"):
        pieces.piece_of(np.nan, 1.0)


def test_plane_q1_puts_configurations_on_the_plane():
    """plane_q1 gives the q1 with which (alpha1, alpha2) lie on the plane b, for any b (no wrapping)."""
    rng = np.random.default_rng(5)
    a1, a2, b = rng.uniform(0, TWO_PI, 50), rng.uniform(0, TWO_PI, 50), rng.uniform(-30, 30, 50)
    q = angles_from_relative(plane_q1(EXACT, b, a1, a2), a1, a2)
    assert np.abs(pose_constant(EXACT, q) - b).max() < 1e-12
    # a full turn of every angle moves b by the turn period
    assert np.abs(pose_constant(EXACT, q + TWO_PI) - b - turn_period(EXACT)).max() < 1e-12


def test_pieces_of_an_arm_follow_its_limits():
    """plane_pieces(arm) uses the arm's limits."""
    arm = Arm.exact().with_limits(LIMIT_SETS["wide"])
    assert len(plane_pieces(arm)) == len(PlanePieces.from_limits(LIMIT_SETS["wide"])) == 8
