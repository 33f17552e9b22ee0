"""A simulated run and what is observed along it: motor states, torques, base wrench, closure gaps, tip.

The control loops (:mod:`~zrm_pin.simulation.closed_loop`) return tree states, torques and the base
wrench; the positions are computed after the loop, for all samples at once, by :func:`observe`: the
largest closure gap and the tip, from the planar forward kinematics of the tree.

A run also says whether it was reactionless (:attr:`SimulationResult.reaction`, the verdict of
:mod:`zrm_pin.reaction`) and whether it reached its goal, the reference's final configuration and its
tip: within :data:`GOAL_TIP_TOLERANCE` (0.1 mm) at the tip and :data:`GOAL_JOINT_TOLERANCE` (1 mrad) in
every motor angle at the end of the run. On a floating base the tip is judged in the inertial frame (what a
capture needs: the base carries the arm's frame away), against the reference's tip where its planner put it
(:attr:`SimulationResult.inertial_reference_tip`); the miss in the base frame is reported beside it.

A run on a free-floating base (:meth:`zrm_pin.arm.Arm.with_base`) also carries the base's pose, the total
momentum and the inertial tip path (:attr:`SimulationResult.base_pose` and the fields after it); its
``wrench`` is the wrench the arm exerts on the base body, in the base frame, its moment about the base's own CM
(what turns the base; about O when the CM is on the axis), and its summary adds the base keys (see
:meth:`SimulationResult.summary`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .._checks import state_rows
from ..errors import SimulationError
from ._inputs import given_robot

if TYPE_CHECKING:
    from ..model.hardware import FloatingBase
    from ..model.robot import Robot
    from ..reaction import ReactionVerdict

__all__ = ["GOAL_JOINT_TOLERANCE", "GOAL_TIP_TOLERANCE", "SimulationResult", "observe"]

#: A run reached its goal when its final tip is within this distance of the goal's tip [m] ...
GOAL_TIP_TOLERANCE = 1e-4

#: ... and every final motor angle within this of the goal configuration's [rad].
GOAL_JOINT_TOLERANCE = 1e-3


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
        q_goal: The goal: the reference's final configuration [rad], (3,).
        goal_point: Its tip [m], (2,) (the robot's forward kinematics).
        reaction: The reactionless verdict on the run (:func:`zrm_pin.reaction.reaction_verdict`).
        tau_max: The torque cap [N m] or None.
        limits_warning: Where the reference left the limits, for a run simulated with ``on_limits="warn"``
            (:func:`~zrm_pin.simulation.simulate`), else None.
        joint_friction: The friction torques on the plant's tree joints at each sample [N m], (N, nv) in the
            tree's velocity order (zero without friction; None for a result made without it).
        friction_smoothing: ``eps`` [rad/s] of the smooth sign the run's friction and compensation used, None
            for a run without either.
        control: The law: ``"computed-torque"``, ``"reaction-free"``
            (:mod:`~zrm_pin.simulation.reaction_free`) or ``"passive"``.
        removed_moment: For a reaction-free run, the moment [N m] the plain command would have put on the
            base beyond the budget, removed by the projection, at each sample, (N,); else None.
        reference_tip: The reference's tip at each sample [m], (N, 2), or None for a result made without it.
        plane_offset: For a reaction-free run, ``lambda . (q_ref - q)`` at each sample [rad], (N,): the part of
            the error no reactionless motion corrects; else None.
        base_pose: On a floating base, the base's pose ``(x, y, theta)`` in the inertial frame (the base frame
            at the start) at each sample [m, m, rad], (N, 3); None on a fixed base. ``q`` are then the motor
            angles relative to the base and ``end_effector`` the tip in the base frame.
        momentum: On a floating base, the total momentum ``(px, py, Lz)`` (``Lz`` about the inertial origin) at
            each sample [kg m/s, kg m/s, kg m^2/s], (N, 3), from Pinocchio's centroidal momentum; else None.
        gross_momentum: On a floating base, the bodies' momenta added in magnitude ``(sum |p_i|, sum |L_i|)``,
            the scale of the momentum drift, (N, 2); else None.
        inertial_tip: On a floating base, the tip in the inertial frame [m], (N, 2); else None.
        inertial_reference_tip: On a floating base, the reference's tip in the inertial frame as it was planned
            [m], (N, 2): ``FK(q_ref) + c(q_0) - c(q_ref)`` (``c``: the system CM in the base frame) for a
            reaction null-space path of the floating base (which tracks its line in the inertial frame), else
            ``FK(q_ref)`` (a path planned with the base at rest); its last sample is the goal the run is judged
            on. None on a fixed base.
        base: The floating base, or None (fixed).
        floating_control: On a floating base, the law (:data:`~zrm_pin.simulation.floating.FLOATING_CONTROLS`).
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
    q_goal: NDArray[np.float64]
    goal_point: NDArray[np.float64]
    reaction: ReactionVerdict
    tau_max: tuple[float, float, float] | None = None
    limits_warning: str | None = None
    joint_friction: NDArray[np.float64] | None = None
    friction_smoothing: float | None = None
    control: str = "computed-torque"
    removed_moment: NDArray[np.float64] | None = None
    reference_tip: NDArray[np.float64] | None = None
    plane_offset: NDArray[np.float64] | None = None
    base_pose: NDArray[np.float64] | None = None
    momentum: NDArray[np.float64] | None = None
    gross_momentum: NDArray[np.float64] | None = None
    inertial_tip: NDArray[np.float64] | None = None
    inertial_reference_tip: NDArray[np.float64] | None = None
    base: FloatingBase | None = None
    floating_control: str | None = None

    @property
    def dynamic_wrench(self) -> NDArray[np.float64]:
        """The dynamic part of the base wrench, ``wrench - static_wrench`` [N, N m], (N, 6)."""
        return self.wrench - self.static_wrench

    @property
    def torque_excess(self) -> float:
        """The largest ``|tau_wanted| / tau_max - 1`` over the run and the motors, 0 if never capped [-]."""
        if self.tau_max is None:
            return 0.0
        return max(float(np.max(np.abs(self.tau_wanted) / np.asarray(self.tau_max)) - 1.0), 0.0)

    @property
    def inertial_goal(self) -> bool:
        """Whether the goal is judged in the inertial frame (a floating base) rather than the base frame."""
        return self.inertial_tip is not None and self.inertial_reference_tip is not None

    @property
    def judged_goal_point(self) -> NDArray[np.float64]:
        """The goal's tip the run is judged on [m], (2,): in the inertial frame on a floating base, else
        :attr:`goal_point`."""
        if self.inertial_goal and self.inertial_reference_tip is not None:
            return np.asarray(self.inertial_reference_tip[-1], dtype=float)
        return self.goal_point

    @property
    def base_frame_goal_tip_error(self) -> float:
        """Distance of the final tip from the goal's tip in the base frame [m] (the arm's own frame)."""
        return float(np.hypot(*(self.end_effector[-1] - self.goal_point)))

    @property
    def goal_tip_error(self) -> float:
        """Distance of the final tip from the goal's tip [m]: in the inertial frame on a floating base, else in the
        base frame (fixed, the inertial frame too)."""
        if self.inertial_goal and self.inertial_tip is not None:
            return float(np.hypot(*(self.inertial_tip[-1] - self.judged_goal_point)))
        return self.base_frame_goal_tip_error

    @property
    def goal_joint_error(self) -> float:
        """Largest final motor-angle error from the goal configuration [rad]."""
        return float(np.abs(self.q[-1] - self.q_goal).max())

    @property
    def goal_reached(self) -> bool:
        """Whether the run ended within :data:`GOAL_TIP_TOLERANCE` and :data:`GOAL_JOINT_TOLERANCE` of the goal."""
        return self.goal_tip_error <= GOAL_TIP_TOLERANCE and self.goal_joint_error <= GOAL_JOINT_TOLERANCE

    @property
    def goal_text(self) -> str:
        """One line: whether the run reached its goal, by how much it missed it, and the tolerance."""
        frame = (f" in the inertial frame ({self.base_frame_goal_tip_error:.3g} m in the base frame)"
                 if self.inertial_goal else "")
        errors = (f"{self.goal_tip_error:.3g} m at the tip{frame} and {self.goal_joint_error:.3g} rad in the joints "
                  f"after {self.t[-1] - self.t[0]:.4g} s")
        within = f"(reached means within {GOAL_TIP_TOLERANCE:g} m and {GOAL_JOINT_TOLERANCE:g} rad)"
        if self.goal_reached:
            return f"reached the goal: {errors} {within}"
        capped = (f"; the motors were capped (the controller asked up to {1 + self.torque_excess:.3g} times "
                  "the cap)" if self.torque_excess > 0 else "")
        return f"missed the goal by {errors} {within}{capped}"

    @property
    def warnings(self) -> tuple[str, ...]:
        """The lines to warn the user with: the limits' if the reference left them, the verdict's if not
        reactionless, the goal's if missed."""
        lines = [] if self.limits_warning is None else [self.limits_warning]
        lines += [] if self.reaction.reactionless else [self.reaction.text]
        return tuple(lines if self.goal_reached else [*lines, self.goal_text])

    def summary(self) -> dict[str, Any]:
        """Return the run's figures (SI units), as ``zrm simulate --json`` prints them.

        A key that does not apply to the run is kept, as None. ``torque_excess`` is the largest
        ``|tau_wanted| / tau_max - 1`` over the run and the motors (0 if the cap was never reached; None without a
        cap); ``torque_saturated`` says whether it is > 0. ``goal_point`` is the goal's tip [m] (on a floating
        base in the inertial frame, :attr:`judged_goal_point`); ``goal_tip_error`` [m] and ``goal_joint_error``
        [rad] are the final errors from the goal; ``goal_reached`` says whether both are within
        ``goal_tip_tolerance`` and ``goal_joint_tolerance``. ``friction_smoothing`` is the smooth sign's rate of
        the run's friction [rad/s] (None without friction). The base moment splits into the momentum-change part
        ``peak_momentum_moment`` (the dynamic moment, what planning and control can remove) and the gravity part
        ``peak_gravity_moment`` (the weight on the CM offset, which no motion removes) [N m]. ``control`` names the
        law; ``peak_removed_moment`` and ``final_removed_moment`` [N m] are the largest and the last magnitude of
        the moment a reaction-free law removed, ``peak_plane_offset`` and ``final_plane_offset`` [rad] those of
        its plane offset (:attr:`plane_offset`; None for other laws); ``max_tip_error`` is the largest distance of
        the tip from the reference's tip [m] (None without it). Then the reactionless verdict's keys
        (:meth:`zrm_pin.reaction.ReactionVerdict.summary`), and on a floating base :meth:`base_summary`'s.
        """
        excess, removed = self.torque_excess, self.removed_moment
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
            "torque_excess": None if self.tau_max is None else excess,
            "goal_point": self.judged_goal_point.tolist(),
            "goal_tip_error": self.goal_tip_error,
            "goal_joint_error": self.goal_joint_error,
            "goal_reached": self.goal_reached,
            "goal_tip_tolerance": GOAL_TIP_TOLERANCE,
            "goal_joint_tolerance": GOAL_JOINT_TOLERANCE,
            "friction_smoothing": self.friction_smoothing,
            "peak_momentum_moment": float(np.abs(self.dynamic_wrench[:, 5]).max()),
            "peak_gravity_moment": float(np.abs(self.static_wrench[:, 5]).max()),
            "control": self.control,
            "peak_removed_moment": None if removed is None else float(np.abs(removed).max()),
            "final_removed_moment": None if removed is None else float(abs(removed[-1])),
            "peak_plane_offset": None if self.plane_offset is None else float(np.abs(self.plane_offset).max()),
            "final_plane_offset": None if self.plane_offset is None else float(abs(self.plane_offset[-1])),
            "max_tip_error": None if self.reference_tip is None
            else float(np.hypot(*(self.end_effector - self.reference_tip).T).max()),
        } | self.reaction.summary() | self.base_summary()

    def base_summary(self) -> dict[str, Any]:
        """Return the floating base's figures (empty on a fixed base), SI units.

        ``base_attitude_peak`` is the largest ``|theta|`` and ``base_attitude_final`` the final ``theta`` [rad];
        ``base_translation_peak`` and ``base_translation_final`` the largest and the final distance of the base
        origin O from its start [m]. ``momentum_drift`` is the larger of the linear and the angular drift, each the
        largest change of the total momentum from its start value over the peak of the bodies' momenta added in
        magnitude (:attr:`gross_momentum`; a drift of 0 over a scale of 0 is 0) [-]; ``linear_momentum_drift``
        [kg m/s] and ``angular_momentum_drift`` [kg m^2/s] are the changes themselves, ``peak_gross_momentum`` the
        scales. ``inertial_end_point`` is the final tip in the inertial frame [m] and ``max_inertial_tip_error``
        the largest distance of the inertial tip from the reference's planned inertial tip
        (:attr:`inertial_reference_tip`) [m]; ``base_frame_goal_point`` and ``base_frame_goal_tip_error`` are the
        goal's tip and the final miss in the base frame [m] (the goal itself is judged in the inertial frame).
        ``base`` names the base (``name``, ``mass`` [kg], ``inertia`` about the axis [kg m^2], ``cm`` [m]);
        ``floating_control`` the law.
        """
        pose, mom, gross = self.base_pose, self.momentum, self.gross_momentum
        if pose is None or mom is None or gross is None or self.base is None:
            return {}
        moved = np.hypot(*(pose[:, :2] - pose[0, :2]).T)
        change = np.abs(mom - mom[0])
        lin, ang = float(np.hypot(*change[:, :2].T).max()), float(change[:, 2].max())
        scale = gross.max(axis=0)
        drifts = [d / float(sc) if sc > 0 else (0.0 if d == 0 else float("inf"))
                  for d, sc in ((lin, scale[0]), (ang, scale[1]))]
        tip, planned = self.inertial_tip, self.inertial_reference_tip
        return {
            "base": {"name": self.base.name, "mass": self.base.mass, "inertia": self.base.inertia,
                     "cm": list(self.base.cm)},
            "floating_control": self.floating_control,
            "base_attitude_peak": float(np.abs(pose[:, 2]).max()),
            "base_attitude_final": float(pose[-1, 2]),
            "base_translation_peak": float(moved.max()),
            "base_translation_final": float(moved[-1]),
            "momentum_drift": max(drifts),
            "linear_momentum_drift": lin,
            "angular_momentum_drift": ang,
            "peak_gross_momentum": scale.tolist(),
            "inertial_end_point": None if tip is None else tip[-1].tolist(),
            "max_inertial_tip_error": None if tip is None or planned is None
            else float(np.hypot(*(tip - planned).T).max()),
            "base_frame_goal_point": self.goal_point.tolist(),
            "base_frame_goal_tip_error": self.base_frame_goal_tip_error,
        }


def observe(robot: Robot, thetas: NDArray) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the largest closure gap [m], (N,), and the tip position [m], (N, 2), along a run.

    Positions only, for all samples at once; they equal :meth:`Robot.closure_gaps` and
    :meth:`Robot.tree_end_effector` state by state (tests check it).

    Args:
        robot: The robot (of an arm: ``arm.robot``).
        thetas: Tree joint angles [rad], (N, nv), finite.

    Raises:
        SimulationError: Not a robot, or angles that are not a finite (N, nv) array.
    """
    robot = given_robot(robot)
    thetas = state_rows(thetas, "thetas", "rad", SimulationError, width=robot.model.nv)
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
