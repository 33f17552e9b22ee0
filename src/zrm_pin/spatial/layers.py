"""The layer heights of a module's links, and the layer balance that keeps its angular momentum on its axis.

A planar module's links move in parallel planes stacked along its motor axis: link i's CM is at the in-plane
point ``r_i = sum_k c_ik e(q_k)`` (the mechanism notes' table of CMs, :func:`cm_coefficients`) and at the height
``z_i`` along the axis. A point mass's angular momentum about the base point O, ``m (r, z) x (v, 0)``, has the
axial part ``m r x v`` the planar model keeps and the in-plane part ``m z (axis x v)`` it hides, so the links'
in-plane angular momentum is ``axis x d/dt sum_i m_i z_i r_i = axis x sum_k G_k d/dt e(q_k)`` with

    ``G_k = sum_i m_i z_i c_ik``  [kg m^2]  (:func:`layer_moments`).

It vanishes on every motion when the three ``G_k`` are zero: the **layer balance**, three linear conditions on
the heights, met by the least Euclidean change of the heights from a nominal stack (:func:`balance_layers`).
The conditions do not move when every height moves by one amount: ``sum_i m_i c_ik = 0`` is the static balance
of Eq. (10) (the CM at O), so the height origin is free and is put at the module's CM height
(:func:`centred`).

The nominal stack (:func:`nominal_heights`): link i on layer ``i - 5``, :data:`LAYER_SPACING` apart.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..model.parameters import Params

__all__ = ["LAYER_SPACING", "Carried", "balance_layers", "centred", "cm_coefficients", "layer_moments",
           "nominal_heights", "point_on_link9"]

#: The distance between two neighbouring layers of the nominal stack [m] (for a module of scale 1).
LAYER_SPACING = 0.01


def cm_coefficients(p: Params) -> NDArray[np.float64]:
    """Return ``c`` (9 x 3) [m]: link i's CM is ``sum_k c[i, k] e(q_k)`` in the module's plane (mechanism notes)."""
    l1, l2, l3, _, l5, _, _, _, _ = p.l
    lc = p.lc
    return np.array([
        [lc[0], 0.0, 0.0],            # 1: O + lc1 e1
        [0.0, lc[1], 0.0],            # 2: O + lc2 e2
        [0.0, 0.0, lc[2]],            # 3: O + lc3 e3
        [lc[3], l2, 0.0],             # 4: Q + lc4 e1
        [l1, -lc[4], 0.0],            # 5: P - lc5 e2
        [lc[5], 0.0, l3],             # 6: T + lc6 e1
        [l1, 0.0, lc[6]],             # 7: P + lc7 e3
        [l1, -lc[7], l3],             # 8: U - lc8 e2
        [l1, -l5, -lc[8]],            # 9: S - lc9 e3
    ])


def point_on_link9(p: Params, s: float) -> NDArray[np.float64]:
    """Return the coefficients (3,) [m] of the point of link 9 at ``s`` [m] from S towards E: ``S - s e3``."""
    return np.array([p.l[0], -p.l[4], -s])


def layer_moments(masses: ArrayLike, heights: ArrayLike, coefficients: ArrayLike) -> NDArray[np.float64]:
    """Return ``G_k = sum_i m_i z_i c_ik`` (3,) [kg m^2] of point masses at heights ``z_i`` [m]."""
    m = np.asarray(masses, dtype=float)
    z = np.asarray(heights, dtype=float)
    return np.asarray((m * z) @ np.asarray(coefficients, dtype=float), dtype=float)


def nominal_heights(scale: float = 1.0) -> NDArray[np.float64]:
    """Return the nominal stack (9,) [m]: link i on layer ``i - 5``, ``scale * LAYER_SPACING`` apart."""
    return scale * LAYER_SPACING * (np.arange(1, 10) - 5.0)


#: A point mass a module carries at a height that stays: (mass [kg], height [m], its CM coefficients (3,) [m]).
Carried = tuple[float, float, ArrayLike]


def balance_layers(p: Params, nominal: ArrayLike, extra: Sequence[Carried] = ()) -> NDArray[np.float64]:
    """Return the link heights nearest ``nominal`` (least Euclidean change) that make every ``G_k`` zero [m].

    Args:
        p: The module's links (counter-masses lumped).
        nominal: The nine heights to stay near [m].
        extra: Point masses the module also carries whose heights stay: ``(mass [kg], height [m], c (3,) [m])``.
    """
    c = cm_coefficients(p)
    A = (np.asarray(p.m)[:, None] * c).T  # G = A z (+ the extra masses' part)
    b = -sum((np.asarray(cc, dtype=float) * (mass * z) for mass, z, cc in extra), np.zeros(3))
    z0 = np.asarray(nominal, dtype=float)
    return z0 + np.linalg.lstsq(A, b - A @ z0, rcond=None)[0]


def centred(masses: ArrayLike, heights: ArrayLike) -> float:
    """Return the mass-weighted mean height [m] (subtract it to put the height origin at the CM)."""
    m = np.asarray(masses, dtype=float)
    return float(m @ np.asarray(heights, dtype=float) / m.sum())
