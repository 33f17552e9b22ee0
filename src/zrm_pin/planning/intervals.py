"""Unions of closed intervals (of b or q1 [rad]): merged, intersected and printed."""

from __future__ import annotations

from collections.abc import Iterable

from .._checks import count, finite, reals, shown
from ..errors import PlanningError

__all__ = ["format_intervals", "intersect_intervals", "merge_intervals"]


def merge_intervals(intervals: Iterable[tuple[float, float]], tol: float = 1e-12) -> list[tuple[float, float]]:
    """Return the union of closed intervals ``(lo, hi)`` [rad] as sorted, disjoint pairs.

    Intervals closer than ``tol`` [rad] (>= 0) are joined.

    Raises:
        PlanningError: An interval is not a pair of finite numbers with ``lo <= hi``, or a bad ``tol``.
    """
    gap = finite(tol, "tol")
    if gap < 0:
        raise PlanningError(f"tol = {shown(tol)} rad is negative; give a tolerance >= 0 [rad]")
    items = sorted(_pairs(intervals, "intervals"))
    out: list[tuple[float, float]] = []
    for lo, hi in items:
        if out and lo <= out[-1][1] + gap:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def format_intervals(intervals: Iterable[tuple[float, float]], digits: int = 4) -> str:
    """Return ``"[a, b] U [c, d]"`` for a list of intervals (``"(none)"`` if empty), ``digits`` (0 to 15) decimals."""
    places = count(digits, "digits", 0, PlanningError, maximum=15, what="decimals")
    items = _pairs(intervals, "intervals")
    if not items:
        return "(none)"
    return " U ".join(f"[{lo:.{places}f}, {hi:.{places}f}]" for lo, hi in items)


def intersect_intervals(
    a: Iterable[tuple[float, float]], b: Iterable[tuple[float, float]]
) -> list[tuple[float, float]]:
    """Return the intersection of two unions of closed intervals (sorted, disjoint)."""
    first, second = _pairs(a, "a"), _pairs(b, "b")
    out = []
    for lo1, hi1 in first:
        for lo2, hi2 in second:
            lo, hi = max(lo1, lo2), min(hi1, hi2)
            if lo <= hi:
                out.append((lo, hi))
    return merge_intervals(out)


def _pairs(intervals: Iterable[tuple[float, float]], name: str) -> list[tuple[float, float]]:
    """Return the intervals as a list of float pairs ``lo <= hi``, or say which one is not."""
    if isinstance(intervals, (str, bytes)) or not isinstance(intervals, Iterable):
        raise PlanningError(f"{name} = {shown(intervals)} is not a list of (lo, hi) pairs; give e.g. [(1.7, 2.9)] rad")
    out = []
    for i, item in enumerate(intervals):
        pair = reals(item, f"{name}[{i}]", fix="give a pair (lo, hi) of finite numbers [rad]")
        if pair.shape != (2,):
            raise PlanningError(f"{name}[{i}] = {shown(item)} is not a pair (lo, hi); give two numbers [rad]")
        lo, hi = float(pair[0]), float(pair[1])
        if not lo <= hi:
            raise PlanningError(f"{name}[{i}] = {shown(item)} has lo > hi; give lo <= hi [rad]")
        out.append((lo, hi))
    return out


