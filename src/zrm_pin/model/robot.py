"""The manipulator as a Pinocchio model: a URDF tree plus three loop closures.

:func:`load_robot` parses the URDF of :mod:`zrm_pin.model.urdf` and returns a
:class:`Robot` holding the Pinocchio model and data of the nine-joint tree,
the three closures as ``pin.RigidConstraintModel`` (3D point constraints),
and the linear map ``theta = S q`` from the three independent absolute angles
``q`` [rad] (link sets 1-4-6, 2-5-8, 3-7-9) to the nine tree joint angles.
The map is exact because every closure is a parallelogram: each tree joint
angle is a difference of two absolute angles.

The reduced dynamics follow from virtual work: the motors drive tree joints
``j1, j2, j3`` whose angles are ``q`` itself, so the motor torques are
``tau = S^T RNEA(S q, S qd, S qdd)`` and the mass matrix ``S^T M(S q) S``.
Gravity acts along -y with magnitude ``params.g``.

What a real arm adds (:mod:`zrm_pin.model.hardware`) is part of the model itself, so that CRBA, RNEA, the
constraint dynamics the simulation integrates and the momentum the base wrench comes from all carry it:

* a :class:`~zrm_pin.model.hardware.Payload` is a body on link 9's joint (``appendBodyToJoint``): its mass
  and inertia (a thin disc about z) at the end-effector point plus the offset, in link 9's frame;
* a motor's rotor (inertia ``J``, gear ratio ``N``) spins relative to the base at ``N qd``: its kinetic energy
  is ``J N^2 qd^2 / 2`` and its angular momentum about the base axis ``J N qd``. The model carries it as a
  massless disc of inertia ``J N`` about the axis on the motor's link (it turns at ``qd``: momentum
  ``J N qd``) plus ``model.armature = J N (N - 1)`` on the motor joint (joint-space inertia only, no
  momentum), so that the joint sees ``J N^2`` and the momentum ``J N qd``, both exactly, with the tree's
  nine joints unchanged (``nq = nv = 9``, the same ``S``). Why not the literal model, a rotor body on the
  base on a ``JointModelMimic`` of the motor with ratio N: Pinocchio 4.1 takes mimic joints in CRBA, RNEA
  and the centroidal algorithms but ``constraintDynamics`` refuses them ("This algorithm does not support
  Joint Mimic type in the model"); ``armature`` alone gives the reflected inertia but no momentum, and
  ``model.rotorInertia`` / ``rotorGearRatio`` are ignored by every algorithm. The tests check the split model
  against the literal mimic model and against Appendix A with the rotor terms written out by hand.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import has_shape, params_error, reals, shown, state, states
from ..errors import ParamsError, UrdfError
from .hardware import Motors, Payload, hardware_of
from .parameters import Params, checked_value
from .urdf import Mechanism, default_urdf_path, parse_mechanism, read_mechanism, urdf_string

#: A generic configuration [rad] at which declared closures are checked
#: (no parallelogram is flat there).
REFERENCE_Q = (0.9, 2.3, 3.6)

#: The configurations [rad] at which declared closures must close. A closure's gap is ``sum_k R(q_k) v_k``
#: (one constant vector v_k per link set); at these three the map from (v1, v2, v3) to the gaps is invertible
#: (its singular values are all near sqrt(3)), so a closure that closes at all three closes everywhere.
CLOSURE_CHECK_QS = (REFERENCE_Q, (-0.1, -2.89, 0.51), (1.4, 0.71, -0.09))

#: Largest closure gap accepted [m], plus :data:`CLOSURE_RTOL` times the mechanism's size.
CLOSURE_TOL = 1e-9

#: The rounding allowance of a closure gap per metre of the mechanism's size (its joint offsets and closure
#: points added up): about 50 units in the last place, as large arms round in larger steps.
CLOSURE_RTOL = 1e-14

#: Most random configurations :func:`check_balance` takes (about 30 us each: 30 s).
MAX_BALANCE_CONFIGURATIONS = 1_000_000

#: The name errors give a URDF generated from a parameter set.
GENERATED = "the URDF of the parameter set"

#: Steps per relative angle of the grid on which :meth:`Robot.mean_momentum_row` averages the momentum row. The
#: row is a first-harmonic trigonometric polynomial in the relative angles (every body's CM is a sum of
#: vectors turning with q1, q2 or q3, so its momentum is bilinear in them): the mean over any grid of
#: at least 2 steps per angle is exact.
MOMENTUM_GRID_STEPS = 4

#: Most steps per relative angle :meth:`Robot.momentum_rows` takes (its grid has the square of it).
MAX_MOMENTUM_GRID_STEPS = 300

#: Proximal settings for constraint dynamics (a planar point constraint has a
#: redundant row, see the pitfalls notes): accuracy, mu, max iterations.
PROXIMAL = (1e-12, 1e-12, 20)


@dataclass
class Robot:
    """The Pinocchio model of the manipulator and its reduced 3-DOF dynamics.

    Attributes:
        model: Pinocchio model of the nine-joint tree.
        data: Its data.
        constraint_models: The three loop closures (``RigidConstraintModel``,
            in a ``pin.StdVec_RigidConstraintModel``).
        constraint_datas: Their data (``pin.StdVec_RigidConstraintData``).
        S: (9, 3) map from ``q`` to the tree's joint angles (``model.nq`` order).
        mechanism: The checked URDF declarations.
        payload: The payload the model carries on link 9, or None.
        motors: The rotors and gears the model carries (see the module notes), or None (direct drive,
            rotors part of the links).
        mass: Total mass [kg] (the payload's included; rotors sit on the base and add none).
    """

    model: pin.Model
    data: pin.Data
    constraint_models: pin.StdVec_RigidConstraintModel
    constraint_datas: pin.StdVec_RigidConstraintData
    S: NDArray[np.float64]
    mechanism: Mechanism
    payload: Payload | None = None
    motors: Motors | None = None
    mass: float = field(init=False)

    def __post_init__(self) -> None:
        self.mass = float(sum(inert.mass for inert in self.model.inertias))

    @property
    def motor_indices(self) -> NDArray[np.int64]:
        """The indices in the tree's velocity (and torque) vector of the motor joints driving q1, q2, q3."""
        return np.array([self.model.idx_vs[self.model.getJointId(j)] for j in self.mechanism.motors])

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The nine tree joints ``j1`` .. ``j9`` in link order (joint ``ji`` carries link i; j1..j3 the motors).

        Per-joint values (:class:`~zrm_pin.model.hardware.Friction`) are in this order; :attr:`joint_indices`
        places them in the tree's velocity vector.
        """
        return tuple(joint for joint, _ in (self.mechanism.parents[f"link{i}"] for i in range(1, 10)))

    @property
    def joint_indices(self) -> NDArray[np.int64]:
        """The index in the tree's velocity (and torque) vector of each joint of :attr:`joint_names`."""
        return np.array([self.model.idx_vs[self.model.getJointId(j)] for j in self.joint_names])

    # -- maps -------------------------------------------------------------
    # Every method taking motor angles, rates, accelerations or torques checks them (zrm_pin._checks.state):
    # three finite real numbers each, angles at most 1e6 rad, rates and accelerations at most 1e30 rad/s,
    # rad/s^2 (MAX_INPUT, MAX_RATE), so that no result overflows; a bad one raises a ParamsError naming it.
    def tree_q(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the nine tree joint angles [rad] for absolute angles ``q`` [rad].

        Raises:
            ParamsError: ``q`` is not three finite real numbers of at most 1e6 rad.
        """
        return self.S @ state(q, "q", "rad")

    def _tree(self, value: ArrayLike, name: str, unit: str) -> NDArray[np.float64]:
        """Return ``S value`` for a checked motor-space vector ``value`` [unit]."""
        return self.S @ state(value, name, unit)

    # -- reduced dynamics -------------------------------------------------
    def mass_matrix(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the 3 x 3 reduced mass matrix ``S^T M S`` from CRBA [kg m^2].

        Raises:
            ParamsError: ``q`` is not three finite real numbers of at most 1e6 rad.
        """
        M = pin.crba(self.model, self.data, self.tree_q(q))
        M = np.triu(M) + np.triu(M, 1).T
        return self.S.T @ M @ self.S

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Return the three motor torques [N m] from RNEA on the tree.

        Args:
            q: Absolute angles [rad].
            qd: Rates [rad/s].
            qdd: Accelerations [rad/s^2].

        Raises:
            ParamsError: An argument is not three finite real numbers (angles at most 1e6 rad, rates and
                accelerations at most 1e30 rad/s, rad/s^2).
        """
        tau = pin.rnea(self.model, self.data, self.tree_q(q), self._tree(qd, "qd", "rad/s"),
                       self._tree(qdd, "qdd", "rad/s^2"))
        return self.S.T @ tau

    def gravity(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the motor torques that hold the arm still against gravity [N m]."""
        return self.S.T @ pin.computeGeneralizedGravity(self.model, self.data, self.tree_q(q))

    def center_of_mass(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the system CM in the base frame [m] (3 values)."""
        return np.array(pin.centerOfMass(self.model, self.data, self.tree_q(q)))

    def base_wrench(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Return the wrench the manipulator exerts on its base.

        Args:
            q: Absolute angles [rad], (3,) or (N, 3); qd rates [rad/s]; qdd accelerations [rad/s^2], of the
                same shape.

        Returns:
            ``[fx, fy, fz, nx, ny, nz]`` in the base frame, (6,) or (N, 6): force [N],
            moment about the motor axis point O [N m].

        Raises:
            ParamsError: An argument is not finite real numbers (bounded as for :meth:`inverse_dynamics`), or
                the shapes are not (3,) or (N, 3) alike.
        """
        qs = states(q, "q", "rad", single=True)
        one = qs.ndim == 1
        qds, qdds = ((state(x, name, unit) if one else states(x, name, unit, rows=len(qs)))
                     for x, name, unit in ((qd, "qd", "rad/s"), (qdd, "qdd", "rad/s^2")))
        qs, qds, qdds = (np.atleast_2d(x) for x in (qs, qds, qdds))
        w = self._tree_wrenches(qs @ self.S.T, qds @ self.S.T, qdds @ self.S.T)[0]
        return w[0] if one else w

    def tree_wrenches(self, thetas: ArrayLike, vs: ArrayLike, accs: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        """Return the base wrench and its static part for tree states, one per row.

        Computed from the multibody model's momentum (one
        ``computeCentroidalMomentumTimeVariation`` per state): the base applies
        ``f = dp/dt - M g`` and, about O, ``n = dh_O/dt - c x M g`` to the
        mechanism; the manipulator applies the opposite to its base. The
        static part is the weight ``M g`` and its moment ``c x M g``.

        Args:
            thetas: Tree joint angles [rad], (N, 9); vs rates [rad/s]; accs accelerations [rad/s^2].

        Returns:
            ``(wrench, static)``, each (N, 6) ``[fx, fy, fz, nx, ny, nz]`` [N, N m] about O.

        Raises:
            ParamsError: An argument is not an (N, 9) array of real numbers, the three of one N. Values of any
                size, NaN and infinities included, are taken: this is the simulator's interface, and a run that
                diverges gives such states before the simulator reports the divergence; their wrench is then not
                finite either (use :meth:`base_wrench` for checked, bounded motor states).
        """
        th = states(thetas, "thetas", "rad", width=9, bound=None, finite=False)
        v, a = (states(x, name, unit, width=9, rows=len(th), bound=None, finite=False)
                for x, name, unit in ((vs, "vs", "rad/s"), (accs, "accs", "rad/s^2")))
        return self._tree_wrenches(th, v, a)

    def _tree_wrenches(self, th: NDArray[np.float64], v: NDArray[np.float64],
                       a: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """:meth:`tree_wrenches` of checked arrays."""
        n = len(th)
        dp, dh, com = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
        rate, model, data = pin.computeCentroidalMomentumTimeVariation, self.model, self.data
        for k in range(n):
            h = rate(model, data, th[k], v[k], a[k])
            dp[k], dh[k], com[k] = h.linear, h.angular, data.com[0]
        return self._wrenches(dp, dh, com)

    def wrenches_from_momentum(self, dp: ArrayLike, dh: ArrayLike, com: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        """Return the base wrench and its static part from the mechanism's momentum rate, one state per row.

        Args:
            dp: Rate of the linear momentum [N], (N, 3).
            dh: Rate of the angular momentum about the CM [N m], (N, 3) (Pinocchio's ``dhg``).
            com: The CM [m], (N, 3).

        Returns:
            ``(wrench, static)`` as :meth:`tree_wrenches` returns them.

        Raises:
            ParamsError: An argument is not an (N, 3) array of real numbers, the three of one N (values of any
                size, NaN and infinities included, are taken, as by :meth:`tree_wrenches`).
        """
        dpa = states(dp, "dp", "N", bound=None, finite=False)
        dha, coma = (states(x, name, unit, rows=len(dpa), bound=None, finite=False)
                     for x, name, unit in ((dh, "dh", "N m"), (com, "com", "m")))
        return self._wrenches(dpa, dha, coma)

    def _wrenches(self, dp: NDArray[np.float64], dh: NDArray[np.float64],
                  com: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """:meth:`wrenches_from_momentum` of checked arrays."""
        weight = self.mass * np.asarray(self.model.gravity.linear, dtype=float)
        cw = np.cross(com, weight)
        wrench = -np.hstack([dp - weight, dh + np.cross(com, dp) - cw])
        return wrench, np.hstack([np.broadcast_to(weight, (len(dp), 3)), cw])

    def momentum_row(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return ``k(q)`` with the angular momentum about the base axis ``L = k(q) . qd`` [kg m^2] (3 values).

        From Pinocchio's centroidal map ``A_g`` (momentum about the CM ``c``): about O the angular
        momentum is ``h_g + c x p``; its z row, mapped through ``S``. Rotors included (``J N`` each).
        """
        Ag = pin.computeCentroidalMap(self.model, self.data, self.tree_q(q))
        c = np.asarray(self.data.com[0], dtype=float)
        about_o = Ag[3:] + pin.skew(c) @ Ag[:3]
        return np.asarray(about_o[2] @ self.S, dtype=np.float64)

    def momentum_row_drift(self, q: ArrayLike, qd: ArrayLike) -> float:
        """Return the momentum row's drift ``kdot(q, qd) . qd`` [N m]: the rate of the angular momentum about the
        base axis at ``qdd = 0``, so that ``dL/dt = k(q) . qdd + kdot . qd`` (:meth:`momentum_row`).

        From Pinocchio's momentum rate at zero acceleration (:meth:`tree_wrenches`: minus the moment about O the
        base applies beyond the static part); gravity plays no part. ``qd`` [rad/s] may hold NaN and infinities,
        as the states of a run that diverged do (the drift is then not finite; the run reports the divergence).

        Raises:
            ParamsError: ``q`` is not three finite real numbers of at most 1e6 rad, or ``qd`` not three real
                numbers.
        """
        th = self.tree_q(q)
        qda = reals(qd, "qd", params_error("qd", qd), "rad/s", bound=None, finite=False,
                    fix="give three joint rates [rad/s], one per motor")
        if qda.shape != (3,):
            raise ParamsError("qd", qd, f"qd {has_shape(qda.shape)}; give three joint rates [rad/s], one per motor")
        wrench, static = self._tree_wrenches(th[None], (self.S @ qda)[None], np.zeros((1, self.S.shape[0])))
        return -float(wrench[0, 5] - static[0, 5])

    def momentum_rows(self, steps: int = MOMENTUM_GRID_STEPS) -> NDArray[np.float64]:
        """Return :meth:`momentum_row` on a ``steps x steps`` grid of the relative angles, (steps^2, 3) [kg m^2].

        The momentum depends on the relative angles only (a turn of the whole arm about O changes none), so
        ``q1 = 0``, ``q2 - q1`` and ``q3 - q1`` on ``2 pi k / steps``. Tree configurations (flat parallelograms
        included) are fine: the momentum is the tree's.

        Raises:
            ParamsError: ``steps`` is not an integer from 2 to :data:`MAX_MOMENTUM_GRID_STEPS`.
        """
        if isinstance(steps, (bool, np.bool_)) or not isinstance(steps, (int, np.integer)) \
                or not 2 <= steps <= MAX_MOMENTUM_GRID_STEPS:
            raise ParamsError("steps", steps, f"steps = {shown(steps)} per relative angle: give an integer from 2 "
                              f"to {MAX_MOMENTUM_GRID_STEPS}")
        angles = 2.0 * np.pi * np.arange(steps) / steps
        return np.array([self.momentum_row((0.0, a, b)) for a in angles for b in angles])

    def mean_momentum_row(self) -> NDArray[np.float64]:
        """Return the momentum row averaged over the relative angles [kg m^2]: its constant part (3 values).

        Exact on the grid of :data:`MOMENTUM_GRID_STEPS` (the row is first-harmonic in the relative angles). For
        a balanced arm the row is this constant: the plane ``k . q = b`` then carries no angular momentum, so no
        base moment; for the paper's arm it is ``[h11, h22, h33]`` (Eq. A1), with rotors ``h_ii + J_i N_i``.
        """
        return np.asarray(self.momentum_rows().mean(axis=0), dtype=np.float64)

    def end_effector(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the end-effector point E in the base plane [m] (2 values)."""
        return self._tip(self.tree_q(q))

    def tree_end_effector(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Return E [m] (2 values) for tree joint angles ``theta`` [rad].

        Raises:
            ParamsError: ``theta`` is not nine finite real numbers of at most 1e6 rad.
        """
        return self._tip(state(theta, "theta", "rad", size=9))

    def _tip(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`tree_end_effector` of checked angles."""
        link, point = self.mechanism.end_effector
        pin.forwardKinematics(self.model, self.data, theta)
        jid = self.model.getJointId(self.mechanism.parents[link][0])
        return np.array(self.data.oMi[jid].act(np.array(point)))[:2]

    # -- closed-loop tree -------------------------------------------------
    def closure_gaps(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Return the distance between the two points of each closure [m].

        Raises:
            ParamsError: ``theta`` is not nine finite real numbers of at most 1e6 rad.
        """
        pin.forwardKinematics(self.model, self.data, state(theta, "theta", "rad", size=9))
        gaps = []
        for cm in self.constraint_models:
            p1 = self.data.oMi[cm.joint1_id].act(cm.joint1_placement).translation
            p2 = self.data.oMi[cm.joint2_id].act(cm.joint2_placement).translation
            gaps.append(float(np.linalg.norm(p1 - p2)))
        return np.array(gaps)


def _disc(mass: float, inertia: float) -> pin.Inertia:
    """Return a thin disc in the plane at its CM: ``inertia`` [kg m^2] about z, half of it about x and y."""
    return pin.Inertia(mass, np.zeros(3), np.diag([inertia / 2, inertia / 2, inertia]))


def _add_hardware(model: pin.Model, mech: Mechanism, payload: Payload | None, motors: Motors | None) -> None:
    """Put the payload and the rotors into the model (see the module notes)."""
    if payload is not None:
        link, point = mech.end_effector
        at = np.array(point, dtype=float) + np.array([*payload.offset, 0.0])
        model.appendBodyToJoint(model.getJointId(mech.parents[link][0]), _disc(payload.mass, payload.inertia),
                                pin.SE3(np.eye(3), at))
    if motors is not None:
        armature = np.array(model.armature, dtype=float)
        for joint, J, N in zip(mech.motors, motors.rotor_inertia, motors.gear_ratio, strict=True):
            jid = model.getJointId(joint)
            model.appendBodyToJoint(jid, _disc(0.0, J * N), pin.SE3.Identity())
            armature[model.idx_vs[jid]] += J * N * (N - 1.0)
        model.armature = armature


def _build(mech: Mechanism, gravity: float, path: str, payload: Payload | None = None,
           motors: Motors | None = None) -> Robot:
    try:
        model = pin.buildModelFromXML(mech.xml)
    except (ValueError, RuntimeError) as exc:
        raise UrdfError(path, f"{path}: Pinocchio cannot build a model from it ({exc})") from None
    _add_hardware(model, mech, payload, motors)
    model.gravity.linear = np.array([0.0, -gravity, 0.0])
    data = model.createData()
    S = np.zeros((model.nq, 3))
    for child, (joint, parent) in mech.parents.items():
        jid = model.getJointId(joint)
        col_child = mech.link_sets[child] - 1
        S[model.idx_qs[jid], col_child] += 1.0
        if parent in mech.link_sets:
            S[model.idx_qs[jid], mech.link_sets[parent] - 1] -= 1.0
    # Pinocchio's own vectors: passing Python lists costs a conversion (about 30 us) per call
    cms, cds = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
    for c in mech.closures:
        j1 = model.getJointId(mech.parents[c.link1][0])
        j2 = model.getJointId(mech.parents[c.link2][0])
        cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, j1, pin.SE3(np.eye(3), np.array(c.point1)),
                                      j2, pin.SE3(np.eye(3), np.array(c.point2)), pin.ReferenceFrame.LOCAL)
        cm.name = c.name
        cms.append(cm)
        cds.append(cm.createData())
    robot = Robot(model, data, cms, cds, S, mech, payload, motors)
    size = sum(float(np.linalg.norm(placement.translation)) for placement in model.jointPlacements)
    size += max(float(np.linalg.norm(p)) for c in mech.closures for p in (c.point1, c.point2))
    tol = CLOSURE_TOL + CLOSURE_RTOL * size
    for q in CLOSURE_CHECK_QS:
        gaps = robot.closure_gaps(robot.tree_q(q))
        for c, gap in zip(mech.closures, gaps, strict=True):
            if not gap <= tol:
                raise UrdfError(path, f"{path}: loop closure {shown(c.name)} ({c.link1}-{c.link2}) is open by "
                                f"{gap:.3g} m at q = {shown(list(q))} rad; fix its points or the link lengths",
                                c.name)
    return robot


def load_robot(source: Params | str | os.PathLike[str] | None = None, gravity: float | None = None, *,
               payload: Payload | None = None, motors: Motors | None = None) -> Robot:
    """Build the robot from a parameter set or a URDF file.

    Args:
        source: A :class:`Params` (its URDF is generated), a URDF path, or
            None for the packaged Table I URDF.
        gravity: Gravity magnitude [m/s^2] along -y. Default: ``params.g`` for
            a parameter set, 9.81 for a file.
        payload: A payload on link 9 (see the module notes), or None.
        motors: The rotors and gears of the motors, or None (direct drive).

    Raises:
        UrdfError: The file is not the mechanism (see :func:`~zrm_pin.model.urdf.parse_mechanism`) or its
            closures do not close at every configuration; ``source`` is neither.
        InputFileError: The file cannot be read.
        ParamsError: ``gravity`` is not a number in [0, 1e6] m/s^2; ``payload`` is not a Payload or
            ``motors`` not a Motors.
    """
    g = None if gravity is None else checked_value("gravity", gravity, "gravity")
    payload, motors = hardware_of(payload, motors)
    if isinstance(source, Params):
        mech = parse_mechanism(urdf_string(source), GENERATED)
        return _build(mech, source.g if g is None else g, GENERATED, payload, motors)
    if source is not None and (isinstance(source, bool) or not isinstance(source, (str, os.PathLike))):
        raise UrdfError("source", f"source = {shown(source)} is neither a Params nor a path; give a Params, "
                        "the path of a URDF file, or nothing for the packaged Table I")
    if source is not None and not os.fspath(source):
        raise UrdfError("", "the URDF path is empty; give the path of a URDF file")
    path = default_urdf_path() if source is None else source
    mech = read_mechanism(path)
    return _build(mech, 9.81 if g is None else g, str(path), payload, motors)



#: The gravity magnitude [m/s^2] at which :func:`check_balance` measures the gravity torques, whatever the
#: robot's own g (so that a design for space is checked too).
CHECK_GRAVITY = 9.81


def check_balance(robot: Robot, n: int = 1000, seed: int = 0) -> dict[str, float | int]:
    """Check a design with Pinocchio on random configurations.

    For a balanced design the reduced mass matrix is diagonal and constant,
    the gravity torques vanish, the system CM stays at O and the momentum row
    (:meth:`Robot.momentum_row`) is constant, so the plane normal is one.

    Args:
        robot: The robot to check.
        n: Number of random configurations (angles uniform in [-pi, pi)).
        seed: Random seed.

    Raises:
        ParamsError: ``robot`` is not a :class:`Robot`, ``n`` is not an integer in
            1..:data:`MAX_BALANCE_CONFIGURATIONS`, or ``seed`` is not an integer >= 0.

    Returns:
        ``configurations``; ``max_off_diagonal`` [kg m^2];
        ``max_diagonal_change`` (largest change of any h_ii from its value at
        q = 0) [kg m^2]; ``max_gravity_torque`` [N m] (at :data:`CHECK_GRAVITY`
        along -y whatever the robot's gravity); ``g``, the robot's own gravity
        [m/s^2], and ``max_gravity_torque_at_g`` [N m] there (gravity torques are
        linear in g); ``max_cm_offset`` [m];
        ``max_plane_variation``: the largest ``|k(q) / k1(q) - lambda|`` [-], the
        plane normal at a configuration against ``lambda``, the normal of the
        mean momentum row (:meth:`Robot.mean_momentum_row`).
    """
    if not isinstance(robot, Robot):
        raise ParamsError("robot", robot, f"robot = {shown(robot)} is not a Robot; give load_robot(...) or "
                          "arm.robot")
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParamsError("n", n, f"n = {shown(n)} configurations: give an integer >= 1 (none would check "
                          "nothing)")
    if n > MAX_BALANCE_CONFIGURATIONS:
        raise ParamsError("n", n, f"n = {shown(int(n))} configurations is more than {MAX_BALANCE_CONFIGURATIONS} "
                          "(each takes about 30 us); give at most that")
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParamsError("seed", seed, f"seed = {shown(seed)}: give an integer >= 0")
    rng = np.random.default_rng(seed)
    qs = rng.uniform(-np.pi, np.pi, size=(n, 3))
    H0 = np.diag(robot.mass_matrix(np.zeros(3)))
    k0 = robot.mean_momentum_row()
    lam = k0 / k0[0]
    saved = robot.model.gravity.linear.copy()
    robot.model.gravity.linear = np.array([0.0, -CHECK_GRAVITY, 0.0])
    off = diag = grav = cm = plane = 0.0
    try:
        for q in qs:
            H = robot.mass_matrix(q)
            off = max(off, float(np.abs(H - np.diag(np.diag(H))).max()))
            diag = max(diag, float(np.abs(np.diag(H) - H0).max()))
            grav = max(grav, float(np.abs(robot.gravity(q)).max()))
            cm = max(cm, float(np.linalg.norm(robot.center_of_mass(q))))
            k = robot.momentum_row(q)
            plane = max(plane, float(np.abs(k / k[0] - lam).max()))
    finally:
        robot.model.gravity.linear = saved
    g = float(np.linalg.norm(saved))
    return {"configurations": n, "max_off_diagonal": off, "max_diagonal_change": diag,
            "max_gravity_torque": grav, "g": g, "max_gravity_torque_at_g": grav * g / CHECK_GRAVITY,
            "max_cm_offset": cm, "max_plane_variation": plane}


def gravity_check_text(check: dict[str, float | int]) -> str:
    """Return what a balance check (:func:`check_balance`) says of gravity: the largest torque at the robot's g.

    At ``g = 0`` the gravity torques are zero by construction; the text says so and points at the CM offset,
    the figure that holds for any g (the torque it would give at :data:`CHECK_GRAVITY` is stated beside it).
    """
    g = check["g"]
    if g == 0:
        return (f"max |G| 0 N m at g = 0 m/s^2 (zero by construction; the CM offset is the balance that holds for "
                f"any g: it gives {check['max_gravity_torque']:.3e} N m at g = {CHECK_GRAVITY:g} m/s^2)")
    return f"max |G| {check['max_gravity_torque_at_g']:.3e} N m at g = {g:g} m/s^2"
