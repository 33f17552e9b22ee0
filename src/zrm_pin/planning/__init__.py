"""Reactionless planning on the planes ``lambda . q = b`` (paper Section IV).

Modules, in the order data flows through them:

* :mod:`~zrm_pin.planning.kinematics`: forward kinematics (Eq. 16), Jacobians, the pose constant (Eq. 14);
* :mod:`~zrm_pin.planning.selfmotion`: the configurations that reach a point (Eq. 17);
* :mod:`~zrm_pin.planning.ik`: inverse kinematics on a plane, and the one Newton solver on it;
* :mod:`~zrm_pin.planning.intervals`: unions of intervals of b or q1;
* :mod:`~zrm_pin.planning.pieces`: the admissible pieces of a plane (a motion stays in one);
* :mod:`~zrm_pin.planning.reach`: which planes hold two points (Fig. 3), the plane and end configurations;
* :mod:`~zrm_pin.planning.workspace`: the reactionless workspace of a plane (Eq. 19, Fig. 4);
* :mod:`~zrm_pin.planning.paths`: geometric paths on a plane for the timing laws;
* :mod:`~zrm_pin.planning.rns`: reaction null-space paths, a tip line with zero base momentum on any design.

Every function takes an :class:`~zrm_pin.arm.Arm` first and checks it. One that other planning code calls hands
the checked arm to a private twin (``self_motion`` to ``_self_motion``, ...), and that code, and
:func:`zrm_pin.motion.plan`, calls the twin: an arm is checked once, where a user hands it in.
"""

from .ik import IKSolution, ik_on_plane
from .kinematics import augmented_jacobian, forward_kinematics, jacobian, pose_constant
from .paths import CartesianLinePath, JointPath, LinePath, SplinePath, cartesian_line, via_spline
from .pieces import PlanePiece, PlanePieces, plane_pieces, plane_q1, turn_period
from .reach import Connection, Endpoints, ReachResult, choose_plane, endpoints, reach
from .rns import RnsCartesianPath, rns_cartesian_line, rns_jacobian, rns_rank
from .selfmotion import SelfMotionPiece, pose_constant_range, self_motion
from .workspace import Workspace, WorkspacePiece, workspace

__all__ = [
    "CartesianLinePath",
    "Connection",
    "Endpoints",
    "IKSolution",
    "JointPath",
    "LinePath",
    "PlanePiece",
    "PlanePieces",
    "ReachResult",
    "RnsCartesianPath",
    "SelfMotionPiece",
    "SplinePath",
    "Workspace",
    "WorkspacePiece",
    "augmented_jacobian",
    "cartesian_line",
    "choose_plane",
    "endpoints",
    "forward_kinematics",
    "ik_on_plane",
    "jacobian",
    "plane_pieces",
    "plane_q1",
    "pose_constant",
    "pose_constant_range",
    "reach",
    "rns_cartesian_line",
    "rns_jacobian",
    "rns_rank",
    "self_motion",
    "turn_period",
    "via_spline",
    "workspace",
]
