"""The paper's quintic timing of a geometric joint path, and the quintic matched to a set of peak torques.

Choices:

* :func:`quintic` is the paper's timing (Section V): ``s = 10 tau^3 - 15 tau^4 + 6 tau^5``, ``tau = t / T``;
  rest to rest, zero acceleration at both ends (:class:`~zrm_pin.timing.QuinticScaling`).
* :func:`matched_quintic` finds the quintic duration with the same peak torque ratio as a given set of
  torques. For a rigid-body model the quintic torque is ``tau(t) = x D(t/T) + G(t/T)`` with ``x = 1 / T^2``
  (both ``H qdd`` and the Coriolis term scale with ``1 / T^2``), so the shortest duration is found in closed
  form from one dense sampling; the answer is then checked, with a bracketing root search as a fall-back for
  models with other terms (friction). Its trajectory's ``report`` is a :class:`MatchedQuinticReport`.

For a double integrator the quintic's peak path acceleration is ``10 / sqrt(3) = 5.7735`` times
``range / T^2`` against ``4`` for bang-bang, so at equal peak torque a time-optimal rest-to-rest motion takes
at least ``sqrt(4 / 5.7735) = 0.83236`` of the quintic's time (:data:`QUINTIC_FLOOR`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .._checks import MAX_SAMPLES, count, per_motor
from ..errors import TimingError
from ._inputs import InverseDynamics, _check_path, _checked_inverse_dynamics
from .torques import peak_torques, torques_at
from .trajectory import DENSE_CHECK_SAMPLES, GeometricPath, MatchedQuinticReport, QuinticScaling, Trajectory

#: Ratio of the bang-bang to the quintic rest-to-rest duration at equal peak acceleration.
QUINTIC_FLOOR = math.sqrt(4.0 / (10.0 / math.sqrt(3.0)))


def quintic(path: GeometricPath, duration: float) -> Trajectory:
    """Time a path with the paper's quintic rest-to-rest scaling.

    Args:
        path: Geometric path (toppra protocol, s in [0, 1]).
        duration: Travel time T [s], finite and > 0.

    Returns:
        The trajectory (``kind == "quintic"``, no report); zero velocity and acceleration at t = 0 and t = T.

    Raises:
        TimingError: ``duration`` is not a finite positive number or the path is invalid.
    """
    _check_path(path)
    return Trajectory(path, QuinticScaling(duration), kind="quintic")


def matched_quintic(
    path: GeometricPath,
    peak_torques_target: ArrayLike,
    inverse_dynamics: InverseDynamics,
    n: int | None = None,
) -> Trajectory:
    """Return the shortest quintic timing whose peak torques stay within a torque set.

    The duration makes ``max_j peak_j / target_j = 1``: the quintic uses the
    same peak torque ratio as, e.g., a TOPPRA trajectory (pass its
    :func:`~zrm_pin.timing.peak_torques`) or a limit set.

    Args:
        path: Geometric path (toppra protocol, s in [0, 1]).
        peak_torques_target: Per-motor torques to match [N m] (scalar or three, > 0).
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau``.
        n: Dense samples per evaluation (default :data:`~zrm_pin.timing.DENSE_CHECK_SAMPLES`).

    Returns:
        The quintic trajectory; its ``report`` is a :class:`MatchedQuinticReport`.

    Raises:
        TimingError: Invalid target, a motor cannot hold the arm still on
            the path within its target, or the path does not move.
    """
    target = per_motor(peak_torques_target, "peak_torques_target", "N m", TimingError)
    _check_path(path)
    inv_dyn = _checked_inverse_dynamics(inverse_dynamics)
    samples = DENSE_CHECK_SAMPLES if n is None else count(n, "n", 2, TimingError, maximum=MAX_SAMPLES,
                                                          what="samples")
    unit = quintic(path, 1.0)
    t_unit = unit.dense_times(samples)
    q, qd, qdd = unit.sample(t_unit)
    zero = np.zeros_like(q)
    G = torques_at(inv_dyn, q, zero, zero)
    D = torques_at(inv_dyn, q, qd, qdd) - G
    over = np.abs(G) / target
    if np.max(over) >= 1.0:
        k, j = np.unravel_index(int(np.argmax(over)), over.shape)
        raise TimingError(
            f"motor {j + 1} needs {abs(G[k, j]):.4g} N m to hold still at s = {unit.s(t_unit[k])[0]:.3f}, "
            f"above its target {target[j]:.4g} N m; raise that target or choose another path",
            motor=j, value=abs(G[k, j]), upper=target[j], s=unit.s(t_unit[k])[0], q=q[k]
        )
    absD = np.abs(D)
    if not np.any(absD > 1e-12 * np.max(target)):
        raise TimingError("the path does not move (no dynamic torque); give distinct start and goal")
    with np.errstate(divide="ignore"):
        x_bound = np.where(absD > 0, (target - np.sign(D) * G) / absD, np.inf)
    x_star = float(np.min(x_bound))
    duration = 1.0 / math.sqrt(x_star)

    def ratio(T: float) -> float:
        return float(np.max(peak_torques(quintic(path, T), inv_dyn, samples) / target))

    r = ratio(duration)
    if abs(r - 1.0) > 1e-6:  # not a rigid-body model (friction...): bracket and solve
        from scipy.optimize import brentq

        lo, hi = duration, duration
        while ratio(lo) < 1.0:
            lo /= 1.5
        while ratio(hi) > 1.0:
            hi *= 1.5
            if hi > 1e6 * duration:
                raise TimingError("no quintic duration reaches the target torques; check inverse_dynamics")
        duration = float(brentq(lambda T: ratio(T) - 1.0, lo, hi, xtol=1e-9 * hi, rtol=1e-10))
        r = ratio(duration)
    traj = quintic(path, duration)
    traj.report = MatchedQuinticReport(peak_ratio=r, target=(float(target[0]), float(target[1]), float(target[2])),
                                       n=samples)
    return traj
