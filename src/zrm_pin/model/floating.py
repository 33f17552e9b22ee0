"""The arm on a free-floating base (a satellite): the same mechanism under a planar root joint.

:func:`load_floating` puts the fixed-base model of :mod:`zrm_pin.model.robot` (the URDF tree, its payload
and rotors) under a ``pin.JointModelPlanar()`` root joint that carries the base body
(:class:`~zrm_pin.model.hardware.FloatingBase`: its mass, its inertia about the motor axis O and its CM
offset), with the same three closures as ``RigidConstraintModel``. Pinocchio's ``appendModel`` grafts the
tree onto the base joint, so the links, payload and rotor discs are the fixed robot's, body for body; the
rotors' armature, which ``appendModel`` does not copy, is copied by hand.

Coordinates: the planar joint's configuration is ``(x, y, cos theta, sin theta)`` (4 numbers) and its
velocity ``(vx, vy, omega)`` in the base frame (3 numbers), so the model has ``nq = 13`` and ``nv = 12``;
the nine tree joints follow in the fixed robot's order. The motor angles ``q`` are relative to the base (what
the encoders read), the same ``q`` as on a fixed base; the link sets' inertial angles are ``theta + q``.
With ``T = blockdiag(I3, S)`` the 6 coordinates ``(base velocity, qd)`` map to the 12 velocities exactly
(every closure is a parallelogram), so the reduced mass matrix is ``T^T M T`` (CRBA) and the closure forces,
internal to the arm, drop out of the base rows.

Free flight. With no external force and gravity off the total momentum (linear, and angular about any fixed
point) is conserved; starting from rest it stays zero, so the base moves with the arm: the base rows of the
reduced momentum ``M_bb v_b + M_bm qd = 0`` give ``v_b = G(q) qd`` with ``G = -M_bb^-1 M_bm``
(:meth:`FloatingRobot.base_map`). Its last row is the attitude-rate row ``omega = r(q) . qd``
(:meth:`FloatingRobot.attitude_row`), which replaces the fixed-base momentum row ``k(q)`` in reaction null-space
planning on a floating base (:mod:`zrm_pin.planning.rns`). ``M_bm qd`` is the arm's momentum relative to the
base (linear, and angular about O), so for the decoupled design on its plane (arm CM fixed at O, ``k . qd =
0``) it is zero and the base stays still whatever its mass, inertia and CM offset. As the base grows, ``r``
tends to ``-k / I`` when the base CM is on the axis (the fixed-base row); with the CM off the axis it tends to
the arm's angular momentum about the system CM. See ``docs/floating_base.md``.

Units: SI (m, kg, kg m^2, rad, s; momentum kg m/s and kg m^2/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import params_error, shown, state
from ..errors import ParamsError
from .hardware import FloatingBase
from .robot import Robot

__all__ = ["BASE_FRAME", "BASE_JOINT", "FloatingRobot", "load_floating"]

#: Most ``|cos^2 + sin^2 - 1|`` of a configuration's base attitude taken (a unit vector, to rounding).
ATTITUDE_TOL = 1e-6

#: The name of the planar root joint and of the base body's frame in the floating model.
BASE_JOINT = "base_joint"
BASE_FRAME = "floating_base"

#: The tip frame added to the floating model (on link 9 at the end-effector point).
TIP_FRAME = "zrm_tip"


@dataclass
class FloatingRobot:
    """The Pinocchio model of the arm on a free-floating planar base.

    Attributes:
        model: Pinocchio model: the planar root joint (the base body) and the nine tree joints.
        data: Its data.
        constraint_models: The three loop closures (``pin.StdVec_RigidConstraintModel``).
        constraint_datas: Their data.
        robot: The fixed-base robot the tree comes from (its ``S``, mechanism, payload, motors).
        base: The base body.
        T: (12, 6) map from ``(v_b, qd)`` (base velocity in the base frame, motor rates) to the model's velocity.
        tip_frame: The id of the tip frame (link 9 at the end-effector point).
        motor: The motor joints' indices in the velocity vector, (3,).
    """

    model: pin.Model
    data: pin.Data
    constraint_models: pin.StdVec_RigidConstraintModel
    constraint_datas: pin.StdVec_RigidConstraintData
    robot: Robot
    base: FloatingBase
    T: NDArray[np.float64]
    tip_frame: int
    motor: NDArray[np.int64]

    # -- states -----------------------------------------------------------------
    # Every method checks its arguments (zrm_pin._checks.state): finite real numbers of the shape stated, at
    # most 1e6 for angles and positions, 1e30 for rates (so that no result overflows), a configuration's
    # (cos theta, sin theta) a unit vector; a bad one raises a ParamsError naming it.
    def configuration(self, q: ArrayLike, pose: ArrayLike = (0.0, 0.0, 0.0)) -> NDArray[np.float64]:
        """Return the model's configuration (13,) for motor angles ``q`` [rad] and base pose ``(x, y, theta)``
        [m, m, rad]."""
        qa = state(q, "q", "rad")
        x, y, th = state(pose, "pose", "m, m, rad", what="coordinate (x, y, theta)").tolist()
        return np.concatenate([[x, y, math.cos(th), math.sin(th)], self.robot.S @ qa])

    def velocity(self, qd: ArrayLike, v_base: ArrayLike | None = None) -> NDArray[np.float64]:
        """Return the model's velocity (12,) for motor rates ``qd`` [rad/s] and base velocity ``(vx, vy, omega)``
        in the base frame [m/s, m/s, rad/s] (default: zero; the zero-momentum one is ``base_map(q) @ qd``)."""
        qd = state(qd, "qd", "rad/s")
        vb = np.zeros(3) if v_base is None else state(v_base, "v_base", "m/s, m/s, rad/s",
                                                      what="component (vx, vy, omega)")
        return self._velocity(qd, vb)

    def _velocity(self, qd: NDArray[np.float64], vb: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`velocity` of checked rates."""
        return np.concatenate([vb, self.robot.S @ qd])

    @staticmethod
    def pose(qf: ArrayLike) -> NDArray[np.float64]:
        """Return the base pose ``(x, y, theta)`` [m, m, rad] of a configuration (theta in (-pi, pi])."""
        qf = _configuration(qf)
        return np.array([qf[0], qf[1], math.atan2(qf[3], qf[2])])

    def motors_of(self, qf: ArrayLike) -> NDArray[np.float64]:
        """Return the motor angles [rad] (relative to the base) of a configuration."""
        return _configuration(qf)[self.motor + 1]

    # -- dynamics ---------------------------------------------------------------
    def reduced_mass_matrix(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return ``T^T M T`` (6, 6) at motor angles ``q``: base (vx, vy, omega) then motors [kg, kg m, kg m^2].

        Independent of the base pose (the base velocity is in the base frame).
        """
        M = pin.crba(self.model, self.data, self.configuration(q))
        M = np.triu(M) + np.triu(M, 1).T
        return np.asarray(self.T.T @ M @ self.T)

    def base_map(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return ``G = -M_bb^-1 M_bm`` (3, 3): the base velocity ``(vx, vy, omega)`` per motor rate at zero
        total momentum [m/rad, m/rad, rad/rad]."""
        Mr = self.reduced_mass_matrix(q)
        return np.asarray(-np.linalg.solve(Mr[:3, :3], Mr[:3, 3:]))

    def attitude_row(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return ``r(q)`` with the base's attitude rate ``omega = r . qd`` at zero total momentum [-] (3 values)."""
        return self.base_map(q)[2]

    def momentum(self, qf: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Return the total momentum ``(px, py, Lz)`` in the inertial frame [kg m/s, kg m/s, kg m^2/s].

        From Pinocchio's ``computeCentroidalMomentum`` (about the system CM ``c``); ``Lz`` is about the inertial
        origin, ``h_g + c x p``.
        """
        qf, v = _configuration(qf), _velocity(v)
        h = pin.computeCentroidalMomentum(self.model, self.data, qf, v)
        c = np.array(self.data.com[0], dtype=float)
        p = np.asarray(h.linear, dtype=float)
        return np.array([p[0], p[1], h.angular[2] + c[0] * p[1] - c[1] * p[0]])

    def gross_momentum(self, qf: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Return the bodies' momenta added in magnitude: ``(sum |p_i|, sum |L_i|)`` [kg m/s, kg m^2/s].

        ``L_i`` about the inertial origin. The scale the conservation of the total momentum is judged against: a
        reactionless motion has zero total momentum but links that move.
        """
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, _configuration(qf), _velocity(v))
        lin = ang = 0.0
        for j in range(1, model.njoints):
            f = data.oMi[j].act(model.inertias[j] * data.v[j])
            lin += float(np.hypot(f.linear[0], f.linear[1]))
            ang += abs(float(f.angular[2]))
        return np.array([lin, ang])

    def center_of_mass(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the system CM (base and arm) in the base frame [m] (2 values)."""
        return np.array(pin.centerOfMass(self.model, self.data, self.configuration(q)), dtype=float)[:2]

    @property
    def mass(self) -> float:
        """Total mass, base and arm [kg]."""
        return float(sum(self.model.inertias[j].mass for j in range(1, self.model.njoints)))

    def tip(self, qf: ArrayLike) -> NDArray[np.float64]:
        """Return the end-effector point in the inertial frame [m] (2 values)."""
        pin.framesForwardKinematics(self.model, self.data, _configuration(qf))
        return np.array(self.data.oMf[self.tip_frame].translation, dtype=float)[:2]

    def generalized_jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the tip's inertial velocity per motor rate at zero total momentum, at base pose zero (2, 3) [m/rad].

        Umetani and Yoshida's generalized Jacobian: the tip Jacobian of the floating model times ``T [G; I]``
        (the base moving as the momentum makes it).
        """
        qf = self.configuration(q)
        Jf = pin.computeFrameJacobian(self.model, self.data, qf, self.tip_frame, pin.LOCAL_WORLD_ALIGNED)
        return np.asarray(Jf[:2] @ self.T @ np.vstack([self.base_map(q), np.eye(3)]))

    def convective(self, q: ArrayLike, qd: ArrayLike) -> tuple[NDArray[np.float64], float]:
        """Return the tip's inertial acceleration [m/s^2] (2,) and the base's angular acceleration [rad/s^2] at
        zero motor acceleration, at zero total momentum (rates ``qd``), base pose zero, gravity off.

        The base rows of the equations of motion, ``M_bb a_b + M_bm qdd + n_b = 0`` (no force on the base from
        outside, the closures internal), give ``a_b = -M_bb^-1 n_b`` at ``qdd = 0``, with ``n_b`` from
        Pinocchio's ``nonLinearEffects``; the tip's classical acceleration follows from the kinematics.
        """
        qf = self.configuration(q)
        qd = state(qd, "qd", "rad/s")
        v = self._velocity(qd, self.base_map(q) @ qd)
        model, data = self.model, self.data
        saved = model.gravity.linear.copy()
        model.gravity.linear = np.zeros(3)
        try:
            nle = pin.nonLinearEffects(model, data, qf, v)
        finally:
            model.gravity.linear = saved
        Mr = self.reduced_mass_matrix(q)
        ab = -np.linalg.solve(Mr[:3, :3], (self.T.T @ nle)[:3])
        a = self._velocity(np.zeros(3), ab)
        pin.forwardKinematics(model, data, qf, v, a)
        pin.updateFramePlacements(model, data)
        acc = pin.getFrameClassicalAcceleration(model, data, self.tip_frame, pin.LOCAL_WORLD_ALIGNED)
        return np.asarray(acc.linear, dtype=float)[:2], float(ab[2])


def _configuration(qf: ArrayLike) -> NDArray[np.float64]:
    """Return a floating model's configuration (13 numbers: x, y [m], cos theta, sin theta, nine angles [rad])."""
    out = state(qf, "qf", "m, -, rad", size=13, what="coordinate (x, y, cos theta, sin theta, j1..j9)")
    c, s = out[2], out[3]
    if not abs(c * c + s * s - 1.0) <= ATTITUDE_TOL:
        raise params_error("qf", qf)(f"qf[2:4] = ({shown(c)}, {shown(s)}) is not (cos theta, sin theta) of an "
                                     "attitude (not a unit vector); give FloatingRobot.configuration(q, pose)")
    return out


def _velocity(v: ArrayLike) -> NDArray[np.float64]:
    """Return a floating model's velocity (12 numbers: vx, vy [m/s], omega and nine joint rates [rad/s])."""
    return state(v, "v", "m/s, rad/s", size=12, what="component (vx, vy, omega, j1..j9)")


def load_floating(robot: Robot, base: FloatingBase) -> FloatingRobot:
    """Build the floating-base model of a fixed-base robot (see the module notes).

    Args:
        robot: The fixed-base robot (its tree, payload, rotors and gravity are kept).
        base: The base body.

    Raises:
        ParamsError: ``robot`` is not a :class:`~zrm_pin.model.robot.Robot` or ``base`` not a
            :class:`~zrm_pin.model.hardware.FloatingBase`.
    """
    if not isinstance(robot, Robot):
        raise ParamsError("robot", robot, f"robot = {shown(robot)} is not a Robot; give arm.robot")
    if not isinstance(base, FloatingBase):
        raise ParamsError("base", base, f"base = {shown(base)} is not a FloatingBase; give "
                          "FloatingBase(mass=..., inertia=..., cm=(x, y))")
    root = pin.Model()
    jid = root.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), BASE_JOINT)
    own = base.inertia_about_cm
    root.appendBodyToJoint(jid, pin.Inertia(base.mass, np.array([*base.cm, 0.0]), np.diag([own / 2, own / 2, own])),
                           pin.SE3.Identity())
    frame = root.addFrame(pin.Frame(BASE_FRAME, jid, 0, pin.SE3.Identity(), pin.FrameType.BODY))
    model = pin.appendModel(root, robot.model, frame, pin.SE3.Identity())
    armature = np.zeros(model.nv)
    armature[3:] = np.asarray(robot.model.armature, dtype=float)  # appendModel does not copy it
    model.armature = armature
    model.gravity.linear = np.asarray(robot.model.gravity.linear, dtype=float).copy()
    for j in range(1, robot.model.njoints):  # the tree in the same order, behind the base's 4 + 3 numbers
        if model.idx_qs[j + 1] != robot.model.idx_qs[j] + 4 or model.names[j + 1] != robot.model.names[j]:
            raise ParamsError("robot", robot, "the floating model's joints are not the fixed robot's in order")
    link, point = robot.mechanism.end_effector
    tip_joint = model.getJointId(robot.mechanism.parents[link][0])
    tip = model.addFrame(pin.Frame(TIP_FRAME, tip_joint, 0, pin.SE3(np.eye(3), np.array(point, dtype=float)),
                                   pin.FrameType.OP_FRAME))
    cms, cds = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
    for fixed in robot.constraint_models:
        j1 = model.getJointId(robot.model.names[fixed.joint1_id])
        j2 = model.getJointId(robot.model.names[fixed.joint2_id])
        cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, j1, fixed.joint1_placement, j2,
                                      fixed.joint2_placement, pin.ReferenceFrame.LOCAL)
        cm.name = fixed.name
        cms.append(cm)
        cds.append(cm.createData())
    T = np.zeros((model.nv, 6))
    T[:3, :3] = np.eye(3)
    T[3:, 3:] = robot.S
    motor = np.array([model.idx_vs[model.getJointId(j)] for j in robot.mechanism.motors])
    return FloatingRobot(model, model.createData(), cms, cds, robot, base, T, int(tip), motor)
