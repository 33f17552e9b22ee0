"""The self-motion of a point: the configurations that reach it, over alpha1 (paper Section IV, Eq. 17).

An end-effector point ``(x, y)`` [m] is reached by a one-parameter family of configurations, its self-motion.
:func:`self_motion` returns the admissible pieces (:class:`SelfMotionPiece`) of a point's self-motion curve,
parametrized by alpha1 [rad], with their configurations ``q`` [rad] and pose constants ``b`` [rad];
:func:`pose_constant_range` merges their b ranges into the intervals of b [rad] on which the point has an
admissible pose. Inverse kinematics on one plane (:mod:`zrm_pin.planning.ik`) builds on it.

Conventions, the joint limits and the angle representation (``q1`` in ``(-pi, pi]``, alpha1 and alpha2
inside their limit intervals) are those of :mod:`zrm_pin.planning.kinematics` and :mod:`zrm_pin.limits`.

Self-motion closed form (Eq. 17): ``FK = R(q1) v(alpha1, alpha2)`` with
``v = [l1 - l5 cos a1 + l9 cos(a1 + a2), -l5 sin a1 + l9 sin(a1 + a2)]``.
For a point at radius ``r``, ``|v|^2 = r^2`` gives, for each ``a1``,
``cos(a2 + arg w) = (r^2 - l1^2 - l5^2 - l9^2 + 2 l1 l5 cos a1) / (2 l9 |w|)``
with ``w = l1 exp(i a1) - l5``. The sign of the arccos picks the branch,
labelled ``"elbow+"`` and ``"elbow-"``; then ``q1 = atan2(y, x) - atan2(v)``.
For a fixed point the two branches join at their turning points and form
closed loops in the ``(alpha1, alpha2)`` plane.

The sampled self-motion. The curve is sampled on ``n`` alpha1 values over the alpha1 limits, with the exact
turning points inserted; runs of admissible samples make the pieces, split where ``q1`` wraps past pi, their
ends refined by root finding. What the grid steps over is found too: islands admissible only between two
samples (a bounded search where a bound on the slack allows one, see :data:`ISLAND_SAFETY`), boundary runs at
the alpha1 limits and ``q1`` wraps between a refined end and the grid. The extrema of b between samples are
refined and inserted as samples, so every plane that crosses a piece changes the sign of ``b - b_plane``
between two of its samples (also next to a fold) and the b range of a piece is that of its samples. Between
two samples, :meth:`SelfMotionPiece.alpha1_at` finds where b takes a value. The arm keeps the curves of the
last few ``(point, n)`` it was asked for (:attr:`zrm_pin.arm.Arm.curves`; copies are handed out). The closed
form evaluated on the grid, and its scalar fast paths, are in the private
:mod:`zrm_pin.planning._selfmotion_grid`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq, minimize_scalar

from .._checks import MAX_SAMPLES, count, finite, reals
from .._checks import point as as_point
from ..arm import Alpha1Grid, an_arm
from ..errors import PlanningError
from ..limits import TWO_PI
from ._selfmotion_grid import alpha1_grid, branch_eval, branch_scalar, grid_common, slack_on_grid, slack_scalar
from .intervals import merge_intervals

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["BRANCHES", "SelfMotionPiece", "pose_constant_range", "self_motion"]

#: Branch labels of the self-motion closed form (sign of the arccos).
BRANCHES = {1: "elbow+", -1: "elbow-"}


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
        point: The end-effector point ``(x, y)`` [m].
        arm: The arm the curve belongs to.
    """

    branch: str
    alpha1: NDArray[np.float64]
    alpha2: NDArray[np.float64]
    q: NDArray[np.float64]
    b: NDArray[np.float64]
    b_range: tuple[float, float]
    point: tuple[float, float]
    arm: Arm = field(repr=False)
    _q1: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # for at_scalar, called a dozen times per root: q1 as one contiguous array
        object.__setattr__(self, "_q1", np.ascontiguousarray(self.q[:, 0]))

    @property
    def sign(self) -> int:
        """Return +1 for ``"elbow+"`` and -1 for ``"elbow-"``."""
        return 1 if self.branch == "elbow+" else -1

    def at(self, alpha1: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return ``(q, b)`` on this branch at the given alpha1 values (inside the piece) [rad].

        ``q1`` is taken on the piece's side of the +-pi wrap (next to the piece's
        own samples), so ``b`` is continuous along the piece up to its ends.
        """
        a = reals(alpha1, "alpha1")
        _, _, q, _ = branch_eval(self.arm, self.point, a, self.sign)
        near = np.interp(a, self.alpha1, self.q[:, 0])
        q = q + (TWO_PI * np.round((near - q[..., 0]) / TWO_PI))[..., None]
        return q, q @ self.arm.lam

    def at_scalar(self, alpha1: float) -> tuple[tuple[float, float, float], float]:
        """Return ``(q, b)`` at one alpha1, as :meth:`at` does, with scalar math (fast in root finding)."""
        if not (isinstance(alpha1, float) and math.isfinite(alpha1)):  # floats pass at once: root finding
            alpha1 = finite(alpha1, "alpha1")
        _, _, q, _ = branch_scalar(self.arm, self.point, alpha1, self.sign)
        near = float(np.interp(alpha1, self.alpha1, self._q1))
        shift = TWO_PI * round((near - q[0]) / TWO_PI)
        q = (q[0] + shift, q[1] + shift, q[2] + shift)
        _, _, _, lam1, lam2, lam3 = self.arm.scalars
        return q, q[0] * lam1 + q[1] * lam2 + q[2] * lam3

    def alpha1_at(self, k: int, b: float) -> float:
        """Return the alpha1 [rad] between samples ``k`` and ``k + 1`` where the piece's pose constant is ``b`` [rad].

        The samples' own b are the values at the two ends (Brent's bracket): the closed form between them may
        differ from a sample by rounding, by up to 1e-8 rad at a turning point (where both branches meet and the
        arccos turns the rounding of its argument into an error of its square root). When the samples do not
        straddle ``b``, the nearer sample is returned; a Newton step on the plane polishes either.
        """
        k = count(k, "k", 0, PlanningError, maximum=len(self.alpha1) - 2, what="(the last interval of samples)")
        b = finite(b, "b")
        lo, hi = float(self.alpha1[k]), float(self.alpha1[k + 1])
        f_lo, f_hi = float(self.b[k]) - b, float(self.b[k + 1]) - b
        if f_lo == 0.0 or f_hi == 0.0 or f_lo * f_hi > 0:
            return lo if abs(f_lo) <= abs(f_hi) else hi

        def f(a: float) -> float:
            if a == lo:
                return f_lo
            if a == hi:
                return f_hi
            return self.at_scalar(a)[1] - b

        return float(brentq(f, lo, hi, xtol=1e-15, rtol=8.9e-16, maxiter=200))


def self_motion(arm: Arm, point: ArrayLike, n: int = 2001) -> list[SelfMotionPiece]:
    """Return the self-motion curve of a point, split into continuous admissible pieces.

    The curve is parametrized by alpha1 on a grid of ``n`` samples over the
    alpha1 limits (plus the exact turning points where the two branches meet).
    A piece ends where the curve leaves the limits or the margin (endpoint
    refined by root finding), at a turning point, or where ``q1`` wraps past
    pi (the representation ``q1`` in ``(-pi, pi]`` makes ``b`` jump there by
    ``2 pi (1 + lambda2 + lambda3)``).

    Args:
        arm: The arm (its parameters and joint limits).
        point: End-effector point ``(x, y)`` [m].
        n: Number of alpha1 grid samples (50 to :data:`~zrm_pin._checks.MAX_SAMPLES`).

    Raises:
        PlanningError: The point is not finite, a bad ``n``, or the point has no admissible configuration.
    """
    an_arm(arm, "self_motion")
    return _self_motion(arm, point, n)


def _self_motion(arm: Arm, point: ArrayLike, n: int = 2001) -> list[SelfMotionPiece]:
    """:func:`self_motion` of an Arm (the point and ``n`` are checked here)."""
    pt = as_point(point)
    n = count(n, "n", 50, PlanningError, maximum=MAX_SAMPLES, what="alpha1 samples of a self-motion curve")
    # reach() and ik_on_plane() ask for the same curves: the arm keeps the last few (copies are handed out)
    key = (pt, n)
    pieces = arm.curves.get(key)
    if pieces is None:
        pieces = _sampled(arm, pt, n)
        arm.curves.put(key, pieces)
    return [_copy_piece(p) for p in pieces]


def _copy_piece(p: SelfMotionPiece) -> SelfMotionPiece:
    return SelfMotionPiece(p.branch, p.alpha1.copy(), p.alpha2.copy(), p.q.copy(), p.b.copy(), p.b_range,
                           p.point, p.arm)


def _sampled(arm: Arm, pt: tuple[float, float], n: int) -> tuple[SelfMotionPiece, ...]:
    """Return the pieces of the self-motion of ``pt`` [m] on ``n`` alpha1 samples, computed afresh."""
    r = math.hypot(*pt)
    if r < 1e-9:
        raise PlanningError(
            f"point ({pt[0]:.3g}, {pt[1]:.3g}) m is on the base axis O, where q1 is undetermined; "
            "give a point at least 1e-9 m away from the origin", point=pt
        )
    limits = arm.limits
    grid, turning = alpha1_grid(arm, pt, int(n))
    pieces: list[SelfMotionPiece] = []
    common = grid_common((arm.l1, arm.l5, arm.l9), pt, grid, turning)
    for sign in (1, -1):
        pieces.extend(_branch_pieces(arm, pt, grid, sign, turning, common))
    if not pieces:
        rmin, rmax = arm.reachable_radii
        if not rmin - 1e-3 <= r <= rmax + 1e-3:
            raise PlanningError(
                f"point ({pt[0]:.4g}, {pt[1]:.4g}) m is unreachable: its radius {r:.4f} m is outside the "
                f"reachable radius range [{rmin:.4f}, {rmax:.4f}] m under limits {limits.describe()}",
                point=pt, limit="radius", value=r, lower=rmin, upper=rmax
            )
        raise PlanningError(
            f"point ({pt[0]:.4g}, {pt[1]:.4g}) m (radius {r:.4f} m) has no configuration inside limits "
            f"{limits.describe()}; reachable radii are about [{rmin:.4f}, {rmax:.4f}] m but not every "
            "direction; widen the limits or move the point", point=pt
        )
    return tuple(pieces)


def pose_constant_range(arm: Arm, point: ArrayLike, n: int = 2001) -> list[tuple[float, float]]:
    """Return the merged, sorted intervals of b [rad] on which a point has an admissible pose.

    Raises:
        PlanningError: The point is not finite, or has no admissible configuration.
    """
    return _pose_constant_range(an_arm(arm, "self_motion"), point, n)  # the message names self_motion, as it did


def _pose_constant_range(arm: Arm, point: ArrayLike, n: int = 2001) -> list[tuple[float, float]]:
    """:func:`pose_constant_range` of an Arm (the point and ``n`` are checked here)."""
    return merge_intervals([p.b_range for p in _self_motion(arm, point, n)])


# --------------------------------------------------------------------------- internals


#: Safety factor on the bound of the slack between two grid samples that decides where to look for islands
#: (see :func:`_island_intervals`); 1 is the bound itself when alpha2 is monotone over the interval.
ISLAND_SAFETY = 2.0


def _branch_pieces(
    arm: Arm, pt: tuple[float, float], grid: Alpha1Grid, sign: int,
    turning: NDArray[np.bool_], common: tuple[NDArray[np.float64], ...] | None = None,
) -> list[SelfMotionPiece]:
    """Return the admissible pieces of one branch of a point's self-motion, in order of alpha1.

    Runs of admissible grid samples make the pieces, split where ``q1`` wraps, their ends refined by root
    finding. What the grid steps over is found too: islands admissible only between two inadmissible samples
    (:func:`_island_intervals`), a run of one boundary sample (slack exactly 0, at the alpha1 limits) whose
    admissible stretch lies between grid samples, and a ``q1`` wrap between a refined end and the grid.
    """
    a1 = grid.a1
    limits = arm.limits
    c, a2, q, b = branch_eval(arm, pt, grid, sign, turning, common if common is not None else
                              grid_common((arm.l1, arm.l5, arm.l9), pt, grid, turning))
    defined = np.abs(c) <= 1.0 + 1e-9
    slack = np.where(defined, slack_on_grid(limits, grid, a2), -1.0)
    good = slack >= 0.0

    def slack_at(a: float) -> float:
        cc, aa2, _, _ = branch_scalar(arm, pt, a, sign)
        return slack_scalar(limits, a, aa2) if abs(cc) <= 1.0 + 1e-9 else -1.0

    def wrap_at(a: float) -> float:
        return branch_scalar(arm, pt, a, sign)[2][0] % TWO_PI - math.pi  # zero where q1 crosses +-pi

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
            _, ea2, eq, eb = branch_eval(arm, pt, np.array(head + tail), sign)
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
        pieces.extend(_finish_pieces(arm, pt, sign, (al_arr, pa2, pq, pb), cuts, wrap_at))
    islands = [isl for k in _island_intervals(a1, a2, slack, good, defined)
               if (isl := _island(slack_at, float(a1[k]), float(a1[k + 1]))) is not None]
    if not islands:
        return pieces
    for isl in islands:
        al_arr = np.array(sorted(set(isl)))
        _, pa2, pq, pb = branch_eval(arm, pt, al_arr, sign)
        cuts = [j for j in range(len(al_arr) - 1) if abs(pq[j + 1, 0] - pq[j, 0]) > math.pi]
        pieces.extend(_finish_pieces(arm, pt, sign, (al_arr, pa2, pq, pb), cuts, wrap_at))
    return sorted(pieces, key=lambda p: float(p.alpha1[0]))


def _finish_pieces(
    arm: Arm, pt: tuple[float, float], sign: int,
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
            _, ea2, eq, eb = branch_eval(arm, pt, np.array([wl, wr]), sign)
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
                    s_b[e] = s_q[e] @ arm.lam
        piece = _with_extrema(SelfMotionPiece(BRANCHES[sign], s_al, s_a2, s_q, s_b, (0.0, 0.0), pt, arm))
        out.append(piece)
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


#: Least ``1 - |c|`` at an extremum of b inserted into a piece: closer to a turning point (``|c| = 1``) the
#: arccos turns the rounding of ``c`` (1e-16) into an error of alpha2 above 1e-11 rad.
TURNING_GUARD = 1e-10


def _with_extrema(piece: SelfMotionPiece) -> SelfMotionPiece:
    """Return the piece with the extrema of its b between samples inserted as samples, and its exact b range.

    A sample that is a local extremum of the sampled b has the true extremum within one sample on either side;
    an extremum between an end and its neighbour shows as end slopes (one step of 1e-4 of the interval) of
    opposite signs. Each is refined by bounded Brent (``xatol`` 1e-13 rad) and inserted when it lies beyond
    the samples around it. With the extrema among the samples, every plane crossing the piece changes the
    sign of ``b - b_plane`` between two samples, also next to a fold, and ``b_range`` is the samples' range.
    """
    al, b = piece.alpha1, piece.b
    n = len(al)
    windows: list[tuple[int, int, float]] = []  # (first sample, last sample, +1 for a minimum, -1 for a maximum)
    if n >= 3:
        d = np.diff(b)
        for k in (np.nonzero(d[:-1] * d[1:] < 0)[0] + 1).tolist():
            windows.append((k - 1, k + 1, 1.0 if d[k - 1] < 0 else -1.0))
    if n >= 2:
        for k0 in sorted({0, n - 2}):
            lo, hi = float(al[k0]), float(al[k0 + 1])
            step = 1e-4 * (hi - lo)
            s_lo = piece.at_scalar(lo + step)[1] - b[k0]
            s_hi = b[k0 + 1] - piece.at_scalar(hi - step)[1]
            if s_lo * s_hi < 0:
                windows.append((k0, k0 + 1, 1.0 if s_lo < 0 else -1.0))
    found: list[float] = []
    for i0, i1, flip in windows:
        res = minimize_scalar(lambda a, f=flip: f * piece.at_scalar(a)[1], bounds=(float(al[i0]), float(al[i1])),
                              method="bounded", options={"xatol": 1e-13})
        a = float(res.x)
        c = branch_scalar(piece.arm, piece.point, a, piece.sign)[0]
        beyond = float(res.fun) < float((flip * b[i0:i1 + 1]).min())  # beyond every sample of the window
        if beyond and 1.0 - abs(c) > TURNING_GUARD and all(abs(a - x) > 1e-12 for x in found) \
                and not np.any(al == a):
            found.append(a)
    if not found:
        return _replace_samples(piece, al, piece.alpha2, piece.q, b)
    ext = np.array(sorted(found))
    q, eb = piece.at(ext)
    a2 = np.mod(q[:, 2] - q[:, 1] + math.pi, TWO_PI)
    pos = np.searchsorted(al, ext)
    return _replace_samples(piece, np.insert(al, pos, ext), np.insert(piece.alpha2, pos, a2),
                            np.insert(piece.q, pos, q, axis=0), np.insert(b, pos, eb))


def _replace_samples(piece: SelfMotionPiece, al: NDArray[np.float64], a2: NDArray[np.float64],
                     q: NDArray[np.float64], b: NDArray[np.float64]) -> SelfMotionPiece:
    return SelfMotionPiece(piece.branch, al, a2, q, b, (float(b.min()), float(b.max())), piece.point, piece.arm)
