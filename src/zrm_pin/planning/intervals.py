"""Unions of closed intervals (of b or q1 [rad]): merged, intersected and printed."""

from __future__ import annotations

__all__ = ["format_intervals", "intersect_intervals", "merge_intervals"]


def merge_intervals(intervals: list[tuple[float, float]], tol: float = 1e-12) -> list[tuple[float, float]]:
    """Return the union of closed intervals as sorted, disjoint ``(lo, hi)`` pairs."""
    items = sorted((float(a), float(b)) for a, b in intervals)
    out: list[tuple[float, float]] = []
    for lo, hi in items:
        if out and lo <= out[-1][1] + tol:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def format_intervals(intervals: list[tuple[float, float]], digits: int = 4) -> str:
    """Return ``"[a, b] U [c, d]"`` for a list of intervals (``"(none)"`` if empty)."""
    if not intervals:
        return "(none)"
    return " U ".join(f"[{lo:.{digits}f}, {hi:.{digits}f}]" for lo, hi in intervals)


def intersect_intervals(
    a: list[tuple[float, float]], b: list[tuple[float, float]]
) -> list[tuple[float, float]]:
    """Return the intersection of two unions of closed intervals (sorted, disjoint)."""
    out = []
    for lo1, hi1 in a:
        for lo2, hi2 in b:
            lo, hi = max(lo1, lo2), min(hi1, hi2)
            if lo <= hi:
                out.append((lo, hi))
    return merge_intervals(out)
