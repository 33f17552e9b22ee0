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

The loop runs compiled (``zrm_pin/_simloop.cpp``: the same Pinocchio
algorithms from its C++ headers, about 27 us per step, 35x real time) or, as
the reference it is tested against, in Python (:func:`_integrate`, about 3x
slower); both give the same run to rounding. Positions and the base wrench
are computed after the loop, for all samples at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..arm import Arm
from ..model.robot import PROXIMAL, Robot
from ..errors import ChoiceError, SimulationError

try:
    from . import _simloop  # type: ignore[attr-defined]  # built from _simloop.cpp by setup.py
except ImportError:  # pragma: no cover - built without a C++ compiler: the Python loop does the same, slower
    _simloop = None

#: Who runs the control loop (see :func:`simulate`).
BACKENDS = ("auto", "compiled", "python")

#: Control periods taken [s]: below, a run takes hours; above, it is no digital controller.
MIN_DT, MAX_DT = 1e-5, 0.05

#: Most control steps in one run (an hour at 1 kHz; the samples are kept in memory).
MAX_STEPS = 4_000_000

#: Baumgarte gains of the closures [1/s^2, 1/s]: a 50 rad/s critically damped correction.
BAUMGARTE = (2500.0, 100.0)


class Reference(Protocol):
    """A timed joint trajectory: ``duration`` [s] and ``sample(t)`` -> (q, qd, qdd), each (N, 3)."""

    @property
    def duration(self) -> float: ...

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


def simulate(robot: Robot | Arm, reference: Reference, dt: float = 1e-3, gains: Gains | None = None,
             tau_max: tuple[float, float, float] | None = None, t_end: float | None = None,
             baumgarte: tuple[float, float] = BAUMGARTE, control: bool = True,
             backend: str = "auto") -> SimulationResult:
    """Simulate the closed-loop mechanism tracking a reference under computed torque.

    Args:
        robot: The robot, or an arm (its robot); its gravity is used.
        reference: The timed trajectory to track; the arm starts on it at rest-or-moving state ``sample(0)``.
        dt: Control period and integration step [s].
        gains: Computed-torque gains (default :class:`Gains`).
        tau_max: Optional motor torque caps [N m]; torques beyond are clipped and reported.
        t_end: Simulated time [s] (default: the reference's duration; after it the reference holds its end).
        baumgarte: Closure stabilisation gains (Kp [1/s^2], Kd [1/s]).
        control: If False the motors apply zero torque (a free, passive run, for energy checks).
        backend: Who runs the control loop: ``"compiled"`` (``_zrm_simloop``, C++), ``"python"``
            (the same computation in Python, several times slower), or ``"auto"``: compiled when it is
            built and the tree's joints are all revolute about z (the URDF reader's planar joints).

    Raises:
        SimulationError: Bad step, gains or caps, a singular configuration, or the compiled loop asked
            for but not built.
        ChoiceError: Unknown backend.
    """
    if isinstance(robot, Arm):
        robot = robot.robot
    if backend not in BACKENDS:
        raise ChoiceError("backend", backend, BACKENDS)
    if not (np.isfinite(dt) and MIN_DT <= dt <= MAX_DT):
        raise SimulationError(f"dt = {dt!r} s must be in [{MIN_DT:g}, {MAX_DT:g}] s; 1e-3 is the default")
    T = float(reference.duration if t_end is None else t_end)
    if not (np.isfinite(T) and T > 0):
        raise SimulationError(f"simulated time {T!r} s must be positive and finite")
    if T / dt > MAX_STEPS:
        raise SimulationError(f"{T:g} s at dt = {dt:g} s is more than {MAX_STEPS:g} steps; shorten the run "
                              "or raise dt")
    cap = None
    if tau_max is not None:
        cap = np.asarray(tau_max, dtype=float)
        if cap.shape != (3,) or not np.all(np.isfinite(cap)) or np.any(cap <= 0):
            raise SimulationError(f"tau_max {tau_max!r} must be three positive torques [N m]")
    gains = gains or Gains()
    loop = _ClosedLoop(robot, baumgarte)
    n = int(round(T / dt))
    t = np.asarray(np.arange(n + 1) * dt, dtype=np.float64)
    q_ref, qd_ref, qdd_ref = (np.asarray(x, dtype=float) for x in reference.sample(np.minimum(t, reference.duration)))
    hold = t > reference.duration
    qd_ref[hold] = 0.0
    qdd_ref[hold] = 0.0
    refs = (np.ascontiguousarray(q_ref), np.ascontiguousarray(qd_ref), np.ascontiguousarray(qdd_ref))
    if _use_compiled(robot, backend):
        run = _integrate_compiled(robot, loop, *refs, dt, gains, cap, control, baumgarte)
    else:
        run = _integrate(robot, loop, *refs, dt, gains, cap, control)
    _check_finite(run.accs, len(t), dt)
    m = loop.motor
    gaps, tip = _closures_and_tip(robot, run.thetas)
    return SimulationResult(t, run.thetas[:, m], run.vs[:, m], run.accs[:, m], q_ref, run.tau, run.tau_wanted,
                            run.wrench, run.static_wrench, gaps, tip,
                            None if cap is None else (float(cap[0]), float(cap[1]), float(cap[2])))


@dataclass(frozen=True)
class _Run:
    """What a control loop returns: tree states (N, nv) [rad, rad/s, rad/s^2], motor torques (N, 3) [N m],
    base wrench and its static part (N, 6) [N, N m]."""

    thetas: NDArray[np.float64]
    vs: NDArray[np.float64]
    accs: NDArray[np.float64]
    tau: NDArray[np.float64]
    tau_wanted: NDArray[np.float64]
    wrench: NDArray[np.float64]
    static_wrench: NDArray[np.float64]


def compiled_available() -> bool:
    """Return True if the compiled control loop ``_zrm_simloop`` is built (see setup.py)."""
    return _simloop is not None


def _use_compiled(robot: Robot, backend: str) -> bool:
    """Return whether :func:`simulate` runs the compiled loop (see its ``backend``)."""
    if backend == "python":
        return False
    planar = all(j.shortname() == "JointModelRZ" for j in robot.model.joints[1:])
    if backend == "compiled" and not planar:
        raise SimulationError("the compiled loop takes revolute-z tree joints only; use backend='python'")
    return planar and (backend == "compiled" or _simloop is not None)  # compiled_loop says if it is not built


def _integrate(robot: Robot, loop: _ClosedLoop, q_ref: NDArray, qd_ref: NDArray, qdd_ref: NDArray, dt: float,
               gains: Gains, cap: NDArray | None, control: bool) -> _Run:
    """Run the control loop in Python (the reference the compiled loop is tested against).

    Per control period: the computed torque ``S^T RNEA(S q, S qd, S a_cmd)`` from the sampled motor
    state, clipped to the cap, held over the period (zero-order hold); then classical RK4 on the
    constraint dynamics, four ``pin.constraintDynamics`` calls. Stops at a non-finite acceleration.
    """
    S, m = robot.S, loop.motor
    model, data, cms, cds, prox = loop.model, loop.data, loop.cms, loop.cds, loop.prox
    aux = model.createData()
    n1, nv = len(q_ref), model.nv
    thetas, vs, accs = np.zeros((n1, nv)), np.zeros((n1, nv)), np.zeros((n1, nv))
    taus, wanted_all = np.zeros((n1, 3)), np.zeros((n1, 3))
    th, v, tau9 = S @ q_ref[0], S @ qd_ref[0], np.zeros(nv)

    def acc(th: NDArray, v: NDArray) -> NDArray:
        return pin.constraintDynamics(model, data, th, v, tau9, cms, cds, prox)

    rows = n1
    for k in range(n1):
        if control:
            q, qd = th[m], v[m]
            a_cmd = qdd_ref[k] + gains.Kd * (qd_ref[k] - qd) + gains.Kp * (q_ref[k] - q)
            wanted = S.T @ pin.rnea(model, aux, S @ q, S @ qd, S @ a_cmd)
            tau = wanted if cap is None else np.clip(wanted, -cap, cap)
            tau9[m] = tau
            taus[k], wanted_all[k] = tau, wanted
        a0 = acc(th, v)
        thetas[k], vs[k], accs[k] = th, v, a0
        if not np.all(np.isfinite(a0)):
            rows = k + 1
            break
        if k == n1 - 1:
            break
        v1 = v + 0.5 * dt * a0
        a1 = acc(th + 0.5 * dt * v, v1)
        v2 = v + 0.5 * dt * a1
        a2 = acc(th + 0.5 * dt * v1, v2)
        v3 = v + dt * a2
        a3 = acc(th + dt * v2, v3)
        th = th + dt / 6.0 * (v + 2.0 * v1 + 2.0 * v2 + v3)
        v = v + dt / 6.0 * (a0 + 2.0 * a1 + 2.0 * a2 + a3)
    thetas, vs, accs = thetas[:rows], vs[:rows], accs[:rows]
    wrench, static = robot.tree_wrenches(thetas, vs, accs)
    return _Run(thetas, vs, accs, taus[:rows], wanted_all[:rows], wrench, static)


def _integrate_compiled(robot: Robot, loop: _ClosedLoop, q_ref: NDArray, qd_ref: NDArray, qdd_ref: NDArray,
                        dt: float, gains: Gains, cap: NDArray | None, control: bool,
                        baumgarte: tuple[float, float]) -> _Run:
    """Run the control loop of :func:`_integrate` in C++ (``_zrm_simloop``), momentum rates included."""
    native = compiled_loop(robot, baumgarte)
    out = native.run(robot.S, [int(i) for i in loop.motor], q_ref, qd_ref, qdd_ref, dt, gains.Kp, gains.Kd,
                     cap, control)
    wrench, static = robot.wrenches_from_momentum(out["momentum_rate_linear"], out["momentum_rate_angular"],
                                                  out["com"])
    return _Run(out["theta"], out["v"], out["a"], out["tau"], out["tau_wanted"], wrench, static)


def compiled_loop(robot: Robot, baumgarte: tuple[float, float] = BAUMGARTE) -> Any:
    """Return the C++ closed loop (``_zrm_simloop.ClosedLoop``) built from the robot's Pinocchio model.

    Its ``acceleration(theta, v, tau)`` is one constraint-dynamics call, as :func:`pin.constraintDynamics`
    on the robot's model (tests check they agree); ``run(...)`` is the control loop of :func:`simulate`.

    Raises:
        SimulationError: The compiled loop is not built.
    """
    if _simloop is None:
        raise SimulationError("the compiled loop _zrm_simloop is not built: reinstall with a C++17 compiler "
                              "(pip install --force-reinstall .) or use backend='python'")
    model = robot.model
    joints = range(1, model.njoints)
    upper = ([0, 0, 1, 0, 1, 2], [0, 1, 1, 2, 2, 2])  # Ixx, Ixy, Iyy, Ixz, Iyz, Izz
    inertias = [np.r_[model.inertias[j].mass, model.inertias[j].lever, model.inertias[j].inertia[upper]]
                for j in joints]
    closures = [(cm.joint1_id, cm.joint1_placement.homogeneous, cm.joint2_id, cm.joint2_placement.homogeneous)
                for cm in robot.constraint_models]
    return _simloop.ClosedLoop([model.parents[j] for j in joints], [model.jointPlacements[j].homogeneous
                                                                     for j in joints],
                               inertias, np.asarray(model.gravity.linear), closures, *baumgarte, *PROXIMAL)


def _check_finite(accs: NDArray, samples: int, dt: float) -> None:
    """Raise if a loop stopped early at a non-finite acceleration (the run diverged)."""
    bad = np.flatnonzero(~np.all(np.isfinite(accs), axis=1))
    if len(accs) < samples or len(bad):
        k = int(bad[0]) if len(bad) else len(accs)
        raise SimulationError(f"the simulation diverged at t = {k * dt:.4g} s (non-finite accelerations): the "
                              "gains are too high for dt or a parallelogram went flat; lower the gains or dt")


def _closures_and_tip(robot: Robot, thetas: NDArray) -> tuple[NDArray, NDArray]:
    """Return the largest closure gap [m], (N,), and the tip position [m], (N, 2), along a run.

    Positions only: computed for all samples at once by :func:`_positions`, the planar forward
    kinematics of the tree.
    """
    point = _positions(robot, thetas)
    gaps = np.max([np.hypot(*(point(cm.joint1_id, cm.joint1_placement.translation)
                              - point(cm.joint2_id, cm.joint2_placement.translation)))
                   for cm in robot.constraint_models], axis=0)
    link, tip_point = robot.mechanism.end_effector
    tip = point(robot.model.getJointId(robot.mechanism.parents[link][0]), tip_point).T
    return gaps, tip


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
