"""What a payload and motors do to the balance of an arm, against the same arm without them.

:meth:`~zrm_pin.arm.Arm.balance_effects` measures it; :class:`BalanceEffects` holds the figures.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["BalanceEffects"]


@dataclass(frozen=True)
class BalanceEffects:
    """What a payload and motors do to the balance of an arm (:meth:`~zrm_pin.arm.Arm.balance_effects`).

    Attributes:
        configurations: Random configurations checked.
        cm_offset, ideal_cm_offset: Largest distance of the system CM from O, loaded and ideal [m].
        off_diagonal, ideal_off_diagonal: Largest coupling ``|h_ij|`` of H, loaded and ideal [kg m^2].
        gravity_torque: Largest gravity torque at g = 9.81 m/s^2, loaded [N m].
        lam, ideal_lam: Plane normal of the loaded arm and of the ideal arm [-].
        lam_change: Largest ``|lam - ideal_lam|`` [-]: how far the payload and motors move the plane.
        lam_variation: Largest ``|k(q) / k1(q) - lam|`` [-]: zero when the loaded arm has a reactionless plane.
        momentum_row: ``k`` of the loaded arm [kg m^2].
        h_diagonal: Diagonal of the loaded arm's mass matrix [kg m^2].
        mass: Total moving mass, payload included [kg].
    """

    configurations: int
    cm_offset: float
    ideal_cm_offset: float
    off_diagonal: float
    ideal_off_diagonal: float
    gravity_torque: float
    lam: NDArray[np.float64]
    ideal_lam: NDArray[np.float64]
    lam_change: float
    lam_variation: float
    momentum_row: NDArray[np.float64]
    h_diagonal: NDArray[np.float64]
    mass: float

    def summary(self) -> dict[str, object]:
        """Return the figures as plain numbers and lists (for JSON)."""
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in self.__dict__.items()}
