"""The design objectives (:func:`balance`, ``zrm design --objective``): ways to balance a design, and their cost.

Eq. (10) is linear in the links' first moments ``m_i lc_i`` and masses, ``B (m lc) = R m`` (read off
:func:`~zrm_pin.model.design.conditions.balance_system`), and ``h11 + h22 + h33 = sum_i (I_i + m_i lc_i^2) +
c . m``. Two ways to build a balanced arm, each with its optimisations:

* **Moved CMs** (the paper): each link keeps its mass and inertia about its CM and its own mass is placed so
  that its CM is where Eq. (10) wants it (a shaped link, a counterweight arm that is part of the link's mass).
  ``min-norm``: ``min sum m_i lc_i^2`` (:func:`solve_balance`). With the masses fixed that is also the least
  ``sum h_ii``, so ``least-inertia`` gives the same design; no mass is added.
* **Counter-masses**: the links are built (uniform bars by default) and point masses ``dm_i >= 0`` at
  ``s_i``, ``|s_i| <= l_i`` (:func:`counter_mass_reach`), are added on the links allowed; lumped into their
  links (parallel axis) they give again a :class:`Params`. With ``n_i = dm_i s_i`` Eq. (10) is linear in
  ``(n, dm)``: ``least-mass`` (``min sum dm_i``) is a linear program, ``least-inertia`` (``min`` added
  ``sum h_ii = sum dm_i (s_i^2 + c_i) = sum n_i^2 / dm_i + c_i dm_i``, within a mass budget) and ``min-norm``
  (``min sum dm_i^2``) are convex.

The penalty (:class:`Penalty`, :func:`balancing_penalty`) is measured against one unbalanced baseline for every
objective, :func:`uniform_links` (:data:`BASELINE`): the same links as uniform bars, CMs at mid-length.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from ..._checks import choice
from ...errors import ParamsError
from ..parameters import Params, a_params, lump
from ._common import _link_columns
from .conditions import balance_residual, condition_text, links_text, solve_balance, unmet_conditions
from .placement import counter_mass_design, mass_budget_value, reach_bounds

# -- design objectives: min-norm, least inertia, least mass -----------------------------------------------------

#: The design objectives of :func:`balance`, named as ``zrm design --objective`` takes them.
OBJECTIVES = ("min-norm", "least-inertia", "least-mass")

#: The links counter-masses are added to (:func:`balance`'s ``links``): uniform bars or the links as given.
LINKS = ("uniform", "given")

#: The unbalanced baseline every penalty is measured against, in words (:func:`uniform_links`).
BASELINE = ("the same links (l, m, I about the CM) as uniform bars: each CM at the middle of its link between its "
            "outer joints, no counter-mass")


def _extents(p: Params) -> list[tuple[float, float]]:
    """Return each link's outer joints as positions measured like its ``lc`` [m] (mechanism notes)."""
    l1, l2, l3, _, l5, _, _, _, l9 = p.l
    return [(0.0, l1), (0.0, l2), (0.0, l3), (0.0, l1), (-l2, l5), (0.0, l1), (0.0, l3), (0.0, l5), (-l3, l9)]


def uniform_links(p: Params) -> Params:
    """Return the unbalanced baseline (:data:`BASELINE`): ``p`` with every CM at the middle of its link.

    The middle is measured like ``lc`` between the link's outer joints: ``l_i / 2`` on links 1..3 (O to P, Q, T),
    4 and 6 (``l1 / 2``), 7 (``l3 / 2``), 8 (``l5 / 2``); ``(l5 - l2) / 2`` on link 5 (R to S) and
    ``(l9 - l3) / 2`` on link 9 (W to E). Lengths, masses, inertias about the CMs and ``g`` are kept.
    """
    a_params(p)
    return replace(p, lc=tuple(0.5 * (lo + hi) for lo, hi in _extents(p)))


@dataclass(frozen=True)
class Penalty:
    """The balancing penalty of a design, against the unbalanced baseline :func:`uniform_links` (:data:`BASELINE`).

    Attributes:
        added_mass: Mass added to the links [kg] (0 when only CMs move).
        inertia_sum: ``h11 + h22 + h33`` of the balanced design (Eq. A1) [kg m^2].
        baseline_inertia_sum: The same for the baseline [kg m^2].
        inertia_ratio: ``inertia_sum / baseline_inertia_sum`` [-].
    """

    added_mass: float
    inertia_sum: float
    baseline_inertia_sum: float
    inertia_ratio: float

    def as_dict(self) -> dict[str, float]:
        """Return the four figures by name (JSON-ready)."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}


def balancing_penalty(balanced: Params, p: Params) -> Penalty:
    """Return the penalty of a balanced design against the baseline of the design it came from.

    Args:
        balanced: The balanced links (counter-masses lumped in, if any).
        p: The design as given: its lengths, masses and inertias make the baseline :func:`uniform_links` ``(p)``.
    """
    from ..analytic import mass_matrix_diagonal

    a_params(balanced, "balanced")
    a_params(p)

    h = float(mass_matrix_diagonal(balanced).sum())
    h0 = float(mass_matrix_diagonal(uniform_links(p)).sum())
    return Penalty(math.fsum(balanced.m) - math.fsum(p.m), h, h0, h / h0)


@dataclass(frozen=True)
class Balanced:
    """A balanced design (Eq. (10) to rounding) chosen by an objective, and what it costs.

    Attributes:
        params: The balanced links (counter-masses lumped in by the parallel axis theorem): a parameter set.
        objective: One of :data:`OBJECTIVES`.
        statement: The optimisation solved, in one line.
        realisation: ``"moved CMs"`` (masses fixed, CMs placed: the paper) or ``"counter-masses"``.
        links: What counter-masses were added to (:data:`LINKS`), ``""`` for moved CMs.
        residual: Largest ``|A lc - r|`` of ``params`` [kg m].
        penalty: Against :func:`uniform_links` of the given design.
        counter_mass_links: The links allowed to carry a counter-mass (1..9); none for moved CMs.
        counter_masses: ``(link, position [m], mass [kg])`` of each counter-mass used (mass > 0), the position
            measured like the link's ``lc``.
        mass_budget: Most added mass allowed [kg] (least-inertia with counter-masses), else None.
    """

    params: Params
    objective: str
    statement: str
    realisation: str
    links: str
    residual: float
    penalty: Penalty
    counter_mass_links: tuple[int, ...]
    counter_masses: tuple[tuple[int, float, float], ...]
    mass_budget: float | None

    def check(self, n: int = 1000, seed: int = 0) -> dict[str, float | int]:
        """Return Pinocchio's check of the design (:func:`~zrm_pin.model.robot.check_balance`, ``n`` configurations)."""
        from ..robot import check_balance, load_robot

        return check_balance(load_robot(self.params), n, seed)

    def as_dict(self) -> dict[str, Any]:
        """Return the design JSON-ready: every attribute, ``penalty`` as its dict, ``params`` as a dict."""
        return {"objective": self.objective, "statement": self.statement, "realisation": self.realisation,
                "links": self.links, "residual": self.residual, "penalty": self.penalty.as_dict(),
                "counter_mass_links": list(self.counter_mass_links),
                "counter_masses": [{"link": j, "position": s, "mass": dm} for j, s, dm in self.counter_masses],
                "mass_budget": self.mass_budget, "baseline": BASELINE, "params": self.params.as_dict()}


def _statement(objective: str, cols: list[int], budget: float | None) -> str:
    """Return the optimisation an objective solves, in one line."""
    if not cols:
        if objective == "min-norm":
            return ("min sum_i m_i lc_i^2 over the nine lc subject to A lc = r (Eq. 10), masses and inertias fixed: "
                    "the paper's weighted minimum norm, w_i = m_i")
        return ("min h11 + h22 + h33 = sum_i (I_i + m_i lc_i^2) + c.m over the nine lc subject to Eq. (10), masses "
                "and inertias fixed: the same problem as min-norm's, so the same design")
    where = (f"over one point mass dm_i >= 0 at s_i within reach on each of {links_text([j + 1 for j in cols], 'and')}"
             " subject to Eq. (10)")
    if objective == "least-mass":
        return (f"min sum_i dm_i {where}: a linear program in (dm_i, n_i = dm_i s_i), solved exactly (HiGHS); "
                "of its designs of least mass, the one of least added h11 + h22 + h33")
    if objective == "least-inertia":
        return (f"min added h11 + h22 + h33 = sum_i dm_i (s_i^2 + c_i) {where} and sum_i dm_i <= {budget:.4g} kg: "
                "convex in (dm_i, n_i = dm_i s_i), solved by linear programmes of its tangent planes (cutting planes, "
                "HiGHS) refined by SLSQP")
    return f"min sum_i dm_i^2 {where}: the least-squares counter-masses (convex in (dm_i, n_i = dm_i s_i))"


def balance(p: Params, objective: str = "min-norm", counter_mass_links: Iterable[int] | None = (),
            mass_budget: float | None = None, links: str = "uniform") -> Balanced:
    """Balance a design (Eq. (10) to rounding) by an objective; see :data:`OBJECTIVES` and the module docstring.

    **Moved CMs** (``counter_mass_links`` empty, the paper): the masses and inertias stay, the nine ``lc`` are
    chosen (the link's own mass placed where its CM must be). ``"min-norm"`` is :func:`solve_balance` ``(p)``:
    ``min sum m_i lc_i^2``. ``"least-inertia"`` minimises ``h11 + h22 + h33 = sum (I_i + m_i lc_i^2) + c.m``,
    which with fixed masses is the same problem: the same design. ``"least-mass"`` needs counter-masses.

    **Counter-masses** (``counter_mass_links`` given): the links as built (``links="uniform"``: the baseline
    :func:`uniform_links`; ``"given"``: ``p``'s own ``lc``) keep their mass distribution and get one point mass
    ``dm_i >= 0`` at ``s_i`` within :func:`counter_mass_reach` on each allowed link (two on one link are never
    better: one at their common CM has the same mass and first moment and less inertia). With the added first
    moments ``n_i = dm_i s_i`` as unknowns, Eq. (10) is linear in ``(n, dm)`` and the reach is
    ``lo_i dm_i <= n_i <= hi_i dm_i``. Objectives:

    * ``"least-mass"``: ``min sum dm_i``, a linear program (HiGHS); its optimum is often not unique (a face of
      designs of the same mass), so of those the one of least added ``sum h_ii`` is taken (least-inertia with
      the added mass held at the least);
    * ``"least-inertia"``: ``min sum (n_i^2 / dm_i + c_i dm_i)`` (the added ``sum h_ii``: ``dm_i (s_i^2 + c_i)``),
      convex, with ``sum dm_i <= mass_budget`` (default :data:`BUDGET_FACTOR` = 2 times the least added mass,
      least-mass's: without a bound, ever heavier masses ever nearer O would drive it towards its infimum,
      reached only with infinite mass);
    * ``"min-norm"``: ``min sum dm_i^2``, the least-squares counter-masses.

    Least inertia (and least-mass's tie-break) is solved by linear programmes of the perspective's tangent planes
    (cutting planes) refined by SLSQP, min-norm by SLSQP from the least-mass solution, with exact gradients
    (:mod:`~zrm_pin.model.design.placement`); every solution is then polished with its positions fixed (the
    residual is affine in the masses) so that Eq. (10) holds to rounding (:data:`BALANCE_RTOL`).

    Args:
        p: The design (lengths, masses, inertias; ``lc`` only with ``links="given"``).
        objective: One of :data:`OBJECTIVES`.
        counter_mass_links: The links (1..9) that may carry a counter-mass; none (or None): moved CMs.
        mass_budget: Most added mass for least-inertia with counter-masses [kg] (default twice the least).
        links: What counter-masses are added to, :data:`LINKS` (unused when CMs move).

    Returns:
        The balanced design (:class:`Balanced`) with its penalty against :func:`uniform_links` ``(p)``.

    Raises:
        ChoiceError: An unknown objective or ``links``.
        ParamsError: Bad links or budget; least-mass without counter-mass links; no solution (the message names
            the conditions of Eq. (10) left unmet and the links to allow, or the least mass the budget needs).
    """
    a_params(p)
    objective = choice(objective, "objective", OBJECTIVES)
    links = choice(links, "links", LINKS)
    cols = [] if counter_mass_links is None else _link_columns(counter_mass_links, "counter_mass_links")
    if not cols:
        if objective == "least-mass":
            raise ParamsError("counter_mass_links", counter_mass_links, "least-mass adds counter-masses (moved CMs "
                              "add no mass): name the links that may carry them, e.g. counter_mass_links = "
                              "(1, 2, 3, 5, 9)")
        if mass_budget is not None:
            raise ParamsError("mass_budget", mass_budget, "mass_budget bounds counter-masses; moved CMs add no mass: "
                              "name counter_mass_links or leave the budget out")
        solved = solve_balance(p)
        return Balanced(solved, objective, _statement(objective, cols, None), "moved CMs", "",
                        float(np.abs(balance_residual(solved)).max()), balancing_penalty(solved, p), (), (), None)
    budget = None
    if objective == "least-inertia":
        budget = None if mass_budget is None else mass_budget_value(mass_budget)
    elif mass_budget is not None:
        raise ParamsError("mass_budget", mass_budget, f"mass_budget bounds least-inertia only; {objective} chooses "
                          "the masses itself: leave the budget out")
    base = uniform_links(p) if links == "uniform" else p
    s, dm, budget, _ = counter_mass_design(p, base, objective, cols, budget)
    used = [(j + 1, float(sj), float(mj)) for j, sj, mj in zip(cols, s, dm, strict=True) if mj > 0]
    solved = lump(base, [(j, sj, mj, 0.0) for j, sj, mj in used])
    left = unmet_conditions(solved)
    if left:
        raise ParamsError("counter_mass_links", [j + 1 for j in cols], f"{objective}: {condition_text(left)} could "
                          "not be met to rounding by the counter-masses found (ill-conditioned); check the values "
                          "and their units (SI), or allow other links")
    return Balanced(solved, objective, _statement(objective, cols, budget), "counter-masses", links,
                    float(np.abs(balance_residual(solved)).max()), balancing_penalty(solved, p),
                    tuple(j + 1 for j in cols), tuple(used), budget)


def place_counter_masses(base: Params, objective: str, counter_mass_links: Iterable[int],
                         mass_budget: float | None = None,
                         reach: Sequence[tuple[float, float]] | None = None) -> tuple[
                             tuple[tuple[int, float, float], ...], float, float | None, str]:
    """Place one counter-mass on each allowed link of ``base`` (position and mass) so that Eq. (10) holds, best by
    ``objective``: the counter-mass design of :func:`balance`, on links as they are (a loaded arm's too).

    Args:
        base: The links the counter-masses are added to (a payload lumped in, if any).
        objective: One of :data:`OBJECTIVES` (the module docstring says what each solves).
        counter_mass_links: The links (1..9) that may carry one, each once.
        mass_budget: Most added mass [kg], least-inertia only (default :data:`BUDGET_FACTOR` x the least).
        reach: Per allowed link (in the sorted order of the links), the interval ``(lo, hi)`` [m] its counter-mass
            may sit in, measured like ``lc``; ``lo == hi`` fixes the place. Default :func:`counter_mass_reach`.

    Returns:
        ``(counter_masses, least_mass, budget, statement)``: ``(link, position [m], mass [kg])`` of each
        counter-mass used (mass > 0); the least added mass [kg], the linear program's optimum; the budget used
        (least-inertia); the optimisation solved, in one line.

    Raises:
        ParamsError: As :func:`balance`, and a reach that is not one ``(lo, hi)`` [m] with ``lo <= hi`` per link.
    """
    a_params(base, "base")
    objective = choice(objective, "objective", OBJECTIVES)
    cols = _link_columns(counter_mass_links, "counter_mass_links")
    if not cols:
        raise ParamsError("counter_mass_links", counter_mass_links, "counter_mass_links names no link; give the "
                          "links that may carry a counter-mass (1..9)")
    budget = None if mass_budget is None else mass_budget_value(mass_budget)
    if budget is not None and objective != "least-inertia":
        raise ParamsError("mass_budget", mass_budget, f"mass_budget bounds least-inertia only; {objective} chooses "
                          "the masses itself: leave the budget out")
    bounds = None if reach is None else reach_bounds(base, reach, cols)
    s, dm, budget, least = counter_mass_design(base, base, objective, cols, budget, bounds)
    used = tuple((j + 1, float(sj), float(mj)) for j, sj, mj in zip(cols, s, dm, strict=True) if mj > 0)
    statement = _statement(objective, cols, budget)
    if bounds is not None:
        statement = statement.replace("within reach", "within the bounds given")
    return used, least, budget, statement
