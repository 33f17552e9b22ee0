"""The closed-loop mechanism on a compliant base: the base rocks on its springs while the motors track the motion.

:func:`simulate_compliant` runs the floating loop of :mod:`~zrm_pin.simulation.floating` (the 12-velocity model,
RK4 with ``pin.integrate``, in Python: the compiled loop has no base joint) on the model of
:mod:`zrm_pin.model.compliant`: the springs' and dampers' generalized forces on the planar base joint, and, for a
base pinned on the motor axis, one more closure holding O to the ground. The motors track the planned joint angles
relative to the base, as a real arm controller does: the fixed-base computed torque from the motor encoders alone
(``floating_control="fixed"``), unaware of the base's motion. The run goes on for ``settle`` seconds after the
motion ends (the reference then holds its end at rest): the residual vibration is measured there.

What is read (:meth:`CompliantResult.summary`): the largest base rotation from its final static equilibrium after
the motion ends (``base_residual_attitude``, rad), the largest translation (``base_residual_translation``, m), the
vibration energy left at the end of the motion (``base_residual_energy``: the system's kinetic energy and the
springs' energy about the final equilibrium, J), the tip's largest distance from the goal in the ground frame after
the end (``tip_residual``, m), and the base's modes at the start. The energy balance of the whole run (kinetic,
gravity and spring energy against the motors' work and the dampers' dissipation,
:attr:`CompliantResult.energy_balance_error`) checks the integration.

Joint friction is not modelled on a compliant base (an arm with friction is refused).

Units: SI (s, rad, m, N m, J).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import per_motor, positive, shown
from ..arm import Arm
from ..errors import SimulationError
from ..model.compliant import BaseModes, CompliantBase, CompliantRobot, load_compliant
from ._inputs import reference_duration, reference_samples
from .closed_loop import BAUMGARTE, ClosedLoop
from .control import Gains
from .floating import FloatingLoop, floating_law, floating_loop
from .simulator import MAX_DT, MAX_STEPS, MIN_DT

__all__ = ["SETTLE_PERIODS", "CompliantLoop", "CompliantResult", "simulate_compliant"]

#: The default settle time, in periods of the base's slowest mode.
SETTLE_PERIODS = 3.0


class CompliantLoop(FloatingLoop):
    """Forward dynamics of the constrained tree on its compliant base (the springs and dampers on the base joint).

    Args:
        compliant: The arm on its compliant base.
        baumgarte: Closure stabilisation gains (Kp [1/s^2], Kd [1/s]), checked by the caller; the pin's too.
    """

    def __init__(self, compliant: CompliantRobot, baumgarte: tuple[float, float]) -> None:
        super().__init__(compliant.floating, baumgarte)
        self.compliant = compliant
        if compliant.pin is not None:
            cm = pin.RigidConstraintModel(compliant.pin)
            cm.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(*baumgarte))
            self.cms.append(cm)
            self.cds.append(cm.createData())
            pin.initConstraintDynamics(self.model, self.data, self.cms, self.cds)

    def acceleration(self, qf: NDArray[np.float64], v: NDArray[np.float64],
                     tau_motor: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the accelerations (12,) at ``qf`` (13,), ``v`` (12,) under motor torques ``tau_motor`` [N m] (3,)
        and the base's springs and dampers."""
        tau = np.zeros(self.model.nv)
        tau[self.motor] = tau_motor
        tau[:3] = self.compliant.base_forces(_pose(qf), v[:3])
        return np.asarray(pin.constraintDynamics(self.model, self.data, qf, v, tau, self.cms, self.cds, self.prox))


def _pose(qf: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the base pose ``(x, y, theta)`` [m, m, rad] of a configuration (13,)."""
    return np.array([qf[0], qf[1], math.atan2(qf[3], qf[2])])


@dataclass(frozen=True)
class CompliantResult:
    """A run on a compliant base, one row per control instant (see the module notes).

    Attributes:
        name: What ran (a label for tables and plots).
        t: Times [s], (N,).
        pose: Base pose ``(x, y, theta)`` in the ground frame [m, m, rad], (N, 3).
        q, q_ref: Motor angles relative to the base, run and reference [rad], (N, 3).
        tau: Motor torques [N m], (N, 3).
        tip: The end-effector point in the ground frame [m], (N, 2).
        goal_tip: The goal point (the reference's end on the undeflected base) [m], (2,).
        duration: The motion's duration [s] (its end starts the settle time).
        settle: The time simulated after it [s].
        modes: The base's modes at the start.
        equilibrium: The base rotation of the final static equilibrium [rad].
        residual_energy: The vibration energy at the motion's end [J].
        energy_balance_error: The largest ``|E(t) - E(0) - W_motors + D_dampers|`` over the run [J].
        energy_scale: The run's energy flow, ``max |W_motors| + D_dampers`` [J], the error is judged against.
        base: The compliant base.
    """

    name: str
    t: NDArray[np.float64]
    pose: NDArray[np.float64]
    q: NDArray[np.float64]
    q_ref: NDArray[np.float64]
    tau: NDArray[np.float64]
    tip: NDArray[np.float64]
    goal_tip: NDArray[np.float64]
    duration: float
    settle: float
    modes: BaseModes
    equilibrium: float
    residual_energy: float
    energy_balance_error: float
    energy_scale: float
    base: CompliantBase

    @property
    def after(self) -> NDArray[np.bool_]:
        """The samples from the motion's end on (the settle time)."""
        return np.asarray(self.t >= self.duration - 1e-12)

    @property
    def tip_error(self) -> NDArray[np.float64]:
        """The tip's distance from the goal in the ground frame [m], (N,)."""
        return np.asarray(np.hypot(*(self.tip - self.goal_tip).T))

    @property
    def residual_attitude(self) -> float:
        """The largest ``|theta - theta_eq|`` after the motion ends [rad]."""
        return float(np.abs(self.pose[self.after, 2] - self.equilibrium).max())

    @property
    def residual_translation(self) -> float:
        """The largest base translation from its rest after the motion ends [m]."""
        return float(np.hypot(*self.pose[self.after, :2].T).max())

    @property
    def tip_residual(self) -> float:
        """The tip's largest distance from the goal after the motion ends [m]."""
        return float(self.tip_error[self.after].max())

    def summary(self) -> dict[str, Any]:
        """The JSON fields of the run (SI units: rad, m, J, s, Hz)."""
        return {"base": self.base.name, "base_pinned": self.base.pinned, "duration": self.duration,
                "settle": self.settle, "base_residual_attitude": self.residual_attitude,
                "base_residual_translation": self.residual_translation,
                "base_residual_energy": self.residual_energy, "tip_residual": self.tip_residual,
                "base_final_equilibrium": self.equilibrium, "peak_base_attitude": float(np.abs(self.pose[:, 2]).max()),
                **self.modes.summary(), "base_modes_overdamped": self.modes.overdamped,
                "energy_balance_error": self.energy_balance_error, "energy_flow": self.energy_scale}

    def csv(self) -> str:
        """The run per sample, each column headed ``name [unit]``: t, the base pose x, y [m] and theta [rad], the
        motor angles [rad], the tip in the ground frame [m] and its distance from the goal [m]."""
        from ..files import csv_text

        header = ["t [s]", "base_x [m]", "base_y [m]", "base_theta [rad]", "q1 [rad]", "q2 [rad]", "q3 [rad]",
                  "tip_x [m]", "tip_y [m]", "tip_error [m]"]
        return csv_text(header, [self.t, self.pose, self.q, self.tip, self.tip_error])


def simulate_compliant(arm: Arm, reference: Any, base: CompliantBase, dt: float = 1e-3, *,
                       settle: float | None = None, gains: Gains | None = None, tau_max: ArrayLike | None = None,
                       baumgarte: tuple[float, float] = BAUMGARTE, name: str = "motion") -> CompliantResult:
    """Simulate the arm on a compliant base tracking ``reference`` (see the module notes).

    Args:
        arm: The arm (its base fixed: the compliant base is given apart; no joint friction).
        reference: The timed trajectory (``duration`` [s], ``sample(t)``), starting at rest.
        base: The compliant base.
        dt: Control period and integration step [s], in [1e-5, 0.05] (the fixed base's bounds).
        settle: Time simulated after the motion ends [s], > 0 (default :data:`SETTLE_PERIODS` periods of the
            base's slowest mode).
        gains: The computed-torque gains (default :class:`~zrm_pin.simulation.control.Gains`).
        tau_max: Optional motor torque caps [N m], three or one.
        baumgarte: Closure stabilisation gains (Kp [1/s^2], Kd [1/s]).
        name: A label for the run.

    Raises:
        SimulationError: Not an arm, an arm on a floating base or with friction, a bad step, settle time, gains or
            caps, a reference that leaves the joint limits, or a diverging run.
        ParamsError: The base would tip over under gravity (:meth:`~zrm_pin.model.compliant.CompliantRobot.modes`).
    """
    if not isinstance(arm, Arm):
        raise SimulationError(f"arm = {shown(arm)} is not an Arm; give zrm_pin.Arm.exact() or another arm")
    if arm.base is not None or arm.friction is not None:
        raise SimulationError("the compliant base takes an arm on a fixed base without joint friction; give "
                              "arm.with_base(None).with_friction(None)")
    dt = positive(dt, "dt", "s", SimulationError)
    if not MIN_DT <= dt <= MAX_DT:
        raise SimulationError(f"dt = {dt:g} s must be in [{MIN_DT:g}, {MAX_DT:g}] s; 1e-3 is the default")
    duration = reference_duration(reference, dt)
    gains = Gains() if gains is None else gains
    if not isinstance(gains, Gains):
        raise SimulationError(f"gains {shown(gains)} is not a Gains; give zrm_pin.simulation.Gains(Kp=..., Kd=...)")
    cap = None if tau_max is None else per_motor(tau_max, "tau_max", "N m", SimulationError)
    baumgarte = ClosedLoop._on(arm.robot, baumgarte).baumgarte  # checks the gains
    q0 = reference_samples(reference, np.array([0.0]))[0][0]
    compliant = load_compliant(arm.robot, base, q0)
    modes = compliant.modes(servo=(gains.Kp, gains.Kd))
    if settle is None:
        settle = SETTLE_PERIODS * 2 * math.pi / float(modes.frequencies[0])
    settle = positive(settle, "settle time", "s", SimulationError)
    if (duration + settle) / dt > MAX_STEPS:
        raise SimulationError(f"{duration:g} s of motion and {settle:g} s of settling at dt = {dt:g} s is more than "
                              f"{MAX_STEPS:g} steps; shorten the settle time or raise dt")
    n = int(round((duration + settle) / dt))
    t = np.asarray(np.arange(n + 1) * dt, dtype=np.float64)
    q_ref, qd_ref, qdd_ref = reference_samples(reference, np.minimum(t, duration))
    bad = ~np.asarray(arm.limits.admits(q_ref), dtype=bool).reshape(-1)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        raise SimulationError(f"the reference leaves the arm's joint limits ({arm.limits.describe()}) at t = "
                              f"{t[k]:.4g} s, q = {shown(np.round(q_ref[k], 4))} rad; plan it inside them")
    hold = t > duration
    qd_ref[hold] = 0.0
    qdd_ref[hold] = 0.0
    law = floating_law("fixed", compliant.floating, gains, cap)
    loop = CompliantLoop(compliant, baumgarte)
    run = floating_loop(loop, q_ref, qd_ref, qdd_ref, dt, law)
    if len(run.a) < len(t) or not np.all(np.isfinite(run.a)):
        raise SimulationError(f"the simulation diverged at t = {(len(run.a) - 1) * dt:.4g} s (non-finite "
                              "accelerations): lower the gains or dt, or stiffen the base")
    return _observed(name, compliant, run, t, q_ref, duration, settle, modes)


def _observed(name: str, compliant: CompliantRobot, run: Any, t: NDArray[np.float64], q_ref: NDArray[np.float64],
              duration: float, settle: float, modes: BaseModes) -> CompliantResult:
    """Return the result of a run: the poses, the tip, the residuals and the energy balance."""
    fl = compliant.floating
    model, data = fl.model, fl.model.createData()
    pose = np.array([_pose(x) for x in run.qf])
    q = run.qf[:, fl.motor + 1]
    tip = np.array([fl.tip(x) for x in run.qf])
    goal = fl.robot.end_effector(q_ref[-1])
    eq = compliant.equilibrium(q_ref[-1])
    kinetic = np.empty(len(t))
    for k, (x, v) in enumerate(zip(run.qf, run.v, strict=True)):
        M = pin.crba(model, data, x)
        M = np.triu(M) + np.triu(M, 1).T
        kinetic[k] = 0.5 * v @ M @ v
    gravity = np.array([pin.computePotentialEnergy(model, data, x) for x in run.qf])
    springs = np.array([compliant.spring_energy(p) for p in pose])
    dq = np.diff(q, axis=0)
    work = np.concatenate([[0.0], np.cumsum(np.einsum("ij,ij->i", run.tau[:-1], dq))])
    c = compliant.base.dampings
    rate = np.array([_ground_rate(p, v[:3]) for p, v in zip(pose, run.v, strict=True)])
    loss = (rate * rate) @ c
    dissipated = np.concatenate([[0.0], np.cumsum(0.5 * (loss[1:] + loss[:-1]) * np.diff(t))])
    energy = kinetic + gravity + springs
    error = float(np.abs(energy - energy[0] - work + dissipated).max())
    k_end = int(np.flatnonzero(t >= duration - 1e-12)[0])
    K = compliant.base.stiffnesses
    offset = pose[k_end] - np.array([0.0, 0.0, eq])
    residual = float(kinetic[k_end] + 0.5 * K @ (offset * offset))
    return CompliantResult(name, t, pose, q, q_ref, run.tau, tip, goal, duration, settle, modes, eq, residual, error,
                           float(np.abs(work).max() + dissipated[-1]), compliant.base)


def _ground_rate(pose: NDArray[np.float64], v_base: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the base's rates in the ground frame ``(x', y', theta')`` [m/s, m/s, rad/s] from its velocity in the
    base frame."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array([c * v_base[0] - s * v_base[1], s * v_base[0] + c * v_base[1], v_base[2]])
