"""Which designs of a sweep need their converged workspace area: those that can reach a front, or decide where
design 0 lies against one.

The converged area (:attr:`zrm_pin.planning.workspace.Workspace.area`, about 0.2 s a design at the default mesh)
was two thirds of a design's time. It depends on the masses too, not only on the lengths and the limits: the
plane's normal ``lambda = [1, h22/h11, h33/h11]`` sets how ``q1`` turns with the relative angles (Eq. 18), so
no two designs of a space share it. A sweep therefore bounds every design's area first, cheaply, and converges
it only where the bounds leave a front or design 0's place undecided. Each design's area has a *level*:

* ``"bounds"``: the raster's bounds (:func:`zrm_pin.sweep.evaluate.area_bounds`), about 15 ms;
* ``"coarse"``: the converged area at twice the space's mesh step, with its error as its bound (about 80 ms;
  under the area's ``O(h^2)`` convergence the finer area lies within a quarter of that error);
* ``"converged"``: the area the sweep without the shortcut gives, bit for bit.

:func:`refinements` says, from the rows, which designs move up: a feasible design whose area is not converged
goes to ``"converged"`` when no design is sure to beat it on area, added inertia and duration together (a design
beaten so is on no front and among no best designs), and a step up when its bounds hold design 0's converged
area while its added inertia or its duration is no larger than design 0's (whether it dominates design 0 is then
open). The sweep repeats until nothing moves; then the fronts, the best designs and design 0's place are those
of the sweep that converges every area, as are every figure of the designs on them (the table's other rows keep
their bounded or coarse areas, ``area_mesh`` saying which). That holds as long as every converged area lies in
each of its design's earlier bounds, which the sweep checks on every design it converges
(:func:`within`): one that does not makes it converge every area.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .pareto import pareto_front

__all__ = ["LEVELS", "bounds", "refinements", "within"]

#: The levels of a row's area, coarsest first (the ``area`` argument of :func:`zrm_pin.sweep.evaluate.evaluate`).
LEVELS = ("bounds", "coarse", "converged")


def bounds(row: dict[str, Any], level: str) -> tuple[float, float]:
    """Return the bounds of a row's area at its level [m^2]: the area itself once converged, else
    ``area -+ area_error`` (NaN, NaN when it has none)."""
    area, error = float(row["area"]), float(row["area_error"])
    if not math.isfinite(area):
        return math.nan, math.nan
    if level == "converged":
        return area, area
    return area - error, area + error


def within(area: float, earlier: Sequence[tuple[float, float]]) -> bool:
    """Return whether a converged area [m^2] lies in each of its design's earlier bounds (inclusive)."""
    return all(low <= area <= high for low, high in earlier)


def refinements(rows: Sequence[dict[str, Any]], levels: Sequence[str], coarse: bool = True
                ) -> dict[int, str]:
    """Return the designs whose area must move up, each with its next level (see the module docstring).

    Args:
        rows: The sweep's rows, in the designs' order (design 0 first).
        levels: Each row's level (:data:`LEVELS`).
        coarse: Whether the coarse level exists (twice the space's mesh within the largest mesh step); without it a
            design goes straight to ``"converged"``.

    Returns:
        index -> the level it goes to, ascending indices; empty when nothing is open.
    """
    n = len(rows)
    if n == 0:
        return {}
    feasible = np.array([bool(r["feasible"]) for r in rows])
    lo_hi = np.array([bounds(r, lv) for r, lv in zip(rows, levels, strict=True)]).reshape(n, 2)
    low, high = lo_hi[:, 0], lo_hi[:, 1]
    inertia = np.array([float(r["added_inertia"]) for r in rows])
    duration = np.array([float(r["duration"]) for r in rows])
    exact = np.array([lv == "converged" for lv in levels])
    ok = feasible & np.isfinite(low) & np.isfinite(inertia) & np.isfinite(duration)
    open_ = ok & ~exact
    if not open_.any():
        return {}
    front = _maybe_undominated(low, high, inertia, duration, ok) & open_
    undecided = np.zeros(n, dtype=bool)
    if ok[0] and exact[0]:
        a0 = low[0]
        undecided = open_ & (low <= a0) & (a0 <= high) & ((inertia <= inertia[0]) | (duration <= duration[0]))
        undecided[0] = False
    out: dict[int, str] = {}
    for i in (int(k) for k in np.flatnonzero(front | undecided)):
        out[i] = "converged" if front[i] or not coarse else LEVELS[LEVELS.index(levels[i]) + 1]
    return out


def _maybe_undominated(low: NDArray[np.float64], high: NDArray[np.float64], inertia: NDArray[np.float64],
                       duration: NDArray[np.float64], ok: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Return which designs no design is sure to beat: none whose lower area bound is above their upper one with
    no more added inertia and no longer duration.

    Only the designs that nothing beats on (lower bound, added inertia, duration) need be tried as the beaters
    (any beater is beaten, or matched, by one of them), so the work is the designs times that front.
    """
    costs = np.column_stack([-low, inertia, duration])
    costs[~ok] = np.nan
    beaters = pareto_front(costs)
    out = ok.copy()
    for k in range(0, len(low), 4096):  # in blocks: designs x beaters booleans
        sl = slice(k, k + 4096)
        beaten = ((low[beaters][None, :] > high[sl, None]) & (inertia[beaters][None, :] <= inertia[sl, None])
                  & (duration[beaters][None, :] <= duration[sl, None]))
        out[sl] &= ~beaten.any(axis=1)
    return out
