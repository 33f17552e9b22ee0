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

A reference shorter than :data:`MIN_CONTROL_STEPS` control periods is refused (the loop would sample it a few times
and ask for torques that grow as 1/duration^2). Before it runs, :func:`simulate` checks the reference against the
limits, densely (at every control instant and at :data:`~zrm_pin.timing.DENSE_CHECK_SAMPLES` instants over its
duration; a passive run, ``control=False``, follows no reference: only its start): given an arm, its
joint limits (:meth:`~zrm_pin.limits.Limits.admits`: the alpha limits and every parallelogram the
margin from flat); given a robot, which carries no joint limits, the loop-closure singularities alone
(:data:`SINGULARITIES`). A reference that leaves them is refused, or with ``on_limits="warn"`` simulated
with a :class:`LimitsWarning` (its line also in :attr:`SimulationResult.warnings`).

The plant and the controller. The arm (or robot) given first is the plant, whose dynamics are integrated (with its
gravity); the computed-torque law uses the ``controller``'s model (default: the plant's), whose three motor
angles are the plant's, so a motion planned and controlled on a nominal arm can be run on a perturbed one. The
plant's joints can carry friction (``friction``, default the arm's own ``arm.friction`` if it has one; an all-zero
``Friction()`` runs an arm with friction frictionless) and the controller can compensate a nominal friction model
set apart from the true one (``compensation``, default none; ``compensation=friction`` compensates exactly); both
use the smooth sign of :mod:`~zrm_pin.simulation.friction`, ``tanh(qd / eps)``. Its ``friction_smoothing`` ``eps``
defaults to :data:`~zrm_pin.simulation.friction.SMOOTHING` (1e-3 rad/s), raised to what the step allows if the
Coulomb friction makes it too stiff (:func:`~zrm_pin.simulation.friction.stable_smoothing`; the run says which,
:attr:`SimulationResult.friction_smoothing`); a value given is refused if the step cannot take it.

The loops. The compiled loop runs computed torque from the reference's start, one RK4 step per control period;
the reaction-free law, an initial offset and sub-steps run in the Python loop (``backend="auto"`` picks it;
``backend="compiled"`` is refused for them).

Accuracy: at the default ``dt = 1 ms`` the RK4 step's local error is O(dt^5); ``zrm bench`` reports
the largest motor-angle difference from the same loop on 8 sub-steps per period (``error_rad``), and
the tests check that halving ``dt`` (which also doubles the control rate) moves the base moment by at
most 0.2 % of its peak, so the figures show the mechanism, not the integrator.

A floating base. Given an arm on a free-floating base (:meth:`~zrm_pin.arm.Arm.with_base`), :func:`simulate`
runs the floating loop instead (:mod:`~zrm_pin.simulation.floating`: the 12-velocity model, RK4 with
``pin.integrate``, Python only), with the same checks of the reference, and the result carries the base's pose,
the total momentum and the inertial tip (:meth:`SimulationResult.base_summary`), and judges the goal in the inertial
frame (:attr:`SimulationResult.inertial_reference_tip`). The controller is
``floating_control``: computed torque on the floating model (the default) or the fixed-base law. Friction
compensation, another controller's model, the reaction-free law, an initial offset and sub-steps are for the
fixed base and are refused there.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from functools import partial
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import count, finite, flag, per_motor, positive, shown
from ..arm import Arm
from ..errors import ChoiceError, SimulationError
from ..limits import DEFAULT_LIMITS, TWO_PI, Limits
from ..model.floating import FloatingRobot
from ..model.hardware import Friction
from ..model.robot import Robot
from ..reaction import DEFAULT_TOLERANCE, check_tolerance, reaction_verdict
from ..timing import DENSE_CHECK_SAMPLES
from ._fixed_base import Samples, law_of, observed, offset_start, run_loop
from ._inputs import MIN_CONTROL_STEPS, plant_of, reference_duration, reference_samples
from .closed_loop import BAUMGARTE, ClosedLoop
from .control import ComputedTorque, Gains
from .floating import FLOATING_CONTROLS, FloatingLoop, base_wrenches, floating_law, floating_loop
from .friction import SMOOTHING, TreeFriction, friction_of, stable_smoothing
from .reaction_free import CONTROLS
from .result import SimulationResult, observe

__all__ = ["BACKENDS", "MAX_DT", "MAX_STEPS", "MIN_CONTROL_STEPS", "MIN_DT", "ON_LIMITS",
           "SINGULARITIES", "LimitsWarning", "Reference",
           "base_wrench", "simulate"]

#: Who runs the control loop (see :func:`simulate`).
BACKENDS = ("auto", "compiled", "python")

#: Control periods taken [s]: below, a run takes hours; above, it is no digital controller.
MIN_DT, MAX_DT = 1e-5, 0.05

#: Most integration steps in one run, control steps times sub-steps (an hour at 1 kHz; the samples
#: are kept in memory).
MAX_STEPS = 4_000_000

#: What :func:`simulate` does with a reference that leaves the limits: refuse it, or warn and simulate it.
ON_LIMITS = ("raise", "warn")

#: What a reference given with a :class:`~zrm_pin.model.robot.Robot` (which carries no joint limits) is
#: checked against: the loop-closure singularities alone, every parallelogram at least the default margin
#: (0.1 rad) from flat, any relative angle. Near flat a closure loses rank and the constrained dynamics
#: blow up; the joint limits are the arm's, so simulate the arm to check them too.
SINGULARITIES = Limits(alpha1=(0.0, TWO_PI), alpha2=(0.0, TWO_PI), margin=DEFAULT_LIMITS.margin)


class LimitsWarning(UserWarning):
    """A simulated reference leaves the limits (``simulate(..., on_limits="warn")``)."""


class Reference(Protocol):
    """A timed joint trajectory: ``duration`` [s] and ``sample(t)`` -> (q, qd, qdd), each (N, 3)."""

    @property
    def duration(self) -> float: ...

    def sample(self, t: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]: ...


def simulate(robot: Robot | Arm, reference: Reference, dt: float = 1e-3, gains: Gains | None = None,
             tau_max: ArrayLike | None = None, t_end: float | None = None,
             baumgarte: tuple[float, float] = BAUMGARTE, control: bool | str = True, backend: str = "auto",
             substeps: int = 1, tolerance: float = DEFAULT_TOLERANCE, on_limits: str = "raise", *,
             controller: Robot | Arm | None = None, friction: Friction | None = None,
             compensation: Friction | None = None, friction_smoothing: float | None = None,
             initial_offset: ArrayLike | None = None, reaction_budget: float = 0.0,
             floating_control: str = "floating") -> SimulationResult:
    """Simulate the closed-loop mechanism tracking a reference under computed torque (see the module notes).

    Args:
        robot: The plant, whose dynamics (and gravity) are integrated: an arm (its robot; its joint limits check
            the reference, its parameters give the verdict the design's Eq. (10) residual, its ``friction`` is
            the default ``friction``, its ``base`` chooses the floating loop) or a robot.
        reference: The timed trajectory to track (e.g. a :class:`~zrm_pin.timing.Trajectory`), at least
            :data:`MIN_CONTROL_STEPS` control periods long; the arm starts on it, in the state ``sample(0)``.
        dt: Control period and integration step [s], in [:data:`MIN_DT`, :data:`MAX_DT`].
        gains: Computed-torque gains (default :class:`~zrm_pin.simulation.control.Gains`).
        tau_max: Optional motor torque caps [N m], three or one for all; torques beyond are clipped and reported.
        t_end: Simulated time [s], at least ``dt`` (default: the reference's duration).
        baumgarte: Closure stabilisation gains (Kp [1/s^2], Kd [1/s]), each >= 0.
        control: The law: ``True`` or ``"computed-torque"`` (the default), ``"reaction-free"``
            (:class:`~zrm_pin.simulation.reaction_free.ReactionFree`) or ``False``: zero motor torque (a
            passive run, for energy checks).
        backend: Who runs the control loop: ``"compiled"`` (``zrm_pin.simulation._simloop``, C++), ``"python"``
            (the same computation, slower) or ``"auto"``: compiled when it is built, the tree's joints are all
            revolute about z (the URDF reader's planar joints) and ``substeps`` is 1, else Python.
        substeps: RK4 steps per control period, the torque held over the period (Python loop only; more than 1
            is the accuracy reference of ``zrm bench``).
        tolerance: Largest peak base moment [N m] the verdict (:attr:`SimulationResult.reaction`) calls
            reactionless.
        on_limits: A reference that leaves the limits (the module notes) is refused (``"raise"``, the default) or
            simulated with a :class:`LimitsWarning`, its line also in :attr:`SimulationResult.warnings` (``"warn"``).
        controller: The robot or arm whose model the law uses (default: the plant itself).
        friction: The plant's joint friction (:class:`~zrm_pin.model.hardware.Friction`) at the nine tree joints
            (default: the arm's; the module notes).
        compensation: The nominal friction the controller compensates, on its own tree (default None: none).
        friction_smoothing: ``eps`` [rad/s] of the smooth sign ``tanh(qd / eps)`` of Coulomb friction, in the
            plant and in the compensation (default and limits: the module notes).
        initial_offset: ``(dx, dy)`` [m]: the run starts with the tip that far from the reference's start, in the
            configuration minimum-norm Newton steps reach from its start (generally off its plane), at its
            start rates; the plant must be an arm. Default: on the reference.
        reaction_budget: With ``control="reaction-free"``, the fraction in [0, 1] of the removed moment let
            through (0, the default: none).
        floating_control: On a floating base, the law: ``"floating"`` (the default), ``"continuous"`` or
            ``"fixed"`` (:mod:`~zrm_pin.simulation.floating`); on a fixed base only the default is taken.

    Raises:
        SimulationError: A bad argument, the line naming it and the fix (not a robot or an arm; a reference that
            is not a timed trajectory, whose samples are not finite (N, 3) arrays or that is too short; an unknown
            law; a bad step, time, gains, caps, Baumgarte gains, sub-steps, tolerance, budget, offset, controller,
            friction, compensation or smoothing); a reference that leaves the limits (``on_limits="raise"``);
            what only one loop or one base takes asked of the other (the module notes); friction too stiff for
            ``dt``; a diverging run or a singular configuration; or the compiled loop asked for but not built.
        ChoiceError: Unknown ``backend``, ``on_limits`` or ``floating_control``.
    """
    plant, arm = plant_of(robot)  # the one unwrap: the robot goes down, the arm to what only it knows
    if floating_control not in FLOATING_CONTROLS:
        raise ChoiceError("floating_control", floating_control, FLOATING_CONTROLS)
    if arm is not None and arm.base is not None:
        _refuse_on_floating_base(controller, compensation, initial_offset, reaction_budget, substeps, backend, control)
        return _simulate_floating(arm, reference, dt, gains, tau_max, t_end, baumgarte, control, tolerance,
                                  on_limits, friction, friction_smoothing, floating_control)
    return observed(*_fixed_run(plant, arm, reference, dt, gains, tau_max, t_end, baumgarte, control, backend,
                                substeps, tolerance, on_limits, controller, friction, compensation, friction_smoothing,
                                initial_offset, reaction_budget, floating_control))


def base_wrench(robot: Robot | Arm, reference: Reference, dt: float = 1e-3, *, controller: Robot | Arm | None = None,
                friction: Friction | None = None, compensation: Friction | None = None
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the control instants [s], (N,), and the base wrench about O [N, N m], (N, 6), of the run
    :func:`simulate` makes with the same arguments (every other at its default), without observing it.

    The same checks and the same loop, bit for bit the same wrench as ``simulate(...).wrench``; what is left out
    is the observation of the run (the tip, the closure gaps, the goal and the reactionless verdict, whose design
    effects take a mass matrix at each of up to 201 samples), for callers that read the wrench alone (the
    Monte Carlo of :mod:`zrm_pin.robustness`). A plant on a floating base runs :func:`simulate` itself.

    Raises:
        SimulationError: As :func:`simulate`.
    """
    plant, arm = plant_of(robot)
    if arm is not None and arm.base is not None:
        run = simulate(robot, reference, dt, controller=controller, friction=friction, compensation=compensation)
        return run.t, run.wrench
    parts = _fixed_run(plant, arm, reference, dt, None, None, None, BAUMGARTE, True, "auto", 1, DEFAULT_TOLERANCE,
                       "raise", controller, friction, compensation, None, None, 0.0, "floating")
    return parts[5], parts[4].wrench


def _fixed_run(plant: Robot, arm: Arm | None, reference: Reference, dt: float, gains: Gains | None,
               tau_max: ArrayLike | None, t_end: float | None, baumgarte: tuple[float, float], control: bool | str,
               backend: str, substeps: int, tolerance: float, on_limits: str, controller: Robot | Arm | None,
               friction: Friction | None, compensation: Friction | None, friction_smoothing: float | None,
               initial_offset: ArrayLike | None, reaction_budget: float, floating_control: str) -> tuple[Any, ...]:
    """Check a fixed-base run of :func:`simulate` (its arguments) and run its loop; return what
    :func:`~zrm_pin.simulation._fixed_base.observed` takes, in its order."""
    governor, retarget, friction, compensation = _fixed_plant(plant, arm, floating_control, controller, friction,
                                                              compensation, backend)
    duration, dt, T, substeps, cap, tol, gains = _run_inputs(reference, dt, t_end, substeps, on_limits, tau_max,
                                                             tolerance, gains)
    mode = _control_mode(control)
    make_law = _law_maker(mode, retarget, governor, gains, cap, compensation, reaction_budget)
    eps = SMOOTHING if friction_smoothing is None else positive(friction_smoothing, "friction_smoothing", "rad/s",
                                                                  SimulationError)
    make_loop = partial(ClosedLoop._on, plant, baumgarte, friction)
    loop, law = make_loop(eps), make_law(eps)  # the loop checks the Baumgarte gains
    t, samples = _control_samples(reference, T, dt, duration)
    breach = _limits_breach(arm, reference, duration, samples[0], t, passive=mode == "passive")
    _keep_limits(arm, breach, on_limits)
    nominal = None if law is None else law.compensation
    stable = stable_smoothing(plant, samples[0][0], dt / substeps, loop.friction, nominal,
                              given=friction_smoothing is not None)
    if stable != eps:  # Coulomb friction too stiff for the step at 1e-3 rad/s: smoothed as much as it needs
        eps, loop, law = stable, make_loop(stable), make_law(stable)
    start = None if initial_offset is None else (offset_start(arm, samples[0][0], initial_offset), samples[1][0])
    refs = (np.ascontiguousarray(samples[0]), np.ascontiguousarray(samples[1]), np.ascontiguousarray(samples[2]))
    run = run_loop(plant, loop, law, refs, dt, substeps, backend, mode, start)
    _check_finite(run.accs, len(t), dt)
    return (arm, plant, loop, law, run, t, samples, refs, (reference, duration), cap, tol, breach, mode,
            None if loop.friction is None and nominal is None else eps)


def _refuse_on_floating_base(controller: Robot | Arm | None, compensation: Friction | None,
                             initial_offset: ArrayLike | None, reaction_budget: float, substeps: int, backend: str,
                             control: bool | str) -> None:
    """Raise if :func:`simulate` is given what only the fixed base takes, for a plant on a floating base."""
    unused = [name for name, given in (("controller", controller is not None),
                                       ("compensation", compensation is not None),
                                       ("initial_offset", initial_offset is not None),
                                       ("reaction_budget", reaction_budget != 0.0), ("substeps", substeps != 1),
                                       ("backend='compiled'", backend == "compiled"),
                                       ("control='reaction-free'", control == "reaction-free")) if given]
    if unused:
        raise SimulationError(f"{', '.join(unused)}: not available on a floating base (the floating loop runs "
                              "computed torque or a passive run, in Python); drop it or simulate the fixed base")


def _fixed_plant(plant: Robot, arm: Arm | None, floating_control: str, controller: Robot | Arm | None,
                 friction: Friction | None, compensation: Friction | None, backend: str
                 ) -> tuple[Robot, Arm | None, Friction | None, Friction | None]:
    """Check a fixed-base run's controller and frictions, for the plant's robot and its arm (None: given a robot).

    Returns:
        The controller's robot, the arm that carries the reaction-free law's reference onto the run's plane (the
        controller's, or without one the plant's; None for a robot), the plant's friction and the compensation.
    """
    if floating_control != "floating":
        raise SimulationError(f"floating_control = '{floating_control}' chooses the law on a floating base, and this "
                              "plant's base is fixed; leave it out, or put the arm on a base (arm.with_base)")
    governor, retarget = (plant, arm) if controller is None else plant_of(controller, name="controller")
    if friction is None and arm is not None:
        friction = arm.friction
    friction = friction_of(friction, "friction")
    compensation = friction_of(compensation, "compensation")
    if backend not in BACKENDS:
        raise ChoiceError("backend", backend, BACKENDS)
    return governor, retarget, friction, compensation


def _law_maker(mode: str, retarget: Arm | None, governor: Robot, gains: Gains, cap: NDArray[np.float64] | None,
               compensation: Friction | None, reaction_budget: float) -> Callable[[float], ComputedTorque | None]:
    """Check the reaction budget; return the run's law for a smoothing ``eps`` [rad/s].

    The law is :func:`~zrm_pin.simulation._fixed_base.law_of`'s (None for a passive run).
    """
    budget = finite(reaction_budget, "reaction_budget", SimulationError, bound=None)
    if budget != 0.0 and mode != "reaction-free":
        raise SimulationError(f"reaction_budget = {budget:g} is for control='reaction-free' only; drop it or "
                              "choose that law")
    return partial(law_of, mode, governor, gains, cap, compensation, budget=budget, retarget=retarget)


def _control_samples(reference: Reference, T: float, dt: float, duration: float
                     ) -> tuple[NDArray[np.float64], Samples]:
    """Return the control instants ``t = k dt`` [s] up to ``T`` and the reference's (q, qd, qdd) there, (N, 3) each;
    after its ``duration`` [s] the reference holds its last point at rest."""
    n = int(round(T / dt))
    t = np.asarray(np.arange(n + 1) * dt, dtype=np.float64)
    q_ref, qd_ref, qdd_ref = reference_samples(reference, np.minimum(t, duration))
    hold = t > duration
    qd_ref[hold] = 0.0
    qdd_ref[hold] = 0.0
    return t, (q_ref, qd_ref, qdd_ref)


def _keep_limits(arm: Arm | None, breach: str | None, on_limits: str) -> None:
    """Refuse a reference that leaves the limits (its line ``breach``), or warn of it with ``on_limits="warn"``."""
    if breach is not None and on_limits == "raise":
        fix = ("plan the motion inside them (zrm_pin.plan), widen them (arm.with_limits)" if arm is not None
               else "keep every parallelogram clear of flat")
        raise SimulationError(f"{breach}; {fix} or pass on_limits='warn'")
    if breach is not None:
        warnings.warn(breach, LimitsWarning, stacklevel=3)


def _simulate_floating(arm: Arm, reference: Reference, dt: float, gains: Gains | None, tau_max: ArrayLike | None,
                       t_end: float | None, baumgarte: tuple[float, float], control: bool | str, tolerance: float,
                       on_limits: str, friction: Friction | None, friction_smoothing: float | None,
                       law_name: str) -> SimulationResult:
    """:func:`simulate` on the arm's floating base (see the module notes): the checks, the loop, the observation."""
    duration, dt, T, _, cap, tol, gains = _run_inputs(reference, dt, t_end, 1, on_limits, tau_max, tolerance, gains)
    mode = _control_mode(control)
    robot = arm.robot
    fl = arm.floating_robot
    plant = friction_of(arm.friction if friction is None else friction, "friction")
    eps = SMOOTHING if friction_smoothing is None else positive(friction_smoothing, "friction_smoothing", "rad/s",
                                                                  SimulationError)
    loop = ClosedLoop._on(robot, baumgarte)  # checks the Baumgarte gains (the fixed loop is not run)
    n = int(round(T / dt))
    t = np.asarray(np.arange(n + 1) * dt, dtype=np.float64)
    q_ref, qd_ref, qdd_ref = reference_samples(reference, np.minimum(t, duration))
    breach = _limits_breach(arm, reference, duration, q_ref, t, passive=mode == "passive")
    if breach is not None and on_limits == "raise":
        raise SimulationError(f"{breach}; plan the motion inside them (zrm_pin.plan), widen them (arm.with_limits) "
                              "or pass on_limits='warn'")
    if breach is not None:
        warnings.warn(breach, LimitsWarning, stacklevel=3)
    if plant is not None:
        eps = stable_smoothing(robot, q_ref[0], dt, TreeFriction._on(robot, plant, eps), None,
                               given=friction_smoothing is not None)
    tree_friction = None if plant is None else TreeFriction._on(robot, plant, eps)
    hold = t > duration
    qd_ref[hold] = 0.0
    qdd_ref[hold] = 0.0
    law = None if mode == "passive" else floating_law(law_name, fl, gains, cap)
    half = None
    if law_name == "continuous":
        th = t + 0.5 * dt
        half = reference_samples(reference, np.minimum(th, duration))
        for x in half[1:]:
            x[th > duration] = 0.0
    run = floating_loop(FloatingLoop(fl, loop.baumgarte, tree_friction), q_ref, qd_ref, qdd_ref, dt, law, half)
    _check_finite(run.a, len(t), dt)
    thetas = run.qf[:, 4:]
    m = fl.motor - 3
    q, qd, qdd = thetas[:, m], run.v[:, 3:][:, m], run.a[:, 3:][:, m]
    gaps, tip = observe(robot, thetas)
    wrench = base_wrenches(fl, run.v, run.a)
    static = np.zeros_like(wrench)
    q_goal = reference_samples(reference, np.array([duration]))[0][0]
    saturated = cap is not None and bool(np.any(np.abs(run.tau_wanted) > cap))
    felt = run.friction @ robot.S
    verdict = reaction_verdict(arm, q, qdd, wrench, static, tol, q_ref=q_ref, qdd_ref=qdd_ref, saturated=saturated,
                               friction_mismatch=float(np.abs(felt).max()), joint_friction=float(np.abs(felt).max()))
    pose = np.array([fl.pose(x) for x in run.qf])
    momentum = np.array([fl.momentum(x, v) for x, v in zip(run.qf, run.v, strict=True)])
    gross = np.array([fl.gross_momentum(x, v) for x, v in zip(run.qf, run.v, strict=True)])
    inertial = np.array([fl.tip(x) for x in run.qf])
    reference_tip = observe(robot, q_ref @ robot.S.T)[1]
    return SimulationResult(t, q, qd, qdd, q_ref, run.tau, run.tau_wanted, wrench, static, gaps, tip, q_goal=q_goal,
                            goal_point=robot.end_effector(q_goal), reaction=verdict,
                            tau_max=None if cap is None else (float(cap[0]), float(cap[1]), float(cap[2])),
                            limits_warning=breach, joint_friction=run.friction,
                            friction_smoothing=None if plant is None else eps, control=mode,
                            reference_tip=reference_tip, base_pose=pose, momentum=momentum,
                            gross_momentum=gross, inertial_tip=inertial,
                            inertial_reference_tip=_planned_inertial_tip(fl, reference, q_ref, reference_tip),
                            base=arm.base,
                            floating_control=None if mode == "passive" else law_name)


def _planned_inertial_tip(fl: FloatingRobot, reference: Reference, q_ref: NDArray[np.float64],
                          reference_tip: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the reference's tip in the inertial frame as its planner meant it [m], (N, 2).

    A reaction null-space path of a floating base (its path's ``row`` is ``"attitude"``) tracks its line in the
    inertial frame with the base translating as the zero momentum makes it, ``FK(q) + c(q_0) - c(q)`` at zero
    attitude (:mod:`zrm_pin.planning.rns`; ``c(q_0)`` is its ``shift``); any other reference was planned with the
    base at rest, where the inertial frame is the base frame at the start: ``FK(q)``.
    """
    path = getattr(reference, "path", None)
    if getattr(path, "row", None) != "attitude":
        return reference_tip
    shift = np.asarray(getattr(path, "shift", (0.0, 0.0)), dtype=np.float64)
    centre = np.array([fl.center_of_mass(q) for q in q_ref], dtype=np.float64)
    return np.asarray(reference_tip + shift - centre, dtype=np.float64)


def _run_inputs(reference: Reference, dt: float, t_end: float | None, substeps: int, on_limits: str,
                tau_max: ArrayLike | None, tolerance: float, gains: Gains | None
                ) -> tuple[float, float, float, int, NDArray[np.float64] | None, float, Gains]:
    """Check what every run takes; return its duration, step, length [s], sub-steps, caps [N m], tolerance, gains."""
    if on_limits not in ON_LIMITS:
        raise ChoiceError("on_limits", on_limits, ON_LIMITS)
    reference_duration(reference)  # a timed trajectory, before its step is read
    dt = finite(dt, "dt", SimulationError, bound=None)
    if not MIN_DT <= dt <= MAX_DT:
        raise SimulationError(f"dt = {dt:g} s must be in [{MIN_DT:g}, {MAX_DT:g}] s; 1e-3 is the default",
                              limit="dt", value=dt, lower=MIN_DT, upper=MAX_DT)
    duration = reference_duration(reference, dt)
    T = duration if t_end is None else positive(t_end, "simulated time t_end", "s", SimulationError)
    if dt > T:
        raise SimulationError(f"t_end = {shown(T)} s is shorter than one control period dt = {shown(dt)} s; give a "
                              "simulated time of at least dt (or leave t_end out: the reference's duration)")
    substeps = count(substeps, "substeps", 1, SimulationError)
    if T / dt * substeps > MAX_STEPS:
        raise SimulationError(f"{T:g} s at dt = {dt:g} s{f' in {substeps} sub-steps' if substeps > 1 else ''} "
                              f"is more than {MAX_STEPS:g} steps; shorten the run or raise dt")
    cap = None if tau_max is None else per_motor(tau_max, "tau_max", "N m", SimulationError)
    tol = check_tolerance(tolerance, SimulationError)
    gains = Gains() if gains is None else gains
    if not isinstance(gains, Gains):
        raise SimulationError(f"gains {shown(gains)} is not a Gains; give zrm_pin.simulation.Gains(Kp=..., Kd=...)")
    return duration, dt, T, substeps, cap, tol, gains


def _control_mode(control: object) -> str:
    """Return the law ``simulate(control=...)`` asks for: "computed-torque", "reaction-free" or "passive"."""
    if isinstance(control, str):
        if control not in CONTROLS:
            raise SimulationError(f"control = '{control}' is not a law; give 'computed-torque' (or True), "
                                  "'reaction-free', or False for a passive run")
        return control
    return "computed-torque" if flag(control, "control", SimulationError,
                                     "computed torque; False: a passive run") else "passive"


def _limits_breach(arm: Arm | None, reference: Reference, duration: float, q_ref: NDArray[np.float64],
                   t: NDArray[np.float64], passive: bool) -> str | None:
    """Return one line saying where a reference leaves the limits (see :func:`simulate`), or None if it keeps them.

    Args:
        arm: The plant's arm (checked against its joint limits), or None for a robot (against
            :data:`SINGULARITIES`).
        reference: The reference; unless ``passive``, also sampled at :data:`~zrm_pin.timing.DENSE_CHECK_SAMPLES`
            instants over its ``duration`` [s].
        duration: Its duration [s].
        q_ref: Its configurations at the control instants ``t`` [rad], (N, 3).
        t: The control instants [s], (N,).
        passive: Check the start ``q_ref[0]`` only (a passive run follows no reference after it).
    """
    if arm is not None:
        limits, what = arm.limits, f"the arm's joint limits ({arm.limits.describe()})"
    else:
        limits = SINGULARITIES
        what = (f"the loop-closure singularity margin ({SINGULARITIES.margin:g} rad from a flat parallelogram; "
                "a Robot carries no joint limits: simulate its Arm to check them)")
    q, times = q_ref, np.minimum(t, duration)
    if passive:
        q, times = q[:1], times[:1]
    else:
        dense = np.linspace(0.0, duration, DENSE_CHECK_SAMPLES)
        q = np.concatenate([q, reference_samples(reference, dense)[0]])
        times = np.concatenate([times, dense])
    bad = ~np.asarray(limits.admits(q), dtype=bool).reshape(-1)
    if not np.any(bad):
        return None
    k = np.flatnonzero(bad)[np.argmin(times[bad])]
    first, last = float(times[k]), float(times[bad].max())
    span = f"at t = {first:.4g} s" if last == first else f"between t = {first:.4g} s and {last:.4g} s"
    who = "the start of the passive run" if passive else "the reference"
    return (f"{who} leaves {what} {span}, first at q = {shown(np.round(q[k], 4))} rad: "
            f"{limits.violation(q[k]) or 'a relative angle outside them'}")


def _check_finite(accs: NDArray, samples: int, dt: float) -> None:
    """Raise if a loop stopped early at a non-finite acceleration (the run diverged)."""
    bad = np.flatnonzero(~np.all(np.isfinite(accs), axis=1))
    if len(accs) < samples or len(bad):
        k = int(bad[0]) if len(bad) else len(accs)
        raise SimulationError(f"the simulation diverged at t = {k * dt:.4g} s (non-finite accelerations): the "
                              "gains are too high for dt or a parallelogram went flat; lower the gains or dt",
                              t=k * dt)
