"""Closed-loop simulation of the real mechanism: nine joints, three closures.

The state is the nine tree joint angles and rates; only the three base
motors (tree joints ``j1, j2, j3``) get torques; the loop closures are
Pinocchio ``RigidConstraintModel`` point constraints solved by
``constraintDynamics`` (proximal, since a planar point constraint has one
redundant row) with Baumgarte stabilisation. The reduced 3-DOF equations are
not used to move the arm: they are what the simulation is tested against.

Control: the paper's computed-torque scheme on the motor angles,
``tau = H(q) (qdd_d + Kd (qd_d - qd) + Kp (q_d - q)) + V + G``, with H, V, G
from the Pinocchio model (RNEA), the same gains in every case. Default gains
Kp = 400 s^-2, Kd = 40 s^-1: a critically damped error dynamics of natural
frequency 20 rad/s, fast against the 1.5 s motions of the paper.

Integration: the torque is computed at the control rate ``1/dt`` and held
over the step (zero-order hold, as a digital controller does); the
mechanism is integrated over each step by classical fourth-order Runge-Kutta.
With dt = 1 ms the local error is O(dt^5): halving dt changes the paper's
figures by less than 1e-9 N m (see the tests), so they show the mechanism,
not the integrator.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .dynamics import PROXIMAL, Robot
from .errors import SimulationError

#: Baumgarte gains of the closures [1/s^2, 1/s]: a 50 rad/s critically damped correction.
BAUMGARTE = (2500.0, 100.0)


class Reference(Protocol):
    """A timed joint trajectory: ``duration`` [s] and ``sample(t)`` -> (q, qd, qdd), each (N, 3)."""

    duration: float

    def sample(self, t: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]: ...


@dataclass(frozen=True)
class Gains:
    """Computed-torque gains: ``Kp`` [1/s^2] and ``Kd`` [1/s], the same for the three motors."""

    Kp: float = 400.0
    Kd: float = 40.0

    def __post_init__(self) -> None:
        for name in ("Kp", "Kd"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0:
                raise SimulationError(f"gain {name} = {v!r} must be finite and >= 0")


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
        """The dynamic part of the base wrench, ``wrench - static_wrench``."""
        return self.wrench - self.static_wrench

    def summary(self) -> dict[str, Any]:
        """Return the run's figures (SI units), as ``zrm simulate --json`` prints them."""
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


class _ClosedLoop:
    """Forward dynamics of the constrained tree, with the motor torques on j1..j3."""

    def __init__(self, robot: Robot, baumgarte: tuple[float, float]) -> None:
        self.robot = robot
        self.model, self.data = robot.model, robot.model.createData()
        self.cms, self.cds = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
        for cm in robot.constraint_models:
            cm = pin.RigidConstraintModel(cm)  # a copy: the robot keeps its own gains
            cm.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(*baumgarte))
            self.cms.append(cm)
            self.cds.append(cm.createData())
        pin.initConstraintDynamics(self.model, self.data, self.cms, self.cds)
        self.prox = pin.ProximalSettings(*PROXIMAL)
        self.motor = np.array([self.model.idx_vs[self.model.getJointId(f"j{k + 1}")] for k in range(3)])
        self.S = robot.S

    def acceleration(self, th: NDArray, v: NDArray, tau_motor: NDArray) -> NDArray:
        tau = np.zeros(self.model.nv)
        tau[self.motor] = tau_motor
        a = pin.constraintDynamics(self.model, self.data, th, v, tau, self.cms, self.cds, self.prox)
        if not np.all(np.isfinite(a)):
            raise SimulationError("constraint dynamics returned non-finite accelerations; the mechanism reached "
                                  "a singular (flat parallelogram) configuration")
        return np.array(a)


def closed_loop_acceleration(robot: Robot, q: NDArray, qd: NDArray, tau: NDArray) -> NDArray[np.float64]:
    """Return the motor accelerations [rad/s^2] of the closed-loop tree under motor torques ``tau`` [N m]."""
    loop = _ClosedLoop(robot, (0.0, 0.0))
    return loop.acceleration(robot.tree_q(q), robot.tree_q(qd), np.asarray(tau, dtype=float))[loop.motor]


def simulate(robot: Robot, reference: Reference, dt: float = 1e-3, gains: Gains | None = None,
             tau_max: tuple[float, float, float] | None = None, t_end: float | None = None,
             baumgarte: tuple[float, float] = BAUMGARTE, control: bool = True) -> SimulationResult:
    """Simulate the closed-loop mechanism tracking a reference under computed torque.

    Args:
        robot: The robot (its gravity is used).
        reference: The timed trajectory to track; the arm starts on it at rest-or-moving state ``sample(0)``.
        dt: Control period and integration step [s].
        gains: Computed-torque gains (default :class:`Gains`).
        tau_max: Optional motor torque caps [N m]; torques beyond are clipped and reported.
        t_end: Simulated time [s] (default: the reference's duration; after it the reference holds its end).
        baumgarte: Closure stabilisation gains (Kp [1/s^2], Kd [1/s]).
        control: If False the motors apply zero torque (a free, passive run, for energy checks).

    Raises:
        SimulationError: Bad step, gains or caps, or a singular configuration.
    """
    if not (np.isfinite(dt) and 0 < dt <= 0.05):
        raise SimulationError(f"dt = {dt!r} s must be in (0, 0.05]; 1e-3 is the default")
    T = float(reference.duration if t_end is None else t_end)
    if not (np.isfinite(T) and T > 0):
        raise SimulationError(f"simulated time {T!r} s must be positive and finite")
    if tau_max is not None:
        cap = np.asarray(tau_max, dtype=float)
        if cap.shape != (3,) or not np.all(np.isfinite(cap)) or np.any(cap <= 0):
            raise SimulationError(f"tau_max {tau_max!r} must be three positive torques [N m]")
    gains = gains or Gains()
    loop = _ClosedLoop(robot, baumgarte)
    n = int(round(T / dt))
    t = np.arange(n + 1) * dt
    q_ref, qd_ref, qdd_ref = (np.asarray(x, dtype=float) for x in reference.sample(np.minimum(t, reference.duration)))
    hold = t > reference.duration
    qd_ref[hold] = 0.0
    qdd_ref[hold] = 0.0
    S = robot.S
    th, v = S @ q_ref[0], S @ qd_ref[0]
    out = {k: np.zeros((n + 1, 3)) for k in ("q", "qd", "qdd", "tau", "tau_wanted")}
    thetas, vs, accs = np.zeros((n + 1, S.shape[0])), np.zeros((n + 1, S.shape[0])), np.zeros((n + 1, S.shape[0]))
    m = loop.motor
    for k in range(n + 1):
        q, qd = th[m], v[m]
        if control:
            a_cmd = qdd_ref[k] + gains.Kd * (qd_ref[k] - qd) + gains.Kp * (q_ref[k] - q)
            wanted = robot.inverse_dynamics(q, qd, a_cmd)
        else:
            wanted = np.zeros(3)
        tau = wanted if tau_max is None else np.clip(wanted, -cap, cap)
        a0 = loop.acceleration(th, v, tau)
        thetas[k], vs[k], accs[k] = th, v, a0
        out["q"][k], out["qd"][k], out["qdd"][k] = q, qd, a0[m]
        out["tau"][k], out["tau_wanted"][k] = tau, wanted
        if k == n:
            break
        # RK4 over one control period with the torque held
        k1v, k1a = v, a0
        k2v = v + 0.5 * dt * k1a
        k2a = loop.acceleration(th + 0.5 * dt * k1v, k2v, tau)
        k3v = v + 0.5 * dt * k2a
        k3a = loop.acceleration(th + 0.5 * dt * k2v, k3v, tau)
        k4v = v + dt * k3a
        k4a = loop.acceleration(th + dt * k3v, k4v, tau)
        th = th + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        v = v + dt / 6.0 * (k1a + 2 * k2a + 2 * k3a + k4a)
    wrench, static, gaps, tip = _observe(robot, thetas, vs, accs)
    return SimulationResult(t, out["q"], out["qd"], out["qdd"], q_ref, out["tau"], out["tau_wanted"], wrench, static,
                            gaps, tip, None if tau_max is None else tuple(float(c) for c in cap))


def _observe(robot: Robot, thetas: NDArray, vs: NDArray, accs: NDArray) -> tuple[NDArray, ...]:
    """Return base wrench, its static part, closure gaps and tip position along a run."""
    n = len(thetas)
    wrench, static, gaps, tip = np.zeros((n, 6)), np.zeros((n, 6)), np.zeros(n), np.zeros((n, 2))
    for k in range(n):
        wrench[k], static[k] = robot.tree_wrench(thetas[k], vs[k], accs[k])
        gaps[k] = robot.closure_gaps(thetas[k]).max()
        tip[k] = robot.tree_end_effector(thetas[k])
    return wrench, static, gaps, tip
