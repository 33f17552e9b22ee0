"""Reaction-free straight tip lines in 3-D for any arm from its URDF: the reaction null space (Nenchev's RNS).

:func:`plan_line` plans the straight line of a point of a link (its frame's origin, or a point ``offset`` in it)
from where it is at the start configuration to a goal, in the inertial frame, and times it. The joint path solves,
in the path parameter ``s`` in [0, 1], the rows

    ``[J(q) / l; W(q) / w0] dqm/ds = [(d + gain (p0 + s d - x(q))) / l; 0]``

for the moving joints' rates ``dqm/ds`` with the least norm (the remaining redundancy), where ``x`` is the point's
inertial position, ``d = goal - p0`` and ``J`` its Jacobian on the moving joints (through the closures of a closed
chain, :meth:`~zrm_pin.multibody.Multibody.velocity_map`), and ``W`` the three momentum rows:

* **fixed base**: ``W`` is the arm's angular momentum about the base frame's origin (the base rows of the mass
  matrix, ``M[3:6, 6:] S``). It stays zero, so its rate, the moment the motion puts on the base, stays zero too
  (the weight's static moment, gravity on, is not a motion's and stays: it is reported apart);
* **floating base** (zero momentum at the start, no external wrench, gravity off): the base moves at ``v_b = B
  vm``, ``B = -M_bb^-1 M_bm S``, keeping the total momentum zero, and ``W = B[3:]`` is its angular velocity: it
  stays zero, so the attitude does not change. ``J`` is then the generalised Jacobian (Umetani and Yoshida): the
  point's inertial velocity with the base moving as the momentum makes it, so the line is straight in the inertial
  frame although the base translates (the system's CM stays where it is).

``method="min-norm"`` solves the tip rows alone (the same line, no momentum rows), for comparison. ``l`` is the
arm's reach (a length scale) and ``w0`` the size of ``W`` at the start, so that the rows are comparable; the rank
of the scaled rows is their generic rank (at the start and nearby configurations), so rows that are zero
everywhere (a planar arm's out-of-plane rows: it has 1 moment row and 2 tip rows of rank) drop out, and the line is
refused where the smallest kept singular value falls below :data:`RANK_TOLERANCE`.

Accuracy. The path is integrated by DOP853 with error control (:data:`PATH_RTOL`), the base pose (floating) along
with the joints, and the tip kept on the line by the feedback ``gain``. ``dqm/ds`` is the rows' solution at the
integrated configuration itself, so the momentum rows are zero at rounding whatever the time scaling; ``d2qm/ds2``
is its exact derivative along the flow (the derivative of the least-norm solution, the rows' own derivative by
central differences of fourth order), so ``q(t), qd(t), qdd(t)`` are one motion.

The plan (:class:`LinePlan`) is checked independently of these rows: the base wrench by
:meth:`~zrm_pin.multibody.Multibody.base_wrench` (fixed), the base pose by integrating
:meth:`~zrm_pin.multibody.Multibody.base_velocity` (the centroidal map, floating) along the timed motion (the base's
pose depends on the joint path, not on its timing, so it is integrated in ``s``), and the tip from those.

Frames: the inertial frame is the base frame at the start (the world, the base at the identity); positions [m],
rotations as rotation vectors ``log R`` [rad] in it; the base's velocity is in its own frame (Pinocchio's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import choice, finite, positive, reals, shown
from ..errors import ParamsError, PlanningError, TimingError
from ..files import csv_text
from .body import Multibody
from .timing import GridLimits, TimedGrid, path_motion, shares, time_optimal_grid

__all__ = ["ATTITUDE_TOLERANCE", "DEFAULT_GAIN", "GRID_POINTS", "METHODS", "MOMENT_TOLERANCE", "PATH_RTOL",
           "RANK_TOLERANCE", "LinePlan", "TipLine", "plan_line", "tip_line"]

#: The methods: the reaction null space (momentum rows kept zero), or the tip rows alone.
METHODS = ("rns", "min-norm")

#: Feedback gain on the tip's distance from the line [1/unit s].
DEFAULT_GAIN = 5.0

#: Smallest singular value of the scaled rows below which the line is refused [-].
RANK_TOLERANCE = 1e-3

#: Relative error tolerance of the path's integration (absolute: a hundredth of it, in rad or m).
PATH_RTOL = 1e-11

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

#: Largest residual of the rows' solution (relative): above it the line asks for a motion the arm cannot make.
RESIDUAL_TOLERANCE = 1e-6

#: Points of each integration step at which the joint limits and the rank are checked.
_STEP_CHECKS = 4


def _quat_rate(quat: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
    """d/dt of a unit quaternion ``(x, y, z, w)`` turning at ``w`` [rad/s] in its own frame."""
    v, s = quat[:3], quat[3]
    return 0.5 * np.r_[s * w + np.cross(v, w), -float(v @ w)]


def _pose(y: NDArray[np.float64]) -> NDArray[np.float64]:
    p = np.array(y[:7], dtype=np.float64)
    p[3:] /= np.linalg.norm(p[3:])
    return p


@dataclass
class _Rows:
    """The rows at one configuration: the point [m], the scaled rows, their SVD, the base velocity map."""

    q: NDArray[np.float64]
    x: NDArray[np.float64]
    J: NDArray[np.float64]
    A: NDArray[np.float64]
    B: NDArray[np.float64] | None
    S: NDArray[np.float64]


class TipLine:
    """The joint path of a straight tip line (see the module): ``qm(s)``, ``dqm/ds``, ``d2qm/ds2``.

    Build one with :func:`tip_line`.

    Attributes:
        body: The arm.
        frame: The link (or frame) whose point moves.
        offset: The point in that frame [m].
        method: ``"rns"`` or ``"min-norm"``.
        p0, p1: Start and goal points, inertial frame [m].
        gain: Feedback gain on the tip error [1/unit s].
        rank: The generic rank of the scaled rows (the rows kept).
        rows: How many rows there are (3 tip rows, and 3 momentum rows for ``rns``).
        sigma_min: The smallest kept singular value of the scaled rows met along the line [-].
        steps: The integration's steps.
        length: The arm's reach ``l`` that scales the tip rows [m].
    """

    def __init__(self, body: Multibody, frame: str, offset: NDArray[np.float64], method: str,
                 qm_start: NDArray[np.float64], goal: NDArray[np.float64], gain: float, rank_tol: float) -> None:
        self.body, self.frame, self.offset, self.method = body, frame, offset, method
        self.gain, self.rank_tol = gain, rank_tol
        self._fid = body.frame_id(frame)
        self.floating = body.base == "floating"
        self._cache = body.configuration(qm_start)
        self.length = _reach(body, self._fid, offset)
        self._w0 = 1.0
        y0 = np.r_[qm_start, self._cache[:7]] if self.floating else np.array(qm_start, dtype=np.float64)
        first = self._rows(y0)
        self.p0 = first.x.copy()
        self.p1 = goal
        self._d = goal - self.p0
        if not float(np.linalg.norm(self._d)) > 0:
            raise PlanningError(f"the goal is where {frame}'s point already is ({_xyz(goal)} m); give a goal away "
                                "from the start")
        if method == "rns":
            W = first.A[3:]
            self._w0 = float(np.linalg.norm(W, 2))
            if not self._w0 > 0:
                raise PlanningError("the arm's momentum rows are zero at the start (a massless arm); the reaction "
                                    "null space needs an arm with mass")
        self.rows = 6 if method == "rns" else 3
        self.rank = self._generic_rank(y0)
        self.sigma_min = math.inf
        self.y0 = y0
        self._solution: Any = None
        self.steps = 0

    # ------------------------------------------------------------------ the rows
    def _full(self, y: NDArray[np.float64]) -> NDArray[np.float64]:
        qm = y[:self.body.nm]
        q = self.body.configuration(qm, guess=self._cache, base_pose=_pose(y[self.body.nm:]) if self.floating
                                    else None)
        self._cache = q
        return q

    def _rows(self, y: NDArray[np.float64]) -> _Rows:
        body = self.body
        model, data = body.model, body.data
        q = self._full(y)
        S = body.velocity_map(q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        oMf = data.oMf[self._fid]
        Jf = pin.getFrameJacobian(model, data, self._fid, pin.LOCAL_WORLD_ALIGNED)
        arm = oMf.rotation @ self.offset
        Jp = Jf[:3] - _skew(arm) @ Jf[3:]  # the velocity of the point, world axes
        x = oMf.translation + arm
        M = pin.crba(model, data, q)  # its upper triangle: the base rows M[:6, 6:] are in it
        Mb = M[:6, 6:] @ S
        B = None
        if self.floating:
            B = -np.linalg.solve(np.triu(M[:6, :6]) + np.triu(M[:6, :6], 1).T, Mb)
            J = Jp[:, :6] @ B + Jp[:, 6:] @ S
            W = B[3:]
        else:
            J = Jp[:, 6:] @ S
            W = Mb[3:]
        A = J / self.length if self.method == "min-norm" else np.vstack([J / self.length, W / self._w0])
        return _Rows(q, x, J, A, B, S)

    def _rhs(self, r: _Rows, s: float) -> NDArray[np.float64]:
        tip = (self._d + self.gain * (self.p0 + s * self._d - r.x)) / self.length
        return tip if self.method == "min-norm" else np.r_[tip, np.zeros(3)]

    def _pinv(self, A: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        U, sv, Vt = np.linalg.svd(A, full_matrices=False)
        k = self.rank
        return (Vt[:k].T / sv[:k]) @ U[:, :k].T, float(sv[k - 1])

    def _generic_rank(self, y0: NDArray[np.float64]) -> int:
        rng = np.random.default_rng(0)
        ranks = []
        for k in range(4):
            y = y0.copy()
            if k:
                y[:self.body.nm] += rng.normal(0.0, 0.05, self.body.nm)
            try:
                sv = np.linalg.svd(self._rows(y).A, compute_uv=False)
            except PlanningError:  # a closed chain that does not close there: another nearby configuration
                continue
            ranks.append(int(np.sum(sv > 1e-9 * sv[0])))
        self._rows(y0)  # back to the start's assembly
        return max(ranks)

    def _ydot(self, y: NDArray[np.float64], r: _Rows, f: NDArray[np.float64]) -> NDArray[np.float64]:
        if not self.floating:
            return f
        assert r.B is not None
        vb = r.B @ f
        pose = _pose(y[self.body.nm:])
        R = pin.Quaternion(pose[6], pose[3], pose[4], pose[5]).toRotationMatrix()
        return np.r_[f, R @ vb[:3], _quat_rate(pose[3:], vb[3:])]

    def _rate(self, s: float, y: NDArray[np.float64]) -> tuple[NDArray[np.float64], _Rows, NDArray[np.float64],
                                                               float, float]:
        """``dqm/ds``, the rows, the pseudo-inverse, the smallest kept singular value and the residual."""
        r = self._rows(y)
        P, sigma = self._pinv(r.A)
        b = self._rhs(r, s)
        f = P @ b
        res = float(np.linalg.norm(r.A @ f - b)) / max(float(np.linalg.norm(b)), 1e-300)
        return f, r, P, sigma, res

    def _flow(self, s: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        f, r, _, _, _ = self._rate(s, y)
        return self._ydot(y, r, f)

    # ------------------------------------------------------------------ integrating
    def _integrate(self) -> None:
        from scipy.integrate import DOP853, OdeSolution

        y0 = self.y0
        _, _, _, sigma0, res0 = self._rate(0.0, y0)
        self._check_point(0.0, y0, sigma0, res0)
        solver = DOP853(self._flow, 0.0, y0, 1.0, rtol=PATH_RTOL, atol=1e-2 * PATH_RTOL)
        ts, interps = [0.0], []
        while solver.status == "running":
            t_old = solver.t
            try:
                message = solver.step()
            except PlanningError as exc:
                raise self._where(t_old, self._cache, f"a closed chain that does not close ({exc})") from None
            if solver.status == "failed":
                raise self._where(t_old, self._cache, f"a rate the integration cannot follow ({message}), as at a "
                                  "rank loss")
            dense = solver.dense_output()
            for j in range(1, _STEP_CHECKS + 1):
                sj = t_old + (solver.t - t_old) * j / _STEP_CHECKS
                _, _, _, sigma, res = self._rate(sj, dense(sj))
                self._check_point(sj, dense(sj), sigma, res, dense, t_old)
            ts.append(solver.t)
            interps.append(dense)
            self.steps += 1
        self._solution = OdeSolution(np.array(ts), interps)

    def _check_point(self, s: float, y: NDArray[np.float64], sigma: float, res: float, dense: Any = None,
                     s_prev: float = 0.0) -> None:
        """Refuse, at the first ``s`` it happens, a rank loss, a residual or a joint limit broken."""
        self.sigma_min = min(self.sigma_min, sigma)
        bad = self._fault(s, y, sigma, res)
        if bad is None:
            return
        if dense is not None:  # locate it between the last good point and this one
            lo, hi = s_prev, s
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                _, _, _, sg, rs = self._rate(mid, dense(mid))
                if self._fault(mid, dense(mid), sg, rs) is None:
                    lo = mid
                else:
                    hi = mid
            s, y = hi, dense(hi)
            _, _, _, sigma, res = self._rate(s, y)
            bad = self._fault(s, y, sigma, res) or bad
        raise self._where(s, self._full(y), bad)

    def _fault(self, s: float, y: NDArray[np.float64], sigma: float, res: float) -> str | None:
        if not sigma >= self.rank_tol:
            rows = "the tip rows" if self.method == "min-norm" else "the tip and momentum rows"
            return (f"a rank loss of the combined Jacobian ({rows}: smallest scaled singular value {sigma:.2g} < "
                    f"{self.rank_tol:.2g}): the tip cannot follow the line there"
                    + ("" if self.method == "min-norm" else " without reaction"))
        if not res <= RESIDUAL_TOLERANCE:
            return (f"a direction the point cannot move in (the rows have rank {self.rank} of {self.rows}, and the "
                    f"line's rate leaves {res:.2g} of itself unmet)")
        return _limit_fault(self.body, self._full(y))

    def _where(self, s: float, q: NDArray[np.float64], what: str) -> PlanningError:
        p = self.p0 + s * self._d
        joints = shown(np.round(self.body.moving_values(q), 4))
        return PlanningError(
            f"the {self.method} straight line of {self.frame} from {_xyz(self.p0)} to {_xyz(self.p1)} m reaches "
            f"{what} at s = {s:.4f} (tip point {_xyz(p)} m, moving joints {joints} rad); stop before it or "
            "choose another start configuration")

    # ------------------------------------------------------------------ the path
    def state(self, s: float) -> NDArray[np.float64]:
        """The integrated state at ``s``: ``qm`` [rad or m], then the base pose (floating)."""
        return np.asarray(self._solution(min(max(float(s), 0.0), 1.0)), dtype=np.float64)

    def point(self, s: float) -> PathPoint:
        """Everything the timing and the checks need at ``s`` (see :class:`PathPoint`)."""
        y = self.state(s)
        f, r, P, _, _ = self._rate(s, y)
        ydot = self._ydot(y, r, f)
        # the rows' derivative along the flow, central differences of 4th order
        h = 1e-3 / max(1.0, float(np.max(np.abs(ydot))))
        A = {k: self._rows(y + k * h * ydot).A for k in (-2, -1, 1, 2)}
        dA = (A[-2] - 8.0 * A[-1] + 8.0 * A[1] - A[2]) / (12.0 * h)
        r = self._rows(y)  # back at y (the assembly cache and the body's data)
        b = self._rhs(r, s)
        db = self.gain * (self._d - r.J @ f) / self.length
        if self.method == "rns":
            db = np.r_[db, np.zeros(3)]
        A0 = r.A
        eye_n, eye_m = np.eye(A0.shape[1]), np.eye(A0.shape[0])
        dP = (-P @ dA @ P + P @ P.T @ dA.T @ (eye_m - A0 @ P) + (eye_n - P @ A0) @ dA.T @ P.T @ P)
        df = dP @ b + P @ db
        c = self.body.passive_bias(r.q, np.r_[np.zeros(6), r.S @ f])
        return PathPoint(float(s), r.q, f, df, r.S, r.B, c, r.x)


@dataclass(frozen=True)
class PathPoint:
    """The path at one ``s`` (rates per unit ``s``).

    Attributes:
        s: The path parameter [-].
        q: The full configuration (the planner's base pose on a floating base).
        f: ``dqm/ds`` [rad or m].
        df: ``d2qm/ds2`` [rad or m].
        S: The velocity map of the closures (arm joints' rates ``S f``).
        B: The base velocity map (floating; ``v_b = B f``), else None.
        c: The arm joints' accelerations at zero ``d2qm/ds2`` [per unit s^2] (the closures' bias).
        x: The point's position (planner's) [m].
    """

    s: float
    q: NDArray[np.float64]
    f: NDArray[np.float64]
    df: NDArray[np.float64]
    S: NDArray[np.float64]
    B: NDArray[np.float64] | None
    c: NDArray[np.float64]
    x: NDArray[np.float64]


def _units(body: Multibody, joint: str) -> tuple[str, str]:
    """A joint's position and effort units: ``("m", "N")`` for a prismatic joint, else ``("rad", "N m")``."""
    kind = body.model.joints[body.model.getJointId(joint)].shortname()
    return ("m", "N") if kind.startswith(("JointModelP", "JointModelPrismatic")) else ("rad", "N m")


def _skew(v: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _xyz(p: ArrayLike) -> str:
    a = np.asarray(p, dtype=float)
    return "(" + ", ".join(f"{v:.4f}" for v in a) + ")"


def _reach(body: Multibody, fid: int, offset: NDArray[np.float64]) -> float:
    """The sum of the joint offsets from the root to the frame, and the point's offset [m] (at least 1 mm)."""
    model = body.model
    frame = model.frames[fid]
    total = float(np.linalg.norm(frame.placement.translation)) + float(np.linalg.norm(offset))
    j = frame.parentJoint
    while j > 1:
        total += float(np.linalg.norm(model.jointPlacements[j].translation))
        j = model.parents[j]
    return max(total, 1e-3)


def _arm_joints(body: Multibody) -> list[tuple[str, int, int, int]]:
    """``(name, idx_q, idx_v, nq)`` of the arm's joints (moving and passive)."""
    model = body.model
    return [(model.names[j], model.joints[j].idx_q, model.joints[j].idx_v, model.joints[j].nq)
            for j in range(2, model.njoints)]


def _limit_fault(body: Multibody, q: NDArray[np.float64]) -> str | None:
    model = body.model
    for name, iq, _, nq in _arm_joints(body):
        if nq != 1:  # continuous: no position limit
            continue
        lo, hi = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
        if lo < -1e300 and hi > 1e300:
            continue
        if not lo - 1e-12 <= q[iq] <= hi + 1e-12:
            return f"joint {name}'s URDF limits [{lo:.6g}, {hi:.6g}] (it would be at {q[iq]:.6g})"
    return None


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
    for _, _, iv, _ in _arm_joints(body):
        lim = float(model.velocityLimit[iv])
        if 0 < lim < 1e300:
            v_cols.append(iv - 6)
            v_lim.append(lim)
    return (np.array(e_cols, dtype=np.intp), np.array(e_lim), np.array(v_cols, dtype=np.intp), np.array(v_lim))


def tip_line(body: Multibody, qm_start: ArrayLike, goal: ArrayLike, frame: str, offset: ArrayLike = (0.0, 0.0, 0.0),
             method: str = "rns", gain: float = DEFAULT_GAIN, rank_tol: float = RANK_TOLERANCE) -> TipLine:
    """The joint path of the straight line of ``frame``'s point from where it is at ``qm_start`` to ``goal``.

    Args:
        body: The arm, on a fixed base or a floating one (gravity off).
        qm_start: The moving joints' start values [rad or m], in ``body.joints``'s order.
        goal: The goal ``(x, y, z)`` in the inertial frame [m].
        frame: A link (or frame) of the arm.
        offset: The point in that frame [m] (default its origin).
        method: ``"rns"`` (momentum rows kept zero) or ``"min-norm"`` (the tip rows alone).
        gain: Feedback gain on the tip's distance from the line [1/unit s], >= 0.
        rank_tol: Smallest admitted singular value of the scaled rows [-].

    Raises:
        PlanningError: A bad input; a start outside the URDF's limits; a line that meets a rank loss, a direction
            the point cannot move in, or a joint limit (named with ``s``, the tip point and the joints).
        ParamsError: A floating base with gravity on.
    """
    method = choice(method, "method", METHODS)
    if not isinstance(body, Multibody):
        raise PlanningError(f"body is a {type(body).__name__}; give a zrm_pin.multibody.Multibody")
    if body.base == "floating" and body.gravity_on:
        raise ParamsError("gravity", "on", "a floating base is planned in free flight (its momentum is kept only "
                          "without gravity); build the arm with gravity off")
    qm0 = reals(qm_start, "qm_start", PlanningError, "rad or m", fix="give finite joint values")
    if qm0.shape != (body.nm,):
        raise PlanningError(f"the start has {qm0.size} values; give one per moving joint ({body.nm}: "
                            f"{', '.join(body.joints)})")
    p1 = reals(goal, "goal", PlanningError, "m", fix="give three finite coordinates X Y Z [m]")
    if p1.shape != (3,):
        raise PlanningError(f"the goal has {p1.size} values; give three coordinates X Y Z [m]")
    off = reals(offset, "offset", PlanningError, "m", fix="give three finite coordinates [m]")
    if off.shape != (3,):
        raise PlanningError(f"the offset has {off.size} values; give three coordinates [m] in {frame}'s frame")
    k_gain = finite(gain, "gain")
    tol = finite(rank_tol, "rank_tol")
    if k_gain < 0 or tol <= 0:
        raise PlanningError("gain must be >= 0 and rank_tol > 0; give e.g. gain = 50 and rank_tol = 1e-3")
    why = _limit_fault(body, body.configuration(qm0))
    if why:
        raise PlanningError(f"the start configuration {shown(qm0)} is outside {why}; give a start within the "
                            "URDF's limits")
    line = TipLine(body, frame, off, method, qm0, p1, k_gain, tol)
    line._integrate()
    return line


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
            att = np.linalg.norm(self.base_rotation, axis=1)
            out |= {"base_attitude_peak": float(att.max()), "base_attitude_final": float(att[-1]),
                    "base_rotation_final": self.base_rotation[-1].tolist(),
                    "base_position_final": self.base_position[-1].tolist(),
                    "attitude_tolerance": ATTITUDE_TOLERANCE}
        else:
            assert self.wrench is not None and self.momentum_wrench is not None and self.gravity_wrench is not None
            out |= {"peak_base_moment": float(np.max(np.linalg.norm(self.momentum_wrench[:, 3:], axis=1))),
                    "peak_base_force": float(np.max(np.linalg.norm(self.momentum_wrench[:, :3], axis=1))),
                    "peak_gravity_moment": float(np.max(np.linalg.norm(self.gravity_wrench[:, 3:], axis=1))),
                    "peak_total_base_moment": float(np.max(np.linalg.norm(self.wrench[:, 3:], axis=1))),
                    "reactionless_tolerance": MOMENT_TOLERANCE}
        out["frames"] = _FRAMES
        return out

    def csv(self) -> str:
        """The samples as CSV: t, s, the moving joints' q, qd, qdd, tau (rad and N m, or m and N for a prismatic
        joint), the tip, then the base wrench (fixed) or the base's position and rotation vector (floating); each
        header ``name [unit]``."""
        names = self.body.joints
        units = [_units(self.body, n) for n in names]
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


#: The frames and conventions of the summary.
_FRAMES = ("inertial frame: the base frame at the start (world, z up unless the URDF says otherwise); points, the "
           "base position and rotation vectors (log R, rad) in it; the fixed base's wrench is what the arm puts on "
           "the base, at the base frame's origin, in the base frame: peak_base_moment and peak_base_force are the "
           "motion's (momentum) part, peak_gravity_moment the weight's")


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
    if isinstance(grid_points, bool) or not isinstance(grid_points, (int, np.integer)) \
            or not 11 <= int(grid_points) <= 2001:
        raise TimingError(f"grid_points = {shown(grid_points)}; give a whole number from 11 to 2001")
    line = tip_line(body, qm_start, goal, frame, offset, method, gain, rank_tol)
    e_cols, e_lim, v_cols, v_lim = _limits(body)
    timed: TimedGrid | None = None
    if T is None:
        grid = np.linspace(0.0, 1.0, int(grid_points))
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
        poses = _base_poses(line, s)
        q = plan.q.copy()
        q[:, :7] = poses
        plan.q = q
        plan.base_position = poses[:, :3] - poses[0, :3]
        plan.base_rotation = np.array([pin.log3(pin.Quaternion(p[6], p[3], p[4], p[5]).toRotationMatrix())
                                       for p in poses])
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


def _base_poses(line: TipLine, s: NDArray[np.float64]) -> NDArray[np.float64]:
    """The floating base's pose at ``s`` from the joint path alone: its velocity from the momentum
    (:meth:`~zrm_pin.multibody.Multibody.base_velocity`, the centroidal map) integrated from the identity."""
    from scipy.integrate import solve_ivp

    body = line.body

    def rate(si: float, pose: NDArray[np.float64]) -> NDArray[np.float64]:
        y = line.state(si)
        f = line._rate(si, y)[0]
        q = np.array(line._cache)
        q[:7] = _pose(pose)
        vb = body.base_velocity(q, f)
        unit = _pose(pose)
        R = pin.Quaternion(unit[6], unit[3], unit[4], unit[5]).toRotationMatrix()
        return np.r_[R @ vb[:3], _quat_rate(unit[3:], vb[3:])]

    start = np.r_[np.zeros(3), 0.0, 0.0, 0.0, 1.0]
    sol = solve_ivp(rate, (0.0, 1.0), start, method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    if not sol.success:
        raise PlanningError(f"the base's pose could not be integrated along the line ({sol.message})")
    return np.array([_pose(sol.sol(float(si))) for si in s])
