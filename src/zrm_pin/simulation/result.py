"""A simulated run and what is observed along it: motor states, torques, base wrench, closure gaps, tip.

The control loops (:mod:`~zrm_pin.simulation.closed_loop`) return tree states, torques and the base
wrench; the positions are computed after the loop, for all samples at once, by :func:`observe`: the
largest closure gap and the tip, from the planar forward kinematics of the tree.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["SimulationResult", "observe"]


@dataclass(frozen=True)
class SimulationResult:
    """A simulated run, sampled at the control rate.

    Attributes:
        t: Times [s], (N,).
        q, qd, qdd: Motor angles [rad], rates [rad/s], accelerations [rad/s^2], (N, 3).
        q_ref: Reference angles [rad], (N, 3).
        tau: Applied motor torques [N m], (N, 3).
        tau_wanted: Torques the controller asked for, before any cap [N m], (N, 3).
        wrench: Wrench of the manipulator on its base, [fx, fy, fz, nx, ny, nz]
            [N, N m] about O, (N, 6).
        static_wrench: Its static part, the weight and its moment about O, (N, 6).
        closure_violation: Largest closure gap at each sample [m], (N,).
        end_effector: Tip position [m], (N, 2).
        tau_max: The torque cap [N m] or None.
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    q_ref: NDArray[np.float64]
    tau: NDArray[np.float64]
    tau_wanted: NDArray[np.float64]
    wrench: NDArray[np.float64]
    static_wrench: NDArray[np.float64]
    closure_violation: NDArray[np.float64]
    end_effector: NDArray[np.float64]
    tau_max: tuple[float, float, float] | None = None

    @property
    def dynamic_wrench(self) -> NDArray[np.float64]:
        """The dynamic part of the base wrench, ``wrench - static_wrench`` [N, N m], (N, 6)."""
        return self.wrench - self.static_wrench

    def summary(self) -> dict[str, Any]:
        """Return the run's figures (SI units), as ``zrm simulate --json`` prints them.

        ``torque_excess`` is the largest ``|tau_wanted| / tau_max - 1`` over the run and the motors (0 if
        the cap was never reached or there is none); ``torque_saturated`` says whether it is > 0.
        """
        excess = 0.0
        if self.tau_max is not None:
            excess = float(np.max(np.abs(self.tau_wanted) / np.asarray(self.tau_max)) - 1.0)
        return {
            "duration": float(self.t[-1] - self.t[0]),
            "peak_base_moment": float(np.abs(self.wrench[:, 5]).max()),
            "peak_dynamic_base_moment": float(np.abs(self.dynamic_wrench[:, 5]).max()),
            "peak_dynamic_base_force": float(np.linalg.norm(self.dynamic_wrench[:, :2], axis=1).max()),
            "static_base_force": float(np.linalg.norm(self.static_wrench[0, :2])),
            "max_constraint_violation": float(self.closure_violation.max()),
            "max_tracking_error": float(np.abs(self.q - self.q_ref).max()),
            "peak_torque": np.abs(self.tau).max(axis=0).tolist(),
            "start_point": self.end_effector[0].tolist(),
            "end_point": self.end_effector[-1].tolist(),
            "torque_saturated": bool(excess > 0.0),
            "torque_excess": max(excess, 0.0),
        }


def observe(robot: Robot, thetas: NDArray) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the largest closure gap [m], (N,), and the tip position [m], (N, 2), along a run.

    Positions only, for all samples at once; they equal :meth:`Robot.closure_gaps` and
    :meth:`Robot.tree_end_effector` state by state (tests check it).

    Args:
        robot: The robot.
        thetas: Tree joint angles [rad], (N, nv).
    """
    point = _positions(robot, thetas)
    gaps = np.max([np.hypot(*(point(cm.joint1_id, cm.joint1_placement.translation)
                              - point(cm.joint2_id, cm.joint2_placement.translation)))
                   for cm in robot.constraint_models], axis=0)
    link, tip_point = robot.mechanism.end_effector
    tip = point(robot.model.getJointId(robot.mechanism.parents[link][0]), tip_point).T
    return gaps, tip


def _positions(robot: Robot, thetas: NDArray) -> Any:
    """Return ``point(joint, xyz)``: where a point fixed in a joint's frame is, for every sample, (2, N) [m].

    The tree's joints all turn about z and their placements lie in the plane (the URDF reader checks
    both), so a frame is an angle and an origin: each joint adds its placement and its angle.
    """
    model = robot.model
    n = len(thetas)
    angle, origin = [np.zeros(n)], [np.zeros((2, n))]
    for j in range(1, model.njoints):
        parent, placement = model.parents[j], model.jointPlacements[j]
        base = angle[parent] + np.arctan2(placement.rotation[1, 0], placement.rotation[0, 0])
        c, s = np.cos(angle[parent]), np.sin(angle[parent])
        x, y = placement.translation[:2]
        origin.append(origin[parent] + np.array([c * x - s * y, s * x + c * y]))
        angle.append(base + thetas[:, model.idx_qs[j]])

    def point(joint: int, xyz: Any) -> NDArray[np.float64]:
        c, s = np.cos(angle[joint]), np.sin(angle[joint])
        return origin[joint] + np.array([c * xyz[0] - s * xyz[1], s * xyz[0] + c * xyz[1]])

    return point
