"""Tests of zrm_pin.robustness_result: the percentiles, their intervals, the linear map's prediction on fresh
draws, the arms a precision needs, and the one-sigma moments, on a small analysis of the real arm."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin import robustness as rb
from zrm_pin.cases import build_case

SIGMAS = {"sigma_lc": 1e-3, "sigma_m": 5e-3, "sigma_I": 1e-2, "sigma_l": 2e-4}


@pytest.fixture(scope="module")
def result():
    """Small tolerances of every kind on 16 arms, with the linear map, in this process."""
    arm = Arm.exact()
    return rb.robustness(arm, build_case("reactionless", arm).trajectory, **SIGMAS, n=16, seed=7, workers=1,
                         budget=0.02)


def test_percentiles_are_ordered_and_the_budget_share_counts_the_arms(result):
    """p50 <= p95 <= max, each the percentile of the peaks, and the share within budget is the count of arms."""
    p = result.percentiles
    assert p["min"] <= p["p50"] <= p["p95"] <= p["max"]
    ranked = sorted(result.peaks.tolist())
    assert p["max"] == ranked[-1] and p["min"] == ranked[0]
    assert p["p50"] == pytest.approx((ranked[7] + ranked[8]) / 2, rel=1e-12)  # 16 values: between the 8th and 9th
    count = sum(1 for peak in result.peaks if peak <= result.budget)
    assert 0 < count < result.n  # the fixture's budget splits the arms
    s = result.summary()
    assert s["within_budget_count"] == count and s["within_budget"] == count / result.n
    assert s["peak_base_moment"]["p95"] == p["p95"]
    for budget in ranked[3], ranked[-1]:  # an arm exactly at the budget is within it
        assert replace(result, budget=budget).within_budget_count == sum(1 for peak in ranked if peak <= budget)


def test_the_linear_model_predicts_the_monte_carlo_p95_at_small_sigma(result):
    """At small tolerances the linear model on the arms' own errors predicts every arm's peak to 5 %, and its
    independent prediction on fresh draws lies inside the Monte Carlo p95's interval, as the result states."""
    np.testing.assert_allclose(result.linear_peaks, result.peaks, rtol=0.05)
    s = result.summary()
    assert s["nominal_peak_base_moment"] < 1e-9  # the nominal arm is reactionless
    low, high = s["p95_ci"]
    assert low <= result.linear_p95 and high is None  # 16 arms bound no upper side of a p95
    assert s["linear_p95_in_p95_ci"] is True and s["linear_p95"] == result.linear_p95
    assert s["linear_peak_base_moment"]["p95"] == pytest.approx(result.percentiles["p95"], rel=0.05)


def test_the_prediction_uses_fresh_draws_of_the_seed_s_own_stream(result):
    """The linear prediction is the p95 of the linear map on fresh_normals(draws, seed) times the sigmas, errors
    that are none of the arms' (the first arm's errors are not the first fresh row), and its interval holds it."""
    draws = len(result.fresh_peaks)
    assert draws == rb.LINEAR_DRAWS
    z = rb.fresh_normals(draws, result.seed)
    errors = z * result.tolerances.per_parameter()
    expected = rb.linear_peaks(result.nominal_moment, result.moment_map, errors)
    np.testing.assert_array_equal(result.fresh_peaks, expected)
    assert result.linear_p95 == float(np.percentile(expected, 95))
    assert not np.allclose(errors[: result.n], result.errors)
    low, high = result.summary()["linear_p95_ci"]
    assert low <= result.linear_p95 <= high and (high - low) < 0.05 * result.linear_p95


def test_the_result_states_its_intervals_and_the_arms_a_precision_needs(result):
    """The JSON holds the p50/p95 intervals from the order statistics of the peaks (said so), the max's level
    interval, and the arm count that the stated formula gives for the requested precision."""
    from zrm_pin.robustness_stats import max_level_interval, quantile_interval, samples_for_precision

    s = result.summary()
    assert s["p50_ci"] == list(quantile_interval(result.peaks, 0.5)[:2])
    assert s["p95_ci"] == list(quantile_interval(result.peaks, 0.95)[:2])
    assert s["max_level_ci"] == list(max_level_interval(result.n))
    assert "order statistics" in s["interval_method"] and "binomial" in s["interval_method"]
    assert s["samples_needed"] == samples_for_precision(result.fresh_peaks, s["precision"]) > result.n
    assert "p95" in result.text() and f"about {s['samples_needed']} arms" in result.text()


def test_one_sigma_and_units_follow_the_sensitivities(result):
    """The one-sigma moments are the sensitivities times their kind's sigma, and the units name m or fraction."""
    s = result.summary()
    assert set(s["sensitivity"]) == set(rb.PARAMETERS)
    for name, kind in zip(rb.PARAMETERS, rb.PARAMETER_KINDS, strict=True):
        assert s["one_sigma"][name] == pytest.approx(s["sensitivity"][name] * SIGMAS[f"sigma_{kind}"], rel=1e-12)
        assert s["sensitivity_units"][name] == ("N m per m" if kind in ("lc", "l") else "N m per unit fraction")
