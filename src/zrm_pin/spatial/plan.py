"""A planned and timed straight tip line of the spatial arm, its base wrench measured by the general layer.

**The path.** The tip moves on the straight line from where it is at ``q0`` (six motor angles [rad]) to the goal,
``p(s) = p0 + s (goal - p0)``, ``s`` in [0, 1]:

* ``rns``: on the reaction-free flat ``q = q0 + N x`` (:func:`~zrm_pin.spatial.kinematics.reaction_free_basis`:
  link 9 held, each module on its plane), ``x(s)`` the Newton solution of ``tip(q0 + N x) = p(s)`` at every
  sample (:func:`~zrm_pin.spatial.home.lines_from`'s solve, exact to rounding, no drift), ``x' = (J N)^-1 d`` and
  ``x''`` from ``d/ds (J N x') = 0`` (``Jdot`` by :func:`~zrm_pin.spatial.kinematics.tip_jacobian_rate`). Its
  rates are ``N x'`` by construction, so the three rows :func:`~zrm_pin.spatial.kinematics.reaction_rows`
  (``qd3 = 0``, ``h1 . qd1 = 0``, ``h2 . qd2 = 0``) hold exactly, also where ``I2_vz`` changes sign.
* ``min-norm``: the least joint-rate norm, ``q' = J^+ d``, integrated with error control (DOP853, relative and
  absolute tolerances :data:`ODE_TOL`), each sample then pulled onto the line by least-norm Newton steps.

**The timing.** A quintic rest-to-rest ``s(t)`` of ``duration`` [s] (default :data:`DEFAULT_DURATION`), sampled
at :data:`SAMPLES` times: ``qd = q' sd``, ``qdd = q'' sd^2 + q' sdd``.

**The check.** Every sample must keep both modules' joint limits and parallelogram margins
(:func:`~zrm_pin.spatial.kinematics.limit_slack`; neither the momentum nor the Jacobian sees them) and the
system's smallest singular value above :data:`~zrm_pin.spatial.home.SIGMA_FLOOR` (``[J; C]`` for ``rns``, ``J``
for ``min-norm``); else :class:`~zrm_pin.errors.PlanningError` names where. The base wrench is computed apart, by
the general layer on the arm's URDF (:meth:`~zrm_pin.multibody.Multibody.state`, the twelve passive joints
following the six closures, then :meth:`~zrm_pin.multibody.Multibody.base_wrench`), with the CM's distance from
O and the tip (module 2's end effector on ``m2_link9``, Pinocchio) and its distance from the line.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import choice, count, positive, reals, shown
from ..errors import PlanningError
from ..multibody.figures import wrench_peaks
from ..multibody.motion import MAX_DURATION
from ..multibody.rns import MOMENT_TOLERANCE
from .home import NEWTON_STEPS, SIGMA_FLOOR
from .kinematics import (
    DIFF_STEP,
    conditioning,
    flat_margin,
    limit_slack,
    reaction_free_basis,
    tip,
    tip_jacobian,
    tip_jacobian_rate,
)
from .urdf import MODULES, joint_angles

if TYPE_CHECKING:
    from .arm import SpatialArm
    from .design import SpatialDesign

__all__ = ["DEFAULT_DURATION", "METHODS", "SAMPLES", "SpatialPlan", "plan_spatial"]

#: The ways of following the line: on the reaction-free flat, or by least joint-rate norm.
METHODS = ("rns", "min-norm")

#: Travel time when none is given [s] (that of ``zrm plan``'s other arms).
DEFAULT_DURATION = 1.5

#: Samples of the timed motion.
SAMPLES = 201

#: Relative and absolute tolerance of the min-norm path's integration.
ODE_TOL = 1e-12

#: A sample's tip residual that counts as on the line [m].
LINE_TOL = 1e-11

#: Shortest line planned [m] (the goal at the start is no line).
MIN_LENGTH = 1e-9

#: Largest dynamic base force [N] called reaction-free with the moment (the CM is held at O by the design).
FORCE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class SpatialPlan:
    """A timed straight tip line of the spatial arm and what the general layer measures along it.

    Attributes:
        method: ``"rns"`` or ``"min-norm"``.
        t: Times (N,) [s].
        q, qd, qdd: Motor angles, rates, accelerations (N, 6) [rad, rad/s, rad/s^2].
        start_point, goal: The line's ends [m].
        tip: The tip at each sample (N, 3) [m], by Pinocchio on the URDF's full configuration (apart from the
            kinematics the path was solved with).
        wrench: The base wrench (N, 6) [N, N m] (motion and weight), at O in the base frame.
        momentum_wrench: Its part from the motion; gravity_wrench: the weight's part.
        cm: The CM's distance from O at each sample (N,) [m] (Pinocchio on the full configuration).
        joints: The URDF tree's 18 joint angles per sample, name -> (N,) [rad].
        sigma: The system's smallest singular value per sample; slack: the joint-limit slack [rad]; flat: the
            least parallelogram distance from flat [rad].
        duration: The travel time [s]; gravity: whether gravity (9.81 m/s^2 along -z) acted.
    """

    method: str
    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    start_point: NDArray[np.float64]
    goal: NDArray[np.float64]
    tip: NDArray[np.float64]
    wrench: NDArray[np.float64]
    momentum_wrench: NDArray[np.float64]
    gravity_wrench: NDArray[np.float64]
    cm: NDArray[np.float64]
    joints: dict[str, NDArray[np.float64]]
    sigma: NDArray[np.float64]
    slack: NDArray[np.float64]
    flat: NDArray[np.float64]
    duration: float
    gravity: bool

    def line_error(self) -> float:
        """The tip's largest distance from the line [m]."""
        d = self.goal - self.start_point
        r = self.tip - self.start_point
        off = r - np.outer(r @ d / (d @ d), d)
        return float(np.linalg.norm(off, axis=1).max())

    def summary(self) -> dict[str, Any]:
        """Return what ``zrm plan --arm spatial --json`` prints (SI units)."""
        peaks = wrench_peaks(self.wrench, self.momentum_wrench, self.gravity_wrench)
        force, moment = peaks["peak_momentum_force"], peaks["peak_momentum_moment"]
        reactionless = moment <= MOMENT_TOLERANCE and force <= FORCE_TOLERANCE
        return {"method": self.method, "gravity": "on" if self.gravity else "off", "timing": "quintic",
                "duration": self.duration, "samples": int(self.t.size),
                "q_start": self.q[0].tolist(), "q_goal": self.q[-1].tolist(),
                "start_point": self.start_point.tolist(), "goal_point": self.goal.tolist(),
                "end_point": self.tip[-1].tolist(), "length": float(np.linalg.norm(self.goal - self.start_point)),
                "peak_base_force": force, "peak_base_moment": moment,
                "peak_gravity_force": peaks["peak_gravity_force"], "peak_gravity_moment": peaks["peak_gravity_moment"],
                "peak_total_base_force": peaks["peak_base_force"], "peak_total_base_moment": peaks["peak_base_moment"],
                "tip_line_error": self.line_error(),
                "goal_tip_error": float(np.linalg.norm(self.tip[-1] - self.goal)),
                "max_cm_offset": float(self.cm.max()), "min_sigma": float(self.sigma.min()),
                "min_limit_slack": float(self.slack.min()), "min_flat_margin": float(self.flat.min()),
                "peak_joint_rate": float(np.abs(self.qd).max()),
                "reactionless": bool(reactionless), "reactionless_tolerance": MOMENT_TOLERANCE,
                "force_tolerance": FORCE_TOLERANCE}

    def csv(self) -> str:
        """Return the samples as CSV: ``t`` [s], then the URDF tree's 18 joint angles [rad], named as there."""
        names = list(self.joints)
        table = np.column_stack([self.t, *(self.joints[n] for n in names)])
        rows = [",".join(["t", *names])]
        rows += [",".join(repr(float(v)) for v in row) for row in table]
        return "\n".join(rows) + "\n"


def _where(d: SpatialDesign, s: float, p: NDArray[np.float64]) -> str:
    return f"at s = {s:.3f} of the line, the tip at ({p[0]:.4f}, {p[1]:.4f}, {p[2]:.4f}) m"


def _rns_path(d: SpatialDesign, q0: NDArray[np.float64], p0: NDArray[np.float64], v: NDArray[np.float64],
              s: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return ``q``, ``dq/ds`` and ``d2q/ds2`` (N, 6) on the reaction-free flat (see the module)."""
    N = reaction_free_basis(d)
    x = np.zeros(3)
    q, q1, q2 = (np.zeros((s.size, 6)) for _ in range(3))
    for k, sk in enumerate(s):
        target = p0 + sk * v
        for _ in range(4 * NEWTON_STEPS):
            r = target - tip(d, q0 + N @ x)
            if np.linalg.norm(r) <= LINE_TOL * 1e-2:
                break
            x = x + np.clip(np.linalg.lstsq(tip_jacobian(d, q0 + N @ x) @ N, r, rcond=None)[0], -0.2, 0.2)
        if not np.linalg.norm(target - tip(d, q0 + N @ x)) <= LINE_TOL:
            if k:  # a limit or a rank loss before it is named first
                _admissible(d, "rns", q[:k], s[:k], p0, v)
            raise PlanningError(f"the tip line has no reaction-free solution {_where(d, float(sk), target)}; "
                                "choose a goal nearer the start", s=float(sk), point=target)
        qk = q0 + N @ x
        A = tip_jacobian(d, qk) @ N
        rate = N @ np.linalg.solve(A, v)
        q[k], q1[k], q2[k] = qk, rate, N @ np.linalg.solve(A, -tip_jacobian_rate(d, qk, rate))
    return q, q1, q2


def _min_norm_rate(d: SpatialDesign, q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(np.linalg.pinv(tip_jacobian(d, q)) @ v, dtype=float)


def _min_norm_path(d: SpatialDesign, q0: NDArray[np.float64], p0: NDArray[np.float64], v: NDArray[np.float64],
                   s: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return ``q``, ``dq/ds`` and ``d2q/ds2`` (N, 6) of the least joint-rate norm (see the module)."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(lambda _, y: _min_norm_rate(d, y, v), (0.0, 1.0), q0, method="DOP853", t_eval=s,
                    rtol=ODE_TOL, atol=ODE_TOL)
    if not sol.success or sol.y.shape[1] != s.size or not np.isfinite(sol.y).all():
        raise PlanningError(f"the least-norm joint path cannot be integrated along the line ({sol.message}); "
                            "choose a goal nearer the start")
    q, q1, q2 = sol.y.T.copy(), np.zeros((s.size, 6)), np.zeros((s.size, 6))
    h = DIFF_STEP
    for k, sk in enumerate(s):
        target = p0 + sk * v
        for _ in range(3):
            q[k] += np.linalg.pinv(tip_jacobian(d, q[k])) @ (target - tip(d, q[k]))
        q1[k] = _min_norm_rate(d, q[k], v)
        q2[k] = (_min_norm_rate(d, q[k] + h * q1[k], v) - _min_norm_rate(d, q[k] - h * q1[k], v)) / (2 * h)
    return q, q1, q2


def _admissible(d: SpatialDesign, method: str, q: NDArray[np.float64], s: NDArray[np.float64],
                p0: NDArray[np.float64], v: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                                          NDArray[np.float64]]:
    """Return the singular values, joint-limit slack and flat margins along ``q``; refuse where one is broken."""
    square, _ = conditioning(d, q)
    sigma = square if method == "rns" else np.asarray(np.linalg.svd(tip_jacobian(d, q), compute_uv=False)[:, -1],
                                                      dtype=float)
    slack, flat = limit_slack(q), flat_margin(q)
    for k in range(s.size):
        where = _where(d, float(s[k]), p0 + s[k] * v)
        if slack[k] < 0:
            raise PlanningError(f"the {method} line breaks a joint limit or parallelogram margin {where} (slack "
                                f"{slack[k]:.3f} rad, parallelogram {flat[k]:.3f} rad from flat); choose a goal "
                                "nearer the start or another start", s=float(s[k]), q=q[k][:3],
                                point=p0 + s[k] * v)
        if sigma[k] < SIGMA_FLOOR:
            raise PlanningError(f"the {method} line loses rank {where} (smallest singular value {sigma[k]:.2e} < "
                                f"{SIGMA_FLOOR:g}); choose a goal nearer the start or another start",
                                s=float(s[k]), point=p0 + s[k] * v)
    return sigma, slack, flat


def _measure(arm: SpatialArm, gravity: bool, q: NDArray[np.float64], qd: NDArray[np.float64],
             qdd: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """Return the base wrench (total, motion, weight) (N, 6), the CM's distance from O (N,) [m] and the tip
    (N, 3) [m] (module 2's end effector on ``m2_link9``), by the general layer on the URDF."""
    body = arm.multibody(gravity)
    total, motion, weight = (np.zeros((len(q), 6)) for _ in range(3))
    cm, tips = np.zeros(len(q)), np.zeros((len(q), 3))
    frame = body.frame_id(f"{MODULES[1]}link9")
    point = np.array([-arm.design.module2.l[8], 0.0, 0.0])
    guess = None
    for k in range(len(q)):
        qf, v, a = body.state(q[k], qd[k], qdd[k], guess=guess)
        w = body.base_wrench(qf, v, a)
        total[k], motion[k], weight[k] = w.total, w.momentum, w.gravity
        cm[k] = float(np.linalg.norm(pin.centerOfMass(body.model, body.data, qf)))
        pin.framesForwardKinematics(body.model, body.data, qf)
        tips[k] = body.data.oMf[frame].act(point)
        guess = qf
    return total, motion, weight, cm, tips


def plan_spatial(arm: SpatialArm, goal: ArrayLike, q_from: ArrayLike | None = None, method: str = "rns",
                 duration: float = DEFAULT_DURATION, gravity: bool = False, samples: int = SAMPLES) -> SpatialPlan:
    """Plan, time and measure the straight tip line from the tip at ``q_from`` to ``goal`` (see the module).

    Args:
        arm: The spatial arm.
        goal: The line's end [m] in the base frame (3).
        q_from: The six motor angles at the start [rad] (default the arm's home).
        method: ``"rns"`` (zero base moment) or ``"min-norm"`` (least joint-rate norm, no momentum rows).
        duration: The quintic's travel time [s], up to :data:`~zrm_pin.multibody.motion.MAX_DURATION`.
        gravity: Gravity (9.81 m/s^2 along -z) on, or off (space).
        samples: Samples of the timed motion (>= 3).

    Raises:
        PlanningError: Bad input, or the line cannot be followed (the first sample where: no reaction-free
            solution, a joint limit or parallelogram margin broken, a rank loss).
    """
    from ..timing.trajectory import QuinticScaling

    method = choice(method, "method", METHODS)
    d = arm.design
    q0 = arm.home.q.copy() if q_from is None else reals(q_from, "--from", unit="rad").reshape(-1)
    if q0.size != 6:
        raise PlanningError(f"--from has {q0.size} values; give the six motor angles Q1 Q2 Q3 P1 P2 P3 [rad]")
    g = reals(goal, "--goal", unit="m").reshape(-1)
    if g.size != 3:
        raise PlanningError(f"--goal has {g.size} values; the spatial arm takes X Y Z [m] in the base frame")
    T = positive(duration, "--duration", "s", PlanningError)
    if T > MAX_DURATION:
        raise PlanningError(f"--duration = {shown(T)} s is longer than {MAX_DURATION:g} s; give a shorter time")
    if limit_slack(q0) < 0:
        raise PlanningError(f"--from {shown(q0)} breaks a joint limit or parallelogram margin (slack "
                            f"{float(limit_slack(q0)):.3f} rad); give a start within the limits, e.g. the home")
    p0 = tip(d, q0)
    v = g - p0
    if np.linalg.norm(v) < MIN_LENGTH:
        raise PlanningError(f"--goal is where the tip already is ({shown(p0)} m); give another goal")
    t = np.linspace(0.0, T, count(samples, "samples", 3, PlanningError))
    s, sd, sdd = QuinticScaling(T).evaluate(t)
    q, q1, q2 = (_rns_path if method == "rns" else _min_norm_path)(d, q0, p0, v, s)
    sigma, slack, flat = _admissible(d, method, q, s, p0, v)
    qd = q1 * sd[:, None]
    qdd = q2 * (sd * sd)[:, None] + q1 * sdd[:, None]
    total, motion, weight, cm, tips = _measure(arm, gravity, q, qd, qdd)
    angles = [joint_angles(qk) for qk in q]
    joints = {name: np.array([a[name] for a in angles]) for name in angles[0]}
    return SpatialPlan(method, t, q, qd, qdd, p0, g, tips, total, motion, weight, cm, joints, sigma, slack,
                       flat, T, gravity)
