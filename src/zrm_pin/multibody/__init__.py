"""A general closed-chain multibody: any arm from its URDF, on a fixed or floating base, in 3-D.

This layer knows nothing of the paper's planar arm: it reads a URDF (:mod:`zrm_pin.multibody.urdf`), builds one
Pinocchio model with its loop closures and base (:mod:`zrm_pin.multibody.body`), and answers what a motion does to
the base. The planar arm (:mod:`zrm_pin.arm`) is one case of it: ``urdf/zrm.urdf`` with moving joints
``j1, j2, j3``.
"""

from .body import BASE_KINDS, Multibody, Wrench
from .library import ARMS, robot_urdf
from .urdf import Closure, UrdfFile, parse_urdf, read_urdf

__all__ = ["ARMS", "BASE_KINDS", "Closure", "Multibody", "UrdfFile", "Wrench", "parse_urdf", "read_urdf", "robot_urdf"]
