"""The reactionless workspace of one plane (paper Section IV, Eq. 19, Fig. 4).

Every point of it is reached by a configuration on the plane ``lambda . q = b`` [rad] inside the joint
limits, so any two of its points in one connected region can be joined by a reactionless motion. Lengths
[m], angles [rad].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import finite
from ..errors import PlanningError
from ..limits import Limits, distance_to_multiple

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["WORKSPACE_RESOLUTION", "Workspace", "workspace"]

#: Default raster cell size of :func:`workspace` [m].
WORKSPACE_RESOLUTION = 0.005


@dataclass(frozen=True, eq=False)
class Workspace:
    """The reactionless workspace of one plane (Eq. 19, Fig. 4).

    Attributes:
        b: Pose constant [rad].
        limits: Joint limits used.
        points: Sampled end-effector points, shape (m, 2) [m].
        alphas: The admissible (alpha1, alpha2) samples behind them, shape (m, 2) [rad].
        occupancy: Raster, ``occupancy[iy, ix]`` is true when a sample fell in the cell.
        extent: ``(xmin, xmax, ymin, ymax)`` of the raster [m] (matplotlib ``imshow`` order).
        resolution: Raster cell size [m].
    """

    b: float
    limits: Limits
    points: NDArray[np.float64]
    alphas: NDArray[np.float64]
    occupancy: NDArray[np.bool_]
    extent: tuple[float, float, float, float]
    resolution: float

    @property
    def area(self) -> float:
        """Return the raster area [m^2]: occupied cells times ``resolution**2`` (accuracy about one cell row)."""
        return float(self.occupancy.sum()) * self.resolution**2

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Return whether points (..., 2) [m] fall in an occupied raster cell (vectorized)."""
        p = np.asarray(points, dtype=float)
        x0, x1, y0, y1 = self.extent
        ok = np.all(np.isfinite(p), axis=-1) & (p[..., 0] >= x0) & (p[..., 0] < x1) & (p[..., 1] >= y0) \
            & (p[..., 1] < y1)
        p = np.where(ok[..., None], p, 0.0)  # no cast of far or non-finite values to integers
        ix = np.floor((p[..., 0] - x0) / self.resolution).astype(np.int64)
        iy = np.floor((p[..., 1] - y0) / self.resolution).astype(np.int64)
        ny, nx = self.occupancy.shape
        ok &= (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        out = np.zeros(ok.shape, dtype=bool)
        out[ok] = self.occupancy[iy[ok], ix[ok]]
        return out


def workspace(arm: Arm, b: float, n: int = 1_000_000, resolution: float = WORKSPACE_RESOLUTION) -> Workspace:
    """Return the reactionless workspace of the plane ``b`` (Eq. 19).

    The relative angles are sampled on a ``sqrt(n) x sqrt(n)`` grid over the
    limit box; admissible samples (limits and margin) are mapped by Eq. (19),
    ``p = R(b*) R(phi) v(alpha1, alpha2)``, with ``q1 = b* + phi`` kept only
    when it lies in ``(-pi, pi]`` (the angle representation; the poses with
    ``q1`` outside belong to the planes ``b -+ 2 pi (1 + lambda2 + lambda3)``).
    The occupancy raster has cells of ``resolution`` [m] (default 5 mm, which
    the default 10^6 samples fill without holes: neighbouring samples are
    less than 3 mm apart).

    Raises:
        PlanningError: Non-finite b, bad n or resolution.
    """
    bt = finite(b, "b")
    res = finite(resolution, "resolution")
    limits = arm.limits
    if res <= 0:
        raise PlanningError(f"resolution = {resolution!r} must be positive [m]; give e.g. 0.005")
    if int(n) < 4:
        raise PlanningError(f"n = {n!r} is too small; give n >= 4 samples")
    k = max(2, int(math.ceil(math.sqrt(int(n)))))
    lam = arm.lam
    S = float(lam.sum())
    l1, l5, l9 = arm.l1, arm.l5, arm.l9
    # Everything below is separable in (alpha1, alpha2): trig is done on the two 1-D grids only, and
    # the points are one complex matrix product (the k x k grid in a few ms).
    a1 = np.linspace(*limits.alpha1, k)
    a2 = np.linspace(*limits.alpha2, k)
    ph1 = (bt - a1 * (lam[1] + lam[2])) / S  # q1 = b* + phi(a1, a2) (Eq. 18), split as ph1(a1) + ph2(a2)
    ph2 = lam[2] * (math.pi - a2) / S
    m = limits.margin
    ok = (distance_to_multiple(a1, math.pi) >= m)[:, None] & (distance_to_multiple(a2, math.pi) >= m)[None, :]
    ok &= _dist_at_least(a1[:, None] + a2[None, :], m)
    q1 = ph1[:, None] + ph2[None, :]
    ok &= q1 > -math.pi
    ok &= q1 <= math.pi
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
    return Workspace(bt, limits, pts, alphas, occ, (-R, R, -R, R), res)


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
