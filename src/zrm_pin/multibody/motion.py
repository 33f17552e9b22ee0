"""The joint line of an arm's moving joints, its time profiles, and the checks of a motion request.

The motion is the straight joint line ``qm(t) = q0 + (q1 - q0) s(t / T)`` of the moving joints
(:class:`JointMotion`), with the quintic rest-to-rest profile ``s = 10 tau^3 - 15 tau^4 + 6 tau^5``, ``tau = t / T``
(the default, :class:`~zrm_pin.timing.QuinticScaling`), or the linear one ``s = tau`` (constant rates, starting
and stopping at once). :func:`joint_motion` checks a request and returns the line: one finite value per moving
joint at each end, inside the joints' URDF position limits (:func:`limit_fault`, the one check of those limits
in this layer: a joint line between two admissible ends stays inside them), a positive duration of at most
:data:`MAX_DURATION` and a known profile. :func:`free_flight` refuses a floating base in gravity.

Units: joint values [rad, or m for a prismatic joint], times [s].
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import ErrorClass, choice, params_error, positive, reals, shown
from ..errors import PlanningError, TimingError
from .body import Multibody

__all__ = ["DEFAULT_DURATION", "MAX_DURATION", "PROFILES", "JointMotion", "a_multibody", "free_flight", "joint_motion",
           "limit_fault", "moving_values", "within_limits"]

#: The time profiles of a joint motion: rest to rest (the default), or constant rates.
PROFILES = ("quintic", "linear")

#: Travel time of a motion when none is given [s].
DEFAULT_DURATION = 2.0

#: Longest travel time taken [s] (an hour).
MAX_DURATION = 3600.0

#: How far past a URDF position limit a value may be and still count as on it [rad or m] (rounding).
LIMIT_SLACK = 1e-12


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


def limit_fault(body: Multibody, values: Iterable[tuple[str, float]]) -> str | None:
    """The first of the ``(joint, value)`` pairs outside the joint's URDF position limits, said in words
    (``"joint 'j' = 3 is outside its URDF limits [-2.9, 2.9] rad"``), or None when all are inside.

    A continuous joint has no limits, and neither has a joint whose range is empty (``lower >= upper``, as a
    ``<limit>`` without ``lower`` and ``upper`` gives).
    """
    model = body.model
    for name, value in values:
        j = model.joints[model.getJointId(name)]
        if j.nq != 1:
            continue
        lo, hi = float(model.lowerPositionLimit[j.idx_q]), float(model.upperPositionLimit[j.idx_q])
        if lo < hi and not lo - LIMIT_SLACK <= value <= hi + LIMIT_SLACK:
            return (f"joint {name!r} = {value:.6g} is outside its URDF limits [{lo:.6g}, {hi:.6g}] "
                    f"{body.unit(name)}")
    return None


def within_limits(body: Multibody, qm: NDArray[np.float64], what: str, error: ErrorClass = PlanningError) -> None:
    """Refuse moving-joint values ``qm`` [rad or m] outside the joints' URDF position limits (``what`` names
    them in the message)."""
    fault = limit_fault(body, zip(body.joints, (float(v) for v in qm), strict=True))
    if fault is not None:
        raise error(f"{what}: {fault}; give values inside them")


def a_multibody(value: object, error: ErrorClass | None = None) -> Multibody:
    """``value`` if it is a :class:`~zrm_pin.multibody.Multibody`, else refused in one line
    (:class:`~zrm_pin.errors.ParamsError` unless ``error`` is given)."""
    if not isinstance(value, Multibody):
        make = error or params_error("body", value)
        raise make(f"body = {shown(value)} is not a Multibody; build one with Multibody.from_urdf(path)")
    return value


def free_flight(body: Multibody, error: ErrorClass | None = None) -> None:
    """Refuse a floating base in gravity (:class:`~zrm_pin.errors.ParamsError` unless ``error`` is given)."""
    if body.base == "floating" and body.gravity_on:
        make = error or params_error("gravity", True)
        raise make("a floating base in gravity is in free fall, which this layer does not model (its momentum is "
                   "kept only without gravity); build the arm with gravity off (gravity=False, --gravity off)")


def joint_motion(body: Multibody, q_from: ArrayLike, q_to: ArrayLike, duration: float = DEFAULT_DURATION,
                 profile: str = "quintic", error: ErrorClass | None = None) -> JointMotion:
    """Check and return the straight joint line of ``body``'s moving joints from ``q_from`` to ``q_to``.

    Args:
        body: The arm.
        q_from: The moving joints' start values [rad or m], in ``body.joints``'s order.
        q_to: Their end values [rad or m].
        duration: The travel time ``T`` [s].
        profile: One of :data:`PROFILES`.
        error: The error class of every refusal but the profile's (default: PlanningError for the ends,
            TimingError for the duration).

    Raises:
        PlanningError: A configuration without one finite value per moving joint, or outside the joints' URDF
            position limits.
        TimingError: A duration that is not a positive number of at most :data:`MAX_DURATION` s.
        ChoiceError: An unknown profile.
    """
    profile = choice(profile, "profile", PROFILES)
    timing = error or TimingError
    T = positive(duration, "duration", "s", timing)
    if T > MAX_DURATION:
        raise timing(f"duration = {shown(duration)} s is more than {MAX_DURATION:g} s; give a shorter motion")
    ends = []
    for value, what in ((q_from, "the start (--from)"), (q_to, "the end (--to)")):
        q = moving_values(body, value, what, error or PlanningError)
        within_limits(body, q, what, error or PlanningError)
        ends.append(q)
    return JointMotion(ends[0], ends[1], T, profile)


def moving_values(body: Multibody, value: ArrayLike, what: str, error: ErrorClass = PlanningError
                  ) -> NDArray[np.float64]:
    """``value`` as one finite value per moving joint [rad or m], in ``body.joints``'s order (``what`` names it)."""
    q = reals(value, what, error, "rad or m", bound=None, fix="give one finite value per moving joint [rad or m]")
    if q.shape != (body.nm,):
        raise error(f"{what} has {q.size} value{'s' * (q.size != 1)}; give one per moving joint "
                    f"({body.nm}: {', '.join(body.joints)})")
    return q
