"""Both closed-loop laws on one plant and reference: plain computed torque against reaction-free feedback.

:func:`compare_controllers` runs :func:`~zrm_pin.simulation.simulate` twice with the same options, once under
each law of :data:`~zrm_pin.simulation.reaction_free.CONTROLS`
(:class:`~zrm_pin.simulation.reaction_free.ReactionFree` for the second).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..errors import SimulationError
from .simulator import Reference, simulate

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.robot import Robot
    from .result import SimulationResult

__all__ = ["ControllerComparison", "compare_controllers"]


@dataclass(frozen=True)
class ControllerComparison:
    """Plain computed torque and reaction-free feedback on the same plant and reference.

    Attributes:
        computed_torque: The run under plain computed torque.
        reaction_free: The run under reaction-free feedback.
    """

    computed_torque: SimulationResult
    reaction_free: SimulationResult

    def summary(self) -> dict[str, Any]:
        """Return per controller: ``peak_base_moment``, ``peak_momentum_moment`` [N m], ``max_tracking_error``
        [rad], ``max_tip_error`` (largest tip distance from the reference's tip) and ``goal_tip_error`` [m];
        and the reaction-free run's removed moment, peak and final [N m]."""
        out: dict[str, Any] = {}
        for name, run in (("computed_torque", self.computed_torque), ("reaction_free", self.reaction_free)):
            s = run.summary()
            keys = ("peak_base_moment", "peak_momentum_moment", "peak_gravity_moment", "max_tracking_error",
                    "max_tip_error", "goal_tip_error", "peak_removed_moment", "final_removed_moment")
            out[name] = {key: s[key] for key in keys}
        return out


def compare_controllers(robot: Robot | Arm, reference: Reference, **options: Any) -> ControllerComparison:
    """Simulate the same plant and reference under plain computed torque and under reaction-free feedback.

    Args:
        robot: The plant (as for :func:`~zrm_pin.simulation.simulate`).
        reference: The timed reference.
        **options: Any other arguments of :func:`~zrm_pin.simulation.simulate` but ``control`` (the same
            for both runs: ``controller``, ``initial_offset``, ``t_end``, ``gains``, ...).

    Raises:
        SimulationError: ``control`` given, or what :func:`~zrm_pin.simulation.simulate` raises.
    """
    if "control" in options:
        raise SimulationError("compare_controllers runs both laws; do not pass control")
    return ControllerComparison(simulate(robot, reference, control="computed-torque", **options),
                                simulate(robot, reference, control="reaction-free", **options))
