"""The arm: one parameter set, its joint limits and every constant derived from them.

* :mod:`~zrm_pin.arm.arm`: :class:`Arm` (what it owns and derives: see there), the designs of the paper by
  name (:data:`DESIGNS`) and the checks that an argument is an arm or has a robot (:func:`an_arm`,
  :func:`a_robot`);
* :mod:`~zrm_pin.arm.alpha1_grid`: :class:`Alpha1Grid`, the terms of the self-motion closed form an arm keeps;
* :mod:`~zrm_pin.arm.balance`: :class:`BalanceEffects`, what a payload and motors do to the balance;
* :mod:`~zrm_pin.arm.friction`: the arm's joint friction on the tree joints (:func:`tree_coefficients`) and
  on the motors (:func:`motor_friction`).
"""

from .alpha1_grid import Alpha1Grid
from .arm import CURVES_KEPT, DESIGNS, GRIDS_KEPT, Arm, a_robot, an_arm
from .balance import BalanceEffects
from .friction import motor_friction, tree_coefficients

__all__ = [
    "Alpha1Grid",
    "Arm",
    "BalanceEffects",
    "CURVES_KEPT",
    "DESIGNS",
    "GRIDS_KEPT",
    "a_robot",
    "an_arm",
    "motor_friction",
    "tree_coefficients",
]
