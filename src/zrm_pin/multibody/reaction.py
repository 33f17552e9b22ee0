"""The reaction of a joint motion: the wrench it puts on a held base, or the pose it leaves a free one in.

The motion is the straight joint line ``qm(t) = q0 + (q1 - q0) s(t / T)`` of the moving joints
(:class:`JointMotion`), with the quintic rest-to-rest profile ``s = 10 tau^3 - 15 tau^4 + 6 tau^5`` (the default,
:class:`~zrm_pin.timing.QuinticScaling`) or the linear one ``s = tau`` (constant rates, starting and stopping at
once: the impulses of those two jumps are not in the samples). :func:`reaction` answers for the arm's base
(:class:`~zrm_pin.multibody.Multibody`):

* **Fixed base** (held at the identity, at rest): the base wrench at each sample
  (:meth:`~zrm_pin.multibody.Multibody.base_wrench`), what the arm puts on its base at the base frame's origin (the
  root link's frame), in the base frame, force [N] then moment [N m]; split exactly into the momentum part (the
  rate of the arm's momentum) and the gravity part (its weight). The peaks are the norms' largest values.
* **Floating base** (zero total momentum at the start, no external wrench, gravity off: a base in gravity is in
  free fall, which this does not model, and is refused): the base's velocity is the one that keeps the total
  momentum zero (:meth:`~zrm_pin.multibody.Multibody.base_velocity`), linear in the joint rates,
  ``v_b = B(qm) dqm/dt``. So the base pose is a function of the path alone, whatever the timing:
  ``dX/ds = X B(qm(s)) (q1 - q0)`` on SE(3), integrated in the path parameter ``s`` from 0 to 1 by
  ``scipy.integrate.solve_ivp`` (DOP853 with error control, :data:`RTOL`, :data:`ATOL`), the state the base
  position and its unit quaternion, renormalised at each evaluation; the samples in time are read from its dense
  output at ``s(t)``.

Frames (:data:`FRAMES` says them in the summary): the *base frame* is the root link's frame; the *inertial
frame* is the base frame at ``t = 0``. On a floating base ``R(t)`` is the base's orientation and ``p(t)`` its
origin in the inertial frame; ``base_rotation`` is the rotation vector ``log R(t)`` [rad] (its norm, the
attitude, the angle turned), ``base_position`` is ``p(t)`` [m], the displacement of the base frame's origin.

Checks the result carries: on a floating base the total momentum at the samples (Pinocchio's centroidal momentum
of the full state, relative to the bodies' momenta added in magnitude: ``momentum_drift``), and the system CM's
largest displacement (``cm_drift`` [m], zero in exact arithmetic: it measures the integrated position).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import MAX_SAMPLES, choice, count, params_error, positive, reals, shown
from ..errors import ParamsError, PlanningError, SimulationError
from ..files import csv_text
from .body import Multibody

__all__ = ["DEFAULT_DURATION", "DEFAULT_SAMPLES", "FRAMES", "PROFILES", "JointMotion", "Reaction", "reaction"]

#: The time profiles of a joint motion.
PROFILES = ("quintic", "linear")

#: Travel time of a motion when none is given [s].
DEFAULT_DURATION = 2.0

#: Longest travel time taken [s] (an hour).
MAX_DURATION = 3600.0

#: Samples in time of a reaction (both ends included) when none is given.
DEFAULT_SAMPLES = 401

#: The tolerances of the floating base's integration in the path parameter (relative; absolute [m, -]).
RTOL = 1e-12
ATOL = 1e-13

#: What the figures of a reaction are, in which frames and units (the summary's ``frames``).
FRAMES = {
    "fixed": ("base frame: the root link's frame, held at rest (the inertial frame); base wrench: what the arm "
              "puts on its base at the base frame's origin, in the base frame, force [N] then moment [N m], "
              "total = momentum part (rate of the arm's momentum) + gravity part (its weight); peaks are the "
              "largest norms over the samples"),
    "floating": ("inertial frame: the base frame (the root link's frame) at t = 0; base_rotation: the rotation "
                 "vector log R(t) [rad] of the base's orientation R(t) in the inertial frame (attitude: its "
                 "norm, the angle turned); base_position: the base frame's origin in the inertial frame [m]; "
                 "zero total momentum at the start, no external wrench, gravity off; momentum at the system CM, "
                 "inertial frame"),
}


@dataclass(frozen=True)
class JointMotion:
    """The straight joint line ``qm(t) = q0 + (q1 - q0) s(t / T)`` of an arm's moving joints.

    Attributes:
        q0: The start [rad or m], one value per moving joint.
        q1: The end [rad or m].
        duration: ``T`` [s].
        profile: ``"quintic"`` (rest to rest) or ``"linear"`` (constant rates).
    """

    q0: NDArray[np.float64]
    q1: NDArray[np.float64]
    duration: float
    profile: str = "quintic"

    def scaling(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``s`` [-], ``ds/dt`` [1/s] and ``d2s/dt2`` [1/s^2] at the times ``t`` [s] (clipped to [0, T])."""
        tt = np.asarray(t, dtype=np.float64)
        if self.profile == "quintic":
            from ..timing.trajectory import QuinticScaling

            return QuinticScaling(self.duration).evaluate(tt)
        tau = np.clip(tt, 0.0, self.duration) / self.duration
        return tau, np.full_like(tau, 1.0 / self.duration), np.zeros_like(tau)

    def at(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The moving joints' values, rates and accelerations at the times ``t`` [s], each (N, nm)."""
        s, sd, sdd = (np.atleast_1d(x) for x in self.scaling(t))
        dq = self.q1 - self.q0
        return self.q0 + np.outer(s, dq), np.outer(sd, dq), np.outer(sdd, dq)


@dataclass(frozen=True, eq=False)
class Reaction:
    """The reaction of a joint motion on an arm's base, over time (see the module).

    Attributes:
        joints: The moving joints, in the order of the columns of ``qm``.
        units: Each moving joint's unit (``"rad"`` or ``"m"``).
        base: ``"fixed"`` or ``"floating"``.
        motion: The joint motion.
        gravity: The gravity vector in the base frame [m/s^2].
        t: Sample times [s], (N,).
        qm, vm, am: The moving joints' values [rad or m], rates, accelerations, (N, nm).
        wrench: Fixed base: the base wrench ``[f; n]`` [N, N m], (N, 6); None on a floating base.
        momentum_wrench: Its momentum part, (N, 6), or None.
        gravity_wrench: Its gravity part, (N, 6), or None.
        base_position: Floating base: the base origin in the inertial frame [m], (N, 3); None on a fixed base.
        base_rotation: The rotation vector ``log R(t)`` [rad], (N, 3), or None.
        base_quaternion: The base orientation as a unit quaternion ``(x, y, z, w)``, (N, 4), or None.
        base_velocity: The base velocity in its own frame, linear [m/s] then angular [rad/s], (N, 6), or None.
        momentum: The total momentum at the system CM, inertial frame [kg m/s, kg m^2/s], (N, 6), or None.
        gross_momentum: The bodies' momenta added in magnitude (linear, angular about the system CM), (N, 2).
        cm: The system CM in the inertial frame [m], (N, 3), or None.
        base_mass: The base body's mass [kg].
        evaluations: Floating base: the base-velocity evaluations the integration took (0 on a fixed base).
    """

    joints: tuple[str, ...]
    units: tuple[str, ...]
    base: str
    motion: JointMotion
    gravity: NDArray[np.float64]
    t: NDArray[np.float64]
    qm: NDArray[np.float64]
    vm: NDArray[np.float64]
    am: NDArray[np.float64]
    wrench: NDArray[np.float64] | None = None
    momentum_wrench: NDArray[np.float64] | None = None
    gravity_wrench: NDArray[np.float64] | None = None
    base_position: NDArray[np.float64] | None = None
    base_rotation: NDArray[np.float64] | None = None
    base_quaternion: NDArray[np.float64] | None = None
    base_velocity: NDArray[np.float64] | None = None
    momentum: NDArray[np.float64] | None = None
    gross_momentum: NDArray[np.float64] | None = None
    cm: NDArray[np.float64] | None = field(default=None, repr=False)
    base_mass: float = 0.0
    evaluations: int = 0

    @property
    def base_attitude(self) -> NDArray[np.float64] | None:
        """The angle the base has turned, ``|log R(t)|`` [rad], (N,); None on a fixed base."""
        return None if self.base_rotation is None else np.linalg.norm(self.base_rotation, axis=1)

    def summary(self) -> dict[str, Any]:
        """The figures of ``zrm reaction --json`` (SI units; ``frames`` says the frames and conventions).

        Both bases: ``base``, ``joints``, ``q_from``, ``q_to`` [rad or m], ``duration`` [s], ``profile``,
        ``samples``, ``gravity`` [m/s^2, base frame]. Fixed base: ``peak_base_force`` [N] and ``peak_base_moment``
        [N m] (largest norms of the total), the same of the momentum part (``peak_momentum_force``,
        ``peak_momentum_moment``) and of the gravity part (``peak_gravity_force``, ``peak_gravity_moment``).
        Floating base: ``base_rotation_final`` (``log R(T)``, rad, inertial frame), ``base_attitude_final`` (its
        norm) and ``base_attitude_peak`` [rad]; ``base_position_final`` [m, inertial frame],
        ``base_translation_final`` and ``base_translation_peak`` (its norms) [m]; ``momentum_drift`` (the largest
        total momentum over the peak of the bodies' momenta added in magnitude, linear and angular, the larger)
        [-]; ``cm_drift`` (the system CM's largest displacement) [m]; ``base_mass`` [kg].
        """
        out: dict[str, Any] = {"base": self.base, "joints": list(self.joints), "q_from": self.motion.q0.tolist(),
                               "q_to": self.motion.q1.tolist(), "duration": self.motion.duration,
                               "profile": self.motion.profile, "samples": len(self.t),
                               "gravity": self.gravity.tolist()}
        if self.wrench is not None and self.momentum_wrench is not None and self.gravity_wrench is not None:
            for name, w in (("base", self.wrench), ("momentum", self.momentum_wrench),
                            ("gravity", self.gravity_wrench)):
                out[f"peak_{name}_force"] = float(np.linalg.norm(w[:, :3], axis=1).max())
                out[f"peak_{name}_moment"] = float(np.linalg.norm(w[:, 3:], axis=1).max())
        if self.base_rotation is not None and self.base_position is not None:
            attitude = np.linalg.norm(self.base_rotation, axis=1)
            moved = np.linalg.norm(self.base_position - self.base_position[0], axis=1)
            out |= {"base_rotation_final": self.base_rotation[-1].tolist(),
                    "base_attitude_final": float(attitude[-1]), "base_attitude_peak": float(attitude.max()),
                    "base_position_final": self.base_position[-1].tolist(),
                    "base_translation_final": float(moved[-1]), "base_translation_peak": float(moved.max()),
                    "momentum_drift": self.momentum_drift, "cm_drift": self.cm_drift, "base_mass": self.base_mass}
        out["frames"] = FRAMES[self.base]
        return out

    @property
    def momentum_drift(self) -> float | None:
        """The largest total momentum over the peak of the bodies' momenta added in magnitude, the larger of the
        linear and the angular [-]; None on a fixed base."""
        if self.momentum is None or self.gross_momentum is None:
            return None
        drifts = []
        for part, scale in ((self.momentum[:, :3], self.gross_momentum[:, 0]),
                            (self.momentum[:, 3:], self.gross_momentum[:, 1])):
            d, sc = float(np.linalg.norm(part, axis=1).max()), float(scale.max())
            drifts.append(d / sc if sc > 0 else (0.0 if d == 0 else math.inf))
        return max(drifts)

    @property
    def cm_drift(self) -> float | None:
        """The system CM's largest distance from where it starts [m]; None on a fixed base."""
        return None if self.cm is None else float(np.linalg.norm(self.cm - self.cm[0], axis=1).max())

    def csv(self) -> str:
        """The samples as CSV: ``t [s]``, each moving joint's value and rate, then the fixed base's wrench
        (total, momentum part, gravity part) or the floating base's position, rotation vector and quaternion."""
        names = [_column(j) for j in self.joints]
        header = ["t [s]"] + [f"q_{n} [{u}]" for n, u in zip(names, self.units, strict=True)] \
            + [f"qd_{n} [{u}/s]" for n, u in zip(names, self.units, strict=True)]
        columns: list[ArrayLike] = [self.t, self.qm, self.vm]
        if self.wrench is not None and self.momentum_wrench is not None and self.gravity_wrench is not None:
            for tag, w in (("", self.wrench), ("_momentum", self.momentum_wrench), ("_gravity", self.gravity_wrench)):
                header += [f"f{a}{tag} [N]" for a in "xyz"] + [f"n{a}{tag} [N m]" for a in "xyz"]
                columns.append(w)
        if self.base_position is not None and self.base_rotation is not None and self.base_quaternion is not None:
            header += [f"base_{a} [m]" for a in "xyz"] + [f"base_r{a} [rad]" for a in "xyz"] \
                + [f"base_q{a} [-]" for a in "xyzw"]
            columns += [self.base_position, self.base_rotation, self.base_quaternion]
        return csv_text(header, columns)


def _column(name: str) -> str:
    """A joint's name as a CSV column name (letters, digits, ``_``)."""
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def joint_motion(body: Multibody, q_from: ArrayLike, q_to: ArrayLike, duration: float = DEFAULT_DURATION,
                 profile: str = "quintic") -> JointMotion:
    """Check and return the straight joint line of ``body``'s moving joints from ``q_from`` to ``q_to``.

    Raises:
        PlanningError: A configuration without one finite value per moving joint, or outside the joints' URDF
            position limits.
        TimingError: A duration that is not a positive number of at most :data:`MAX_DURATION` s.
        ChoiceError: An unknown profile.
    """
    from ..errors import TimingError

    profile = choice(profile, "profile", PROFILES)
    T = positive(duration, "duration", "s", TimingError)
    if T > MAX_DURATION:
        raise TimingError(f"duration = {shown(duration)} s is more than {MAX_DURATION:g} s; give a shorter motion")
    ends = []
    for value, what in ((q_from, "the start (--from)"), (q_to, "the end (--to)")):
        q = reals(value, what, PlanningError, "rad or m", fix="give one finite value per moving joint [rad or m]")
        if q.shape != (body.nm,):
            raise PlanningError(f"{what} has {q.size} value{'s' * (q.size != 1)}; give one per moving joint "
                                f"({body.nm}: {', '.join(body.joints)})")
        _within_limits(body, q, what)
        ends.append(q)
    return JointMotion(ends[0], ends[1], T, profile)


def _within_limits(body: Multibody, q: NDArray[np.float64], what: str) -> None:
    """Refuse a configuration outside the URDF position limits of a moving joint (continuous joints have none)."""
    model = body.model
    for name, value in zip(body.joints, q, strict=True):
        j = model.joints[model.getJointId(name)]
        if j.nq != 1:
            continue
        lo, hi = float(model.lowerPositionLimit[j.idx_q]), float(model.upperPositionLimit[j.idx_q])
        if lo < hi and not lo - 1e-12 <= value <= hi + 1e-12:
            raise PlanningError(f"{what}: joint {name} = {value:.6g} is outside its URDF limits [{lo:.6g}, {hi:.6g}] "
                                f"{_unit(body, name)}; give a value inside them")


def _unit(body: Multibody, name: str) -> str:
    """``"m"`` for a prismatic joint, ``"rad"`` otherwise."""
    return "m" if "Prismatic" in body.model.joints[body.model.getJointId(name)].shortname() else "rad"


def reaction(body: Multibody, q_from: ArrayLike, q_to: ArrayLike, duration: float = DEFAULT_DURATION,
             profile: str = "quintic", samples: int = DEFAULT_SAMPLES) -> Reaction:
    """The reaction of the joint line from ``q_from`` to ``q_to`` on ``body``'s base (see the module).

    Args:
        body: The arm, on its fixed or floating base.
        q_from: The moving joints' start values [rad or m], in ``body.joints``'s order.
        q_to: Their end values [rad or m].
        duration: The travel time ``T`` [s].
        profile: ``"quintic"`` (rest to rest, the default) or ``"linear"``.
        samples: Samples in time, both ends included (2 to :data:`~zrm_pin._checks.MAX_SAMPLES`).

    Raises:
        PlanningError: Bad end configurations (counts, limits), or a closed chain that cannot follow the line.
        TimingError: A bad duration.
        ParamsError: A floating base with gravity on, or a bad sample count.
        SimulationError: The floating base's integration failed.
    """
    if not isinstance(body, Multibody):
        raise ParamsError("body", body, f"body = {shown(body)} is not a Multibody; give Multibody.from_urdf(...)")
    motion = joint_motion(body, q_from, q_to, duration, profile)
    n = count(samples, "samples", 2, params_error("samples", samples), maximum=MAX_SAMPLES, what="samples")
    if body.base == "floating" and body.gravity_on:
        raise ParamsError("gravity", True, "a floating base in gravity is in free fall, which the reaction does not "
                          "model; turn gravity off (--gravity off) on a floating base")
    t = np.linspace(0.0, motion.duration, n)
    qm, vm, am = motion.at(t)
    common = {"joints": body.joints, "units": tuple(_unit(body, j) for j in body.joints), "base": body.base,
              "motion": motion, "gravity": np.asarray(body.model.gravity.linear, dtype=np.float64).copy(), "t": t,
              "qm": qm, "vm": vm, "am": am, "base_mass": float(body.base_inertia.mass)}
    if body.base == "fixed":
        return Reaction(**common, **_fixed(body, qm, vm, am))
    return Reaction(**common, **_floating(body, motion, t))


def _fixed(body: Multibody, qm: NDArray[np.float64], vm: NDArray[np.float64],
           am: NDArray[np.float64]) -> dict[str, Any]:
    """The base wrench at each sample, total and its two parts, each (N, 6)."""
    total, momentum, gravity = (np.empty((len(qm), 6)) for _ in range(3))
    guess = None
    for k in range(len(qm)):
        q, v, a = body.state(qm[k], vm[k], am[k], guess=guess)
        w = body.base_wrench(q, v, a)
        total[k], momentum[k], gravity[k] = w.total, w.momentum, w.gravity
        guess = q
    return {"wrench": total, "momentum_wrench": momentum, "gravity_wrench": gravity}


class _Path:
    """The arm's configurations along the joint line at the base's identity pose, followed from the last one
    asked (so a closed chain keeps its assembly), and the base velocity per unit of ``s``."""

    def __init__(self, body: Multibody, motion: JointMotion) -> None:
        self.body, self.motion = body, motion
        self.dq = motion.q1 - motion.q0
        self.last: NDArray[np.float64] | None = None
        self.evaluations = 0

    def configuration(self, s: float) -> NDArray[np.float64]:
        q = self.body.configuration(self.motion.q0 + s * self.dq, guess=self.last)
        q[:7] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        self.last = q
        return q

    def base_rate(self, s: float) -> NDArray[np.float64]:
        """``dv_b/ds``: the base velocity in its own frame per unit path rate (linear [m], angular [rad])."""
        self.evaluations += 1
        return self.body.base_velocity(self.configuration(s), self.dq)


def _quaternion_rate(quat: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
    """``d(x, y, z, w)/ds = 1/2 quat * (w, 0)``, the body-frame angular rate ``w``."""
    x, y, z, r = quat
    return 0.5 * np.array([r * w[0] + y * w[2] - z * w[1],
                           r * w[1] + z * w[0] - x * w[2],
                           r * w[2] + x * w[1] - y * w[0],
                           -(x * w[0] + y * w[1] + z * w[2])])


def _floating(body: Multibody, motion: JointMotion, t: NDArray[np.float64]) -> dict[str, Any]:
    """The base pose over time by integration in the path parameter, and the checks at the samples."""
    from scipy.integrate import solve_ivp

    path = _Path(body, motion)

    def rate(s: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        quat = y[3:] / np.linalg.norm(y[3:])
        vb = path.base_rate(min(max(s, 0.0), 1.0))
        R = pin.Quaternion(quat[3], quat[0], quat[1], quat[2]).toRotationMatrix()
        return np.concatenate([R @ vb[:3], _quaternion_rate(quat, vb[3:])])

    y0 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    with np.errstate(all="ignore"):
        sol = solve_ivp(rate, (0.0, 1.0), y0, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
    if not sol.success or not np.all(np.isfinite(sol.y)):
        raise SimulationError(f"the floating base's pose could not be integrated along the motion ({sol.message}); "
                              "keep the motion away from a singular closed chain")
    s, sd, _ = motion.scaling(t)
    s = np.atleast_1d(s)
    Y = sol.sol(s).T
    Y[0], Y[-1] = y0, sol.y[:, -1]  # the ends exactly as integrated
    quat = Y[:, 3:] / np.linalg.norm(Y[:, 3:], axis=1, keepdims=True)
    n = len(t)
    rotation, velocity = np.empty((n, 3)), np.empty((n, 6))
    momentum, gross, cm = np.empty((n, 6)), np.empty((n, 2)), np.empty((n, 3))
    path.last = None
    model, data = body.model, body.data
    for k in range(n):
        q = path.configuration(float(s[k]))
        q[:3], q[3:7] = Y[k, :3], quat[k]
        vm = path.dq * float(np.atleast_1d(sd)[k])
        v = np.concatenate([body.base_velocity(q, vm), body.velocity_map(q) @ vm])
        velocity[k] = v[:6]
        rotation[k] = pin.log3(pin.Quaternion(quat[k, 3], *quat[k, :3]).toRotationMatrix())
        momentum[k] = body.momentum(q, v)
        cm[k] = data.com[0]
        gross[k] = _gross_momentum(model, data, q, v, cm[k])
    return {"base_position": Y[:, :3].copy(), "base_rotation": rotation, "base_quaternion": quat,
            "base_velocity": velocity, "momentum": momentum, "gross_momentum": gross, "cm": cm,
            "evaluations": path.evaluations}


def _gross_momentum(model: pin.Model, data: pin.Data, q: NDArray[np.float64], v: NDArray[np.float64],
                    c: NDArray[np.float64]) -> tuple[float, float]:
    """The bodies' momenta added in magnitude: ``sum |p_i|`` [kg m/s] and ``sum |L_i|`` about ``c`` [kg m^2/s]."""
    pin.forwardKinematics(model, data, q, v)
    at_c = pin.SE3(np.eye(3), np.asarray(c, dtype=np.float64)).inverse()
    lin = ang = 0.0
    for j in range(1, model.njoints):
        f = (at_c * data.oMi[j]).act(model.inertias[j] * data.v[j])  # the body's momentum at c, inertial axes
        lin += math.sqrt(float(f.linear @ f.linear))
        ang += math.sqrt(float(f.angular @ f.angular))
    return lin, ang

