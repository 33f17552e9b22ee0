"""What the balancing conditions and the design objectives share: Eq. (10)'s rounding tolerance, a list of links."""

from __future__ import annotations

import itertools
from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from ..._checks import shown
from ...errors import ParamsError

#: Largest ``|A lc - r|`` of a solution, relative to the size of the system's terms.
BALANCE_RTOL = 1e-9


def _tolerance(A: NDArray[np.float64], r: NDArray[np.float64], x: NDArray[np.float64]) -> float:
    """Return the largest ``|A x - r|`` [kg m] that is rounding for a system of this size."""
    scale = max(float(np.abs(r).max()), float(np.abs(A).max() * np.abs(x).max()), 1e-300)
    return BALANCE_RTOL * scale


def _link_columns(links: object, name: str) -> list[int]:
    """Return the sorted 0-based columns of link numbers 1..9 given once each (``name`` is what messages call them).

    An empty list is returned as such (the caller decides what none means).
    """
    if isinstance(links, (str, bytes)) or not isinstance(links, Iterable):
        raise ParamsError(name, links, f"{name} = {shown(links)} is not a list of links; give link numbers "
                          "1..9, e.g. [1, 5, 9]")
    items = list(itertools.islice(links, 10))
    cols: list[int] = []
    for j in items:
        if isinstance(j, (bool, np.bool_)) or not isinstance(j, (int, np.integer)) or not 1 <= j <= 9:
            raise ParamsError(name, links, f"{name} holds {shown(j)}, not a link number; give links 1..9")
        if int(j) - 1 in cols:
            raise ParamsError(name, links, f"{name} names link {int(j)} twice; give each link once")
        cols.append(int(j) - 1)
    return sorted(cols)
