"""Reaction null-space planning: a tip path tracked with zero angular momentum about the base axis.

With the base fixed and no gravity, the moment on the base is ``-dL/dt`` with the arm's angular momentum
about the motor axis ``L = k(q) . qd`` (:meth:`zrm_pin.model.robot.Robot.momentum_row`, from Pinocchio,
payload and rotors included). Joint rates in the null space of ``k(q)^T`` put no moment on the base whatever
the mass matrix (Nenchev's reaction null space). For a tip line ``x(s) = x0 + s (x1 - x0)`` the joint path
solves ``[J(q); k(q)^T] dq/ds = [dx/ds + gain (x(s) - FK(q)); 0]`` (:func:`rns_cartesian_line`, with a small
feedback on the tip error). On a decoupled design ``k`` is constant and the path is the plane's Cartesian line
(:func:`zrm_pin.planning.paths.cartesian_line`); otherwise it leaves every plane.

Accuracy. The path is integrated by DOP853 with error control (:data:`PATH_RTOL`), and ``q(s)`` is the
integrator's own dense output (of 7th order) between its steps, kept as one piecewise polynomial. The tip's
distance from the line obeys ``e' = -gain e`` exactly, so from a start on the line every gain gives the same path:
the gain only damps the integration's error, and a large one costs steps (the error of an explicit method grows
with it), hence the small :data:`DEFAULT_GAIN`. How close it is: the joint path against a fine integration of the
same line (``zrm bench``: ``details.rns_planning.path``, against DOP853 at the finest ``rtol``; the tests: against
4000 RK4 steps on Pinocchio's row, within 1e-11 rad), the tip's distance from the straight line (within 1e-11 m),
and the momentum ``k . dq/ds`` (rounding). The rank of ``[J; k^T]`` and the joint limits are checked on
:data:`CHECK_POINTS` points in ``s`` and at every step's end, a few steps at a time as the integration goes; a
problem is reported at the first of them where it happens.

On a fixed base ``k(q)`` is a first harmonic of the angle differences (the kinetic energy of rigid links in their
absolute angles; a payload turns with link 9, a rotor adds a constant): ``k = C^T [1, cos(q1 - q2), sin(q1 - q2),
cos(q1 - q3), sin(q1 - q3), cos(q2 - q3), sin(q2 - q3)]``. ``C`` is fitted once per robot to Pinocchio's row on a
grid of configurations and checked against it at others (:meth:`~zrm_pin.model.robot.Robot.momentum_harmonics`,
:mod:`zrm_pin.planning.rns_rates`); the path then evaluates
``k``, its rate and the integrator's steps without a Pinocchio call per point, and an arm whose row the fit does
not reproduce to rounding is evaluated through Pinocchio at every point.

:class:`RnsCartesianPath` gives ``dq/ds`` from the ODE itself and ``d2q/ds2`` as its derivative along the
flow, so ``k^T q' = 0`` and ``d/ds (k^T q') = 0`` hold to rounding at every ``s``: any time scaling
(quintic, TOPPRA) keeps ``L = 0`` and the base moment at rounding level. Both are vectorised over ``s``.

On a floating base (an arm with ``arm.base``, :mod:`zrm_pin.model.floating`) the base is not held: with zero
total momentum it moves at ``v_b = -M_bb^-1 M_bm qd``, and the base stays still in attitude when its rate
``omega = r(q) . qd`` is zero. The attitude row ``r`` (:meth:`~zrm_pin.model.floating.FloatingRobot.attitude_row`)
then replaces ``k``, and the tip rows are the tip's inertial velocity with the base moving as the momentum makes
it (Umetani and Yoshida's generalized Jacobian): the base may still translate (the system CM stays put while the
arm's CM moves in the base frame), which moves the tip, so the path tracks the straight line in the inertial
frame, ``FK(q) + c(q0) - c(q)`` at zero attitude (``c``: the system CM in the base frame). ``d2q/ds2`` takes the
convective terms from the floating model (the base rows of its equations of motion, Pinocchio), point by point.
For the decoupled design with the base CM anywhere, ``r`` is ``k`` times a constant and ``c`` is constant, so the
path is the fixed base's; :attr:`RnsCartesianPath.row` says which row a path used.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import configuration, finite
from .._checks import point as as_point
from ..arm import an_arm
from ..errors import PlanningError
from ..model.robot.momentum_harmonics import HARMONIC_TOLERANCE
from .kinematics import _forward_kinematics
from .paths import JointPath
from .rns_rates import Rates, rates_of, sigma, sigmas, task

if TYPE_CHECKING:
    from scipy.interpolate import PPoly

    from ..arm import Arm

__all__ = ["CHECK_POINTS", "DEFAULT_GAIN", "HARMONIC_TOLERANCE", "MAX_STEPS", "PATH_RTOL", "RANK_TOLERANCE", "ROWS",
           "RTOL_RANGE", "START_TOLERANCE", "RnsCartesianPath", "rns_cartesian_line", "rns_jacobian", "rns_rank",
           "rns_row"]

#: Smallest singular value of the scaled ``[J / l; k^T / |k|]`` (``l = l1 + l5 + l9``) below which the tip
#: line cannot be both tracked and reactionless [-].
RANK_TOLERANCE = 1e-3

#: Largest distance [m] between the start configuration's tip and the start point.
START_TOLERANCE = 1e-9

#: Feedback gain on the tip error [1/unit s]: small, since the path does not depend on it and a large one costs
#: steps (see the module notes).
DEFAULT_GAIN = 1.0

#: Relative error tolerance of the path's integration (DOP853; absolute: a hundredth of it, in rad).
PATH_RTOL = 1e-12

#: The range :func:`rns_cartesian_line` accepts for ``rtol`` (below it DOP853 stops at rounding).
RTOL_RANGE = (1e-13, 1e-3)

#: Most DOP853 steps of :func:`rns_cartesian_line` (a line that takes more is refused where it stopped).
MAX_STEPS = 20_000

#: Points evenly spaced in ``s`` (1/800 apart) where the rank of ``[J; k^T]`` and the joint limits are checked (with
#: every step's end); the path's knots.
CHECK_POINTS = 801

#: Steps of the integration between two checks of their points (and at its end).
_CHECK_EVERY = 8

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
    return task(an_arm(arm, "rns_jacobian"), qa)[1]


def rns_rank(arm: Arm, q: ArrayLike) -> float:
    """Return the smallest singular value of ``[J / l; k^T / |k|]`` at ``q`` [-] (``l = l1 + l5 + l9``).

    Zero where the tip cannot move in every direction without angular momentum; compared to
    :data:`RANK_TOLERANCE`.
    """
    an_arm(arm, "rns_rank")
    return sigma(arm, task(arm, configuration(q, "q"))[1])


class RnsCartesianPath(JointPath):
    """A tip line tracked with zero angular momentum about the base axis (see the module notes).

    ``q(s)``: the integrator's dense output; ``dq/ds``: the ODE's rate at ``q(s)``; ``d2q/ds2``: its derivative
    along the flow (the momentum's convective term from the row's harmonics, or from Pinocchio point by point).

    Attributes:
        arm: The arm.
        p0, p1: Start and goal points [m].
        gain: Feedback gain on the tip error.
        rtol: Relative error tolerance of the integration [-].
        s_knots: The :data:`CHECK_POINTS` in s, (n,), from 0 to 1; q_knots the path there [rad], (n, 3).
        s_steps: The ends of the integration's steps in s, from 0 to 1.
        sigma_min: Smallest scaled singular value of ``[J; k^T]`` met along the path (at its check points) [-].
        row: The row kept zero: ``"momentum"`` (fixed base) or ``"attitude"`` (floating base, see the module notes).
        shift: The constant added to the tracked tip [m] (``c(q0)`` on a floating base, zero on a fixed one).
    """

    def __init__(self, arm: Arm, p0: NDArray[np.float64], p1: NDArray[np.float64], gain: float, rtol: float,
                 solution: PPoly, q_knots: NDArray[np.float64], sigma_min: float, rates: Rates) -> None:
        self.arm = arm
        self.p0, self.p1, self.gain, self.rtol = p0, p1, gain, rtol
        self.s_knots = np.linspace(0.0, 1.0, len(q_knots))
        self.q_knots = q_knots
        self.s_steps = np.asarray(solution.x, dtype=float)
        self.sigma_min = sigma_min
        self.row = _rns_row(arm)
        self.shift = rates.shift
        self._solution = solution
        self._rates = rates
        self._kept: tuple[NDArray[np.float64], NDArray[np.float64],
                          tuple[NDArray[np.float64], NDArray[np.float64]] | None] | None = None

    def deriv(self, s: ArrayLike, order: int = 1) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` for order 0, 1 or 2 [rad].

        The last ``s`` asked for keeps its ``q``, ``dq/ds`` and ``[J; k^T]``: a timing asks for the three orders at
        the same points in turn.
        """
        sa = self._s(s)
        order = self._order(order)
        if order == 3:
            raise PlanningError("derivative order 3 is not available on a reaction null-space path; give 0, 1 or 2")
        flat = sa.ravel()
        kept = self._kept
        if kept is None or not np.array_equal(kept[0], flat):
            kept = self._kept = (flat.copy(), np.asarray(self._solution(flat), dtype=float).reshape(-1, 3), None)
        q = kept[1]
        if order == 0:
            return q.reshape(sa.shape + (3,)).copy()
        rated = kept[2]
        if rated is None:
            rated = self._rates.rates(q, flat)
            self._kept = (kept[0], q, rated)
        f, A = rated
        out = f.copy() if order == 1 else self._rates.flow(q, f, A)
        return out.reshape(sa.shape + (3,))


def rns_cartesian_line(arm: Arm, q_start: ArrayLike, goal: ArrayLike, start: ArrayLike | None = None,
                       rtol: float = PATH_RTOL, gain: float = DEFAULT_GAIN,
                       rank_tol: float = RANK_TOLERANCE) -> RnsCartesianPath:
    """Return the reaction-free joint path whose tip follows the straight line to ``goal``.

    Integrates ``[J; k^T] dq/ds = [dx/ds + gain (x(s) - FK(q)); 0]`` from ``q_start`` by DOP853 with error control;
    on a floating base ``[J*; r^T]`` and the inertial tip (see the module notes).

    Args:
        arm: The arm (kinematics, limits; the momentum row from its robot).
        q_start: Start configuration [rad].
        goal: Goal point (x, y) [m].
        start: Start point (x, y) [m]; ``q_start`` must reach it within :data:`START_TOLERANCE`. None: the
            tip of ``q_start``.
        rtol: Relative error tolerance of the integration, in :data:`RTOL_RANGE` [-] (absolute: a hundredth of it
            [rad]).
        gain: Feedback gain on the tip error, >= 0.
        rank_tol: Smallest admitted scaled singular value of ``[J; k^T]`` [-] (:func:`rns_rank`).

    Raises:
        PlanningError: A bad input; ``q_start`` outside the limits or not reaching ``start``; the line
            meets a rank loss of ``[J; k^T]`` or a joint limit (the message names s and the tip point).
    """
    an_arm(arm, "rns_cartesian_line")
    return _rns_cartesian_line(arm, q_start, goal, start, rtol, gain, rank_tol)


def _rns_cartesian_line(arm: Arm, q_start: ArrayLike, goal: ArrayLike, start: ArrayLike | None = None,
                        rtol: float = PATH_RTOL, gain: float = DEFAULT_GAIN,
                        rank_tol: float = RANK_TOLERANCE) -> RnsCartesianPath:
    """:func:`rns_cartesian_line` of an Arm (the other inputs are checked here)."""
    q0 = configuration(q_start, "q_start")
    p1 = np.asarray(as_point(goal, "goal"), dtype=float)
    tol_int = finite(rtol, "rtol")
    if not RTOL_RANGE[0] <= tol_int <= RTOL_RANGE[1]:
        raise PlanningError(f"rtol = {tol_int:g} is outside [{RTOL_RANGE[0]:g}, {RTOL_RANGE[1]:g}]; give a relative "
                            f"tolerance of the integration in that range, e.g. {PATH_RTOL:g}")
    k_gain = finite(gain, "gain")
    tol = finite(rank_tol, "rank_tol")
    if k_gain < 0 or tol < 0:
        raise PlanningError("gain and rank_tol must be >= 0; give e.g. gain = 5 and rank_tol = 1e-3")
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
    rates = rates_of(arm, p0, d, k_gain, shift)
    solution, q_knots, worst = _integrate(arm, rates, q0, tol_int, tol)
    return RnsCartesianPath(arm, p0, p1, k_gain, tol_int, solution, q_knots, worst, rates)


def _integrate(arm: Arm, rates: Rates, q0: NDArray[np.float64], rtol: float,
               tol: float) -> tuple[PPoly, NDArray[np.float64], float]:
    """Integrate the line by DOP853 from ``q0``; return its dense output as one piecewise polynomial in ``s`` (its
    breakpoints: the step ends), the configurations at the :data:`CHECK_POINTS` [rad] and the smallest scaled
    singular value met [-].

    The check points and the step ends are checked every :data:`_CHECK_EVERY` steps, at the end and where the
    integration fails (:func:`_checked`): a rank loss or a joint limit is refused at the first point where it
    happens, and a line that meets one stops within a few steps of it.
    """
    from scipy.integrate import DOP853
    from scipy.interpolate import PPoly

    worst = _checked(arm, rates, np.zeros(1), q0[None], tol, np.inf)
    grid = np.linspace(0.0, 1.0, CHECK_POINTS)
    solver = DOP853(rates.rate, 0.0, q0, 1.0, rtol=rtol, atol=1e-2 * rtol)
    ts, qs, on_grid = [0.0], [q0], [q0[None]]
    coefficients: list[NDArray[np.float64]] = []
    checked = 1  # the step ends whose steps are checked
    while solver.status == "running":
        s_old = solver.t
        message = solver.step()
        failed = solver.status == "failed" or len(coefficients) >= MAX_STEPS
        if not failed:
            coefficients.append(_step_polynomial(solver.dense_output()))
            ts.append(solver.t)
            qs.append(solver.y.copy())
        if len(ts) > checked and (failed or solver.status == "finished" or len(ts) - checked >= _CHECK_EVERY):
            piece = PPoly(np.stack(coefficients[checked - 1:], axis=1), np.array(ts[checked - 1:]))
            lo, hi = np.searchsorted(grid, (ts[checked - 1], ts[-1]), side="right")
            q_grid = np.asarray(piece(grid[lo:hi]), dtype=float)
            s_check = np.concatenate([grid[lo:hi], ts[checked:]])
            order = np.argsort(s_check, kind="stable")
            q_check = np.concatenate([q_grid, np.array(qs[checked:])])
            worst = _checked(arm, rates, s_check[order], q_check[order], tol, worst)
            on_grid.append(q_grid)
            checked = len(ts)
        if failed:
            what = (f"more than {MAX_STEPS} steps of the integration" if solver.status != "failed" else
                    f"a rate the integration cannot follow ({message})")
            sigma = sigmas(arm, rates.matrices(qs[-1][None]))[0]
            raise _where(rates.p0, rates.d, s_old, f"{what}, the smallest scaled singular value of [J; k^T] "
                         f"{sigma:.2g} there", q=qs[-1])
    return PPoly(np.stack(coefficients, axis=1), np.array(ts)), np.concatenate(on_grid), float(worst)


def _step_polynomial(step: Any) -> NDArray[np.float64]:
    """Return the coefficients of one DOP853 step's dense output in powers of ``s - s_old``, highest first, (8, 3)
    (:class:`scipy.interpolate.PPoly`'s order).

    Mirrors scipy's ``Dop853DenseOutput`` (scipy 1.17; ``tests/planning/test_rns.py`` checks it against the dense
    output itself): ``y = y_old + x (F6 + (1 - x) (F5 + x (F4 + ...)))`` with ``x = (s - s_old) / h``, expanded. A
    dense output without that form is fitted through eight points of the step instead.
    """
    F = getattr(step, "F", None)
    y_old = getattr(step, "y_old", None)
    h = float(step.t - step.t_old)
    if F is not None and y_old is not None and np.shape(F) == (7, 3):
        P = np.zeros((8, 3))  # P[j]: the coefficient of x^j
        for i, f in enumerate(np.asarray(F, dtype=float)[::-1]):
            P[0] += f
            if i % 2 == 0:
                P = np.concatenate([np.zeros((1, 3)), P[:-1]])
            else:
                P[1:] -= P[:-1].copy()
        P[0] += y_old
    else:
        x = 0.5 - 0.5 * np.cos(np.pi * (np.arange(8) + 0.5) / 8)
        P = np.linalg.solve(np.vander(x, 8, increasing=True), np.asarray(step(step.t_old + x * h), dtype=float).T)
    return np.asarray((P / h ** np.arange(8)[:, None])[::-1], dtype=np.float64)


def _checked(arm: Arm, rates: Rates, s: NDArray[np.float64], q: NDArray[np.float64], tol: float,
             worst: float) -> float:
    """Refuse the first of the points ``(s, q)`` (in order of ``s``) off the limits or where the scaled smallest
    singular value of ``[J; k^T]`` falls below ``tol``; return ``worst`` lowered to the smallest one met [-]."""
    finite_q = np.all(np.isfinite(q), axis=1)
    admitted = np.zeros(len(q), dtype=bool)
    admitted[finite_q] = arm.limits.admits(q[finite_q])
    sigma = np.full(len(q), np.nan)
    sigma[admitted] = sigmas(arm, rates.matrices(q[admitted]))
    bad = np.nonzero(~admitted | ~(sigma >= tol))[0]
    if not bad.size:
        return min(worst, float(sigma.min()))
    i = int(bad[0])
    if not admitted[i]:
        if not finite_q[i]:
            raise _where(rates.p0, rates.d, float(s[i]), "configurations that are not finite (the integration ran "
                         "away)")
        raise _where(rates.p0, rates.d, float(s[i]), f"a joint limit ({arm.limits.violation(q[i])})", q=q[i],
                     breach=arm.limits.breach(q[i]))
    raise _where(rates.p0, rates.d, float(s[i]), f"a rank loss of [J; k^T] (smallest scaled singular value "
                 f"{sigma[i]:.2g} < {tol:.2g}): the tip cannot follow the line there without reaction",
                 limit="rank_tol", value=float(sigma[i]), lower=tol)


def _where(p0: NDArray[np.float64], d: NDArray[np.float64], s: float, what: str, **data: Any) -> PlanningError:
    p = p0 + s * d
    return PlanningError(
        f"the reaction-free straight line from ({p0[0]:.4f}, {p0[1]:.4f}) to ({p0[0] + d[0]:.4f}, "
        f"{p0[1] + d[1]:.4f}) m reaches {what} at s = {s:.4f}, tip point ({p[0]:.4f}, {p[1]:.4f}) m; "
        "stop before it or choose another start configuration", s=s, point=p, **data)
