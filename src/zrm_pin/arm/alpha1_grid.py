"""The point-independent terms of the self-motion closed form (Eq. 17) at alpha1 values.

An arm computes them (:meth:`~zrm_pin.arm.Arm.alpha1_terms`) and keeps them on evenly spaced grids
(:meth:`~zrm_pin.arm.Arm.alpha1_grid`); the self-motion curves (:mod:`zrm_pin.planning.selfmotion`) are
evaluated on them.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..limits import TWO_PI, distance_to_multiple

if TYPE_CHECKING:
    from ..limits import Limits

__all__ = ["Alpha1Grid"]


class Alpha1Grid(NamedTuple):
    """The point-independent terms of the self-motion closed form (Eq. 17) at alpha1 values.

    For ``w = l1 exp(i a1) - l5``: ``cos a1``, ``sin a1``, ``arg w`` [rad], the alpha1 term
    ``2 l1 l5 cos a1`` of the numerator and the denominator ``2 l9 |w|`` of ``cos(alpha2 + arg w)``
    [m^2]; with the limits, also
    ``alpha1 mod 2 pi`` and the alpha1 part of :meth:`~zrm_pin.limits.Limits.slack_relative` [rad].
    """

    a1: NDArray[np.float64]
    ca: NDArray[np.float64]
    sa: NDArray[np.float64]
    argw: NDArray[np.float64]
    num: NDArray[np.float64]
    den: NDArray[np.float64]
    a1m: NDArray[np.float64] | None
    slack1: NDArray[np.float64] | None

    @classmethod
    def at(cls, lengths: tuple[float, float, float], a1: NDArray[np.float64],
           limits: Limits | None = None) -> Alpha1Grid:
        """Return the terms at checked alpha1 values ``a1`` [rad] for lengths ``(l1, l5, l9)`` [m] (with ``limits``,
        the limit terms too)."""
        l1, l5, l9 = lengths
        ca, sa = np.cos(a1), np.sin(a1)
        wx, wy = l1 * ca - l5, l1 * sa
        a1m = slack1 = None
        if limits is not None:
            a1m = np.mod(a1, TWO_PI)
            slack1 = np.minimum(np.minimum(a1m - limits.alpha1[0], limits.alpha1[1] - a1m),
                                distance_to_multiple(a1m, math.pi) - limits.margin)
        return cls(a1, ca, sa, np.arctan2(wy, wx), 2 * l1 * l5 * ca, 2 * l9 * np.hypot(wx, wy), a1m, slack1)
