"""Closed-loop simulation of the real mechanism (nine joints, three closures) under computed torque.

Modules, in the order a run goes through them:

* :mod:`~zrm_pin.simulation.simulator`: :func:`simulate`, the entry point: input checks, reference
  sampling, backend choice;
* :mod:`~zrm_pin.simulation.control`: the computed-torque law (:class:`Gains`, :class:`ComputedTorque`);
* :mod:`~zrm_pin.simulation.closed_loop`: the constrained dynamics of the tree (:class:`ClosedLoop`) and
  the control loop, in Python (:func:`~zrm_pin.simulation.closed_loop.python_loop`, the reference) and
  compiled (:func:`~zrm_pin.simulation.closed_loop.compiled_run`, ``_simloop.cpp``);
* :mod:`~zrm_pin.simulation.result`: :class:`SimulationResult` and the observation pass (closure gaps
  and tip, :func:`observe`);
* :mod:`~zrm_pin.simulation.held_timing`: a time-optimal timing whose closed-loop torques keep the limits
  (:func:`held_time_optimal`, TOPPRA held on the controller's clock) and where TOPPRA's own overrun comes
  from (:func:`diagnose_overrun`).

Every function takes a :class:`~zrm_pin.model.robot.Robot`; :func:`simulate` also an
:class:`~zrm_pin.arm.Arm`. Units: SI (rad, rad/s, rad/s^2, N m, m, s).
"""

from .closed_loop import BAUMGARTE, ClosedLoop, closed_loop_acceleration, compiled_available, compiled_loop
from .control import ComputedTorque, Gains
from .held_timing import HeldTiming, Overrun, diagnose_overrun, held_time_optimal
from .result import SimulationResult, observe
from .simulator import BACKENDS, MAX_DT, MAX_STEPS, MIN_DT, Reference, simulate

__all__ = [
    "BACKENDS",
    "BAUMGARTE",
    "ClosedLoop",
    "ComputedTorque",
    "Gains",
    "HeldTiming",
    "MAX_DT",
    "MAX_STEPS",
    "MIN_DT",
    "Overrun",
    "Reference",
    "SimulationResult",
    "closed_loop_acceleration",
    "compiled_available",
    "compiled_loop",
    "diagnose_overrun",
    "held_time_optimal",
    "observe",
    "simulate",
]
