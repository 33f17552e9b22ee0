"""The motions of the paper's Section V (Fig. 5), defined once and kept fixed.

From A = (0.50, 0.50) to B = (0.55, 0.90) [m] in 1.5 s, with quintic timing,
all starting from the same configuration ``q_A``: the solution at A on the
pose-constant plane b = 2.4 rad (the one :func:`zrm_pin.planning.reach.endpoints`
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

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize

from .arm import Arm
from .errors import ChoiceError, PlanningError
from .planning.kinematics import forward_kinematics, jacobian
from .planning.paths import JointPath, LinePath
from .planning.reach import endpoints
from .timing import Trajectory, peak_torques, quintic, time_optimal

#: The paper's start and goal points [m], pose constant [rad] and travel time [s].
POINT_A = (0.50, 0.50)
POINT_B = (0.55, 0.90)
PAPER_B = 2.4
PAPER_DURATION = 1.5

CASES = ("cartesian", "joint", "reactionless", "toppra")


class SampledPath(JointPath):
    """A joint path through samples ``q(s_k)``: a C2 cubic spline in s in [0, 1]."""

    def __init__(self, s: NDArray[np.float64], q: NDArray[np.float64]) -> None:
        self._spline = CubicSpline(s, q, axis=0)

    def deriv(self, s: ArrayLike, order: int = 1) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` [rad]."""
        return self._spline(self._s(s), self._order(order))


def cartesian_min_norm_path(arm: Arm, q_start: NDArray[np.float64], goal: tuple[float, float],
                            n: int = 801) -> SampledPath:
    """Return case 1's path: the tip on a straight line, joint rates of minimum norm.

    Integrates ``dq/ds = J^+ (xdot + k (x(s) - FK(q)))`` by RK4 on ``n`` steps.

    Raises:
        PlanningError: The path leaves the joint limits (it ignores them by design,
            but the mechanism cannot follow it there).
    """
    limits = arm.limits
    x0 = forward_kinematics(arm, q_start)
    dx = np.asarray(goal, dtype=float) - x0
    s = np.linspace(0.0, 1.0, n)
    h = s[1] - s[0]

    def rate(q: NDArray[np.float64], si: float) -> NDArray[np.float64]:
        err = x0 + si * dx - forward_kinematics(arm, q)
        return np.linalg.pinv(jacobian(arm, q)) @ (dx + 50.0 * err)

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


def nearest_configuration(arm: Arm, point: tuple[float, float], q_near: NDArray[np.float64],
                          q_guess: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the configuration reaching ``point`` nearest to ``q_near`` in joint space (Euclidean) [rad]."""
    target = np.asarray(point, dtype=float)
    res = minimize(lambda q: float(np.sum((q - q_near) ** 2)), q_guess, jac=lambda q: 2 * (q - q_near),
                   constraints=[{"type": "eq", "fun": lambda q: forward_kinematics(arm, q) - target,
                                 "jac": lambda q: jacobian(arm, q)}],
                   method="SLSQP", options={"ftol": 1e-15, "maxiter": 200})
    if not res.success or np.abs(forward_kinematics(arm, res.x) - target).max() > 1e-10:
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


def build_case(name: str, arm: Arm, b: float = PAPER_B, duration: float = PAPER_DURATION) -> Case:
    """Return one of the cases of Fig. 5 for a design.

    Args:
        name: ``"cartesian"``, ``"joint"``, ``"reactionless"`` or ``"toppra"``.
        arm: The arm (kinematics, plane and limits; TOPPRA's torques come from its robot).
        b: Pose constant of the reactionless plane [rad].
        duration: Travel time of the quintic cases [s].

    Raises:
        ChoiceError: Unknown case name.
    """
    if name not in CASES:
        raise ChoiceError("case", name, CASES)
    q_a, q_b = endpoints(arm, POINT_A, POINT_B, b)
    line = LinePath(q_a, q_b)
    if name == "reactionless":
        return Case(name, f"straight joint line on the plane b = {b} rad", quintic(line, duration), q_a, q_b)
    if name == "toppra":
        inverse_dynamics = arm.robot.inverse_dynamics
        tau = peak_torques(quintic(line, duration), inverse_dynamics)
        traj = time_optimal(line, tau, inverse_dynamics)
        return Case(name, "the reactionless line, time-optimal under the quintic's peak torques", traj, q_a, q_b)
    if name == "joint":
        q_goal = nearest_configuration(arm, POINT_B, q_a, q_b)
        return Case(name, "straight joint line to the configuration at B nearest q_A (off the plane)",
                    quintic(LinePath(q_a, q_goal), duration), q_a, q_goal)
    path = cartesian_min_norm_path(arm, q_a, POINT_B)
    return Case(name, "straight Cartesian line, minimum-norm joint rates", quintic(path, duration), q_a, path(1.0))
