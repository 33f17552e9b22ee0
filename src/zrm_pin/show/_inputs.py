"""The viewer's input checks: the robot, the meshcat visualizer, configurations [rad], moments and scales [N m].

Each check returns the value in the form the viewer computes with, or raises
:class:`~zrm_pin.errors.ViewerError` with one line that names the problem and the fix.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import MAX_INPUT, finite, positive, reals, shown
from ..arm import Arm, a_robot
from ..errors import ViewerError
from ..model.robot import Robot

if TYPE_CHECKING:
    import meshcat

#: Largest angle taken [rad] (the planners' own bound on inputs).
MAX_ANGLE = MAX_INPUT

#: Largest base moment or moment scale drawn [N m] (the arm's moments are a few N m).
MAX_MOMENT = 1e9


def robot_of(arm_or_robot: Arm | Robot) -> Robot:
    """Return the :class:`~zrm_pin.model.robot.Robot` of an :class:`~zrm_pin.arm.Arm`, or the robot itself
    (:func:`zrm_pin._checks.a_robot` with the viewer's error)."""
    return a_robot(arm_or_robot, ViewerError)


def visualizer(vis: object) -> meshcat.Visualizer:
    """Return ``vis`` if it is a meshcat visualizer (None would make Pinocchio's MeshcatVisualizer start its own
    server; meshcat is imported here, on first use)."""
    import meshcat

    if not isinstance(vis, meshcat.Visualizer):
        raise ViewerError(f"vis must be a meshcat.Visualizer, got {type(vis).__name__}; "
                          "use LoopbackServer().visualizer()")
    return vis


def real_array(value: object, name: str, unit: str, bound: float) -> NDArray[np.float64]:
    """Return ``value`` as a new float array of finite numbers at most ``bound`` in magnitude [unit].

    What a number is is :func:`zrm_pin._checks.reals`'s: integers and floats are taken; complex numbers (numpy
    would drop their imaginary part), booleans, text, None and ragged nesting are refused. The viewer then
    states NaN, infinities and the bound in its own words.

    Raises:
        ViewerError: Not real numbers, NaN or infinite, or beyond ``bound``; the message names ``name``.
    """
    try:
        arr = reals(value, name, ViewerError, unit, bound=None, finite=False)
    except ViewerError:
        raise ViewerError(f"{name} must be real numbers in {unit}, got {shown(value)}") from None
    if not np.all(np.isfinite(arr)):
        raise ViewerError(f"{name} holds NaN or infinite values; give finite numbers in {unit}")
    if arr.size and float(np.max(np.abs(arr))) > bound:
        raise ViewerError(f"{name} holds a value beyond {bound:g} {unit}; give values within \u00b1{bound:g} {unit}")
    return arr


def configuration(q: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return one finite configuration ``[q1, q2, q3]`` [rad] (each within :data:`MAX_ANGLE`) as a new float array."""
    arr = real_array(q, name, "rad", MAX_ANGLE).reshape(-1)
    if arr.shape != (3,):
        raise ViewerError(f"{name} must be three angles q1, q2, q3 in rad, got {arr.size} values")
    return arr


def configurations(qs: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return finite configurations as an (N, 3) float array [rad], N >= 1 (one configuration becomes a row)."""
    arr = real_array(qs, name, "rad", MAX_ANGLE)
    if arr.shape == (3,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 1:
        raise ViewerError(f"{name} must be an (N, 3) array of angles in rad, got shape {shown(arr.shape)}")
    return arr


def moment(value: object) -> float:
    """Return a base moment [N m] as a finite float (within :data:`MAX_MOMENT`)."""
    value = finite(value, "base moment [N m]", ViewerError, bound=None)
    if abs(value) > MAX_MOMENT:
        raise ViewerError(f"base moment {value:.3g} N m is beyond {MAX_MOMENT:g} N m; give a moment within that")
    return value


def moment_scale(value: object) -> float:
    """Return a moment scale (the moment of a full half-length bar) [N m] as a positive float, at most MAX_MOMENT."""
    value = positive(value, "moment scale", "N m", ViewerError)
    if value > MAX_MOMENT:
        raise ViewerError(f"moment scale {value:.3g} N m is beyond {MAX_MOMENT:g} N m; give a smaller scale")
    return value
