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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import has_shape, per_motor
from ..errors import TimingError
from ._inputs import InverseDynamics, _batch_of, _rows, _times, _torques
from .trajectory import Trajectory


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
    q = _rows(q, "q", "rad")
    qd = _rows(qd, "qd", "rad/s", rows=len(q))
    qdd = _rows(qdd, "qdd", "rad/s^2", rows=len(q))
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
