"""The balancing conditions of Eq. (10): their linear system and its weighted least-change solution.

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

"Table I made exact" is ``solve_balance(TABLE_I, near=TABLE_I.lc)``. With ``movable`` only some links'
``lc`` change (the others stay at ``near``); when those cannot meet every condition, the error names the
conditions left unmet (:data:`CONDITIONS`) and the links to let move as well.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..._checks import choice, count, params_error, shown, state
from ...errors import ParamsError
from ..parameters import Params, a_params
from ._common import _link_columns, _tolerance

#: The six conditions of Eq. (10), in the rows of :func:`balance_system`: (name, what it holds).
CONDITIONS = (
    ("g1", "static balance: the CM's q1 term"),
    ("g2", "static balance: the CM's q2 term"),
    ("g3", "static balance: the CM's q3 term"),
    ("h12", "a diagonal H: h12 = 0"),
    ("h13", "a diagonal H: h13 = 0"),
    ("h23", "a diagonal H: h23 = 0"),
)


def balance_system(p: Params) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(A, r)`` of Eq. (10): ``A lc = r`` [A in kg or kg m/m, r in kg m].

    Rows: g1, g2, g3, h12 / l1, h13 / l1, h23 / l5 (each set to zero).

    Raises:
        ParamsError: ``p`` is not a :class:`~zrm_pin.model.parameters.Params` (so for every function here taking
            one).
    """
    a_params(p)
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


def unmet_conditions(p: Params) -> list[int]:
    """Return the rows of Eq. (10) (indices into :data:`CONDITIONS`) that ``p`` does not meet to rounding."""
    A, r = balance_system(p)
    x = np.asarray(p.lc, dtype=float)
    gaps = np.abs(A @ x - r)
    return [k for k in range(len(r)) if not gaps[k] <= _tolerance(A, r, x)]


def condition_text(rows: Iterable[int]) -> str:
    """Return conditions of Eq. (10) for a message: ``"condition h23 (a diagonal H: h23 = 0)"`` for one,
    ``"conditions g3, h23"`` for several.

    Args:
        rows: Row indices into :data:`CONDITIONS` (0..5).
    """
    rows = _indices(rows, "rows", 0, len(CONDITIONS) - 1, "condition rows")
    if not rows:
        return "no condition of Eq. (10)"
    if len(rows) == 1:
        name, meaning = CONDITIONS[rows[0]]
        return f"condition {name} of Eq. (10) ({meaning})"
    return f"conditions {', '.join(CONDITIONS[k][0] for k in rows)} of Eq. (10)"


def links_text(links: Iterable[int], joint: str = "or") -> str:
    """Return link numbers (1-based) for a message: ``"link 9"``, ``"links 8 or 9"``, ``"links 1, 2 and 3"``."""
    joint = choice(joint, "joint", ("or", "and"))
    items = [str(j) for j in _indices(links, "links", 1, 9, "link numbers")]
    if not items:
        return "no link"
    if len(items) == 1:
        return f"link {items[0]}"
    return f"links {', '.join(items[:-1])} {joint} {items[-1]}"


def _indices(values: object, name: str, low: int, high: int, what: str) -> list[int]:
    """Return a list of integers from ``low`` to ``high`` (at most 10 read), or raise naming ``name``."""
    if isinstance(values, (str, bytes, dict)) or not isinstance(values, Iterable):
        raise ParamsError(name, values, f"{name} = {shown(values)} is not a list; give {what} {low}..{high}")
    items = list(itertools.islice(values, 10))
    return [count(v, name, low, params_error(name, values), high, what) for v in items]


def _movable(movable: Iterable[int] | None) -> list[int]:
    """Return the 0-based columns of the links that may move (1-based link numbers, each once)."""
    if movable is None:
        return list(range(9))
    cols = _link_columns(movable, "movable")
    if not cols:
        raise ParamsError("movable", movable, "movable names no link; give the links whose CM may move (1..9)")
    return cols


def solve_balance(p: Params, weights: ArrayLike | None = None, near: ArrayLike | None = None,
                  movable: Iterable[int] | None = None) -> Params:
    """Solve Eq. (10) for the nine ``lc`` by weighted least change.

    Args:
        p: Parameter set (its ``l``, ``m`` are used; ``I`` and ``g`` are kept).
        weights: Nine positive weights ``w_i``. Default: the masses ``m_i``
            when ``near`` is None, else ones (see the module docstring).
        near: Nine CM distances [m] to stay nearest to. Default: zeros
            (the weighted minimum-norm solution).
        movable: The links (numbers 1..9) whose ``lc`` may change; the others keep
            their value of ``near`` (or 0 m). Default: all nine.

    Returns:
        A new :class:`Params` whose ``lc`` satisfies Eq. (10) to rounding.

    Raises:
        ParamsError: Weights or ``near`` are not nine finite values (weights > 0), ``movable`` is not a list of
            distinct link numbers. Or Eq. (10) cannot be solved to rounding: with ``movable``, the message names
            the conditions the links allowed to move cannot meet and the links to allow; with all nine, the
            system is ill-conditioned.
    """
    A, r = balance_system(p)
    if weights is None:
        w = np.asarray(p.m, dtype=float) if near is None else np.ones(9)
    else:
        w = state(weights, "weights", "-", size=9, bound=None, what="link")
        if np.any(w <= 0):
            j = int(np.argmax(w <= 0))
            raise ParamsError("weights", weights, f"weights[{j}] = {shown(w[j])} must be > 0; give nine positive "
                              "weights [-], one per link")
    x0 = np.zeros(9) if near is None else state(near, "near", "m", size=9, what="link")
    cols = _movable(movable)
    As, winv = np.ascontiguousarray(A[:, cols]), 1.0 / w[cols]
    b = r - A @ x0
    x = x0.copy()
    with np.errstate(all="ignore"):
        if len(cols) >= len(r) and np.linalg.matrix_rank(As) == len(r):
            # x = x0 + W^-1 A^T (A W^-1 A^T)^-1 (r - A x0)
            try:
                y = np.linalg.solve((As * winv) @ As.T, b)
            except np.linalg.LinAlgError:
                y = np.full(len(r), np.nan)
            x[cols] += winv * (As.T @ y)
        else:  # fewer links than conditions, or dependent columns: least squares, least weighted change
            sw = np.sqrt(winv)
            x[cols] += sw * np.linalg.lstsq(As * sw, b, rcond=None)[0]
        gaps = np.abs(A @ x - r)
        tol = _tolerance(A, r, x)
    if np.all(np.isfinite(x)) and gaps.max() <= tol:
        return replace(p, lc=tuple(float(v) for v in x))
    if len(cols) < 9 and np.all(np.isfinite(x)):
        unmet = [k for k in range(len(r)) if gaps[k] > tol]
        others = sorted({j + 1 for k in unmet for j in np.flatnonzero(A[k]) if j not in cols})
        moving = links_text([j + 1 for j in cols], "and")
        untouched = all(not np.any(A[k, cols]) for k in unmet)
        why = "untouched by them" if untouched else "not met by them together with the others"
        raise ParamsError("movable", [j + 1 for j in cols],
                          f"{condition_text(unmet)} cannot be met by moving the CMs of {moving} ({why}); "
                          f"also let {links_text(others)} move")
    raise ParamsError("lc", tuple(x.tolist()), "Eq. (10) cannot be solved to rounding for these lengths, masses "
                      "and weights (the system is ill-conditioned); check the values and their units (SI)")
