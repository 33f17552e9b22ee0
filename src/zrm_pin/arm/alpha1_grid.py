"""The point-independent terms of the self-motion closed form (Eq. 17) at alpha1 values.

An arm computes them (:meth:`~zrm_pin.arm.Arm.alpha1_terms`) and keeps them on evenly spaced grids
(:meth:`~zrm_pin.arm.Arm.alpha1_grid`); the self-motion curves (:mod:`zrm_pin.planning.selfmotion`) are
evaluated on them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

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
