"""The controller: the paper's computed-torque law on the three motor angles.

The commanded acceleration is ``a_cmd = qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q)`` [rad/s^2] and the
torque is what the rigid model needs for it, ``tau = H(q) a_cmd + V(q, qd) + G(q) = S^T RNEA(S q, S qd,
S a_cmd)`` [N m], from the Pinocchio model of the tree (``S`` maps the motor angles to the nine tree
joint angles, see :mod:`zrm_pin.model.robot`). The model is the controller's: the robot the law is built
on, which :func:`~zrm_pin.simulation.simulate` lets differ from the plant it drives (``controller=``). A
nominal friction model can be compensated: the law then adds ``-S^T tau_f(S qd)``, the friction the
motors feel at the measured rates (:mod:`~zrm_pin.simulation.friction`). With exact model and no cap the
tracking error obeys
``e'' + Kd e' + Kp e = 0``; the default gains ``Kp = 400 1/s^2``, ``Kd = 40 1/s`` make it critically damped
at 20 rad/s, fast against the 1.5 s motions of the paper, and are the same in every case.

This is the law's one home in Python (:class:`Gains` for ``a_cmd``, :class:`ComputedTorque` for the
torque); the compiled loop (``_simloop.cpp``) mirrors it line for line. The public methods check what
they are given (three finite real numbers per argument); the Python loop calls their unchecked cores
(``_command``, ``_torques``) with states it made itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._checks import finite, per_motor, shown, vector
from ..errors import SimulationError
from ._inputs import OnRobot, robot_of
from .friction import SMOOTHING, TreeFriction, friction_of

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.hardware import Friction
    from ..model.robot import Robot

#: The arguments of the law: name and unit.
_STATE = (("q_ref", "rad"), ("qd_ref", "rad/s"), ("qdd_ref", "rad/s^2"), ("q", "rad"), ("qd", "rad/s"))

__all__ = ["ComputedTorque", "Gains"]


@dataclass(frozen=True)
class Gains:
    """Computed-torque gains, the same for the three motors.

    Attributes:
        Kp: Position gain [1/s^2], finite and >= 0 (kept as a float).
        Kd: Rate gain [1/s], finite and >= 0 (kept as a float).

    Raises:
        SimulationError: A gain is not a finite real number >= 0 (text and booleans are refused).
    """

    Kp: float = 400.0
    Kd: float = 40.0

    def __post_init__(self) -> None:
        for name, unit in (("Kp", "1/s^2"), ("Kd", "1/s")):
            value = getattr(self, name)
            if isinstance(value, (bool, np.bool_, str, bytes)):
                raise SimulationError(f"gain {name} = {shown(value)} is not a number; give a gain >= 0 [{unit}]")
            v = finite(value, f"gain {name}", SimulationError, bound=None)
            if v < 0:
                raise SimulationError(f"gain {name} = {v:g} must be >= 0; give a gain of 0 or more [{unit}]")
            object.__setattr__(self, name, v)

    def command(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the commanded acceleration ``qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q)`` [rad/s^2].

        Args:
            q_ref: Reference angles [rad], (3,).
            qd_ref: Reference rates [rad/s], (3,).
            qdd_ref: Reference accelerations [rad/s^2], (3,).
            q: Measured angles [rad], (3,).
            qd: Measured rates [rad/s], (3,).

        Raises:
            SimulationError: An argument is not three finite real numbers.
        """
        return self._command(*_state(q_ref, qd_ref, qdd_ref, q, qd))

    def _command(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                 q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`command` without the checks (the loop's own states)."""
        return qdd_ref + self.Kd * (qd_ref - qd) + self.Kp * (q_ref - q)


def _state(*values: object) -> tuple[NDArray[np.float64], ...]:
    """Return the law's five arguments as checked (3,) float arrays (see :meth:`Gains.command`)."""
    return tuple(vector(v, name, unit, SimulationError) for v, (name, unit) in zip(values, _STATE, strict=True))


class ComputedTorque(OnRobot):
    """The computed-torque law on a robot (the controller's model), with an optional torque cap.

    Args:
        robot: The robot whose Pinocchio model gives ``H``, ``V`` and ``G`` (a private ``pin.Data`` is used),
            or an arm (its robot).
        gains: The gains.
        cap: Motor torque caps [N m] (three, or one for all), each > 0, or None; the applied torque is
            clipped to ``[-cap, cap]``.
        compensation: The nominal friction model the law compensates (None, or all zero: none).
        smoothing: ``eps`` of its smooth sign [rad/s] (:data:`~zrm_pin.simulation.friction.SMOOTHING`).

    Attributes:
        robot: The controller's robot.
        compensation: The compensated friction on the robot's tree (:class:`~zrm_pin.simulation.friction.TreeFriction`),
            or None.

    Raises:
        SimulationError: Not a robot, gains that are not a :class:`Gains`, caps that are not three finite
            torques > 0, a compensation that is not a friction model, or a bad smoothing.
    """

    def __init__(self, robot: Robot | Arm, gains: Gains, cap: NDArray[np.float64] | None = None,
                 compensation: Friction | None = None, smoothing: float = SMOOTHING) -> None:
        self._build(robot_of(robot), gains, cap, compensation, smoothing)

    def _build(self, robot: Robot, gains: Gains, cap: NDArray[np.float64] | None = None,
               compensation: Friction | None = None, smoothing: float = SMOOTHING) -> None:
        """Build the law on ``robot`` (the class's arguments)."""
        if not isinstance(gains, Gains):
            raise SimulationError(f"gains {shown(gains)} is not a Gains; give zrm_pin.simulation.Gains(Kp=..., Kd=...)")
        self.gains = gains
        self.cap = None if cap is None else per_motor(cap, "tau_max", "N m", SimulationError)
        self.robot = robot
        self.S, self.model = robot.S, robot.model
        self.data = robot.model.createData()
        nominal = friction_of(compensation, "compensation")
        self.compensation = None if nominal is None else TreeFriction._on(robot, nominal, smoothing)

    def wanted(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
               q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the torque the law asks for, ``S^T RNEA(S q, S qd, S a_cmd)`` [N m], (3,), before any cap.

        With a compensation, minus the nominal friction the motors feel, ``S^T tau_f(S qd)``.

        The arguments (and the errors) are those of :meth:`Gains.command`.
        """
        return self._wanted(*_state(q_ref, qd_ref, qdd_ref, q, qd))

    def _wanted(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`wanted` without the checks."""
        S = self.S
        a_cmd = self._acceleration(q_ref, qd_ref, qdd_ref, q, qd)
        v = S @ qd
        tau = S.T @ pin.rnea(self.model, self.data, S @ q, v, S @ a_cmd)
        if self.compensation is not None:
            tau = tau - S.T @ self.compensation._torques(v)
        return tau

    def _acceleration(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                      q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """The commanded acceleration [rad/s^2] the torque is computed for (the gains' ``a_cmd``; a subclass,
        :class:`~zrm_pin.simulation.reaction_free.ReactionFree`, projects it)."""
        return self.gains._command(q_ref, qd_ref, qdd_ref, q, qd)

    def __call__(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                 q: NDArray[np.float64], qd: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return ``(tau, wanted)``: the applied torque (clipped to the cap) and the wanted one [N m], each (3,).

        The arguments (and the errors) are those of :meth:`Gains.command`.
        """
        return self._torques(*_state(q_ref, qd_ref, qdd_ref, q, qd))

    def _torques(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                 q: NDArray[np.float64], qd: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``self(...)`` without the checks: the Python loop's call, with the states it made."""
        wanted = self._wanted(q_ref, qd_ref, qdd_ref, q, qd)
        tau = wanted if self.cap is None else np.clip(wanted, -self.cap, self.cap)
        return tau, wanted
