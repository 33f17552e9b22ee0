"""Tolerances: how sure the Monte Carlo's figures are, an independent prediction of them, and the sample size.

A p95 from a few hundred perturbed arms scatters from one set of draws to the next; these functions say by how
much, without assuming a distribution of the peak base moment:

* :func:`quantile_interval`: a distribution-free interval of a population quantile from the order statistics of
  a sample. Of ``n`` independent draws, the number ``K`` at or below the population ``p``-quantile is binomial
  ``B(n, p)``, so the interval ``[x_(r), x_(s)]`` between the ``r``-th and ``s``-th smallest draws covers the
  quantile with probability ``P(r <= K <= s - 1)``; the ranks are the binomial's ``alpha / 2`` and
  ``1 - alpha / 2`` points (:data:`CONFIDENCE` = 95 %, ``alpha = 5 %``), so the coverage is at least 95 % for
  any continuous distribution. A side the sample is too small for (fewer than 72 draws for the upper side of a
  p95) is unbounded, ``None``.
* :func:`max_level_interval`: the sample maximum estimates no fixed quantity (the peak of normal errors is
  unbounded), but the population share below it is ``Beta(n, 1)``: its 95 % interval
  ``[0.025^(1/n), 0.975^(1/n)]`` says which quantile the max of ``n`` arms stands for.
* :func:`samples_for_precision`: the arms a Monte Carlo needs for the 95 % interval of its p95 to have a
  relative half-width ``delta``. The interval's ranks lie ``z sqrt(n p (1 - p))`` from ``n p`` (``z`` the
  normal's 97.5 % point), so in moment it spans about ``z sqrt(p (1 - p) / n) Q'(p)`` either side, with ``Q``
  the quantile function of the peak; ``n = ceil((z sqrt(p (1 - p)) Q'(p) / (delta Q(p)))^2)``. ``Q'`` is a
  central difference of a large reference sample's quantiles (``p +- 0.01``): the linear map's fresh draws when
  there are some, else the Monte Carlo's own peaks.

Units: the values' own (N m for peak base moments); levels and shares are fractions [-].
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from ._checks import finite, shown
from .errors import SimulationError

__all__ = ["CONFIDENCE", "DEFAULT_PRECISION", "INTERVAL_METHOD", "checked_precision", "max_level_interval",
           "quantile_interval", "samples_for_precision"]

#: The confidence level of every interval here [-].
CONFIDENCE = 0.95

#: The relative half-width of the p95's 95 % interval :func:`samples_for_precision` sizes a sample for by default.
DEFAULT_PRECISION = 0.05

#: How the quantile intervals are made, as the results state it.
INTERVAL_METHOD = (f"distribution-free {100 * CONFIDENCE:g} % interval from the order statistics: the number of "
                   "arms at or below the population quantile is binomial B(n, p), and the interval runs between the "
                   "ranks of its 2.5 % and 97.5 % points (null: a side the sample is too small for)")

#: Half the span of quantile levels of the central difference of :func:`samples_for_precision` [-].
_LEVEL_STEP = 0.01


def _ranks(n: int, p: float, confidence: float = CONFIDENCE) -> tuple[int | None, int | None, float]:
    """Return the 1-based ranks ``r``, ``s`` of the order-statistic interval of the ``p``-quantile of ``n`` draws
    (None for an unbounded side) and its exact coverage ``P(r <= K <= s - 1)``, ``K ~ B(n, p)``."""
    alpha = 1.0 - confidence
    cdf = stats.binom.cdf(np.arange(n + 1), n, p)  # cdf[k] = P(K <= k)
    low = np.nonzero(cdf <= alpha / 2)[0]  # r - 1 = k with P(K <= r - 1) <= alpha / 2: r = k + 1
    r = int(low[-1]) + 1 if len(low) else None
    high = np.nonzero(cdf >= 1 - alpha / 2)[0]  # s - 1 = k with P(K <= s - 1) >= 1 - alpha / 2
    s = int(high[0]) + 1 if len(high) and high[0] + 1 <= n else None
    coverage = (cdf[s - 1] if s is not None else 1.0) - (cdf[r - 1] if r is not None else 0.0)
    return r, s, float(coverage)


def quantile_interval(values: NDArray[np.float64], p: float,
                      confidence: float = CONFIDENCE) -> tuple[float | None, float | None, float]:
    """Return the distribution-free interval of the population ``p``-quantile from a sample, and its coverage.

    Args:
        values: Independent draws of one quantity, (n,).
        p: The quantile's level, in (0, 1) [-].
        confidence: The least probability that the interval covers the quantile [-].

    Returns:
        ``(low, high, coverage)``: the order statistics ``x_(r)`` and ``x_(s)`` (None for a side the sample is
        too small for) and the exact coverage of the ranks, at least ``confidence`` for a continuous
        distribution [-].
    """
    x = np.sort(np.asarray(values, dtype=float))
    r, s, coverage = _ranks(len(x), p, confidence)
    return (None if r is None else float(x[r - 1])), (None if s is None else float(x[s - 1])), coverage


def max_level_interval(n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Return the interval of the population share below the maximum of ``n`` draws, ``[a^(1/n), b^(1/n)]``
    with ``a, b`` = ``(1 -+ confidence) / 2`` (the share is ``Beta(n, 1)``) [-]."""
    alpha = 1.0 - confidence
    return (alpha / 2) ** (1.0 / n), (1 - alpha / 2) ** (1.0 / n)


def checked_precision(value: object) -> float:
    """Return a requested relative precision, a number in (0, 1) [-].

    Raises:
        SimulationError: It is not.
    """
    precision = finite(value, "precision", SimulationError, bound=None)
    if not 0 < precision < 1:
        raise SimulationError(f"precision = {shown(value)} is not in (0, 1); give the relative half-width of "
                              "the p95's 95 % interval, e.g. 0.05 for 5 %")
    return precision


def samples_for_precision(reference: NDArray[np.float64], precision: float = DEFAULT_PRECISION, p: float = 0.95,
                          confidence: float = CONFIDENCE) -> int | None:
    """Return the draws a Monte Carlo needs for its ``p``-quantile's interval to have a relative half-width of
    ``precision``, from a reference sample of the quantity (see the module docstring); None when the reference
    quantile is zero (no relative precision).

    Args:
        reference: A large sample of the quantity (the linear map's fresh draws), (N,).
        precision: The half-width of the interval over the quantile, in (0, 1) [-].
        p: The quantile's level [-].
        confidence: The interval's confidence [-].

    Raises:
        SimulationError: ``precision`` is not a number in (0, 1).
    """
    precision = checked_precision(precision)
    lo, mid, hi = np.percentile(reference, [100 * (p - _LEVEL_STEP), 100 * p, 100 * (p + _LEVEL_STEP)])
    if mid <= 0:
        return None
    slope = (hi - lo) / (2 * _LEVEL_STEP)  # Q'(p) [the quantity's unit per unit level]
    z = float(stats.norm.ppf(0.5 + confidence / 2))
    return max(1, math.ceil((z * math.sqrt(p * (1 - p)) * slope / (precision * mid)) ** 2))
