"""The manipulator as a Pinocchio model: a URDF tree plus three loop closures, and its check of a design.

* :mod:`~zrm_pin.model.robot.dynamics`: :class:`Robot`, the model, its closures, the map ``theta = S q`` and
  the reduced dynamics, base wrench and momentum row;
* :mod:`~zrm_pin.model.robot.build`: :func:`load_robot`, the Robot of a parameter set or a URDF file, its
  payload and rotors part of the model, its closures checked;
* :mod:`~zrm_pin.model.robot.balance_check`: :func:`check_balance`, Pinocchio's check of a design on random
  configurations.

Every name is importable from here, as ``zrm_pin.model.robot.load_robot``.
"""

from __future__ import annotations

from .balance_check import CHECK_GRAVITY, MAX_BALANCE_CONFIGURATIONS, check_balance, gravity_check_text
from .build import CLOSURE_CHECK_QS, CLOSURE_RTOL, CLOSURE_TOL, GENERATED, REFERENCE_Q, load_robot
from .dynamics import MAX_MOMENTUM_GRID_STEPS, MOMENTUM_GRID_STEPS, PROXIMAL, Robot

__all__ = [
    "CHECK_GRAVITY",
    "CLOSURE_CHECK_QS",
    "CLOSURE_RTOL",
    "CLOSURE_TOL",
    "GENERATED",
    "MAX_BALANCE_CONFIGURATIONS",
    "MAX_MOMENTUM_GRID_STEPS",
    "MOMENTUM_GRID_STEPS",
    "PROXIMAL",
    "REFERENCE_Q",
    "Robot",
    "check_balance",
    "gravity_check_text",
    "load_robot",
]
