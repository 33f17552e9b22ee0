"""The Robot: the manipulator as a Pinocchio model (a URDF tree plus three loop closures) and its dynamics.

:func:`~zrm_pin.model.robot.build.load_robot` parses the URDF of :mod:`zrm_pin.model.urdf` and returns a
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
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ..._checks import has_shape, params_error, reals, shown, state, states
from ...errors import ParamsError
from ..hardware import Motors, Payload
from ..urdf import Mechanism
from .momentum_harmonics import fit_momentum_harmonics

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
    _harmonics: tuple[NDArray[np.float64] | None] | None = field(init=False, default=None, repr=False)

    def __post_init__(self) -> None:
        self.mass = float(sum(inert.mass for inert in self.model.inertias))

    def momentum_harmonics(self) -> NDArray[np.float64] | None:
        """Return ``C`` (7, 3) [kg m^2] with :meth:`momentum_row` ``= C^T basis(q)``, or None where the first
        harmonic does not reproduce the row (:func:`~zrm_pin.model.robot.momentum_harmonics.fit_momentum_harmonics`;
        fitted once, kept by the robot)."""
        if self._harmonics is None:
            self._harmonics = (fit_momentum_harmonics(self.momentum_row),)
        return self._harmonics[0]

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
        return self._mass(self.tree_q(q))

    def mass_matrices(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the reduced mass matrices of many states, one per row: :meth:`mass_matrix` of each row, bit for
        bit, the states checked once for all rows (the tree states as in :meth:`inverse_dynamics_rows`).

        Args:
            q: Absolute angles [rad], (N, 3).

        Returns:
            The matrices, (N, 3, 3) [kg m^2].

        Raises:
            ParamsError: ``q`` is not an (N, 3) array of finite real numbers of at most 1e6 rad.
        """
        th = states(q, "q", "rad") @ self.S.T
        M = np.array([pin.crba(self.model, self.data, x) for x in th]).reshape(len(th), self.model.nv, self.model.nv)
        return self._reduced(M)

    def _mass(self, th: NDArray[np.float64]) -> NDArray[np.float64]:
        """``S^T M S`` [kg m^2] at the tree joint angles ``th`` [rad]."""
        return self._reduced(pin.crba(self.model, self.data, th))

    def _reduced(self, M: NDArray[np.float64]) -> NDArray[np.float64]:
        """``S^T M S`` [kg m^2] of CRBA's tree matrices ``M`` (..., nv, nv), their upper triangle made symmetric."""
        M = np.triu(M) + np.swapaxes(np.triu(M, 1), -1, -2)
        return np.asarray(self.S.T @ M @ self.S, dtype=np.float64)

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

    def inverse_dynamics_rows(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Return the motor torques [N m] of many states, one per row: :meth:`inverse_dynamics` of each row, bit
        for bit, with the states checked once for all rows instead of once per state.

        Args:
            q: Absolute angles [rad], (N, 3); qd rates [rad/s] and qdd accelerations [rad/s^2] of the same shape.

        Returns:
            The torques, (N, 3) [N m].

        Raises:
            ParamsError: An argument is not an (N, 3) array of finite real numbers (bounded as for
                :meth:`inverse_dynamics`), or the three are not of one N.
        """
        qs = states(q, "q", "rad")
        qds, qdds = (states(x, name, unit, rows=len(qs)) for x, name, unit in ((qd, "qd", "rad/s"),
                                                                               (qdd, "qdd", "rad/s^2")))
        # S q: each row of S is one difference of two angles (no sum of three), which every order of the
        # products rounds alike, so the rows' tree states are those of the single-state call bit for bit; S^T tau
        # sums up to five torques, and stays a product per row as the single-state call makes it
        th, v, a = (x @ self.S.T for x in (qs, qds, qdds))
        ST, model, data, rnea = self.S.T, self.model, self.data, pin.rnea
        out = np.empty((len(qs), 3))
        for k in range(len(qs)):
            out[k] = ST @ rnea(model, data, th[k], v[k], a[k])
        return out

    def gravity(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the motor torques that hold the arm still against gravity [N m]."""
        return self.S.T @ pin.computeGeneralizedGravity(self.model, self.data, self.tree_q(q))

    def center_of_mass(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the system CM in the base frame [m] (3 values)."""
        return np.array(pin.centerOfMass(self.model, self.data, self.tree_q(q)))

    def centers_of_mass(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the system CM of many states, one per row: :meth:`center_of_mass` of each row, bit for bit, the
        states checked once (q: absolute angles [rad], (N, 3); returns (N, 3) [m])."""
        th = states(q, "q", "rad") @ self.S.T
        return np.array([pin.centerOfMass(self.model, self.data, x) for x in th]).reshape(len(th), 3)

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
