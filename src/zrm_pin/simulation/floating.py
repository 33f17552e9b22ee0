"""The mechanism on a free-floating base in the loop: constrained dynamics of the 12-velocity model.

The plant is the floating model of :mod:`zrm_pin.model.floating` (the planar root joint carrying the base body,
then the nine tree joints): ``constraintDynamics`` with the three closures (proximal, Baumgarte, as on the
fixed base), the motor torques on j1..j3 acting between the base and links 1, 2, 3 (the base takes their
reaction), nothing else on the base, gravity off. It is integrated by classical RK4 per control period, the
configuration advanced with ``pin.integrate`` (the planar joint's configuration is ``(x, y, cos, sin)``); the
torque is held over the period (zero-order hold). This loop shares nothing with the fixed-base loops of
:mod:`~zrm_pin.simulation.closed_loop` (Python and compiled), which stay as they are: it is an independent
computation, and the conservation of the total momentum checks it.

The controllers (``simulate(..., floating_control=...)``):

* ``"floating"`` (the default): computed torque on the floating model's reduced dynamics. With
  ``T = blockdiag(I3, S)`` the reduced equations are ``T^T M T [a_b; qdd] + T^T n = [0; tau]`` (nothing
  drives the base); for the commanded motor acceleration ``a_cmd`` (the paper's law,
  :class:`~zrm_pin.simulation.control.Gains`) the base acceleration follows from the base rows,
  ``a_b = -M_bb^-1 (M_bm a_cmd + n_b)``, and the torque from the motor rows, ``tau = M_mb a_b + M_mm a_cmd +
  n_m``. It needs the base's rate (a spacecraft's gyros give it). The feedforward is the floating model's, so
  the base's motion does not load the tracking: started on the reference, the only tracking error is the
  zero-order hold's (as on the fixed base), and the motor angles follow the reference as they do there.
* ``"continuous"``: the same law evaluated at every RK4 stage on the reference at the stage's time, a
  continuous-time controller instead of a 1 kHz zero-order hold. The hold lags the reference by about half a
  period (the ``1e-5`` rad tracking error of every run at 1 ms); on a decoupled design the lag stays on the
  plane and changes nothing, but on an arm whose rows vary with ``q`` it leaves the reaction null space by that
  much (about ``1e-11`` rad of attitude for Table I's RNS path at 1 ms). Tracking the reference exactly is what
  shows a *path* leaving the base still, so the RNS figures use this law.
* ``"fixed"``: the fixed-base law as an arm controller unaware of the base runs it (computed torque on the
  fixed-base model from the motor encoders alone). The base's motion then loads the tracking error; the
  feedback corrects it. For a reactionless reference the base does not move, and the two laws coincide.

Units: SI (rad, rad/s, m, m/s, N m, s).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._checks import per_motor, shown
from .._integrate import rk4_motion_step
from ..errors import SimulationError
from ..model.floating import FloatingRobot
from ..model.robot import PROXIMAL
from .control import ComputedTorque, Gains
from .friction import TreeFriction

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["FLOATING_CONTROLS", "FloatingComputedTorque", "FloatingLoop", "FloatingRun", "base_wrenches",
           "fixed_base_attitude", "floating_law",
           "floating_loop"]

#: The laws a floating-base run takes (see the module notes).
FLOATING_CONTROLS = ("floating", "continuous", "fixed")


class FloatingLoop:
    """Forward dynamics of the constrained tree on its floating base, motor torques on j1..j3.

    Args:
        floating: The floating model (its model is shared; the closures are copied with the gains below).
        baumgarte: Closure stabilisation gains (Kp [1/s^2], Kd [1/s]), checked by the caller.
        friction: The plant's joint friction on the tree (a :class:`~zrm_pin.simulation.friction.TreeFriction`
            of the fixed robot), or None.
    """

    def __init__(self, floating: FloatingRobot, baumgarte: tuple[float, float],
                 friction: TreeFriction | None = None) -> None:
        self.floating = floating
        self.model, self.data = floating.model, floating.model.createData()
        self.cms, self.cds = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
        for cm in floating.constraint_models:
            cm = pin.RigidConstraintModel(cm)
            cm.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(*baumgarte))
            self.cms.append(cm)
            self.cds.append(cm.createData())
        pin.initConstraintDynamics(self.model, self.data, self.cms, self.cds)
        self.prox = pin.ProximalSettings(*PROXIMAL)
        self.motor = floating.motor
        self.friction = friction

    def acceleration(self, qf: NDArray[np.float64], v: NDArray[np.float64],
                     tau_motor: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the accelerations (12,) at configuration ``qf`` (13,) and velocity ``v`` (12,) under motor torques
        ``tau_motor`` [N m] (3,), the joints' friction added."""
        tau = np.zeros(self.model.nv)
        tau[self.motor] = tau_motor
        if self.friction is not None:
            tau[3:] += self.friction._torques(v[3:])
        return np.asarray(pin.constraintDynamics(self.model, self.data, qf, v, tau, self.cms, self.cds, self.prox))


class FloatingComputedTorque:
    """Computed torque on the floating model's reduced dynamics (see the module notes).

    Args:
        floating: The floating model.
        gains: The gains.
        cap: Motor torque caps [N m] (three, or one), each > 0, or None.
    """

    def __init__(self, floating: FloatingRobot, gains: Gains, cap: NDArray[np.float64] | None = None) -> None:
        if not isinstance(gains, Gains):
            raise SimulationError(f"gains {shown(gains)} is not a Gains; give zrm_pin.simulation.Gains(Kp=..., Kd=...)")
        self.gains = gains
        self.cap = None if cap is None else per_motor(cap, "tau_max", "N m", SimulationError)
        self.floating = floating
        self.model, self.data, self.T = floating.model, floating.model.createData(), floating.T

    def wanted(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
               qf: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the torque [N m] (3,) for the measured configuration ``qf`` and velocity ``v``, before any cap."""
        fl = self.floating
        q, qd = fl.motors_of(qf), v[fl.motor]
        a_cmd = self.gains._command(q_ref, qd_ref, qdd_ref, q, qd)
        M = pin.crba(self.model, self.data, qf)
        M = np.triu(M) + np.triu(M, 1).T
        Mr = self.T.T @ M @ self.T
        nr = self.T.T @ pin.nonLinearEffects(self.model, self.data, qf, v)
        ab = -np.linalg.solve(Mr[:3, :3], Mr[:3, 3:] @ a_cmd + nr[:3])
        return np.asarray(Mr[3:, :3] @ ab + Mr[3:, 3:] @ a_cmd + nr[3:])

    def __call__(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                 qf: NDArray[np.float64], v: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return ``(tau, wanted)``: the applied torque (clipped to the cap) and the wanted one [N m]."""
        wanted = self.wanted(q_ref, qd_ref, qdd_ref, qf, v)
        return (wanted if self.cap is None else np.clip(wanted, -self.cap, self.cap)), wanted


class _FixedLaw:
    """The fixed-base computed torque run from the motor encoders alone (``floating_control="fixed"``)."""

    def __init__(self, floating: FloatingRobot, gains: Gains, cap: NDArray[np.float64] | None) -> None:
        self.floating = floating
        self.law = ComputedTorque._on(floating.robot, gains, cap)
        self.cap = self.law.cap

    def __call__(self, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64], qdd_ref: NDArray[np.float64],
                 qf: NDArray[np.float64], v: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        fl = self.floating
        return self.law._torques(q_ref, qd_ref, qdd_ref, fl.motors_of(qf), v[fl.motor])


def floating_law(name: str, floating: FloatingRobot, gains: Gains,
                 cap: NDArray[np.float64] | None) -> FloatingComputedTorque | _FixedLaw:
    """Return the law ``name`` (one of :data:`FLOATING_CONTROLS`) on the floating model."""
    if name in ("floating", "continuous"):
        return FloatingComputedTorque(floating, gains, cap)
    return _FixedLaw(floating, gains, cap)


@dataclass(frozen=True)
class FloatingRun:
    """What the floating loop returns, one row per control instant (fewer if it stopped at a non-finite state).

    Attributes:
        qf: Configurations (N, 13): base ``(x, y, cos, sin)`` then the nine tree angles [m, -, rad].
        v, a: Velocities and accelerations (N, 12): base ``(vx, vy, omega)`` in the base frame, then the tree's.
        tau, tau_wanted: Applied and asked-for motor torques [N m], (N, 3).
        friction: The tree joints' friction torques at the samples [N m], (N, 9).
    """

    qf: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    tau: NDArray[np.float64]
    tau_wanted: NDArray[np.float64]
    friction: NDArray[np.float64]


def floating_loop(loop: FloatingLoop, q_ref: NDArray[np.float64], qd_ref: NDArray[np.float64],
                  qdd_ref: NDArray[np.float64], dt: float,
                  law: FloatingComputedTorque | _FixedLaw | None,
                  half: tuple[NDArray[np.float64], ...] | None = None) -> FloatingRun:
    """Run the control loop on the floating base: the law's torque held over each period, one RK4 step of ``dt``.

    With ``half`` (the reference's ``(q, qd, qdd)`` at the middle of every period, (N, 3) each) the law is
    evaluated at every RK4 stage instead (``floating_control="continuous"``): at the period's start, its middle
    (twice) and its end.

    The base starts at rest at pose zero (its frame the inertial frame) and the arm on the reference,
    ``q_ref[0]``, ``qd_ref[0]``; the base's start velocity is the zero-momentum one (zero when the arm starts at
    rest). Stops at the first non-finite acceleration (the caller reports it).
    """
    fl = loop.floating
    model = loop.model
    n1, nq, nv = len(q_ref), model.nq, model.nv
    qfs, vs, accs = np.zeros((n1, nq)), np.zeros((n1, nv)), np.zeros((n1, nv))
    taus, wanted_all, frictions = np.zeros((n1, 3)), np.zeros((n1, 3)), np.zeros((n1, 9))
    qf = fl.configuration(q_ref[0])
    v = fl.velocity(qd_ref[0], fl.base_map(q_ref[0]) @ qd_ref[0])
    tau = np.zeros(3)
    integrate, acc = pin.integrate, loop.acceleration
    k = 0

    def move(q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]:
        return integrate(model, q, dq)

    def stage(q: NDArray[np.float64], vq: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        """The acceleration at the RK4 stage ``t`` [s] into period ``k`` (its middle or its end): under the held
        torque, or with ``half`` the law's torque on the reference there."""
        if half is None or law is None:
            return acc(q, vq, tau)
        i, ref = (k, half) if t < dt else (k + 1, (q_ref, qd_ref, qdd_ref))
        return acc(q, vq, law(ref[0][i], ref[1][i], ref[2][i], q, vq)[0])

    rows = n1
    for k in range(n1):
        if law is not None:
            tau, wanted = law(q_ref[k], qd_ref[k], qdd_ref[k], qf, v)
            taus[k], wanted_all[k] = tau, wanted
        a0 = acc(qf, v, tau)
        qfs[k], vs[k], accs[k] = qf, v, a0
        if loop.friction is not None:
            frictions[k] = loop.friction._torques(v[3:])
        if not np.all(np.isfinite(a0)):
            rows = k + 1
            break
        if k == n1 - 1:
            break
        qf, v = rk4_motion_step(stage, qf, v, 0.0, dt, move=move, a0=a0)
    return FloatingRun(qfs[:rows], vs[:rows], accs[:rows], taus[:rows], wanted_all[:rows], frictions[:rows])


def base_wrenches(floating: FloatingRobot, v: NDArray[np.float64], a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the wrench the arm exerts on the base body, ``[fx, fy, fz, nx, ny, nz]`` in the base frame, its moment
    about the base's own CM (what turns it: ``I_cm omega' = n_z``), (N, 6) [N, N m]: the base body's momentum rate
    ``I_b a_b + v_b x* I_b v_b`` (nothing else touches it), moved from O to the CM. With the CM on the motor axis
    it is the moment about O, as on a fixed base."""
    inertia = floating.model.inertias[1]
    at_cm = pin.SE3(np.eye(3), np.array([*floating.base.cm, 0.0]))
    out = np.zeros((len(v), 6))
    for k, (vk, ak) in enumerate(zip(v, a, strict=True)):
        vb = pin.Motion(np.array([vk[0], vk[1], 0.0]), np.array([0.0, 0.0, vk[2]]))
        ab = pin.Motion(np.array([ak[0], ak[1], 0.0]), np.array([0.0, 0.0, ak[2]]))
        out[k] = at_cm.actInv(inertia * ab + vb.cross(inertia * vb)).vector
    return out



def fixed_base_attitude(arm: Arm, t: NDArray[np.float64], q: NDArray[np.float64],
                        moment: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the base attitude [rad] (N,) a fixed-base run's moment predicts for the arm's floating base.

    The small-angle estimate: the moment ``n`` the arm puts on a fixed base (about O), integrated twice over the
    total inertia, ``theta(t) = int_0^t (int_0^tau n) / I(tau) dtau``. ``I`` is the whole spacecraft's inertia
    (base and arm, as one rigid body at the arm's current configuration) about the system CM, the point the
    free system turns about: ``I = I_base + I_arm(q) - m |c(q)|^2`` with ``I_base`` the base's inertia about the
    motor axis, ``I_arm`` the arm's about O (Pinocchio's composite inertia, ``ccrba``, moved from the arm's CM to
    O), ``m`` the total mass and ``c`` the system CM in the base frame. With the base CM on the axis and the
    decoupled design (arm CM at O), ``c = 0`` and ``I`` is the base's plus the arm's inertia about the axis.
    The impulse ``int n`` is summed per control period (the torque, hence the moment, is held over each), the
    rate over the inertia by the trapezoidal rule. It neglects the arm's force on the base (zero for the
    decoupled design) and the moment's change as the base turns (small angles).

    Args:
        arm: The arm on its floating base (its fixed robot gives ``I_arm``).
        t: Times [s], (N,); q the motor angles [rad], (N, 3); moment the fixed-base moment ``n_z`` [N m], (N,),
            e.g. ``simulate(arm.with_base(None), reference).wrench[:, 5]``.

    Raises:
        SimulationError: The arm has no floating base.
    """
    if arm.base is None:
        raise SimulationError("fixed_base_attitude needs the arm's floating base; give "
                              "arm.with_base(FloatingBase(...))")
    robot = arm.robot
    model, data = robot.model, robot.model.createData()
    zero = np.zeros(model.nv)
    base = arm.base
    m_total = base.mass + robot.mass
    total = np.empty(len(t))
    for k, qk in enumerate(np.asarray(q, dtype=float)):
        pin.ccrba(model, data, robot.S @ qk, zero)
        c_arm = np.asarray(data.com[0], dtype=float)[:2]
        arm_about_o = float(data.Ig.inertia[2, 2]) + robot.mass * float(c_arm @ c_arm)
        c = (base.mass * np.asarray(base.cm) + robot.mass * c_arm) / m_total
        total[k] = base.inertia + arm_about_o - m_total * float(c @ c)
    n = np.asarray(moment, dtype=float)
    dt = np.diff(np.asarray(t, dtype=float))
    impulse = np.concatenate([[0.0], np.cumsum(n[:-1] * dt)])
    rate = impulse / total
    return np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * dt)])
