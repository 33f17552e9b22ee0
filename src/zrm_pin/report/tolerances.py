"""The real arm's manufacturing tolerances (beyond the paper): the Monte Carlo of perturbed arms with its
intervals, the linear map's independent prediction, the tolerances a budget allows, and their part of
``report.md``."""

from __future__ import annotations

from typing import Any

from ..arm import Arm

#: The report's tolerance budget: the p95 peak base moment allowed on the ground [N m].
REPORT_BUDGET = 0.05

#: The largest gap between the linear model and the simulated peak, arm by arm, for the moment to be called linear,
#: as a share of the p95 [-].
LINEAR_SHARE = 0.05

#: Perturbed arms of each of the report's Monte Carlo runs (the given tolerances, two allocations).
REPORT_ARMS = 200


def tolerances_section(arm: Arm) -> dict[str, Any]:
    """Return the tolerance study of the reactionless motion on ``arm`` (one process, seed 0).

    * ``given``: :func:`~zrm_pin.robustness.robustness` at the usual tolerances
      (:data:`~zrm_pin.robustness.DEFAULT_TOLERANCES`): the p50/p95/max with their intervals, the linear map's
      prediction on fresh draws, the arms a 5 % p95 needs (without the 32 sensitivities);
    * ``budget``: :func:`~zrm_pin.robustness_budget.allocate` for :data:`REPORT_BUDGET`, both rules with their
      Monte Carlo checks.
    """
    from ..robustness import DEFAULT_TOLERANCES
    from ..robustness_budget import allocate

    sigmas: dict[str, Any] = {f"sigma_{k}": v for k, v in DEFAULT_TOLERANCES.as_dict().items()}
    b = allocate(arm, budget=REPORT_BUDGET, **sigmas, n=REPORT_ARMS, seed=0, workers=1)
    given = {k: v for k, v in b.given.summary().items() if k not in ("sensitivity", "sensitivity_units", "one_sigma")}
    return {"given": given, "budget": b.summary()}


def _ci(interval: list[float | None]) -> str:
    """Return a 95 % interval as ``[low, high]`` [N m], an open side as ``-``."""
    low, high = ("-" if v is None else f"{v:.4g}" for v in interval)
    return f"[{low}, {high}]"


def _sigmas(t: dict[str, float]) -> str:
    """Return standard deviations as a reader reads them (mm, %)."""
    return f"lc {1e3 * t['lc']:.3g} mm, m {100 * t['m']:.3g} %, I {100 * t['I']:.3g} %, l {1e3 * t['l']:.3g} mm"


def format_tolerances(t: dict[str, Any]) -> list[str]:
    """Return the report's lines on manufacturing tolerances (a subsection of the real arm's section)."""
    from ..robustness import PARAMETERS

    g, b = t["given"], t["budget"]
    linear = g["linear_same_errors_max_error"] < LINEAR_SHARE * g["peak_base_moment"]["p95"]
    p = g["peak_base_moment"]
    lo, hi = g["max_level_ci"]
    agree = "inside" if g["linear_p95_in_p95_ci"] else "outside"
    r, pg = b["check"], b["per_group"]["check"]

    def verdict(c: dict[str, Any]) -> str:
        return (f"p95 {c['p95']:.3g} N m {_ci(c['p95_ci'])}, {'within' if c['meets_budget'] else 'above'} the "
                f"budget, which lies {'inside' if c['budget_in_p95_ci'] else 'outside'} the interval")

    return [
        "### Manufacturing tolerances",
        "",
        f"- **Monte Carlo** (`zrm robustness`): the reactionless motion planned and controlled on the exact arm, run "
        f"on {g['n']} arms perturbed by normal errors of {_sigmas(g['sigma'])}, puts a peak base moment of p50 "
        f"{p['p50']:.3g} N m {_ci(g['p50_ci'])}, p95 **{p['p95']:.3g} N m** {_ci(g['p95_ci'])} and max "
        f"{p['max']:.3g} N m (the max stands for the {100 * lo:.3g} to {100 * hi:.4g} % quantile) on the base, "
        f"with {100 * g['confidence']:g} % distribution-free intervals from the order statistics (the binomial "
        f"count of arms below a quantile). A p95 known to +-{100 * g['precision']:g} % needs about "
        f"{g['samples_needed']} arms.",
        f"- **Independent prediction**: the linear map of the moment in the {len(PARAMETERS)} errors "
        f"({len(PARAMETERS) + 1} closed-loop runs) on "
        f"{g['linear_draws']} fresh draws of its own seed stream predicts p95 {g['linear_p95']:.3g} N m "
        f"{_ci(g['linear_p95_ci'])}, {100 * g['linear_p95_error']:+.2g} % from the Monte Carlo's and {agree} its "
        f"interval; on the Monte Carlo's own errors it gives every arm's peak to "
        f"{g['linear_same_errors_max_error']:.2g} N m (the moment is {'' if linear else 'not '}linear at these "
        f"tolerances: {'within' if linear else 'beyond'} {100 * LINEAR_SHARE:g} % of the p95).",
        f"- **Tolerances from a budget** (`zrm robustness --budget {b['budget']:g}`): for a p95 of {b['budget']:g} N m "
        f"the usual tolerances scale together by {b['factor']:.3g} to {_sigmas(b['allocated'])}; their Monte Carlo "
        f"of {r['n']} arms gives {verdict(r)}. Spent where the moment is least sensitive (equal shares of the "
        f"budget's square per group, from the linear map's variance), the budget allows "
        f"{_sigmas(b['per_group']['allocated'])}: {verdict(pg)}.",
        "",
    ]
