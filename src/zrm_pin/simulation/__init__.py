"""Closed-loop simulation of the real mechanism (nine joints, three closures) under computed torque.

Modules, in the order a run goes through them:

* :mod:`~zrm_pin.simulation.simulator`: :func:`simulate`, the entry point: input checks, reference
  sampling, backend choice;
* :mod:`~zrm_pin.simulation.control`: the computed-torque law (:class:`Gains`, :class:`ComputedTorque`);
* :mod:`~zrm_pin.simulation.closed_loop`: the constrained dynamics of the tree (:class:`ClosedLoop`) and
  the control loop, in Python (:func:`~zrm_pin.simulation.closed_loop.python_loop`, the reference) and
  compiled (:func:`~zrm_pin.simulation.closed_loop.compiled_run`, ``_simloop.cpp``);
* :mod:`~zrm_pin.simulation.result`: :class:`SimulationResult` and the observation pass (closure gaps
  and tip, :func:`observe`).

Every function takes a :class:`~zrm_pin.model.robot.Robot`; :func:`simulate` also an
:class:`~zrm_pin.arm.Arm`. Units: SI (rad, rad/s, rad/s^2, N m, m, s).
"""

from .closed_loop import BAUMGARTE, ClosedLoop, closed_loop_acceleration, compiled_available, compiled_loop
from .control import ComputedTorque, Gains
from .result import SimulationResult, observe
from .simulator import BACKENDS, MAX_DT, MAX_STEPS, MIN_DT, Reference, simulate

__all__ = [
    "BACKENDS",
    "BAUMGARTE",
    "ClosedLoop",
    "ComputedTorque",
    "Gains",
    "MAX_DT",
    "MAX_STEPS",
    "MIN_DT",
    "Reference",
    "SimulationResult",
    "closed_loop_acceleration",
    "compiled_available",
    "compiled_loop",
    "observe",
    "simulate",
]
