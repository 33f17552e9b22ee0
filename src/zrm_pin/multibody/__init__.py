"""A general closed-chain multibody: any arm from its URDF, on a fixed or floating base, in 3-D.

This layer knows nothing of the paper's planar arm: it reads a URDF (:mod:`zrm_pin.multibody.urdf`), builds one
Pinocchio model with its loop closures and base (:mod:`zrm_pin.multibody.body`), and answers what a motion does to
the base; :mod:`zrm_pin.multibody.rns` plans reaction-free straight tip lines (:func:`plan_line`). The planar arm
(:mod:`zrm_pin.arm`) is one case of it: ``urdf/zrm.urdf`` with moving joints ``j1, j2, j3``.
"""

from .body import BASE_KINDS, Multibody, Wrench
from .library import ARMS, robot_urdf
from .rns import LinePlan, TipLine, plan_line, tip_line
from .urdf import Closure, UrdfFile, parse_urdf, read_urdf

__all__ = ["ARMS", "BASE_KINDS", "Closure", "LinePlan", "Multibody", "TipLine", "UrdfFile", "Wrench", "parse_urdf",
           "plan_line", "read_urdf", "robot_urdf", "tip_line"]
