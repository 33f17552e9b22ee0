"""A motion on a reactionless plane between two points, planned, timed and checked.

:func:`plan` chains the pieces of Section IV: pick the plane (or take the
given ``b``), solve IK on it at both points, join them by the straight joint
line (which stays on the plane), time it (the paper's quintic, or TOPPRA
under torque limits) and sample it densely to measure the motor torques and
the base wrench with the Pinocchio model. The line is reactionless only on a
balanced design and without gravity acting on a CM offset:
:attr:`Motion.reaction` (:mod:`zrm_pin.reaction`) says whether it is, and why not.

``method="rns"`` plans in the reaction null space instead (:mod:`zrm_pin.planning.rns`): the tip follows the
straight line with zero angular momentum about the base axis, which is reactionless (gravity off) whatever
the mass matrix (Table I as printed, a payload not re-balanced, rotors). ``path="cartesian"`` with the plane
method is the plane's straight tip line (:func:`zrm_pin.planning.paths.cartesian_line`).

On a floating base (an arm with ``arm.base``), ``method="rns"`` keeps the base's attitude rate ``r(q) . qd`` zero
instead of the fixed base's angular momentum ``k(q) . qd``, and tracks the tip line in the inertial frame (the
base translates when the arm's CM moves); :attr:`Motion.row` says which row it used. Every plan on a floating
base also gives the base attitude the planned motion leaves at zero total momentum
(:attr:`Motion.base_attitude`, ``integral of r(q) . qd dt``). The torques and the base wrench of the samples
stay the fixed base's (what the arm would put on a held base); simulate the floating arm for its own.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import MAX_INPUT, MAX_RATE, choice, configuration, finite, per_motor, shown
from .arm import Arm, an_arm, motor_friction
from .errors import PlanningError, TimingError
from .files import csv_text
from .model.robot import Robot
from .planning.kinematics import _pose_constant
from .planning.paths import JointPath, LinePath, _cartesian_line
from .planning.reach import _choose_plane, _endpoints
from .planning.rns import RnsCartesianPath, _rns_cartesian_line
from .reaction import DEFAULT_TOLERANCE, ReactionVerdict, check_tolerance, reaction_verdict
from .timing import Trajectory, peak_torques, quintic, time_optimal, with_friction

TIMINGS = ("quintic", "toppra")
METHODS = ("plane", "rns")
PATHS = ("joint", "cartesian")

#: Dense samples per second of motion for the torque and wrench check (2001 to MAX_SAMPLES in all).
SAMPLES_PER_SECOND = 2000
MAX_SAMPLES = 20001

#: Longest quintic travel time [s] (an hour; the dense check samples 2000 per second).
MAX_DURATION = 3600.0


@dataclass(frozen=True, eq=False)
class Motion:
    """A planned motion on a reactionless plane, its dense samples and whether it is reactionless.

    Attributes:
        b: Pose constant of the plane [rad].
        reason: Why this ``b`` (given, or chosen and how).
        q_start, q_goal: End configurations [rad].
        trajectory: The timed path.
        t: Sample times [s], (N,).
        q, qd, qdd: Samples [rad, rad/s, rad/s^2], (N, 3).
        tau: Motor torques [N m], (N, 3): RNEA's, plus on an arm with friction the joints' friction as the motors
            feel it (:class:`~zrm_pin.timing.MotorFriction`, exact sign).
        wrench: Base wrench [N, N m] about O, (N, 6).
        tau_max: Torque limits used by TOPPRA [N m], or None.
        static_wrench: The static part of ``wrench`` (the weight and its moment about O), (N, 6).
        reaction: The reactionless verdict on the samples (:func:`zrm_pin.reaction.reaction_verdict`).
        method: ``"plane"`` or ``"rns"`` (see :func:`plan`).
        path: ``"joint"`` or ``"cartesian"``.
        row: For rns, the row kept zero: ``"momentum"`` (``k(q)``, fixed base) or ``"attitude"`` (``r(q)``, floating
            base); None for the plane method.
        base_attitude: On a floating base, the base attitude at zero total momentum at each sample [rad], (N,)
            (the integral of ``r(q) . qd``, trapezoidal); None on a fixed base.
    """

    b: float
    reason: str
    q_start: NDArray[np.float64]
    q_goal: NDArray[np.float64]
    trajectory: Trajectory
    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    tau: NDArray[np.float64]
    wrench: NDArray[np.float64]
    tau_max: NDArray[np.float64] | None
    static_wrench: NDArray[np.float64]
    reaction: ReactionVerdict
    method: str = "plane"
    path: str = "joint"
    row: str | None = None
    base_attitude: NDArray[np.float64] | None = None

    def summary(self) -> dict[str, Any]:
        """Return the figures of ``zrm plan --json`` (SI units).

        With the reactionless verdict's keys (:meth:`zrm_pin.reaction.ReactionVerdict.summary`):
        ``reactionless``, ``reactionless_tolerance``, ``reactionless_reasons``, ``reaction_causes``;
        ``peak_momentum_moment`` is the peak of the momentum-change part ``-dL/dt`` of the base moment and
        ``peak_gravity_moment`` that of its static (gravity) part [N m].
        """
        return {"method": self.method, "path": self.path, "b": self.b, "reason": self.reason,
                "q_start": self.q_start.tolist(), "q_goal": self.q_goal.tolist(),
                "timing": self.trajectory.kind, "duration": self.trajectory.duration,
                "peak_torque": np.abs(self.tau).max(axis=0).tolist(),
                "peak_base_moment": float(np.abs(self.wrench[:, 5]).max()),
                "peak_momentum_moment": float(np.abs(self.wrench[:, 5] - self.static_wrench[:, 5]).max()),
                "peak_gravity_moment": float(np.abs(self.static_wrench[:, 5]).max()),
                "tau_max": None if self.tau_max is None else self.tau_max.tolist(),
                "samples": len(self.t)} | self.reaction.summary() | self._floating_summary()

    def _floating_summary(self) -> dict[str, Any]:
        """``rns_row`` for an rns plan; ``planned_base_attitude_peak`` and ``_final`` [rad] on a floating base."""
        out: dict[str, Any] = {} if self.row is None else {"rns_row": self.row}
        if self.base_attitude is not None:
            out |= {"planned_base_attitude_peak": float(np.abs(self.base_attitude).max()),
                    "planned_base_attitude_final": float(self.base_attitude[-1])}
        return out

    @property
    def warnings(self) -> tuple[str, ...]:
        """The lines to warn the user with: the verdict's line if the motion is not reactionless, else none."""
        return () if self.reaction.reactionless else (self.reaction.text,)

    def csv(self) -> str:
        """Return the samples as CSV: t, q, qd, qdd, tau, base wrench, each header ``name [unit]`` (SI units)."""
        head = (["t [s]"] + [f"{v}{i} [{unit}]" for v, unit in (("q", "rad"), ("qd", "rad/s"), ("qdd", "rad/s^2"),
                                                                ("tau", "N m")) for i in (1, 2, 3)]
                + [f"{f} [N]" for f in ("fx", "fy", "fz")] + [f"{n} [N m]" for n in ("nx", "ny", "nz")])
        return csv_text(head, [self.t, self.q, self.qd, self.qdd, self.tau, self.wrench])


def plan(arm: Arm, start: ArrayLike, goal: ArrayLike, b: float | None = None, timing: str = "quintic",
         duration: float = 1.5, tau_max: ArrayLike | None = None, vel_max: ArrayLike | None = None,
         tolerance: float = DEFAULT_TOLERANCE, method: str = "plane", path: str | None = None,
         q_start: ArrayLike | None = None) -> Motion:
    """Plan, time and check a reactionless motion from ``start`` to ``goal``.

    Args:
        arm: The arm: kinematics, plane and limits from it, torques and wrench from its robot.
        start, goal: Points (x, y) [m].
        b: Pose constant [rad]; None picks the middle of the widest common interval.
        timing: ``"quintic"`` (for ``duration``) or ``"toppra"`` (time-optimal).
        duration: Quintic travel time [s]; with TOPPRA and no ``tau_max``, the
            limits are the peak torques of this quintic (the same motors, faster).
        tau_max: Motor torque limits [N m] for TOPPRA, any finite size > 0 (they hold the rigid-body torques plus
            the arm's joint friction; the default, the quintic's peaks, includes the friction too).
        vel_max: Optional joint rate limits [rad/s] for TOPPRA.
        tolerance: Largest peak base moment [N m] the verdict (:attr:`Motion.reaction`) calls reactionless.
        method: ``"plane"``: on the plane ``lambda . q = b`` (reactionless on a decoupled design);
            ``"rns"``: in the reaction null space of ``k(q)^T`` (reactionless on any design, gravity off).
        path: ``"joint"`` (the straight joint line, plane method only) or ``"cartesian"`` (the straight
            tip line); None: ``"joint"`` for the plane method, ``"cartesian"`` for rns.
        q_start: Start configuration [rad] for rns (it must reach ``start``); None: the plane's solution at
            ``start`` (on ``b``, or the chosen plane).

    Raises:
        PlanningError: Unreachable points, no common plane, b outside a point's range, a tolerance
            that is not a number >= 0; rns with ``path="joint"``, a ``q_start`` with the plane method or
            one that does not reach ``start``, a tip line through a rank loss of ``[J; k^T]`` or a limit.
        TimingError: Infeasible limits, a bad duration (not in (0, :data:`MAX_DURATION`] s),
            or a timing whose samples overflow.
        ChoiceError: Unknown timing, method or path.
    """
    an_arm(arm, "plan")
    timing = choice(timing, "timing", TIMINGS)
    method = choice(method, "method", METHODS)
    kind = choice(("joint" if method == "plane" else "cartesian") if path is None else path, "path", PATHS)
    if method == "rns" and kind == "joint":
        raise PlanningError("a straight joint line is not reaction-free when k(q) varies, and no other joint path "
                            "is defined; use path 'cartesian' with method 'rns', or method 'plane'")
    if method == "plane" and q_start is not None:
        raise PlanningError("q_start applies to method 'rns'; the plane method solves IK on its plane (give b)")
    if timing != "toppra" and (tau_max is not None or vel_max is not None):
        raise TimingError("--tau-max and --vel-max apply to TOPPRA timing; add --timing toppra")
    dur = finite(duration, "duration [s]", TimingError, bound=None)
    if not 0.0 < dur <= MAX_DURATION:
        raise TimingError(f"duration = {shown(duration)} s must be finite, > 0 and at most {MAX_DURATION:g} s; give "
                          "a travel time in that range")
    limits = None if tau_max is None else per_motor(tau_max, "tau_max", "N m", TimingError)
    rates = None if vel_max is None else per_motor(vel_max, "vel_max", "rad/s", TimingError)
    tol = check_tolerance(tolerance, PlanningError)
    geometry: JointPath
    if method == "rns" and q_start is not None:
        q0 = configuration(q_start, "q_start")
        b = float(_pose_constant(arm, q0))
        reason = f"b = {b:.4f} rad of the given q_start"
    elif b is None:
        b, reason = _choose_plane(arm, start, goal)
    else:
        b = finite(b, "b")
        reason = f"b = {b:.4f} rad as given"
    if method == "rns":
        if q_start is None:
            q0 = _endpoints(arm, start, goal, b).q_start
        geometry = _rns_cartesian_line(arm, q0, goal, start=start)
        q_a, q_b = geometry.q_knots[0], geometry.q_knots[-1]
        if geometry.row == "attitude":
            reason += ("; the floating base's attitude row r(q) kept zero and the tip line tracked in the inertial "
                       "frame")
    else:
        ends = _endpoints(arm, start, goal, b)
        q_a = ends.q_start
        geometry = LinePath(q_a, ends.q_goal) if kind == "joint" else _cartesian_line(arm, q_a, goal)
        geometry.check_limits(arm.limits)
        q_b = np.asarray(geometry.q(1.0), dtype=float)
    robot = arm.robot
    traj = quintic(geometry, dur)
    lim = None
    friction = motor_friction(arm)
    if timing == "toppra":
        dynamics = _batched(robot)
        lim = peak_torques(traj, with_friction(dynamics, friction)) if limits is None else limits
        traj = time_optimal(geometry, lim, dynamics, vel_max=rates, friction=friction)
    t, q, qd, qdd, tau, wrench, static = _samples(robot, traj)
    if friction is not None:
        tau = tau + friction.torques(qd)
    verdict = reaction_verdict(arm, q, qdd, wrench, static, tol)
    row = geometry.row if isinstance(geometry, RnsCartesianPath) else None
    attitude = None if arm.base is None else _base_attitude(arm, t, q, qd)
    return Motion(float(b), reason, q_a, q_b, traj, t, q, qd, qdd, tau, wrench, lim, static, verdict, method, kind,
                  row, attitude)


def _base_attitude(arm: Arm, t: NDArray[np.float64], q: NDArray[np.float64],
                   qd: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the floating base's attitude at zero total momentum along samples [rad]: ``int r(q) . qd dt``."""
    fl = arm.floating_robot
    rate = np.array([fl.attitude_row(qk) @ qdk for qk, qdk in zip(q, qd, strict=True)])
    out = np.zeros(len(t))
    out[1:] = np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))
    return out


def sample(robot: Robot, traj: Trajectory) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                                                    NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Sample a timed path densely: ``(t, q, qd, qdd, tau, wrench)`` [s, rad, rad/s, rad/s^2, N m, N and N m].

    ``SAMPLES_PER_SECOND`` samples per second of motion, 2001 to ``MAX_SAMPLES`` in all; torques
    from RNEA, the base wrench from the momentum (both Pinocchio).

    Raises:
        TimingError: A sample is not finite (a timing so fast that it overflows).
        PlanningError: ``robot`` is not a Robot or ``traj`` not a Trajectory.
    """
    if not isinstance(robot, Robot):
        raise PlanningError(f"sample() takes a Robot first, not a {type(robot).__name__}; give arm.robot")
    if not isinstance(traj, Trajectory):
        raise PlanningError(f"sample() takes a Trajectory second, not a {type(traj).__name__}; give "
                            "plan(...).trajectory or a timing law's result (quintic, time_optimal)")
    t, q, qd, qdd, tau, wrench, _ = _samples(robot, traj)
    return t, q, qd, qdd, tau, wrench


def _batched(robot: Robot) -> Any:
    """Return the robot's inverse dynamics of one state with its ``batch`` of many (the timing laws evaluate a
    whole grid at once through it: :meth:`~zrm_pin.model.robot.Robot.inverse_dynamics_rows`, the same torques bit
    for bit)."""
    def one(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        return robot.inverse_dynamics(q, qd, qdd)

    one.batch = robot.inverse_dynamics_rows  # type: ignore[attr-defined]
    return one


def _samples(robot: Robot, traj: Trajectory) -> tuple[NDArray[np.float64], ...]:
    """Return :func:`sample`'s arrays and the static part of the base wrench [N, N m], (N, 6)."""
    t = traj.dense_times(int(np.clip(SAMPLES_PER_SECOND * traj.duration, 2001, MAX_SAMPLES)))
    with np.errstate(all="ignore"):
        q, qd, qdd = traj.sample(t)
    if not all(np.all(np.abs(x) <= bound) for x, bound in ((q, MAX_INPUT), (qd, MAX_RATE), (qdd, MAX_RATE))):
        raise TimingError(f"the {traj.kind} timing of {traj.duration:.3g} s gives angles, rates or accelerations "
                          f"that are not finite or beyond {MAX_INPUT:g} rad, {MAX_RATE:g} rad/s, rad/s^2 (overflow); "
                          "give a longer duration")
    with np.errstate(all="ignore"):
        tau = robot.inverse_dynamics_rows(q, qd, qdd)
        wrench, static = robot.tree_wrenches(q @ robot.S.T, qd @ robot.S.T, qdd @ robot.S.T)
    if not all(np.all(np.isfinite(x)) for x in (q, qd, qdd, tau, wrench)):
        raise TimingError(f"the {traj.kind} timing of {traj.duration:.3g} s gives non-finite rates, torques or "
                          "wrenches (overflow); give a longer duration")
    return t, q, qd, qdd, tau, wrench, static
