"""The joint path of a straight tip line of any arm from its URDF: the rows, their integration, the path's points.

:func:`tip_line` gives the joint path (:class:`TipLine`) of the straight line of a point of a link (its frame's
origin, or a point ``offset`` in it) from where it is at the start configuration to a goal, in the inertial frame.
The path solves, in the path parameter ``s`` in [0, 1], the rows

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
refused where the smallest kept singular value falls below :data:`RANK_TOLERANCE`, where the rows leave part of
the line's rate unmet, or where a joint (moving or passive) leaves its URDF position limits
(:func:`~zrm_pin.multibody.motion.limit_fault`).

Accuracy. The path is integrated by DOP853 with error control (:data:`PATH_RTOL`), the base pose (floating) along
with the joints, and the tip kept on the line by the feedback ``gain``. ``dqm/ds`` is the rows' solution at the
integrated configuration itself, so the momentum rows are zero at rounding whatever the time scaling; ``d2qm/ds2``
is its exact derivative along the flow (the derivative of the least-norm solution, the rows' own derivative by
central differences of fourth order), so ``q(t), qd(t), qdd(t)`` are one motion (:meth:`TipLine.point`).

Frames: the inertial frame is the base frame at the start (the world, the base at the identity); positions [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import choice, finite, reals, shown
from ..errors import PlanningError
from .body import Multibody
from .motion import a_multibody, free_flight, limit_fault, moving_values
from .pose import normalized, pose_rate

__all__ = ["DEFAULT_GAIN", "METHODS", "PATH_RTOL", "RANK_TOLERANCE", "RESIDUAL_TOLERANCE", "PathPoint", "TipLine",
           "tip_line"]

#: The methods: the reaction null space (momentum rows kept zero), or the tip rows alone.
METHODS = ("rns", "min-norm")

#: Feedback gain on the tip's distance from the line [1/unit s].
DEFAULT_GAIN = 5.0

#: Smallest singular value of the scaled rows below which the line is refused [-].
RANK_TOLERANCE = 1e-3

#: Relative error tolerance of the path's integration (absolute: a hundredth of it, in rad or m).
PATH_RTOL = 1e-11
#: Largest residual of the rows' solution (relative): above it the line asks for a motion the arm cannot make.
RESIDUAL_TOLERANCE = 1e-6

#: Points of each integration step at which the joint limits and the rank are checked.
_STEP_CHECKS = 4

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
        q = self.body.configuration(qm, guess=self._cache, base_pose=normalized(y[self.body.nm:]) if self.floating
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
        return np.r_[f, pose_rate(y[self.body.nm:], r.B @ f)]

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
        fault = limit_fault(self.body, _arm_values(self.body, self._full(y)))
        return None if fault is None else f"a joint limit ({fault})"

    def _where(self, s: float, q: NDArray[np.float64], what: str) -> PlanningError:
        p = self.p0 + s * self._d
        joints = shown(np.round(self.body.moving_values(q), 4))
        return PlanningError(
            f"the {self.method} straight line of {self.frame} from {_xyz(self.p0)} to {_xyz(self.p1)} m reaches "
            f"{what} at s = {s:.4f} (tip point {_xyz(p)} m, moving joints {joints} rad); stop before it or "
            "choose another start configuration")

    # ------------------------------------------------------------------ the path
    def base_rate(self, s: float, pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """The floating base's velocity per unit ``s`` (6,), in its own frame, at ``s`` of the integrated path with
        the base at ``pose`` (7,): the centroidal map's (:meth:`~zrm_pin.multibody.Multibody.base_velocity`),
        apart from the rows' own map ``B``."""
        y = self.state(s)
        f = self._rate(s, y)[0]
        q = np.array(self._cache)
        q[:7] = pose
        return self.body.base_velocity(q, f)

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


def _arm_values(body: Multibody, q: NDArray[np.float64]) -> list[tuple[str, float]]:
    """``(name, value)`` of the arm's one-coordinate joints (moving and passive) in the full configuration ``q``."""
    model = body.model
    return [(model.names[j], float(q[model.joints[j].idx_q])) for j in range(2, model.njoints)
            if model.joints[j].nq == 1]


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
    free_flight(a_multibody(body, PlanningError))
    qm0 = moving_values(body, qm_start, "the start (--from)")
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
    why = limit_fault(body, _arm_values(body, body.configuration(qm0)))
    if why:
        raise PlanningError(f"the start configuration {shown(qm0)}: {why}; give a start within the URDF's limits")
    line = TipLine(body, frame, off, method, qm0, p1, k_gain, tol)
    line._integrate()
    return line


