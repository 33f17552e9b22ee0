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

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..._checks import choice, shown
from ...errors import ParamsError
from ..parameters import Params, a_params, lump
from ._common import BALANCE_RTOL, _link_columns, _tolerance
from .conditions import balance_residual, balance_system, condition_text, links_text, solve_balance, unmet_conditions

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


def counter_mass_reach(p: Params) -> tuple[tuple[float, float], ...]:
    """Return where a counter-mass may sit on each link: nine ``(-l_i, l_i)`` [m], measured like ``lc``.

    On the link's line, no farther from the point its ``lc`` is measured from than the link's length ``l_i``,
    on either side: a link may be extended past its joints as a counterweight arm, as Table I's links 1, 2, 3, 6
    and 7 are (their ``lc < 0``). Every joint of a link is within its reach (W and E of link 9, R and S of 5).
    """
    a_params(p)
    return tuple((-length, length) for length in p.l)


def _moment_system(p: Params) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(B, R, c)``: Eq. (10) in first moments, ``B (m * lc) = R m``, and sum h_ii's mass coefficients.

    ``A = B diag(m)`` and ``r = R m`` (Eq. (10)'s rows are linear in the masses and first moments), so both are
    read off :func:`balance_system` column by column; ``c`` is read off Eq. (A1) the same way:
    ``sum h_ii = sum_i (I_i + m_i lc_i^2) + c . m`` (``c_i`` [m^2]: where link i's mass is carried by the
    parallelograms; 0 on links 1..3).
    """
    from ..analytic import mass_matrix_diagonal

    m = np.asarray(p.m, dtype=float)
    A, r = balance_system(p)
    bare = replace(p, lc=(0.0,) * 9)
    h0 = float(mass_matrix_diagonal(bare).sum())
    R = np.zeros((6, 9))
    c = np.zeros(9)
    for j in range(9):
        bigger = list(p.m)
        bigger[j] = 2.0 * m[j]
        pj = replace(bare, m=tuple(bigger))
        R[:, j] = (balance_system(pj)[1] - r) / m[j]
        c[j] = (float(mass_matrix_diagonal(pj).sum()) - h0) / m[j]
    return A / m, R, c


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
        return (f"min sum_i dm_i {where}: a linear program in (dm_i, n_i = dm_i s_i); of its designs of least "
                "mass, the one of least added h11 + h22 + h33")
    if objective == "least-inertia":
        return (f"min added h11 + h22 + h33 = sum_i dm_i (s_i^2 + c_i) {where} and sum_i dm_i <= {budget:.4g} kg: "
                "convex in (dm_i, n_i = dm_i s_i)")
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

    The convex programs are solved by SLSQP from the least-mass solution with exact gradients; every solution is
    then polished with its positions fixed (the residual is affine in the masses) so that Eq. (10) holds to
    rounding (:data:`BALANCE_RTOL`).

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
        budget = None if mass_budget is None else _budget(mass_budget)
    elif mass_budget is not None:
        raise ParamsError("mass_budget", mass_budget, f"mass_budget bounds least-inertia only; {objective} chooses "
                          "the masses itself: leave the budget out")
    base = uniform_links(p) if links == "uniform" else p
    s, dm, budget, _ = _counter_mass_design(p, base, objective, cols, budget)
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


def _budget(value: object) -> float:
    """Return a mass budget [kg] > 0, or raise."""
    from ..._checks import params_error, positive

    v = positive(value, "mass_budget", "kg", params_error("mass_budget", value))
    if v > MAX_BUDGET:
        raise ParamsError("mass_budget", value, f"mass_budget = {shown(value)} kg is more than {MAX_BUDGET:g} kg; "
                          "give a real mass [kg]")
    return v


#: Largest mass budget taken [kg].
MAX_BUDGET = 1e6

#: Least-inertia's default mass budget with counter-masses, in units of the least added mass (least-mass's).
BUDGET_FACTOR = 2.0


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
    budget = None if mass_budget is None else _budget(mass_budget)
    if budget is not None and objective != "least-inertia":
        raise ParamsError("mass_budget", mass_budget, f"mass_budget bounds least-inertia only; {objective} chooses "
                          "the masses itself: leave the budget out")
    bounds = None if reach is None else _reach(base, reach, cols)
    s, dm, budget, least = _counter_mass_design(base, base, objective, cols, budget, bounds)
    used = tuple((j + 1, float(sj), float(mj)) for j, sj, mj in zip(cols, s, dm, strict=True) if mj > 0)
    statement = _statement(objective, cols, budget)
    if bounds is not None:
        statement = statement.replace("within reach", "within the bounds given")
    return used, least, budget, statement


def _reach(p: Params, reach: Sequence[tuple[float, float]], cols: list[int]) -> NDArray[np.float64]:
    """Return the user's reach as a ``(k, 2)`` array [m], one ``(lo, hi)`` per allowed link, checked."""
    from ..._checks import params_error, real_number
    from ..parameters import MAX_MAGNITUDE

    if isinstance(reach, (str, bytes)) or not isinstance(reach, Iterable):
        raise ParamsError("reach", reach, f"reach = {shown(reach)} is not a list; give one (lo, hi) [m] per link")
    rows = list(itertools.islice(reach, 10))
    if len(rows) != len(cols):
        raise ParamsError("reach", reach, f"reach has {len(rows)} intervals for {len(cols)} links; give one "
                          "(lo, hi) [m] per link allowed")
    out = np.zeros((len(cols), 2))
    for k, (j, pair) in enumerate(zip(cols, rows, strict=True)):
        if isinstance(pair, (str, bytes)) or not isinstance(pair, Sequence) or len(pair) != 2:
            raise ParamsError("reach", pair, f"the reach of link {j + 1} = {shown(pair)} is not (lo, hi); give two "
                              "positions [m]")
        lo, hi = (real_number(v, f"the reach of link {j + 1}", params_error("reach", pair), "give (lo, hi) [m]",
                              f"is beyond {MAX_MAGNITUDE:g} m; give a place on the link", "give a finite value [m]")
                  for v in pair)
        if max(abs(lo), abs(hi)) > MAX_MAGNITUDE:
            raise ParamsError("reach", pair, f"the reach of link {j + 1} = ({shown(lo)}, {shown(hi)}) m is beyond "
                              f"{MAX_MAGNITUDE:g} m; give a place on the link")
        out[k] = within_reach(p, j + 1, lo, hi)
    return out


def within_reach(p: Params, link: int, lo: float, hi: float) -> tuple[float, float]:
    """Return ``(lo, hi)`` [m], a place or interval for a counter-mass on ``link``, if it lies within the link's
    reach (:func:`counter_mass_reach`, ``|s| <= l``) with ``lo <= hi``; else raise naming the fix."""
    if lo > hi:
        raise ParamsError("reach", (lo, hi), f"the reach of link {link}'s counter-mass runs from {shown(lo)} m to "
                          f"{shown(hi)} m; give lo <= hi [m]")
    low, high = counter_mass_reach(p)[link - 1]
    if lo < low or hi > high:
        where = f"at {shown(lo)} m" if lo == hi else f"from {shown(lo)} m to {shown(hi)} m"
        raise ParamsError("reach", (lo, hi), f"a counter-mass on link {link} {where} is beyond its reach |s| <= "
                          f"l{link} = {shown(high)} m from its joint; give positions from {shown(low)} to "
                          f"{shown(high)} m")
    return lo, hi


def _counter_mass_design(p: Params, base: Params, objective: str, cols: list[int], budget: float | None,
                         reach: NDArray[np.float64] | None = None) -> tuple[
                             NDArray[np.float64], NDArray[np.float64], float | None, float]:
    """Return the positions [m] and masses [kg] of the counter-masses on ``cols`` that balance ``base`` best,
    the mass budget used (least-inertia: ``budget``, or twice the least mass when None) and the least mass."""
    from scipy.optimize import linprog

    B, R, c = _moment_system(p)
    k = len(cols)
    res0 = balance_residual(base)
    E = np.hstack([B[:, cols], -R[:, cols]])  # Eq. (10)'s residual is res0 + E [n; dm]
    if reach is None:
        reach = np.array(counter_mass_reach(p))[cols]
    lo, hi = reach[:, 0], reach[:, 1]
    eye = np.eye(k)
    G = np.vstack([np.hstack([eye, -np.diag(hi)]), np.hstack([-eye, np.diag(lo)])])  # G x <= 0: within reach
    bounds = [(None, None)] * k + [(0.0, None)] * k
    lp = linprog(np.r_[np.zeros(k), np.ones(k)], A_ub=G, b_ub=np.zeros(2 * k), A_eq=E, b_eq=-res0, bounds=bounds,
                 method="highs")
    if lp.status != 0:
        raise _no_solution(p, E, res0, G, cols, bounds)
    x = np.asarray(lp.x, dtype=float)
    least = float(x[k:].sum())
    if objective == "least-inertia" and budget is None:
        budget = BUDGET_FACTOR * least
    if objective == "least-inertia" and budget is not None and least > budget * (1 + 1e-9):
        raise ParamsError("mass_budget", budget, f"least-inertia with mass_budget = {budget:.4g} kg has no "
                          f"solution: balancing with counter-masses on {links_text([j + 1 for j in cols], 'and')} "
                          f"takes at least {least:.4g} kg (least-mass); give mass_budget >= that")
    A, r = balance_system(base)
    tol = max(_tolerance(A, r, np.asarray(base.lc, dtype=float)), BALANCE_RTOL * float(np.abs(E).max() *
                                                                                     np.abs(x).max()))
    if objective == "least-mass":  # the LP's optimum is often a face: of its designs, the one of least inertia
        x = _convex_design("least-inertia", x, E, res0, G, c[cols], least, k, tol, exact=True)
    else:
        x = _convex_design(objective, x, E, res0, G, c[cols], budget, k, tol)
    n, dm = x[:k], np.maximum(x[k:], 0.0)
    return (*_polish(n, dm, lo, hi, B[:, cols], R[:, cols], res0, tol), budget, least)


def _convex_design(objective: str, x0: NDArray[np.float64], E: NDArray[np.float64], res0: NDArray[np.float64],
                   G: NDArray[np.float64], c: NDArray[np.float64], budget: float | None, k: int,
                   tol: float, exact: bool = False) -> NDArray[np.float64]:
    """Return the least-inertia or min-norm ``[n; dm]`` (SLSQP from the least-mass ``x0``, exact gradients), feasible
    to ``tol`` [kg m, kg] (the polish then meets Eq. (10) to rounding); ``exact``: the added mass is ``budget``."""
    from scipy.optimize import minimize

    eps = 1e-12  # n^2 / (dm + eps): smooth where a counter-mass vanishes; its error is below s^2 eps [kg m^2]

    if objective == "least-inertia":
        def f(x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
            n, dm = x[:k], x[k:]
            d = dm + eps
            return float(np.sum(n * n / d + c * dm)), np.r_[2 * n / d, c - (n / d) ** 2]
    else:
        def f(x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
            dm = x[k:]
            return float(np.sum(dm * dm)), np.r_[np.zeros(k), 2 * dm]

    # Eq. (10)'s rows are often dependent on the links allowed (SLSQP's subproblem is then singular and it stops
    # where it started): keep an orthonormal set of independent combinations of them
    U, sv, _ = np.linalg.svd(E, full_matrices=False)
    rank = int(np.sum(sv > 1e-12 * max(float(sv.max(initial=0.0)), 1e-300)))
    Er, rr = U[:, :rank].T @ E, U[:, :rank].T @ res0
    cons = [{"type": "eq", "fun": lambda x: Er @ x + rr, "jac": lambda x: Er},
            {"type": "ineq", "fun": lambda x: -(G @ x), "jac": lambda x: -G}]
    if budget is not None:
        row = np.r_[np.zeros(k), np.ones(k)]
        cons.append({"type": "eq" if exact else "ineq", "fun": lambda x: np.array([budget - row @ x]),
                     "jac": lambda x: -row[None, :]})
    bounds = [(None, None)] * k + [(0.0, None)] * k
    x = x0
    for ftol in (1e-15, 1e-12):  # SLSQP stops at the precision limit ("positive directional derivative")
        res = minimize(f, x, jac=True, method="SLSQP", bounds=bounds, constraints=cons,
                       options={"ftol": ftol, "maxiter": 1000})
        x = np.asarray(res.x, dtype=float)
        feasible = float(np.abs(E @ x + res0).max()) <= tol and float((G @ x).max(initial=0.0)) <= tol
        within = budget is None or (abs(x[k:].sum() - budget) if exact else x[k:].sum() - budget) <= tol
        if feasible and np.all(x[k:] >= -tol) and within:
            return x
    raise ParamsError("objective", objective, f"{objective}: the optimiser did not find a feasible optimum "
                      f"({res.message}); check the values and their units (SI), or try least-mass")


def _polish(n: NDArray[np.float64], dm: NDArray[np.float64], lo: NDArray[np.float64], hi: NDArray[np.float64],
            B: NDArray[np.float64], R: NDArray[np.float64], res0: NDArray[np.float64],
            tol: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(s, dm)``: positions kept within reach, masses refined so that Eq. (10) holds to rounding.

    With the positions fixed the residual ``res0 + (B diag(s) - R) dm`` is affine in the masses, so a few
    least-squares steps on the masses in use remove what the solver's tolerance left. Masses below 1e-9 of the
    total (an optimiser's leftovers) are dropped first when the others can then meet Eq. (10) to ``tol``.
    """
    total = max(float(dm.sum()), 1e-300)
    s = np.zeros_like(dm)
    out = s, np.zeros_like(dm)
    for share in (1e-9, 1e-12):
        use = dm > share * total
        s = np.zeros_like(dm)
        s[use] = np.clip(n[use] / dm[use], lo[use], hi[use])
        m = np.where(use, dm, 0.0)
        J = B * s - R
        for _ in range(3):
            if not use.any():
                break
            m[use] += np.linalg.lstsq(J[:, use], -(res0 + J @ m), rcond=None)[0]
            m = np.maximum(m, 0.0)
        out = s, m
        if float(np.abs(res0 + J @ m).max()) <= tol:
            break
    return out


def _no_solution(p: Params, E: NDArray[np.float64], res0: NDArray[np.float64], G: NDArray[np.float64],
                 cols: list[int], bounds: Sequence[tuple[float | None, float | None]]) -> ParamsError:
    """Return the error for counter-masses that cannot balance: the conditions left unmet and the links to allow."""
    from scipy.optimize import linprog

    k, rows = len(cols), E.shape[0]
    B_all, R_all, _ = _moment_system(p)
    touches = (np.abs(B_all) + np.abs(R_all)) > 0
    # the least total violation of Eq. (10) within reach: min sum t, -t <= res0 + E x <= t
    cost = np.r_[np.zeros(2 * k), np.ones(rows)]
    A_ub = np.vstack([np.hstack([E, -np.eye(rows)]), np.hstack([-E, -np.eye(rows)]),
                      np.hstack([G, np.zeros((2 * k, rows))])])
    b_ub = np.r_[-res0, res0, np.zeros(2 * k)]
    lp = linprog(cost, A_ub=A_ub, b_ub=b_ub, bounds=[*bounds, *[(0.0, None)] * rows], method="highs")
    t = np.asarray(lp.x[2 * k:], dtype=float) if lp.status == 0 else np.abs(res0)
    A, rhs = balance_system(p)
    tol = max(_tolerance(A, rhs, np.asarray(p.lc, dtype=float)), 1e-9 * float(np.abs(res0).max()))
    unmet = [row for row in range(rows) if t[row] > tol] or list(range(rows))
    given = links_text([j + 1 for j in cols], "and")
    untouched = all(not touches[row, cols].any() for row in unmet)
    others = sorted({j + 1 for row in unmet for j in np.flatnonzero(touches[row]) if j not in cols})
    why = "untouched by them" if untouched else "not within their reach |s_i| <= l_i with masses >= 0"
    fix = (f"also allow counter-masses on {links_text(others)}" if others else
           "every link that touches them may already carry one: move CMs instead (no counter-mass links)")
    return ParamsError("counter_mass_links", [j + 1 for j in cols], f"{condition_text(unmet)} cannot be met by "
                       f"counter-masses on {given} ({why}); {fix}")
