"""Tests of zrm_pin.robustness_budget: tolerances from a p95 budget, by two rules, checked by Monte Carlo."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import robustness as rb
from zrm_pin.errors import SimulationError
from zrm_pin.robustness_budget import allocate

GIVEN = {"sigma_lc": 1e-3, "sigma_m": 0.01, "sigma_I": 0.02, "sigma_l": 1e-4}

#: The budget of the tests [N m]: about 40 % of the given tolerances' p95 on the ground (0.12 N m).
BUDGET = 0.05


@pytest.fixture(scope="module")
def allocation(arm, reference):
    """The allocation for the budget from the usual tolerances, 80 arms per Monte Carlo, on two workers."""
    return allocate(arm, reference, budget=BUDGET, **GIVEN, n=80, seed=3, workers=2)


def _predicted(allocation, tolerances):
    """The p95 of the linear map on the fresh draws of the allocation's seed at these tolerances [N m]."""
    _, nominal, moment_map = allocation.given.linear_map
    z = rb.fresh_normals(len(allocation.given.fresh_peaks), allocation.given.seed)
    return float(np.percentile(rb.linear_peaks(nominal, moment_map, z * tolerances.per_parameter()), 95))


def test_the_allocated_sigmas_meet_the_budget_in_a_monte_carlo_within_its_interval(allocation):
    """Each rule's tolerances, checked by their own Monte Carlo of perturbed arms, give a p95 whose 95 % interval
    holds the budget, and the JSON says so with the interval and the share of arms within the budget."""
    for rule in (allocation.ratio, allocation.per_group):
        v = rule.verdict()
        low, high = v["p95_ci"]
        assert low is not None and high is not None and low <= BUDGET <= high, v
        assert v["budget_in_p95_ci"] and v["meets_budget"] == (v["p95"] <= BUDGET)
        assert rule.check.tolerances == rule.tolerances and rule.check.n == 80
        assert 0.8 < v["within_budget"] <= 1.0
    s = allocation.summary()
    assert s["allocated"] == allocation.ratio.tolerances.as_dict() and s["check"] == allocation.ratio.verdict()
    assert s["per_group"]["allocated"] == allocation.per_group.tolerances.as_dict()


def test_the_predicted_p95_is_the_budget_and_the_largest_that_keeps_it(allocation):
    """Recomputed here from the map and the fresh draws, each allocation's predicted p95 is within the budget,
    at it to 1e-5, and tolerances 1e-4 larger break it."""
    for rule in (allocation.ratio, allocation.per_group):
        predicted = _predicted(allocation, rule.tolerances)
        assert predicted == pytest.approx(rule.predicted_p95, rel=1e-12)
        assert predicted <= BUDGET and predicted == pytest.approx(BUDGET, rel=1e-5)
        wider = rb.Tolerances(**{k: 1.0001 * v for k, v in rule.tolerances.as_dict().items()})
        assert _predicted(allocation, wider) > BUDGET
        assert rule.check.linear_p95 == pytest.approx(predicted, rel=1e-12)  # the check reuses the map and draws


def test_the_ratio_rule_keeps_the_ratios_and_the_group_rule_shares_the_variance_equally(allocation):
    """The scaled tolerances are the given ones times one factor; the per-group ones give every group the same
    variance contribution sigma_g^2 V_g, V_g recomputed here from the map; the budget's own scale 0.05 / p95."""
    given = allocation.given.tolerances.as_dict()
    ratio = allocation.ratio
    for k, v in ratio.tolerances.as_dict().items():
        assert v == pytest.approx(ratio.factor * given[k], rel=1e-12)
    assert ratio.factor == pytest.approx(BUDGET / allocation.given.linear_p95, rel=1e-3)  # nearly homogeneous
    moment_map = allocation.given.moment_map
    kinds = np.array(rb.PARAMETER_KINDS)
    shares = []
    for g, sigma in allocation.per_group.tolerances.as_dict().items():
        v = float(np.max(np.sum(moment_map[:, kinds == g] ** 2, axis=1)))
        assert allocation.variance[g] == pytest.approx(v, rel=1e-12)
        shares.append(sigma**2 * v)
    np.testing.assert_allclose(shares, allocation.per_group.factor**2, rtol=1e-9)
    assert not ratio.at_bound and not allocation.per_group.at_bound
    text = allocation.text()
    assert "ratios kept" in text and "per group" in text and "interval" in text


def test_a_budget_beyond_every_bound_leaves_the_groups_at_their_largest_tolerance(arm, reference):
    """With a budget no tolerance the analysis takes can spend, each rule stops at the bounds and says so: the
    ratio rule where the first group reaches its bound, the group rule with every group there."""
    out = allocate(arm, reference, budget=100.0, sigma_lc=1e-3, sigma_m=0.01, n=2, seed=0, workers=1)
    shortest = min(arm.params.l)
    assert out.per_group.tolerances.as_dict() == pytest.approx(
        {"lc": rb.MAX_SIGMA_LENGTH_SHARE * shortest, "m": rb.MAX_SIGMA_FRACTION, "I": 0.0, "l": 0.0})
    assert set(out.per_group.at_bound) == {"lc", "m"} and out.per_group.predicted_p95 < 100.0
    scale = min(rb.MAX_SIGMA_LENGTH_SHARE * shortest / 1e-3, rb.MAX_SIGMA_FRACTION / 0.01)
    assert out.ratio.factor == pytest.approx(scale, rel=1e-12) and len(out.ratio.at_bound) == 1


@pytest.mark.parametrize(("kwargs", "needle"), [
    ({"budget": 0.0}, "budget = 0 N m must be > 0"), ({"budget": -1.0}, "budget"), ({"budget": float("nan")}, "budget"),
    ({"budget": "1"}, "budget"), ({"budget": 0.05, "n": 0}, "n ="),
    ({"budget": 0.05, "sigma_lc": 0.0}, "every standard deviation is 0"),
    ({"budget": 1e-15}, "below the nominal arm's own peak base moment"),
])
def test_bad_budgets_are_a_one_line_error(arm, reference, kwargs, needle):
    """A budget that is not above zero or that the nominal arm alone exceeds, a bad count or no tolerance at all
    is refused with one line naming it."""
    with pytest.raises(SimulationError) as info:
        allocate(arm, reference, **({"sigma_lc": 1e-3, "n": 1} | kwargs), workers=1)
    assert needle in str(info.value) and "\n" not in str(info.value)
