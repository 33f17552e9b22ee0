"""Pareto fronts of a sweep: the designs no other design beats on two (or more) figures at once.

A design *dominates* another when it is at least as good on every objective and better on one; the *front*
is the set of designs no design dominates. Objectives are given as columns to minimise (a column to
maximise, the workspace area, is passed negated). :func:`pareto_front` sorts the designs by the first
objective and sweeps them (``O(n log n)`` for two objectives; for more, each design against the front found so far),
and skips designs with a NaN figure (an infeasible design is on no front). :func:`dominated_by` gives the
designs that dominate one design (where Table I lies against the front).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["dominated_by", "dominates", "pareto_front"]


def _costs(costs: ArrayLike) -> NDArray[np.float64]:
    c = np.asarray(costs, dtype=float)
    if c.ndim != 2 or c.shape[1] < 1:
        raise ValueError(f"costs have shape {c.shape}; give one row per design, one column per objective")
    return c


def dominates(a: ArrayLike, b: ArrayLike) -> bool:
    """Return whether costs ``a`` dominate ``b``: no worse on every objective and better on one (minimised)."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return bool(np.all(x <= y) and np.any(x < y))


def pareto_front(costs: ArrayLike) -> NDArray[np.int64]:
    """Return the indices of the non-dominated rows of ``costs`` (each column minimised), ascending.

    Rows with a NaN are left out (and dominate nothing). Equal rows are all on the front (none dominates the
    other).

    Args:
        costs: One row per design, one column per objective, (n, k).
    """
    c = _costs(costs)
    ok = np.flatnonzero(~np.any(np.isnan(c), axis=1))
    if ok.size == 0:
        return np.zeros(0, dtype=np.int64)
    sub = c[ok]
    if sub.shape[1] == 1:
        keep = sub[:, 0] == sub[:, 0].min()
        return np.sort(ok[keep]).astype(np.int64)
    if sub.shape[1] == 2:
        # sort by the first objective, ties by the second; a row is on the front when its second objective is
        # below every earlier row's (or equal to the best earlier row with an equal first objective)
        order = np.lexsort((sub[:, 1], sub[:, 0]))
        front: list[int] = []
        best = np.inf
        best_first = np.nan
        for i in order:
            f0, f1 = sub[i]
            if f1 < best or (f1 == best and f0 == best_first):
                front.append(int(i))
                if f1 < best:
                    best, best_first = f1, f0
        return np.sort(ok[front]).astype(np.int64)
    # in lexicographic order only an earlier row can dominate a row (a later one is worse on the first objective
    # where they differ), and a dominated earlier row's dominator comes earlier still: so each row is tried
    # against the front found so far alone (the rows times the front, not the rows squared)
    order = np.lexsort(sub.T[::-1])
    keep_idx: list[int] = []
    front_costs = np.empty((0, sub.shape[1]))
    for i in order:
        row = sub[i]
        if not np.any(np.all(front_costs <= row, axis=1) & np.any(front_costs < row, axis=1)):
            keep_idx.append(int(i))
            front_costs = np.vstack([front_costs, row])
    return np.sort(ok[keep_idx]).astype(np.int64)


def dominated_by(costs: ArrayLike, index: int) -> NDArray[np.int64]:
    """Return the indices of the rows that dominate row ``index`` (empty: it is on the front), ascending."""
    c = _costs(costs)
    row = c[index]
    if np.any(np.isnan(row)):
        return np.zeros(0, dtype=np.int64)
    ok = ~np.any(np.isnan(c), axis=1)
    mask = ok & np.all(c <= row, axis=1) & np.any(c < row, axis=1)
    return np.flatnonzero(mask).astype(np.int64)
