"""Timing laws for geometric joint paths (temporary: being split by idea)."""

from ._timing_old import *  # noqa: F403
from ._timing_old import (  # noqa: F401
    DEFAULT_GRID_POINTS,
    DENSE_CHECK_SAMPLES,
    MAX_ATTEMPTS,
    QUINTIC_FLOOR,
    TORQUE_TOLERANCE,
    UNBOUND_MARGIN,
    ConstAccelScaling,
    QuinticScaling,
    Trajectory,
    matched_quintic,
    max_limit_excess,
    peak_torques,
    quintic,
    sampled_torques,
    time_optimal,
)
