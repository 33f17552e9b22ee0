"""Reaction null-space planning: a tip path tracked with zero angular momentum about the base axis.

With the base fixed and no gravity, the moment on the base is ``-dL/dt`` with the arm's angular momentum
about the motor axis ``L = k(q) . qd`` (:meth:`zrm_pin.model.robot.Robot.momentum_row`, from Pinocchio,
payload and rotors included). Joint rates in the null space of ``k(q)^T`` put no moment on the base whatever
the mass matrix (Nenchev's reaction null space). For a tip line ``x(s) = x0 + s (x1 - x0)`` the joint path
solves ``[J(q); k(q)^T] dq/ds = [dx/ds + gain (x(s) - FK(q)); 0]`` (:func:`rns_cartesian_line`, RK4 with a
small feedback on the tip error). On a decoupled design ``k`` is constant and the path is the plane's
Cartesian line (:func:`zrm_pin.planning.paths.cartesian_line`); otherwise it leaves every plane.

:class:`RnsCartesianPath` gives ``dq/ds`` from the ODE itself and ``d2q/ds2`` as its derivative along the
flow, so ``k^T q' = 0`` and ``d/ds (k^T q') = 0`` hold to rounding at every ``s``: any time scaling
(quintic, TOPPRA) keeps ``L = 0`` and the base moment at rounding level.

On a floating base (an arm with ``arm.base``, :mod:`zrm_pin.model.floating`) the base is not held: with zero
total momentum it moves at ``v_b = -M_bb^-1 M_bm qd``, and the base stays still in attitude when its rate
``omega = r(q) . qd`` is zero. The attitude row ``r`` (:meth:`~zrm_pin.model.floating.FloatingRobot.attitude_row`)
then replaces ``k``, and the tip rows are the tip's inertial velocity with the base moving as the momentum makes
it (Umetani and Yoshida's generalized Jacobian): the base may still translate (the system CM stays put while the
arm's CM moves in the base frame), which moves the tip, so the path tracks the straight line in the inertial
frame, ``FK(q) + c(q0) - c(q)`` at zero attitude (``c``: the system CM in the base frame). ``d2q/ds2`` takes the
convective terms from the floating model (the base rows of its equations of motion, Pinocchio). For the
decoupled design with the base CM anywhere, ``r`` is ``k`` times a constant and ``c`` is constant, so the path is
the fixed base's; :attr:`RnsCartesianPath.row` says which row a path used.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicHermiteSpline

from .._checks import configuration, configurations, count, finite
from .._checks import point as as_point
from .._integrate import rk4_step
from ..arm import an_arm
from ..errors import PlanningError
from .kinematics import _forward_kinematics, _jacobian, _jacobian_drift
from .paths import JointPath

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["DEFAULT_GAIN", "MAX_STEPS", "RANK_TOLERANCE", "ROWS", "START_TOLERANCE", "RnsCartesianPath",
           "rns_cartesian_line", "rns_jacobian", "rns_rank", "rns_row"]

#: Smallest singular value of the scaled ``[J / l; k^T / |k|]`` (``l = l1 + l5 + l9``) below which the tip
#: line cannot be both tracked and reactionless [-].
RANK_TOLERANCE = 1e-3

#: Largest distance [m] between the start configuration's tip and the start point.
START_TOLERANCE = 1e-9

#: Feedback gain on the tip error [1/unit s] (as :func:`zrm_pin.cases.cartesian_min_norm_path`'s).
DEFAULT_GAIN = 50.0

#: Most RK4 steps of :func:`rns_cartesian_line`.
MAX_STEPS = 20_000


#: The row a reaction null-space path keeps zero: the fixed base's angular momentum, or a floating base's attitude rate.
ROWS = ("momentum", "attitude")


def rns_row(arm: Arm) -> str:
    """Return the row :func:`rns_cartesian_line` uses on this arm: ``"momentum"`` (``k(q)``, a fixed base) or
    ``"attitude"`` (``r(q)``, a floating base)."""
    return _rns_row(an_arm(arm, "rns_row"))


def _rns_row(arm: Arm) -> str:
    """:func:`rns_row` of an Arm."""
    return "momentum" if arm.base is None else "attitude"


def rns_jacobian(arm: Arm, q: ArrayLike) -> NDArray[np.float64]:
    """Return ``[J(q); k(q)^T]``, the tip Jacobian [m/rad] over the momentum row [kg m^2], shape (3, 3).

    On a floating base, ``[J*(q); r(q)^T]``: the generalized Jacobian [m/rad] over the attitude row [-].
    """
    qa = configuration(q, "q")
    return _task(an_arm(arm, "rns_jacobian"), qa)[1]


def _task(arm: Arm, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the tip the path tracks [m] (without its constant shift) and ``[tip rows; row]`` (3, 3) at ``q``.

    ``q`` may be an RK4 stage that has run away: it is checked here (finite, within bounds).
    """
    qa = configurations(q)
    if arm.base is None:
        return _forward_kinematics(arm, qa), np.vstack([_jacobian(arm, qa), arm.robot.momentum_row(q)])
    fl = arm.floating_robot
    return (_forward_kinematics(arm, qa) - fl.center_of_mass(q),
            np.vstack([fl.generalized_jacobian(q), fl.attitude_row(q)]))


def rns_rank(arm: Arm, q: ArrayLike) -> float:
    """Return the smallest singular value of ``[J / l; k^T / |k|]`` at ``q`` [-] (``l = l1 + l5 + l9``).

    Zero where the tip cannot move in every direction without angular momentum; compared to
    :data:`RANK_TOLERANCE`.
    """
    an_arm(arm, "rns_rank")
    return _sigma(arm, _task(arm, configuration(q, "q"))[1])


def _sigma(arm: Arm, A: NDArray[np.float64]) -> float:
    scale = float(arm.l1 + arm.l5 + arm.l9)
    B = np.vstack([A[:2] / scale, A[2:] / np.linalg.norm(A[2])])
    return float(np.linalg.svd(B, compute_uv=False)[-1])


class RnsCartesianPath(JointPath):
    """A tip line tracked with zero angular momentum about the base axis (see the module notes).

    ``q(s)``: the cubic Hermite spline through the RK4 knots and their rates; ``dq/ds``: the ODE's rate at
    ``q(s)``; ``d2q/ds2``: its derivative along the flow (the momentum's convective term from Pinocchio).

    Attributes:
        arm: The arm.
        p0, p1: Start and goal points [m].
        gain: Feedback gain on the tip error.
        s_knots: RK4 knots in s, (n,); q_knots their configurations [rad], (n, 3).
        sigma_min: Smallest scaled singular value of ``[J; k^T]`` met along the path [-].
        row: The row kept zero: ``"momentum"`` (fixed base) or ``"attitude"`` (floating base, see the module notes).
        shift: The constant added to the tracked tip [m] (``c(q0)`` on a floating base, zero on a fixed one).
    """

    def __init__(self, arm: Arm, p0: NDArray[np.float64], p1: NDArray[np.float64], gain: float,
                 s_knots: NDArray[np.float64], q_knots: NDArray[np.float64], sigma_min: float,
                 shift: NDArray[np.float64] | None = None) -> None:
        self.arm = arm
        self.p0, self.p1, self.gain = p0, p1, gain
        self.s_knots, self.q_knots = s_knots, q_knots
        self.sigma_min = sigma_min
        self.row = _rns_row(arm)
        self.shift = np.zeros(2) if shift is None else shift
        rates = np.array([_rate(arm, q, float(s), p0, p1 - p0, gain, self.shift)[0]
                          for q, s in zip(q_knots, s_knots, strict=True)])
        self._spline = CubicHermiteSpline(s_knots, q_knots, rates, axis=0)

    def deriv(self, s: ArrayLike, order: int = 1) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` for order 0, 1 or 2 [rad]."""
        sa = self._s(s)
        order = self._order(order)
        if order == 3:
            raise PlanningError("derivative order 3 is not available on a reaction null-space path; give 0, 1 or 2")
        q = np.asarray(self._spline(sa), dtype=float)
        if order == 0:
            return q
        flat_q, flat_s = q.reshape(-1, 3), sa.ravel()
        d = self.p1 - self.p0
        out = np.empty_like(flat_q)
        for i, (qi, si) in enumerate(zip(flat_q, flat_s.tolist(), strict=True)):
            f, A = _rate(self.arm, qi, si, self.p0, d, self.gain, self.shift)
            out[i] = f if order == 1 else _flow_derivative(self.arm, qi, f, A, d, self.gain)
        return out.reshape(q.shape)


def rns_cartesian_line(arm: Arm, q_start: ArrayLike, goal: ArrayLike, start: ArrayLike | None = None,
                       n: int = 801, gain: float = DEFAULT_GAIN, rank_tol: float = RANK_TOLERANCE) -> RnsCartesianPath:
    """Return the reaction-free joint path whose tip follows the straight line to ``goal``.

    Integrates ``[J; k^T] dq/ds = [dx/ds + gain (x(s) - FK(q)); 0]`` by RK4 on ``n`` steps from ``q_start``; on a
    floating base ``[J*; r^T]`` and the inertial tip (see the module notes).

    Args:
        arm: The arm (kinematics, limits; the momentum row from its robot).
        q_start: Start configuration [rad].
        goal: Goal point (x, y) [m].
        start: Start point (x, y) [m]; ``q_start`` must reach it within :data:`START_TOLERANCE`. None: the
            tip of ``q_start``.
        n: RK4 steps, 2 to :data:`MAX_STEPS`.
        gain: Feedback gain on the tip error, >= 0.
        rank_tol: Smallest admitted scaled singular value of ``[J; k^T]`` [-] (:func:`rns_rank`).

    Raises:
        PlanningError: A bad input; ``q_start`` outside the limits or not reaching ``start``; the line
            meets a rank loss of ``[J; k^T]`` or a joint limit (the message names s and the tip point).
    """
    an_arm(arm, "rns_cartesian_line")
    return _rns_cartesian_line(arm, q_start, goal, start, n, gain, rank_tol)


def _rns_cartesian_line(arm: Arm, q_start: ArrayLike, goal: ArrayLike, start: ArrayLike | None = None,
                        n: int = 801, gain: float = DEFAULT_GAIN,
                        rank_tol: float = RANK_TOLERANCE) -> RnsCartesianPath:
    """:func:`rns_cartesian_line` of an Arm (the other inputs are checked here)."""
    q0 = configuration(q_start, "q_start")
    p1 = np.asarray(as_point(goal, "goal"), dtype=float)
    n = count(n, "n", 2, PlanningError, maximum=MAX_STEPS, what="RK4 steps")
    k_gain = finite(gain, "gain")
    tol = finite(rank_tol, "rank_tol")
    if k_gain < 0 or tol < 0:
        raise PlanningError("gain and rank_tol must be >= 0; give e.g. gain = 50 and rank_tol = 1e-3")
    why = arm.limits.violation(q0)
    if why:
        raise PlanningError(f"q_start is outside the limits ({why}); give an admissible start configuration",
                            q=q0, breach=arm.limits.breach(q0))
    tip = _forward_kinematics(arm, q0)
    if start is None:
        p0 = tip
    else:
        p0 = np.asarray(as_point(start, "start"), dtype=float)
        miss = float(np.hypot(*(tip - p0)))
        if miss > START_TOLERANCE:
            raise PlanningError(
                f"the start configuration ({q0[0]:.4f}, {q0[1]:.4f}, {q0[2]:.4f}) rad reaches ({tip[0]:.4f}, "
                f"{tip[1]:.4f}) m, {miss:.3g} m from the start point ({p0[0]:.4f}, {p0[1]:.4f}) m; give a "
                "configuration that reaches the start (ik_on_plane, or none to use the plane's)", q=q0, point=p0)
    shift = np.zeros(2) if arm.base is None else arm.floating_robot.center_of_mass(q0)
    d = p1 - p0
    if not np.hypot(*d) > 0:
        raise PlanningError("the start and goal points coincide; give a goal away from the start")
    s = np.linspace(0.0, 1.0, n)
    h = float(s[1] - s[0])
    qs = np.zeros((n, 3))
    qs[0] = q0
    worst = np.inf
    sk = 0.0  # the start of the step being taken (where a rank loss is reported)

    def rate(q: NDArray[np.float64], si: float) -> NDArray[np.float64]:
        nonlocal worst
        f, A = _rate(arm, q, si, p0, d, k_gain, shift)
        sigma = _sigma(arm, A)
        worst = min(worst, sigma)
        if not sigma >= tol:
            raise _where(p0, d, sk, f"a rank loss of [J; k^T] (smallest scaled singular value {sigma:.2g} "
                         f"< {tol:.2g}): the tip cannot follow the line there without reaction",
                         limit="rank_tol", value=sigma, lower=tol)
        return f

    for k in range(n - 1):
        sk = float(s[k])
        qs[k + 1] = rk4_step(rate, qs[k], sk, h)
        why = arm.limits.violation(qs[k + 1])
        if why:
            raise _where(p0, d, float(s[k + 1]), f"a joint limit ({why})", q=qs[k + 1],
                         breach=arm.limits.breach(qs[k + 1]))
    return RnsCartesianPath(arm, p0, p1, k_gain, s, qs, float(worst), shift)


def _rate(arm: Arm, q: NDArray[np.float64], s: float, p0: NDArray[np.float64], d: NDArray[np.float64],
          gain: float, shift: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the ODE's ``dq/ds`` [rad] and ``[J; k^T]`` (floating: ``[J*; r^T]``) at ``(q, s)``."""
    tip, A = _task(arm, q)
    err = p0 + s * d - (tip + shift)
    with np.errstate(all="ignore"):
        f = np.linalg.lstsq(A, np.concatenate([d + gain * err, [0.0]]), rcond=None)[0]
    return f, A


def _flow_derivative(arm: Arm, q: NDArray[np.float64], f: NDArray[np.float64], A: NDArray[np.float64],
                     d: NDArray[np.float64], gain: float) -> NDArray[np.float64]:
    """Return ``d2q/ds2`` along the ODE's flow at ``q`` with rate ``f`` [rad].

    Differentiates ``A(q) f = r(q, s)``: ``A f' = dr/ds - (dA/ds) f``, with the tip rows' ``(dJ/ds) f``
    (:func:`~zrm_pin.planning.kinematics.jacobian_drift`) and the momentum row's ``(dk/ds) . f``, the convective
    rate of the angular momentum, from Pinocchio (:meth:`~zrm_pin.model.robot.Robot.momentum_row_drift`).
    """
    if arm.base is not None:
        tip_conv, att_conv = arm.floating_robot.convective(q, f)
        rhs = np.concatenate([gain * (d - A[:2] @ f) - tip_conv, [-att_conv]])
        return np.asarray(np.linalg.lstsq(A, rhs, rcond=None)[0], dtype=np.float64)
    drift = _jacobian_drift(arm, configurations(q), configurations(f, "qd"))
    rhs = np.concatenate([gain * (d - A[:2] @ f) - drift, [-arm.robot.momentum_row_drift(q, f)]])
    return np.asarray(np.linalg.lstsq(A, rhs, rcond=None)[0], dtype=np.float64)


def _where(p0: NDArray[np.float64], d: NDArray[np.float64], s: float, what: str, **data: Any) -> PlanningError:
    p = p0 + s * d
    return PlanningError(
        f"the reaction-free straight line from ({p0[0]:.4f}, {p0[1]:.4f}) to ({p0[0] + d[0]:.4f}, "
        f"{p0[1] + d[1]:.4f}) m reaches {what} at s = {s:.4f}, tip point ({p[0]:.4f}, {p[1]:.4f}) m; "
        "stop before it or choose another start configuration", s=s, point=p, **data)
