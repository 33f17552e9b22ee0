"""The motions of the paper's Section V (Fig. 5), and the same motions for any points, plane and design.

By default from A = :data:`POINT_A` to B = :data:`POINT_B` [m] in :data:`PAPER_DURATION` s on the plane
b = :data:`PAPER_B` rad, with quintic timing, all starting from the same configuration ``q_A``: the solution
at the start on the plane b (the one :func:`zrm_pin.planning.reach.endpoints` picks, so that the straight
joint line to the goal's solution stays inside the limits). :func:`build_case` takes any start, goal and
plane (``b=None`` lets :func:`zrm_pin.planning.reach.choose_plane` pick it, as ``zrm plan`` does), so that a
user's own design can be simulated; :func:`case_plane` says which plane a case runs on and why (the paper's
b for its A and B while it joins them on the arm, else the one ``zrm plan`` chooses).

* ``cartesian`` -- case 1, a straight line in Cartesian space with the redundancy resolved without any
  reactionless requirement: minimum-norm joint rates ``dq/ds = J^+ (B - A)`` (the usual resolved-rate
  choice), integrated from ``q_A`` with a feedback term that keeps the tip on the line.
* ``joint`` -- case 2, the straight joint line between case 1's end configurations (``q_A`` and the end
  of the minimum-norm Cartesian path): cases 1 and 2 differ only in the path, and case 3 only in ending
  on the plane.
* ``joint-nearest`` -- a straight joint line from ``q_A`` to the configuration at the goal *nearest to
  q_A* in joint space (what a joint planner that ignores reactions would pick); its end may lie close to
  the plane, so its moment can be small.
* ``reactionless`` -- case 3, the straight joint line from ``q_A`` to ``q_B``, both on the plane b.
* ``toppra`` -- case 3's path timed by TOPPRA, time-optimally, under torque limits equal to the quintic's
  peak torques (the same motors, faster).
* ``toppra-held`` -- the TOPPRA timing held on the controller's clock
  (:func:`zrm_pin.simulation.held_timing.held_time_optimal`): its closed-loop torques keep those limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize

from ._checks import choice, configuration, count, finite, positive, reals, shown
from ._checks import point as as_point
from ._integrate import rk4_step
from .arm import Arm, an_arm, motor_friction
from .errors import PlanningError, TimingError
from .planning.kinematics import forward_kinematics, jacobian, pose_constant
from .planning.paths import JointPath, LinePath
from .planning.reach import choose_plane, endpoints
from .simulation.held_timing import HeldTiming, held_time_optimal
from .timing import Trajectory, peak_torques, quintic, time_optimal, with_friction

#: The paper's start and goal points [m], pose constant [rad] and travel time [s].
POINT_A = (0.50, 0.50)
POINT_B = (0.55, 0.90)
PAPER_B = 2.4
PAPER_DURATION = 1.5

#: The control period the ``toppra-held`` case is made for by default [s] (:func:`zrm_pin.simulate`'s).
CONTROL_PERIOD = 1e-3

CASES = ("cartesian", "joint", "joint-nearest", "reactionless", "toppra", "toppra-held")

#: Most RK4 steps of :func:`cartesian_min_norm_path` (a pseudo-inverse each: about 3 s at this bound).
MAX_STEPS = 20_000


class SampledPath(JointPath):
    """A joint path through samples ``q(s_k)``: a C2 cubic spline in s in [0, 1]."""

    def __init__(self, s: ArrayLike, q: ArrayLike) -> None:
        sa = reals(s, "s", unit="-", fix="give increasing samples of s in [0, 1]")
        qa = reals(q, "q", fix="give finite configurations [rad], one row per sample of s")
        if sa.ndim != 1 or sa.size < 2 or not np.all(np.diff(sa) > 0) or sa[0] < 0 or sa[-1] > 1:
            raise PlanningError("s must be at least two increasing samples in [0, 1]; give e.g. 801 evenly spaced "
                                "values")
        if qa.shape != (sa.size, 3):
            raise PlanningError(f"q has {qa.shape[0] if qa.ndim else 0} rows of {qa.shape[-1] if qa.ndim else 0} "
                                f"for {sa.size} samples of s; give one configuration [q1, q2, q3] per sample [rad]")
        self._spline = CubicSpline(sa, qa, axis=0)

    def deriv(self, s: ArrayLike, order: int = 1) -> NDArray[np.float64]:
        """Return ``d^order q / ds^order`` [rad]."""
        return self._spline(self._s(s), self._order(order))


def cartesian_min_norm_path(arm: Arm, q_start: NDArray[np.float64], goal: tuple[float, float],
                            n: int = 801) -> SampledPath:
    """Return case 1's path: the tip on a straight line, joint rates of minimum norm.

    Integrates ``dq/ds = J^+ (xdot + k (x(s) - FK(q)))`` by RK4 on ``n`` steps (2 to :data:`MAX_STEPS`).

    Raises:
        PlanningError: A bad input, or the path leaves the joint limits (it ignores them by design,
            but the mechanism cannot follow it there).
    """
    an_arm(arm, "cartesian_min_norm_path")
    q_start = configuration(q_start, "q_start")
    n = count(n, "n", 2, PlanningError, maximum=MAX_STEPS, what="RK4 steps")
    limits = arm.limits
    x0 = forward_kinematics(arm, q_start)
    dx = np.asarray(as_point(goal, "goal")) - x0
    s = np.linspace(0.0, 1.0, n)
    h = s[1] - s[0]

    def rate(q: NDArray[np.float64], si: float) -> NDArray[np.float64]:
        err = x0 + si * dx - forward_kinematics(arm, q)
        return np.linalg.pinv(jacobian(arm, q)) @ (dx + 50.0 * err)

    qs = np.zeros((n, 3))
    qs[0] = q_start
    for k in range(n - 1):
        qs[k + 1] = rk4_step(rate, qs[k], s[k], h)
    bad = ~np.asarray(limits.admits(qs))
    if bad.any():
        raise PlanningError(f"the minimum-norm Cartesian path leaves the limits at s = {s[np.argmax(bad)]:.3f}: "
                            f"{limits.violation(qs[np.argmax(bad)])}")
    return SampledPath(s, qs)


def nearest_configuration(arm: Arm, point: tuple[float, float], q_near: NDArray[np.float64],
                          q_guess: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the configuration reaching ``point`` nearest to ``q_near`` in joint space (Euclidean) [rad].

    The search (SLSQP) starts from ``q_guess`` [rad].

    Raises:
        PlanningError: A bad input, or no such configuration is found.
    """
    an_arm(arm, "nearest_configuration")
    target = np.asarray(as_point(point))
    q_near = configuration(q_near, "q_near")
    q_guess = configuration(q_guess, "q_guess")
    res = minimize(lambda q: float(np.sum((q - q_near) ** 2)), q_guess, jac=lambda q: 2 * (q - q_near),
                   constraints=[{"type": "eq", "fun": lambda q: forward_kinematics(arm, q) - target,
                                 "jac": lambda q: jacobian(arm, q)}],
                   method="SLSQP", options={"ftol": 1e-15, "maxiter": 200})
    if not res.success or np.abs(forward_kinematics(arm, res.x) - target).max() > 1e-10:
        raise PlanningError(f"no configuration reaching {shown(point)} m near q = {shown(np.round(q_near, 4))} rad was "
                            "found; give another goal")
    return np.asarray(res.x)


@dataclass(frozen=True)
class Case:
    """One motion of Fig. 5.

    Attributes:
        name: One of :data:`CASES`.
        description: One line saying how the path was made (with its plane or pose constants).
        trajectory: The timed reference [rad, s].
        q_start, q_goal: Its end configurations [rad].
        held: For ``toppra-held``, how the timing was made and checked in closed loop; else None.
        plane: The pose constant b of the plane its ends are on [rad].
        plane_reason: One line saying why this plane (given, or chosen and how).
    """

    name: str
    description: str
    trajectory: Trajectory
    q_start: NDArray[np.float64]
    q_goal: NDArray[np.float64]
    held: HeldTiming | None = None
    plane: float = PAPER_B
    plane_reason: str = ""


def case_plane(arm: Arm, start: ArrayLike = POINT_A, goal: ArrayLike = POINT_B, b: float | None = None,
               paper: bool = True) -> tuple[float, str]:
    """Return the plane a case between two points runs on [rad], and one line saying why.

    ``b`` given: that plane. Else, for the paper's A and B (and ``paper``), the paper's b = :data:`PAPER_B` when it
    joins them on this arm (:func:`~zrm_pin.planning.reach.endpoints` finds both in one piece of it; a payload or
    geared motors turn the plane, and may move A or B off it). Else the plane ``zrm plan`` chooses,
    :func:`~zrm_pin.planning.reach.choose_plane`, with the reason the paper's was not kept.

    Raises:
        PlanningError: A bad point or b, or no plane joins the points (:func:`~zrm_pin.planning.reach.choose_plane`).
    """
    an_arm(arm, "case_plane")
    p_start, p_goal = as_point(start, "start"), as_point(goal, "goal")
    if b is not None:
        plane = finite(b, "b")
        return plane, f"b = {plane:.4f} rad as given"
    not_paper = ""
    if paper and (p_start, p_goal) == (POINT_A, POINT_B):
        try:
            endpoints(arm, p_start, p_goal, PAPER_B)
        except PlanningError as exc:
            why = str(exc).split(";")[0]
            not_paper = f"the paper's b = {PAPER_B:g} rad does not join A and B on this arm ({why}); "
        else:
            return PAPER_B, f"b = {PAPER_B:g} rad, the paper's plane for its A and B"
    plane, reason = choose_plane(arm, p_start, p_goal)
    return plane, not_paper + reason


def build_case(name: str, arm: Arm, start: ArrayLike = POINT_A, goal: ArrayLike = POINT_B,
               b: float | None = PAPER_B, duration: float = PAPER_DURATION, dt: float = CONTROL_PERIOD) -> Case:
    """Return one of the cases of Fig. 5 for a design, points and plane.

    Args:
        name: One of :data:`CASES`.
        arm: The arm (kinematics, plane and limits; TOPPRA's torques come from its robot).
        start: Start point (x, y) [m].
        goal: Goal point (x, y) [m].
        b: Pose constant of the reactionless plane [rad]; None lets
            :func:`~zrm_pin.planning.reach.choose_plane` pick one that holds both points.
        duration: Travel time of the quintic cases [s].
        dt: Control period the ``toppra-held`` timing is made for [s] (simulate it at this period).

    Raises:
        ChoiceError: Unknown case name.
        PlanningError: A point is not reachable on the plane, the two points lie in different admissible
            pieces of it (no motion on the plane joins them), or the minimum-norm Cartesian path (cases 1
            and 2) leaves the limits.
        TimingError: A bad duration or dt, or no TOPPRA timing.
    """
    name = choice(name, "case", CASES)
    an_arm(arm, "build_case")
    p_start, p_goal = as_point(start, "start"), as_point(goal, "goal")
    duration = positive(duration, "duration", "s", TimingError)
    dt = positive(dt, "dt", "s", TimingError)
    plane, reason = case_plane(arm, p_start, p_goal, b, paper=False)
    ends = endpoints(arm, p_start, p_goal, plane)
    q_a, q_b = ends
    line = LinePath(q_a, q_b)

    def between(q_goal: NDArray[np.float64]) -> str:
        return (f"b from {float(pose_constant(arm, q_a)):.4f} to {float(pose_constant(arm, q_goal)):.4f} rad, "
                f"quintic {shown(duration)} s")

    if name in ("reactionless", "toppra", "toppra-held"):
        on_plane = quintic(line, duration)
        if name == "reactionless":
            return Case(name, f"straight joint line on the plane b = {shown(plane)} rad, quintic {shown(duration)} s",
                        on_plane, q_a, q_b, plane=plane, plane_reason=reason)
        inverse_dynamics = arm.robot.inverse_dynamics
        if name == "toppra":
            friction = motor_friction(arm)
            tau = peak_torques(on_plane, with_friction(inverse_dynamics, friction))
            return Case(name, f"the reactionless line on b = {shown(plane)} rad, time-optimal (TOPPRA) under the "
                        "quintic's peak torques", time_optimal(line, tau, inverse_dynamics, friction=friction),
                        q_a, q_b, plane=plane, plane_reason=reason)
        tau = peak_torques(on_plane, inverse_dynamics)
        held = held_time_optimal(arm, line, tau, dt=dt)
        return Case(name, f"the TOPPRA timing held constant over each {shown(1e3 * held.dt)} ms control period "
                    f"({held.duration_ratio:.5f} of TOPPRA's duration): closed-loop peak torque "
                    f"{held.peak_ratio:.4f} of the limits", held.trajectory, q_a, q_b, held, plane=plane,
                    plane_reason=reason)
    if name == "joint-nearest":
        q_goal = nearest_configuration(arm, p_goal, q_a, q_b)
        return Case(name, f"straight joint line to the configuration at the goal nearest q_A ({between(q_goal)})",
                    quintic(LinePath(q_a, q_goal), duration), q_a, q_goal, plane=plane, plane_reason=reason)
    path = cartesian_min_norm_path(arm, q_a, p_goal)
    q_end = path(1.0)
    if name == "joint":
        return Case(name, f"straight joint line between case 1's end configurations ({between(q_end)})",
                    quintic(LinePath(q_a, q_end), duration), q_a, q_end, plane=plane, plane_reason=reason)
    return Case(name, f"straight Cartesian line, minimum-norm joint rates ({between(q_end)})",
                quintic(path, duration), q_a, q_end, plane=plane, plane_reason=reason)
