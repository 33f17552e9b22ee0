"""The closed form of a point's self-motion (Eq. 17) evaluated at alpha1 values, for :mod:`zrm_pin.selfmotion`.

Private: the grid machinery of the sampled self-motion. For a point ``(x, y)`` [m] and alpha1 [rad] it gives
``c`` (the cosine of ``alpha2 + arg w``), alpha2 [rad], ``q`` [rad] and ``b`` [rad] on a branch:

* vectorized over an alpha1 grid (:func:`_branch_eval`, :func:`_grid_common`), from the point-independent
  arrays of the grid (:class:`_GridArrays`, :func:`_grid_arrays`; those of the evenly spaced grid over the
  limits cached by :func:`_grid_base`), with the exact turning points (``|c| = 1``) inserted
  (:func:`_alpha1_grid`, :func:`_insert_turning`) and the slack of the limits on the grid
  (:func:`_slack_on_grid`) computed to the bit as :meth:`~zrm_pin.kinematics.Limits.slack_relative` does;
* at one alpha1 with scalar math, for root finding (:func:`_branch_scalar`, :func:`_cos_scalar`,
  :func:`_slack_scalar`).

Conventions are those of :mod:`zrm_pin.kinematics`.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from .kinematics import TWO_PI, Limits, _dist_to_multiple, _lengths, plane_normal
from .parameters import Params


@functools.lru_cache(maxsize=64)
def _scalar_constants(params: Params) -> tuple[float, ...]:
    """Return ``(l1, l5, l9, lambda1, lambda2, lambda3)`` as floats (for the scalar fast paths)."""
    lam = plane_normal(params)
    return (*(float(v) for v in _lengths(params)), *(float(v) for v in lam))


def _cos_scalar(params: Params, r2: float, a1: float) -> float:
    """Return ``c = (r^2 - l1^2 - l5^2 - l9^2 + 2 l1 l5 cos a1) / (2 l9 |w|)`` at one alpha1 (scalar math)."""
    l1, l5, l9 = _scalar_constants(params)[:3]
    ca = math.cos(a1)
    wx, wy = l1 * ca - l5, l1 * math.sin(a1)
    return (r2 - l1**2 - l5**2 - l9**2 + 2 * l1 * l5 * ca) / (2 * l9 * math.hypot(wx, wy))


def _branch_scalar(
    params: Params, pt: tuple[float, float], a1: float, sign: int, consts: tuple[float, ...] | None = None
) -> tuple[float, float, tuple[float, float, float], float]:
    """Return ``(c, alpha2, q, b)`` of :func:`_branch_eval` at one alpha1, with math (same expressions).

    ``consts`` is :func:`_scalar_constants` of ``params``, if already at hand.
    """
    l1, l5, l9, lam1, lam2, lam3 = _scalar_constants(params) if consts is None else consts
    x, y = pt
    ca, sa = math.cos(a1), math.sin(a1)
    wx, wy = l1 * ca - l5, l1 * sa
    c = (x * x + y * y - l1**2 - l5**2 - l9**2 + 2 * l1 * l5 * ca) / (2 * l9 * math.hypot(wx, wy))
    if c != c:  # NaN (degenerate w = 0): let numpy produce what the array path gives
        cc, a2a, qa, ba = _branch_eval(params, pt, np.array(a1), sign)
        return float(cc), float(a2a), (float(qa[0]), float(qa[1]), float(qa[2])), float(ba)
    a2 = (sign * math.acos(min(max(c, -1.0), 1.0)) - math.atan2(wy, wx)) % TWO_PI
    a12 = a1 + a2
    vx = l1 - l5 * ca + l9 * math.cos(a12)
    vy = -l5 * sa + l9 * math.sin(a12)
    q1 = math.atan2(y, x) - math.atan2(vy, vx)
    q1 = math.pi - (math.pi - q1) % TWO_PI
    q2 = q1 + a1
    q3 = q2 + a2 - math.pi
    return c, a2, (q1, q2, q3), q1 * lam1 + q2 * lam2 + q3 * lam3


def _slack_scalar(limits: Limits, alpha1: float, alpha2: float) -> float:
    """Return :meth:`Limits.slack_relative` for one pair of angles (math instead of numpy)."""
    a1, a2 = alpha1 % TWO_PI, alpha2 % TWO_PI
    m = limits.margin
    (lo1, hi1), (lo2, hi2) = limits.alpha1, limits.alpha2
    r1, r2, r12 = a1 % math.pi, a2 % math.pi, (a1 + a2) % math.pi
    return min(a1 - lo1, hi1 - a1, a2 - lo2, hi2 - a2, min(r1, math.pi - r1) - m, min(r2, math.pi - r2) - m,
               min(r12, math.pi - r12) - m)


class _GridArrays(NamedTuple):
    """What a self-motion grid of alpha1 values holds independently of the point (see :func:`_grid_arrays`)."""

    a1: NDArray[np.float64]
    ca: NDArray[np.float64]
    sa: NDArray[np.float64]
    argw: NDArray[np.float64]
    num: NDArray[np.float64]
    den: NDArray[np.float64]
    vx0: NDArray[np.float64]
    vy0: NDArray[np.float64]
    a1m: NDArray[np.float64] | None
    slack1: NDArray[np.float64] | None


def _grid_arrays(params: Params, a1: NDArray[np.float64], limits: Limits | None = None) -> _GridArrays:
    """Return the point-independent arrays of the self-motion closed form at alpha1 values.

    They are ``cos a1``, ``sin a1``, ``arg w``, the alpha1 term ``2 l1 l5 cos a1`` of the numerator and the
    denominator ``2 l9 |w|`` of ``c``, the alpha1 parts ``l1 - l5 cos a1`` and ``-l5 sin a1`` of ``v``, and,
    with ``limits``, ``alpha1 mod 2 pi`` and the alpha1 part of :meth:`Limits.slack_relative` [rad]. Each is
    the expression the per-point code used to evaluate, so results are unchanged to the bit.
    """
    l1, l5, l9 = _lengths(params)
    ca, sa = np.cos(a1), np.sin(a1)
    wx, wy = l1 * ca - l5, l1 * sa
    a1m = slack1 = None
    if limits is not None:
        a1m = np.mod(a1, TWO_PI)
        slack1 = np.minimum(np.minimum(a1m - limits.alpha1[0], limits.alpha1[1] - a1m),
                            _dist_to_multiple(a1m, math.pi) - limits.margin)
    return _GridArrays(a1, ca, sa, np.arctan2(wy, wx), 2 * l1 * l5 * ca, 2 * l9 * np.hypot(wx, wy),
                       l1 - l5 * ca, -l5 * sa, a1m, slack1)


@functools.lru_cache(maxsize=16)
def _grid_base(params: Params, limits: Limits, n: int) -> _GridArrays:
    """Return :func:`_grid_arrays` of the evenly spaced alpha1 grid of ``n`` samples over the limits (read-only)."""
    out = _grid_arrays(params, np.linspace(*limits.alpha1, n), limits)
    for arr in out:
        if arr is not None:  # every field is there: the limits were given
            arr.flags.writeable = False
    return out


def _insert_turning(
    params: Params, limits: Limits, base: _GridArrays, extra: list[float]
) -> tuple[_GridArrays, NDArray[np.bool_]]:
    """Return the grid arrays with the turning points ``extra`` inserted in order, and the mask of them."""
    a1 = base.a1
    ext = np.sort(np.array(extra))
    pos = np.searchsorted(a1, ext).tolist()
    n = a1.size
    # the usual case: every turning point lies strictly between two grid values and they differ
    fresh = all(0 < p < n and a1[p - 1] < e < a1[p] for p, e in zip(pos, ext.tolist(), strict=True))
    if not fresh or np.any(np.diff(ext) == 0):
        grid = np.unique(np.concatenate([a1, ext]))
        turning: NDArray[np.bool_] = np.zeros(grid.shape, dtype=bool)
        turning[np.searchsorted(grid, ext)] = True
        return _grid_arrays(params, grid, limits), turning
    ins = _grid_arrays(params, ext, limits)
    cuts = [0, *pos, n]
    merged: list[NDArray[np.float64] | None] = []
    for b_arr, e_arr in zip(base, ins, strict=True):
        if b_arr is None or e_arr is None:  # a field of the limits, and base was built without them
            merged.append(None)
            continue
        parts = [b_arr[cuts[0]:cuts[1]]]
        for k in range(len(pos)):
            parts.append(e_arr[k:k + 1])
            parts.append(b_arr[cuts[k + 1]:cuts[k + 2]])
        merged.append(np.concatenate(parts))
    turning = np.zeros(n + len(pos), dtype=bool)
    turning[np.array(pos) + np.arange(len(pos))] = True
    return _GridArrays._make(merged), turning


@functools.lru_cache(maxsize=64)
def _plane_normal_cached(params: Params) -> NDArray[np.float64]:
    """Return :func:`plane_normal` (read-only, for the inner loops)."""
    lam = plane_normal(params)
    lam.flags.writeable = False
    return lam


def _mod_pi_below_4pi(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``np.mod(t, pi)`` for angles in ``[0, 4 pi)`` (or NaN), exactly, with two exact subtractions.

    ``t - 2 pi`` on ``[2 pi, 4 pi)`` and ``r - pi`` on ``[pi, 2 pi)`` are exact (Sterbenz), and so is the
    remainder ``np.mod`` returns: the two agree to the bit.
    """
    r = np.where(t >= TWO_PI, t - TWO_PI, t)
    return np.where(r >= math.pi, r - math.pi, r)


def _mod_2pi_from_minus_2pi(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``np.mod(t, 2 pi)`` for angles in ``[-2 pi, 2 pi)`` (or NaN), exactly, with one addition.

    On ``[-2 pi, 0)`` ``np.mod`` adds ``2 pi`` to the exact remainder ``t`` (rounded once, as here); on
    ``[0, 2 pi)`` it returns ``t``, and ``-0.0`` as ``+0.0`` (hence ``t + 0.0``).
    """
    return np.where(t < 0.0, t + TWO_PI, t + 0.0)


def _slack_on_grid(limits: Limits, g: _GridArrays, a2: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return :meth:`Limits.slack_relative` on a grid from its cached alpha1 part, to the bit.

    ``a2`` must lie in ``[0, 2 pi]`` (as ``np.mod`` returns it) or be NaN; ``g.a1m`` is in ``[0, 2 pi)``.
    """
    assert g.a1m is not None and g.slack1 is not None
    a2m = np.where(a2 >= TWO_PI, a2 - TWO_PI, a2)  # np.mod(a2, 2 pi) on [0, 2 pi]
    m = limits.margin
    s = np.minimum(g.slack1, np.minimum(a2m - limits.alpha2[0], limits.alpha2[1] - a2m))
    r = _mod_pi_below_4pi(a2m)
    s = np.minimum(s, np.minimum(r, math.pi - r) - m)  # P-U-W-S
    r = _mod_pi_below_4pi(g.a1m + a2m)
    return np.minimum(s, np.minimum(r, math.pi - r) - m)  # O-P-U-T


def _branch_eval(
    params: Params, pt: tuple[float, float], a1: NDArray[np.float64] | _GridArrays, sign: int,
    turning: NDArray[np.bool_] | None = None, common: tuple[NDArray[np.float64], ...] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(c, alpha2, q, b)`` on a branch at alpha1 values (c clipped into [-1, 1] for alpha2).

    ``a1`` is an array of alpha1 values [rad] or their :class:`_GridArrays`.
    ``turning`` marks samples that are exact turning points: there ``c`` is
    set to +-1 so that both branches meet in exactly the same pose.
    ``common`` is :func:`_grid_common` of ``a1`` (the part both branches share), if already known.
    """
    x, y = pt
    if common is None:
        common = _grid_common(params, pt, a1, turning)
    if isinstance(a1, _GridArrays):
        a1 = a1.a1
    c, argw, _, _, acos, vx0, vy0 = common
    a2 = _mod_2pi_from_minus_2pi(sign * acos - argw)  # arccos in [0, pi], arg w in (-pi, pi]
    l9 = _lengths(params)[2]
    a12 = a1 + a2
    vx, vy = vx0 + l9 * np.cos(a12), vy0 + l9 * np.sin(a12)
    q1 = math.atan2(y, x) - np.arctan2(vy, vx)
    q1 = math.pi - np.mod(math.pi - q1, TWO_PI)  # into (-pi, pi]
    q = np.empty(np.shape(q1) + (3,))
    q[..., 0] = q1
    q[..., 1] = q1 + a1
    q[..., 2] = q[..., 1] + a2 - math.pi
    return c, a2, q, q @ _plane_normal_cached(params)


def _grid_common(
    params: Params, pt: tuple[float, float], a1: NDArray[np.float64] | _GridArrays,
    turning: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.float64], ...]:
    """Return what both branches of :func:`_branch_eval` share at alpha1 values.

    That is ``(c, arg w, cos a1, sin a1, arccos c, l1 - l5 cos a1, -l5 sin a1)``, with ``c`` set to +-1 at
    the ``turning`` samples and clipped into [-1, 1] for the arccos.
    """
    x, y = pt
    l1, l5, l9 = _lengths(params)
    g = a1 if isinstance(a1, _GridArrays) else _grid_arrays(params, np.asarray(a1, dtype=float))
    # the expressions of _cos_scalar, with the alpha1 terms computed once
    c = (x * x + y * y - l1**2 - l5**2 - l9**2 + g.num) / g.den
    if turning is not None:
        c = np.where(turning, np.sign(c), c)
    return c, g.argw, g.ca, g.sa, np.arccos(np.clip(c, -1.0, 1.0)), g.vx0, g.vy0


def _alpha1_grid(
    params: Params, pt: tuple[float, float], limits: Limits, n: int
) -> tuple[_GridArrays, NDArray[np.bool_]]:
    """Return an alpha1 grid over the limits with the exact turning points (|c| = 1) inserted, and their mask.

    The grid comes as its :class:`_GridArrays`; those of the evenly spaced part are cached per parameter
    set, limits and ``n``.
    """
    base = _grid_base(params, limits, n)
    a1 = base.a1
    r2 = pt[0] ** 2 + pt[1] ** 2
    l1, l5, l9 = _lengths(params)
    c = (r2 - l1**2 - l5**2 - l9**2 + base.num) / base.den
    extra = []
    for target in (1.0, -1.0):
        g = c - target
        for k in np.nonzero(g[:-1] * g[1:] < 0)[0]:
            extra.append(
                brentq(lambda a, t=target: _cos_scalar(params, r2, a) - t,
                       a1[k], a1[k + 1], xtol=1e-15, rtol=8.9e-16)
            )
    if not extra:
        return base, np.zeros(a1.shape, dtype=bool)
    return _insert_turning(params, limits, base, extra)

