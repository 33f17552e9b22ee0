"""Closed-loop simulation of the real mechanism (nine joints, three closures) under computed torque.

Modules, in the order a run goes through them:

* :mod:`~zrm_pin.simulation.simulator`: :func:`simulate`, the entry point: input checks, reference
  sampling and its check against the limits (:class:`LimitsWarning`), backend choice; :func:`base_wrench`, the
  same run's base wrench alone, unobserved;
* :mod:`~zrm_pin.simulation.control`: the computed-torque law (:class:`Gains`, :class:`ComputedTorque`), on
  the controller's model (``simulate(..., controller=...)``: the plant's, or a nominal arm's), with an
  optional friction compensation;
* :mod:`~zrm_pin.simulation.friction`: joint friction, ``-(c tanh(qd / eps) + v qd)`` at the nine tree
  joints, and its reflection on the motors through the closures (:class:`TreeFriction`);
* :mod:`~zrm_pin.simulation.closed_loop`: the constrained dynamics of the tree (:class:`ClosedLoop`) and
  the control loop, in Python (:func:`~zrm_pin.simulation.closed_loop.python_loop`, the reference) and
  compiled (:func:`~zrm_pin.simulation.closed_loop.compiled_run`, ``_simloop.cpp``);
* :mod:`~zrm_pin.simulation.reaction_free`: reaction-free feedback (:class:`ReactionFree`,
  ``simulate(..., control="reaction-free")``), computed torque projected onto zero base-momentum rate, and
  :func:`compare_controllers` (both laws on one plant and reference);
* :mod:`~zrm_pin.simulation.result`: :class:`SimulationResult` and the observation pass (closure gaps
  and tip, :func:`observe`);
* :mod:`~zrm_pin.simulation.held_timing`: a time-optimal timing whose closed-loop torques keep the limits
  (:func:`held_time_optimal`, TOPPRA held on the controller's clock) and where TOPPRA's own overrun comes
  from (:func:`diagnose_overrun`);
* :mod:`~zrm_pin.simulation.friction_study`: what friction does to the base moment of a reactionless
  motion, compensated and not, and why (:func:`friction_study`);
* :mod:`~zrm_pin.simulation.floating`: the arm on a free-floating base (the 12-velocity model of
  :mod:`zrm_pin.model.floating`, its own RK4 loop with ``pin.integrate``, computed torque on the floating model;
  :func:`simulate` runs it for an arm with ``arm.base``), and :func:`fixed_base_attitude`, the attitude a
  fixed-base run's moment predicts (the cross-check).

The entries take a :class:`~zrm_pin.model.robot.Robot` or an :class:`~zrm_pin.arm.Arm` (its robot;
:func:`simulate` also checks the reference against the arm's joint limits and gives the verdict the
design's Eq. (10) residual), unwrap it once and hand the robot down: the loops
(:func:`~zrm_pin.simulation.closed_loop.python_loop`, :func:`~zrm_pin.simulation.closed_loop.compiled_run`),
:func:`observe` and :func:`~zrm_pin.simulation.friction.stable_smoothing` take the robot itself, and the
classes built on it (:class:`ClosedLoop`, :class:`ComputedTorque`, :class:`ReactionFree`, :class:`TreeFriction`)
take either at their door and the robot at their ``_on``. Every public function checks what it is given and raises
:class:`~zrm_pin.errors.SimulationError` (or :class:`~zrm_pin.errors.TimingError` for timings) naming
the argument and the fix; the private ``_inputs`` holds the checks only a simulation needs. Units: SI
(rad, rad/s, rad/s^2, N m, m, s).
"""

from .closed_loop import BAUMGARTE, ClosedLoop, closed_loop_acceleration, compiled_available, compiled_loop
from .comparison import ControllerComparison, compare_controllers
from .control import ComputedTorque, Gains
from .floating import FLOATING_CONTROLS, FloatingComputedTorque, FloatingLoop, fixed_base_attitude
from .friction import SMOOTHING, TreeFriction, friction_torques
from .friction_study import DEFAULT_FRICTION, FrictionCase, FrictionStudy, friction_study
from .held_timing import HeldTiming, Overrun, diagnose_overrun, held_time_optimal
from .reaction_free import CONTROLS, ReactionFree
from .result import SimulationResult, observe
from .simulator import (
    BACKENDS,
    MAX_DT,
    MAX_STEPS,
    MIN_CONTROL_STEPS,
    MIN_DT,
    ON_LIMITS,
    SINGULARITIES,
    LimitsWarning,
    Reference,
    base_wrench,
    simulate,
)

__all__ = [
    "BACKENDS",
    "BAUMGARTE",
    "CONTROLS",
    "ControllerComparison",
    "FLOATING_CONTROLS",
    "FloatingComputedTorque",
    "FloatingLoop",
    "ClosedLoop",
    "ComputedTorque",
    "DEFAULT_FRICTION",
    "FrictionCase",
    "FrictionStudy",
    "Gains",
    "HeldTiming",
    "LimitsWarning",
    "MAX_DT",
    "MAX_STEPS",
    "MIN_CONTROL_STEPS",
    "MIN_DT",
    "ON_LIMITS",
    "Overrun",
    "ReactionFree",
    "Reference",
    "SINGULARITIES",
    "SMOOTHING",
    "SimulationResult",
    "TreeFriction",
    "closed_loop_acceleration",
    "compiled_available",
    "compiled_loop",
    "compare_controllers",
    "diagnose_overrun",
    "base_wrench",
    "fixed_base_attitude",
    "friction_study",
    "friction_torques",
    "held_time_optimal",
    "observe",
    "simulate",
]
