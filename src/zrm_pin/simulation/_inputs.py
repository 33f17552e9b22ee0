"""The simulation's own input checks: the robot, the reference and its samples.

Numbers, counts, per-motor limits and arrays of real numbers are checked by :mod:`zrm_pin._checks` (the one
home of every check); these are about what only a simulation takes. Each raises
:class:`~zrm_pin.errors.SimulationError` (or the error class given) with one line naming the problem and the fix.
"""

from __future__ import annotations

from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from .._checks import ErrorClass, finite, shown, state_rows
from ..arm import Arm, a_robot
from ..errors import SimulationError
from ..model.robot import Robot

#: Fewest control periods a reference may last: the controller samples a shorter one a handful of times at
#: most, and the torques it would need grow as 1 / duration^2 (a reference of 1e-9 s asks about 1e18 N m).
MIN_CONTROL_STEPS = 10

_Built = TypeVar("_Built", bound="OnRobot")


def robot_of(value: object, error: ErrorClass = SimulationError, name: str = "robot") -> Robot:
    """Return the :class:`~zrm_pin.model.robot.Robot` of an :class:`~zrm_pin.arm.Arm`, or the robot itself
    (:func:`zrm_pin.arm.a_robot` with the simulation's error).

    A public entry of the simulation unwraps what it is given once, here or in :func:`plant_of`, and hands the
    robot down: the classes' ``_on`` constructors take it as it is.
    """
    return a_robot(value, error, name)


def given_robot(value: object, name: str = "robot") -> Robot:
    """Return ``value`` if it is a :class:`~zrm_pin.model.robot.Robot` (an arm refused: :func:`zrm_pin.arm.a_robot`
    with ``arm=False``), for the loops, the observation and the smoothing, which take the robot a public entry
    unwrapped."""
    return a_robot(value, SimulationError, name, arm=False)


def plant_of(value: object, name: str = "robot") -> tuple[Robot, Arm | None]:
    """Return the robot of an :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot` (:func:`robot_of`)
    and the arm itself, or None when ``value`` is a robot: the arm goes only to what only it knows (its joint
    limits, friction, kinematics, base and design)."""
    return robot_of(value, name=name), value if isinstance(value, Arm) else None


class OnRobot:
    """A class of the simulation built on a robot, with two doors.

    ``Cls(robot, ...)`` takes a :class:`~zrm_pin.model.robot.Robot` or an :class:`~zrm_pin.arm.Arm` (its robot,
    :func:`robot_of`); ``Cls._on(robot, ...)`` takes the robot itself, for the simulation's own callers, which
    hand down the robot they unwrapped once. Both build the object in the class's ``_build(robot, ...)``.
    """

    def _build(self, robot: Robot, *args: Any) -> None:
        """Build the object on ``robot`` with the class's other arguments (each class has its own)."""
        raise NotImplementedError

    @classmethod
    def _on(cls: type[_Built], robot: Robot, *args: Any) -> _Built:
        """Return ``cls(robot, *args)`` on the robot as it is, without the unwrap of an arm."""
        new = cls.__new__(cls)
        new._build(robot, *args)
        return new


def reference_duration(reference: object, dt: float | None = None) -> float:
    """Return a reference's duration [s] after checking it is a timed trajectory (``duration``, ``sample``).

    Args:
        reference: The reference.
        dt: The control period it is to be run at [s]; given, a reference shorter than
            :data:`MIN_CONTROL_STEPS` periods is refused.
    """
    if not callable(getattr(reference, "sample", None)) or not hasattr(reference, "duration"):
        raise SimulationError(f"reference is a {type(reference).__name__}, not a timed trajectory; give a "
                              "zrm_pin.timing.Trajectory (e.g. quintic(path, T)) or an object with duration [s] "
                              "and sample(t) -> (q, qd, qdd)")
    duration = finite(reference.duration, "the reference's duration", SimulationError, bound=None)
    if duration <= 0:
        raise SimulationError(f"the reference's duration = {shown(duration)} s must be > 0; give a reference "
                              "that takes time")
    if dt is not None and duration < MIN_CONTROL_STEPS * dt:
        raise SimulationError(f"the reference lasts {shown(duration)} s, less than {MIN_CONTROL_STEPS} control periods "
                              f"of {shown(dt)} s ({MIN_CONTROL_STEPS * dt:.4g} s): the loop would sample it "
                              f"{int(duration // dt) + 1} time(s) and ask for torques that grow as 1/duration^2; give "
                              f"a duration of at least {MIN_CONTROL_STEPS * dt:.4g} s (or a smaller dt)")
    return duration


def reference_samples(reference: Any, t: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """Return the reference's ``(q, qd, qdd)`` at the times ``t`` [s], each a finite (len(t), 3) float array."""
    out = reference.sample(t)
    try:
        q, qd, qdd = out
    except (TypeError, ValueError):
        raise SimulationError(f"the reference's sample(t) gave a {type(out).__name__}, not (q, qd, qdd); it "
                              "must return three (N, 3) arrays [rad, rad/s, rad/s^2]") from None
    n = len(t)
    named = (("q", "rad"), ("qd", "rad/s"), ("qdd", "rad/s^2"))
    arrays = tuple(np.array(state_rows(x, f"the reference's {name}", unit, SimulationError, rows=n))
                   for x, (name, unit) in zip((q, qd, qdd), named, strict=True))
    return arrays
