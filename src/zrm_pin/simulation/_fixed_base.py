"""The fixed base's run for :func:`~zrm_pin.simulation.simulator.simulate`: its law, its start, its loop, its result.

:func:`law_of` builds the control law, :func:`offset_start` the start an initial offset asks for, :func:`run_loop`
runs the compiled or the Python loop (:func:`use_compiled` chooses) and :func:`observed` turns the run into a
:class:`~zrm_pin.simulation.result.SimulationResult` with its reactionless verdict.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import finite, shown
from ..arm import Arm
from ..errors import SimulationError
from ..model.hardware import Friction
from ..model.robot import Robot
from ..planning.ik import MAX_NEWTON
from ..planning.kinematics import forward_kinematics, jacobian
from ..reaction import ReactionVerdict, reaction_verdict
from ._inputs import reference_samples
from .closed_loop import ClosedLoop, LoopRun, compiled_available, compiled_run, python_loop
from .control import ComputedTorque, Gains
from .reaction_free import ReactionFree
from .result import SimulationResult, observe

Samples = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def law_of(mode: str, governor: Robot, gains: Gains, cap: NDArray[np.float64] | None, compensation: Friction | None,
           eps: float, budget: float, retarget: Arm | None) -> ComputedTorque | None:
    """Return the control law of a run (None for a passive one)."""
    if mode == "passive":
        return None
    if mode == "reaction-free":
        return ReactionFree._on(governor, gains, cap, compensation, eps, budget, retarget)
    return ComputedTorque._on(governor, gains, cap, compensation, eps)


def offset_start(arm: Arm | None, q0: NDArray[np.float64], offset: ArrayLike) -> NDArray[np.float64]:
    """Return the motor angles [rad] nearest ``q0`` with the tip ``offset`` [m] from the tip at ``q0``, on the
    plant's ``arm`` (None: the plant was given as a robot, which is refused).

    Minimum-norm Newton steps ``q += J^+ (x - FK(q))`` from ``q0`` (a start that is generally off ``q0``'s plane:
    an error plain computed torque corrects with reaction).

    Raises:
        SimulationError: Not two finite offsets, a plant that is not an arm, an offset point Newton does not
            reach from ``q0`` (outside the workspace there), or a start outside the arm's joint limits.
    """
    d = np.asarray(offset, dtype=object).reshape(-1)
    if d.size != 2 or any(isinstance(v, (bool, np.bool_, str, bytes)) for v in d):
        raise SimulationError(f"initial_offset = {shown(offset)} is not two numbers; give (dx, dy) [m]")
    dx, dy = (finite(v, "initial_offset", SimulationError, bound=None) for v in d)
    if arm is None:
        raise SimulationError("initial_offset needs the arm (its kinematics and joint limits); simulate the Arm, "
                              "not its Robot")
    target = forward_kinematics(arm, q0) + (dx, dy)
    q, miss = np.array(q0, dtype=float), float(np.hypot(dx, dy))
    for _ in range(MAX_NEWTON):
        if not miss > 1e-13 or miss > 10.0:
            break
        q = q + np.linalg.pinv(jacobian(arm, q)) @ (target - forward_kinematics(arm, q))
        miss = float(np.hypot(*(target - forward_kinematics(arm, q))))
    where = f"the initial offset ({dx:.4g}, {dy:.4g}) m puts the start tip at ({target[0]:.4g}, {target[1]:.4g}) m"
    if not miss <= 1e-12:
        raise SimulationError(f"{where}, outside the workspace near the reference's start (Newton missed it by "
                              f"{miss:.3g} m); give a smaller offset", point=target)
    if not bool(np.all(arm.limits.admits(q))):
        raise SimulationError(f"{where}, where the arm leaves its joint limits "
                              f"({arm.limits.violation(q) or 'a relative angle outside them'}); "
                              "give a smaller offset or another direction", point=target, q=q,
                              breach=arm.limits.breach(q))
    return q


def use_compiled(controller: Robot, robot: Robot, backend: str, substeps: int) -> bool:
    """Return whether :func:`~zrm_pin.simulation.simulator.simulate` runs the compiled loop (see its ``backend``),
    for a plant and its controller."""
    if backend == "python":
        return False
    planar = all(j.shortname() == "JointModelRZ" for r in (robot, controller) for j in r.model.joints[1:])
    if backend == "compiled" and not planar:
        raise SimulationError("the compiled loop takes revolute-z tree joints only; use backend='python'")
    if backend == "compiled" and substeps != 1:
        raise SimulationError(f"substeps = {substeps}: the compiled loop takes one RK4 step per control period; "
                              "use backend='python'")
    # compiled_run says if the compiled loop is asked for but not built
    return planar and substeps == 1 and (backend == "compiled" or compiled_available())


def run_loop(robot: Robot, loop: ClosedLoop, law: ComputedTorque | None, refs: Samples, dt: float, substeps: int,
             backend: str, mode: str, start: tuple[NDArray, NDArray] | None) -> LoopRun:
    """Run the compiled or the Python loop on the reference samples ``refs`` (see ``simulate(backend=...)``).

    Raises:
        SimulationError: The compiled loop asked for a run it does not take (see :func:`use_compiled`).
    """
    python_only = mode == "reaction-free" or start is not None
    if python_only and backend == "compiled":
        raise SimulationError("the compiled loop runs computed torque from the reference's start only; use "
                              "backend='python' (or 'auto') for control='reaction-free' or an initial_offset")
    if not python_only and use_compiled(robot if law is None else law.robot, robot, backend, substeps):
        return compiled_run(robot, loop, *refs, dt, law, loop.baumgarte)
    return python_loop(robot, loop, *refs, dt, law, substeps, start=start)


def observed(arm: Arm | None, robot: Robot, loop: ClosedLoop, law: ComputedTorque | None, run: LoopRun,
             t: NDArray[np.float64], samples: Samples, refs: Samples, reference_end: tuple[Any, float],
             cap: NDArray[np.float64] | None, tol: float, breach: str | None, mode: str,
             smoothing: float | None) -> SimulationResult:
    """Return the result of a fixed-base run: the motors, the tip, the closure gaps, the goal and the verdict.

    Args:
        arm: The plant's arm (the verdict's design), or None when it was given as a robot.
        robot: The plant's robot.
        loop: The closed loop that ran.
        law: Its control law (None: a passive run).
        run: The run.
        t: The control instants [s], (N,).
        samples: The reference's (q [rad], qd [rad/s], qdd [rad/s^2]) at ``t``, its end held at rest.
        refs: The same samples as the loop took them (contiguous).
        reference_end: The reference and its duration [s]; its configuration at the end is the goal.
        cap: The motor torque caps [N m], or None.
        tol: The verdict's tolerance [N m].
        breach: The line saying where the reference leaves the limits, or None.
        mode: The law's name (see ``simulate(control=...)``).
        smoothing: The smooth sign's ``eps`` [rad/s] the run took, or None without friction.
    """
    reference, duration = reference_end
    m = loop.motor
    gaps, tip = observe(robot, run.thetas)
    q, qdd = run.thetas[:, m], run.accs[:, m]
    q_goal = reference_samples(reference, np.array([duration]))[0][0]
    qd = run.vs[:, m]
    verdict = _verdict(arm, robot, law, run, q, qd, qdd, samples, cap, tol)
    q_ref = samples[0]
    return SimulationResult(t, q, qd, qdd, q_ref, run.tau, run.tau_wanted, run.wrench, run.static_wrench,
                            gaps, tip, q_goal=q_goal, goal_point=robot.end_effector(q_goal), reaction=verdict,
                            tau_max=None if cap is None else (float(cap[0]), float(cap[1]), float(cap[2])),
                            limits_warning=breach, joint_friction=run.friction, friction_smoothing=smoothing,
                            control=mode, reference_tip=observe(robot, q_ref @ robot.S.T)[1],
                            removed_moment=law.removed_moments(*refs, q, qd) if isinstance(law, ReactionFree)
                            else None,
                            plane_offset=law.plane_offsets(q_ref, q) if isinstance(law, ReactionFree) else None)


def _verdict(arm: Arm | None, robot: Robot, law: ComputedTorque | None, run: LoopRun, q: NDArray, qd: NDArray,
             qdd: NDArray, samples: Samples, cap: NDArray[np.float64] | None, tol: float) -> ReactionVerdict:
    """Return the run's reactionless verdict (:func:`zrm_pin.reaction.reaction_verdict`)."""
    q_ref, _, qdd_ref = samples
    saturated = cap is not None and bool(np.any(np.abs(run.tau_wanted) > cap))
    felt = run.friction @ robot.S  # the plant's friction on the motors, S^T tau_f, per sample
    left = felt
    if law is not None and law.compensation is not None:  # what the compensation leaves, S^T tau_f + nominal
        Sc = law.compensation.S
        left = felt - law.compensation._torques(qd @ Sc.T) @ Sc
    return reaction_verdict(robot if arm is None else arm, q, qdd, run.wrench, run.static_wrench, tol, q_ref=q_ref,
                            qdd_ref=qdd_ref, saturated=saturated, friction_mismatch=float(np.abs(left).max()),
                            joint_friction=float(np.abs(felt).max()))
