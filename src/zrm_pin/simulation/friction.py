"""Joint friction in the simulation: the law, its smooth sign and its reflection on the three motors.

Every tree joint (the three motors and the six passive joints) can carry Coulomb friction ``c`` [N m] and
viscous friction ``v`` [N m s/rad] (:class:`~zrm_pin.model.hardware.Friction`); the torque it puts on the
joint's child link is

    ``tau_f = -(c tanh(qd / eps) + v qd)``  [N m], ``qd`` the joint's rate [rad/s],

and the opposite on its parent (the base, for the motor joints). This module is the law's one home in
Python (:class:`TreeFriction`); the compiled loop (``_simloop.cpp``) mirrors it line for line.

The sign is smoothed, ``tanh(qd / eps)`` with ``eps`` = :data:`SMOOTHING` (1e-3 rad/s), or more where the step
needs it (:func:`stable_smoothing`), unless the caller gives another. The exact ``sign`` is discontinuous at
rest: a fixed-step integrator then flips the full Coulomb torque from step to step around ``qd = 0``
(chattering, a velocity jitter of about ``c dt / h``) and RK4 loses its order at every crossing. The smooth
sign is continuous and RK4 keeps its order; the price is that below ``eps`` Coulomb friction acts as a viscous
one of ``c / eps``, so nothing sticks: a joint held by less than ``c`` creeps at about ``eps tau / c`` instead
of sticking (no stiction or breakaway torque is modelled; at 1e-3 rad/s that is at most 1.5 mrad over the
paper's 1.5 s motions). The slope ``c / eps`` also makes the dynamics stiff near rest:
:func:`stable_smoothing` finds the smallest ``eps`` that a step of RK4 can take (about ``c dt / (0.05 kg
m^2)`` on the paper's arm: 1e-3 rad/s holds at 1 ms for Coulomb friction up to about 0.05 N m per joint).

The passive joints' friction reaches the motors through the closures: the tree angles are linear in the
motor angles, ``theta = S q`` (:attr:`zrm_pin.model.robot.Robot.S`), so by virtual work the friction the
motors feel is ``S^T tau_f(S qd)`` (:meth:`TreeFriction.on_motors`); a controller compensating a nominal
friction model adds its opposite (:class:`~zrm_pin.simulation.control.ComputedTorque`).

The coefficients are given per tree joint in the order :class:`~zrm_pin.model.hardware.Friction` names
(:attr:`~zrm_pin.model.robot.Robot.joint_names`: ``j1`` .. ``j9``, joint ``ji`` carrying link i, j1..j3 the
motors) and placed on the robot's velocity vector by :attr:`~zrm_pin.model.robot.Robot.joint_indices`
(:func:`~zrm_pin.arm.tree_coefficients`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import positive, shown, state_rows, vector
from ..arm import tree_coefficients
from ..errors import SimulationError
from ..model.hardware import Friction
from ._inputs import OnRobot, given_robot, robot_of

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.robot import Robot

__all__ = ["RK4_STIFFNESS", "SMOOTHING", "TreeFriction", "friction_of", "friction_torques", "stable_smoothing",
           "tree_coefficients"]

#: The rate [rad/s] of the smooth sign ``tanh(qd / eps)`` of Coulomb friction (see the module docstring).
SMOOTHING = 1e-3

#: Largest ``dt`` times the friction's stiffest rate that :func:`stable_smoothing` lets through [-]: RK4 is stable
#: on the negative real axis up to 2.785; below 2 its damping error stays under 10 % per step.
RK4_STIFFNESS = 2.0


def friction_of(value: object, name: str) -> Friction | None:
    """Return a checked friction model, or None for none (``None`` or all coefficients zero).

    Raises:
        SimulationError: ``value`` is neither None nor a :class:`~zrm_pin.model.hardware.Friction`.
    """
    if value is None:
        return None
    if not isinstance(value, Friction):
        raise SimulationError(f"{name} = {shown(value)} is not a Friction; give zrm_pin.model.hardware.Friction("
                              "coulomb=[N m], viscous=[N m s/rad]) or None")
    return None if value.is_zero else value


class TreeFriction(OnRobot):
    """A friction model placed on a robot's tree: ``tau_f(v) = -(c tanh(v / eps) + v_c v)`` per joint.

    Args:
        robot: The robot, or an arm (its robot).
        friction: The coefficients (:class:`~zrm_pin.model.hardware.Friction`).
        smoothing: ``eps`` of the smooth sign [rad/s], > 0.

    Attributes:
        coulomb, viscous: The coefficients on the robot's velocity vector [N m, N m s/rad], each (nv,).
        smoothing: ``eps`` [rad/s].
        S: The robot's map from motor to tree angles, (nv, 3).

    Raises:
        SimulationError: Not a robot or a friction model, or a smoothing that is not a finite rate > 0.
    """

    def __init__(self, robot: Robot | Arm, friction: Friction, smoothing: float = SMOOTHING) -> None:
        self._build(robot_of(robot), friction, smoothing)

    def _build(self, robot: Robot, friction: Friction, smoothing: float = SMOOTHING) -> None:
        """Place ``friction`` on ``robot``'s tree (the class's arguments)."""
        self.coulomb, self.viscous = tree_coefficients(robot, friction)
        self.smoothing = positive(smoothing, "friction_smoothing", "rad/s", SimulationError)
        self.friction = friction
        self.S = robot.S

    def torques(self, v: ArrayLike) -> NDArray[np.float64]:
        """Return the friction torques [N m] at tree rates ``v`` [rad/s], (nv,) or (N, nv) as ``v``.

        Raises:
            SimulationError: ``v`` is not finite rates, one per tree joint (a row per state).
        """
        nv = len(self.coulomb)
        arr = np.asarray(v)
        checked = (vector(v, "v", "rad/s", SimulationError, size=nv) if arr.ndim == 1
                   else state_rows(v, "v", "rad/s", SimulationError, width=nv))
        return self._torques(checked)

    def _torques(self, v: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`torques` without the checks (the loops' own states)."""
        return -(self.coulomb * np.tanh(v / self.smoothing) + self.viscous * v)

    def on_motors(self, qd: ArrayLike) -> NDArray[np.float64]:
        """Return the friction the motors feel, ``S^T tau_f(S qd)`` [N m], at motor rates ``qd`` [rad/s], (3,).

        Raises:
            SimulationError: ``qd`` is not three finite rates.
        """
        return self._on_motors(vector(qd, "qd", "rad/s", SimulationError))

    def _on_motors(self, qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`on_motors` without the checks."""
        return self.S.T @ self._torques(self.S @ qd)


def friction_torques(robot: Robot | Arm, friction: Friction, v: ArrayLike, smoothing: float = SMOOTHING
                     ) -> NDArray[np.float64]:
    """Return the friction torques ``-(c tanh(v / eps) + v_c v)`` [N m] at tree rates ``v`` [rad/s].

    Args:
        robot: The robot, or an arm (its robot).
        friction: The coefficients.
        v: Tree joint rates [rad/s], (nv,) or (N, nv) (Pinocchio's velocity order).
        smoothing: ``eps`` of the smooth sign [rad/s], > 0.

    Raises:
        SimulationError: Bad robot, friction model, rates or smoothing.
    """
    return TreeFriction(robot, friction, smoothing).torques(v)


def stable_smoothing(robot: Robot, q: ArrayLike, dt: float, *models: TreeFriction | None,
                     given: bool = False) -> float:
    """Return the smooth sign's rate ``eps`` [rad/s] a step of RK4 can take, for a plant's friction and a compensation.

    Near rest the smooth sign's slope ``c / eps`` acts as a damper; with the mass matrix ``H`` the fastest
    rate it brings is the largest eigenvalue of ``H^-1 S^T diag(c / eps + v_c) S`` [1/s] (at ``q``; nearly
    constant on this mechanism). ``dt`` times it must be at most :data:`RK4_STIFFNESS`. The answer is the
    models' own ``eps`` if that is stable, else (unless ``given``) the smallest larger one that is, to two
    significant digits rounded up.

    Args:
        robot: The plant's robot (its mass matrix at ``q``).
        q: A configuration [rad], (3,).
        dt: The integration step [s].
        models: The plant's friction and the controller's compensation (None: none), of one ``eps``.
        given: The user chose ``eps``: refuse it if it is too small instead of raising it.

    Raises:
        SimulationError: The viscous friction alone is too stiff for ``dt`` (lower it), or with ``given`` the
            smoothing is too small for ``dt`` (the message says what would do).
    """
    robot = given_robot(robot)
    models_ = [m for m in models if m is not None]
    if not models_:
        return SMOOTHING
    H = robot.mass_matrix(q)
    eps = models_[0].smoothing

    def fits(e: float) -> bool:
        return all(dt * _rate(H, m, e) <= RK4_STIFFNESS for m in models_)

    if fits(eps):
        return eps
    worst = max(models_, key=lambda m: _rate(H, m, eps))
    rate = _rate(H, worst, eps)
    head = (f"friction too stiff for dt = {dt:g} s: Coulomb up to {worst.coulomb.max():.3g} N m over a smooth sign "
            f"of {eps:g} rad/s and viscous up to {worst.viscous.max():.3g} N m s/rad bring a rate of {rate:.3g} 1/s "
            f"(dt x rate = {dt * rate:.3g} > {RK4_STIFFNESS:g})")
    if not fits(math.inf):  # the viscous part alone is too stiff
        raise SimulationError(f"{head}; lower dt to {_rounded(RK4_STIFFNESS / rate, math.floor):g} s", limit="dt",
                              value=dt, upper=_rounded(RK4_STIFFNESS / rate, math.floor))
    low, high = eps, 2.0 * eps
    while not fits(high):
        low, high = high, 2.0 * high
    for _ in range(60):  # bisection on the smoothing that just fits
        mid = 0.5 * (low + high)
        low, high = (low, mid) if fits(mid) else (mid, high)
    needed = _rounded(high, math.ceil)
    if given:
        raise SimulationError(f"{head}; raise friction_smoothing to {needed:g} rad/s or more (or leave it out: "
                              f"then it is raised as needed), or lower dt to "
                              f"{_rounded(RK4_STIFFNESS / rate, math.floor):g} s", limit="friction_smoothing",
                              value=eps, lower=needed)
    return needed


def _rate(H: NDArray[np.float64], model: TreeFriction, eps: float) -> float:
    """Return the fastest rate [1/s] of ``H^-1 S^T diag(c / eps + v_c) S`` (see :func:`stable_smoothing`)."""
    slope = model.coulomb / eps + model.viscous
    D = model.S.T @ (slope[:, None] * model.S)
    return float(np.max(np.abs(np.linalg.eigvals(np.linalg.solve(H, D)))))


def _rounded(x: float, way: Callable[[float], int]) -> float:
    """Return ``x`` > 0 to two significant digits, rounded up (``math.ceil``) or down (``math.floor``)."""
    unit = 10.0 ** (math.floor(math.log10(x)) - 1)
    return float(way(x / unit) * unit)
