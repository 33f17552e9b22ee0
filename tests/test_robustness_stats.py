"""Tests of zrm_pin.robustness_stats: the order-statistic intervals, the max's level, the sample count.

The coverage and precision tests run on the linear map of the real arm's moment (computed once here from the
closed loop): the map is what the Monte Carlo's peaks are, to first order, and it is fast enough to repeat a
small Monte Carlo a hundred times.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from zrm_pin import Arm
from zrm_pin import robustness as rb
from zrm_pin.cases import build_case
from zrm_pin.errors import SimulationError
from zrm_pin.robustness_stats import max_level_interval, quantile_interval, samples_for_precision

TOLERANCES = rb.Tolerances(lc=1e-3, m=0.01, I=0.02, l=1e-4)


@pytest.fixture(scope="module")
def linear_map():
    """The linear map of the reactionless motion's base moment on the exact arm (one arm, 33 map runs)."""
    arm = Arm.exact()
    result = rb.robustness(arm, build_case("reactionless", arm).trajectory, **{
        f"sigma_{k}": v for k, v in TOLERANCES.as_dict().items()}, n=1, seed=0, workers=1, draws=10)
    return result.linear_map


def _peaks(linear_map, errors):
    _, nominal, moment_map = linear_map
    return rb.linear_peaks(nominal, moment_map, errors)


@pytest.fixture(scope="module")
def population(linear_map):
    """10^5 fresh draws of the peak through the linear map, from a seed no repetition below uses."""
    return _peaks(linear_map, rb.fresh_normals(100_000, 10_000) * TOLERANCES.per_parameter())


def test_the_p95_interval_covers_the_population_p95_in_at_least_90_of_100_small_monte_carlos(linear_map, population):
    """The interval of a 100-arm Monte Carlo (the linear map on the arms' own errors, seeds 0..99) covers the
    population p95 of 10^5 fresh draws in at least 90 of 100 repetitions, and its stated coverage is >= 95 %."""
    truth = float(np.percentile(population, 95))
    covered = 0
    for seed in range(100):
        low, high, coverage = quantile_interval(_peaks(linear_map, rb.parameter_errors(TOLERANCES, 100, seed)), 0.95)
        assert low is not None and high is not None and coverage >= 0.95
        covered += low <= truth <= high
    assert covered >= 90, covered


def test_the_intervals_cover_a_known_quantile_as_often_as_they_state():
    """On draws of a known distribution (uniform: its p-quantile is p) the p50 and p95 intervals of 40 and 200
    draws cover the quantile as often as their stated coverage, within three binomial standard errors."""
    rng = np.random.default_rng(4)
    reps = 3000
    for n in (40, 200):
        for p in (0.5, 0.95):
            hits, stated = 0, None
            for _ in range(reps):
                low, high, stated = quantile_interval(rng.random(n), p)
                hits += (low is None or low <= p) and (high is None or p <= high)
            assert abs(hits / reps - stated) < 3 * np.sqrt(stated * (1 - stated) / reps), (n, p)


@pytest.mark.parametrize("n", [1, 30, 71, 72, 100, 200, 1000])
def test_the_ranks_are_the_binomial_points_and_a_side_too_few_draws_bound_is_open(n):
    """The interval's ends are the order statistics at the binomial's 2.5 % and 97.5 % points (checked on the
    ranks of 0..n-1), its coverage the binomial sum between them; the p95's upper side needs 72 draws."""
    low, high, coverage = quantile_interval(np.arange(n, dtype=float), 0.95)  # x_(k) = k - 1
    cdf = stats.binom(n, 0.95).cdf
    if low is None:
        assert cdf(0) > 0.025
    else:
        r = int(low) + 1
        assert cdf(r - 1) <= 0.025 < cdf(r)
    if high is None:
        assert cdf(n - 1) < 0.975 and n < 72
    else:
        s = int(high) + 1
        assert cdf(s - 2) < 0.975 <= cdf(s - 1) and n >= 72
    expected = (cdf(int(high)) if high is not None else 1.0) - (cdf(int(low)) if low is not None else 0.0)
    assert coverage == pytest.approx(expected, abs=1e-12) and coverage >= 0.95


def test_the_max_level_interval_holds_the_maximum_of_uniform_draws_95_percent_of_the_time():
    """The population share below the max of n draws lies in the stated interval in 95 % of repetitions
    (uniform draws, whose share is the value itself), within three binomial standard errors."""
    rng = np.random.default_rng(5)
    for n in (10, 200):
        low, high = max_level_interval(n)
        share = rng.random((20_000, n)).max(axis=1)
        inside = np.mean((share >= low) & (share <= high))
        assert abs(inside - 0.95) < 3 * np.sqrt(0.95 * 0.05 / 20_000)


def test_the_sample_count_gives_the_interval_width_asked_for_in_its_own_simulation(linear_map, population):
    """Monte Carlos of the sample count the formula gives for 5 % (the linear map on fresh errors, 200 seeds)
    have p95 intervals whose mean half-width is 5 % of the population p95 (within 15 %), and a quarter of the
    arms doubles it."""
    truth = float(np.percentile(population, 95))
    n = samples_for_precision(population, 0.05)
    assert n is not None and 100 < n < 100_000
    widths = {}
    for size in (n, n // 4):
        half = []
        for seed in range(200):
            low, high, _ = quantile_interval(_peaks(linear_map, rb.fresh_normals(size, seed)
                                                    * TOLERANCES.per_parameter()), 0.95)
            half.append((high - low) / 2 / truth)
        widths[size] = float(np.mean(half))
    assert widths[n] == pytest.approx(0.05, rel=0.15)
    assert widths[n // 4] / widths[n] == pytest.approx(2.0, rel=0.15)


@pytest.mark.parametrize("precision", [0, 1, -0.1, float("nan"), "5 %", True])
def test_a_precision_outside_zero_to_one_is_a_one_line_error(precision):
    """A precision that is not a number in (0, 1) is refused with one line naming it."""
    with pytest.raises(SimulationError) as info:
        samples_for_precision(np.ones(10), precision)
    assert "precision" in str(info.value) and "\n" not in str(info.value)


def test_a_zero_quantity_needs_no_count():
    """A reference whose p95 is zero has no relative precision: the count is None."""
    assert samples_for_precision(np.zeros(100), 0.05) is None
