"""Reaction-free straight tip lines in 3-D for any arm from its URDF: the reaction null space (Nenchev's RNS).

:func:`plan_line` plans the straight line of a point of a link (its frame's origin, or a point ``offset`` in it)
from where it is at the start configuration to a goal, in the inertial frame, and times it. The joint path is the
rows' (:mod:`zrm_pin.multibody.tipline`): the tip rows and, with ``method="rns"``, the three momentum rows kept
zero, so that on a fixed base the motion puts no moment on the base and on a floating one (zero momentum at the
start, no external wrench, gravity off) the base's attitude does not change; ``method="min-norm"`` tracks the
same line with the tip rows alone, for comparison.

Timing: TOPPRA (:mod:`zrm_pin.multibody.timing`) against the URDF's velocity limits (moving and passive joints) and
effort limits (moving joints), or a quintic of a given duration whose share of the limits is reported.

The plan (:class:`LinePlan`) is checked independently of the rows: the base wrench by
:meth:`~zrm_pin.multibody.Multibody.base_wrench` (fixed), the base pose by integrating
:meth:`~zrm_pin.multibody.Multibody.base_velocity` (the centroidal map, floating;
:func:`~zrm_pin.multibody.pose.integrate_pose`) along the timed motion (the base's pose depends on the joint
path, not on its timing, so it is integrated in ``s``), and the tip from those.

Frames: the inertial frame is the base frame at the start (the world, the base at the identity); positions [m],
rotations as rotation vectors ``log R`` [rad] in it; the base's velocity is in its own frame (Pinocchio's).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import count, positive
from ..errors import PlanningError, TimingError
from ..files import csv_text
from .body import EFFORT_UNITS, Multibody
from .figures import frames_text, pose_figures, wrench_peaks
from .pose import integrate_pose, rotation_vector
from .timing import GridLimits, TimedGrid, path_motion, shares, time_optimal_grid
from .tipline import DEFAULT_GAIN, METHODS, PATH_RTOL, RANK_TOLERANCE, PathPoint, TipLine, tip_line

__all__ = ["ATTITUDE_TOLERANCE", "DEFAULT_GAIN", "GRID_POINTS", "METHODS", "MOMENT_TOLERANCE", "PATH_RTOL",
           "RANK_TOLERANCE", "LinePlan", "TipLine", "plan_line", "tip_line"]

#: TOPPRA grid points.
GRID_POINTS = 101

#: Points between two grid points where the timing's limits are checked and the plan is sampled.
CHECKS_PER_INTERVAL = 4

#: Samples of a quintic timing.
QUINTIC_SAMPLES = 501

#: Largest peak moment from the motion [N m] (fixed base) called reaction-free.
MOMENT_TOLERANCE = 1e-6

#: Largest peak base attitude [rad] (floating base) called reaction-free.
ATTITUDE_TOLERANCE = 1e-9
@dataclass
class LinePlan:
    """A straight tip line planned and timed, sampled, and checked (see the module).

    Attributes:
        line: The joint path.
        timing: ``"toppra"`` (time-optimal under the URDF's limits) or ``"quintic"``.
        duration: The motion's duration [s].
        t: Sample times [s], (n,); s: their path parameters [-].
        qm, vm, am: The moving joints' values [rad or m], rates [/s], accelerations [/s^2], (n, nm).
        q: The full configurations (n, nq), base pose independently integrated (floating) or held (fixed).
        tau: The moving joints' torques [N m or N] (held base's inverse dynamics, or the free system's), (n, nm).
        tip: The point's inertial position [m], (n, 3), from ``q``.
        wrench: Fixed base: the wrench on the base [N, N m], (n, 6); momentum and gravity parts likewise.
        base_rotation: Floating base: the base's rotation vector [rad], (n, 3), initial base frame.
        base_position: Floating base: the base frame origin's displacement [m], (n, 3).
        timed: The TOPPRA result (None for a quintic).
        effort_use, velocity_use: The largest ``|tau| / effort limit`` and ``|qd| / velocity limit`` on the
            samples [-] (None where the URDF has no such limit).
    """

    line: TipLine
    timing: str
    duration: float
    t: NDArray[np.float64]
    s: NDArray[np.float64]
    qm: NDArray[np.float64]
    vm: NDArray[np.float64]
    am: NDArray[np.float64]
    q: NDArray[np.float64]
    tau: NDArray[np.float64]
    tip: NDArray[np.float64]
    wrench: NDArray[np.float64] | None = None
    momentum_wrench: NDArray[np.float64] | None = None
    gravity_wrench: NDArray[np.float64] | None = None
    base_rotation: NDArray[np.float64] | None = None
    base_position: NDArray[np.float64] | None = None
    timed: TimedGrid | None = None
    effort_use: float | None = None
    velocity_use: float | None = None
    scaling: Any = field(default=None, repr=False)

    @property
    def body(self) -> Multibody:
        """The arm."""
        return self.line.body

    @property
    def tolerance(self) -> float:
        """The reaction-free tolerance: [N m] on a fixed base, [rad] on a floating one."""
        return ATTITUDE_TOLERANCE if self.line.floating else MOMENT_TOLERANCE

    def _line_error(self) -> float:
        p0, d = self.line.p0, self.line.p1 - self.line.p0
        w = np.clip(((self.tip - p0) @ d) / float(d @ d), 0.0, 1.0)
        return float(np.max(np.linalg.norm(self.tip - (p0 + w[:, None] * d), axis=1)))

    def _measure(self) -> tuple[float, str]:
        """The figure judged (peak moment from the motion [N m], or peak attitude [rad]) and its words."""
        if self.line.floating:
            assert self.base_rotation is not None
            return float(np.max(np.linalg.norm(self.base_rotation, axis=1))), "the base turns by at most"
        assert self.momentum_wrench is not None
        return float(np.max(np.linalg.norm(self.momentum_wrench[:, 3:], axis=1))), \
            "the motion puts a moment of at most"

    @property
    def reactionless(self) -> bool:
        """Whether the motion is reaction-free within :attr:`tolerance`."""
        return self._measure()[0] <= self.tolerance

    @property
    def reason(self) -> str:
        """One sentence: why the motion is reaction-free or not, with its figures."""
        peak, words = self._measure()
        unit = "rad" if self.line.floating else "N m"
        where = "" if self.line.floating else " on the base"
        head = (f"reaction-free: {words} {peak:.3g} {unit}{where} (tolerance {self.tolerance:.3g} {unit})"
                if peak <= self.tolerance else
                f"not reaction-free: {words} {peak:.3g} {unit}{where}, above the tolerance {self.tolerance:.3g} {unit}"
                + ("; --method rns keeps it still on the same line" if self.line.method == "min-norm" else ""))
        if not self.line.floating and self.body.gravity_on:
            assert self.gravity_wrench is not None
            weight = float(np.max(np.linalg.norm(self.gravity_wrench[:, 3:], axis=1)))
            head += f"; the arm's weight alone puts up to {weight:.4g} N m on it (gravity on, a static moment no " \
                "motion removes)"
        return head

    @property
    def warnings(self) -> tuple[str, ...]:
        """Lines to warn with: not reaction-free, a limit the quintic breaks."""
        out = [] if self.reactionless else [self.reason]
        for what, use in (("effort", self.effort_use), ("velocity", self.velocity_use)):
            if use is not None and use > 1.0:
                out.append(f"the motion needs {100 * use:.4g} % of a URDF {what} limit; give a longer duration or "
                           "leave it out (TOPPRA keeps the limits)")
        return tuple(out)

    def summary(self) -> dict[str, Any]:
        """The figures of ``zrm plan --urdf --json`` (SI units; frames in ``frames``)."""
        line, body = self.line, self.body
        out: dict[str, Any] = {
            "method": line.method, "base": body.base, "frame": line.frame, "offset": line.offset.tolist(),
            "joints": list(body.joints), "gravity": "on" if body.gravity_on else "off",
            "q_start": self.qm[0].tolist(), "q_goal": self.qm[-1].tolist(),
            "start_point": line.p0.tolist(), "goal_point": line.p1.tolist(), "end_point": self.tip[-1].tolist(),
            "timing": self.timing, "duration": self.duration, "samples": int(self.t.size),
            "tip_line_error": self._line_error(),
            "goal_tip_error": float(np.linalg.norm(self.tip[-1] - line.p1)),
            "reactionless": self.reactionless, "reason": self.reason,
            "rank": line.rank, "rows": line.rows, "sigma_min": line.sigma_min,
            "effort_limit_use": self.effort_use, "velocity_limit_use": self.velocity_use,
        }
        if line.floating:
            assert self.base_rotation is not None and self.base_position is not None
            out |= pose_figures(self.base_rotation, self.base_position)
            out["attitude_tolerance"] = ATTITUDE_TOLERANCE
        else:
            assert self.wrench is not None and self.momentum_wrench is not None and self.gravity_wrench is not None
            peaks = wrench_peaks(self.wrench, self.momentum_wrench, self.gravity_wrench)
            out |= {"peak_base_moment": peaks["peak_momentum_moment"], "peak_base_force": peaks["peak_momentum_force"],
                    "peak_gravity_moment": peaks["peak_gravity_moment"],
                    "peak_total_base_moment": peaks["peak_base_moment"],
                    "reactionless_tolerance": MOMENT_TOLERANCE}
        out["frames"] = frames_text(body.base, _PEAKS)
        return out

    def csv(self) -> str:
        """The samples as CSV: t, s, the moving joints' q, qd, qdd, tau (rad and N m, or m and N for a prismatic
        joint), the tip, then the base wrench (fixed) or the base's position and rotation vector (floating); each
        header ``name [unit]``."""
        names = self.body.joints
        units = [(u, EFFORT_UNITS[u]) for u in self.body.units]
        head = ["t [s]", "s [-]"] + [f"q_{n} [{u[0]}]" for n, u in zip(names, units, strict=True)] \
            + [f"qd_{n} [{u[0]}/s]" for n, u in zip(names, units, strict=True)] \
            + [f"qdd_{n} [{u[0]}/s^2]" for n, u in zip(names, units, strict=True)] \
            + [f"tau_{n} [{u[1]}]" for n, u in zip(names, units, strict=True)] + [f"tip_{a} [m]" for a in "xyz"]
        cols: list[ArrayLike] = [self.t, self.s, self.qm, self.vm, self.am, self.tau, self.tip]
        if self.line.floating:
            head += [f"base_{a} [m]" for a in "xyz"] + [f"base_r{a} [rad]" for a in "xyz"]
            cols += [self.base_position, self.base_rotation]  # type: ignore[list-item]
        else:
            head += [f"{f} [N]" for f in ("fx", "fy", "fz")] + [f"{n} [N m]" for n in ("nx", "ny", "nz")]
            cols.append(self.wrench)  # type: ignore[arg-type]
        return csv_text(head, cols)


#: What the plan's own figures are (beside :func:`~zrm_pin.multibody.figures.frames`): its points, and on a fixed
#: base its peaks, which name the motion's part of the base wrench apart from the weight's.
_PEAKS = {
    "points": ("start_point, goal_point, end_point and the tip [m] in the inertial frame (the world, z up unless "
               "the URDF says otherwise)"),
    "peaks": ("fixed base: peak_base_moment and peak_base_force are the motion's (momentum) part of the base wrench, "
              "peak_gravity_moment the weight's, peak_total_base_moment the total's"),
}


def _inverse_dynamics(body: Multibody, p: PathPoint, vm: NDArray[np.float64], am: NDArray[np.float64],
                      c_scale: float) -> NDArray[np.float64]:
    """The moving joints' torques for the rates ``vm`` and accelerations ``am`` at ``p`` (see the module).

    ``c_scale`` multiplies the closures' bias (it is quadratic in the rates: ``sd^2`` when ``vm = f sd``).
    """
    model, data = body.model, body.data
    q = p.q
    v = np.zeros(model.nv)
    v[6:] = p.S @ vm
    a = np.zeros(model.nv)
    a[6:] = p.S @ am + c_scale * p.c
    if p.B is not None:
        v[:6] = p.B @ vm
        M = pin.crba(model, data, q)
        Mbb = np.triu(M[:6, :6]) + np.triu(M[:6, :6], 1).T
        a[:6] = -np.linalg.solve(Mbb, pin.rnea(model, data, q, v, a)[:6])
    return np.asarray(p.S.T @ pin.rnea(model, data, q, v, a)[6:], dtype=np.float64)


def _coefficients(body: Multibody, points: list[PathPoint], cols: NDArray[np.intp],
                  vcols: NDArray[np.intp]) -> GridLimits:
    """toppra's torque coefficients and the limited joints' rates at the points."""
    n = len(points)
    a, b, c = np.zeros((n, cols.size)), np.zeros((n, cols.size)), np.zeros((n, cols.size))
    rates = np.zeros((n, vcols.size))
    zero = np.zeros(body.nm)
    for i, p in enumerate(points):
        if cols.size:
            c0 = _inverse_dynamics(body, p, zero, zero, 0.0)
            a[i] = (_inverse_dynamics(body, p, zero, p.f, 0.0) - c0)[cols]
            b[i] = (_inverse_dynamics(body, p, p.f, p.df, 1.0) - c0)[cols]
            c[i] = c0[cols]
        rates[i] = (p.S @ p.f)[vcols]
    return GridLimits(np.array([p.s for p in points]), a, b, c, rates)


def plan_line(body: Multibody, qm_start: ArrayLike, goal: ArrayLike, frame: str,
              offset: ArrayLike = (0.0, 0.0, 0.0), method: str = "rns", duration: float | None = None,
              gain: float = DEFAULT_GAIN, rank_tol: float = RANK_TOLERANCE,
              grid_points: int = GRID_POINTS) -> LinePlan:
    """Plan, time and check the straight line of ``frame``'s point to ``goal`` (see the module).

    Args:
        body: The arm (fixed base; or floating, gravity off).
        qm_start: The moving joints' start values [rad or m].
        goal: The goal ``(x, y, z)``, inertial frame [m].
        frame: The link whose point moves; ``offset`` the point in its frame [m].
        method: ``"rns"`` or ``"min-norm"``.
        duration: None: TOPPRA, time-optimal under the URDF's velocity and effort limits; else a quintic in this
            many seconds (the limits then checked and reported, not imposed).
        gain: Feedback gain on the tip error; rank_tol: the rank tolerance (:func:`tip_line`).
        grid_points: TOPPRA grid points (11 to 2001).

    Raises:
        PlanningError: See :func:`tip_line`.
        TimingError: A bad duration; no URDF limits for TOPPRA; TOPPRA's failure.
    """
    T = None if duration is None else positive(duration, "duration", "s", TimingError)
    n_grid = count(grid_points, "grid_points", 11, TimingError, maximum=2001, what="TOPPRA grid points")
    line = tip_line(body, qm_start, goal, frame, offset, method, gain, rank_tol)
    e_cols, e_lim, v_cols, v_lim = _limits(body)
    timed: TimedGrid | None = None
    if T is None:
        grid = np.linspace(0.0, 1.0, n_grid)
        sub = np.linspace(0.0, 1.0, CHECKS_PER_INTERVAL + 2)[:-1]
        s = np.unique(np.concatenate([(grid[:-1, None] + np.diff(grid)[:, None] * sub[None, :]).ravel(), [1.0]]))
        points = [line.point(si) for si in s]
        coef = _coefficients(body, points, e_cols, v_cols)
        on_grid = np.searchsorted(s, grid)
        grid_coef = GridLimits(grid, coef.a[on_grid], coef.b[on_grid], coef.c[on_grid], coef.rates[on_grid])
        timed = time_optimal_grid(grid, grid_coef, coef, e_lim if e_cols.size else None,
                                  v_lim if v_cols.size else None, [body.joints[k] for k in e_cols])
        x, u, t = path_motion(grid, timed.sd, s)
        sd = np.sqrt(x)
        from ..timing import ConstAccelScaling

        scaling: Any = ConstAccelScaling(grid, timed.sd)
        kind = "toppra"
    else:
        from ..timing import QuinticScaling

        scaling = QuinticScaling(T)
        t = np.linspace(0.0, T, QUINTIC_SAMPLES)
        s, sd, u = scaling.evaluate(t)
        s = np.clip(s, 0.0, 1.0)
        points = [line.point(si) for si in s]
        coef = _coefficients(body, points, e_cols, v_cols)
        x = sd**2
        kind = "quintic"
    e_use, v_use = shares(coef, x, u, e_lim if e_lim.size else None, v_lim if v_lim.size else None)
    return _sampled(line, kind, float(scaling.duration), t, s, sd, u, points, timed, e_use, v_use, scaling)


def _sampled(line: TipLine, kind: str, duration: float, t: NDArray[np.float64], s: NDArray[np.float64],
             sd: NDArray[np.float64], u: NDArray[np.float64], points: list[PathPoint], timed: TimedGrid | None,
             e_use: float | None, v_use: float | None, scaling: Any) -> LinePlan:
    """The timed samples, the torques, and the independent checks of the base and the tip."""
    body = line.body
    model = body.model
    n = len(points)
    qm = np.array([body.moving_values(p.q) for p in points])
    F = np.array([p.f for p in points])
    dF = np.array([p.df for p in points])
    vm = F * sd[:, None]
    am = dF * (sd**2)[:, None] + F * u[:, None]
    tau = np.array([_inverse_dynamics(body, p, v, a, float(sdi**2))
                    for p, v, a, sdi in zip(points, vm, am, sd, strict=True)])
    plan = LinePlan(line, kind, duration, t, s, qm, vm, am, np.array([p.q for p in points]), tau,
                    np.zeros((n, 3)), timed=timed, effort_use=e_use, velocity_use=v_use, scaling=scaling)
    fid = body.frame_id(line.frame)
    if line.floating:
        poses = integrate_pose(line.base_rate, s, PlanningError, "the line")
        q = plan.q.copy()
        q[:, :7] = poses
        plan.q = q
        plan.base_position = poses[:, :3] - poses[0, :3]
        plan.base_rotation = np.array([rotation_vector(p[3:]) for p in poses])
    else:
        W, Wm, Wg = np.zeros((n, 6)), np.zeros((n, 6)), np.zeros((n, 6))
        for i, (p, v, a, sdi) in enumerate(zip(points, vm, am, sd, strict=True)):
            vf = np.zeros(model.nv)
            vf[6:] = p.S @ v
            af = np.zeros(model.nv)
            af[6:] = p.S @ a + float(sdi**2) * p.c
            w = body.base_wrench(p.q, vf, af)
            W[i], Wm[i], Wg[i] = w.total, w.momentum, w.gravity
        plan.wrench, plan.momentum_wrench, plan.gravity_wrench = W, Wm, Wg
    tip = np.zeros((n, 3))
    for i, qi in enumerate(plan.q):
        pin.framesForwardKinematics(model, body.data, qi)
        tip[i] = body.data.oMf[fid].act(line.offset)
    plan.tip = tip
    return plan


def _limits(body: Multibody) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.intp], NDArray[np.float64]]:
    """The moving joints with an effort limit (their columns, limits) and the arm joints with a velocity limit."""
    model = body.model
    e_cols, e_lim = [], []
    for k, name in enumerate(body.joints):
        lim = float(model.effortLimit[model.joints[model.getJointId(name)].idx_v])
        if 0 < lim < 1e300:
            e_cols.append(k)
            e_lim.append(lim)
    v_cols, v_lim = [], []
    for iv in (model.joints[j].idx_v for j in range(2, model.njoints)):
        lim = float(model.velocityLimit[iv])
        if 0 < lim < 1e300:
            v_cols.append(iv - 6)
            v_lim.append(lim)
    return (np.array(e_cols, dtype=np.intp), np.array(e_lim), np.array(v_cols, dtype=np.intp), np.array(v_lim))

