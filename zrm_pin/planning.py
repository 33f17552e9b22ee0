"""Reactionless planning on the planes ``lambda . q = b`` (paper Section IV).

A motion is reactionless when its pose constant ``b = lambda . q`` (Eq. 14)
stays fixed, so start, via points and goal must lie on one plane. This module
answers which planes a point can be reached on (Fig. 3), which points a plane
reaches (the reactionless workspace, Eq. 19, Fig. 4), and builds geometric
paths on a plane for a timing module.

Conventions are those of :mod:`zrm_pin.kinematics`: angles [rad] with ``q1``
in ``(-pi, pi]``, ``q2 = q1 + alpha1``, ``q3 = q2 + alpha2 - pi``; lengths [m].
A full turn of the arm shifts ``b`` by ``2 pi (1 + lambda2 + lambda3)``, so
"the b intervals of a point" are those of this representation.

The paper's example, computed with :data:`~zrm_pin.kinematics.DEFAULT_LIMITS`:
A = (0.50, 0.50) has b in about [1.748, 2.887] rad, B = (0.55, 0.90) in about
[2.301, 2.648] rad; both contain b = 2.4. The configurations of A on the
shared planes have ``q1`` in about [1.594, 1.910] rad (``reach(A, B)``), which
is the paper's "reachable if the initial angle q1 is between 1.6 and
1.9 rad"; the configurations of B on them have ``q1`` in about
[1.397, 1.747] rad (``reach(B, A)``).

Paths are :class:`JointPath` objects, evaluated at a path parameter ``s`` in
``[0, 1]`` (vectorized): ``q(s)``, ``dq(s) = dq/ds``, ``ddq(s) = d2q/ds2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from .errors import PlanningError
from .kinematics import (
    DEFAULT_LIMITS,
    Limits,
    _as_finite,
    _as_point,
    augmented_jacobian,
    forward_kinematics,
    plane_normal,
    pose_constant,
)
from .parameters import Params
from .selfmotion import SelfMotionPiece, format_intervals, ik_on_plane, merge_intervals, self_motion

__all__ = [
    "CartesianLinePath",
    "Endpoints",
    "JointPath",
    "LinePath",
    "ReachResult",
    "SplinePath",
    "WORKSPACE_RESOLUTION",
    "Workspace",
    "cartesian_line",
    "choose_plane",
    "endpoints",
    "intersect_intervals",
    "joint_line",
    "pose_constant_intervals",
    "reach",
    "via_spline",
    "workspace",
]

#: Default raster cell size of :func:`workspace` [m].
WORKSPACE_RESOLUTION = 0.005


# --------------------------------------------------------------------------- intervals and reach


def intersect_intervals(
    a: list[tuple[float, float]], b: list[tuple[float, float]]
) -> list[tuple[float, float]]:
    """Return the intersection of two unions of closed intervals (sorted, disjoint)."""
    out = []
    for lo1, hi1 in a:
        for lo2, hi2 in b:
            lo, hi = max(lo1, lo2), min(hi1, hi2)
            if lo <= hi:
                out.append((lo, hi))
    return merge_intervals(out)


def pose_constant_intervals(
    params: Params, point: ArrayLike, limits: Limits = DEFAULT_LIMITS, n: int = 2001
) -> list[tuple[float, float]]:
    """Return the sorted, disjoint intervals ``(lo, hi)`` of b [rad] on which ``point`` is reachable.

    Raises:
        PlanningError: Non-finite or unreachable point.
    """
    return merge_intervals([p.b_range for p in self_motion(params, point, limits, n)])


@dataclass(frozen=True)
class ReachResult:
    """Whether ``goal`` can be reached from ``start`` by a reactionless motion.

    Attributes:
        start: Start point (x, y) [m].
        goal: Goal point (x, y) [m].
        b_start: Intervals of b [rad] of the start point.
        b_goal: Intervals of b [rad] of the goal point.
        overlap: Intervals of b [rad] common to both: the feasible planes.
        q1_start: Intervals of the start's q1 [rad] (configurations at the start
            whose b lies in ``overlap``), i.e. the initial q1 from which the goal
            is reachable.
        q1_goal: The same for the goal's configurations.
        reachable: Whether ``overlap`` is non-empty.
    """

    start: tuple[float, float]
    goal: tuple[float, float]
    b_start: list[tuple[float, float]]
    b_goal: list[tuple[float, float]]
    overlap: list[tuple[float, float]]
    q1_start: list[tuple[float, float]]
    q1_goal: list[tuple[float, float]]
    reachable: bool

    def summary(self) -> str:
        """Return a one-line description."""
        if not self.reachable:
            return (f"goal {self.goal} is not reachable from {self.start}: b intervals "
                    f"{format_intervals(self.b_start)} and {format_intervals(self.b_goal)} rad do not overlap")
        return (f"goal {self.goal} is reachable from {self.start} on b in {format_intervals(self.overlap)} rad, "
                f"with initial q1 in {format_intervals(self.q1_start)} rad")


def reach(
    params: Params, start: ArrayLike, goal: ArrayLike, limits: Limits = DEFAULT_LIMITS, n: int = 2001
) -> ReachResult:
    """Return the reactionless reachability of ``goal`` from ``start`` (the content of Fig. 3).

    Raises:
        PlanningError: A point is not finite or not reachable at all.
    """
    ps, pg = _as_point(start), _as_point(goal)
    pieces_s = self_motion(params, ps, limits, n)
    pieces_g = self_motion(params, pg, limits, n)
    b_s = merge_intervals([p.b_range for p in pieces_s])
    b_g = merge_intervals([p.b_range for p in pieces_g])
    overlap = intersect_intervals(b_s, b_g)
    return ReachResult(
        start=ps, goal=pg, b_start=b_s, b_goal=b_g, overlap=overlap,
        q1_start=_q1_on(pieces_s, overlap), q1_goal=_q1_on(pieces_g, overlap),
        reachable=bool(overlap),
    )


def _q1_on(pieces: list[SelfMotionPiece], bset: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Return the intervals of q1 over the parts of the pieces whose b lies in ``bset``."""
    out = []
    for piece in pieces:
        for lo, hi in bset:
            inside = (piece.b >= lo - 1e-12) & (piece.b <= hi + 1e-12)
            if not inside.any():
                continue
            k = np.nonzero(inside)[0]
            # runs of consecutive inside samples
            splits = np.nonzero(np.diff(k) > 1)[0]
            for run in np.split(k, splits + 1):
                i0, i1 = int(run[0]), int(run[-1])
                q1 = list(piece.q[i0:i1 + 1, 0])
                for i_in, i_out in ((i0, i0 - 1), (i1, i1 + 1)):
                    if 0 <= i_out < len(piece.b):
                        edge = lo if piece.b[i_out] < lo else hi
                        a = brentq(lambda x, e=edge, pc=piece: pc.at_scalar(x)[1] - e,
                                   piece.alpha1[min(i_in, i_out)], piece.alpha1[max(i_in, i_out)],
                                   xtol=1e-14)
                        q1.append(piece.at_scalar(a)[0][0])
                out.append((min(q1), max(q1)))
    return merge_intervals(out)


def choose_plane(
    params: Params, start: ArrayLike, goal: ArrayLike, limits: Limits = DEFAULT_LIMITS
) -> tuple[float, str]:
    """Return a feasible pose constant b [rad] for start and goal, and a one-line reason.

    The choice is the middle of the widest interval of b common to both points.

    Raises:
        PlanningError: No plane holds both points (the message gives both b sets).
    """
    ps, pg = _as_point(start), _as_point(goal)
    b_s, b_g = pose_constant_intervals(params, ps, limits), pose_constant_intervals(params, pg, limits)
    overlap = intersect_intervals(b_s, b_g)
    if not overlap:
        raise PlanningError(
            f"no reactionless plane holds both {ps} and {pg}: their b intervals "
            f"{format_intervals(b_s)} and {format_intervals(b_g)} rad do not overlap; "
            "choose closer points or wider limits"
        )
    lo, hi = max(overlap, key=lambda iv: iv[1] - iv[0])
    b = 0.5 * (lo + hi)
    return b, f"b = {b:.4f} rad, the middle of the widest common interval [{lo:.4f}, {hi:.4f}] rad"


@dataclass(frozen=True, eq=False)
class Endpoints:
    """Configurations chosen for start and goal on one plane; unpacks as ``q_start, q_goal``.

    Attributes:
        q_start: Start configuration [rad].
        q_goal: Goal configuration [rad].
        start_label: IK label of the start (e.g. ``"elbow-/0"``).
        goal_label: IK label of the goal.
        line_admissible: Whether the straight joint line between them stays
            inside the limits (always on the plane, since the plane is flat).
    """

    q_start: NDArray[np.float64]
    q_goal: NDArray[np.float64]
    start_label: str
    goal_label: str
    line_admissible: bool

    def __iter__(self):
        """Yield ``q_start`` then ``q_goal``."""
        yield self.q_start
        yield self.q_goal


def endpoints(
    params: Params, start: ArrayLike, goal: ArrayLike, b: float, limits: Limits = DEFAULT_LIMITS,
    n_check: int = 401,
) -> Endpoints:
    """Return the start and goal configurations on the plane ``b``.

    Among all IK pairs (every branch of start and goal), those whose straight
    joint line stays inside the limits (checked at ``n_check`` points) are
    preferred; among them, and otherwise among all pairs, the pair with the
    smallest joint distance wins. A straight joint line between two points of
    the plane stays on the plane, so it is reactionless (the paper's case 3).

    Raises:
        PlanningError: A point has no configuration on the plane ``b``.
    """
    bt = _as_finite(b, "b")
    sols_s = ik_on_plane(params, start, bt, limits)
    sols_g = ik_on_plane(params, goal, bt, limits)
    s = np.linspace(0.0, 1.0, int(n_check))[:, None]
    best = None
    for a in sols_s:
        for g in sols_g:
            line_ok = bool(np.all(limits.admits(a.q + s * (g.q - a.q))))
            key = (not line_ok, float(np.linalg.norm(g.q - a.q)))
            if best is None or key < best[0]:
                best = (key, a, g, line_ok)
    assert best is not None
    _, a, g, ok = best
    return Endpoints(a.q.copy(), g.q.copy(), a.label, g.label, ok)


# --------------------------------------------------------------------------- workspace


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


def workspace(
    params: Params, b: float, limits: Limits = DEFAULT_LIMITS, n: int = 1_000_000,
    resolution: float = WORKSPACE_RESOLUTION,
) -> Workspace:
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
    bt = _as_finite(b, "b")
    res = _as_finite(resolution, "resolution")
    if res <= 0:
        raise PlanningError(f"resolution = {resolution!r} must be positive [m]; give e.g. 0.005")
    if int(n) < 4:
        raise PlanningError(f"n = {n!r} is too small; give n >= 4 samples")
    k = max(2, int(math.ceil(math.sqrt(int(n)))))
    lam = plane_normal(params)
    S = float(lam.sum())
    l1, l5, l9 = params.l[0], params.l[4], params.l[8]
    # Everything below is separable in (alpha1, alpha2): trig is done on the two 1-D grids only, and
    # the points are one complex matrix product (the k x k grid in a few ms).
    a1 = np.linspace(*limits.alpha1, k)
    a2 = np.linspace(*limits.alpha2, k)
    ph1 = (bt - a1 * (lam[1] + lam[2])) / S  # q1 = b* + phi(a1, a2) (Eq. 18), split as ph1(a1) + ph2(a2)
    ph2 = lam[2] * (math.pi - a2) / S
    m = limits.margin
    ok = (_dist(a1) >= m)[:, None] & (_dist(a2) >= m)[None, :]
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


# --------------------------------------------------------------------------- paths


class JointPath:
    """A geometric path ``q(s)`` for ``s`` in ``[0, 1]`` (vectorized over ``s``).

    Subclasses implement :meth:`deriv`. A scalar ``s`` gives shape (3,), an
    array of shape (m,) gives (m, 3). Calling the path, ``path(s, order)``,
    is toppra's geometric-path protocol, which :mod:`zrm_pin.timing` uses.
    """

    dof = 3
    path_interval = np.array([0.0, 1.0])

    def deriv(self, s: ArrayLike, order: int = 1) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` at ``s`` (order 0 is ``q`` itself) [rad]."""
        raise NotImplementedError

    def __call__(self, s: ArrayLike, order: int = 0) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` at ``s`` [rad] (toppra's protocol)."""
        return self.deriv(s, order)

    def q(self, s: ArrayLike) -> NDArray[np.float64]:
        """Return ``q(s)`` [rad]."""
        return self.deriv(s, 0)

    def dq(self, s: ArrayLike) -> NDArray[np.float64]:
        """Return ``dq/ds`` [rad]."""
        return self.deriv(s, 1)

    def ddq(self, s: ArrayLike) -> NDArray[np.float64]:
        """Return ``d2q/ds2`` [rad]."""
        return self.deriv(s, 2)

    def check_limits(self, limits: Limits = DEFAULT_LIMITS, n: int = 1001) -> None:
        """Raise PlanningError at the first of ``n`` samples that leaves the limits."""
        s = np.linspace(0.0, 1.0, int(n))
        q = self.q(s)
        bad = np.nonzero(~np.asarray(limits.admits(q)))[0]
        if bad.size:
            i = int(bad[0])
            raise PlanningError(
                f"the path leaves the limits at s = {s[i]:.4f}: {limits.violation(q[i])}; "
                "add via points or choose other endpoints"
            )

    @staticmethod
    def _s(s: ArrayLike) -> NDArray[np.float64]:
        sa = np.asarray(s, dtype=float)
        # min/max are NaN if any value is: the comparisons then fail too
        if sa.size and not (sa.min() >= -1e-12 and sa.max() <= 1 + 1e-12):
            raise PlanningError("path parameter s must be finite and in [0, 1]")
        return np.minimum(np.maximum(sa, 0.0), 1.0)

    @staticmethod
    def _order(order: int) -> int:
        if order not in (0, 1, 2, 3):
            raise PlanningError(f"derivative order {order!r} is not supported; give 0, 1, 2 or 3")
        return int(order)


class LinePath(JointPath):
    """The straight joint line ``q(s) = q_start + s (q_goal - q_start)``."""

    def __init__(self, q_start: ArrayLike, q_goal: ArrayLike) -> None:
        self.q_start = _as_q3(q_start, "q_start")
        self.q_goal = _as_q3(q_goal, "q_goal")

    def deriv(self, s: ArrayLike, order: int = 1) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` [rad]."""
        sa = self._s(s)
        order = self._order(order)
        d = self.q_goal - self.q_start
        if order == 0:
            return self.q_start + sa[..., None] * d
        if order == 1:
            return np.broadcast_to(d, sa.shape + (3,)).copy()
        return np.zeros(sa.shape + (3,))


def joint_line(q_start: ArrayLike, q_goal: ArrayLike) -> LinePath:
    """Return the straight joint-space line from ``q_start`` to ``q_goal`` [rad].

    If both ends lie on one plane ``lambda . q = b`` so does the whole line.
    """
    return LinePath(q_start, q_goal)


class SplinePath(JointPath):
    """A cubic spline through via points that lies exactly on the plane ``lambda . q = b``.

    ``q2`` and ``q3`` are cubic splines in ``s`` (knots at normalized chord
    length); ``q1 = b - lambda2 q2 - lambda3 q3``, so every derivative also
    satisfies the plane equation (``lambda . q^(k) = 0`` for ``k >= 1``).
    """

    def __init__(self, lam: NDArray[np.float64], b: float, knots: NDArray[np.float64],
                 qs: NDArray[np.float64], bc_type: str) -> None:
        self.lam = lam
        self.b = float(b)
        self.knots = knots
        self.via = qs
        self._spline = CubicSpline(knots, qs[:, 1:], bc_type=bc_type, axis=0)

    def deriv(self, s: ArrayLike, order: int = 1) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` [rad]."""
        sa = self._s(s)
        order = self._order(order)
        q23 = self._spline(sa, order)
        base = self.b if order == 0 else 0.0
        q1 = base - self.lam[1] * q23[..., 0] - self.lam[2] * q23[..., 1]
        return np.concatenate([q1[..., None], q23], axis=-1)


def via_spline(params: Params, qs: ArrayLike, bc_type: str = "natural", tol: float = 1e-9) -> SplinePath:
    """Return a smooth spline through via configurations that stays exactly on their plane.

    Args:
        params: Parameter set (for ``lambda``).
        qs: Via configurations, shape (m, 3), m >= 2, all on one plane [rad].
        bc_type: End conditions of :class:`scipy.interpolate.CubicSpline`
            (``"natural"``, ``"clamped"``, ``"not-a-knot"``).
        tol: Largest accepted spread of ``lambda . q`` over the via points [rad].

    Raises:
        PlanningError: Fewer than two via points, repeated consecutive via
            points, non-finite values, or via points on different planes.
    """
    q = np.asarray(qs, dtype=float)
    if q.ndim != 2 or q.shape[1] != 3 or q.shape[0] < 2:
        raise PlanningError(f"via points have shape {q.shape}; give an (m, 3) array with m >= 2 [rad]")
    if not np.all(np.isfinite(q)):
        raise PlanningError("via points contain non-finite values; give finite angles [rad]")
    lam = plane_normal(params)
    bs = q @ lam
    if np.ptp(bs) > tol:
        raise PlanningError(
            f"via points lie on different planes (b from {bs.min():.6f} to {bs.max():.6f} rad); "
            "a reactionless path needs one b: project them with ik_on_plane"
        )
    step = np.linalg.norm(np.diff(q[:, 1:], axis=0), axis=1)
    if np.any(step <= 1e-12):
        raise PlanningError("two consecutive via points coincide; remove the duplicate")
    knots = np.concatenate([[0.0], np.cumsum(step)])
    knots /= knots[-1]
    return SplinePath(lam, float(bs.mean()), knots, q, bc_type)


class CartesianLinePath(JointPath):
    """A straight Cartesian line on a plane, tracked exactly by IK continuation.

    ``q(s)`` solves ``FK(q) = p0 + s (p1 - p0)``, ``lambda . q = b``; it is
    evaluated by Newton's method from the stored continuation knots, and its
    derivatives by implicit differentiation of that system.
    """

    def __init__(self, params: Params, b: float, p0: NDArray[np.float64], p1: NDArray[np.float64],
                 s_knots: NDArray[np.float64], q_knots: NDArray[np.float64]) -> None:
        self.params = params
        self.b = float(b)
        self.p0, self.p1 = p0, p1
        self.s_knots, self.q_knots = s_knots, q_knots
        self._lam = plane_normal(params)

    def _solve(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        flat = s.ravel()
        q = np.stack([np.interp(flat, self.s_knots, self.q_knots[:, i]) for i in range(3)], axis=-1)
        target = np.concatenate([self.p0 + flat[:, None] * (self.p1 - self.p0),
                                 np.full((flat.size, 1), self.b)], axis=-1)
        for _ in range(20):
            F = np.concatenate([forward_kinematics(self.params, q), (q @ self._lam)[:, None]], axis=-1) - target
            if np.max(np.abs(F), initial=0.0) < 1e-14:
                break
            q = q - np.linalg.solve(augmented_jacobian(self.params, q), F[..., None])[..., 0]
        return q.reshape(s.shape + (3,))

    def deriv(self, s: ArrayLike, order: int = 1) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` for order 0, 1 or 2 [rad]."""
        sa = self._s(s)
        order = self._order(order)
        if order == 3:
            raise PlanningError("derivative order 3 is not available on a Cartesian line; give 0, 1 or 2")
        q = self._solve(sa)
        if order == 0:
            return q
        A = augmented_jacobian(self.params, q)
        rhs = np.broadcast_to(np.concatenate([self.p1 - self.p0, [0.0]]), q.shape)
        dq = np.linalg.solve(A, rhs[..., None])[..., 0]
        if order == 1:
            return dq
        l1, l5, l9 = self.params.l[0], self.params.l[4], self.params.l[8]
        k = np.array([l1, -l5, -l9])
        w2 = dq**2
        c, sn = np.cos(q), np.sin(q)
        h = np.stack([-(k * c * w2).sum(-1), -(k * sn * w2).sum(-1), np.zeros(q.shape[:-1])], axis=-1)
        return np.linalg.solve(A, -h[..., None])[..., 0]


def cartesian_line(
    params: Params, start_q: ArrayLike, goal_point: ArrayLike, limits: Limits = DEFAULT_LIMITS, n: int = 101
) -> CartesianLinePath:
    """Return the path that moves the end effector on a straight line while staying on the plane.

    The plane is that of ``start_q`` (``b = lambda . start_q``). IK on the plane
    is continued from ``start_q`` over ``n`` knots (with step halving).

    Raises:
        PlanningError: The start is outside the limits, or the line leaves the
            reactionless workspace of the plane (the augmented Jacobian turns
            singular, a fold of the self-motion) or hits a limit; the message
            gives the parameter s and the point where it happens.
    """
    q0 = _as_q3(start_q, "start_q")
    p1 = np.asarray(_as_point(goal_point))
    if int(n) < 2:
        raise PlanningError(f"n = {n!r} is too small; give n >= 2 knots")
    why = limits.violation(q0)
    if why:
        raise PlanningError(f"start_q is outside the limits ({why}); give an admissible start configuration")
    lam = plane_normal(params)
    b = float(pose_constant(params, q0))
    p0 = forward_kinematics(params, q0)
    d = p1 - p0

    def newton(q: NDArray[np.float64], s: float) -> NDArray[np.float64] | None:
        target = np.concatenate([p0 + s * d, [b]])
        for _ in range(12):
            F = np.concatenate([forward_kinematics(params, q), [q @ lam]]) - target
            if np.max(np.abs(F)) < 1e-13:
                return q
            A = augmented_jacobian(params, q)
            if abs(np.linalg.det(A)) < 1e-10:
                return None
            q = q - np.linalg.solve(A, F)
        return None

    s_knots = np.linspace(0.0, 1.0, int(n))
    qs = [q0]
    q, s = q0.copy(), 0.0
    for s_next in s_knots[1:]:
        while s < s_next - 1e-15:
            ds = s_next - s
            while True:
                A = augmented_jacobian(params, q)
                cond = np.linalg.cond(A)
                if not np.isfinite(cond) or cond > 1e8:
                    raise _leaves(p0, d, s, b, "the reactionless workspace boundary (augmented Jacobian singular)")
                pred = q + ds * np.linalg.solve(A, np.concatenate([d, [0.0]]))
                qn = newton(pred, s + ds)
                if qn is not None and np.max(np.abs(qn - pred)) < 0.05 and np.max(np.abs(qn - q)) < 0.2:
                    break
                ds *= 0.5
                if ds < 1e-7:
                    raise _leaves(p0, d, s, b, "the reactionless workspace boundary (IK continuation fails)")
            why = limits.violation(qn)
            if why:
                raise _leaves(p0, d, s + ds, b, f"a joint limit ({why})")
            q, s = qn, s + ds
        qs.append(q.copy())
    return CartesianLinePath(params, b, p0, p1, s_knots, np.array(qs))


def _dist_at_least(t: NDArray[np.float64], m: float) -> NDArray[np.bool_]:
    """Return ``_dist(t) >= m``, faster for angles in [0, 2 pi) (where ``t mod pi`` is ``t`` or ``t - pi``, exactly)."""
    if t.size == 0 or not (t.min() >= 0.0 and t.max() < 2.0 * math.pi):
        return _dist(t) >= m
    r = t - math.pi
    np.copyto(r, t, where=t < math.pi)
    ok = r >= m
    np.subtract(math.pi, r, out=r)
    ok &= r >= m
    return ok


def _dist(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the distance of angles to the nearest multiple of pi [rad]."""
    r = np.mod(t, math.pi)
    return np.minimum(r, math.pi - r)


def _leaves(p0: NDArray[np.float64], d: NDArray[np.float64], s: float, b: float, what: str) -> PlanningError:
    p = p0 + s * d
    return PlanningError(
        f"the straight line from ({p0[0]:.4f}, {p0[1]:.4f}) to ({p0[0] + d[0]:.4f}, {p0[1] + d[1]:.4f}) m "
        f"on b = {b:.4f} rad reaches {what} at s = {s:.4f}, point ({p[0]:.4f}, {p[1]:.4f}) m; "
        "stop before it, add via points, or choose another plane"
    )


def _as_q3(q: ArrayLike, name: str) -> NDArray[np.float64]:
    try:
        qa = np.asarray(q, dtype=float).copy()
    except (TypeError, ValueError):
        raise PlanningError(f"{name} = {q!r} is not three numbers; give [q1, q2, q3] [rad]") from None
    if qa.shape != (3,):
        raise PlanningError(f"{name} has shape {qa.shape}; give [q1, q2, q3] [rad]")
    if not np.all(np.isfinite(qa)):
        raise PlanningError(f"{name} = {q!r} is not finite; give finite angles [rad]")
    return qa
