"""Which planes hold two points, and which configurations to start and end in (paper Section IV, Fig. 3).

A motion is reactionless when its pose constant ``b = lambda . q`` (Eq. 14) stays fixed, so start and goal
must lie on one plane. :func:`reach` answers on which planes ``b`` [rad] two points can both be reached and
from which initial ``q1`` [rad] (Fig. 3); :func:`choose_plane` picks one plane; :func:`endpoints` picks the
configurations at both points on it.

The paper's example, computed with :data:`~zrm_pin.limits.DEFAULT_LIMITS`: A = (0.50, 0.50) has b in about
[1.748, 2.887] rad, B = (0.55, 0.90) in about [2.301, 2.648] rad; both contain b = 2.4. The configurations of
A on the shared planes have ``q1`` in about [1.594, 1.910] rad (``reach(arm, A, B)``), which is the paper's
"reachable if the initial angle q1 is between 1.6 and 1.9 rad"; the configurations of B on them have ``q1`` in
about [1.397, 1.747] rad (``reach(arm, B, A)``). A full turn of the arm shifts ``b`` by
``2 pi (1 + lambda2 + lambda3)``, so "the b intervals of a point" are those of the angle representation of
:mod:`zrm_pin.planning.kinematics`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from .._checks import finite
from .._checks import point as as_point
from ..errors import PlanningError
from .ik import ik_on_plane
from .intervals import format_intervals, intersect_intervals, merge_intervals
from .selfmotion import SelfMotionPiece, pose_constant_range, self_motion

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["Endpoints", "ReachResult", "choose_plane", "endpoints", "reach"]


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


def reach(arm: Arm, start: ArrayLike, goal: ArrayLike, n: int = 2001) -> ReachResult:
    """Return the reactionless reachability of ``goal`` from ``start`` (the content of Fig. 3).

    Raises:
        PlanningError: A point is not finite or not reachable at all.
    """
    ps, pg = as_point(start), as_point(goal)
    pieces_s = self_motion(arm, ps, n)
    pieces_g = self_motion(arm, pg, n)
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


def choose_plane(arm: Arm, start: ArrayLike, goal: ArrayLike) -> tuple[float, str]:
    """Return a feasible pose constant b [rad] for start and goal, and a one-line reason.

    The choice is the middle of the widest interval of b common to both points.

    Raises:
        PlanningError: No plane holds both points (the message gives both b sets).
    """
    ps, pg = as_point(start), as_point(goal)
    b_s, b_g = pose_constant_range(arm, ps), pose_constant_range(arm, pg)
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

    def __iter__(self) -> Iterator[NDArray[np.float64]]:
        """Yield ``q_start`` then ``q_goal``."""
        yield self.q_start
        yield self.q_goal


def endpoints(arm: Arm, start: ArrayLike, goal: ArrayLike, b: float, n_check: int = 401) -> Endpoints:
    """Return the start and goal configurations on the plane ``b``.

    Among all IK pairs (every branch of start and goal), those whose straight
    joint line stays inside the limits (checked at ``n_check`` points) are
    preferred; among them, and otherwise among all pairs, the pair with the
    smallest joint distance wins. A straight joint line between two points of
    the plane stays on the plane, so it is reactionless (the paper's case 3).

    Raises:
        PlanningError: A point has no configuration on the plane ``b``.
    """
    bt = finite(b, "b")
    limits = arm.limits
    sols_s = ik_on_plane(arm, start, bt)
    sols_g = ik_on_plane(arm, goal, bt)
    s = np.linspace(0.0, 1.0, int(n_check))[:, None]
    best = None
    for a in sols_s:
        for g in sols_g:
            line_ok = bool(np.all(limits.admits(a.q + s * (g.q - a.q))))
            key = (not line_ok, float(np.linalg.norm(g.q - a.q)))
            if best is None or key < best[0]:
                best = (key, a, g, line_ok)
    assert best is not None  # ik_on_plane returns at least one solution or raises
    _, a, g, ok = best
    return Endpoints(a.q.copy(), g.q.copy(), a.label, g.label, ok)
