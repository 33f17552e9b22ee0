"""Every input check of zrm_pin, once: numbers, counts, points, configurations and per-motor limits.

Each check returns the value in the form the caller computes with, or raises the caller's error class
(a :class:`~zrm_pin.errors.ZrmError` subclass) with one line that names the problem and the fix.
Units are given by the caller and printed in the message.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import PlanningError, ZrmError

#: Largest coordinate [m] or pose constant [rad] taken: the arm is about 1.3 m long (a bound keeps
#: squares and sign products finite).
MAX_INPUT = 1e6

ErrorClass = type[ZrmError]


def shown(value: object) -> str:
    """Return a value as a user reads it in a message: ``0.5`` for ``np.float64(0.5)``, ``[1, 2]`` for arrays."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value)).lower()
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return f"{float(value):.6g}"
    if isinstance(value, np.ndarray) and value.ndim <= 2 and value.size <= 12:
        return shown(value.tolist())
    if isinstance(value, (list, tuple)) and len(value) <= 12:
        return "[" + ", ".join(shown(v) for v in value) + "]"
    if isinstance(value, str):
        return repr(value)
    if value is None:
        return "nothing"
    text = str(value)
    return text if len(text) <= 60 else f"a {type(value).__name__}"


def finite(value: object, name: str, error: ErrorClass = PlanningError, bound: float | None = MAX_INPUT) -> float:
    """Return ``value`` as a finite float (at most ``bound`` in magnitude, when one is given)."""
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise error(f"{name} = {shown(value)} is not a number; give a finite real number") from None
    if not math.isfinite(v):
        raise error(f"{name} = {shown(value)} is not finite; give a finite real number")
    if bound is not None and abs(v) > bound:
        raise error(f"{name} = {shown(value)} is beyond {bound:g}; give a value near the arm's range")
    return v


def positive(value: object, name: str, unit: str, error: ErrorClass) -> float:
    """Return ``value`` as a finite float > 0 [unit] (booleans refused)."""
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise error(f"{name} = {shown(value)} is not a number; give a positive value [{unit}]") from None
    if isinstance(value, bool) or not math.isfinite(v) or v <= 0:
        raise error(f"{name} = {shown(value)} must be finite and > 0 [{unit}]; give a positive value")
    return v


def count(value: object, name: str, minimum: int, error: ErrorClass) -> int:
    """Return ``value`` as an int of at least ``minimum`` (booleans and floats refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise error(f"{name} = {shown(value)} must be an integer >= {minimum}; give a larger count")
    return int(value)


def point(value: ArrayLike) -> tuple[float, float]:
    """Return one end-effector point ``(x, y)`` [m] as floats."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise PlanningError(f"point {shown(value)} is not a pair of numbers; give (x, y) [m]") from None
    if arr.shape != (2,):
        raise PlanningError(f"point {shown(value)} has shape {arr.shape}; give one point (x, y) [m]")
    if not np.all(np.isfinite(arr)):
        raise PlanningError(f"point {shown(value)} is not finite; give finite (x, y) [m]")
    if np.abs(arr).max() > MAX_INPUT:
        raise PlanningError(f"point {shown(value)} is beyond {MAX_INPUT:g} m; give a point near the arm")
    return float(arr[0]), float(arr[1])


def configurations(q: ArrayLike) -> NDArray[np.float64]:
    """Return configurations of shape (..., 3) [rad] as a float array (values unchecked: vectorized maths)."""
    qa = np.asarray(q, dtype=float)
    if qa.shape[-1:] != (3,):
        raise PlanningError(f"q has shape {qa.shape}; give configurations of shape (..., 3) [rad]")
    return qa


def configuration(q: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return one finite configuration ``[q1, q2, q3]`` [rad] as a new array."""
    try:
        qa = np.asarray(q, dtype=float).copy()
    except (TypeError, ValueError):
        raise PlanningError(f"{name} = {shown(q)} is not three numbers; give [q1, q2, q3] [rad]") from None
    if qa.shape != (3,):
        raise PlanningError(f"{name} has shape {qa.shape}; give [q1, q2, q3] [rad]")
    if not np.all(np.isfinite(qa)):
        raise PlanningError(f"{name} = {shown(q)} is not finite; give finite angles [rad]")
    return qa


def per_motor(value: object, name: str, unit: str, error: ErrorClass) -> NDArray[np.float64]:
    """Return three finite positive limits [unit], one per motor (a scalar applies to all three)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name} = {shown(value)} is not numeric; give three positive limits [{unit}]") from None
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,):
        raise error(f"{name} has shape {arr.shape}; give three limits [{unit}], one per motor")
    bad = ~(np.isfinite(arr) & (arr > 0))
    if np.any(bad):
        j = int(np.argmax(bad))
        raise error(f"{name}[{j}] = {shown(arr[j])} must be finite and > 0 [{unit}]; give a positive limit")
    return arr
