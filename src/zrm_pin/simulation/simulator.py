"""Simulate the real mechanism (nine joints, three closures) tracking a reference under computed torque.

:func:`simulate` checks the request, samples the reference at the control instants ``t = k dt`` (after
its end the reference holds its last point at rest), runs the control loop of
:mod:`~zrm_pin.simulation.closed_loop` with the law of :mod:`~zrm_pin.simulation.control`, compiled or
in Python, and observes the run (:mod:`~zrm_pin.simulation.result`): the tip, the closure gaps, the
goal (the reference's final configuration, reached or missed) and the reactionless verdict
(:mod:`zrm_pin.reaction`). Given an :class:`~zrm_pin.arm.Arm`, the verdict knows the design's Eq. (10)
residual from its parameters; given a :class:`~zrm_pin.model.robot.Robot`, which carries none, it states
the design by the off-diagonal H and the CM offset Pinocchio measures along the run, and the residual is
None (simulate the arm to see it).

Accuracy: at the default ``dt = 1 ms`` the RK4 step's local error is O(dt^5); ``zrm bench`` reports
the largest motor-angle difference from the same loop on 8 sub-steps per period (``error_rad``), and
the tests check that halving ``dt`` (which also doubles the control rate) moves the base moment by at
most 0.2 % of its peak, so the figures show the mechanism, not the integrator.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from .._checks import count, finite, positive, shown
from ..arm import Arm
from ..errors import ChoiceError, SimulationError
from ..model.robot import Robot
from ..reaction import DEFAULT_TOLERANCE, check_tolerance, reaction_verdict
from .closed_loop import BAUMGARTE, ClosedLoop, compiled_available, compiled_run, python_loop
from .control import ComputedTorque, Gains
from .result import SimulationResult, observe

__all__ = ["BACKENDS", "MAX_DT", "MAX_STEPS", "MIN_DT", "Reference", "simulate"]

#: Who runs the control loop (see :func:`simulate`).
BACKENDS = ("auto", "compiled", "python")

#: Control periods taken [s]: below, a run takes hours; above, it is no digital controller.
MIN_DT, MAX_DT = 1e-5, 0.05

#: Most integration steps in one run, control steps times sub-steps (an hour at 1 kHz; the samples
#: are kept in memory).
MAX_STEPS = 4_000_000


class Reference(Protocol):
    """A timed joint trajectory: ``duration`` [s] and ``sample(t)`` -> (q, qd, qdd), each (N, 3)."""

    @property
    def duration(self) -> float: ...

    def sample(self, t: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]: ...


def simulate(robot: Robot | Arm, reference: Reference, dt: float = 1e-3, gains: Gains | None = None,
             tau_max: tuple[float, float, float] | None = None, t_end: float | None = None,
             baumgarte: tuple[float, float] = BAUMGARTE, control: bool = True, backend: str = "auto",
             substeps: int = 1, tolerance: float = DEFAULT_TOLERANCE) -> SimulationResult:
    """Simulate the closed-loop mechanism tracking a reference under computed torque.

    Args:
        robot: The robot, or an arm (its robot; its parameters give the verdict the design's Eq. (10)
            residual); its gravity is used.
        reference: The timed trajectory to track; the arm starts on it, in the state ``sample(0)``.
        dt: Control period and integration step [s], in [:data:`MIN_DT`, :data:`MAX_DT`].
        gains: Computed-torque gains (default :class:`~zrm_pin.simulation.control.Gains`).
        tau_max: Optional motor torque caps [N m], one per motor; torques beyond are clipped and reported.
        t_end: Simulated time [s] (default: the reference's duration; after it the reference holds its end).
        baumgarte: Closure stabilisation gains (Kp [1/s^2], Kd [1/s]), each >= 0.
        control: If False the motors apply zero torque (a free, passive run, for energy checks).
        backend: Who runs the control loop: ``"compiled"`` (``zrm_pin.simulation._simloop``, C++),
            ``"python"`` (the same computation in Python, slower), or ``"auto"``: compiled when it is
            built, the tree's joints are all revolute about z (the URDF reader's planar joints) and
            ``substeps`` is 1, else Python.
        substeps: RK4 steps per control period, the torque held over the period (Python loop only;
            1 is the simulation proper, more gives a finer solution of the same closed loop, the
            accuracy reference of ``zrm bench``).
        tolerance: Largest peak base moment [N m] the verdict (:attr:`SimulationResult.reaction`) calls
            reactionless.

    Raises:
        SimulationError: Bad step, time, gains, caps, Baumgarte gains, sub-steps or tolerance, a diverging run or a
            singular configuration, or the compiled loop asked for but not built or not able to run it.
        ChoiceError: Unknown backend.
    """
    design = robot
    if isinstance(robot, Arm):
        robot = robot.robot
    if backend not in BACKENDS:
        raise ChoiceError("backend", backend, BACKENDS)
    dt = finite(dt, "dt", SimulationError, bound=None)
    if not MIN_DT <= dt <= MAX_DT:
        raise SimulationError(f"dt = {dt:g} s must be in [{MIN_DT:g}, {MAX_DT:g}] s; 1e-3 is the default")
    T = positive(reference.duration if t_end is None else t_end,
                 "the reference's duration" if t_end is None else "simulated time t_end", "s", SimulationError)
    substeps = count(substeps, "substeps", 1, SimulationError)
    if T / dt * substeps > MAX_STEPS:
        raise SimulationError(f"{T:g} s at dt = {dt:g} s{f' in {substeps} sub-steps' if substeps > 1 else ''} "
                              f"is more than {MAX_STEPS:g} steps; shorten the run or raise dt")
    cap = None if tau_max is None else _caps(tau_max)
    tol = check_tolerance(tolerance, SimulationError)
    gains = Gains() if gains is None else gains
    if not isinstance(gains, Gains):
        raise SimulationError(f"gains {shown(gains)} is not a Gains; give zrm_pin.simulation.Gains(Kp=..., Kd=...)")
    baumgarte = _baumgarte(baumgarte)
    loop = ClosedLoop(robot, baumgarte)
    law = ComputedTorque(robot, gains, cap) if control else None
    n = int(round(T / dt))
    t = np.asarray(np.arange(n + 1) * dt, dtype=np.float64)
    q_ref, qd_ref, qdd_ref = (np.asarray(x, dtype=float) for x in reference.sample(np.minimum(t, reference.duration)))
    hold = t > reference.duration
    qd_ref[hold] = 0.0
    qdd_ref[hold] = 0.0
    refs = (np.ascontiguousarray(q_ref), np.ascontiguousarray(qd_ref), np.ascontiguousarray(qdd_ref))
    if _use_compiled(robot, backend, substeps):
        run = compiled_run(robot, loop, *refs, dt, law, baumgarte)
    else:
        run = python_loop(robot, loop, *refs, dt, law, substeps)
    _check_finite(run.accs, len(t), dt)
    m = loop.motor
    gaps, tip = observe(robot, run.thetas)
    q, qdd = run.thetas[:, m], run.accs[:, m]
    q_goal = np.asarray(reference.sample(np.array([reference.duration]))[0], dtype=float)[0]
    saturated = cap is not None and bool(np.any(np.abs(run.tau_wanted) > cap))
    verdict = reaction_verdict(design, q, qdd, run.wrench, run.static_wrench, tol, q_ref=q_ref, qdd_ref=qdd_ref,
                               saturated=saturated)
    return SimulationResult(t, q, run.vs[:, m], qdd, q_ref, run.tau, run.tau_wanted, run.wrench, run.static_wrench,
                            gaps, tip, q_goal=q_goal, goal_point=robot.end_effector(q_goal), reaction=verdict,
                            tau_max=None if cap is None else (float(cap[0]), float(cap[1]), float(cap[2])))


def _caps(tau_max: object) -> NDArray[np.float64]:
    """Return the motor torque caps [N m] as a (3,) array of finite positive floats."""
    try:
        cap = np.asarray(tau_max, dtype=float)
    except (TypeError, ValueError):
        cap = np.full(1, np.nan)  # not numbers: refused below
    if cap.shape != (3,) or not np.all(np.isfinite(cap)) or np.any(cap <= 0):
        raise SimulationError(f"tau_max = {shown(tau_max)} must be three positive torques [N m], one per motor")
    return cap


def _baumgarte(value: Any) -> tuple[float, float]:
    """Return the closure stabilisation gains (Kp [1/s^2], Kd [1/s]) as two finite floats >= 0."""
    try:
        pair: tuple[Any, ...] = tuple(value)
    except TypeError:
        pair = ()
    if len(pair) != 2:
        raise SimulationError(f"baumgarte = {shown(value)} is not two numbers; give (Kp [1/s^2], Kd [1/s])")
    gains = (finite(pair[0], "baumgarte Kp", SimulationError, bound=None),
             finite(pair[1], "baumgarte Kd", SimulationError, bound=None))
    if min(gains) < 0:
        raise SimulationError(f"baumgarte = {shown(value)}: both gains must be >= 0; "
                              f"({BAUMGARTE[0]:g} 1/s^2, {BAUMGARTE[1]:g} 1/s) is the default")
    return gains


def _use_compiled(robot: Robot, backend: str, substeps: int) -> bool:
    """Return whether :func:`simulate` runs the compiled loop (see its ``backend``)."""
    if backend == "python":
        return False
    planar = all(j.shortname() == "JointModelRZ" for j in robot.model.joints[1:])
    if backend == "compiled" and not planar:
        raise SimulationError("the compiled loop takes revolute-z tree joints only; use backend='python'")
    if backend == "compiled" and substeps != 1:
        raise SimulationError(f"substeps = {substeps}: the compiled loop takes one RK4 step per control period; "
                              "use backend='python'")
    # compiled_run says if the compiled loop is asked for but not built
    return planar and substeps == 1 and (backend == "compiled" or compiled_available())


def _check_finite(accs: NDArray, samples: int, dt: float) -> None:
    """Raise if a loop stopped early at a non-finite acceleration (the run diverged)."""
    bad = np.flatnonzero(~np.all(np.isfinite(accs), axis=1))
    if len(accs) < samples or len(bad):
        k = int(bad[0]) if len(bad) else len(accs)
        raise SimulationError(f"the simulation diverged at t = {k * dt:.4g} s (non-finite accelerations): the "
                              "gains are too high for dt or a parallelogram went flat; lower the gains or dt")
