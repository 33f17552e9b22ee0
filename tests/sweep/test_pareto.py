"""Tests of zrm_pin.sweep.pareto: the fronts against a brute-force O(n^2) dominance check."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.sweep.pareto import dominated_by, dominates, pareto_front


def _brute_front(costs: np.ndarray) -> list[int]:
    """The non-dominated rows by checking every pair (rows with a NaN on no front, dominating nothing)."""
    ok = [i for i in range(len(costs)) if not np.any(np.isnan(costs[i]))]
    front = []
    for i in ok:
        if not any(np.all(costs[j] <= costs[i]) and np.any(costs[j] < costs[i]) for j in ok if j != i):
            front.append(i)
    return front


@pytest.mark.parametrize("k", [1, 2, 3, 4])
@pytest.mark.parametrize("seed", range(12))
def test_front_matches_the_brute_force_check(k, seed):
    """On random costs with ties (rounded values), repeated rows and NaNs, the front is the brute force's."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 80))
    costs = np.round(rng.normal(size=(n, k)), int(rng.integers(0, 3)))
    if n > 3:
        costs[rng.integers(0, n)] = costs[0]  # a repeated row
        costs[rng.integers(0, n), rng.integers(0, k)] = np.nan
    assert pareto_front(costs).tolist() == _brute_front(costs)


@pytest.mark.parametrize("seed", range(6))
def test_dominated_by_lists_exactly_the_rows_that_dominate(seed):
    """dominated_by(costs, i) is the set of rows j with dominates(costs[j], costs[i]), and it is empty exactly for
    the rows on the front."""
    rng = np.random.default_rng(100 + seed)
    costs = np.round(rng.normal(size=(40, 2)), 1)
    front = set(pareto_front(costs).tolist())
    for i in range(len(costs)):
        expected = [j for j in range(len(costs)) if dominates(costs[j], costs[i])]
        assert dominated_by(costs, i).tolist() == expected
        assert (not expected) == (i in front)


def test_a_row_of_nans_is_on_no_front_and_an_all_nan_set_has_none():
    """Infeasible designs (NaN figures) are on no front; with no feasible design the front is empty."""
    costs = np.array([[1.0, 2.0], [np.nan, 0.0], [2.0, 1.0]])
    assert pareto_front(costs).tolist() == [0, 2]
    assert pareto_front(np.full((3, 2), np.nan)).tolist() == []
    assert dominated_by(costs, 1).tolist() == []


def test_costs_of_the_wrong_shape_are_refused():
    """A flat list of costs is refused with a message saying the shape wanted."""
    with pytest.raises(ValueError, match="one row per design"):
        pareto_front([1.0, 2.0])
