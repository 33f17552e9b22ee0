"""The arm's joint friction on the robot's tree joints, and as its motors feel it (the timing's torque limits).

:func:`tree_coefficients` places the nine joints' coefficients of a
:class:`~zrm_pin.model.hardware.Friction` on the robot's velocity vector; :func:`motor_friction` carries the
arm's own friction through the closures to the motors (:class:`~zrm_pin.timing.MotorFriction`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._checks import shown
from ..errors import SimulationError
from ..model.hardware import Friction
from .arm import Arm, a_robot, an_arm

if TYPE_CHECKING:
    from ..model.robot import Robot
    from ..timing import MotorFriction

__all__ = ["motor_friction", "tree_coefficients"]


def tree_coefficients(robot: Robot | Arm, friction: Friction) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the Coulomb [N m] and viscous [N m s/rad] coefficients on the robot's velocity vector, each (nv,).

    The nine entries of ``friction`` go to the tree joints in the robot's ``joint_names`` order (j1 .. j9);
    any other joint of the model (none for the paper's arm) gets none.

    Raises:
        SimulationError: Not a robot or not a friction model.
    """
    robot = a_robot(robot, SimulationError)
    if not isinstance(friction, Friction):
        raise SimulationError(f"friction = {shown(friction)} is not a Friction; give zrm_pin.model.hardware.Friction"
                              "(coulomb=[N m], viscous=[N m s/rad])")
    coulomb, viscous = np.zeros(robot.model.nv), np.zeros(robot.model.nv)
    at = robot.joint_indices  # Friction has nine values, the tree nine joints (Robot.joint_names)
    coulomb[at], viscous[at] = friction.coulomb, friction.viscous
    return coulomb, viscous


def motor_friction(arm: Arm) -> MotorFriction | None:
    """Return the arm's joint friction as its motors feel it, for the timing's torque limits, or None without friction.

    The nine joints' coefficients (:func:`tree_coefficients`) through the robot's map ``S`` from motor to tree
    rates (:class:`~zrm_pin.timing.MotorFriction`).

    Raises:
        PlanningError: ``arm`` is not an Arm.
    """
    from ..timing import MotorFriction

    an_arm(arm, "motor_friction")
    if arm.friction is None:
        return None
    coulomb, viscous = tree_coefficients(arm, arm.friction)
    return MotorFriction(arm.robot.S, coulomb, viscous)
