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

#: Control periods taken [s]: below, a run takes hours; above, it is no digital controller.
MIN_DT, MAX_DT = 1e-5, 0.05

#: Most control steps in one run (an hour at 1 kHz; the samples are kept in memory).
MAX_STEPS = 4_000_000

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
    if not (np.isfinite(dt) and MIN_DT <= dt <= MAX_DT):
        raise SimulationError(f"dt = {dt!r} s must be in [{MIN_DT:g}, {MAX_DT:g}] s; 1e-3 is the default")
    T = float(reference.duration if t_end is None else t_end)
    if not (np.isfinite(T) and T > 0):
        raise SimulationError(f"simulated time {T!r} s must be positive and finite")
    if T / dt > MAX_STEPS:
        raise SimulationError(f"{T:g} s at dt = {dt:g} s is more than {MAX_STEPS:g} steps; shorten the run "
                              "or raise dt")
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
    hist, tau_hist, wanted_hist = _integrate(robot, loop, q_ref, qd_ref, qdd_ref, dt, gains,
                                             None if tau_max is None else cap, control)
    nv = S.shape[0]
    m = loop.motor
    thetas, vs, accs = hist[:, :nv], hist[:, nv:2 * nv], hist[:, 2 * nv:]
    q, qd, qdd = thetas[:, m], vs[:, m], accs[:, m]
    wrench, static, gaps, tip = _observe(robot, thetas, vs, accs)
    return SimulationResult(t, q, qd, qdd, q_ref, tau_hist, wanted_hist, wrench, static,
                            gaps, tip, None if tau_max is None else tuple(float(c) for c in cap))


def _integrate(robot: Robot, loop: _ClosedLoop, q_ref: NDArray, qd_ref: NDArray, qdd_ref: NDArray, dt: float,
               gains: Gains, cap: NDArray | None, control: bool) -> tuple[NDArray, NDArray, NDArray]:
    """Run the control loop; return the tree states ``[theta, v, a]`` (N, 27) and the torques applied and wanted.

    Per control period: the computed torque from the sampled state (zero-order hold), then classical
    RK4 on the constraint dynamics (four ``pin.constraintDynamics`` calls, about 7 us each, which are
    most of the time). The Python around them is kept to a few numpy calls per step: every buffer is
    allocated once; ``W[i] = [theta_i, v_i, a_i, ...]`` holds RK4 stage i, so the stage slopes
    ``k_i = [v_i, a_i]`` are contiguous and the state of stage i + 1 is one dot product
    ``[1, c] @ [x, k_i]`` on a strided view; the controller and the torque map are precomputed
    matrices. The stage states are the same floating-point expressions as the textbook form; the
    final combination and the controller differ from it in rounding only (1e-16 relative). A
    non-finite acceleration propagates to every later state, so it is detected once, at the end.
    """
    S = robot.S
    nv, n1 = S.shape[0], len(q_ref)
    m = loop.motor
    model, data, cms, cds, prox = loop.model, loop.data, loop.cms, loop.cds, loop.prox
    cdyn = pin.constraintDynamics
    # W[i] = [theta_i, v_i, a_i, tau (motor torques on the tree), tau wanted]; the state x is W[0, :2 nv]
    L = 5 * nv
    W = np.zeros((4, L))
    x = W[0, :2 * nv]
    th0, th1, th2, th3 = (W[i, :nv] for i in range(4))
    v0, v1, v2, v3 = (W[i, nv:2 * nv] for i in range(4))
    a0, a1, a2, a3 = (W[i, 2 * nv:3 * nv] for i in range(4))
    tau9, wanted9 = W[0, 3 * nv:4 * nv], W[0, 4 * nv:]
    if cap is None:
        tau9 = wanted9 = W[0, 3 * nv:4 * nv]
    item = W.itemsize
    strided = np.lib.stride_tricks.as_strided
    # rows (x, k_{i-1}): the state of stage i is [1, c_i] @ rows
    p1, p2, p3 = (strided(W, shape=(2, 2 * nv), strides=((L * (i - 1) + nv) * item, item), writeable=False)
                  for i in (1, 2, 3))
    c1, c2, c3 = np.array([1.0, 0.5 * dt]), np.array([1.0, 0.5 * dt]), np.array([1.0, dt])
    s1, s2, s3 = (W[i, :2 * nv] for i in (1, 2, 3))
    ks = strided(W[0, nv:], shape=(4, 2 * nv), strides=(L * item, item), writeable=False)
    weights = dt / 6.0 * np.array([1.0, 2.0, 2.0, 1.0])
    dx = np.zeros(2 * nv)
    x[:nv] = S @ q_ref[0]
    x[nv:] = S @ qd_ref[0]
    hist = np.zeros((n1, L))
    # controller: Z = M1 x = [0, qd, q, S q, S qd] (q = theta[m], qd = v[m]), u = R[k] - Z[:9] =
    # [qdd_ref, qd_ref - qd, q_ref - q], a_cmd = qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q) = G u;
    # the torques wanted, on the tree's motor joints, are P S^T RNEA(S q, S qd, S a_cmd)
    E = np.zeros((9, 2 * nv))
    E[3 + np.arange(3), nv + m] = 1.0
    E[6 + np.arange(3), m] = 1.0
    M1 = np.vstack([E, S @ E[6:], S @ E[3:6]])
    R = np.hstack([qdd_ref, qd_ref, q_ref])
    G = np.hstack([np.eye(3), gains.Kd * np.eye(3), gains.Kp * np.eye(3)])
    SG = S @ G
    Z = np.zeros(9 + 2 * nv)
    zu, yq, yv = Z[:9], Z[9:9 + nv], Z[9 + nv:]
    u = np.zeros(9)
    ya = np.zeros(nv)
    P = np.zeros((nv, 3))
    P[m, np.arange(3)] = 1.0
    PSt = P @ S.T
    cap9 = None if cap is None else P @ cap
    ncap9 = None if cap9 is None else -cap9
    fast_id = type(robot).inverse_dynamics is Robot.inverse_dynamics and "inverse_dynamics" not in vars(robot)
    id_data = model.createData()
    rnea, subtract, add, minimum, maximum = pin.rnea, np.subtract, np.add, np.minimum, np.maximum
    for k in range(n1):
        if control:
            if fast_id:
                M1.dot(x, out=Z)
                subtract(R[k], zu, out=u)
                SG.dot(u, out=ya)
                PSt.dot(rnea(model, id_data, yq, yv, ya), out=wanted9)
            else:
                qk, qdk = th0[m], v0[m]
                a_cmd = qdd_ref[k] + gains.Kd * (qd_ref[k] - qdk) + gains.Kp * (q_ref[k] - qk)
                P.dot(np.asarray(robot.inverse_dynamics(qk, qdk, a_cmd), dtype=float), out=wanted9)
            if cap9 is not None:
                minimum(maximum(wanted9, ncap9, out=tau9), cap9, out=tau9)
        a0[...] = cdyn(model, data, th0, v0, tau9, cms, cds, prox)
        hist[k] = W[0]
        if k == n1 - 1:
            break
        # RK4 over one control period with the torque held
        c1.dot(p1, out=s1)
        a1[...] = cdyn(model, data, th1, v1, tau9, cms, cds, prox)
        c2.dot(p2, out=s2)
        a2[...] = cdyn(model, data, th2, v2, tau9, cms, cds, prox)
        c3.dot(p3, out=s3)
        a3[...] = cdyn(model, data, th3, v3, tau9, cms, cds, prox)
        weights.dot(ks, out=dx)
        add(x, dx, out=x)
    _check_finite(hist[:, :3 * nv])
    wanted_at = 3 * nv if cap is None else 4 * nv
    return hist[:, :3 * nv], hist[:, 3 * nv + m], hist[:, wanted_at + m]


def _check_finite(values: NDArray) -> None:
    if not np.all(np.isfinite(values)):
        raise SimulationError("constraint dynamics returned non-finite accelerations; the mechanism reached "
                              "a singular (flat parallelogram) configuration")


def _observe(robot: Robot, thetas: NDArray, vs: NDArray, accs: NDArray) -> tuple[NDArray, ...]:
    """Return base wrench, its static part, closure gaps and tip position along a run.

    The wrench comes from Pinocchio (:meth:`Robot.tree_wrenches`). The closure gaps and the tip are
    positions only: they are computed for all samples at once by :func:`_positions`, the planar
    forward kinematics of the tree.
    """
    wrench, static = robot.tree_wrenches(thetas, vs, accs)
    point = _positions(robot, thetas)
    gaps = np.max([np.hypot(*(point(cm.joint1_id, cm.joint1_placement.translation)
                              - point(cm.joint2_id, cm.joint2_placement.translation)))
                   for cm in robot.constraint_models], axis=0)
    link, tip_point = robot.mechanism.end_effector
    tip = point(robot.model.getJointId(robot.mechanism.parents[link][0]), tip_point).T
    return wrench, static, gaps, tip


def _positions(robot: Robot, thetas: NDArray) -> Any:
    """Return ``point(joint, xyz)``: where a point fixed in a joint's frame is, for every sample, (2, N) [m].

    The tree's joints all turn about z and their placements lie in the plane (the URDF reader checks
    both), so a frame is an angle and an origin: each joint adds its placement and its angle.
    """
    model = robot.model
    n = len(thetas)
    angle, origin = [np.zeros(n)], [np.zeros((2, n))]
    for j in range(1, model.njoints):
        parent, placement = model.parents[j], model.jointPlacements[j]
        base = angle[parent] + np.arctan2(placement.rotation[1, 0], placement.rotation[0, 0])
        c, s = np.cos(angle[parent]), np.sin(angle[parent])
        x, y = placement.translation[:2]
        origin.append(origin[parent] + np.array([c * x - s * y, s * x + c * y]))
        angle.append(base + thetas[:, model.idx_qs[j]])

    def point(joint: int, xyz: Any) -> NDArray[np.float64]:
        c, s = np.cos(angle[joint]), np.sin(angle[joint])
        return origin[joint] + np.array([c * xyz[0] - s * xyz[1], s * xyz[0] + c * xyz[1]])

    return point
