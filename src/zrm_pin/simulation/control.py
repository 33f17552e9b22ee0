"""The controller: the paper's computed-torque law on the three motor angles.

The commanded acceleration is ``a_cmd = qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q)`` [rad/s^2] and the
torque is what the rigid model needs for it, ``tau = H(q) a_cmd + V(q, qd) + G(q) = S^T RNEA(S q, S qd,
S a_cmd)`` [N m], from the Pinocchio model of the tree (``S`` maps the motor angles to the nine tree
joint angles, see :mod:`zrm_pin.model.robot`). With exact model and no cap the tracking error obeys
``e'' + Kd e' + Kp e = 0``; the default gains ``Kp = 400 1/s^2``, ``Kd = 40 1/s`` make it critically damped
at 20 rad/s, fast against the 1.5 s motions of the paper, and are the same in every case.

This is the law's one home in Python (:class:`Gains` for ``a_cmd``, :class:`ComputedTorque` for the
torque); the compiled loop (``_simloop.cpp``) mirrors it line for line.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._checks import finite
from ..errors import SimulationError

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["ComputedTorque", "Gains"]


@dataclass(frozen=True)
class Gains:
    """Computed-torque gains, the same for the three motors.

    Attributes:
        Kp: Position gain [1/s^2], finite and >= 0.
        Kd: Rate gain [1/s], finite and >= 0.

    Raises:
        SimulationError: A gain is not a finite number >= 0.
    """

    Kp: float = 400.0
    Kd: float = 40.0

    def __post_init__(self) -> None:
        for name in ("Kp", "Kd"):
            v = finite(getattr(self, name), f"gain {name}", SimulationError, bound=None)
            if v < 0:
                raise SimulationError(f"gain {name} = {v:g} must be >= 0; give a gain of 0 or more "
                                      "[1/s^2 for Kp, 1/s for Kd]")

    def command(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the commanded acceleration ``qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q)`` [rad/s^2].

        Args:
            q_ref: Reference angles [rad], (3,).
            qd_ref: Reference rates [rad/s], (3,).
            qdd_ref: Reference accelerations [rad/s^2], (3,).
            q: Measured angles [rad], (3,).
            qd: Measured rates [rad/s], (3,).
        """
        return qdd_ref + self.Kd * (qd_ref - qd) + self.Kp * (q_ref - q)


class ComputedTorque:
    """The computed-torque law on a robot, with an optional torque cap.

    Args:
        robot: The robot whose Pinocchio model gives ``H``, ``V`` and ``G`` (a private ``pin.Data`` is used).
        gains: The gains.
        cap: Motor torque caps [N m], (3,), each > 0, or None; the applied torque is clipped to ``[-cap, cap]``.
    """

    def __init__(self, robot: Robot, gains: Gains, cap: NDArray[np.float64] | None = None) -> None:
        self.gains, self.cap = gains, cap
        self.S, self.model = robot.S, robot.model
        self.data = robot.model.createData()

    def wanted(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
               q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the torque the law asks for, ``S^T RNEA(S q, S qd, S a_cmd)`` [N m], (3,), before any cap.

        The arguments are those of :meth:`Gains.command`.
        """
        S = self.S
        a_cmd = self.gains.command(q_ref, qd_ref, qdd_ref, q, qd)
        return S.T @ pin.rnea(self.model, self.data, S @ q, S @ qd, S @ a_cmd)

    def __call__(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                 q: NDArray[np.float64], qd: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return ``(tau, wanted)``: the applied torque (clipped to the cap) and the wanted one [N m], each (3,).

        The arguments are those of :meth:`Gains.command`.
        """
        wanted = self.wanted(q_ref, qd_ref, qdd_ref, q, qd)
        tau = wanted if self.cap is None else np.clip(wanted, -self.cap, self.cap)
        return tau, wanted
