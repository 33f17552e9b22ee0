"""Balancing design: the linear system of Eq. (10) and its weighted solution.

Choosing the nine CM distances ``lc`` so that the six conditions
``g1 = g2 = g3 = 0`` (static balance: the system CM stays at the motor axis O)
and ``h12 = h13 = h23 = 0`` (a constant, diagonal mass matrix) hold is the
linear system ``A lc = r`` of Eq. (10), 6 equations in 9 unknowns. It is built
here from the masses and lengths of any parameter set, never typed in.

The paper solves it "by a weighted minimum-norm method" without giving the
weights. :func:`solve_balance` minimises ``sum_i w_i (lc_i - near_i)^2``
subject to ``A lc = r``. Defaults:

* from scratch (``near=None``): ``w_i = m_i``, so the added CM inertia
  ``sum m_i lc_i^2`` is the least possible (it enters every ``h_ii``);
* near a given design (``near=lc0``): ``w_i = 1``, the Euclidean distance,
  because every printed value of Table I carries the same rounding error
  (half a unit in the fourth decimal).

"Table I made exact" is ``solve_balance(TABLE_I, near=TABLE_I.lc)``.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParamsError
from .parameters import Params


def balance_system(p: Params) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(A, r)`` of Eq. (10): ``A lc = r`` [A in kg or kg m/m, r in kg m].

    Rows: g1, g2, g3, h12 / l1, h13 / l1, h23 / l5 (each set to zero).
    """
    l1, l2, l3, _, l5, _, _, _, _ = p.l
    m1, m2, m3, m4, m5, m6, m7, m8, m9 = p.m
    A = np.zeros((6, 9))
    r = np.zeros(6)
    A[0, [0, 3, 5]] = [m1, m4, m6]
    r[0] = -(m5 + m7 + m8 + m9) * l1
    A[1, [1, 4, 7]] = [m2, -m5, -m8]
    r[1] = m9 * l5 - m4 * l2
    A[2, [2, 6, 8]] = [m3, m7, -m9]
    r[2] = -(m8 + m6) * l3
    A[3, [3, 4, 7]] = [m4 * l2 / l1, -m5, -m8]
    r[3] = m9 * l5
    A[4, [5, 6, 8]] = [m6 * l3 / l1, m7, -m9]
    r[4] = -m8 * l3
    A[5, [7, 8]] = [-m8 * l3 / l5, m9]
    return A, r


def balance_residual(p: Params) -> NDArray[np.float64]:
    """Return ``A lc - r`` of Eq. (10) for the parameter set's own ``lc`` [kg m]."""
    A, r = balance_system(p)
    return A @ np.asarray(p.lc) - r


def solve_balance(p: Params, weights: ArrayLike | None = None, near: ArrayLike | None = None) -> Params:
    """Solve Eq. (10) for the nine ``lc`` by weighted least change.

    Args:
        p: Parameter set (its ``l``, ``m`` are used; ``I`` and ``g`` are kept).
        weights: Nine positive weights ``w_i``. Default: the masses ``m_i``
            when ``near`` is None, else ones (see the module docstring).
        near: Nine CM distances [m] to stay nearest to. Default: zeros
            (the weighted minimum-norm solution).

    Returns:
        A new :class:`Params` whose ``lc`` satisfies Eq. (10) to rounding.

    Raises:
        ParamsError: Weights or ``near`` are not nine finite values (weights > 0).
            Or Eq. (10) cannot be solved to rounding (an ill-conditioned system).
    """
    A, r = balance_system(p)
    if weights is None:
        w = np.asarray(p.m, dtype=float) if near is None else np.ones(9)
    else:
        w = np.asarray(weights, dtype=float).reshape(-1)
        if w.shape != (9,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise ParamsError("weights", weights, "weights must be nine finite positive numbers")
    x0 = np.zeros(9) if near is None else np.asarray(near, dtype=float).reshape(-1)
    if x0.shape != (9,) or not np.all(np.isfinite(x0)):
        raise ParamsError("near", near, "near must be nine finite CM distances [m]")
    winv = 1.0 / w
    # x = x0 + W^-1 A^T (A W^-1 A^T)^-1 (r - A x0)
    with np.errstate(all="ignore"):
        try:
            y = np.linalg.solve((A * winv) @ A.T, r - A @ x0)
        except np.linalg.LinAlgError:
            y = np.full(len(r), np.nan)
        x = x0 + winv * (A.T @ y)
        gap = np.abs(A @ x - r).max()
        scale = max(float(np.abs(r).max()), float(np.abs(A).max() * np.abs(x).max()), 1e-300)
    if not (np.all(np.isfinite(x)) and gap <= 1e-9 * scale):
        raise ParamsError("lc", tuple(x.tolist()), "Eq. (10) cannot be solved to rounding for these lengths, masses "
                          "and weights (the system is ill-conditioned); check the values and their units (SI)")
    return replace(p, lc=tuple(float(v) for v in x))
