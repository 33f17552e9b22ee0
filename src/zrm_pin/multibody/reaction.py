"""The reaction of a joint motion: the wrench it puts on a held base, or the pose it leaves a free one in.

The motion is the straight joint line of the moving joints (:class:`~zrm_pin.multibody.motion.JointMotion`,
quintic rest to rest by default, or linear: constant rates, starting and stopping at once, the impulses of those
two jumps not in the samples). :func:`reaction` answers for the arm's base (:class:`~zrm_pin.multibody.Multibody`):

* **Fixed base** (held at the identity, at rest): the base wrench at each sample
  (:meth:`~zrm_pin.multibody.Multibody.base_wrench`), what the arm puts on its base at the base frame's origin (the
  root link's frame), in the base frame, force [N] then moment [N m]; split exactly into the momentum part (the
  rate of the arm's momentum) and the gravity part (its weight). The peaks are the norms' largest values.
* **Floating base** (zero total momentum at the start, no external wrench, gravity off: a base in gravity is in
  free fall, which this does not model, and is refused): the base's velocity is the one that keeps the total
  momentum zero (:meth:`~zrm_pin.multibody.Multibody.base_velocity`), linear in the joint rates,
  ``v_b = B(qm) dqm/dt``. So the base pose is a function of the path alone, whatever the timing:
  ``dX/ds = X B(qm(s)) (q1 - q0)`` on SE(3), integrated in the path parameter ``s`` from 0 to 1
  (:func:`~zrm_pin.multibody.pose.integrate_pose`: DOP853 with error control); the samples in time are read
  from its dense output at ``s(t)``.

Frames (:data:`FRAMES` says them in the summary): the *base frame* is the root link's frame; the *inertial
frame* is the base frame at ``t = 0``. On a floating base ``R(t)`` is the base's orientation and ``p(t)`` its
origin in the inertial frame; ``base_rotation`` is the rotation vector ``log R(t)`` [rad] (its norm, the
attitude, the angle turned), ``base_position`` is ``p(t)`` [m], the displacement of the base frame's origin.

Checks the result carries: on a floating base the total momentum at the samples (Pinocchio's centroidal momentum
of the full state; ``momentum_drift``, :func:`~zrm_pin.multibody.figures.momentum_drift`: its largest change
over the peak of the bodies' momenta added in magnitude), and the system CM's
largest displacement (``cm_drift`` [m], zero in exact arithmetic: it measures the integrated position).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import MAX_SAMPLES, count, params_error
from ..errors import SimulationError
from ..files import csv_text
from .body import Multibody
from .figures import frames_text, gross_momentum, momentum_drift, pose_figures, wrench_peaks
from .motion import DEFAULT_DURATION, PROFILES, JointMotion, a_multibody, free_flight, joint_motion
from .pose import IDENTITY, integrate_pose, rotation_vector

__all__ = ["DEFAULT_DURATION", "DEFAULT_SAMPLES", "FRAMES", "PROFILES", "JointMotion", "Reaction", "joint_motion",
           "reaction"]

#: Samples in time of a reaction (both ends included) when none is given.
DEFAULT_SAMPLES = 401

#: What the figures of a reaction are, in which frames and units (the summary's ``frames``), by base.
FRAMES = {base: frames_text(base) for base in ("fixed", "floating")}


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
        change of the total momentum over the peak of the bodies' momenta added in magnitude, linear and angular,
        the larger) [-]; ``cm_drift`` (the system CM's largest displacement) [m]; ``base_mass`` [kg].
        """
        out: dict[str, Any] = {"base": self.base, "joints": list(self.joints), "q_from": self.motion.q0.tolist(),
                               "q_to": self.motion.q1.tolist(), "duration": self.motion.duration,
                               "profile": self.motion.profile, "samples": len(self.t),
                               "gravity": self.gravity.tolist()}
        if self.wrench is not None and self.momentum_wrench is not None and self.gravity_wrench is not None:
            out |= wrench_peaks(self.wrench, self.momentum_wrench, self.gravity_wrench)
        if self.base_rotation is not None and self.base_position is not None:
            moved = np.linalg.norm(self.base_position - self.base_position[0], axis=1)
            out |= pose_figures(self.base_rotation, self.base_position)
            out |= {"base_translation_final": float(moved[-1]), "base_translation_peak": float(moved.max()),
                    "momentum_drift": self.momentum_drift, "cm_drift": self.cm_drift, "base_mass": self.base_mass}
        out["frames"] = FRAMES[self.base]
        return out

    @property
    def momentum_drift(self) -> float | None:
        """The drift of the total momentum (:func:`~zrm_pin.multibody.figures.momentum_drift`: its largest change
        over the peak of the bodies' momenta added in magnitude, linear and angular, the larger) [-]; None on a
        fixed base."""
        if self.momentum is None or self.gross_momentum is None:
            return None
        return momentum_drift(self.momentum, self.gross_momentum)[0]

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
    motion = joint_motion(a_multibody(body), q_from, q_to, duration, profile)
    n = count(samples, "samples", 2, params_error("samples", samples), maximum=MAX_SAMPLES, what="samples")
    free_flight(body)
    t = np.linspace(0.0, motion.duration, n)
    qm, vm, am = motion.at(t)
    common = {"joints": body.joints, "units": body.units, "base": body.base,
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
        q[:7] = IDENTITY
        self.last = q
        return q

    def base_rate(self, s: float, pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """``dv_b/ds``: the base velocity in its own frame per unit path rate (linear [m], angular [rad])."""
        self.evaluations += 1
        return self.body.base_velocity(self.configuration(s), self.dq)


def _floating(body: Multibody, motion: JointMotion, t: NDArray[np.float64]) -> dict[str, Any]:
    """The base pose over time by integration in the path parameter, and the checks at the samples."""
    path = _Path(body, motion)
    s, sd, _ = (np.atleast_1d(x) for x in motion.scaling(t))
    poses = integrate_pose(path.base_rate, s, SimulationError, "the motion")
    n = len(t)
    rotation, velocity = np.empty((n, 3)), np.empty((n, 6))
    momentum, gross, cm = np.empty((n, 6)), np.empty((n, 2)), np.empty((n, 3))
    path.last = None
    for k in range(n):
        q = path.configuration(float(s[k]))
        q[:7] = poses[k]
        vm = path.dq * float(sd[k])
        v = np.concatenate([body.base_velocity(q, vm), body.velocity_map(q) @ vm])
        velocity[k] = v[:6]
        rotation[k] = rotation_vector(poses[k, 3:])
        momentum[k] = body.momentum(q, v)
        cm[k] = body.data.com[0]
        gross[k] = gross_momentum(body, q, v)
    return {"base_position": poses[:, :3].copy(), "base_rotation": rotation, "base_quaternion": poses[:, 3:].copy(),
            "base_velocity": velocity, "momentum": momentum, "gross_momentum": gross, "cm": cm,
            "evaluations": path.evaluations}
