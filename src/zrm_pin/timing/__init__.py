"""Timing laws for geometric joint paths: the paper's quintic and a torque-limited TOPPRA.

Modules, in the order data flows through them:

* :mod:`~zrm_pin.timing.trajectory`: the path protocol, the time scalings (quintic, constant path
  acceleration) and :class:`Trajectory`, ``q(t) = path(s(t))``;
* :mod:`~zrm_pin.timing.torques`: motor torques along a trajectory (:func:`torques_at`, the one evaluation
  of the dynamics over many states; :func:`sampled_torques`, :func:`peak_torques`, :func:`max_limit_excess`;
  the joints' friction as the motors feel it, :class:`MotorFriction`, and :func:`with_friction`);
* :mod:`~zrm_pin.timing.quintic_law`: :func:`quintic` (the paper's timing) and :func:`matched_quintic`
  (the quintic with given peak torques), :data:`QUINTIC_FLOOR`;
* :mod:`~zrm_pin.timing.optimal_law`: :func:`time_optimal`, TOPPRA under torque and velocity limits,
  checked densely, with its :class:`TimeOptimalReport`;
* :mod:`~zrm_pin.timing._toppra_backend` (private): the one place that knows toppra's internals;
* :mod:`~zrm_pin.timing._inputs` (private): timing's own input checks (sample times, path, dynamics).

The law modules end in ``_law`` so that no module shadows the function it defines (``timing.quintic`` is
the function).

Timing imports nothing above :mod:`zrm_pin.errors` and :mod:`zrm_pin._checks`: it takes the dynamics as a
callable ``(q, qd, qdd) -> tau`` (e.g. ``arm.robot.inverse_dynamics``) and paths by protocol (every
:class:`zrm_pin.planning.JointPath` is one).
"""

from ._inputs import InverseDynamics
from .optimal_law import (
    DEFAULT_GRID_POINTS,
    MAX_ATTEMPTS,
    MAX_GRID_POINTS,
    TOPPRA_MAXX,
    TORQUE_TOLERANCE,
    UNBOUND_MARGIN,
    TimeOptimalAttempt,
    TimeOptimalReport,
    time_optimal,
)
from .quintic_law import QUINTIC_FLOOR, MatchedQuinticReport, matched_quintic, quintic
from .torques import MotorFriction, max_limit_excess, peak_torques, sampled_torques, torques_at, with_friction
from .trajectory import DENSE_CHECK_SAMPLES, ConstAccelScaling, GeometricPath, QuinticScaling, Trajectory

__all__ = [
    "ConstAccelScaling",
    "DEFAULT_GRID_POINTS",
    "DENSE_CHECK_SAMPLES",
    "GeometricPath",
    "InverseDynamics",
    "MAX_ATTEMPTS",
    "MAX_GRID_POINTS",
    "MatchedQuinticReport",
    "MotorFriction",
    "QUINTIC_FLOOR",
    "QuinticScaling",
    "TOPPRA_MAXX",
    "TORQUE_TOLERANCE",
    "TimeOptimalAttempt",
    "TimeOptimalReport",
    "Trajectory",
    "UNBOUND_MARGIN",
    "matched_quintic",
    "max_limit_excess",
    "peak_torques",
    "quintic",
    "sampled_torques",
    "time_optimal",
    "torques_at",
    "with_friction",
]
