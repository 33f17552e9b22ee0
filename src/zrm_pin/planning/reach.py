"""Whether a reactionless motion joins two points, on which planes, from which configurations (Section IV, Fig. 3).

A motion is reactionless when its pose constant ``b = lambda . q`` (Eq. 14) stays fixed, so start and goal
must lie on one plane; on that plane the admissible configurations split into convex pieces
(:mod:`zrm_pin.planning.pieces`) that no motion crosses. So a reactionless motion from ``start`` to ``goal``
exists exactly when, on some common plane ``b``, both points have a configuration in the same piece; then the
straight joint line between the two is one (it stays in the piece and on the plane). :func:`reach` gives the
planes each point lies on, the planes they share (``overlap``), the planes on which a motion joins them
(``connected``, with the piece) and the initial ``q1`` [rad] of the motions (Fig. 3); :func:`choose_plane`
picks a plane on which a motion exists; :func:`endpoints` picks the two configurations on a plane.

Full turns. Motor 1 turns past pi continuously, so the plane ``b`` holds the poses of every plane
``b + 2 pi (1 + lambda2 + lambda3) k`` (:func:`~zrm_pin.planning.pieces.turn_period`, 7.820 rad for Table I)
turned by ``k`` full turns. The b intervals of a point are those of the representation ``q1`` in
``(-pi, pi]`` (:mod:`zrm_pin.planning.kinematics`); ``overlap`` and ``connected`` are given in the start's
b, the goal's intervals shifted by whole turns where that makes them meet (``Connection.turns``; 0 for
the paper's points), and :func:`endpoints` returns the goal's configuration turned accordingly (its ``q1``
may then lie beyond pi).

The paper's example, computed with :data:`~zrm_pin.limits.DEFAULT_LIMITS`: A = (0.50, 0.50) has b in about
[1.748, 2.886] rad, B = (0.55, 0.90) in about [2.300, 2.647] rad; both contain b = 2.4, and on all of the
common planes both points lie in the piece ``"001"`` (alpha1 + alpha2 above pi). The configurations of A on
them have ``q1`` in about [1.599, 1.904] rad (``reach(arm, A, B).q1_start``), the paper's "reachable if the
initial angle q1 is between 1.6 and 1.9 rad"; those of B have ``q1`` in about [1.401, 1.746] rad
(``reach(arm, B, A).q1_start``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import finite
from .._checks import point as as_point
from ..arm import an_arm
from ..errors import PlanningError
from ..limits import TWO_PI, relative_angles
from .ik import _ik_on_plane
from .intervals import format_intervals, merge_intervals
from .pieces import PlanePieces, _turn_period
from .selfmotion import SelfMotionPiece, _pose_constant_range, _self_motion

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["Connection", "Endpoints", "ReachResult", "choose_plane", "endpoints", "reach"]

#: What other limits can do about a band between two pieces (the end of the advice in the messages).
_BAND_HINT = "a smaller margin only narrows the band; margin 0 removes it but lets the parallelogram go flat"

#: Tolerance [rad] on the ends of b intervals when a plane is matched to a point's intervals.
B_TOL = 1e-9


class Connection(NamedTuple):
    """An interval of planes on which a reactionless motion joins start and goal (JSON: ``[lo, hi, piece, turns]``).

    Attributes:
        lo: Lowest b [rad] (in the start's representation).
        hi: Highest b [rad].
        piece: Label of the admissible piece both configurations lie in (e.g. ``"001"``).
        turns: Full turns ``k`` of the goal's configuration: it is the goal's configuration with ``q1`` in
            ``(-pi, pi]`` on the plane ``b - k 2 pi (1 + lambda2 + lambda3)``, turned by ``2 pi k``.
    """

    lo: float
    hi: float
    piece: str
    turns: int


@dataclass(frozen=True)
class ReachResult:
    """Whether ``goal`` can be reached from ``start`` by a reactionless motion.

    Attributes:
        start: Start point (x, y) [m].
        goal: Goal point (x, y) [m].
        b_start: Intervals of b [rad] of the start point.
        b_goal: Intervals of b [rad] of the goal point.
        overlap: Intervals of b [rad] that hold both points (the goal's shifted by whole turns where that
            makes them meet), whether or not a motion joins them there.
        connected: The intervals of b [rad] on which a motion joins them, each with its piece
            (:class:`Connection`); a subset of ``overlap``.
        q1_start: Intervals of the start's q1 [rad] (configurations at the start on the ``connected``
            planes, in the piece of the connection): the initial q1 from which the goal is reachable.
        q1_goal: The same for the goal's configurations, q1 in ``(-pi, pi]``.
        reachable: Whether ``connected`` is non-empty.
        start_pieces: Labels of the pieces of the start's configurations on the ``overlap`` planes.
        goal_pieces: The same for the goal.
        separation: When the points share planes but no motion joins them: the pieces they lie in on those
            planes and the band between them, in words; empty otherwise.
    """

    start: tuple[float, float]
    goal: tuple[float, float]
    b_start: list[tuple[float, float]]
    b_goal: list[tuple[float, float]]
    overlap: list[tuple[float, float]]
    connected: list[Connection]
    q1_start: list[tuple[float, float]]
    q1_goal: list[tuple[float, float]]
    reachable: bool
    start_pieces: list[str]
    goal_pieces: list[str]
    separation: str

    @property
    def connected_b(self) -> list[tuple[float, float]]:
        """Return the union of the ``connected`` intervals of b [rad], merged and sorted."""
        return merge_intervals([(c.lo, c.hi) for c in self.connected])

    @property
    def separated_b(self) -> list[tuple[float, float]]:
        """Return the planes [rad] holding both points where no motion joins them: ``overlap`` minus ``connected``."""
        return _subtract(self.overlap, self.connected_b)

    def summary(self) -> str:
        """Return a one-line description: reachable or not, where, from which q1, and why not."""
        s, g = _pt(self.start), _pt(self.goal)
        if not self.overlap:
            return (f"goal {g} is not reachable from {s}: their b intervals {format_intervals(self.b_start)} and "
                    f"{format_intervals(self.b_goal)} rad do not overlap, even after full turns of the arm")
        if not self.reachable:
            return (f"goal {g} is not reachable from {s}: they share the planes b in "
                    f"{format_intervals(self.overlap)} rad, but on none of them does one piece hold configurations of "
                    f"both ({self.separation}); no motion within the limits crosses a band, on any plane, so "
                    "another plane does not help; "
                    f"other joint limits may ({_BAND_HINT})")
        labels = sorted({c.piece for c in self.connected})
        text = (f"goal {g} is reachable from {s} on b in {format_intervals(self.connected_b)} rad "
                f"(piece {', '.join(labels)}), with initial q1 in {format_intervals(self.q1_start)} rad")
        if any(c.turns for c in self.connected):
            text += "; motor 1 turns past pi on the way"
        rest = self.separated_b
        if rest:
            text += (f"; on the other common planes, b in {format_intervals(rest)} rad, the two points lie in "
                     "different pieces and no motion joins them")
        return text


def reach(arm: Arm, start: ArrayLike, goal: ArrayLike, n: int = 2001) -> ReachResult:
    """Return the reactionless reachability of ``goal`` from ``start`` (the content of Fig. 3).

    Args:
        arm: The arm (kinematics, plane normal, limits).
        start: Start point (x, y) [m].
        goal: Goal point (x, y) [m].
        n: Samples of each point's self-motion curve (50 to :data:`~zrm_pin._checks.MAX_SAMPLES`).

    Raises:
        PlanningError: A point is not finite or not reachable at all, or a bad ``n``.
    """
    an_arm(arm, "reach")
    ps, pg = as_point(start, "start"), as_point(goal, "goal")
    link = _link(arm, PlanePieces.from_limits(arm.limits), ps, pg, n)
    period = _turn_period(arm)
    q1s, q1g = [], []
    for c in link.connected:
        q1s += _q1_on([p for p, i in link.start if link.labels[i] == c.piece], [(c.lo, c.hi)])
        shifted = [(c.lo - c.turns * period, c.hi - c.turns * period)]
        q1g += _q1_on([p for p, i in link.goal if link.labels[i] == c.piece], shifted)
    return ReachResult(
        start=ps, goal=pg, b_start=link.b_start, b_goal=link.b_goal, overlap=link.overlap,
        connected=link.connected, q1_start=merge_intervals(q1s), q1_goal=merge_intervals(q1g),
        reachable=bool(link.connected), start_pieces=link.start_pieces, goal_pieces=link.goal_pieces,
        separation=link.separation,
    )


def choose_plane(arm: Arm, start: ArrayLike, goal: ArrayLike) -> tuple[float, str]:
    """Return a pose constant b [rad] on which a reactionless motion joins start and goal, and a one-line reason.

    The choice is the middle of the widest :attr:`ReachResult.connected` interval; on it the straight joint
    line between the :func:`endpoints` stays inside the limits.

    Raises:
        PlanningError: No plane holds both points, or on every plane that does they lie in different pieces
            (the message says which, and what may help).
    """
    an_arm(arm, "choose_plane")
    return _choose_plane(arm, start, goal)


def _choose_plane(arm: Arm, start: ArrayLike, goal: ArrayLike) -> tuple[float, str]:
    """:func:`choose_plane` of an Arm (the points are checked here)."""
    ps, pg = as_point(start, "start"), as_point(goal, "goal")
    link = _link(arm, PlanePieces.from_limits(arm.limits), ps, pg, 2001)
    if not link.connected:
        s, g = _pt(ps), _pt(pg)
        if not link.overlap:
            raise PlanningError(
                f"no reactionless plane holds both {s} and {g}: their b intervals {format_intervals(link.b_start)} "
                f"and {format_intervals(link.b_goal)} rad do not overlap, even after full turns; choose closer "
                "points or wider limits"
            )
        raise PlanningError(
            f"no reactionless motion joins {s} and {g}: on their common planes b in "
            f"{format_intervals(link.overlap)} rad no piece holds configurations of both ({link.separation}), "
            f"and no motion crosses a band; another plane or via points cannot help; other joint limits may "
            f"({_BAND_HINT})"
        )
    best = max(link.connected, key=lambda c: c.hi - c.lo)
    b = 0.5 * (best.lo + best.hi)
    return b, (f"b = {b:.4f} rad, the middle of the widest interval [{best.lo:.4f}, {best.hi:.4f}] rad on which a "
               f"motion joins the points (piece {best.piece})")


@dataclass(frozen=True, eq=False)
class Endpoints:
    """Configurations chosen for start and goal on one plane, in one piece; unpacks as ``q_start, q_goal``.

    Attributes:
        q_start: Start configuration [rad].
        q_goal: Goal configuration [rad] (``q1`` beyond pi when the motion turns motor 1 past it).
        start_label: IK label of the start (e.g. ``"elbow-/0"``).
        goal_label: IK label of the goal.
        piece: Label of the admissible piece both lie in: a convex piece, so the straight joint line
            between them stays inside the limits.
    """

    q_start: NDArray[np.float64]
    q_goal: NDArray[np.float64]
    start_label: str
    goal_label: str
    piece: str

    def __iter__(self) -> Iterator[NDArray[np.float64]]:
        """Yield ``q_start`` then ``q_goal``."""
        yield self.q_start
        yield self.q_goal


def endpoints(arm: Arm, start: ArrayLike, goal: ArrayLike, b: float) -> Endpoints:
    """Return start and goal configurations on the plane ``b`` joined by an admissible straight joint line.

    Every configuration of each point on the plane is considered (every IK branch, and the poses of the
    planes ``b + 2 pi (1 + lambda2 + lambda3) k`` turned by ``k`` full turns); among the pairs in the same
    admissible piece the pair with the smallest joint distance wins. The straight joint line between them
    stays in the (convex) piece and on the plane, so it is reactionless (the paper's case 3).

    Raises:
        PlanningError: A point has no configuration on the plane ``b``, or the two points' configurations on
            it lie in different pieces (the message names them and the planes that would work).
    """
    an_arm(arm, "endpoints")
    return _endpoints(arm, start, goal, finite(b, "b"))


def _endpoints(arm: Arm, start: ArrayLike, goal: ArrayLike, bt: float) -> Endpoints:
    """:func:`endpoints` of an Arm on a checked plane ``bt`` [rad] (the points are checked here)."""
    ps, pg = as_point(start, "start"), as_point(goal, "goal")
    pieces = PlanePieces.from_limits(arm.limits)
    on_s = _on_plane(arm, pieces, ps, bt)
    on_g = _on_plane(arm, pieces, pg, bt)
    best: tuple[float, NDArray[np.float64], str, NDArray[np.float64], str, int] | None = None
    for qs, ls, i in on_s:
        for qg, lg, j in on_g:
            d = float(np.linalg.norm(qg - qs))
            if i == j and (best is None or d < best[0]):
                best = (d, qs, ls, qg, lg, i)
    if best is None:
        s_labels = sorted({pieces[i].label for _, _, i in on_s})
        g_labels = sorted({pieces[j].label for _, _, j in on_g})
        where = _separation(pieces, {i for _, _, i in on_s}, {j for _, _, j in on_g})
        link = _link(arm, pieces, ps, pg, 2001)
        hint = (f"b in {format_intervals(_connected_b(link.connected))} rad would work (zrm reach)"
                if link.connected else f"no plane would (zrm reach); other joint limits may ({_BAND_HINT})")
        raise PlanningError(
            f"on the plane b = {bt:.4f} rad the start {_pt(ps)} lies only in piece {', '.join(s_labels)} and the goal "
            f"{_pt(pg)} only in piece {', '.join(g_labels)}, separated by {where}: no motion on this plane joins "
            f"them; {hint}", point=ps, b=bt, b_ranges=_connected_b(link.connected) if link.connected else ()
        )
    _, qs, ls, qg, lg, i = best
    return Endpoints(qs.copy(), qg.copy(), ls, lg, pieces[i].label)


# --------------------------------------------------------------------------- internals


@dataclass(frozen=True)
class _Link:
    """Both points' self-motion pieces with their plane piece, b intervals, overlap and connections."""

    start: list[tuple[SelfMotionPiece, int]]
    goal: list[tuple[SelfMotionPiece, int]]
    labels: list[str]
    b_start: list[tuple[float, float]]
    b_goal: list[tuple[float, float]]
    overlap: list[tuple[float, float]]
    connected: list[Connection]
    start_pieces: list[str]
    goal_pieces: list[str]
    separation: str


def _link(arm: Arm, pieces: PlanePieces, ps: tuple[float, float], pg: tuple[float, float], n: int) -> _Link:
    """Return how the self-motions of ``ps`` and ``pg`` [m] (``n`` samples) meet in the plane pieces ``pieces``."""
    sm_s, sm_g = _self_motion(arm, ps, n), _self_motion(arm, pg, n)
    lab_s, lab_g = _labelled(pieces, sm_s), _labelled(pieces, sm_g)
    period = _turn_period(arm)
    shared: list[tuple[float, float]] = []
    joined: dict[tuple[int, int], list[tuple[float, float]]] = {}
    in_s: set[int] = set()
    in_g: set[int] = set()
    for s, i in lab_s:
        s_lo, s_hi = s.b_range
        for g, j in lab_g:
            g_lo, g_hi = g.b_range
            k0 = math.ceil((s_lo - g_hi) / period - 1e-12)
            k1 = math.floor((s_hi - g_lo) / period + 1e-12)
            for k in range(k0, k1 + 1):
                lo, hi = max(s_lo, g_lo + k * period), min(s_hi, g_hi + k * period)
                if lo > hi:
                    continue
                shared.append((lo, hi))
                in_s.add(i)
                in_g.add(j)
                if i == j:
                    joined.setdefault((i, k), []).append((lo, hi))
    connected = sorted(Connection(lo, hi, pieces[i].label, k) for (i, k), ivs in joined.items()
                       for lo, hi in merge_intervals(ivs))
    start_pieces = [pieces[i].label for i in sorted(in_s)]
    goal_pieces = [pieces[j].label for j in sorted(in_g)]
    return _Link(
        start=lab_s, goal=lab_g, labels=pieces.labels,
        b_start=merge_intervals([p.b_range for p in sm_s]), b_goal=merge_intervals([p.b_range for p in sm_g]),
        overlap=merge_intervals(shared), connected=connected,
        start_pieces=start_pieces, goal_pieces=goal_pieces,
        separation=_separation_text(pieces, start_pieces, goal_pieces) if shared and not connected else "",
    )


def _labelled(pieces: PlanePieces, curve: list[SelfMotionPiece]) -> list[tuple[SelfMotionPiece, int]]:
    """Return each self-motion piece with the index of the plane piece it lies in (its most admissible sample).

    A self-motion piece is a continuous admissible curve, so it lies in one plane piece; one whose samples are
    all (by rounding) just outside the limits is left out.
    """
    out = []
    for p in curve:
        idx = int(pieces.of_configurations(p.q[len(p.q) // 2]))  # an inner sample, inside the limits
        if idx < 0:
            a1, a2 = relative_angles(p.q)
            k = int(np.argmax(pieces.limits.slack_relative(a1, a2)))
            idx = int(pieces.piece_of(a1[k], a2[k]))
        if idx >= 0:
            out.append((p, idx))
    return out


def _on_plane(arm: Arm, pieces: PlanePieces, pt: tuple[float, float],
              b: float) -> list[tuple[NDArray[np.float64], str, int]]:
    """Return every admissible configuration of ``pt`` on the plane ``b`` (full turns included): (q, IK label, piece).

    Raises:
        PlanningError: The point has none (the message gives its b intervals).
    """
    period = _turn_period(arm)
    ranges = _pose_constant_range(arm, pt)
    turns = sorted({k for lo, hi in ranges
                    for k in range(math.ceil((b - hi - B_TOL) / period), math.floor((b - lo + B_TOL) / period) + 1)})
    out = []
    for k in turns:
        try:
            sols = _ik_on_plane(arm, pt, b - k * period)
        except PlanningError:
            continue
        for s in sols:
            q = s.q + TWO_PI * k
            idx = int(pieces.of_configurations(q))
            if idx >= 0:
                out.append((q, s.label, idx))
    if not out:
        raise PlanningError(
            f"b = {b:.6g} rad is outside the pose-constant range of point {_pt(pt)}, even after full turns of "
            f"{period:.4f} rad; b in {format_intervals(ranges)} rad would work", point=pt, b=b, b_ranges=ranges
        )
    return out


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
                        a = piece.alpha1_at(min(i_in, i_out), edge)
                        q1.append(piece.at_scalar(a)[0][0])
                out.append((min(q1), max(q1)))
    return merge_intervals(out)


def _connected_b(connected: list[Connection]) -> list[tuple[float, float]]:
    return merge_intervals([(c.lo, c.hi) for c in connected])


def _subtract(a: list[tuple[float, float]], b: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Return the union of intervals ``a`` minus that of ``b`` (parts of zero width dropped)."""
    out = []
    for lo, hi in a:
        cur = lo
        for blo, bhi in b:
            if bhi <= cur or blo >= hi:
                continue
            if blo > cur:
                out.append((cur, blo))
            cur = max(cur, bhi)
        if cur < hi:
            out.append((cur, hi))
    return [(lo, hi) for lo, hi in out if hi - lo > 1e-12]


def _separation(pieces: PlanePieces, s: set[int], g: set[int]) -> str:
    """Return the bands between the start's pieces ``s`` and the goal's ``g``, in words."""
    names = sorted({pieces.separation(i, j) for i in s for j in g if i != j})
    return " or ".join(names) if names else "nothing"


def _separation_text(pieces: PlanePieces, start_pieces: list[str], goal_pieces: list[str]) -> str:
    """Return "start in piece X, goal in piece Y, separated by ..." for the pieces met on the common planes."""
    index = {p.label: p.index for p in pieces}
    where = _separation(pieces, {index[x] for x in start_pieces}, {index[x] for x in goal_pieces})
    return f"start in piece {', '.join(start_pieces)}, goal in piece {', '.join(goal_pieces)}, separated by {where}"


def _pt(p: tuple[float, float]) -> str:
    return f"({p[0]:.4g}, {p[1]:.4g}) m"
