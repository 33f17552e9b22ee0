"""Reaction-free feedback: computed torque whose correction is chosen inside the reaction null space.

With the base fixed, the moment the arm puts on it about the base axis is, apart from gravity's static
part, minus the rate of the arm's angular momentum ``L = k(q)^T qd`` (:meth:`~zrm_pin.model.robot.Robot.momentum_row`,
rotors and payload included):

    dL/dt = k(q)^T qdd + kdot(q, qd)^T qd = k^T qdd + d(q, qd)  [N m],

where the drift ``d`` is the momentum rate at zero acceleration (Pinocchio's centroidal momentum rate at
``qdd = 0``, taken about the base axis). Plain computed torque commands ``w = qdd_ref + Kd e_d + Kp e``; its
feedback changes ``L`` whenever the error is not a reactionless motion. :class:`ReactionFree` commands
instead the acceleration nearest to ``w`` in the kinetic-energy metric among those with ``dL/dt = 0``:

    minimise (a - w)^T H (a - w)  subject to  k^T a + d = 0
    =>  a = w - H^-1 k (k^T w + d) / (k^T H^-1 k),

(the H-weighted projection: the change of torque ``H (a - w)`` is the smallest in the ``H^-1`` norm; all on the
controller's model). For a constant ``k`` and a reactionless reference (``k^T qdd_ref = 0``, ``d = 0``) this is
``a = qdd_ref + P (Kd e_d + Kp e)`` with ``P = I - H^-1 k k^T / (k^T H^-1 k)``, ``k^T P = 0``: the feedback is
projected, the reference kept. On the exact design ``k = H 1``, so ``H^-1 k = 1``: the part removed is a common
acceleration of the three motors, a rigid turn of the whole arm about the base axis, the one motion the arm cannot
make without pushing on the base. With a configuration-dependent ``k`` the drift and the reference's own mismatch
at the measured state are removed too, so that the commanded motion keeps ``dL/dt = 0`` at the state the arm is in.

The error it corrects. On the exact design the base momentum fixes the plane ``b = lambda . q`` the arm is on
(``k`` is parallel to ``lambda``), so a start off the reference's plane (``simulate(..., initial_offset=...)``)
cannot be brought back onto it without reaction: the projection would remove exactly that part of the joint
error and the arm would settle turned rigidly about the base axis, the tip off the goal. Given the arm
(``retarget``), the law therefore tracks the reference carried onto the run's own plane: at each instant
``q*`` with the reference's tip on the plane ``b(t) = lambda . q(t)`` (Newton from the reference,
:func:`~zrm_pin.planning.ik.newton_on_plane`), its rate and acceleration from
``[J; lambda] qd* = [xd_ref; 0]`` and ``[J; lambda] qdd* = [xdd_ref - Jdot qd*; 0]``, and
``w = qdd* + Kd (qd* - qd) + Kp (q* - q)``. The tip then converges to the reference's tip while the plane
offset ``lambda . (q_ref - q*)`` [rad], the part of the error no reactionless motion corrects, stays (it is
reported, :meth:`ReactionFree.plane_offsets`). Without ``retarget`` the law projects the joint-space command
``qdd_ref + Kd e_d + Kp e`` as it is.

What is removed is reported: the moment the unprojected command would have put on the base,
``m = k^T w + d`` [N m] (the part of the correction that cannot be made without reaction). A ``budget``
``beta`` in [0, 1] (0 by default) lets that fraction of it through, ``a = w - (1 - beta) H^-1 k m / (k^T H^-1 k)``:
the base then gets ``beta m`` (on the nominal model). With the base fixed, the motors on it and no gravity,
the base moment is minus the sum of the applied motor torques, and the law makes the torques it commands sum to
zero whatever the plant: a mass error in the plant changes the tracking, not the base moment. What does reach
the base is what the applied torques do not carry: gravity on a CM offset, joint friction at the motors, torque
caps.

:func:`~zrm_pin.simulation.comparison.compare_controllers` runs both laws on the same plant and reference, with the
same options.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._checks import finite
from ..errors import SimulationError
from ..planning.ik import MAX_NEWTON, newton_on_plane
from ..planning.kinematics import augmented_jacobian, forward_kinematics, jacobian
from ._inputs import robot_of
from .control import ComputedTorque, Gains, _state
from .friction import SMOOTHING

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.hardware import Friction
    from ..model.robot import Robot

__all__ = ["CONTROLS", "ReactionFree"]

#: The closed-loop laws :func:`~zrm_pin.simulation.simulate` takes (``control=``).
CONTROLS = ("computed-torque", "reaction-free")


class ReactionFree(ComputedTorque):
    """Computed torque with the acceleration projected onto zero base-momentum rate (see the module).

    Args:
        robot, gains, cap, compensation, smoothing: As for :class:`~zrm_pin.simulation.control.ComputedTorque`.
        budget: The fraction ``beta`` [-] of the removed moment let through, in [0, 1] (0: none).
        retarget: The arm whose plane normal and kinematics carry the reference onto the run's plane (see the
            module), or None: the joint-space error as it is.

    Raises:
        SimulationError: As :class:`~zrm_pin.simulation.control.ComputedTorque`, or a budget outside [0, 1].
    """

    def __init__(self, robot: Robot | Arm, gains: Gains, cap: NDArray[np.float64] | None = None,
                 compensation: Friction | None = None, smoothing: float = SMOOTHING, budget: float = 0.0,
                 retarget: Arm | None = None) -> None:
        self._build(robot_of(robot), gains, cap, compensation, smoothing, budget, retarget)

    def _build(self, robot: Robot, gains: Gains, cap: NDArray[np.float64] | None = None,
               compensation: Friction | None = None, smoothing: float = SMOOTHING, budget: float = 0.0,
               retarget: Arm | None = None) -> None:
        """Build the law on ``robot`` (the class's arguments)."""
        super()._build(robot, gains, cap, compensation, smoothing)
        self.retarget = retarget
        beta = finite(budget, "reaction budget", SimulationError, bound=None)
        if not 0.0 <= beta <= 1.0:
            raise SimulationError(f"reaction budget = {beta:g} is outside [0, 1]; give the fraction of the removed "
                                  "moment to let through (0, the default: none)")
        self.budget = beta

    def split(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
              q: NDArray[np.float64], qd: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        """Return ``(a, m)``: the commanded acceleration [rad/s^2], (3,), and the removed moment [N m].

        ``m = (1 - beta) (k^T w + d)`` is the base moment (on the controller's model) the plain command ``w``
        would have put beyond what the budget lets through. The arguments (and the errors) are those of
        :meth:`~zrm_pin.simulation.control.Gains.command`.
        """
        return self._split(*_state(q_ref, qd_ref, qdd_ref, q, qd))

    def _split(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
               q: NDArray[np.float64], qd: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        """:meth:`split` without the checks."""
        if self.retarget is not None:
            q_ref, qd_ref, qdd_ref = self._carried(q_ref, qd_ref, qdd_ref, float(self.retarget.lam @ q))
        w = self.gains._command(q_ref, qd_ref, qdd_ref, q, qd)
        robot = self.robot
        k = robot.momentum_row(q)
        drift = robot.momentum_row_drift(q, qd)  # dL/dt at qdd = 0 [N m]
        Hk = np.linalg.solve(robot.mass_matrix(q), k)
        removed = (1.0 - self.budget) * (float(k @ w) + drift)
        return w - Hk * (removed / float(k @ Hk)), removed

    def _acceleration(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                      q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """The projected acceleration the torque is computed for (:meth:`split`)."""
        return self._split(q_ref, qd_ref, qdd_ref, q, qd)[0]

    def _carried(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                 b: float) -> tuple[NDArray[np.float64], ...]:
        """Return the reference state carried onto the plane ``lambda . q = b`` [rad] at the same tip (the module)."""
        arm = self.retarget
        if arm is None:
            return q_ref, qd_ref, qdd_ref
        lam = arm.lam
        x_ref = forward_kinematics(arm, q_ref)
        guess = q_ref + lam * ((b - float(lam @ q_ref)) / float(lam @ lam))
        q, residual = newton_on_plane(arm, guess, x_ref, b, max_iter=MAX_NEWTON)
        if not residual <= 1e-10:
            raise SimulationError(f"the reference's tip ({x_ref[0]:.4g}, {x_ref[1]:.4g}) m is out of reach of the "
                                  f"run's plane b = {b:.6g} rad (Newton left {residual:.3g}); start nearer the "
                                  "reference (a smaller initial_offset) or use control='computed-torque'",
                                  point=x_ref, b=b)
        J_ref = jacobian(arm, q_ref)
        xd = J_ref @ qd_ref
        xdd = J_ref @ qdd_ref + _jdot_qd(arm, q_ref, qd_ref)
        A = augmented_jacobian(arm, q)
        qd = np.asarray(np.linalg.solve(A, np.r_[xd, 0.0]), dtype=np.float64)
        rhs = np.r_[np.asarray(xdd, dtype=np.float64) - _jdot_qd(arm, q, qd), 0.0]
        qdd = np.asarray(np.linalg.solve(A, rhs), dtype=np.float64)
        return q, qd, qdd

    def plane_offsets(self, q_ref: NDArray, q: NDArray) -> NDArray[np.float64]:
        """Return ``lambda . (q_ref - q)`` [rad] per (N, 3) row: the reference's plane offset from the run's, the
        part of the error no reactionless motion corrects (zeros without ``retarget``: not known)."""
        if self.retarget is None:
            return np.zeros(len(q))
        return np.asarray((np.asarray(q_ref) - np.asarray(q)) @ self.retarget.lam, dtype=np.float64)

    def removed_moments(self, q_ref: NDArray, qd_ref: NDArray, qdd_ref: NDArray, q: NDArray,
                        qd: NDArray) -> NDArray[np.float64]:
        """Return the removed moment [N m] (:meth:`split`) at every row of (N, 3) states, (N,)."""
        return np.array([self._split(*row)[1] for row in zip(q_ref, qd_ref, qdd_ref, q, qd, strict=True)])


def _jdot_qd(arm: Arm, q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``Jdot qd`` [m/s^2] of the tip (Eq. 16), the tip acceleration at ``qdd = 0``, (2,).

    The quantity of :func:`~zrm_pin.planning.kinematics.jacobian_drift`, its products and sums taken in another
    order: the two differ by rounding (about 1e-16 of the value), and the reaction-free runs rest on this one's.
    """
    l1, l5, l9 = arm.scalars[:3]
    r = np.array([l1, -l5, -l9]) * qd**2
    return -np.array([r @ np.cos(q), r @ np.sin(q)])
