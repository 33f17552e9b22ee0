"""Closed-loop simulation (temporary: being split by idea)."""

from ._simulation_old import (  # noqa: F401
    BACKENDS,
    BAUMGARTE,
    MAX_STEPS,
    Gains,
    SimulationResult,
    closed_loop_acceleration,
    compiled_available,
    compiled_loop,
    simulate,
)
