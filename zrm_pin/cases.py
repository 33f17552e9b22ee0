"""The motions of the paper's Section V (Fig. 5), defined once and kept fixed.

From A = (0.50, 0.50) to B = (0.55, 0.90) [m] in 1.5 s, with quintic timing,
all starting from the same configuration ``q_A``: the solution at A on the
pose-constant plane b = 2.4 rad (the one :func:`zrm_pin.planning.endpoints`
picks, so that the straight joint line to B's solution stays inside the
limits).

* ``cartesian`` -- case 1, a straight line in Cartesian space with the
  redundancy resolved without any reactionless requirement: minimum-norm
  joint rates ``dq/ds = J^+ (B - A)`` (the usual resolved-rate choice),
  integrated from ``q_A`` with a feedback term that keeps the tip on the line.
* ``joint`` -- case 2, a straight line in joint space whose ends are not on
  one plane: from ``q_A`` to the configuration at B *nearest to q_A* in joint
  space (what a joint planner that ignores reactions would pick).
* ``reactionless`` -- case 3, the straight joint line from ``q_A`` to ``q_B``,
  both on the plane b = 2.4 rad.
* ``toppra`` -- case 3's path timed by TOPPRA, time-optimally, under torque
  limits equal to the quintic's peak torques (the same motors, faster).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize

from .design import solve_balance
from .dynamics import Robot, load_robot
from .errors import ChoiceError, PlanningError
from .kinematics import DEFAULT_LIMITS, Limits, forward_kinematics, jacobian
from .parameters import TABLE_I, Params
from .planning import JointPath, LinePath, endpoints
from .timing import Trajectory, peak_torques, quintic, time_optimal

#: The paper's start and goal points [m], pose constant [rad] and travel time [s].
POINT_A = (0.50, 0.50)
POINT_B = (0.55, 0.90)
PAPER_B = 2.4
PAPER_DURATION = 1.5

CASES = ("cartesian", "joint", "reactionless", "toppra")
DESIGNS = ("exact", "table-i")


def design_params(design: str, gravity: bool = True) -> Params:
    """Return the parameter set of a design: ``"exact"`` (Table I made exact) or ``"table-i"`` (as printed).

    Raises:
        ChoiceError: Unknown design name.
    """
    if design not in DESIGNS:
        raise ChoiceError("design", design, DESIGNS)
    p = solve_balance(TABLE_I, near=TABLE_I.lc) if design == "exact" else TABLE_I
    return p if gravity else replace(p, g=0.0)


class SampledPath(JointPath):
    """A joint path through samples ``q(s_k)``: a C2 cubic spline in s in [0, 1]."""

    def __init__(self, s: NDArray[np.float64], q: NDArray[np.float64]) -> None:
        self._spline = CubicSpline(s, q, axis=0)

    def deriv(self, s: ArrayLike, order: int = 1) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` [rad]."""
        return self._spline(self._s(s), self._order(order))


def cartesian_min_norm_path(params: Params, q_start: NDArray[np.float64], goal: tuple[float, float],
                            limits: Limits = DEFAULT_LIMITS, n: int = 801) -> SampledPath:
    """Return case 1's path: the tip on a straight line, joint rates of minimum norm.

    Integrates ``dq/ds = J^+ (xdot + k (x(s) - FK(q)))`` by RK4 on ``n`` steps.

    Raises:
        PlanningError: The path leaves the joint limits (it ignores them by design,
            but the mechanism cannot follow it there).
    """
    x0 = forward_kinematics(params, q_start)
    dx = np.asarray(goal, dtype=float) - x0
    s = np.linspace(0.0, 1.0, n)
    h = s[1] - s[0]

    def rate(q: NDArray[np.float64], si: float) -> NDArray[np.float64]:
        err = x0 + si * dx - forward_kinematics(params, q)
        return np.linalg.pinv(jacobian(params, q)) @ (dx + 50.0 * err)

    qs = np.zeros((n, 3))
    qs[0] = q_start
    for k in range(n - 1):
        q, sk = qs[k], s[k]
        k1 = rate(q, sk)
        k2 = rate(q + 0.5 * h * k1, sk + 0.5 * h)
        k3 = rate(q + 0.5 * h * k2, sk + 0.5 * h)
        k4 = rate(q + h * k3, sk + h)
        qs[k + 1] = q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    bad = ~np.asarray(limits.admits(qs))
    if bad.any():
        raise PlanningError(f"the minimum-norm Cartesian path leaves the limits at s = {s[np.argmax(bad)]:.3f}: "
                            f"{limits.violation(qs[np.argmax(bad)])}")
    return SampledPath(s, qs)


def nearest_configuration(params: Params, point: tuple[float, float], q_near: NDArray[np.float64],
                          q_guess: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the configuration reaching ``point`` nearest to ``q_near`` in joint space (Euclidean) [rad]."""
    target = np.asarray(point, dtype=float)
    res = minimize(lambda q: float(np.sum((q - q_near) ** 2)), q_guess, jac=lambda q: 2 * (q - q_near),
                   constraints=[{"type": "eq", "fun": lambda q: forward_kinematics(params, q) - target,
                                 "jac": lambda q: jacobian(params, q)}],
                   method="SLSQP", options={"ftol": 1e-15, "maxiter": 200})
    if not res.success or np.abs(forward_kinematics(params, res.x) - target).max() > 1e-10:
        raise PlanningError(f"no configuration reaching {point} near {q_near.round(4).tolist()} was found")
    return np.asarray(res.x)


@dataclass(frozen=True)
class Case:
    """One motion of Fig. 5.

    Attributes:
        name: One of :data:`CASES`.
        description: One line saying how the path was made.
        trajectory: The timed reference [rad, s].
        q_start, q_goal: Its end configurations [rad].
    """

    name: str
    description: str
    trajectory: Trajectory
    q_start: NDArray[np.float64]
    q_goal: NDArray[np.float64]


def build_case(name: str, robot: Robot, params: Params, limits: Limits = DEFAULT_LIMITS, b: float = PAPER_B,
               duration: float = PAPER_DURATION) -> Case:
    """Return one of the cases of Fig. 5 for a design.

    Args:
        name: ``"cartesian"``, ``"joint"``, ``"reactionless"`` or ``"toppra"``.
        robot: The Pinocchio robot (TOPPRA's torques come from it).
        params: Its parameter set (kinematics and the plane).
        limits: Joint limits.
        b: Pose constant of the reactionless plane [rad].
        duration: Travel time of the quintic cases [s].

    Raises:
        ChoiceError: Unknown case name.
    """
    if name not in CASES:
        raise ChoiceError("case", name, CASES)
    q_a, q_b = endpoints(params, POINT_A, POINT_B, b, limits)
    line = LinePath(q_a, q_b)
    if name == "reactionless":
        return Case(name, f"straight joint line on the plane b = {b} rad", quintic(line, duration), q_a, q_b)
    if name == "toppra":
        tau = peak_torques(quintic(line, duration), robot.inverse_dynamics)
        traj = time_optimal(line, tau, robot.inverse_dynamics)
        return Case(name, "the reactionless line, time-optimal under the quintic's peak torques", traj, q_a, q_b)
    if name == "joint":
        q_goal = nearest_configuration(params, POINT_B, q_a, q_b)
        return Case(name, "straight joint line to the configuration at B nearest q_A (off the plane)",
                    quintic(LinePath(q_a, q_goal), duration), q_a, q_goal)
    path = cartesian_min_norm_path(params, q_a, POINT_B, limits)
    return Case(name, "straight Cartesian line, minimum-norm joint rates", quintic(path, duration), q_a, path(1.0))


def paper_robot(design: str = "exact", gravity: bool = True) -> tuple[Robot, Params]:
    """Return the robot and parameter set of a design (see :func:`design_params`)."""
    p = design_params(design, gravity)
    return load_robot(p), p
