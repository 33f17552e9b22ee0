"""The viewer's input checks: the robot, configurations [rad], moments and scales [N m].

Each check returns the value in the form the viewer computes with, or raises
:class:`~zrm_pin.errors.ViewerError` with one line that names the problem and the fix.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import finite, positive
from ..arm import Arm
from ..errors import ViewerError
from ..model.robot import Robot


def robot_of(arm_or_robot: Arm | Robot) -> Robot:
    """Return the :class:`~zrm_pin.model.robot.Robot` of an :class:`~zrm_pin.arm.Arm`, or the robot itself."""
    robot = arm_or_robot.robot if isinstance(arm_or_robot, Arm) else arm_or_robot
    if not isinstance(robot, Robot):
        raise ViewerError(f"cannot draw a {type(arm_or_robot).__name__}; "
                          "give a zrm_pin.Arm (e.g. Arm.exact()) or its .robot")
    return robot


def configuration(q: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return one finite configuration ``[q1, q2, q3]`` [rad] as a new float array."""
    try:
        arr = np.array(q, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ViewerError(f"{name} must be three angles q1, q2, q3 in rad, got a {type(q).__name__}") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ViewerError(f"{name} must be three finite angles q1, q2, q3 in rad, got {arr.tolist()!r:.80}")
    return arr


def configurations(qs: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return finite configurations as an (N, 3) float array [rad], N >= 1 (one configuration becomes a row)."""
    try:
        arr = np.array(qs, dtype=float)
    except (TypeError, ValueError):
        raise ViewerError(f"{name} must be an (N, 3) array of angles in rad") from None
    if arr.shape == (3,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 1:
        raise ViewerError(f"{name} must be an (N, 3) array of angles in rad, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ViewerError(f"{name} holds NaN or infinite angles; give finite angles in rad")
    return arr


def moment(value: object) -> float:
    """Return a base moment [N m] as a finite float."""
    return finite(value, "base moment [N m]", ViewerError, bound=None)


def moment_scale(value: object) -> float:
    """Return a moment scale (the moment of a full half-length bar) [N m] as a positive finite float."""
    return positive(value, "moment scale", "N m", ViewerError)
