"""Inverse kinematics on a reactionless plane, and the one Newton solver on the plane (paper Section IV).

:func:`ik_on_plane` returns every admissible configuration (:class:`IKSolution`) on a plane
``lambda . q = b`` [rad] (Eq. 14) that puts the end effector at a point (Eq. 16) [m]. It brackets the roots
of ``b - b_target`` along the point's self-motion (:mod:`zrm_pin.planning.selfmotion`, Brent) and polishes
them with :func:`newton_on_plane`, Newton's method on the 3 x 3 system ``(FK(q) - point, lambda . q - b)``,
to residuals below 1e-12. :func:`newton_on_plane` is also what tracks a Cartesian line on a plane
(:mod:`zrm_pin.planning.paths`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import configuration, count, finite
from .._checks import point as as_point
from ..arm import an_arm
from ..errors import PlanningError
from ..limits import TWO_PI, relative_angles
from ..model.chain import chain_tip
from .intervals import format_intervals, merge_intervals
from .selfmotion import _self_motion

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["MAX_NEWTON", "IKSolution", "ik_on_plane", "newton_on_plane"]

#: Most Newton steps :func:`newton_on_plane` takes (it converges in about five from a close start).
MAX_NEWTON = 100


@dataclass(frozen=True, eq=False)
class IKSolution:
    """One configuration on a plane that puts the end effector at a point.

    Attributes:
        q: Configuration [q1, q2, q3] [rad] in the representation of :mod:`zrm_pin.planning.kinematics`.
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


def ik_on_plane(arm: Arm, point: ArrayLike, b: float, n: int = 2001) -> list[IKSolution]:
    """Return every admissible configuration with ``FK(q) = point`` and ``lambda . q = b``.

    Roots are bracketed along the self-motion curve (``n`` alpha1 samples, with the extrema of b between
    samples among them), found with Brent's method (:meth:`~zrm_pin.planning.selfmotion.SelfMotionPiece.alpha1_at`)
    and polished by Newton's method on the 3 x 3 system ``(FK(q) - point, lambda . q - b)``: residuals are
    below 1e-12, and every solution lies inside the limits (slack >= -1e-9 rad) and in the representation of
    :mod:`zrm_pin.planning.kinematics`. Solutions are sorted by branch (``"elbow+"`` first), then by alpha1;
    a pose found from both branches (where they meet, at a turning point) is given once.

    Args:
        arm: The arm (its parameters and joint limits).
        point: ``(x, y)`` [m].
        b: Pose constant [rad].
        n: Number of alpha1 grid samples (50 to :data:`~zrm_pin._checks.MAX_SAMPLES`).

    Raises:
        PlanningError: Non-finite input, an unreachable point, or ``b`` outside
            the point's b intervals (the message lists them).
    """
    an_arm(arm, "ik_on_plane")
    return _ik_on_plane(arm, point, b, n)


def _ik_on_plane(arm: Arm, point: ArrayLike, b: float, n: int = 2001) -> list[IKSolution]:
    """:func:`ik_on_plane` of an Arm (the other inputs are checked here)."""
    pt = as_point(point)
    bt = finite(b, "b")
    limits = arm.limits
    pieces = _self_motion(arm, pt, n)
    sols: list[tuple[str, float, NDArray[np.float64]]] = []
    for piece in pieces:
        f = piece.b - bt
        # a root between samples k and k + 1 (or at sample k): the extrema of b are samples, so none is missed
        idx = np.nonzero((f[:-1] == 0) | (np.sign(f[:-1]) * np.sign(f[1:]) < 0))[0].tolist()
        if f[-1] == 0:
            idx.append(len(f) - 1)
        for k in idx:
            a1s = float(piece.alpha1[k]) if f[k] == 0 else piece.alpha1_at(k, bt)
            sols.append((piece.branch, a1s, np.array(piece.at_scalar(a1s)[0])))
        # a plane beyond an extremum by rounding only (no sign change): the nearest sample, for Newton
        lo, hi = piece.b_range
        if not idx and min(abs(lo - bt), abs(hi - bt)) <= 1e-14 * max(1.0, abs(bt)):
            k = int(np.argmin(np.abs(f)))
            sols.append((piece.branch, float(piece.alpha1[k]), piece.q[k]))
    out: list[IKSolution] = []
    kept: list[NDArray[np.float64]] = []
    for branch in ("elbow+", "elbow-"):
        mine = sorted((s for s in sols if s[0] == branch), key=lambda s: s[1])
        found: list[NDArray[np.float64]] = []
        for _, _, q0 in mine:
            polished, residual = _newton(arm, q0, pt, bt)
            if not residual < 1e-12 or any(np.max(np.abs(polished - k)) < 1e-9 for k in kept):
                continue
            inside = float(limits.slack_relative(*relative_angles(polished))) >= -1e-9
            if not inside or not _in_representation(polished):
                continue
            kept.append(polished)
            found.append(polished)
        for i, q in enumerate(found):
            a1, a2 = relative_angles(q)
            out.append(IKSolution(q=q, branch=branch, index=i, alpha1=float(a1), alpha2=float(a2)))
    if not out:
        ranges = merge_intervals([p.b_range for p in pieces])
        raise PlanningError(
            f"b = {bt:.6g} rad is outside the pose-constant range of point ({pt[0]:.4g}, {pt[1]:.4g}) m; "
            f"b in {format_intervals(ranges)} rad would work", point=pt, b=bt, b_ranges=ranges
        )
    return out


def newton_on_plane(
    arm: Arm, q0: ArrayLike, point: ArrayLike, b: float, max_iter: int = 8
) -> tuple[NDArray[np.float64], float]:
    """Solve ``FK(q) = point``, ``lambda . q = b`` by Newton's method from ``q0`` [rad].

    Stops when the residual is below 1e-15, the step below 1e-16 rad, the Jacobian is singular or after
    ``max_iter`` steps (1 to :data:`MAX_NEWTON`).

    Returns:
        The iterate ``q`` [rad] with the smallest residual ``max |F|`` [m or rad], and that residual; the
        caller decides whether it is converged.

    Raises:
        PlanningError: ``arm`` is not an Arm, ``q0``, ``point`` or ``b`` is not finite, or a bad ``max_iter``.
    """
    an_arm(arm, "newton_on_plane")
    return _newton(arm, configuration(q0, "q0"), as_point(point), finite(b, "b"),
                   count(max_iter, "max_iter", 1, PlanningError, maximum=MAX_NEWTON, what="steps"))


def _newton(
    arm: Arm, q0: ArrayLike, point: tuple[float, float], b: float, max_iter: int = 8
) -> tuple[NDArray[np.float64], float]:
    """:func:`newton_on_plane` without the checks, written with math, not numpy (the numpy forms cost 10x more)."""
    lengths = arm.scalars[:3]
    l1, l5, l9 = lengths
    lam_row = list(arm.scalars[3:])
    q = [float(v) for v in np.asarray(q0, dtype=float)]

    def residual(q: list[float]) -> tuple[float, tuple[float, ...], tuple[float, ...]]:
        c = (math.cos(q[0]), math.cos(q[1]), math.cos(q[2]))
        s = (math.sin(q[0]), math.sin(q[1]), math.sin(q[2]))
        x, y = chain_tip(lengths, c, s)
        F = (x - point[0], y - point[1], q[0] * lam_row[0] + q[1] * lam_row[1] + q[2] * lam_row[2] - b)
        return max(abs(F[0]), abs(F[1]), abs(F[2])), F, c + s

    r, F, cs = residual(q)
    best = (r, q)
    for _ in range(max_iter):
        if not r >= 1e-15:  # converged (or NaN: nothing to improve)
            break
        c, s = cs[:3], cs[3:]
        A = np.array([[-l1 * s[0], l5 * s[1], l9 * s[2]], [l1 * c[0], -l5 * c[1], -l9 * c[2]], lam_row])
        try:
            dq = np.linalg.solve(A, [-F[0], -F[1], -F[2]]).tolist()
        except np.linalg.LinAlgError:
            break
        q = [q[0] + dq[0], q[1] + dq[1], q[2] + dq[2]]
        r, F, cs = residual(q)
        if r < best[0]:
            best = (r, q)
        if max(abs(dq[0]), abs(dq[1]), abs(dq[2])) < 1e-16:
            break
    return np.array(best[1]), best[0]


def _in_representation(q: NDArray[np.float64], tol: float = 1e-9) -> bool:
    """Return whether q1 is in (-pi, pi] and both raw relative angles are in [0, 2 pi)."""
    a1, a2 = (float(v) for v in relative_angles(q))
    return (-math.pi - tol < q[0] <= math.pi + tol and -tol <= a1 < TWO_PI + tol
            and -tol <= a2 < TWO_PI + tol)
