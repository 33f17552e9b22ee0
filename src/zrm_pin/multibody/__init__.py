"""A general closed-chain multibody: any arm from its URDF, on a fixed or floating base, in 3-D.

This layer knows nothing of the paper's planar arm: it reads a URDF (:mod:`zrm_pin.multibody.urdf`), builds one
Pinocchio model with its loop closures and base (:mod:`zrm_pin.multibody.body`), and answers what a motion does to
the base. Its modules, each the one home of what it holds:

* :mod:`~zrm_pin.multibody.motion`: the joint line of the moving joints, its time profiles, the checks of a motion
  (URDF position limits, free flight);
* :mod:`~zrm_pin.multibody.pose`: the free base's pose, its rate on SE(3) and its integration along a path;
* :mod:`~zrm_pin.multibody.figures`: the figures the summaries share (wrench peaks, pose, momentum drift) and
  their frames;
* :mod:`~zrm_pin.multibody.reaction`: the reaction of a joint line on the base (:func:`reaction`);
* :mod:`~zrm_pin.multibody.simulate`: a closed-loop run under computed torque along a joint line
  (:func:`simulate_motion`) or any reference sampled on the control grid (:func:`simulate_reference`), on the
  plant of :mod:`~zrm_pin.multibody.plant` (the dynamics integrated, the model reduced to the moving joints);
* :mod:`~zrm_pin.multibody.tipline` and :mod:`~zrm_pin.multibody.rns`: reaction-free straight tip lines, their
  joint path (:func:`tip_line`) and their timed plan (:func:`plan_line`), with :mod:`~zrm_pin.multibody.timing`
  (TOPPRA for any number of joints);
* :mod:`~zrm_pin.multibody.library`: real arms' URDFs from example-robot-data.

The planar arm (:mod:`zrm_pin.arm`) is one case of it: ``urdf/zrm.urdf`` with moving joints ``j1, j2, j3``.
"""

from .body import BASE_KINDS, Multibody, Wrench
from .library import ARMS, robot_urdf
from .motion import JointMotion, joint_motion
from .reaction import Reaction, reaction
from .rns import LinePlan, plan_line
from .simulate import MotionSimulation, simulate_motion, simulate_reference
from .tipline import TipLine, tip_line
from .urdf import Closure, UrdfFile, parse_urdf, read_urdf

__all__ = ["ARMS", "BASE_KINDS", "Closure", "JointMotion", "LinePlan", "MotionSimulation", "Multibody", "Reaction",
           "TipLine", "UrdfFile", "Wrench", "joint_motion", "parse_urdf", "plan_line", "reaction", "read_urdf",
           "robot_urdf", "simulate_motion", "simulate_reference", "tip_line"]
