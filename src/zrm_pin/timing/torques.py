"""Motor torques along a trajectory: one evaluation of the inverse dynamics over many states.

The dynamics are a callable ``(q, qd, qdd) -> tau`` for one state [rad, rad/s, rad/s^2 -> N m], e.g.
``arm.robot.inverse_dynamics`` or ``functools.partial(zrm_pin.model.analytic.inverse_dynamics, params)``.
A callable that also has a ``batch(q, qd, qdd)`` method for (N, 3) arrays of states (as
:class:`zrm_pin.model.analytic.InverseDynamicsFunction` has) is evaluated through it, in one call; the
results equal the per-state calls to rounding. Without it, every state is one call. :func:`torques_at` is
that choice, made once for the whole of :mod:`zrm_pin.timing` (TOPPRA's torque coefficients, the only
other evaluation of many states, are in :mod:`zrm_pin.timing._toppra_backend`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import has_shape, per_motor, reals, state_rows
from ..errors import TimingError
from ._inputs import InverseDynamics, _batch_of, _times, _torques
from .trajectory import Trajectory


class MotorFriction:
    """Joint friction as the three motors feel it: ``tau_f(qd) = S^T (c sign(S qd) + v S qd)`` [N m].

    The tree's joint rates are linear in the motor rates, ``S qd`` (``S`` constant), so by virtual work the
    motors supply ``S^T`` of the joints' friction torques on top of the rigid-body torques. The sign is exact
    (the timing laws plan motions, where nothing sticks). On a path ``q(s)`` run forward (``sd > 0``) the joint
    rates have the signs of ``S q'(s)``: the Coulomb part is a function of s alone, ``S^T (c sign(S q'))``
    (:meth:`coulomb_along`, what TOPPRA's constant term takes), and the viscous part is ``V(s) sd`` with
    ``V(s) = S^T (v S q')`` (:meth:`viscous_gain`).

    Args:
        S: Map from the motor rates to the tree's joint rates, (n, 3) [-].
        coulomb: Coulomb friction torque at each tree joint [N m], (n,), >= 0.
        viscous: Viscous friction at each tree joint [N m s/rad], (n,), >= 0.

    Raises:
        TimingError: Arrays that are not finite, of those shapes, or negative coefficients.
    """

    def __init__(self, S: ArrayLike, coulomb: ArrayLike, viscous: ArrayLike) -> None:
        self.S = reals(S, "S", TimingError, "-", bound=None, fix="give the (n, 3) map from motor to joint rates")
        if self.S.ndim != 2 or self.S.shape[1] != 3:
            raise TimingError(f"S {has_shape(self.S.shape)}; give the (n, 3) map from motor to joint rates")
        n = self.S.shape[0]
        self.coulomb, self.viscous = (reals(v, name, TimingError, unit, bound=None, fix=f"give {n} values >= 0 "
                                            f"[{unit}], one per joint") for v, name, unit in
                                      ((coulomb, "coulomb", "N m"), (viscous, "viscous", "N m s/rad")))
        for name, v in (("coulomb", self.coulomb), ("viscous", self.viscous)):
            if v.shape != (n,) or np.any(v < 0):
                raise TimingError(f"{name} must be {n} values >= 0, one per joint of S; got shape {v.shape}")

    def torques(self, qd: ArrayLike) -> NDArray[np.float64]:
        """Return the friction torques the motors supply at motor rates ``qd`` (N, 3) [rad/s] -> (N, 3) [N m]."""
        rates = np.asarray(qd, dtype=float) @ self.S.T
        return (self.coulomb * np.sign(rates) + self.viscous * rates) @ self.S

    def coulomb_along(self, dq_ds: ArrayLike) -> NDArray[np.float64]:
        """Return the Coulomb part moving forward along path tangents ``q'(s)`` (N, 3) [rad] -> (N, 3) [N m]."""
        return (self.coulomb * np.sign(np.asarray(dq_ds, dtype=float) @ self.S.T)) @ self.S

    def viscous_gain(self, dq_ds: ArrayLike) -> NDArray[np.float64]:
        """Return ``V(s)``, the viscous torque per unit path speed sd, at tangents ``q'(s)`` (N, 3) -> [N m s]."""
        return (self.viscous * (np.asarray(dq_ds, dtype=float) @ self.S.T)) @ self.S


def with_friction(inverse_dynamics: InverseDynamics, friction: MotorFriction | None) -> InverseDynamics:
    """Return the dynamics plus the motors' friction, ``ID(q, qd, qdd) + friction.torques(qd)`` [N m], batched.

    Without friction, ``inverse_dynamics`` itself. For the torques a motor supplies (peaks, limit checks); not for
    TOPPRA's constraint, which takes the friction apart (:func:`~zrm_pin.timing.time_optimal`).
    """
    if friction is None:
        return inverse_dynamics
    if not isinstance(friction, MotorFriction):
        raise TimingError(f"friction is a {type(friction).__name__}, not a MotorFriction; give "
                          "zrm_pin.timing.MotorFriction(S, coulomb, viscous) or None")

    def batch(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        return torques_at(inverse_dynamics, np.asarray(q), np.asarray(qd), np.asarray(qdd)) + friction.torques(qd)

    def one(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        return batch(np.atleast_2d(q), np.atleast_2d(qd), np.atleast_2d(qdd))[0]

    one.batch = batch  # type: ignore[attr-defined]
    out: Callable[..., NDArray[np.float64]] = one
    return out


def torques_at(
    inverse_dynamics: InverseDynamics, q: NDArray[np.float64], qd: NDArray[np.float64], qdd: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Return the motor torques [N m] at (N, 3) states, shape (N, 3).

    Args:
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau``; its ``batch`` is used when it has one.
        q: Joint angles [rad], shape (N, 3).
        qd: Joint rates [rad/s], shape (N, 3).
        qdd: Joint accelerations [rad/s^2], shape (N, 3).

    Raises:
        TimingError: ``inverse_dynamics`` is not callable; the states are not three finite (N, 3) arrays
            of one N; or the dynamics return other than three finite torques per state.
    """
    if not callable(inverse_dynamics):
        raise TimingError("inverse_dynamics must be a callable (q, qd, qdd) -> tau; pass a function")
    q = state_rows(q, "q", "rad", TimingError)
    qd = state_rows(qd, "qd", "rad/s", TimingError, rows=len(q))
    qdd = state_rows(qdd, "qdd", "rad/s^2", TimingError, rows=len(q))
    batch = _batch_of(inverse_dynamics)
    if batch is not None:
        return batch(q, qd, qdd)
    outs = [inverse_dynamics(a, b, c) for a, b, c in zip(q, qd, qdd, strict=True)]
    if any(np.shape(out) != (3,) for out in outs):
        shape = next(np.shape(out) for out in outs if np.shape(out) != (3,))
        raise TimingError(f"inverse_dynamics returned an array that {has_shape(shape)}; it must return three "
                          "torques per state")
    return _torques(outs)


def sampled_torques(
    traj: Trajectory,
    inverse_dynamics: InverseDynamics,
    n: int | None = None,
    *,
    times: ArrayLike | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the sample times [s] and the motor torques there [N m], shape (N, 3).

    Args:
        traj: The trajectory.
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau``.
        n: Number of evenly spaced samples (default :data:`~zrm_pin.timing.DENSE_CHECK_SAMPLES`).
        times: Explicit sample times [s] instead of ``n``.

    Raises:
        TimingError: ``traj`` is not a :class:`~zrm_pin.timing.Trajectory`, bad ``n`` or ``times``, or
            dynamics as for :func:`torques_at`.
    """
    if not isinstance(traj, Trajectory):
        raise TimingError(f"traj is a {type(traj).__name__}, not a Trajectory; give one made by "
                          "zrm_pin.timing.quintic or time_optimal")
    t = traj.dense_times(n) if times is None else _times(times)
    q, qd, qdd = traj.sample(t)
    return t, torques_at(inverse_dynamics, q, qd, qdd)


def peak_torques(
    traj: Trajectory,
    inverse_dynamics: InverseDynamics,
    n: int | None = None,
    *,
    times: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Return the largest |tau_j| of each motor over dense samples [N m], shape (3,).

    Args:
        traj: The trajectory.
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau``.
        n: Number of evenly spaced samples (default :data:`~zrm_pin.timing.DENSE_CHECK_SAMPLES`).
        times: Explicit sample times [s] instead of ``n``.

    Raises:
        TimingError: As :func:`sampled_torques`.
    """
    _, tau = sampled_torques(traj, inverse_dynamics, n, times=times)
    return np.max(np.abs(tau), axis=0)


def max_limit_excess(
    traj: Trajectory,
    inverse_dynamics: InverseDynamics,
    tau_max: ArrayLike,
    n: int | None = None,
    *,
    times: ArrayLike | None = None,
) -> float:
    """Return max over motors of (peak |tau_j| / tau_max_j - 1), clipped at 0 (a fraction).

    Args:
        traj: The trajectory.
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau``.
        tau_max: Torque limits [N m] (scalar or three values).
        n: Number of evenly spaced samples (default :data:`~zrm_pin.timing.DENSE_CHECK_SAMPLES`).
        times: Explicit sample times [s] instead of ``n``.

    Raises:
        TimingError: Bad limits, or as :func:`sampled_torques`.
    """
    lim = per_motor(tau_max, "tau_max", "N m", TimingError)
    peaks = peak_torques(traj, inverse_dynamics, n, times=times)
    return max(0.0, float(np.max(peaks / lim)) - 1.0)
