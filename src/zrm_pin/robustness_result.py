"""Tolerances: the result of :func:`zrm_pin.robustness.robustness`, its statistics and its linear model.

:class:`RobustnessResult` holds the perturbed arms' peak base moments and the linear map of the moment in the
errors, and says how sure its figures are: the p50 and p95 with distribution-free 95 % intervals, the max with
the population share it stands for (:mod:`zrm_pin.robustness_stats`), the linear map's independent prediction
of the p95 on fresh draws and whether it agrees, and the arms a requested precision needs.
:func:`linear_peaks` evaluates the linear model. Every name here is importable from :mod:`zrm_pin.robustness`.
Units: SI (m, kg, kg m^2, s, N m); fractions [-].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .robustness_stats import (
    CONFIDENCE,
    DEFAULT_PRECISION,
    INTERVAL_METHOD,
    max_level_interval,
    quantile_interval,
    samples_for_precision,
)
from .robustness_tolerances import KINDS, PARAMETER_KINDS, PARAMETERS, Tolerances

__all__ = ["DIFFERENCE_STEP", "LinearMap", "RobustnessResult", "linear_peaks"]

#: The linear map of a motion: the control instants [s], the nominal moment ``n_0`` [N m] and ``J`` (N, 32).
LinearMap = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]

#: The forward-difference step of the linear map, per parameter (m for lc and l, fraction for m and I).
DIFFERENCE_STEP = 1e-6

#: Samples of the linear model evaluated at once (bounds its memory: time samples x this).
_LINEAR_BLOCK = 512


@dataclass(frozen=True)
class RobustnessResult:
    """The base moment of one motion on perturbed arms, and its linear model.

    Attributes:
        n: Perturbed arms simulated.
        seed: The seed of their errors.
        tolerances: The standard deviations of the errors.
        budget: The base-moment budget [N m].
        motion: One line saying which motion ran.
        design: The nominal arm's name.
        gravity: Its gravity [m/s^2].
        errors: Each arm's errors, one row of the 32 :data:`PARAMETERS` [m or -], (n, 32).
        peaks: Each arm's peak base moment ``max |n_z|`` about O [N m], (n,).
        times: The control instants of a run [s], (N,) (empty without the linear map).
        nominal_moment: The base moment of the nominal arm ``n_0(t)`` [N m], (N,) (empty without the map).
        moment_map: The linear map ``J_k(t) = d n_z(t) / d e_k``, (N, 32) [N m per m or per unit fraction]
            (None without it).
        linear_peaks: The linear model's peak ``max_t |n_0 + J e|`` for each arm's errors [N m], (n,) (None
            without the map).
        plant: The hardware every plant carries besides its links (``payload``, ``motors``, ``friction``).
        fresh_peaks: The linear model's peak on fresh errors of the same tolerances, drawn from the seed's own
            stream (:func:`fresh_normals`) [N m], (draws,) (None without the map).
        precision: The relative half-width of the p95's 95 % interval :attr:`samples_needed` sizes for [-].
    """

    n: int
    seed: int
    tolerances: Tolerances
    budget: float
    motion: str
    design: str
    gravity: float
    errors: NDArray[np.float64]
    peaks: NDArray[np.float64]
    times: NDArray[np.float64]
    nominal_moment: NDArray[np.float64]
    moment_map: NDArray[np.float64] | None
    linear_peaks: NDArray[np.float64] | None
    plant: dict[str, Any]
    fresh_peaks: NDArray[np.float64] | None = None
    precision: float = DEFAULT_PRECISION

    @property
    def percentiles(self) -> dict[str, float]:
        """``p50``, ``p95``, ``max`` (and ``min``, ``mean``) of the peak base moment [N m]."""
        return _distribution(self.peaks)

    @property
    def intervals(self) -> dict[str, Any]:
        """The 95 % intervals of the population p50 and p95 of the peak base moment, ``[low, high]`` [N m] (None
        for a side too few arms bound) with their exact coverage, and of the population share below the max [-]
        (see :mod:`zrm_pin.robustness_stats`)."""
        out: dict[str, Any] = {}
        for name, level in (("p50", 0.5), ("p95", 0.95)):
            low, high, coverage = quantile_interval(self.peaks, level)
            out[f"{name}_ci"], out[f"{name}_ci_coverage"] = [low, high], coverage
        out["max_level_ci"] = list(max_level_interval(self.n))
        return out

    @property
    def within_budget_count(self) -> int:
        """How many arms keep their peak base moment within the budget."""
        return int(np.count_nonzero(self.peaks <= self.budget))

    @property
    def within_budget(self) -> float:
        """The share of arms [-] whose peak base moment is within the budget."""
        return self.within_budget_count / self.n

    @property
    def linear_p95(self) -> float | None:
        """The linear map's independent prediction of the p95: the p95 of its peak on the fresh errors [N m], or
        None without the map."""
        return None if self.fresh_peaks is None else float(np.percentile(self.fresh_peaks, 95))

    @property
    def linear_p95_in_ci(self) -> bool | None:
        """Whether the linear prediction lies inside the Monte Carlo p95's 95 % interval (an unbounded side
        bounds nothing); None without the map."""
        lin = self.linear_p95
        if lin is None:
            return None
        low, high = self.intervals["p95_ci"]
        return (low is None or low <= lin) and (high is None or lin <= high)

    @property
    def samples_needed(self) -> int | None:
        """The arms a Monte Carlo needs for its p95's 95 % interval to have the relative half-width
        :attr:`precision`, from the fresh draws (the Monte Carlo's own peaks without the map); None when the p95
        is zero."""
        return samples_for_precision(self.peaks if self.fresh_peaks is None else self.fresh_peaks, self.precision)

    @property
    def linear_map(self) -> LinearMap | None:
        """``(times, nominal_moment, moment_map)``, for another analysis of the same arm and reference (its
        ``linear_map=``); None without the map."""
        return None if self.moment_map is None else (self.times, self.nominal_moment, self.moment_map)

    @property
    def sensitivity(self) -> dict[str, float] | None:
        """Per parameter, the peak base moment per unit error of it alone, ``max_t |J_k(t)|`` [N m per m (lc, l)
        or per unit fraction (m, I)]; None without the map."""
        if self.moment_map is None:
            return None
        return dict(zip(PARAMETERS, np.max(np.abs(self.moment_map), axis=0).tolist(), strict=True))

    @property
    def one_sigma(self) -> dict[str, float] | None:
        """Per parameter, the sensitivity times its standard deviation: the peak moment of a one-sigma error of
        it alone [N m] (0 for a parameter without tolerance); None without the map."""
        s = self.sensitivity
        if s is None:
            return None
        sigma = self.tolerances.per_parameter()
        return {name: s[name] * float(sd) for name, sd in zip(PARAMETERS, sigma, strict=True)}

    def _prediction(self) -> dict[str, Any]:
        """The linear map's figures of :meth:`summary`: the independent prediction and the linearity check."""
        same = None if self.linear_peaks is None else _distribution(self.linear_peaks)
        lin, p95 = self.linear_p95, self.percentiles["p95"]
        fresh = None if self.fresh_peaks is None else self.fresh_peaks
        return {
            "linear_p95": lin,
            "linear_p95_ci": None if fresh is None else list(quantile_interval(fresh, 0.95)[:2]),
            "linear_draws": None if fresh is None else len(fresh),
            "linear_p95_error": None if lin is None or p95 == 0 else lin / p95 - 1.0,
            "linear_p95_in_p95_ci": self.linear_p95_in_ci,
            "linear_prediction": (f"the linear map on {len(fresh)} fresh errors of the same tolerances (the seed's "
                                  "own stream, not the Monte Carlo's arms); it agrees when it lies inside the Monte "
                                  "Carlo p95's 95 % interval" if fresh is not None else None),
            "linear_peak_base_moment": same,
            "linear_same_errors_max_error": None if self.linear_peaks is None else
            float(np.max(np.abs(self.linear_peaks - self.peaks))),
        }

    def summary(self) -> dict[str, Any]:
        """Return the figures as ``zrm robustness --json`` prints them (SI units; no timing, so that two runs of
        one seed print the same)."""
        nominal = float(np.max(np.abs(self.nominal_moment))) if len(self.nominal_moment) else None
        return {
            "n": self.n,
            "seed": self.seed,
            "sigma": self.tolerances.as_dict(),
            "sigma_units": dict(KINDS),
            "budget": self.budget,
            "motion": self.motion,
            "design": self.design,
            "gravity": self.gravity,
            "plant": {k: (v.as_dict() if hasattr(v, "as_dict") else v) for k, v in self.plant.items()},
            "peak_base_moment": self.percentiles,
            **self.intervals,
            "confidence": CONFIDENCE,
            "interval_method": INTERVAL_METHOD,
            "precision": self.precision,
            "samples_needed": self.samples_needed,
            "samples_needed_method": ("n = ceil((z sqrt(p (1 - p)) Q'(p) / (precision Q(p)))^2), p = 0.95, z the "
                                      "normal's 97.5 % point, Q the quantile function of the peak from the "
                                      f"{'Monte Carlo' if self.fresh_peaks is None else 'linear map on fresh'} "
                                      "draws, Q' its central difference over p +- 0.01"),
            "within_budget": self.within_budget,
            "within_budget_count": self.within_budget_count,
            "nominal_peak_base_moment": nominal,
            **self._prediction(),
            "sensitivity": self.sensitivity,
            "sensitivity_units": {name: f"N m per {'m' if KINDS[k] == 'm' else 'unit fraction'}"
                                  for name, k in zip(PARAMETERS, PARAMETER_KINDS, strict=True)},
            "one_sigma": self.one_sigma,
            "linear_map": (f"forward differences of the simulated base moment, step {DIFFERENCE_STEP:g} per "
                           "parameter (m or fraction), from the nominal arm"),
        }

    def text(self) -> str:
        """Return the figures as a person reads them (units, percent)."""
        p, ci = self.percentiles, self.intervals
        tol = self.tolerances
        needed = self.samples_needed
        lines = [f"robustness of {self.motion} on {self.n} perturbed arms of design {self.design} (seed {self.seed}),"
                 f" errors of standard deviation lc {1e3 * tol.lc:.4g} mm, m {100 * tol.m:.4g} %, I "
                 f"{100 * tol.I:.4g} %, l {1e3 * tol.l:.4g} mm",
                 f"  peak base moment: p50 {p['p50']:.4g} N m {_shown_interval(ci['p50_ci'])}, p95 {p['p95']:.4g} N m "
                 f"{_shown_interval(ci['p95_ci'])}, max {p['max']:.4g} N m (above {100 * ci['max_level_ci'][0]:.3g} "
                 f"to {100 * ci['max_level_ci'][1]:.4g} % of arms); {100 * CONFIDENCE:g} % intervals from the order "
                 "statistics",
                 f"  a p95 known to +-{100 * self.precision:g} % needs "
                 + ("(no relative precision of a zero p95)" if needed is None else f"about {needed} arms"),
                 f"  within the budget of {self.budget:.4g} N m: {self.within_budget_count} of {self.n} arms "
                 f"({100 * self.within_budget:.3g} %)"]
        if self.linear_peaks is not None and self.sensitivity is not None:
            lines.append(self._linear_line())
            one = self.one_sigma or {}
            given = sorted((name for name in one if one[name] > 0), key=lambda k: -one[k])[:5]
            if given:
                lines.append("  largest one-sigma errors alone: " + ", ".join(f"{name} {one[name]:.3g} N m"
                                                                           for name in given))
            per = {name: s * (1e-3 if KINDS[k] == "m" else 1e-2)
                   for (name, s), k in zip(self.sensitivity.items(), PARAMETER_KINDS, strict=True)}
            lines.append("  largest moments per 1 mm of a length or CM distance, 1 % of a mass or inertia: "
                         + ", ".join(f"{name} {per[name]:.3g} N m" for name in sorted(per, key=lambda k: -per[k])[:5]))
        return "\n".join(lines)

    def _linear_line(self) -> str:
        """The text's line of the linear map's prediction and its agreement."""
        lin, p95 = self.linear_p95 or 0.0, self.percentiles["p95"]
        gap = f", {100 * (lin / p95 - 1):+.2g} % from the simulated p95" if p95 > 0 else ""
        verdict = "inside" if self.linear_p95_in_ci else "outside"
        return (f"  linear model (the moment's derivative in each error, from {len(PARAMETERS) + 1} runs) on "
                f"{len(self.fresh_peaks if self.fresh_peaks is not None else ())} fresh draws: p95 {lin:.4g} N m"
                f"{gap}, {verdict} the simulated p95's interval; nominal arm's peak "
                f"{float(np.max(np.abs(self.nominal_moment))):.3g} N m")


def _shown_interval(interval: list[float | None]) -> str:
    """Return ``[low, high] N m`` with an unbounded side shown as ``-`` (too few arms)."""
    low, high = ("-" if v is None else f"{v:.4g}" for v in interval)
    return f"[{low}, {high}]"


def _distribution(values: NDArray[np.float64]) -> dict[str, float]:
    """Return ``p50``, ``p95``, ``max``, ``min`` and ``mean`` of values (numpy's linear percentiles)."""
    p50, p95 = np.percentile(values, [50, 95])
    return {"p50": float(p50), "p95": float(p95), "max": float(np.max(values)), "min": float(np.min(values)),
            "mean": float(np.mean(values))}


def linear_peaks(nominal_moment: NDArray[np.float64], moment_map: NDArray[np.float64],
                 errors: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the linear model's peak base moment ``max_t |n_0(t) + J(t) e|`` for each row of errors [N m].

    Args:
        nominal_moment: ``n_0`` [N m], (N,).
        moment_map: ``J``, (N, 32) [N m per unit error].
        errors: The errors, (n, 32) [m or -].
    """
    out = np.empty(len(errors))
    for start in range(0, len(errors), _LINEAR_BLOCK):
        block = errors[start:start + _LINEAR_BLOCK]
        out[start:start + len(block)] = np.max(np.abs(nominal_moment[:, None] + moment_map @ block.T), axis=0)
    return out


