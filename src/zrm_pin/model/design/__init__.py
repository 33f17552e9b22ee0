"""Balancing design: the six conditions that balance the arm (Eq. 10) and the ways to meet them.

* :mod:`~zrm_pin.model.design.conditions`: the linear system ``A lc = r`` of Eq. (10), its residual, the conditions
  a design leaves unmet, and :func:`solve_balance`, the weighted least-change ``lc`` that meets them;
* :mod:`~zrm_pin.model.design.objectives`: the design objectives (:func:`balance`: moved CMs or counter-masses,
  least mass, least inertia, minimum norm; :func:`place_counter_masses` on links as they are, a loaded arm's) and
  the balancing penalty against uniform links;
* :mod:`~zrm_pin.model.design.placement`: the counter-mass solver (positions and masses both chosen: an exact
  linear programme for least mass, convex programmes for least inertia and minimum norm) and the reach.

Every name is importable from here, as ``zrm_pin.model.design.solve_balance``.
"""

from __future__ import annotations

from ._common import BALANCE_RTOL
from .conditions import (
    CONDITIONS,
    balance_residual,
    balance_system,
    condition_text,
    links_text,
    solve_balance,
    unmet_conditions,
)
from .objectives import (
    BASELINE,
    LINKS,
    OBJECTIVES,
    Balanced,
    Penalty,
    balance,
    balancing_penalty,
    place_counter_masses,
    uniform_links,
)
from .placement import BUDGET_FACTOR, MAX_BUDGET, counter_mass_reach, within_reach

__all__ = [
    "BALANCE_RTOL",
    "BASELINE",
    "BUDGET_FACTOR",
    "Balanced",
    "CONDITIONS",
    "LINKS",
    "MAX_BUDGET",
    "OBJECTIVES",
    "Penalty",
    "balance",
    "balance_residual",
    "balance_system",
    "balancing_penalty",
    "condition_text",
    "counter_mass_reach",
    "links_text",
    "place_counter_masses",
    "solve_balance",
    "uniform_links",
    "unmet_conditions",
    "within_reach",
]
