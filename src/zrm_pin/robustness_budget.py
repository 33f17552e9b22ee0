"""Tolerances from a budget: the largest manufacturing tolerances that keep the p95 peak base moment within it.

:func:`allocate` runs :func:`zrm_pin.robustness.robustness` once at the tolerances given (a Monte Carlo and the
linear map of the moment in the errors), then chooses tolerances by two rules, each on the linear map's
prediction (its p95 on fresh draws, the same standard normal rows ``z`` for every candidate, from the seed's own
stream), and checks each by a Monte Carlo of its own:

* **ratios kept** (``allocated``): the given standard deviations times one scale ``s``. The predicted p95
  ``f(s) = p95_z max_t |n_0 + J (s sigma z)|`` is homogeneous of degree 1 in ``s`` only when ``n_0 = 0``; on
  a balanced design's reactionless motion ``n_0`` is at rounding level, so ``s`` is nearly ``budget / f(1)``,
  and a bisection on ``f`` with ``n_0`` kept finds the largest ``s`` with ``f(s) <= budget`` (to a relative
  :data:`_RELATIVE_STEP`; ``f`` rises with ``s`` for ``s`` above the nominal moment's share).
* **per group** (``per_group``): the budget spent where the moment is least sensitive, by equal shares of the
  budget's square. The linear moment's variance at instant ``t`` is ``sum_k J_k(t)^2 sigma_k^2``; group ``g``
  (lc, m, I or l) contributes ``sigma_g^2 V_g`` at most, ``V_g = max_t sum_(k in g) J_k(t)^2`` [N^2 m^2 per
  unit^2], so ``sigma_g = c / sqrt(V_g)`` gives every group the same share ``c^2``; a group the moment hardly
  feels gets a loose tolerance. ``c`` [N m] comes from the same bisection. Only the groups given a tolerance
  take part.

A tolerance never exceeds the largest the analysis takes (:data:`~zrm_pin.robustness.MAX_SIGMA_FRACTION` of a
mass or inertia, :data:`~zrm_pin.robustness.MAX_SIGMA_LENGTH_SHARE` of the shortest link for lc and l): a
group at its bound stays there (``at_bound``), and when every group is there the budget is not reached.

The checks. Each allocation's Monte Carlo (``n`` arms of the seed, the linear map reused) gives its p95 with its
distribution-free 95 % interval: the allocation **meets** the budget when that p95 is within it, and the
prediction is **consistent** when the budget lies inside the interval (the allocation aims at the budget
itself, so its Monte Carlo lands on either side about equally). Units: SI (m, N m); fractions [-].
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._checks import count, finite, shown
from .arm import Arm, an_arm
from .cluster import CONNECT_TIMEOUT, Engine
from .errors import SimulationError
from .robustness import default_motion, robustness
from .robustness_result import RobustnessResult, linear_peaks
from .robustness_stats import CONFIDENCE
from .robustness_tolerances import (
    KINDS,
    LINEAR_DRAWS,
    MAX_RUNS,
    MAX_SIGMA_FRACTION,
    MAX_SIGMA_LENGTH_SHARE,
    PARAMETER_KINDS,
    PARAMETERS,
    Tolerances,
    fresh_normals,
)

__all__ = ["Allocation", "BudgetResult", "allocate"]

#: The bisection stops when its bracket is this share of its upper end [-].
_RELATIVE_STEP = 1e-6

#: The first bracket around the homogeneous guess, as a share of it [-].
_FIRST_BRACKET = 0.05

#: How each rule chooses, as the results state it.
_RATIO_RULE = ("the given sigmas times one scale, the largest whose p95 of the linear map on the fresh draws is within "
               "the budget (bisection, the nominal moment kept)")
_GROUP_RULE = ("equal shares of the budget's square: sigma_g = c / sqrt(V_g), V_g = max_t sum over the group's "
               "parameters of J_k(t)^2, so each group's variance contribution sigma_g^2 V_g is the same; c the "
               "largest whose p95 of the linear map on the fresh draws is within the budget (bisection)")


@dataclass(frozen=True)
class Allocation:
    """Tolerances chosen for a budget by one rule, and the Monte Carlo that checks them.

    Attributes:
        rule: How they were chosen, one line.
        tolerances: The standard deviations allocated.
        factor: The rule's number: the scale of the given sigmas [-] or the common ``c`` [N m].
        predicted_p95: The linear map's p95 at them, on the fresh draws [N m].
        at_bound: The groups held at the largest tolerance the analysis takes.
        check: The Monte Carlo at them.
    """

    rule: str
    tolerances: Tolerances
    factor: float
    predicted_p95: float
    at_bound: tuple[str, ...]
    check: RobustnessResult

    def verdict(self) -> dict[str, Any]:
        """The check's figures: its p95 [N m], interval, share within the budget, and the two verdicts."""
        c = self.check
        p95 = c.percentiles["p95"]
        low, high = c.intervals["p95_ci"]
        return {"n": c.n, "seed": c.seed, "p95": p95, "p95_ci": [low, high],
                "p95_ci_coverage": c.intervals["p95_ci_coverage"], "within_budget": c.within_budget,
                "meets_budget": p95 <= c.budget,
                "budget_in_p95_ci": (low is None or low <= c.budget) and (high is None or c.budget <= high)}

    def summary(self) -> dict[str, Any]:
        """Return the allocation as ``zrm robustness --budget --json`` prints it (SI units)."""
        return {"allocated": self.tolerances.as_dict(), "predicted_p95": self.predicted_p95, "factor": self.factor,
                "at_bound": list(self.at_bound), "method": self.rule, "check": self.verdict()}


@dataclass(frozen=True)
class BudgetResult:
    """The tolerances that keep the p95 peak base moment within a budget, by two rules, with their checks.

    Attributes:
        budget: The p95 peak base moment allowed [N m].
        given: The analysis at the tolerances given (its Monte Carlo and linear map).
        variance: Per group given a tolerance, ``V_g`` [N^2 m^2 per m^2 (lc, l) or per unit fraction^2].
        ratio: The given sigmas scaled together.
        per_group: The equal shares of the budget's square.
    """

    budget: float
    given: RobustnessResult
    variance: dict[str, float]
    ratio: Allocation
    per_group: Allocation

    def summary(self) -> dict[str, Any]:
        """Return the figures as ``zrm robustness --budget NM --json`` prints them (SI units)."""
        g = self.given
        return {"budget": self.budget, "motion": g.motion, "design": g.design, "n": g.n, "seed": g.seed,
                "sigma_units": dict(KINDS), "given_sigma": g.tolerances.as_dict(),
                "given": {"p95": g.percentiles["p95"], "p95_ci": g.intervals["p95_ci"], "linear_p95": g.linear_p95},
                "linear_draws": None if g.fresh_peaks is None else len(g.fresh_peaks), "confidence": CONFIDENCE,
                **self.ratio.summary(),
                "per_group": self.per_group.summary() | {"variance_per_unit": self.variance}}

    def text(self) -> str:
        """Return the figures as a person reads them (mm, %)."""
        g = self.given
        lines = [f"tolerances for a p95 peak base moment of {self.budget:.4g} N m on {g.motion}, design {g.design}",
                 f"  at the given {_sigmas(g.tolerances)}: p95 {g.percentiles['p95']:.4g} N m "
                 f"{_interval(g.intervals['p95_ci'])} ({g.n} arms), linear map {g.linear_p95 or 0.0:.4g} N m"]
        for name, a in (("ratios kept", self.ratio), ("per group, equal shares of the budget's square",
                                                      self.per_group)):
            v = a.verdict()
            bound = f"; at the largest tolerance: {', '.join(a.at_bound)}" if a.at_bound else ""
            lines += [f"  {name}: {_sigmas(a.tolerances)}{bound}",
                      f"    predicted p95 {a.predicted_p95:.4g} N m; Monte Carlo of {v['n']} arms: p95 "
                      f"{v['p95']:.4g} N m {_interval(v['p95_ci'])}, "
                      f"{'meets' if v['meets_budget'] else 'misses'} the budget, which lies "
                      f"{'inside' if v['budget_in_p95_ci'] else 'outside'} its {100 * CONFIDENCE:g} % interval"]
        return "\n".join(lines)


def _sigmas(t: Tolerances) -> str:
    """Return the standard deviations as a person reads them (mm, %)."""
    return (f"sigma lc {1e3 * t.lc:.4g} mm, m {100 * t.m:.4g} %, I {100 * t.I:.4g} %, l {1e3 * t.l:.4g} mm")


def _interval(interval: list[float | None]) -> str:
    """Return ``[low, high]`` with an unbounded side shown as ``-``."""
    low, high = ("-" if v is None else f"{v:.4g}" for v in interval)
    return f"[{low}, {high}]"


def allocate(arm: Arm, reference: Any = None, *, budget: float, sigma_lc: float = 0.0, sigma_m: float = 0.0,
             sigma_I: float = 0.0, sigma_l: float = 0.0, n: int = 200, seed: int = 0,  # noqa: N803
             workers: int | None = None, scheduler: str | None = None, engine: Engine | None = None,
             timeout: float = CONNECT_TIMEOUT, draws: int = LINEAR_DRAWS, motion: str | None = None,
             progress: Callable[[int, int], None] | None = None) -> BudgetResult:
    """Choose the tolerances that keep the p95 peak base moment within ``budget``; see the module docstring.

    Args:
        arm: The nominal arm (as :func:`~zrm_pin.robustness.robustness` takes it).
        reference: The timed motion; default the paper's reactionless motion planned on ``arm``.
        budget: The p95 peak base moment allowed [N m], > 0.
        sigma_lc: The given standard deviation of the CM distances [m]; with the others, the ratios kept and
            the groups that take part (at least one above zero).
        sigma_m: Of the masses, a fraction [-].
        sigma_I: Of the moments of inertia, a fraction [-].
        sigma_l: Of the lengths [m].
        n: Perturbed arms of each Monte Carlo (three: the given tolerances and each allocation).
        seed: Seed of the arms' errors and of the fresh draws.
        workers: Processes, as :func:`~zrm_pin.robustness.robustness` takes them.
        scheduler: An existing Dask scheduler's address instead.
        engine: An open :class:`~zrm_pin.cluster.Engine` instead.
        timeout: Seconds to wait for the scheduler [s].
        draws: The fresh draws of the linear map's predictions.
        motion: One line naming the motion.
        progress: Called as ``progress(runs_done, runs_total)`` over all the runs.

    Returns:
        The :class:`BudgetResult`.

    Raises:
        SimulationError: A budget that is not a number above 0, one the nominal arm alone exceeds; and what
            :func:`~zrm_pin.robustness.robustness` refuses.
        ClusterError: A bad worker count, address or timeout, or both ``workers`` and ``scheduler``.
        PlanningError: ``arm`` is not an :class:`~zrm_pin.arm.Arm`, or the default motion cannot be planned on it.
    """
    arm = an_arm(arm, "allocate")
    budget = finite(budget, "budget", SimulationError, bound=None)
    if budget <= 0:
        raise SimulationError(f"budget = {shown(budget)} N m must be > 0; give the p95 peak base moment the arms may "
                              "put on their base [N m]")
    if reference is None:
        reference, default = default_motion(arm)
        motion = motion or default
    n = count(n, "n", 1, SimulationError, maximum=MAX_RUNS, what="perturbed arms")
    runs = {"done": 0, "total": 3 * n + len(PARAMETERS) + 1}

    def stage(done: int, total: int) -> None:
        if progress is not None:
            progress(runs["done"] + done, runs["total"])

    common: dict[str, Any] = {"n": n, "seed": seed, "budget": budget, "draws": draws, "motion": motion,
                              "progress": stage}
    with contextlib.ExitStack() as stack:
        if engine is None:
            engine = stack.enter_context(Engine(workers, scheduler, timeout=timeout))
        given = robustness(arm, reference, sigma_lc=sigma_lc, sigma_m=sigma_m, sigma_I=sigma_I, sigma_l=sigma_l,
                           engine=engine, **common)
        runs["done"] = n + len(PARAMETERS) + 1
        z = fresh_normals(draws, seed)
        variance, rules = _rules(arm, given, z, budget)
        checked = []
        for rule, (tolerances, factor, predicted, at_bound) in rules:
            sigmas: dict[str, Any] = {f"sigma_{k}": v for k, v in tolerances.as_dict().items()}
            check = robustness(arm, reference, engine=engine, linear_map=given.linear_map, **sigmas, **common)
            runs["done"] += check.n
            checked.append(Allocation(rule, tolerances, factor, predicted, at_bound, check))
    return BudgetResult(budget, given, variance, checked[0], checked[1])


#: One rule's choice: its description, and its tolerances, factor, predicted p95 [N m] and groups at their bound.
_Choice = tuple[str, tuple[Tolerances, float, float, tuple[str, ...]]]


def _rules(arm: Arm, given: RobustnessResult, z: NDArray[np.float64],
           budget: float) -> tuple[dict[str, float], list[_Choice]]:
    """Return ``V_g`` per given group and the two rules' ``(tolerances, factor, predicted p95, at_bound)``."""
    assert given.linear_map is not None  # robustness computes it with its default linear=True
    _, nominal, moment_map = given.linear_map
    kinds = np.array(PARAMETER_KINDS)
    groups = [k for k in KINDS if getattr(given.tolerances, k) > 0]
    shortest = min(arm.params.l)
    bound = {k: (MAX_SIGMA_LENGTH_SHARE * shortest if KINDS[k] == "m" else MAX_SIGMA_FRACTION) for k in KINDS}
    variance = {g: float(np.max(np.sum(moment_map[:, kinds == g] ** 2, axis=1))) for g in groups}
    base = float(np.max(np.abs(nominal)))
    if base > budget:
        raise SimulationError(f"budget = {shown(budget)} N m is below the nominal arm's own peak base moment "
                              f"({base:.3g} N m): no tolerance meets it; give a larger budget")

    def predicted(per_group: dict[str, float]) -> float:
        per_parameter = np.array([per_group.get(k, 0.0) for k in PARAMETER_KINDS])
        return float(np.percentile(linear_peaks(nominal, moment_map, z * per_parameter), 95))

    def scaled(s: float) -> dict[str, float]:
        return {g: min(s * getattr(given.tolerances, g), bound[g]) for g in groups}

    def shared(c: float) -> dict[str, float]:
        return {g: bound[g] if variance[g] == 0 else min(c / np.sqrt(variance[g]), bound[g]) for g in groups}

    s_max = min(bound[g] / getattr(given.tolerances, g) for g in groups)
    c_max = max(bound[g] * np.sqrt(variance[g]) for g in groups)
    out: list[_Choice] = []
    rules: tuple[tuple[str, Callable[[float], dict[str, float]], float], ...] = (
        (_RATIO_RULE, scaled, s_max), (_GROUP_RULE, shared, float(c_max)))
    for rule, make, top in rules:
        factor = _largest(lambda x, make=make: predicted(make(x)), top, budget)  # type: ignore[misc]
        chosen = make(factor)
        tolerances = Tolerances(**{k: chosen.get(k, 0.0) for k in KINDS})
        at_bound = tuple(g for g in groups if chosen[g] >= bound[g] * (1 - 1e-12))
        out.append((rule, (tolerances, factor, predicted(chosen), at_bound)))
    return variance, out


def _largest(f: Callable[[float], float], top: float, budget: float) -> float:
    """Return the largest ``x`` in ``[0, top]`` with ``f(x) <= budget``, for ``f`` rising, by bisection from the
    homogeneous guess ``top budget / f(top)`` (``top`` itself when ``f(top) <= budget``)."""
    at_top = f(top)
    if at_top <= budget:
        return top
    guess = top * budget / at_top
    lo, hi = max(0.0, guess * (1 - _FIRST_BRACKET)), min(top, guess * (1 + _FIRST_BRACKET))
    if f(lo) > budget:
        lo = 0.0
    if f(hi) <= budget:
        lo, hi = hi, top
    while hi - lo > _RELATIVE_STEP * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) <= budget else (lo, mid)
    return lo
