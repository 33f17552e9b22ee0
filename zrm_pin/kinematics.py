"""Kinematics of the 9-link manipulator on a reactionless plane (paper Section IV).

Conventions (all angles [rad], lengths [m]):

* ``q = [q1, q2, q3]`` are the absolute angles of the link sets 1-4-6, 2-5-8
  and 3-7-9, measured counter-clockwise from the base x axis.
* Forward kinematics (Eq. 16), with ``l1 = p.l[0]``, ``l5 = p.l[4]``,
  ``l9 = p.l[8]``::

      x = l1 cos q1 - l5 cos q2 - l9 cos q3
      y = l1 sin q1 - l5 sin q2 - l9 sin q3

* Relative angles (Eq. 15): ``alpha1 = q2 - q1``, ``alpha2 = q3 - q2 + pi``.
  ``alpha2 = pi`` means link 9 lies in line with link 5 (arm stretched);
  ``alpha1 = pi`` means link 5 points back along link 1 (arm stretched).
* Plane normal ``lambda = [1, h22/h11, h33/h11]`` from the constant diagonal of
  the mass matrix; the pose constant is ``b = lambda . q`` (Eq. 14). A
  reactionless motion keeps ``b`` constant.
* Angle representation. ``b`` depends on how the angles are represented:
  adding ``2 pi`` to one ``q_i`` shifts ``b`` by ``2 pi lambda_i``, and a full
  turn of the whole arm shifts it by ``2 pi (1 + lambda2 + lambda3)``
  (about 7.82 rad for Table I). This module uses the representation that makes
  the paper's example work (A = (0.50, 0.50) and B = (0.55, 0.90) both on
  ``b = 2.4`` rad): ``q1`` in ``(-pi, pi]``, ``q2 = q1 + alpha1``,
  ``q3 = q2 + alpha2 - pi``, with ``alpha1``, ``alpha2`` inside their limit
  intervals (subsets of ``(0, 2 pi)``). Physically, the planes ``b`` and
  ``b + 2 pi k (1 + lambda2 + lambda3)`` hold the same arm poses.
* Parallelogram singularities. O-P-R-Q is flat when ``alpha1`` is 0 or pi;
  O-P-U-T is flat when ``q3 - q1 = alpha1 + alpha2 - pi`` is 0 or pi (mod
  2 pi); P-U-W-S is flat when ``q3 - q2 = alpha2 - pi`` is 0 or pi, i.e.
  ``alpha2`` in {0, pi, 2 pi}. :meth:`Limits.admits` keeps all three at least
  ``margin`` away from flat, besides checking the alpha limits.
* Self-motion closed form (Eq. 17): ``FK = R(q1) v(alpha1, alpha2)`` with
  ``v = [l1 - l5 cos a1 + l9 cos(a1 + a2), -l5 sin a1 + l9 sin(a1 + a2)]``.
  For a point at radius ``r``, ``|v|^2 = r^2`` gives, for each ``a1``,
  ``cos(a2 + arg w) = (r^2 - l1^2 - l5^2 - l9^2 + 2 l1 l5 cos a1) / (2 l9 |w|)``
  with ``w = l1 exp(i a1) - l5``. The sign of the arccos picks the branch,
  labelled ``"elbow+"`` and ``"elbow-"``; then ``q1 = atan2(y, x) - atan2(v)``.
  For a fixed point the two branches join at their turning points and form
  closed loops in the ``(alpha1, alpha2)`` plane.

Default limits (:data:`DEFAULT_LIMITS`): ``alpha1`` in ``[0.2, pi - 0.2]``,
``alpha2`` in ``[0.2, pi - 0.2]``, margin 0.1 rad. Reason: the paper does not
print its joint limits, so they were chosen to be mechanically plausible and
to reproduce the paper's statements. They keep every parallelogram at least
0.1 rad (about 6 deg) from flat, keep O-P-R-Q 0.2 rad from flat and let link 9
fold on one side of link 5 only (``alpha2 < pi``, the arm never passes
through the stretched, singular ``alpha2 = pi``). With them ``b = 2.4`` rad
lies in the b ranges of both A and B, and the configurations of A on the
planes A and B share have ``q1`` in about ``[1.59, 1.91]`` rad: the paper's
"reachable if the initial angle q1 is between 1.6 and 1.9 rad" (A is the
initial point of Section V). The result is insensitive to the exact numbers:
upper limits between 2.85 and 3.0 rad give ``[1.58..1.63, 1.89..1.91]``.
B's own ``q1`` can never exceed 1.754 rad in any configuration, so the
paper's 1.6-1.9 cannot be B's ``q1``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq, minimize_scalar

from .analytic import mass_matrix_diagonal
from .errors import PlanningError
from .parameters import Params

__all__ = [
    "BRANCHES",
    "DEFAULT_LIMITS",
    "IKSolution",
    "Limits",
    "SelfMotionPiece",
    "angles_from_relative",
    "augmented_jacobian",
    "forward_kinematics",
    "ik_on_plane",
    "jacobian",
    "plane_normal",
    "pose_constant",
    "pose_constant_range",
    "reachable_radii",
    "relative_angles",
    "self_motion",
]

TWO_PI = 2.0 * math.pi
#: Largest coordinate [m] or pose constant [rad] taken: the arm is about 1.3 m long (a bound keeps
#: squares and sign products finite).
MAX_INPUT = 1e6
#: Branch labels of the self-motion closed form (sign of the arccos).
BRANCHES = {1: "elbow+", -1: "elbow-"}


# --------------------------------------------------------------------------- basics


def plane_normal(params: Params) -> NDArray[np.float64]:
    """Return ``lambda = [1, h22/h11, h33/h11]``, the normal of the planes of Eq. (14) [-]."""
    h = mass_matrix_diagonal(params)
    return h / h[0]


def pose_constant(params: Params, q: ArrayLike) -> NDArray[np.float64] | float:
    """Return ``b = lambda . q`` (Eq. 14) [rad], vectorized over leading axes of ``q`` (..., 3)."""
    qa = _as_q(q)
    b = qa @ plane_normal(params)
    return float(b) if b.ndim == 0 else b


def relative_angles(q: ArrayLike, wrap: bool = False) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(alpha1, alpha2) = (q2 - q1, q3 - q2 + pi)`` (Eq. 15) [rad].

    Args:
        q: Absolute angles, shape (..., 3) [rad].
        wrap: If true, reduce both angles to ``[0, 2 pi)``.
    """
    qa = _as_q(q)
    a1 = qa[..., 1] - qa[..., 0]
    a2 = qa[..., 2] - qa[..., 1] + math.pi
    if wrap:
        a1, a2 = np.mod(a1, TWO_PI), np.mod(a2, TWO_PI)
    return a1, a2


def angles_from_relative(q1: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.float64]:
    """Return ``q = [q1, q1 + alpha1, q1 + alpha1 + alpha2 - pi]`` with shape (..., 3) [rad]."""
    q1, a1, a2 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (q1, alpha1, alpha2)))
    q2 = q1 + a1
    return np.stack([q1, q2, q2 + a2 - math.pi], axis=-1)


def forward_kinematics(params: Params, q: ArrayLike) -> NDArray[np.float64]:
    """Return the end-effector position (Eq. 16), shape (..., 2) [m], for ``q`` of shape (..., 3) [rad]."""
    qa = _as_q(q)
    l1, l5, l9 = _lengths(params)
    c, s = np.cos(qa), np.sin(qa)
    x = l1 * c[..., 0] - l5 * c[..., 1] - l9 * c[..., 2]
    y = l1 * s[..., 0] - l5 * s[..., 1] - l9 * s[..., 2]
    return np.stack([x, y], axis=-1)


def jacobian(params: Params, q: ArrayLike) -> NDArray[np.float64]:
    """Return ``d(x, y)/dq``, shape (..., 2, 3) [m/rad]."""
    qa = _as_q(q)
    l1, l5, l9 = _lengths(params)
    c, s = np.cos(qa), np.sin(qa)
    k = np.array([l1, -l5, -l9])
    return np.stack([-k * s, k * c], axis=-2)


def augmented_jacobian(params: Params, q: ArrayLike) -> NDArray[np.float64]:
    """Return the 3 x 3 Jacobian of ``(x, y, b)`` with respect to ``q``, shape (..., 3, 3).

    It is singular exactly on the boundary (folds) of the reactionless
    workspace of the plane through ``q``.
    """
    J = jacobian(params, q)
    lam = np.broadcast_to(plane_normal(params), J.shape[:-2] + (1, 3))
    return np.concatenate([J, lam], axis=-2)


# --------------------------------------------------------------------------- limits


def _dist_to_multiple(t: NDArray[np.float64], period: float) -> NDArray[np.float64]:
    r = np.mod(t, period)
    return np.minimum(r, period - r)


@dataclass(frozen=True)
class Limits:
    """Joint limits on the relative angles (Eq. 20) and a singularity margin.

    Attributes:
        alpha1: ``(lo, hi)`` for ``alpha1 = q2 - q1`` [rad], ``0 <= lo < hi <= 2 pi``.
        alpha2: ``(lo, hi)`` for ``alpha2 = q3 - q2 + pi`` [rad], same bounds.
        margin: Least distance [rad] every parallelogram keeps from flat
            (``alpha1``, ``alpha2 - pi`` and ``alpha1 + alpha2 - pi`` away from
            multiples of pi), ``0 <= margin < pi/2``.

    Raises:
        PlanningError: A field is not finite, not ordered, outside
            ``[0, 2 pi]``, or nothing is admissible after the margin.
    """

    alpha1: tuple[float, float] = (0.2, math.pi - 0.2)
    alpha2: tuple[float, float] = (0.2, math.pi - 0.2)
    margin: float = 0.1

    def __post_init__(self) -> None:
        for name in ("alpha1", "alpha2"):
            value = getattr(self, name)
            try:
                lo, hi = (float(v) for v in value)
            except (TypeError, ValueError):
                raise PlanningError(
                    f"Limits.{name} = {value!r} is not a pair (lo, hi) of numbers; give e.g. (0.2, 2.9) [rad]"
                ) from None
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise PlanningError(f"Limits.{name} = {value!r} is not finite; give finite bounds [rad]")
            if not lo < hi:
                raise PlanningError(f"Limits.{name} = {value!r} has lo >= hi; give lo < hi [rad]")
            if lo < 0.0 or hi > TWO_PI:
                raise PlanningError(
                    f"Limits.{name} = {value!r} is outside [0, 2 pi]; give bounds in [0, {TWO_PI:.6f}] rad"
                )
            object.__setattr__(self, name, (lo, hi))
        try:
            m = float(self.margin)
        except (TypeError, ValueError):
            raise PlanningError(f"Limits.margin = {self.margin!r} is not a number; give e.g. 0.1 [rad]") from None
        if not (math.isfinite(m) and 0.0 <= m < math.pi / 2):
            raise PlanningError(f"Limits.margin = {self.margin!r} must be finite and in [0, pi/2) [rad]")
        object.__setattr__(self, "margin", m)
        a1 = np.linspace(*self.alpha1, 401)
        a2 = np.linspace(*self.alpha2, 401)
        if not np.any(self.slack_relative(a1[:, None], a2[None, :]) > 0):
            raise PlanningError(
                f"Limits alpha1={self.alpha1}, alpha2={self.alpha2} leave no admissible pose after the "
                f"margin {m} rad (every pose has a parallelogram within the margin of flat); "
                "widen the limits or lower the margin"
            )

    def slack_relative(self, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.float64]:
        """Return the least distance [rad] to any limit or singularity band; >= 0 means admissible.

        The angles are reduced to ``[0, 2 pi)`` first.
        """
        a1 = np.mod(np.asarray(alpha1, dtype=float), TWO_PI)
        a2 = np.mod(np.asarray(alpha2, dtype=float), TWO_PI)
        m = self.margin
        s = np.minimum(a1 - self.alpha1[0], self.alpha1[1] - a1)
        s = np.minimum(s, np.minimum(a2 - self.alpha2[0], self.alpha2[1] - a2))
        s = np.minimum(s, _dist_to_multiple(a1, math.pi) - m)  # O-P-R-Q
        s = np.minimum(s, _dist_to_multiple(a2, math.pi) - m)  # P-U-W-S
        s = np.minimum(s, _dist_to_multiple(a1 + a2, math.pi) - m)  # O-P-U-T
        return s

    def admits_relative(self, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.bool_]:
        """Return whether relative angles are admissible (vectorized)."""
        return self.slack_relative(alpha1, alpha2) >= 0.0

    def admits(self, q: ArrayLike) -> NDArray[np.bool_] | bool:
        """Return whether configurations ``q`` (..., 3) [rad] are admissible (vectorized).

        A configuration is admissible when its relative angles (reduced to
        ``[0, 2 pi)``) lie inside the alpha limits and all three
        parallelograms are at least ``margin`` from flat. ``q1`` is free.
        """
        a1, a2 = relative_angles(q)
        ok = self.admits_relative(a1, a2)
        return bool(ok) if ok.ndim == 0 else ok

    def violation(self, q: ArrayLike) -> str | None:
        """Return a short description of what a single configuration violates, or None."""
        a1, a2 = (float(v) for v in relative_angles(q, wrap=True))
        m = self.margin
        checks = [
            (a1 < self.alpha1[0], f"alpha1 = {a1:.4f} below its lower limit {self.alpha1[0]:.4f} rad"),
            (a1 > self.alpha1[1], f"alpha1 = {a1:.4f} above its upper limit {self.alpha1[1]:.4f} rad"),
            (a2 < self.alpha2[0], f"alpha2 = {a2:.4f} below its lower limit {self.alpha2[0]:.4f} rad"),
            (a2 > self.alpha2[1], f"alpha2 = {a2:.4f} above its upper limit {self.alpha2[1]:.4f} rad"),
            (_dist_to_multiple(np.array(a1), math.pi) < m, "parallelogram O-P-R-Q within the margin of flat"),
            (_dist_to_multiple(np.array(a2), math.pi) < m, "parallelogram P-U-W-S within the margin of flat"),
            (_dist_to_multiple(np.array(a1 + a2), math.pi) < m, "parallelogram O-P-U-T within the margin of flat"),
        ]
        for bad, text in checks:
            if bad:
                return text
        return None

    def describe(self) -> str:
        """Return a one-line human description of the limits."""
        return (
            f"alpha1 in [{self.alpha1[0]:.4g}, {self.alpha1[1]:.4g}], alpha2 in [{self.alpha2[0]:.4g}, "
            f"{self.alpha2[1]:.4g}] rad, margin {self.margin:.4g} rad"
        )


#: Default joint limits; see the module docstring for why these.
DEFAULT_LIMITS = Limits()


@functools.lru_cache(maxsize=64)
def reachable_radii(params: Params, limits: Limits = DEFAULT_LIMITS) -> tuple[float, float]:
    """Return ``(rmin, rmax)`` [m], the range of ``|FK|`` over admissible poses (grid estimate, +-1 mm)."""
    a1 = np.linspace(*limits.alpha1, 801)[:, None]
    a2 = np.linspace(*limits.alpha2, 801)[None, :]
    ok = limits.admits_relative(a1, a2)
    r = np.hypot(*_v(params, a1, a2))[ok]
    return float(r.min()), float(r.max())


# --------------------------------------------------------------------------- self-motion


@dataclass(frozen=True, eq=False)
class SelfMotionPiece:
    """A continuous piece of a point's self-motion curve on one branch, inside the limits.

    Attributes:
        branch: ``"elbow+"`` or ``"elbow-"`` (sign of the arccos).
        alpha1: Samples of alpha1, increasing, shape (n,) [rad].
        alpha2: Matching alpha2 in ``[0, 2 pi)``, shape (n,) [rad].
        q: Configurations, shape (n, 3) [rad], ``q1`` in ``(-pi, pi]``.
        b: Pose constants ``lambda . q``, shape (n,) [rad].
        b_range: Exact (refined) ``(min, max)`` of b over the piece [rad].
    """

    branch: str
    alpha1: NDArray[np.float64]
    alpha2: NDArray[np.float64]
    q: NDArray[np.float64]
    b: NDArray[np.float64]
    b_range: tuple[float, float]
    _point: tuple[float, float] = field(repr=False, default=(0.0, 0.0))
    _params: Params | None = field(repr=False, default=None)
    _q1: NDArray[np.float64] = field(init=False, repr=False)
    _consts: tuple[float, ...] | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # for at_scalar, called a dozen times per root: q1 as one contiguous array and the scalar constants
        object.__setattr__(self, "_q1", np.ascontiguousarray(self.q[:, 0]))
        object.__setattr__(self, "_consts", None if self._params is None else _scalar_constants(self._params))

    @property
    def sign(self) -> int:
        """Return +1 for ``"elbow+"`` and -1 for ``"elbow-"``."""
        return 1 if self.branch == "elbow+" else -1

    def at(self, alpha1: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return ``(q, b)`` on this branch at the given alpha1 values (inside the piece) [rad].

        ``q1`` is taken on the piece's side of the +-pi wrap (next to the piece's
        own samples), so ``b`` is continuous along the piece up to its ends.
        """
        assert self._params is not None
        a = np.asarray(alpha1, dtype=float)
        _, _, q, _ = _branch_eval(self._params, self._point, a, self.sign)
        near = np.interp(a, self.alpha1, self.q[:, 0])
        q = q + (TWO_PI * np.round((near - q[..., 0]) / TWO_PI))[..., None]
        return q, q @ plane_normal(self._params)

    def at_scalar(self, alpha1: float) -> tuple[tuple[float, float, float], float]:
        """Return ``(q, b)`` at one alpha1, as :meth:`at` does, with scalar math (fast in root finding)."""
        assert self._params is not None and self._consts is not None
        _, _, q, _ = _branch_scalar(self._params, self._point, alpha1, self.sign, self._consts)
        near = float(np.interp(alpha1, self.alpha1, self._q1))
        shift = TWO_PI * round((near - q[0]) / TWO_PI)
        q = (q[0] + shift, q[1] + shift, q[2] + shift)
        _, _, _, lam1, lam2, lam3 = self._consts
        return q, q[0] * lam1 + q[1] * lam2 + q[2] * lam3


@dataclass(frozen=True, eq=False)
class IKSolution:
    """One configuration on a plane that puts the end effector at a point.

    Attributes:
        q: Configuration [q1, q2, q3] [rad] in the module's representation.
        branch: ``"elbow+"`` or ``"elbow-"``.
        index: Order of this solution along alpha1 within its branch (0, 1, ...).
        alpha1: Relative angle alpha1 [rad].
        alpha2: Relative angle alpha2 [rad].
    """

    q: NDArray[np.float64]
    branch: str
    index: int
    alpha1: float
    alpha2: float

    @property
    def label(self) -> str:
        """Return ``"<branch>/<index>"``, e.g. ``"elbow-/0"``."""
        return f"{self.branch}/{self.index}"


def self_motion(
    params: Params, point: ArrayLike, limits: Limits = DEFAULT_LIMITS, n: int = 2001
) -> list[SelfMotionPiece]:
    """Return the self-motion curve of a point, split into continuous admissible pieces.

    The curve is parametrized by alpha1 on a grid of ``n`` samples over the
    alpha1 limits (plus the exact turning points where the two branches meet).
    A piece ends where the curve leaves the limits or the margin (endpoint
    refined by root finding), at a turning point, or where ``q1`` wraps past
    pi (the representation ``q1`` in ``(-pi, pi]`` makes ``b`` jump there by
    ``2 pi (1 + lambda2 + lambda3)``).

    Args:
        params: Parameter set.
        point: End-effector point ``(x, y)`` [m].
        limits: Joint limits.
        n: Number of alpha1 grid samples (>= 50).

    Raises:
        PlanningError: The point is not finite, or has no admissible configuration.
    """
    pt = _as_point(point)
    if int(n) < 50:
        raise PlanningError(f"n = {n!r} is too small for a self-motion curve; give n >= 50")
    # reach() and ik_on_plane() ask for the same curves: keep the last few (copies are handed out)
    return [_copy_piece(p) for p in _self_motion_cached(params, pt, limits, int(n))]


def _copy_piece(p: SelfMotionPiece) -> SelfMotionPiece:
    return SelfMotionPiece(p.branch, p.alpha1.copy(), p.alpha2.copy(), p.q.copy(), p.b.copy(), p.b_range,
                           p._point, p._params)


@functools.lru_cache(maxsize=32)
def _self_motion_cached(params: Params, pt: tuple[float, float], limits: Limits, n: int) -> tuple[SelfMotionPiece, ...]:
    r = math.hypot(*pt)
    if r < 1e-9:
        raise PlanningError(
            f"point ({pt[0]:.3g}, {pt[1]:.3g}) m is on the base axis O, where q1 is undetermined; "
            "give a point at least 1e-9 m away from the origin"
        )
    grid, turning = _alpha1_grid(params, pt, limits, int(n))
    pieces: list[SelfMotionPiece] = []
    common = _grid_common(params, pt, grid, turning)
    for sign in (1, -1):
        pieces.extend(_branch_pieces(params, pt, limits, grid, sign, turning, common))
    if not pieces:
        rmin, rmax = reachable_radii(params, limits)
        if not rmin - 1e-3 <= r <= rmax + 1e-3:
            raise PlanningError(
                f"point ({pt[0]:.4g}, {pt[1]:.4g}) m is unreachable: its radius {r:.4f} m is outside the "
                f"reachable radius range [{rmin:.4f}, {rmax:.4f}] m under limits {limits.describe()}"
            )
        raise PlanningError(
            f"point ({pt[0]:.4g}, {pt[1]:.4g}) m (radius {r:.4f} m) has no configuration inside limits "
            f"{limits.describe()}; reachable radii are about [{rmin:.4f}, {rmax:.4f}] m but not every "
            "direction; widen the limits or move the point"
        )
    return tuple(pieces)


def pose_constant_range(
    params: Params, point: ArrayLike, limits: Limits = DEFAULT_LIMITS, n: int = 2001
) -> list[tuple[float, float]]:
    """Return the merged, sorted intervals of b [rad] on which a point has an admissible pose."""
    return merge_intervals([p.b_range for p in self_motion(params, point, limits, n)])


def ik_on_plane(
    params: Params, point: ArrayLike, b: float, limits: Limits = DEFAULT_LIMITS, n: int = 2001
) -> list[IKSolution]:
    """Return every admissible configuration with ``FK(q) = point`` and ``lambda . q = b``.

    Roots are bracketed along the self-motion curve (``n`` alpha1 samples),
    found with Brent's method and polished by Newton's method on the 3 x 3
    system ``(FK(q) - point, lambda . q - b)``: residuals are below 1e-12.
    Solutions are sorted by branch (``"elbow+"`` first), then by alpha1.

    Args:
        params: Parameter set.
        point: ``(x, y)`` [m].
        b: Pose constant [rad].
        limits: Joint limits.
        n: Number of alpha1 grid samples.

    Raises:
        PlanningError: Non-finite input, an unreachable point, or ``b`` outside
            the point's b intervals (the message lists them).
    """
    pt = _as_point(point)
    bt = _as_finite(b, "b")
    pieces = self_motion(params, pt, limits, n)
    sols: list[tuple[str, float, NDArray[np.float64]]] = []
    for piece in pieces:
        f = piece.b - bt
        idx = np.nonzero((f[:-1] == 0) | (np.sign(f[:-1]) * np.sign(f[1:]) < 0))[0].tolist()
        if f[-1] == 0:
            idx.append(len(f) - 1)
        lo, hi = piece.b_range
        for k in idx:
            if f[k] == 0:
                a1s = float(piece.alpha1[k])
            else:
                a1s = brentq(
                    lambda a, pc=piece: pc.at_scalar(a)[1] - bt,
                    piece.alpha1[k], piece.alpha1[k + 1], xtol=1e-15, rtol=8.9e-16, maxiter=200,
                )
            q = np.array(piece.at_scalar(a1s)[0])
            sols.append((piece.branch, a1s, q))
        # a tangency at an interior extremum that the sign test cannot see
        for ext in (lo, hi):
            if abs(ext - bt) < 1e-11 and not idx:
                k = int(np.argmin(np.abs(f)))
                sols.append((piece.branch, float(piece.alpha1[k]), piece.q[k]))
    out: list[IKSolution] = []
    lam = plane_normal(params)
    for branch in ("elbow+", "elbow-"):
        mine = sorted((s for s in sols if s[0] == branch), key=lambda s: s[1])
        kept: list[NDArray[np.float64]] = []
        for _, _, q0 in mine:
            polished = _newton(params, lam, q0, pt, bt)
            if polished is None or any(np.max(np.abs(polished - k)) < 1e-9 for k in kept):
                continue
            if float(limits.slack_relative(*relative_angles(polished))) < -1e-9 or not _in_representation(polished):
                continue
            kept.append(polished)
        for i, q in enumerate(kept):
            a1, a2 = relative_angles(q)
            out.append(IKSolution(q=q, branch=branch, index=i, alpha1=float(a1), alpha2=float(a2)))
    if not out:
        ranges = merge_intervals([p.b_range for p in pieces])
        raise PlanningError(
            f"b = {bt:.6g} rad is outside the pose-constant range of point ({pt[0]:.4g}, {pt[1]:.4g}) m; "
            f"b in {format_intervals(ranges)} rad would work"
        )
    return out


# --------------------------------------------------------------------------- intervals


def merge_intervals(intervals: list[tuple[float, float]], tol: float = 1e-12) -> list[tuple[float, float]]:
    """Return the union of closed intervals as sorted, disjoint ``(lo, hi)`` pairs."""
    items = sorted((float(a), float(b)) for a, b in intervals)
    out: list[tuple[float, float]] = []
    for lo, hi in items:
        if out and lo <= out[-1][1] + tol:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def format_intervals(intervals: list[tuple[float, float]], digits: int = 4) -> str:
    """Return ``"[a, b] U [c, d]"`` for a list of intervals (``"(none)"`` if empty)."""
    if not intervals:
        return "(none)"
    return " U ".join(f"[{lo:.{digits}f}, {hi:.{digits}f}]" for lo, hi in intervals)


# --------------------------------------------------------------------------- internals


def _lengths(params: Params) -> tuple[float, float, float]:
    return params.l[0], params.l[4], params.l[8]


def _as_q(q: ArrayLike) -> NDArray[np.float64]:
    qa = np.asarray(q, dtype=float)
    if qa.shape[-1:] != (3,):
        raise PlanningError(f"q has shape {qa.shape}; give configurations of shape (..., 3) [rad]")
    return qa


def _as_finite(value: object, name: str) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise PlanningError(f"{name} = {value!r} is not a number; give a finite real number") from None
    if not math.isfinite(v):
        raise PlanningError(f"{name} = {value!r} is not finite; give a finite real number")
    if abs(v) > MAX_INPUT:
        raise PlanningError(f"{name} = {value!r} is beyond {MAX_INPUT:g}; give a value near the arm's range")
    return v


def _as_point(point: ArrayLike) -> tuple[float, float]:
    try:
        arr = np.asarray(point, dtype=float)
    except (TypeError, ValueError):
        raise PlanningError(f"point {point!r} is not a pair of numbers; give (x, y) [m]") from None
    if arr.shape != (2,):
        raise PlanningError(f"point {point!r} has shape {arr.shape}; give one point (x, y) [m]")
    if not np.all(np.isfinite(arr)):
        raise PlanningError(f"point {point!r} is not finite; give finite (x, y) [m]")
    if np.abs(arr).max() > MAX_INPUT:
        raise PlanningError(f"point {point!r} is beyond {MAX_INPUT:g} m; give a point near the arm")
    return float(arr[0]), float(arr[1])


def _v(params: Params, a1: ArrayLike, a2: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the components of v(alpha1, alpha2) of Eq. (17) [m]."""
    l1, l5, l9 = _lengths(params)
    a1 = np.asarray(a1, dtype=float)
    a12 = a1 + np.asarray(a2, dtype=float)
    return l1 - l5 * np.cos(a1) + l9 * np.cos(a12), -l5 * np.sin(a1) + l9 * np.sin(a12)


def _cos_arg(params: Params, r2: float, a1: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(c, arg w)`` of the self-motion closed form at alpha1 values."""
    l1, l5, l9 = _lengths(params)
    wx, wy = l1 * np.cos(a1) - l5, l1 * np.sin(a1)
    c = (r2 - l1**2 - l5**2 - l9**2 + 2 * l1 * l5 * np.cos(a1)) / (2 * l9 * np.hypot(wx, wy))
    return c, np.arctan2(wy, wx)


@functools.lru_cache(maxsize=64)
def _scalar_constants(params: Params) -> tuple[float, ...]:
    """Return ``(l1, l5, l9, lambda1, lambda2, lambda3)`` as floats (for the scalar fast paths)."""
    lam = plane_normal(params)
    return (*(float(v) for v in _lengths(params)), *(float(v) for v in lam))


def _cos_scalar(params: Params, r2: float, a1: float) -> float:
    """Return ``c`` of :func:`_cos_arg` at one alpha1 (math instead of numpy: ten times faster)."""
    l1, l5, l9 = _scalar_constants(params)[:3]
    ca = math.cos(a1)
    wx, wy = l1 * ca - l5, l1 * math.sin(a1)
    return (r2 - l1**2 - l5**2 - l9**2 + 2 * l1 * l5 * ca) / (2 * l9 * math.hypot(wx, wy))


def _branch_scalar(
    params: Params, pt: tuple[float, float], a1: float, sign: int, consts: tuple[float, ...] | None = None
) -> tuple[float, float, tuple[float, float, float], float]:
    """Return ``(c, alpha2, q, b)`` of :func:`_branch_eval` at one alpha1, with math (same expressions).

    ``consts`` is :func:`_scalar_constants` of ``params``, if already at hand.
    """
    l1, l5, l9, lam1, lam2, lam3 = _scalar_constants(params) if consts is None else consts
    x, y = pt
    ca, sa = math.cos(a1), math.sin(a1)
    wx, wy = l1 * ca - l5, l1 * sa
    c = (x * x + y * y - l1**2 - l5**2 - l9**2 + 2 * l1 * l5 * ca) / (2 * l9 * math.hypot(wx, wy))
    if c != c:  # NaN (degenerate w = 0): let numpy produce what the array path gives
        cc, a2a, qa, ba = _branch_eval(params, pt, np.array(a1), sign)
        return float(cc), float(a2a), (float(qa[0]), float(qa[1]), float(qa[2])), float(ba)
    a2 = (sign * math.acos(min(max(c, -1.0), 1.0)) - math.atan2(wy, wx)) % TWO_PI
    a12 = a1 + a2
    vx = l1 - l5 * ca + l9 * math.cos(a12)
    vy = -l5 * sa + l9 * math.sin(a12)
    q1 = math.atan2(y, x) - math.atan2(vy, vx)
    q1 = math.pi - (math.pi - q1) % TWO_PI
    q2 = q1 + a1
    q3 = q2 + a2 - math.pi
    return c, a2, (q1, q2, q3), q1 * lam1 + q2 * lam2 + q3 * lam3


def _slack_scalar(limits: Limits, alpha1: float, alpha2: float) -> float:
    """Return :meth:`Limits.slack_relative` for one pair of angles (math instead of numpy)."""
    a1, a2 = alpha1 % TWO_PI, alpha2 % TWO_PI
    m = limits.margin
    (lo1, hi1), (lo2, hi2) = limits.alpha1, limits.alpha2
    r1, r2, r12 = a1 % math.pi, a2 % math.pi, (a1 + a2) % math.pi
    return min(a1 - lo1, hi1 - a1, a2 - lo2, hi2 - a2, min(r1, math.pi - r1) - m, min(r2, math.pi - r2) - m,
               min(r12, math.pi - r12) - m)


class _GridArrays(NamedTuple):
    """What a self-motion grid of alpha1 values holds independently of the point (see :func:`_grid_arrays`)."""

    a1: NDArray[np.float64]
    ca: NDArray[np.float64]
    sa: NDArray[np.float64]
    argw: NDArray[np.float64]
    num: NDArray[np.float64]
    den: NDArray[np.float64]
    vx0: NDArray[np.float64]
    vy0: NDArray[np.float64]
    a1m: NDArray[np.float64] | None
    slack1: NDArray[np.float64] | None


def _grid_arrays(params: Params, a1: NDArray[np.float64], limits: Limits | None = None) -> _GridArrays:
    """Return the point-independent arrays of the self-motion closed form at alpha1 values.

    They are ``cos a1``, ``sin a1``, ``arg w``, the alpha1 term ``2 l1 l5 cos a1`` of the numerator and the
    denominator ``2 l9 |w|`` of ``c``, the alpha1 parts ``l1 - l5 cos a1`` and ``-l5 sin a1`` of ``v``, and,
    with ``limits``, ``alpha1 mod 2 pi`` and the alpha1 part of :meth:`Limits.slack_relative` [rad]. Each is
    the expression the per-point code used to evaluate, so results are unchanged to the bit.
    """
    l1, l5, l9 = _lengths(params)
    ca, sa = np.cos(a1), np.sin(a1)
    wx, wy = l1 * ca - l5, l1 * sa
    a1m = slack1 = None
    if limits is not None:
        a1m = np.mod(a1, TWO_PI)
        slack1 = np.minimum(np.minimum(a1m - limits.alpha1[0], limits.alpha1[1] - a1m),
                            _dist_to_multiple(a1m, math.pi) - limits.margin)
    return _GridArrays(a1, ca, sa, np.arctan2(wy, wx), 2 * l1 * l5 * ca, 2 * l9 * np.hypot(wx, wy),
                       l1 - l5 * ca, -l5 * sa, a1m, slack1)


@functools.lru_cache(maxsize=16)
def _grid_base(params: Params, limits: Limits, n: int) -> _GridArrays:
    """Return :func:`_grid_arrays` of the evenly spaced alpha1 grid of ``n`` samples over the limits (read-only)."""
    out = _grid_arrays(params, np.linspace(*limits.alpha1, n), limits)
    for arr in out:
        if arr is not None:  # every field is there: the limits were given
            arr.flags.writeable = False
    return out


def _insert_turning(
    params: Params, limits: Limits, base: _GridArrays, extra: list[float]
) -> tuple[_GridArrays, NDArray[np.bool_]]:
    """Return the grid arrays with the turning points ``extra`` inserted in order, and the mask of them."""
    a1 = base.a1
    ext = np.sort(np.array(extra))
    pos = np.searchsorted(a1, ext).tolist()
    n = a1.size
    # the usual case: every turning point lies strictly between two grid values and they differ
    fresh = all(0 < p < n and a1[p - 1] < e < a1[p] for p, e in zip(pos, ext.tolist(), strict=True))
    if not fresh or np.any(np.diff(ext) == 0):
        grid = np.unique(np.concatenate([a1, ext]))
        turning: NDArray[np.bool_] = np.zeros(grid.shape, dtype=bool)
        turning[np.searchsorted(grid, ext)] = True
        return _grid_arrays(params, grid, limits), turning
    ins = _grid_arrays(params, ext, limits)
    cuts = [0, *pos, n]
    merged: list[NDArray[np.float64] | None] = []
    for b_arr, e_arr in zip(base, ins, strict=True):
        if b_arr is None or e_arr is None:  # a field of the limits, and base was built without them
            merged.append(None)
            continue
        parts = [b_arr[cuts[0]:cuts[1]]]
        for k in range(len(pos)):
            parts.append(e_arr[k:k + 1])
            parts.append(b_arr[cuts[k + 1]:cuts[k + 2]])
        merged.append(np.concatenate(parts))
    turning = np.zeros(n + len(pos), dtype=bool)
    turning[np.array(pos) + np.arange(len(pos))] = True
    return _GridArrays._make(merged), turning


@functools.lru_cache(maxsize=64)
def _plane_normal_cached(params: Params) -> NDArray[np.float64]:
    """Return :func:`plane_normal` (read-only, for the inner loops)."""
    lam = plane_normal(params)
    lam.flags.writeable = False
    return lam


def _mod_pi_below_4pi(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``np.mod(t, pi)`` for angles in ``[0, 4 pi)`` (or NaN), exactly, with two exact subtractions.

    ``t - 2 pi`` on ``[2 pi, 4 pi)`` and ``r - pi`` on ``[pi, 2 pi)`` are exact (Sterbenz), and so is the
    remainder ``np.mod`` returns: the two agree to the bit.
    """
    r = np.where(t >= TWO_PI, t - TWO_PI, t)
    return np.where(r >= math.pi, r - math.pi, r)


def _mod_2pi_from_minus_2pi(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``np.mod(t, 2 pi)`` for angles in ``[-2 pi, 2 pi)`` (or NaN), exactly, with one addition.

    On ``[-2 pi, 0)`` ``np.mod`` adds ``2 pi`` to the exact remainder ``t`` (rounded once, as here); on
    ``[0, 2 pi)`` it returns ``t``, and ``-0.0`` as ``+0.0`` (hence ``t + 0.0``).
    """
    return np.where(t < 0.0, t + TWO_PI, t + 0.0)


def _slack_on_grid(limits: Limits, g: _GridArrays, a2: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return :meth:`Limits.slack_relative` on a grid from its cached alpha1 part, to the bit.

    ``a2`` must lie in ``[0, 2 pi]`` (as ``np.mod`` returns it) or be NaN; ``g.a1m`` is in ``[0, 2 pi)``.
    """
    assert g.a1m is not None and g.slack1 is not None
    a2m = np.where(a2 >= TWO_PI, a2 - TWO_PI, a2)  # np.mod(a2, 2 pi) on [0, 2 pi]
    m = limits.margin
    s = np.minimum(g.slack1, np.minimum(a2m - limits.alpha2[0], limits.alpha2[1] - a2m))
    r = _mod_pi_below_4pi(a2m)
    s = np.minimum(s, np.minimum(r, math.pi - r) - m)  # P-U-W-S
    r = _mod_pi_below_4pi(g.a1m + a2m)
    return np.minimum(s, np.minimum(r, math.pi - r) - m)  # O-P-U-T


def _branch_eval(
    params: Params, pt: tuple[float, float], a1: NDArray[np.float64] | _GridArrays, sign: int,
    turning: NDArray[np.bool_] | None = None, common: tuple[NDArray[np.float64], ...] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(c, alpha2, q, b)`` on a branch at alpha1 values (c clipped into [-1, 1] for alpha2).

    ``a1`` is an array of alpha1 values [rad] or their :class:`_GridArrays`.
    ``turning`` marks samples that are exact turning points: there ``c`` is
    set to +-1 so that both branches meet in exactly the same pose.
    ``common`` is :func:`_grid_common` of ``a1`` (the part both branches share), if already known.
    """
    x, y = pt
    if common is None:
        common = _grid_common(params, pt, a1, turning)
    if isinstance(a1, _GridArrays):
        a1 = a1.a1
    c, argw, _, _, acos, vx0, vy0 = common
    a2 = _mod_2pi_from_minus_2pi(sign * acos - argw)  # arccos in [0, pi], arg w in (-pi, pi]
    l9 = _lengths(params)[2]
    a12 = a1 + a2
    vx, vy = vx0 + l9 * np.cos(a12), vy0 + l9 * np.sin(a12)
    q1 = math.atan2(y, x) - np.arctan2(vy, vx)
    q1 = math.pi - np.mod(math.pi - q1, TWO_PI)  # into (-pi, pi]
    q = np.empty(np.shape(q1) + (3,))
    q[..., 0] = q1
    q[..., 1] = q1 + a1
    q[..., 2] = q[..., 1] + a2 - math.pi
    return c, a2, q, q @ _plane_normal_cached(params)


def _grid_common(
    params: Params, pt: tuple[float, float], a1: NDArray[np.float64] | _GridArrays,
    turning: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.float64], ...]:
    """Return what both branches of :func:`_branch_eval` share at alpha1 values.

    That is ``(c, arg w, cos a1, sin a1, arccos c, l1 - l5 cos a1, -l5 sin a1)``, with ``c`` set to +-1 at
    the ``turning`` samples and clipped into [-1, 1] for the arccos.
    """
    x, y = pt
    l1, l5, l9 = _lengths(params)
    g = a1 if isinstance(a1, _GridArrays) else _grid_arrays(params, np.asarray(a1, dtype=float))
    # the expressions of _cos_arg, with the alpha1 terms computed once
    c = (x * x + y * y - l1**2 - l5**2 - l9**2 + g.num) / g.den
    if turning is not None:
        c = np.where(turning, np.sign(c), c)
    return c, g.argw, g.ca, g.sa, np.arccos(np.clip(c, -1.0, 1.0)), g.vx0, g.vy0


def _alpha1_grid(
    params: Params, pt: tuple[float, float], limits: Limits, n: int
) -> tuple[_GridArrays, NDArray[np.bool_]]:
    """Return an alpha1 grid over the limits with the exact turning points (|c| = 1) inserted, and their mask.

    The grid comes as its :class:`_GridArrays`; those of the evenly spaced part are cached per parameter
    set, limits and ``n``.
    """
    base = _grid_base(params, limits, n)
    a1 = base.a1
    r2 = pt[0] ** 2 + pt[1] ** 2
    l1, l5, l9 = _lengths(params)
    c = (r2 - l1**2 - l5**2 - l9**2 + base.num) / base.den
    extra = []
    for target in (1.0, -1.0):
        g = c - target
        for k in np.nonzero(g[:-1] * g[1:] < 0)[0]:
            extra.append(
                brentq(lambda a, t=target: _cos_scalar(params, r2, a) - t,
                       a1[k], a1[k + 1], xtol=1e-15, rtol=8.9e-16)
            )
    if not extra:
        return base, np.zeros(a1.shape, dtype=bool)
    return _insert_turning(params, limits, base, extra)


#: Safety factor on the bound of the slack between two grid samples that decides where to look for islands
#: (see :func:`_island_intervals`); 1 is the bound itself when alpha2 is monotone over the interval.
ISLAND_SAFETY = 2.0


def _branch_pieces(
    params: Params, pt: tuple[float, float], limits: Limits, grid: _GridArrays, sign: int,
    turning: NDArray[np.bool_], common: tuple[NDArray[np.float64], ...] | None = None,
) -> list[SelfMotionPiece]:
    """Return the admissible pieces of one branch of a point's self-motion, in order of alpha1.

    Runs of admissible grid samples make the pieces, split where ``q1`` wraps, their ends refined by root
    finding. What the grid steps over is found too: islands admissible only between two inadmissible samples
    (:func:`_island_intervals`), a run of one boundary sample (slack exactly 0, at the alpha1 limits) whose
    admissible stretch lies between grid samples, and a ``q1`` wrap between a refined end and the grid.
    """
    a1 = grid.a1
    c, a2, q, b = _branch_eval(params, pt, grid, sign, turning, common if common is not None else
                               _grid_common(params, pt, grid, turning))
    defined = np.abs(c) <= 1.0 + 1e-9
    slack = np.where(defined, _slack_on_grid(limits, grid, a2), -1.0)
    good = slack >= 0.0
    consts = _scalar_constants(params)

    def slack_at(a: float) -> float:
        cc, aa2, _, _ = _branch_scalar(params, pt, a, sign, consts)
        return _slack_scalar(limits, a, aa2) if abs(cc) <= 1.0 + 1e-9 else -1.0

    def wrap_at(a: float) -> float:
        return _branch_scalar(params, pt, a, sign, consts)[2][0] % TWO_PI - math.pi  # zero where q1 crosses +-pi

    # split into runs of good samples, also where q1 wraps (between two good samples)
    wrap = good[:-1] & good[1:] & (np.abs(q[1:, 0] - q[:-1, 0]) > math.pi)
    starts = np.nonzero(good & np.concatenate([[True], ~good[:-1] | wrap]))[0]
    ends = np.nonzero(good & np.concatenate([~good[1:] | wrap, [True]]))[0]
    runs = list(zip(starts.tolist(), ends.tolist(), strict=True))
    pieces = []
    for s0, s1 in runs:
        head: list[float] = []
        tail: list[float] = []
        head_lim = tail_lim = False  # an end refined against the limits/margin (not at a wrap)
        # refine ends against the limits/margin
        if s0 > 0 and not good[s0 - 1] and defined[s0 - 1]:
            head_lim = True
            head.append(_root_inside(slack_at, a1[s0 - 1], a1[s0], inside_right=True))
            if slack[s0] == 0.0:  # a boundary sample (an alpha1 limit): the piece may go on before it
                isl = _island(slack_at, float(a1[s0 - 1]), float(a1[s0]))
                if isl is not None and isl[2] == a1[s0]:
                    head = [isl[0], isl[1]] if isl[0] < isl[1] else [isl[0]]
        elif s0 > 0 and good[s0 - 1] and abs(q[s0, 0] - q[s0 - 1, 0]) > math.pi:
            head.append(_root_inside(wrap_at, a1[s0 - 1], a1[s0], inside_right=True, bisect_only=True))
        if s1 < len(a1) - 1 and not good[s1 + 1] and defined[s1 + 1]:
            tail_lim = True
            tail.append(_root_inside(slack_at, a1[s1], a1[s1 + 1], inside_right=False))
            if slack[s1] == 0.0:
                isl = _island(slack_at, float(a1[s1]), float(a1[s1 + 1]))
                if isl is not None and isl[0] == a1[s1]:
                    tail = [isl[1], isl[2]] if isl[1] < isl[2] else [isl[2]]
        elif s1 < len(a1) - 1 and good[s1 + 1] and abs(q[s1 + 1, 0] - q[s1, 0]) > math.pi:
            tail.append(_root_inside(wrap_at, a1[s1], a1[s1 + 1], inside_right=False, bisect_only=True))
        # the grid samples keep their values; only the refined ends are evaluated
        inner = slice(s0, s1 + 1)
        al_arr = np.concatenate([head, a1[inner], tail])
        nh, nt = len(head), len(tail)
        if head or tail:
            _, ea2, eq, eb = _branch_eval(params, pt, np.array(head + tail), sign)
            pa2 = np.concatenate([ea2[:nh], a2[inner], ea2[nh:]])
            pq = np.concatenate([eq[:nh], q[inner], eq[nh:]])
            pb = np.concatenate([eb[:nh], b[inner], eb[nh:]])
        else:
            pa2, pq, pb = a2[inner].copy(), q[inner].copy(), b[inner].copy()
        # q1 may wrap between an end refined against the limits and the grid: a step of more than pi
        last = len(al_arr) - 1
        cuts = [j for j in range(nh) if abs(pq[j + 1, 0] - pq[j, 0]) > math.pi] if head_lim else []
        if tail_lim:
            cuts += [j for j in range(max(last - nt, nh), last) if abs(pq[j + 1, 0] - pq[j, 0]) > math.pi]
        pieces.extend(_finish_pieces(params, pt, sign, (al_arr, pa2, pq, pb), cuts, wrap_at))
    islands = [isl for k in _island_intervals(a1, a2, slack, good, defined)
               if (isl := _island(slack_at, float(a1[k]), float(a1[k + 1]))) is not None]
    if not islands:
        return pieces
    for isl in islands:
        al_arr = np.array(sorted(set(isl)))
        _, pa2, pq, pb = _branch_eval(params, pt, al_arr, sign)
        cuts = [j for j in range(len(al_arr) - 1) if abs(pq[j + 1, 0] - pq[j, 0]) > math.pi]
        pieces.extend(_finish_pieces(params, pt, sign, (al_arr, pa2, pq, pb), cuts, wrap_at))
    return sorted(pieces, key=lambda p: float(p.alpha1[0]))


def _finish_pieces(
    params: Params, pt: tuple[float, float], sign: int,
    arrays: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
    cuts: list[int], wrap_at: Callable[[float], float],
) -> list[SelfMotionPiece]:
    """Return the pieces of one stretch of samples ``(alpha1, alpha2, q, b)``, split where ``q1`` wraps.

    ``cuts`` are the steps ``j`` (between samples ``j`` and ``j + 1``) where ``q1`` wraps; each is refined by
    bisection (unless the wrap sits on the stretch's own end, less than 1e-12 rad away: then, as at every end,
    the end sample is moved onto its piece's side of the wrap).
    """
    al_arr, pa2, pq, pb = arrays
    cols = (al_arr, pa2, pq, pb)
    segments: list[tuple[NDArray[np.float64], ...]] = [cols]
    if cuts:
        segments = []
        lo = 0
        first = [arr[:0] for arr in cols]  # what the next segment starts with (the far side of a wrap)
        last = len(al_arr) - 1
        for j in cuts:
            wl = _root_inside(wrap_at, al_arr[j], al_arr[j + 1], inside_right=False, bisect_only=True)
            wr = _root_inside(wrap_at, al_arr[j], al_arr[j + 1], inside_right=True, bisect_only=True)
            if (j == 0 and wl - al_arr[0] < 1e-12) or (j == last - 1 and al_arr[-1] - wr < 1e-12):
                continue
            _, ea2, eq, eb = _branch_eval(params, pt, np.array([wl, wr]), sign)
            ends = (np.array([wl, wr]), ea2, eq, eb)
            segments.append(tuple(np.concatenate([f, arr[lo:j + 1], e[:1]])
                                  for f, arr, e in zip(first, cols, ends, strict=True)))
            first = [e[1:] for e in ends]
            lo = j + 1
        segments.append(tuple(np.concatenate([f, arr[lo:]]) for f, arr in zip(first, cols, strict=True)))
    out = []
    for s_al, s_a2, s_q, s_b in segments:
        if len(s_al) > 1:
            # an endpoint refined onto q1 = +-pi must sit on its own piece's side of the wrap
            for e, nb in ((0, 1), (-1, -2)):
                jump = s_q[e, 0] - s_q[nb, 0]
                if abs(jump) > math.pi:
                    s_q[e] -= TWO_PI * np.round(jump / TWO_PI)
                    s_b[e] = s_q[e] @ plane_normal(params)
        rng = _refined_range(params, pt, sign, s_al, s_b)
        out.append(SelfMotionPiece(BRANCHES[sign], s_al, s_a2, s_q, s_b, rng, pt, params))
    return out


def _island_intervals(
    a1: NDArray[np.float64], a2: NDArray[np.float64], slack: NDArray[np.float64], good: NDArray[np.bool_],
    defined: NDArray[np.bool_],
) -> list[int]:
    """Return the grid intervals ``k`` (between samples ``k`` and ``k + 1``) that may hold an unseen island.

    An island is a stretch of admissible alpha1 between two inadmissible samples. Each term of the slack
    changes along the curve by at most ``|d alpha1| + |d alpha2|`` (it is ``+-alpha1``, ``+-alpha2``,
    ``+-(alpha1 + alpha2)`` or a distance to a multiple of pi of one of these), so over an interval of width
    ``h`` where alpha2 changes monotonically by ``d`` [rad], the slack is at most ``(s_k + s_k+1 + h + d) / 2``
    (``max(s_k, s_k+1) + h + d`` when alpha2 wraps past 2 pi in it, where its limit terms jump). The
    intervals kept are those where this bound, with :data:`ISLAND_SAFETY` on ``h + d`` (for alpha2 that turns
    within the interval), reaches 0, and where the grid slack rises into the interval from the left and
    falls out of it on the right: next to an island the terms that bound it rise and fall, and this keeps the
    intervals beside an ordinary piece end (whose slack falls away monotonically) out.
    """
    last = len(slack) - 2
    up = slack[1:] >= slack[:-1]  # up[k]: the slack rises (or stays) from sample k to k + 1
    out = []
    rise_fall = (up[:-2] > up[2:]).nonzero()[0].tolist()  # i: rises into i + 1 and falls out of i + 2
    for k in [0, *[i + 1 for i in rise_fall], last]:
        if (k == 0 and up[1]) or (k == last and not up[-2]) or good[k] or good[k + 1]:
            continue
        if not (defined[k] and defined[k + 1]):
            continue
        s0, s1 = float(slack[k]), float(slack[k + 1])
        d = abs(float(a2[k + 1] - a2[k]))
        wraps = d > math.pi
        reach = ISLAND_SAFETY * (float(a1[k + 1] - a1[k]) + (TWO_PI - d if wraps else d))
        if (max(s0, s1) + reach if wraps else 0.5 * (s0 + s1 + reach)) >= 0.0:
            out.append(k)
    return out


def _island(slack_at: Callable[[float], float], lo: float, hi: float) -> tuple[float, float, float] | None:
    """Return ``(start, peak, end)`` [rad] of the admissible stretch around the slack's maximum in (lo, hi).

    None when the maximum (bounded Brent, ``xatol`` 1e-12 rad) is negative. The ends are refined as every
    piece end is, by :func:`_root_inside`; an end is ``lo`` or ``hi`` itself when the slack there is 0.
    """
    res = minimize_scalar(lambda a: -slack_at(a), bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    peak = float(res.x)
    if not slack_at(peak) >= 0.0:
        return None
    start = lo if slack_at(lo) == 0.0 else _root_inside(slack_at, lo, peak, inside_right=True)
    end = hi if slack_at(hi) == 0.0 else _root_inside(slack_at, peak, hi, inside_right=False)
    return start, peak, end


def _root_inside(fun, a: float, b: float, inside_right: bool, bisect_only: bool = False) -> float:
    """Return the boundary between a and b, nudged to the inside (where the piece continues)."""
    fa, fb = fun(a), fun(b)
    if bisect_only or fa * fb > 0:
        # bisection on "which side": keeps the endpoint on the piece's side of the jump
        ref = fun(b) if inside_right else fun(a)
        lo, hi = a, b
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            same_as_inside = (fun(mid) > 0) == (ref > 0)
            if same_as_inside == inside_right:
                hi = mid
            else:
                lo = mid
        return hi if inside_right else lo
    r = brentq(fun, a, b, xtol=1e-15, rtol=8.9e-16, maxiter=200)
    # make sure the endpoint evaluates as inside
    step = 1e-15 * max(1.0, abs(r))
    for _ in range(60):
        if fun(r) >= 0:
            break
        r = r + step if inside_right else r - step
        step *= 2
    return r


def _refined_range(
    params: Params, pt: tuple[float, float], sign: int, a1: NDArray[np.float64], b: NDArray[np.float64]
) -> tuple[float, float]:
    consts = _scalar_constants(params)
    out = []
    for k, flip in ((int(np.argmin(b)), 1.0), (int(np.argmax(b)), -1.0)):
        val = float(b[k])
        if 0 < k < len(b) - 1:
            res = minimize_scalar(
                lambda a, f=flip: f * _branch_scalar(params, pt, a, sign, consts)[3],
                bounds=(a1[k - 1], a1[k + 1]), method="bounded", options={"xatol": 1e-13},
            )
            val = min(val, flip * res.fun) if flip > 0 else max(val, flip * res.fun)
        out.append(val)
    return out[0], out[1]


def _in_representation(q: NDArray[np.float64], tol: float = 1e-9) -> bool:
    """Return whether q1 is in (-pi, pi] and both raw relative angles are in [0, 2 pi)."""
    a1, a2 = (float(v) for v in relative_angles(q))
    return (-math.pi - tol < q[0] <= math.pi + tol and -tol <= a1 < TWO_PI + tol
            and -tol <= a2 < TWO_PI + tol)


def _newton(
    params: Params, lam: NDArray[np.float64], q0: ArrayLike, pt: tuple[float, float], b: float
) -> NDArray[np.float64] | None:
    # the 3 x 3 system (FK(q) - pt, lambda . q - b), written with math (the numpy forms cost 10x more)
    l1, l5, l9 = _scalar_constants(params)[:3]
    lam_row = [float(v) for v in lam]
    q = [float(v) for v in np.asarray(q0, dtype=float)]

    def residual(q: list[float]) -> tuple[list[float], tuple[float, ...]]:
        c = (math.cos(q[0]), math.cos(q[1]), math.cos(q[2]))
        s = (math.sin(q[0]), math.sin(q[1]), math.sin(q[2]))
        F = [l1 * c[0] - l5 * c[1] - l9 * c[2] - pt[0], l1 * s[0] - l5 * s[1] - l9 * s[2] - pt[1],
             q[0] * lam_row[0] + q[1] * lam_row[1] + q[2] * lam_row[2] - b]
        return F, c + s

    for _ in range(8):
        F, cs = residual(q)
        if max(abs(F[0]), abs(F[1]), abs(F[2])) < 1e-15:
            break
        c, s = cs[:3], cs[3:]
        A = np.array([[-l1 * s[0], l5 * s[1], l9 * s[2]], [l1 * c[0], -l5 * c[1], -l9 * c[2]], lam_row])
        try:
            dq = np.linalg.solve(A, [-F[0], -F[1], -F[2]]).tolist()
        except np.linalg.LinAlgError:
            break
        q = [q[0] + dq[0], q[1] + dq[1], q[2] + dq[2]]
        if max(abs(dq[0]), abs(dq[1]), abs(dq[2])) < 1e-16:
            break
    F, _ = residual(q)
    return np.array(q) if max(abs(F[0]), abs(F[1]), abs(F[2])) < 1e-12 else None
