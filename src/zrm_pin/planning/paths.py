"""Geometric joint paths ``q(s)``, ``s`` in ``[0, 1]``, for the timing laws (paper Section IV).

A :class:`JointPath` evaluates ``q(s)``, ``dq/ds`` and ``d2q/ds2`` [rad] (vectorized over ``s``) and follows
toppra's geometric-path protocol (``path(s, order)``, ``dof``, ``path_interval``), which
:mod:`zrm_pin.timing` uses. On the reactionless plane ``lambda . q = b`` (Eq. 14):

* :class:`LinePath`: the straight joint line, the paper's case 3 (on the plane when both ends are);
* :func:`via_spline` (:class:`SplinePath`): a cubic spline through via configurations, exactly on their plane;
* :func:`cartesian_line` (:class:`CartesianLinePath`): a straight end-effector line tracked on the plane by
  IK continuation (:func:`zrm_pin.planning.ik.newton_on_plane`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from .._checks import MAX_SAMPLES, choice, configuration, configurations, count, finite, has_shape, reals, shown
from .._checks import point as as_point
from ..arm import an_arm
from ..errors import PlanningError
from ..limits import DEFAULT_LIMITS, Limits, a_limits
from .ik import _newton
from .kinematics import _augmented_jacobian, _forward_kinematics, _jacobian_drift, _pose_constant

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["MAX_KNOTS", "SPLINE_ENDS", "CartesianLinePath", "JointPath", "LinePath", "SplinePath", "cartesian_line",
           "via_spline"]

#: Most continuation knots of :func:`cartesian_line` (a few Newton solves each: about 1 s at this bound).
MAX_KNOTS = 10_000

#: The end conditions :func:`via_spline` takes (those of :class:`scipy.interpolate.CubicSpline` that need no data).
SPLINE_ENDS = ("natural", "clamped", "not-a-knot")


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
        """Raise PlanningError at the first of ``n`` samples that leaves the limits.

        ``n`` is 2 to :data:`~zrm_pin._checks.MAX_SAMPLES`.
        """
        limits = a_limits(limits)
        s = np.linspace(0.0, 1.0, count(n, "n", 2, PlanningError, maximum=MAX_SAMPLES, what="samples"))
        q = self.q(s)
        bad = np.nonzero(~np.asarray(limits.admits(q)))[0]
        if bad.size:
            i = int(bad[0])
            raise PlanningError(
                f"the path leaves the limits at s = {s[i]:.4f}: {limits.violation(q[i])}; "
                "add via points or choose other endpoints", s=s[i], q=q[i], breach=limits.breach(q[i])
            )

    @staticmethod
    def _s(s: ArrayLike) -> NDArray[np.float64]:
        sa = reals(s, "path parameter s", unit="-", fix="give s in [0, 1]")
        if sa.size and not (sa.min() >= -1e-12 and sa.max() <= 1 + 1e-12):
            raise PlanningError(f"path parameter s runs from {shown(sa.min())} to {shown(sa.max())}; give s in [0, 1]")
        return np.minimum(np.maximum(sa, 0.0), 1.0)

    @staticmethod
    def _order(order: int) -> int:
        return count(order, "derivative order", 0, PlanningError, maximum=3)


class LinePath(JointPath):
    """The straight joint line ``q(s) = q_start + s (q_goal - q_start)``."""

    def __init__(self, q_start: ArrayLike, q_goal: ArrayLike) -> None:
        self.q_start = configuration(q_start, "q_start")
        self.q_goal = configuration(q_goal, "q_goal")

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


def via_spline(arm: Arm, qs: ArrayLike, bc_type: str = "natural", tol: float = 1e-9) -> SplinePath:
    """Return a smooth spline through via configurations that stays exactly on their plane.

    Args:
        arm: The arm (for ``lambda``).
        qs: Via configurations, shape (m, 3), m >= 2, all on one plane [rad].
        bc_type: End conditions of :class:`scipy.interpolate.CubicSpline`
            (``"natural"``, ``"clamped"``, ``"not-a-knot"``).
        tol: Largest accepted spread of ``lambda . q`` over the via points [rad].

    Raises:
        PlanningError: Fewer than two (or more than :data:`~zrm_pin._checks.MAX_SAMPLES`) via points,
            repeated consecutive via points, non-finite values, via points on different planes, a bad ``tol``.
        ChoiceError: ``bc_type`` is not one of :data:`SPLINE_ENDS`.
    """
    an_arm(arm, "via_spline")
    q = reals(qs, "via points", fix="give finite angles [rad], an (m, 3) array")
    if q.ndim != 2 or q.shape[1] != 3 or not 2 <= q.shape[0] <= MAX_SAMPLES:
        raise PlanningError(f"via points {has_shape(q.shape)}; give an (m, 3) array with m from 2 to {MAX_SAMPLES} "
                            "[rad]")
    choice(bc_type, "bc_type", SPLINE_ENDS)
    spread = finite(tol, "tol")
    if not spread >= 0:
        raise PlanningError(f"tol = {shown(tol)} rad is negative; give a tolerance >= 0 [rad]")
    lam = arm.lam
    bs = q @ lam
    if np.ptp(bs) > spread:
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

    def __init__(self, arm: Arm, b: float, p0: NDArray[np.float64], p1: NDArray[np.float64],
                 s_knots: NDArray[np.float64], q_knots: NDArray[np.float64]) -> None:
        self.arm = arm
        self.b = float(b)
        self.p0, self.p1 = p0, p1
        self.s_knots, self.q_knots = s_knots, q_knots

    def _solve(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        flat = s.ravel()
        q0 = np.stack([np.interp(flat, self.s_knots, self.q_knots[:, i]) for i in range(3)], axis=-1)
        d = self.p1 - self.p0
        q = np.array([_newton(self.arm, qk, (float(self.p0[0] + sk * d[0]), float(self.p0[1] + sk * d[1])),
                                      self.b, max_iter=20)[0] for qk, sk in zip(q0, flat.tolist(), strict=True)])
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
        A = _augmented_jacobian(self.arm, q)
        rhs = np.broadcast_to(np.concatenate([self.p1 - self.p0, [0.0]]), q.shape)
        dq = np.linalg.solve(A, rhs[..., None])[..., 0]
        if order == 1:
            return dq
        qd = configurations(dq, "qd")  # dq/ds grows without bound near a fold: checked as jacobian_drift does
        h = np.concatenate([_jacobian_drift(self.arm, q, qd), np.zeros(q.shape[:-1] + (1,))], axis=-1)
        return np.asarray(np.linalg.solve(A, -h[..., None])[..., 0], dtype=np.float64)


def cartesian_line(arm: Arm, start_q: ArrayLike, goal_point: ArrayLike, n: int = 101) -> CartesianLinePath:
    """Return the path that moves the end effector on a straight line while staying on the plane.

    The plane is that of ``start_q`` (``b = lambda . start_q``). IK on the plane
    is continued from ``start_q`` over ``n`` knots (2 to :data:`MAX_KNOTS`, with step halving).

    Raises:
        PlanningError: A bad input, the start is outside the limits, or the line leaves the
            reactionless workspace of the plane (the augmented Jacobian turns
            singular, a fold of the self-motion) or hits a limit; the message
            gives the parameter s and the point where it happens.
    """
    an_arm(arm, "cartesian_line")
    return _cartesian_line(arm, start_q, goal_point, n)


def _cartesian_line(arm: Arm, start_q: ArrayLike, goal_point: ArrayLike, n: int = 101) -> CartesianLinePath:
    """:func:`cartesian_line` of an Arm (the other inputs are checked here)."""
    q0 = configuration(start_q, "start_q")
    p1 = np.asarray(as_point(goal_point, "goal_point"))
    limits = arm.limits
    n = count(n, "n", 2, PlanningError, maximum=MAX_KNOTS, what="knots")
    why = limits.violation(q0)
    if why:
        raise PlanningError(f"start_q is outside the limits ({why}); give an admissible start configuration",
                            q=q0, breach=limits.breach(q0))
    b = float(_pose_constant(arm, q0))
    p0 = _forward_kinematics(arm, q0)
    d = p1 - p0

    s_knots = np.linspace(0.0, 1.0, n)
    qs = [q0]
    q, s = q0.copy(), 0.0
    for s_next in s_knots[1:]:
        while s < s_next - 1e-15:
            ds = s_next - s
            while True:
                A = _augmented_jacobian(arm, q)
                cond = np.linalg.cond(A)
                if not np.isfinite(cond) or cond > 1e8:
                    raise _leaves(p0, d, s, b, "the reactionless workspace boundary (augmented Jacobian singular)")
                pred = q + ds * np.linalg.solve(A, np.concatenate([d, [0.0]]))
                target = p0 + (s + ds) * d
                qn, residual = _newton(arm, pred, (float(target[0]), float(target[1])), b, max_iter=12)
                if residual < 1e-13 and np.max(np.abs(qn - pred)) < 0.05 and np.max(np.abs(qn - q)) < 0.2:
                    break
                ds *= 0.5
                if ds < 1e-7:
                    raise _leaves(p0, d, s, b, "the reactionless workspace boundary (IK continuation fails)")
            why = limits.violation(qn)
            if why:
                raise _leaves(p0, d, s + ds, b, f"a joint limit ({why})", q=qn, breach=limits.breach(qn))
            q, s = qn, s + ds
        qs.append(q.copy())
    return CartesianLinePath(arm, b, p0, p1, s_knots, np.array(qs))




def _leaves(p0: NDArray[np.float64], d: NDArray[np.float64], s: float, b: float, what: str,
            **data: Any) -> PlanningError:
    p = p0 + s * d
    return PlanningError(
        f"the straight line from ({p0[0]:.4f}, {p0[1]:.4f}) to ({p0[0] + d[0]:.4f}, {p0[1] + d[1]:.4f}) m "
        f"on b = {b:.4f} rad reaches {what} at s = {s:.4f}, point ({p[0]:.4f}, {p[1]:.4f}) m; "
        "stop before it, add via points, or choose another plane", s=s, point=p, b=b, **data
    )
