"""The mechanism in the loop: constrained dynamics of the tree, and the control loop in Python and in C++.

The state is the nine tree joint angles and rates; only the three base motors (tree joints ``j1, j2, j3``) get
torques, and every tree joint its friction if the plant has some (:mod:`~zrm_pin.simulation.friction`, a
function of the joint rates evaluated at every RK4 stage); the loop closures are Pinocchio
``RigidConstraintModel`` point constraints solved by ``constraintDynamics`` (proximal, since a planar point
constraint has one redundant row) with Baumgarte stabilisation (:class:`ClosedLoop`). The reduced 3-DOF
equations are not used to move the arm: they are what the simulation is tested against.

The control loop, per control period ``dt``: the torque of :class:`~zrm_pin.simulation.control.ComputedTorque`
(on the controller's model, which may differ from the plant's: then it gets its own model and data, in
Python and in C++) from the sampled motor state, held over the period (zero-order hold, as a digital controller does);
then classical fourth-order Runge-Kutta on the constraint dynamics over ``substeps`` equal sub-steps
(four ``constraintDynamics`` calls each). :func:`python_loop` is the reference: it serves the
``python`` backend, the accuracy reference of ``zrm bench`` (``substeps > 1``) and the tests;
:func:`compiled_run` runs the same computation, with one sub-step, in C++ (``_simloop.cpp``, built
from the same Pinocchio algorithms), the two agreeing to rounding. ``zrm bench`` measures both loops'
speed.

The compiled loop writes each ``constraintDynamics`` call out in its two halves, with Pinocchio's own passes,
closure terms and factorisation (the tests hold them to ``pin::constraintDynamics`` compiled alike, to the
bit): what does not depend on the torques (the passes over the tree, the closures' kinematics, the KKT
factorisation), then the proximal passes. That lets the law on the plant's own model take ``M`` and the bias
forces of the first solve's passes at the sampled state instead of an RNEA pass of its own (the same torque to
rounding: the sampled tree state is ``S q`` to the closures' drift), and stop the proximal passes when the
multipliers' error is within :data:`~zrm_pin.model.robot.PROXIMAL`'s accuracy. Each pass shrinks it by
``mu / (sigma + mu)`` (``sigma``: the closures' smallest non-zero Delassus eigenvalue), a ratio the last two
passes' changes measure, so with ``mu = 1e-12`` the second pass gives the converged multipliers, where
Pinocchio's criterion (a change within the accuracy) takes a third that changes nothing; the run counts the
solves per number of passes (:attr:`LoopRun.proximal_passes`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._checks import count, finite, positive, shown, state_rows, vector
from .._integrate import rk4_motion_step
from ..errors import SimulationError
from ..model.robot import PROXIMAL
from ._inputs import OnRobot, given_robot, robot_of
from .control import ComputedTorque
from .friction import SMOOTHING, TreeFriction, friction_of

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.hardware import Friction
    from ..model.robot import Robot

try:
    from ._simloop import ClosedLoop as _NativeLoop  # built from _simloop.cpp by setup.py
except ImportError:  # pragma: no cover - built without a C++ compiler: the Python loop does the same, slower
    _NativeLoop = None

__all__ = ["BAUMGARTE", "ClosedLoop", "LoopRun", "closed_loop_acceleration", "compiled_available", "compiled_loop",
           "compiled_run", "python_loop"]

#: Baumgarte gains of the closures [1/s^2, 1/s]: a 50 rad/s critically damped correction.
BAUMGARTE: tuple[float, float] = (2500.0, 100.0)


class ClosedLoop(OnRobot):
    """Forward dynamics of the constrained tree, with the motor torques on j1..j3 and the joints' friction.

    Args:
        robot: The robot (its model is shared; its closures are copied with the Baumgarte gains below), or an
            arm (its robot).
        baumgarte: Closure stabilisation gains (Kp [1/s^2], Kd [1/s]), each finite and >= 0.
        friction: The plant's joint friction (None, or all zero: none).
        smoothing: ``eps`` of its smooth sign [rad/s] (:data:`~zrm_pin.simulation.friction.SMOOTHING`).

    Attributes:
        model, data: The tree's Pinocchio model and a data of its own.
        cms, cds: The closures (``pin.StdVec_RigidConstraintModel``) and their data.
        baumgarte: The closure stabilisation gains (Kp [1/s^2], Kd [1/s]) as checked floats.
        prox: The proximal settings of :data:`zrm_pin.model.robot.PROXIMAL`.
        motor: Indices of the motor joints j1, j2, j3 in the tree's velocity vector, (3,).
        friction: The friction on the tree (:class:`~zrm_pin.simulation.friction.TreeFriction`), or None.

    Raises:
        SimulationError: Not a robot, Baumgarte gains that are not two finite numbers >= 0, a friction that
            is not a friction model, or a bad smoothing.
    """

    def __init__(self, robot: Robot | Arm, baumgarte: tuple[float, float] = BAUMGARTE,
                 friction: Friction | None = None, smoothing: float = SMOOTHING) -> None:
        self._build(robot_of(robot), baumgarte, friction, smoothing)

    def _build(self, robot: Robot, baumgarte: tuple[float, float] = BAUMGARTE, friction: Friction | None = None,
               smoothing: float = SMOOTHING) -> None:
        """Build the loop on ``robot`` (the class's arguments)."""
        self.baumgarte = _baumgarte(baumgarte)
        plant = friction_of(friction, "friction")
        self.friction = None if plant is None else TreeFriction._on(robot, plant, smoothing)
        self.model, self.data = robot.model, robot.model.createData()
        self.cms, self.cds = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
        for cm in robot.constraint_models:
            cm = pin.RigidConstraintModel(cm)  # a copy: the robot keeps its own gains
            cm.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(*self.baumgarte))
            self.cms.append(cm)
            self.cds.append(cm.createData())
        pin.initConstraintDynamics(self.model, self.data, self.cms, self.cds)
        self.prox = pin.ProximalSettings(*PROXIMAL)
        self.motor = np.array([self.model.idx_vs[self.model.getJointId(f"j{k + 1}")] for k in range(3)])

    def acceleration(self, th: NDArray[np.float64], v: NDArray[np.float64],
                     tau_motor: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the tree accelerations [rad/s^2], (nv,), at angles ``th`` [rad] and rates ``v`` [rad/s].

        Args:
            th: Tree joint angles [rad], (nv,).
            v: Tree joint rates [rad/s], (nv,).
            tau_motor: Motor torques [N m], (3,); the other joints are passive. The joints' friction at
                ``v`` is added.

        Raises:
            SimulationError: An argument is not of its size or not finite, or the accelerations are not
                finite (a flat parallelogram).
        """
        nv = self.model.nv
        th = vector(th, "th", "rad", SimulationError, size=nv)
        v = vector(v, "v", "rad/s", SimulationError, size=nv)
        tau = np.zeros(nv)
        tau[self.motor] = vector(tau_motor, "tau_motor", "N m", SimulationError)
        if self.friction is not None:
            tau += self.friction._torques(v)
        a = pin.constraintDynamics(self.model, self.data, th, v, tau, self.cms, self.cds, self.prox)
        if not np.all(np.isfinite(a)):
            raise SimulationError("constraint dynamics returned non-finite accelerations; the mechanism reached "
                                  "a singular (flat parallelogram) configuration")
        return np.array(a)


def closed_loop_acceleration(robot: Robot | Arm, q: NDArray, qd: NDArray, tau: NDArray) -> NDArray[np.float64]:
    """Return the motor accelerations [rad/s^2] of the closed-loop tree under motor torques ``tau`` [N m].

    Args:
        robot: The robot, or an arm (its robot).
        q: Motor angles [rad], (3,).
        qd: Motor rates [rad/s], (3,).
        tau: Motor torques [N m], (3,).

    Raises:
        SimulationError: Not a robot, an argument that is not three finite real numbers, or a flat
            parallelogram (non-finite accelerations).
    """
    robot = robot_of(robot)
    q, qd, tau = (vector(x, name, unit, SimulationError)
                  for x, name, unit in ((q, "q", "rad"), (qd, "qd", "rad/s"), (tau, "tau", "N m")))
    loop = ClosedLoop._on(robot, (0.0, 0.0))
    return loop.acceleration(robot.tree_q(q), robot.tree_q(qd), tau)[loop.motor]


def _baumgarte(value: Any) -> tuple[float, float]:
    """Return the closure stabilisation gains (Kp [1/s^2], Kd [1/s]) as two finite floats >= 0."""
    pair: tuple[Any, ...] = ()
    if not isinstance(value, (str, bytes)) and hasattr(value, "__iter__"):
        pair = tuple(value)
    if len(pair) != 2 or any(isinstance(v, (bool, np.bool_, str, bytes)) for v in pair):
        raise SimulationError(f"baumgarte = {shown(value)} is not two numbers; give (Kp [1/s^2], Kd [1/s]), "
                              f"e.g. the default ({BAUMGARTE[0]:g}, {BAUMGARTE[1]:g})")
    gains = (finite(pair[0], "baumgarte Kp", SimulationError, bound=None),
             finite(pair[1], "baumgarte Kd", SimulationError, bound=None))
    if min(gains) < 0:
        raise SimulationError(f"baumgarte = {shown(value)}: both gains must be >= 0; "
                              f"({BAUMGARTE[0]:g} 1/s^2, {BAUMGARTE[1]:g} 1/s) is the default")
    return gains


@dataclass(frozen=True)
class LoopRun:
    """What a control loop returns, one row per control instant (fewer if it stopped at a non-finite state).

    Attributes:
        thetas, vs, accs: Tree angles [rad], rates [rad/s], accelerations [rad/s^2], (N, nv).
        tau: Applied motor torques [N m], (N, 3) (zero in a passive run).
        tau_wanted: Torques the law asked for, before any cap [N m], (N, 3).
        wrench, static_wrench: Base wrench and its static part, [fx, fy, fz, nx, ny, nz] [N, N m], (N, 6).
        friction: The joints' friction torques at the sampled states [N m], (N, nv) (zero without friction).
        proximal_passes: The compiled loop's constraint solves per number of proximal passes (entry ``p``: the
            solves that took ``p`` passes), or None (the Python loop, where Pinocchio's loop decides).
    """

    thetas: NDArray[np.float64]
    vs: NDArray[np.float64]
    accs: NDArray[np.float64]
    tau: NDArray[np.float64]
    tau_wanted: NDArray[np.float64]
    wrench: NDArray[np.float64]
    static_wrench: NDArray[np.float64]
    friction: NDArray[np.float64]
    proximal_passes: NDArray[np.int64] | None = None


def python_loop(robot: Robot, loop: ClosedLoop, q_ref: NDArray, qd_ref: NDArray, qdd_ref: NDArray, dt: float,
                law: ComputedTorque | None, substeps: int = 1, *,
                start: tuple[NDArray, NDArray] | None = None) -> LoopRun:
    """Run the control loop in Python: the reference the compiled loop and ``zrm bench`` are measured against.

    Per control period: the torque of ``law`` from the sampled motor state (none if ``law`` is None),
    held over the period; then classical RK4 on the constraint dynamics over ``substeps`` sub-steps of
    ``dt / substeps``, the plant's friction (``loop.friction``) evaluated at every stage. Stops at the
    first non-finite acceleration (the caller reports it).

    Args:
        robot: The robot (the plant).
        loop: Its constrained dynamics (with its friction).
        q_ref, qd_ref, qdd_ref: Reference samples at ``t = k dt`` [rad, rad/s, rad/s^2], (N, 3) each;
            the arm starts at ``q_ref[0]``, ``qd_ref[0]``.
        dt: Control period [s].
        law: The control law (on the controller's model, the plant's or another), or None for a passive
            run (zero motor torque).
        substeps: RK4 steps per control period (1: one step of ``dt``, as the compiled loop).
        start: The motor angles [rad] and rates [rad/s] the arm starts in, (3,) each, if not the reference's
            first sample (``simulate(..., initial_offset=...)``).

    Raises:
        SimulationError: Bad arguments (see :func:`_loop_inputs`).
    """
    robot, q_ref, qd_ref, qdd_ref = _loop_inputs(robot, loop, q_ref, qd_ref, qdd_ref, dt, law)
    substeps = count(substeps, "substeps", 1, SimulationError)
    S, m = robot.S, loop.motor
    model, data, cms, cds, prox = loop.model, loop.data, loop.cms, loop.cds, loop.prox
    n1, nv = len(q_ref), model.nv
    thetas, vs, accs = np.zeros((n1, nv)), np.zeros((n1, nv)), np.zeros((n1, nv))
    taus, wanted_all, frictions = np.zeros((n1, 3)), np.zeros((n1, 3)), np.zeros((n1, nv))
    q0, qd0 = (q_ref[0], qd_ref[0]) if start is None else (
        vector(start[0], "start angles", "rad", SimulationError), vector(start[1], "start rates", "rad/s",
                                                                          SimulationError))
    th, v, tau9 = S @ q0, S @ qd0, np.zeros(nv)
    h = dt / substeps
    friction = loop.friction

    if friction is None:
        def acc(th: NDArray, v: NDArray, t: float = 0.0) -> NDArray:
            return pin.constraintDynamics(model, data, th, v, tau9, cms, cds, prox)
    else:
        def acc(th: NDArray, v: NDArray, t: float = 0.0) -> NDArray:
            return pin.constraintDynamics(model, data, th, v, tau9 + friction._torques(v), cms, cds, prox)

    rows = n1
    for k in range(n1):
        if law is not None:
            tau, wanted = law._torques(q_ref[k], qd_ref[k], qdd_ref[k], th[m], v[m])
            tau9[m] = tau
            taus[k], wanted_all[k] = tau, wanted
        a0 = acc(th, v)
        thetas[k], vs[k], accs[k] = th, v, a0
        if friction is not None:
            frictions[k] = friction._torques(v)
        if not np.all(np.isfinite(a0)):
            rows = k + 1
            break
        if k == n1 - 1:
            break
        for i in range(substeps):
            th, v = rk4_motion_step(acc, th, v, 0.0, h, a0=None if i else a0)
    thetas, vs, accs = thetas[:rows], vs[:rows], accs[:rows]
    wrench, static = robot.tree_wrenches(thetas, vs, accs)
    return LoopRun(thetas, vs, accs, taus[:rows], wanted_all[:rows], wrench, static, frictions[:rows])


def _loop_inputs(robot: Robot, loop: ClosedLoop, q_ref: NDArray, qd_ref: NDArray, qdd_ref: NDArray,
                 dt: float, law: ComputedTorque | None) -> tuple[Robot, NDArray, NDArray, NDArray]:
    """Check a control loop's arguments: the robot and its :class:`ClosedLoop`, three finite (N, 3) references
    of one N, a positive ``dt`` [s] and a :class:`~zrm_pin.simulation.control.ComputedTorque` or None."""
    robot = given_robot(robot)
    if not isinstance(loop, ClosedLoop) or loop.model is not robot.model:
        raise SimulationError(f"loop is a {type(loop).__name__}, not the robot's ClosedLoop; give "
                              "ClosedLoop(robot, baumgarte) of the same robot")
    q_ref = np.ascontiguousarray(state_rows(q_ref, "q_ref", "rad", SimulationError))
    qd_ref = np.ascontiguousarray(state_rows(qd_ref, "qd_ref", "rad/s", SimulationError, rows=len(q_ref)))
    qdd_ref = np.ascontiguousarray(state_rows(qdd_ref, "qdd_ref", "rad/s^2", SimulationError, rows=len(q_ref)))
    positive(dt, "dt", "s", SimulationError)
    if law is not None and not isinstance(law, ComputedTorque):
        raise SimulationError(f"law is a {type(law).__name__}, not a ComputedTorque; give "
                              "ComputedTorque(robot, Gains()) or None for a passive run")
    return robot, q_ref, qd_ref, qdd_ref


def compiled_available() -> bool:
    """Return True if the compiled control loop ``zrm_pin.simulation._simloop`` is built (see setup.py)."""
    return _NativeLoop is not None


def compiled_loop(robot: Robot | Arm, baumgarte: tuple[float, float] = BAUMGARTE) -> Any:
    """Return the C++ closed loop (``_simloop.ClosedLoop``) built from the robot's Pinocchio model.

    Its ``acceleration(theta, v, tau)`` is one constraint solve (``constraintDynamics`` in its two halves, see the
    module notes; ``passes`` the proximal passes it took), as :meth:`ClosedLoop.acceleration` without friction
    and without the finiteness check (tests check they agree); ``pinocchio_acceleration(theta, v, tau)`` the same
    by ``pin::constraintDynamics`` itself (``pinocchio_iterations`` its proximal iterations); ``run(...)`` is
    :func:`python_loop` with one sub-step and the law of :mod:`~zrm_pin.simulation.control`, compiled. The
    model carries the tree's joints, placements, inertias and armature (Pinocchio's ``model.armature``).

    Args:
        robot: The robot (revolute-z tree joints only), or an arm (its robot).
        baumgarte: Closure stabilisation gains (Kp [1/s^2], Kd [1/s]), each finite and >= 0.

    Raises:
        SimulationError: Not a robot, bad Baumgarte gains, or the compiled loop is not built.
    """
    return _native(robot_of(robot), baumgarte)


def _native(robot: Robot, baumgarte: tuple[float, float],
            proximal: tuple[float, float, int] = PROXIMAL) -> Any:
    """:func:`compiled_loop` on the robot itself (the compiled run's, which holds it), with the proximal passes'
    relative accuracy [-], mu and most passes (at least 2; :data:`~zrm_pin.model.robot.PROXIMAL`)."""
    baumgarte = _baumgarte(baumgarte)
    if _NativeLoop is None:
        raise SimulationError("the compiled loop zrm_pin.simulation._simloop is not built: reinstall with a C++17 "
                              "compiler (pip install --force-reinstall .) or use backend='python'")
    model = robot.model
    joints = range(1, model.njoints)
    upper = ([0, 0, 1, 0, 1, 2], [0, 1, 1, 2, 2, 2])  # Ixx, Ixy, Iyy, Ixz, Iyz, Izz
    inertias = [np.r_[model.inertias[j].mass, model.inertias[j].lever, model.inertias[j].inertia[upper]]
                for j in joints]
    closures = [(cm.joint1_id, cm.joint1_placement.homogeneous, cm.joint2_id, cm.joint2_placement.homogeneous)
                for cm in robot.constraint_models]
    return _NativeLoop([model.parents[j] for j in joints], [model.jointPlacements[j].homogeneous for j in joints],
                       inertias, np.asarray(model.gravity.linear), closures, *baumgarte, *proximal,
                       np.asarray(model.armature, dtype=float))


def compiled_run(robot: Robot, loop: ClosedLoop, q_ref: NDArray, qd_ref: NDArray, qdd_ref: NDArray, dt: float,
                 law: ComputedTorque | None, baumgarte: tuple[float, float]) -> LoopRun:
    """Run :func:`python_loop` (one sub-step) in C++; the base wrench comes from its momentum rates.

    The arguments are those of :func:`python_loop` (but ``substeps``), and ``baumgarte`` as for
    :func:`compiled_loop`. A law on another model than the plant's (one that is not equal to it) gets a
    compiled model of its own (:func:`compiled_loop` of the law's robot, its torque by RNEA); on the plant's
    model it takes the first solve's passes; the plant's friction (``loop.friction``) and the law's
    compensation cross as coefficient vectors.

    Raises:
        SimulationError: Bad arguments (as :func:`python_loop`), or the compiled loop is not built.
    """
    robot, q_ref, qd_ref, qdd_ref = _loop_inputs(robot, loop, q_ref, qd_ref, qdd_ref, dt, law)
    native = _native(robot, baumgarte)
    control = law is not None
    Kp, Kd = (law.gains.Kp, law.gains.Kd) if law is not None else (0.0, 0.0)
    cap = law.cap if law is not None else None
    # a law on the plant's model, or on an equal one (another robot of the same numbers), takes the plant's passes
    own = law is None or law.model is robot.model or (law.model == robot.model and np.array_equal(law.S, robot.S))
    controller = None if own or law is None else _native(law.robot, baumgarte)
    S_controller = None if own or law is None else np.ascontiguousarray(law.S)
    compensation = None if law is None else _coefficients(law.compensation)
    out = native.run(robot.S, [int(i) for i in loop.motor], q_ref, qd_ref, qdd_ref, dt, Kp, Kd, cap, control,
                     controller=controller, S_controller=S_controller, friction=_coefficients(loop.friction),
                     compensation=compensation)
    wrench, static = robot.wrenches_from_momentum(out["momentum_rate_linear"], out["momentum_rate_angular"],
                                                  out["com"])
    return LoopRun(out["theta"], out["v"], out["a"], out["tau"], out["tau_wanted"], wrench, static, out["friction"],
                   np.asarray(out["proximal_passes"], dtype=np.int64))


def _coefficients(friction: TreeFriction | None) -> tuple[NDArray, NDArray, float] | None:
    """Return a friction as the compiled loop takes it: (Coulomb [N m], viscous [N m s/rad], eps [rad/s]), or None."""
    return None if friction is None else (friction.coulomb, friction.viscous, friction.smoothing)
