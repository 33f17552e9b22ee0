"""Tests of zrm_pin.planning.intervals: unions of closed intervals, merged, intersected and printed."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from zrm_pin.planning.intervals import format_intervals, intersect_intervals, merge_intervals

# ends on a 0.01 grid: merge_intervals joins intervals less than its tolerance (1e-12) apart, by design
_INTERVAL = st.tuples(st.integers(-1000, 1000), st.integers(0, 500)).map(lambda t: (t[0] / 100, (t[0] + t[1]) / 100))
_GRID = np.linspace(-11.0, 16.0, 5401)


def _member(intervals: list[tuple[float, float]], x: np.ndarray) -> np.ndarray:
    """Brute force: whether each x lies in any interval."""
    return np.any([(lo <= x) & (x <= hi) for lo, hi in intervals] or [np.zeros(x.shape, bool)], axis=0)


@settings(max_examples=200, deadline=None)
@given(st.lists(_INTERVAL, max_size=8))
def test_merge_is_the_same_set_sorted_and_disjoint(intervals):
    """merge_intervals keeps every point of the union (brute force on a grid) and returns sorted, disjoint intervals."""
    merged = merge_intervals(intervals)
    np.testing.assert_array_equal(_member(merged, _GRID), _member(intervals, _GRID))
    assert all(a[1] < b[0] for a, b in zip(merged, merged[1:], strict=False))


@settings(max_examples=200, deadline=None)
@given(st.lists(_INTERVAL, max_size=6), st.lists(_INTERVAL, max_size=6))
def test_intersection_is_the_common_set(a, b):
    """intersect_intervals holds exactly the points in both unions (brute force on a grid)."""
    both = intersect_intervals(merge_intervals(a), merge_intervals(b))
    np.testing.assert_array_equal(_member(both, _GRID), _member(a, _GRID) & _member(b, _GRID))


def test_format_intervals():
    """Intervals print as a union with four decimals, and no interval as (none)."""
    assert format_intervals([(1.0, 2.0), (3.25, 4.5)]) == "[1.0000, 2.0000] U [3.2500, 4.5000]"
    assert format_intervals([]) == "(none)"
