"""The free base's pose in the inertial frame: its rate on SE(3), its integration along a path, its rotation vector.

A pose is ``(x, y, z, qx, qy, qz, qw)``: the base frame's origin [m] and its orientation as a unit quaternion,
in the inertial frame (the base frame at the start: the identity). The base's velocity ``v_b`` is in its own frame,
linear [m/s] then angular [rad/s] (Pinocchio's free flyer), so ``dp/dt = R v_lin`` and ``dquat/dt = 1/2 quat *
(w, 0)``. The momentum makes ``v_b`` linear in the joint rates, so along a joint path the pose is a function of the
path parameter ``s`` alone: :func:`integrate_pose` integrates it in ``s`` by ``scipy.integrate.solve_ivp`` (DOP853
with error control, :data:`RTOL`, :data:`ATOL`), the quaternion renormalised at each evaluation.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import ErrorClass

__all__ = ["ATOL", "IDENTITY", "RTOL", "integrate_pose", "normalized", "pose_rate", "quaternion_rate",
           "rotation_vector"]

#: The tolerances of a pose's integration in the path parameter (relative; absolute [m, -]).
RTOL = 1e-12
ATOL = 1e-13

#: The identity pose: where the base starts.
IDENTITY = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])


def normalized(pose: ArrayLike) -> NDArray[np.float64]:
    """A new pose (7,) with its quaternion of unit norm."""
    p = np.array(np.asarray(pose)[:7], dtype=np.float64)
    p[3:] /= np.linalg.norm(p[3:])
    return p


def quaternion_rate(quat: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
    """``d(x, y, z, w)/dt = 1/2 quat * (w, 0)`` of a unit quaternion turning at ``w`` [rad/s] in its own frame."""
    v, s = quat[:3], quat[3]
    return 0.5 * np.r_[s * w + np.cross(v, w), -float(v @ w)]


def pose_rate(pose: NDArray[np.float64], vb: NDArray[np.float64]) -> NDArray[np.float64]:
    """The rate (7,) of a pose moving at the velocity ``vb`` (6,), in its own frame (see the module)."""
    p = normalized(pose)
    R = pin.Quaternion(p[6], p[3], p[4], p[5]).toRotationMatrix()
    return np.r_[R @ vb[:3], quaternion_rate(p[3:], vb[3:])]


def rotation_vector(quat: ArrayLike) -> NDArray[np.float64]:
    """The rotation vector ``log R`` [rad] (3,) of a unit quaternion ``(x, y, z, w)``."""
    x, y, z, w = (float(c) for c in np.asarray(quat, dtype=np.float64))
    return np.asarray(pin.log3(pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()), dtype=np.float64)


def integrate_pose(velocity: Callable[[float, NDArray[np.float64]], NDArray[np.float64]], s: ArrayLike,
                   error: ErrorClass, what: str) -> NDArray[np.float64]:
    """The base's poses at the path parameters ``s`` in [0, 1], from the identity at ``s = 0``.

    Args:
        velocity: ``v_b`` per unit ``s`` (6,) at ``s`` and the pose (7,) reached there.
        s: Where the poses are wanted [-], (N,).
        error: The error class of a failed integration.
        what: What is integrated along (``"the motion"``), for the message.

    Returns:
        The poses (N, 7), quaternions of unit norm; at ``s = 0`` and ``s = 1`` exactly as integrated.

    Raises:
        error: The integration failed or gave non-finite values.
    """
    from scipy.integrate import solve_ivp

    def rate(si: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        return pose_rate(y, velocity(min(max(si, 0.0), 1.0), normalized(y)))

    with np.errstate(all="ignore"):
        sol = solve_ivp(rate, (0.0, 1.0), IDENTITY, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
    if not sol.success or not np.all(np.isfinite(sol.y)):
        raise error(f"the floating base's pose could not be integrated along {what} ({sol.message}); keep it "
                    "away from a singular configuration")
    ss = np.atleast_1d(np.asarray(s, dtype=np.float64))
    Y = np.asarray(sol.sol(ss), dtype=np.float64).T.reshape(len(ss), 7)
    Y[ss <= 0.0], Y[ss >= 1.0] = IDENTITY, sol.y[:, -1]  # the ends exactly as integrated
    return np.array([normalized(y) for y in Y])
