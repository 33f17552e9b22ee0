"""Tests of zrm_pin.planning.workspace: the reactionless workspace of a plane (Eq. 19, Fig. 4)."""

from __future__ import annotations

import contextlib
import math
import re
from functools import cache

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from zrm_pin import Arm
from zrm_pin.errors import PlanningError, ZrmError
from zrm_pin.limits import DEFAULT_LIMITS, Limits, angles_from_relative, relative_angles
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.kinematics import augmented_jacobian, forward_kinematics, pose_constant
from zrm_pin.planning.pieces import plane_pieces, turn_period
from zrm_pin.planning.workspace import AREA_TOLERANCE, workspace

from ..conftest import ALPHA, EXACT, PROPERTY, on_plane

ARM = Arm.table_i()
A = (0.50, 0.50)
B = (0.55, 0.90)


def _configs(arm, pt, b):
    """Every admissible configuration of ``pt`` on the plane ``b``, any q1 (IK on b, b -+ one turn, turned back)."""
    period = turn_period(arm)
    out = []
    for k in (-1, 0, 1):
        with contextlib.suppress(ZrmError):
            out += [s.q + 2 * math.pi * k for s in ik_on_plane(arm, pt, b - k * period)]
    return out


@pytest.fixture(scope="module")
def ws24():
    """The reactionless workspace of b = 2.4 rad with default settings (Table I as printed)."""
    return workspace(ARM, 2.4)


@cache
def _exact(b: float, mesh: float = 0.04):
    return workspace(EXACT, b, mesh=mesh)


def test_workspace_raster_is_plausible_and_lazy(ws24):
    """10^6 samples give over half a million admissible points, A and B are inside, the union is not made yet."""
    ws = workspace(ARM, 2.4)
    assert ws.points.shape[0] > 500_000
    assert "_converged" not in ws.__dict__  # the fast path stays fast: the union is made on first use
    assert 0.6 < ws.raster_area < 0.75
    assert ws24.contains([A, B]).all()


def test_workspace_points_are_on_the_plane(ws24):
    """Workspace samples are FK of admissible configurations on the plane b (q1 from the plane, not wrapped)."""
    a1, a2 = ws24.alphas[::5000].T
    q0 = angles_from_relative(0.0, a1, a2)
    # shifting all three angles by d moves b by d (1 + lambda2 + lambda3): put q0 on b = 2.4
    qs = q0 + ((2.4 - pose_constant(ARM, q0)) / ARM.lam.sum())[:, None]
    assert np.allclose(forward_kinematics(ARM, qs), ws24.points[::5000], atol=1e-12)
    assert np.abs(pose_constant(ARM, qs) - 2.4).max() < 1e-12
    assert np.all(DEFAULT_LIMITS.slack_relative(*relative_angles(qs)) > -1e-12)


def test_area_converges_with_the_mesh():
    """Halving the mesh shrinks the area change about fourfold, and the stated error bounds the next refinement."""
    from zrm_pin.planning.workspace import _piece_image  # one mesh step, without refinement

    pieces = plane_pieces(EXACT)
    areas = [shapely.union_all([_piece_image(EXACT, 2.4, p, h) for p in pieces]).area for h in (0.16, 0.08, 0.04, 0.02)]
    d = np.abs(np.diff(areas))
    assert d[1] < d[0] / 2.5 and d[2] < d[1] / 2.5  # second order (the ratio is about 4)
    ws = _exact(2.4)
    assert ws.mesh_used == 0.04 and ws.area == pytest.approx(areas[2], rel=1e-12)
    assert ws.area_error == pytest.approx(d[1], rel=1e-9)  # the plain difference of the two meshes
    assert abs(areas[3] - ws.area) <= ws.area_error  # the finer answer lies within the stated error
    assert ws.area_error <= AREA_TOLERANCE * ws.area
    assert ws.raster_area > ws.area + 5 * ws.area_error  # the raster reads high (boundary cells count whole)


def test_area_agrees_with_monte_carlo_ik_membership():
    """Membership by IK agrees with the region away from its boundary; near it, Monte Carlo bounds the area error,
    and the area reported equals the boundary's shoelace area plus that correction (a 1 % error fails)."""
    ws = _exact(2.4)
    region = ws.region
    rng = np.random.default_rng(7)
    # 1. uniform points over the bounding box: IK and region agree unless within 2 mm of the boundary
    x0, y0, x1, y1 = region.bounds
    pts = rng.uniform((x0 - 0.05, y0 - 0.05), (x1 + 0.05, y1 + 0.05), (300, 2))
    ik_in = np.array([bool(_configs(EXACT, p, 2.4)) for p in pts])
    near = shapely.distance(region.boundary, shapely.points(pts)) < 0.002
    assert np.array_equal(ik_in[~near], ws.contains(pts)[~near])
    # 2. stratified Monte Carlo in the 3 mm band around the boundary, where the two may differ:
    # true area - region area = band area * mean(ik - region) over the band
    band = region.boundary.buffer(0.003)
    bx0, by0, bx1, by1 = band.bounds
    cand = rng.uniform((bx0, by0), (bx1, by1), (60000, 2))
    cand = cand[shapely.contains_xy(band, cand[:, 0], cand[:, 1])][:1200]
    diff = np.array([bool(_configs(EXACT, p, 2.4)) for p in cand], dtype=float) - ws.contains(cand)
    correction = band.area * diff.mean()
    sigma = band.area * math.sqrt(max(np.mean(diff**2), 1.0 / len(cand)) / len(cand))
    assert abs(correction) <= ws.area_error + 4 * sigma
    assert 4 * sigma < 0.002 * ws.area  # the check is fine enough to see a 0.2 % error
    # 3. the area reported against an independent one: the shoelace area of the boundary rings (outer rings
    # counter-clockwise, holes clockwise, as shapely orients them after orient) plus the Monte Carlo correction
    oriented = shapely.geometry.polygon.orient
    polys = [oriented(p) for p in getattr(region, "geoms", [region])]
    rings = [np.asarray(r.coords) for p in polys for r in (p.exterior, *p.interiors)]
    shoelace = sum(0.5 * float(np.sum(r[:-1, 0] * r[1:, 1] - r[1:, 0] * r[:-1, 1])) for r in rings)
    assert abs(ws.area - (shoelace + correction)) <= ws.area_error + 4 * sigma
    assert ws.area_error + 4 * sigma < 0.004 * ws.area  # a 1 % error in the area is far outside


def test_area_does_not_depend_on_the_plane():
    """Another plane rotates the workspace by the change of q1 (Eq. 18); one full turn of b gives the same region."""
    ws, other, turned = _exact(2.4), _exact(3.0), _exact(2.4 + turn_period(EXACT))
    assert turned.region.symmetric_difference(ws.region).area < 1e-9
    rot = (3.0 - 2.4) / EXACT.lam.sum()
    rotated = shapely.affinity.rotate(ws.region, rot, origin=(0, 0), use_radians=True)
    assert rotated.symmetric_difference(other.region).area < 2 * ws.area_error
    assert other.area == pytest.approx(ws.area, abs=ws.area_error)


def test_piece_areas_and_boundary_rings():
    """Pieces carry their areas, errors and regions; the region is their union and the rings rebuild it."""
    ws = _exact(2.4)
    assert [p.label for p in ws.pieces] == plane_pieces(EXACT).labels
    union = shapely.union_all([p.region for p in ws.pieces])
    assert union.symmetric_difference(ws.region).area < 1e-12
    assert sum(p.area for p in ws.pieces) >= ws.area - 1e-12
    assert all(0 <= p.area_error <= AREA_TOLERANCE * p.area for p in ws.pieces)
    rings = ws.boundary
    assert all(r.ndim == 2 and r.shape[1] == 2 and np.array_equal(r[0], r[-1]) for r in rings)
    polys = list(getattr(ws.region, "geoms", [ws.region]))
    assert len(rings) == sum(1 + len(p.interiors) for p in polys)
    assert ws.region.is_valid


def _pieces_by_ik(arm, pt, b):
    return {int(plane_pieces(arm).of_configurations(q)) for q in _configs(arm, pt, b)} - {-1}


def test_piece_of_agrees_with_ik_on_random_points():
    """Away from the pieces' boundaries, pieces_of gives exactly the pieces of the IK solutions on the plane."""
    arm = EXACT.with_limits(Limits(alpha1=(0.05, 2 * math.pi - 0.05), alpha2=(0.05, 2 * math.pi - 0.05)))
    ws = workspace(arm, 2.4, mesh=0.05)
    rng = np.random.default_rng(2)
    pts = rng.uniform(-1.3, 1.3, (400, 2))
    bounds = [p.region.boundary for p in ws.pieces]
    far = np.all([shapely.distance(bd, shapely.points(pts)) > 0.002 for bd in bounds], axis=0)
    mask = ws.pieces_of(pts)
    checked = several = 0
    for p, m, ok in zip(pts, mask, far, strict=True):
        if not ok or math.hypot(*p) < 0.01:
            continue
        by_ik = _pieces_by_ik(arm, p, 2.4)
        assert set(np.nonzero(m)[0].tolist()) == by_ik
        first = ws.piece_of(p)
        assert first == (min(by_ik) if by_ik else -1)
        checked += 1
        several += len(by_ik) > 1
    assert checked > 250 and several > 10  # many points, some reached from several pieces


@settings(PROPERTY, max_examples=150)
@given(a1=ALPHA, a2=ALPHA, k=st.sampled_from((2.0, 2.4, 2.8)))
def test_interior_poses_are_in_their_piece(a1, a2, k):
    """A pose 0.03 rad inside its piece and away from a fold lies in the region of its piece."""
    assume(float(DEFAULT_LIMITS.slack_relative(a1, a2)) > 0.03)
    q = on_plane(k, a1, a2)
    assume(abs(np.linalg.det(augmented_jacobian(EXACT, q))) > 0.02)  # not at a fold of the map
    ws = _exact(k)
    pt = forward_kinematics(EXACT, q)
    i = int(plane_pieces(EXACT).of_configurations(q))
    assert ws.pieces_of(pt)[i] and ws.contains(pt)


@settings(PROPERTY, max_examples=200)
@given(k=st.sampled_from((2.0, 2.4, 2.8)), x=st.floats(-1.4, 1.4), y=st.floats(-1.4, 1.4))
def test_workspace_contains_agrees_with_ik(k, x, y):
    """Away from its boundary (IK agreeing on a ring 1 cm around the point), membership equals IK on the plane."""
    ws = _exact(k)
    ring = [(x + dx, y + dy) for dx in (-0.01, 0.0, 0.01) for dy in (-0.01, 0.0, 0.01)]
    assume(math.hypot(x, y) > 0.02)
    first = bool(_configs(EXACT, (x, y), k))
    assume(all(bool(_configs(EXACT, p, k)) == first for p in ring))
    assert bool(ws.contains(np.array([x, y]))) == first


@settings(max_examples=150, deadline=None)
@given(x=st.floats(-0.3, 0.8), y=st.floats(-0.3, 1.25))
def test_workspace_raster_agrees_with_ik(ws24, x, y):
    """Away from the boundary (one raster cell), raster occupancy equals IK solvability on the plane."""
    h = ws24.resolution
    assume(math.hypot(x, y) > 2 * h)  # the base axis O itself is a degenerate point (q1 undetermined)
    x0, _, y0, _ = ws24.extent
    cells = [(int((x + dx - x0) // h), int((y + dy - y0) // h)) for dx in (-h, 0, h) for dy in (-h, 0, h)]
    near = np.array([ws24.occupancy[iy, ix] for ix, iy in cells])
    if near.all():
        assert _configs(ARM, (x, y), 2.4)
    elif not near.any():
        assert not _configs(ARM, (x, y), 2.4)


def test_membership_shapes_and_bad_points():
    """contains, piece_of and pieces_of keep the leading shape; points out of reach are outside, NaN is refused."""
    ws = _exact(2.4)
    pts = np.array([[A, B], [(-5.0, 0.5), (5.0, 5.0)]])
    assert ws.contains(pts).tolist() == [[True, True], [False, False]]
    assert ws.piece_of(pts).shape == (2, 2) and ws.piece_of(pts)[1].tolist() == [-1, -1]
    assert ws.pieces_of(pts).shape == (2, 2, len(ws.pieces))
    assert ws.contains(np.zeros((0, 2))).shape == (0,)
    with pytest.raises(PlanningError, match="shape 3"):
        ws.contains([1.0, 2.0, 3.0])
    pts[1, 0, 0] = np.nan
    for method in (ws.contains, ws.piece_of, ws.pieces_of):
        with pytest.raises(PlanningError, match=r"points\[1, 0, 0\] = nan is not finite"):
            method(pts)


def test_workspace_rejects_bad_input():
    """Non-finite b, a non-positive resolution, a bad count or mesh raise PlanningError in plain words."""
    with pytest.raises(PlanningError, match="not finite"):
        workspace(ARM, float("nan"))
    with pytest.raises(PlanningError, match=r"resolution = 0 m is outside"):
        workspace(ARM, 2.4, resolution=np.float64(0.0))
    with pytest.raises(PlanningError, match="n = 3"):
        workspace(ARM, 2.4, n=3)
    with pytest.raises(PlanningError, match=r"mesh = 1 rad is outside"):
        workspace(ARM, 2.4, mesh=np.float64(1.0))


def test_fast_angle_band_test_equals_the_modulo_form():
    """The workspace's fast test of the distance to a multiple of pi equals the modulo form, bit for bit."""
    from zrm_pin.limits import distance_to_multiple
    from zrm_pin.planning.workspace import _dist_at_least

    rng = np.random.default_rng(6)
    t = np.concatenate([rng.uniform(0, 2 * np.pi, 10000), [0.0, np.pi, np.nextafter(np.pi, 0), 0.1, 3.0]])
    for m in (0.0, 0.1, 0.5):
        np.testing.assert_array_equal(_dist_at_least(t, m), distance_to_multiple(t, np.pi) >= m)
    wide = np.array([-1.0, 7.0, 12.0])
    np.testing.assert_array_equal(_dist_at_least(wide, 0.1), distance_to_multiple(wide, np.pi) >= 0.1)


def test_workspace_sizes_have_bounds_stated_in_the_error():
    """The raster's sample count, cell size and the mesh step are bounded; the error states the bound, and the
    finest raster allowed has at most MAX_RASTER_SIDE (+2 edge) cells a side."""
    from zrm_pin.planning.workspace import MAX_MESH, MAX_RASTER_SAMPLES, MAX_RASTER_SIDE, MIN_MESH

    with pytest.raises(PlanningError, match=f"more than {MAX_RASTER_SAMPLES} raster samples"):
        workspace(ARM, 2.4, n=MAX_RASTER_SAMPLES + 1)
    span = 2 * (ARM.params.l[0] + ARM.params.l[4] + ARM.params.l[8])  # the arm's reach, both ways
    finest = span / MAX_RASTER_SIDE
    with pytest.raises(PlanningError, match=re.escape(f"outside [{finest:.2g}, {span:.3g}] m")) as err:
        workspace(ARM, 2.4, resolution=1e-9)
    assert f"at most {MAX_RASTER_SIDE} cells a side" in str(err.value)
    for bad in (MIN_MESH / 2, 2 * MAX_MESH):
        with pytest.raises(PlanningError, match=re.escape(f"outside [{MIN_MESH:g}, {MAX_MESH:g}] rad")):
            workspace(ARM, 2.4, mesh=bad)
    ws = workspace(ARM, 2.4, n=10_000, resolution=finest * (1 + 1e-12))
    assert max(ws.occupancy.shape) <= MAX_RASTER_SIDE + 2
