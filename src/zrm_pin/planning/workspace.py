"""The reactionless workspace of one plane (paper Section IV, Eq. 19, Fig. 4): raster, area, boundary, pieces.

Every point of it is reached by a configuration on the plane ``lambda . q = b`` [rad] inside the joint
limits. On the plane a configuration is fixed by its relative angles (alpha1, alpha2), whose admissible set
splits into convex pieces (:mod:`zrm_pin.planning.pieces`); the workspace is the union of the pieces' images
under Eq. (19), ``p = R(q1) v(alpha1, alpha2)`` with ``q1`` from Eq. (18). Two points of the image of one piece
are joined by a reactionless motion (the straight joint line between their configurations in the piece);
points reached only from different pieces are not. Lengths [m], angles [rad].

Two outputs, at two costs:

* :func:`workspace` samples the relative angles on a grid and marks a raster (fast, about 30 ms for the
  default 10^6 samples): :attr:`Workspace.points`, :attr:`Workspace.occupancy`, :attr:`Workspace.raster_area`.
  The raster counts every cell a sample falls in whole, so it reads the area a few percent high.
* On first use, :attr:`Workspace.area`, :attr:`Workspace.region`, :attr:`Workspace.boundary` and
  :attr:`Workspace.pieces` mesh each piece into cells of :data:`WORKSPACE_MESH` rad clipped exactly to the
  piece, split them into triangles, map the corners by Eq. (19) and take the union of the triangles
  (shapely), once at the mesh step and once at twice it (about 0.3 s). The union converges as the square of
  the step; the area error given is the plain difference of the two areas (about three times the error of
  the finer one), and the step is halved until it is below :data:`AREA_TOLERANCE` of the area.

The angle ``q1`` is not limited: motor 1 turns past pi continuously, so the workspace of ``b`` holds every
pose of the plane, whatever its ``q1``, and is the same for ``b + 2 pi (1 + lambda2 + lambda3) k``
(see :mod:`zrm_pin.planning.pieces`). :func:`zrm_pin.planning.ik.ik_on_plane` works in the representation
``q1`` in ``(-pi, pi]``: a point of this workspace whose poses all have ``q1`` beyond pi is solved there on
the plane ``b -+ 2 pi (1 + lambda2 + lambda3)``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import count, finite, shown
from .._checks import points as as_points
from ..arm import an_arm
from ..errors import PlanningError
from ..limits import Limits, angles_from_relative, distance_to_multiple
from .kinematics import _forward_kinematics
from .pieces import PlanePiece, PlanePieces, _plane_q1

if TYPE_CHECKING:
    import shapely

    from ..arm import Arm

__all__ = ["AREA_TOLERANCE", "MAX_MESH", "MAX_RASTER_SAMPLES", "MAX_RASTER_SIDE", "MIN_MESH", "WORKSPACE_MESH",
           "WORKSPACE_RESOLUTION", "Workspace", "WorkspacePiece", "workspace"]

#: Default raster cell size of :func:`workspace` [m].
WORKSPACE_RESOLUTION = 0.005

#: Default mesh step of the converged area in (alpha1, alpha2) [rad] (the finer of the two meshes).
WORKSPACE_MESH = 0.04

#: Relative area error the mesh is refined to (the plain difference of the two meshes' areas).
AREA_TOLERANCE = 0.005

#: Most halvings of the mesh step made to reach :data:`AREA_TOLERANCE`.
MAX_REFINEMENTS = 3

#: Area [m^2] under which a hole or a part of a union is a speck of rounding (where the clipped cells of two
#: neighbours meet one rounding step apart), and is dropped.
SPECK = 1e-12

#: Smallest mesh step taken [rad] (a finer one costs seconds per piece).
MIN_MESH = 0.005

#: Largest mesh step taken [rad].
MAX_MESH = 0.5

#: Most raster samples of :func:`workspace` (a 2000 x 2000 grid of the relative angles: about 0.4 GB and 1 s;
#: the default is 10^6).
MAX_RASTER_SAMPLES = 4_000_000

#: Most raster cells a side (64 million cells at most, 64 MB): the smallest resolution is the arm's span
#: ``2 (l1 + l5 + l9)`` over this, about 0.35 mm for Table I.
MAX_RASTER_SIDE = 8000


@dataclass(frozen=True, eq=False)
class WorkspacePiece:
    """The image of one admissible piece of the plane: points joined to each other by a reactionless motion.

    Attributes:
        index: Index of the piece (in :attr:`Workspace.pieces` and :func:`~zrm_pin.planning.pieces.plane_pieces`).
        label: The piece's label (e.g. ``"001"``, see :class:`~zrm_pin.planning.pieces.PlanePiece`).
        area: Area of the image [m^2].
        area_error: Estimated error of ``area`` [m^2] (plain difference of two mesh steps).
        region: The image, a shapely (Multi)Polygon [m].
        piece: The piece in (alpha1, alpha2).
    """

    index: int
    label: str
    area: float
    area_error: float
    region: shapely.Polygon | shapely.MultiPolygon = field(repr=False)
    piece: PlanePiece = field(repr=False)

    @property
    def boundary(self) -> list[NDArray[np.float64]]:
        """Return the boundary rings (outer rings and holes), each (N, 2) [m], closed (last = first)."""
        return _rings(self.region)


@dataclass(frozen=True)
class _Converged:
    pieces: tuple[WorkspacePiece, ...]
    region: Any
    area: float
    area_error: float
    mesh: float


@dataclass(frozen=True, eq=False)
class Workspace:
    """The reactionless workspace of one plane (Eq. 19, Fig. 4).

    The raster fields are filled by :func:`workspace`; ``area``, ``area_error``, ``region``, ``boundary``,
    ``pieces`` and the membership tests are computed on first use (about 0.3 s) and kept.

    Attributes:
        b: Pose constant [rad].
        limits: Joint limits used.
        points: Sampled end-effector points, shape (m, 2) [m].
        alphas: The admissible (alpha1, alpha2) samples behind them, shape (m, 2) [rad].
        occupancy: Raster, ``occupancy[iy, ix]`` is true when a sample fell in the cell.
        extent: ``(xmin, xmax, ymin, ymax)`` of the raster [m] (matplotlib ``imshow`` order).
        resolution: Raster cell size [m].
        arm: The arm.
        mesh: Mesh step of the converged area [rad] (refined further if needed).
    """

    b: float
    limits: Limits
    points: NDArray[np.float64]
    alphas: NDArray[np.float64]
    occupancy: NDArray[np.bool_]
    extent: tuple[float, float, float, float]
    resolution: float
    arm: Arm = field(repr=False)
    mesh: float = WORKSPACE_MESH

    # -- the raster ----------------------------------------------------------
    @property
    def raster_area(self) -> float:
        """Return the raster area [m^2]: occupied cells times ``resolution**2`` (reads high by the boundary cells)."""
        return float(self.occupancy.sum()) * self.resolution**2

    # -- converged -----------------------------------------------------------
    @functools.cached_property
    def _converged(self) -> _Converged:
        return _converge(self.arm, self.b, PlanePieces.from_limits(self.arm.limits), self.mesh)

    @property
    def area(self) -> float:
        """Return the area of the workspace [m^2], converged to :data:`AREA_TOLERANCE` or better (``area_error``)."""
        return self._converged.area

    @property
    def area_error(self) -> float:
        """Return the estimated error of :attr:`area` [m^2]: the plain difference between two mesh steps."""
        return self._converged.area_error

    @property
    def mesh_used(self) -> float:
        """Return the mesh step [rad] the area was converged at (``mesh`` or finer)."""
        return self._converged.mesh

    @property
    def region(self) -> shapely.Polygon | shapely.MultiPolygon:
        """Return the workspace as a shapely (Multi)Polygon [m]: the union of the pieces' images."""
        return self._converged.region

    @property
    def boundary(self) -> list[NDArray[np.float64]]:
        """Return the boundary rings of :attr:`region` (outer rings and holes), each (N, 2) [m], closed."""
        return _rings(self.region)

    @property
    def pieces(self) -> tuple[WorkspacePiece, ...]:
        """Return the image of each admissible piece, indexed as :func:`~zrm_pin.planning.pieces.plane_pieces`."""
        return self._converged.pieces

    # -- membership ----------------------------------------------------------
    def pieces_of(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Return, for points (..., 2) [m], which pieces reach each one: a mask of shape (..., n_pieces).

        A point can be reached from several pieces (several configurations on the plane); a motion joins two
        points when some piece reaches both.

        Raises:
            PlanningError: ``points`` are not finite (x, y) pairs of shape (..., 2) [m].
        """
        import shapely

        p = as_points(points)
        x, y = p[..., 0].ravel(), p[..., 1].ravel()
        cols = [shapely.intersects_xy(wp.region, x, y) for wp in self.pieces]
        mask = np.stack(cols, axis=-1) if cols else np.zeros((x.size, 0), dtype=bool)
        return mask.reshape(p.shape[:-1] + (len(self.pieces),))

    def piece_of(self, points: ArrayLike) -> NDArray[np.int64]:
        """Return, for points (..., 2) [m], the lowest index of the pieces reaching each one, -1 if none.

        :meth:`pieces_of` gives all of them (a point may be reached from several pieces).
        """
        mask = self.pieces_of(points)
        return np.where(mask.any(axis=-1), mask.argmax(axis=-1), -1).astype(np.int64)

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Return whether points (..., 2) [m] lie in the workspace (its converged region, boundary included)."""
        return np.asarray(self.pieces_of(points).any(axis=-1), dtype=bool)


def workspace(arm: Arm, b: float, n: int = 1_000_000, resolution: float = WORKSPACE_RESOLUTION,
              mesh: float = WORKSPACE_MESH) -> Workspace:
    """Return the reactionless workspace of the plane ``b`` (Eq. 19).

    The relative angles are sampled on a ``sqrt(n) x sqrt(n)`` grid over the
    limit box; admissible samples (limits and margin) are mapped by Eq. (19),
    ``p = R(q1) v(alpha1, alpha2)`` with ``q1`` from Eq. (18), whatever its value
    (motor 1 turns freely; the poses with ``q1`` outside ``(-pi, pi]`` belong, in
    that representation, to the planes ``b -+ 2 pi (1 + lambda2 + lambda3)``).
    The occupancy raster has cells of ``resolution`` [m] (default 5 mm, which
    the default 10^6 samples fill without holes: neighbouring samples are
    less than 3 mm apart). The converged area, boundary and pieces are
    computed on first use (see :class:`Workspace`).

    Args:
        arm: The arm (lengths, plane normal, limits).
        b: Pose constant [rad].
        n: Number of raster samples of the relative angles (4 to :data:`MAX_RASTER_SAMPLES`).
        resolution: Raster cell size [m], from the arm's span ``2 (l1 + l5 + l9)`` over :data:`MAX_RASTER_SIDE`
            (about 0.35 mm) to the span itself.
        mesh: Mesh step of the converged area [rad], in [:data:`MIN_MESH`, :data:`MAX_MESH`].

    Raises:
        PlanningError: Non-finite b, bad n, resolution or mesh (the message gives the bounds).
    """
    an_arm(arm, "workspace")
    bt = finite(b, "b")
    l1, l5, l9 = arm.l1, arm.l5, arm.l9
    span = 2.0 * float(l1 + l5 + l9)
    res = finite(resolution, "resolution")
    finest = span / MAX_RASTER_SIDE
    if not finest <= res <= span:
        raise PlanningError(
            f"resolution = {shown(resolution)} m is outside [{finest:.2g}, {span:.3g}] m (a raster of at most "
            f"{MAX_RASTER_SIDE} cells a side over the arm's span of {span:.3g} m); give e.g. "
            f"{WORKSPACE_RESOLUTION:g} m"
        )
    n_samples = count(n, "n", 4, PlanningError, maximum=MAX_RASTER_SAMPLES,
                      what="raster samples (about 100 bytes each)")
    h = finite(mesh, "mesh")
    if not MIN_MESH <= h <= MAX_MESH:
        raise PlanningError(f"mesh = {shown(mesh)} rad is outside [{MIN_MESH:g}, {MAX_MESH:g}] rad; give e.g. "
                            f"{WORKSPACE_MESH:g} rad")
    limits = arm.limits
    k = max(2, int(math.ceil(math.sqrt(n_samples))))
    # Everything below is separable in (alpha1, alpha2): trig is done on the two 1-D grids only, and
    # the points are one complex matrix product (the k x k grid in a few ms).
    a1 = np.linspace(*limits.alpha1, k)
    a2 = np.linspace(*limits.alpha2, k)
    # q1 (Eq. 18) is linear in (alpha1, alpha2): q1 = ph1(alpha1) + ph2(alpha2)
    ph1 = _plane_q1(arm, bt, a1, math.pi)
    ph2 = _plane_q1(arm, 0.0, 0.0, a2)
    m = limits.margin
    ok = (distance_to_multiple(a1, math.pi) >= m)[:, None] & (distance_to_multiple(a2, math.pi) >= m)[None, :]
    ok &= _dist_at_least(a1[:, None] + a2[None, :], m)
    # v = l1 - l5 e(a1) + l9 e(a1 + a2); p = e(q1) v = A(a1) B(a2) + C(a1) D(a2), with
    # A = e(ph1) (l1 - l5 e(a1)), B = e(ph2), C = l9 e(ph1) e(a1), D = e(ph2) e(a2)
    e1 = np.cos(a1) + 1j * np.sin(a1)
    e2 = np.cos(a2) + 1j * np.sin(a2)
    E1 = np.cos(ph1) + 1j * np.sin(ph1)
    E2 = np.cos(ph2) + 1j * np.sin(ph2)
    left = np.stack([E1 * (l1 - l5 * e1), l9 * E1 * e1], axis=1)
    right = np.stack([E2, E2 * e2])
    z = (left @ right)[ok]
    pts = z.view(np.float64).reshape(-1, 2)
    i1, i2 = np.nonzero(ok)
    alphas = np.empty_like(pts)
    alphas[:, 0] = a1[i1]
    alphas[:, 1] = a2[i2]
    R = math.ceil((l1 + l5 + l9) / res + 1) * res
    nx = int(round(2 * R / res))
    cell = np.floor((pts + R) / res)
    np.clip(cell, 0, nx - 1, out=cell)
    cell = cell.astype(np.int64)
    flat = cell[:, 1] * nx + cell[:, 0]
    occ_flat = np.zeros(nx * nx, dtype=bool)
    occ_flat[flat] = True
    occ = occ_flat.reshape(nx, nx)
    return Workspace(bt, limits, pts, alphas, occ, (-R, R, -R, R), res, arm, h)


# --------------------------------------------------------------------------- internals


def _dist_at_least(t: NDArray[np.float64], m: float) -> NDArray[np.bool_]:
    """Return ``distance_to_multiple(t, pi) >= m``, faster for angles in [0, 2 pi).

    There ``t mod pi`` is ``t`` or ``t - pi``, exactly.
    """
    if t.size == 0 or not (t.min() >= 0.0 and t.max() < 2.0 * math.pi):
        return distance_to_multiple(t, math.pi) >= m
    r = t - math.pi
    np.copyto(r, t, where=t < math.pi)
    ok = r >= m
    np.subtract(math.pi, r, out=r)
    ok &= r >= m
    return ok


def _converge(arm: Arm, b: float, pieces: PlanePieces, mesh: float) -> _Converged:
    """Return the pieces' images and their union, the mesh halved until the area difference is in tolerance."""
    import shapely

    h = mesh
    coarse = [_piece_image(arm, b, p, 2.0 * h) for p in pieces]
    fine = [_piece_image(arm, b, p, h) for p in pieces]
    for refinement in range(MAX_REFINEMENTS + 1):
        union_c, union_f = shapely.union_all(coarse), _clean(shapely.union_all(fine))
        area, error = float(union_f.area), abs(float(union_f.area) - float(union_c.area))
        if error <= AREA_TOLERANCE * area or refinement == MAX_REFINEMENTS or h / 2.0 < MIN_MESH:
            break
        h /= 2.0
        coarse, fine = fine, [_piece_image(arm, b, p, h) for p in pieces]
    out = tuple(WorkspacePiece(p.index, p.label, float(f.area), abs(float(f.area) - float(c.area)), f, p)
                for p, c, f in zip(pieces, coarse, fine, strict=True))
    shapely.prepare(union_f)
    for wp in out:
        shapely.prepare(wp.region)
    return _Converged(out, union_f, area, error, h)


def _piece_image(arm: Arm, b: float, piece: PlanePiece, h: float) -> Any:
    """Return the union of the images (Eq. 19 on the plane b) of the piece meshed at step ``h`` [rad].

    Cells of a grid of step at most ``h`` are clipped exactly to the (convex) piece, fanned into triangles in
    (alpha1, alpha2), and the triangles' corners mapped: each image triangle is a simple polygon (even where
    the map folds), and the union of them all is the image up to ``O(h^2)``.
    """
    import shapely

    poly = piece.polygon
    x0, y0, x1, y1 = poly.bounds
    nx, ny = max(1, math.ceil((x1 - x0) / h)), max(1, math.ceil((y1 - y0) / h))
    xs, ys = np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1)
    X0, Y0 = np.meshgrid(xs[:-1], ys[:-1])
    X1, Y1 = np.meshgrid(xs[1:], ys[1:])
    cells = shapely.intersection(shapely.box(X0.ravel(), Y0.ravel(), X1.ravel(), Y1.ravel()), poly)
    cells = cells[(shapely.get_type_id(cells) == 3) & (shapely.area(cells) > 0.0)]  # polygons with area
    coords, owner = shapely.get_coordinates(cells, return_index=True)
    count = np.bincount(owner, minlength=len(cells))
    first = np.concatenate([[0], np.cumsum(count)[:-1]])
    n_tri = count - 3  # a closed ring of c coordinates has c - 1 corners, fanned into c - 3 triangles
    cell_of = np.repeat(np.arange(len(cells)), n_tri)
    k = np.arange(int(n_tri.sum())) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri) + 1
    i0 = first[cell_of]
    a1, a2 = coords[:, 0], coords[:, 1]
    p = _forward_kinematics(arm, angles_from_relative(_plane_q1(arm, b, a1, a2), a1, a2))
    tris = shapely.polygons(np.stack([p[i0], p[i0 + k], p[i0 + k + 1]], axis=1))
    tris = tris[shapely.area(tris) > 1e-20]  # a triangle mapped onto a line adds nothing
    return _clean(shapely.union_all(tris))


def _clean(geom: Any) -> Any:
    """Return a (Multi)Polygon without the specks of rounding: holes and parts under :data:`SPECK` m^2."""
    import shapely

    polys = []
    for poly in getattr(geom, "geoms", [geom]):
        if shapely.get_type_id(poly) != 3 or poly.area < SPECK:
            continue
        holes = [r for r in poly.interiors if shapely.Polygon(r).area >= SPECK]
        polys.append(shapely.Polygon(poly.exterior, holes))
    return shapely.MultiPolygon(polys) if len(polys) != 1 else polys[0]


def _rings(geom: Any) -> list[NDArray[np.float64]]:
    """Return the outer rings and holes of a (Multi)Polygon, each (N, 2) [m]."""
    import shapely

    polys = list(getattr(geom, "geoms", [geom]))
    out: list[NDArray[np.float64]] = []
    for poly in polys:
        if poly.is_empty or shapely.get_type_id(poly) != 3:
            continue
        out.append(np.asarray(poly.exterior.coords, dtype=float))
        out.extend(np.asarray(r.coords, dtype=float) for r in poly.interiors)
    return out
