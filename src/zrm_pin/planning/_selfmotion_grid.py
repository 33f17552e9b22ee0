"""The closed form of a point's self-motion (Eq. 17) evaluated at alpha1 values, for :mod:`zrm_pin.selfmotion`.

Private to :mod:`zrm_pin.planning.selfmotion`: the grid machinery of the sampled self-motion. For a point
``(x, y)`` [m] and alpha1 [rad] it gives ``c`` (the cosine of ``alpha2 + arg w``), alpha2 [rad], ``q`` [rad]
and ``b`` [rad] on a branch:

* vectorized over an alpha1 grid (:func:`branch_eval`, :func:`grid_common`), from the point-independent
  terms the arm holds (:class:`~zrm_pin.arm.Alpha1Grid`, :meth:`~zrm_pin.arm.Arm.alpha1_grid`), with the
  exact turning points (``|c| = 1``) inserted (:func:`alpha1_grid`, :func:`_insert_turning`) and the slack
  of the limits on the grid (:func:`slack_on_grid`) computed to the bit as
  :meth:`~zrm_pin.limits.Limits.slack_relative` does;
* at one alpha1 with scalar math, for root finding (:func:`branch_scalar`, :func:`cos_scalar`,
  :func:`slack_scalar`).

Conventions are those of :mod:`zrm_pin.planning.kinematics`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from ..arm import Alpha1Grid
from ..limits import TWO_PI, Limits
from ..model.chain import chain_tip

if TYPE_CHECKING:
    from ..arm import Arm


def cos_scalar(lengths: tuple[float, ...], r2: float, a1: float) -> float:
    """Return ``c = (r^2 - l1^2 - l5^2 - l9^2 + 2 l1 l5 cos a1) / (2 l9 |w|)`` at one alpha1 (scalar math).

    ``lengths`` are ``(l1, l5, l9)`` [m], ``r2`` the point's squared radius [m^2].
    """
    l1, l5, l9 = lengths
    ca = math.cos(a1)
    wx, wy = l1 * ca - l5, l1 * math.sin(a1)
    return (r2 - l1**2 - l5**2 - l9**2 + 2 * l1 * l5 * ca) / (2 * l9 * math.hypot(wx, wy))


def branch_scalar(
    arm: Arm, pt: tuple[float, float], a1: float, sign: int
) -> tuple[float, float, tuple[float, float, float], float]:
    """Return ``(c, alpha2, q, b)`` of :func:`branch_eval` at one alpha1, with math (same expressions)."""
    l1, l5, l9, lam1, lam2, lam3 = arm.scalars
    x, y = pt
    ca, sa = math.cos(a1), math.sin(a1)
    wx, wy = l1 * ca - l5, l1 * sa
    c = (x * x + y * y - l1**2 - l5**2 - l9**2 + 2 * l1 * l5 * ca) / (2 * l9 * math.hypot(wx, wy))
    if c != c:  # NaN (degenerate w = 0): let numpy produce what the array path gives
        cc, a2a, qa, ba = branch_eval(arm, pt, np.array(a1), sign)
        return float(cc), float(a2a), (float(qa[0]), float(qa[1]), float(qa[2])), float(ba)
    a2 = (sign * math.acos(min(max(c, -1.0), 1.0)) - math.atan2(wy, wx)) % TWO_PI
    a12 = a1 + a2
    vx, vy = chain_tip((l1, l5, l9), (1.0, ca, -math.cos(a12)), (0.0, sa, -math.sin(a12)))  # tip at q1 = 0
    q1 = math.atan2(y, x) - math.atan2(vy, vx)
    q1 = math.pi - (math.pi - q1) % TWO_PI
    q2 = q1 + a1
    q3 = q2 + a2 - math.pi
    return c, a2, (q1, q2, q3), q1 * lam1 + q2 * lam2 + q3 * lam3


def slack_scalar(limits: Limits, alpha1: float, alpha2: float) -> float:
    """Return :meth:`Limits.slack_relative` for one pair of angles (math instead of numpy)."""
    a1, a2 = alpha1 % TWO_PI, alpha2 % TWO_PI
    m = limits.margin
    (lo1, hi1), (lo2, hi2) = limits.alpha1, limits.alpha2
    r1, r2, r12 = a1 % math.pi, a2 % math.pi, (a1 + a2) % math.pi
    return min(a1 - lo1, hi1 - a1, a2 - lo2, hi2 - a2, min(r1, math.pi - r1) - m, min(r2, math.pi - r2) - m,
               min(r12, math.pi - r12) - m)


def _insert_turning(arm: Arm, base: Alpha1Grid, extra: list[float]) -> tuple[Alpha1Grid, NDArray[np.bool_]]:
    """Return the grid arrays with the turning points ``extra`` inserted in order, and the mask of them."""
    a1 = base.a1
    lengths = (arm.l1, arm.l5, arm.l9)
    ext = np.sort(np.array(extra))
    pos = np.searchsorted(a1, ext).tolist()
    n = a1.size
    # the usual case: every turning point lies strictly between two grid values and they differ
    fresh = all(0 < p < n and a1[p - 1] < e < a1[p] for p, e in zip(pos, ext.tolist(), strict=True))
    if not fresh or np.any(np.diff(ext) == 0):
        grid = np.unique(np.concatenate([a1, ext]))
        turning: NDArray[np.bool_] = np.zeros(grid.shape, dtype=bool)
        turning[np.searchsorted(grid, ext)] = True
        return Alpha1Grid.at(lengths, grid, arm.limits), turning
    ins = Alpha1Grid.at(lengths, ext, arm.limits)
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
    return Alpha1Grid._make(merged), turning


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


def slack_on_grid(limits: Limits, g: Alpha1Grid, a2: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return :meth:`Limits.slack_relative` on a grid from its alpha1 part (held by the arm), to the bit.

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


def branch_eval(
    arm: Arm, pt: tuple[float, float], a1: NDArray[np.float64] | Alpha1Grid, sign: int,
    turning: NDArray[np.bool_] | None = None, common: tuple[NDArray[np.float64], ...] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(c, alpha2, q, b)`` on a branch at alpha1 values (c clipped into [-1, 1] for alpha2).

    ``a1`` is an array of alpha1 values [rad] or their :class:`~zrm_pin.arm.Alpha1Grid`.
    ``turning`` marks samples that are exact turning points: there ``c`` is
    set to +-1 so that both branches meet in exactly the same pose.
    ``common`` is :func:`grid_common` of ``a1`` (the part both branches share), if already known.
    """
    x, y = pt
    if common is None:
        common = grid_common((arm.l1, arm.l5, arm.l9), pt, a1, turning)
    if isinstance(a1, Alpha1Grid):
        a1 = a1.a1
    c, argw, ca, sa, acos = common
    a2 = _mod_2pi_from_minus_2pi(sign * acos - argw)  # arccos in [0, pi], arg w in (-pi, pi]
    a12 = a1 + a2
    vx, vy = chain_tip((arm.l1, arm.l5, arm.l9), (1.0, ca, -np.cos(a12)), (0.0, sa, -np.sin(a12)))  # tip at q1 = 0
    q1 = math.atan2(y, x) - np.arctan2(vy, vx)
    q1 = math.pi - np.mod(math.pi - q1, TWO_PI)  # into (-pi, pi]
    q = np.empty(np.shape(q1) + (3,))
    q[..., 0] = q1
    q[..., 1] = q1 + a1
    q[..., 2] = q[..., 1] + a2 - math.pi
    return c, a2, q, q @ arm.lam


def grid_common(
    lengths: tuple[float, float, float], pt: tuple[float, float], a1: NDArray[np.float64] | Alpha1Grid,
    turning: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.float64], ...]:
    """Return what both branches of :func:`branch_eval` share at alpha1 values, for lengths ``(l1, l5, l9)`` [m].

    That is ``(c, arg w, cos a1, sin a1, arccos c)``, with ``c`` set to +-1 at
    the ``turning`` samples and clipped into [-1, 1] for the arccos.
    """
    x, y = pt
    l1, l5, l9 = lengths
    g = a1 if isinstance(a1, Alpha1Grid) else Alpha1Grid.at(lengths, a1)
    # the expressions of cos_scalar, with the alpha1 terms computed once
    c = (x * x + y * y - l1**2 - l5**2 - l9**2 + g.num) / g.den
    if turning is not None:
        c = np.where(turning, np.sign(c), c)
    return c, g.argw, g.ca, g.sa, np.arccos(np.clip(c, -1.0, 1.0))


def alpha1_grid(arm: Arm, pt: tuple[float, float], n: int) -> tuple[Alpha1Grid, NDArray[np.bool_]]:
    """Return an alpha1 grid over the limits with the exact turning points (|c| = 1) inserted, and their mask.

    The grid comes as its :class:`~zrm_pin.arm.Alpha1Grid`; the evenly spaced part is the arm's
    (:meth:`~zrm_pin.arm.Arm.alpha1_grid`).
    """
    base = arm.alpha1_grid(n)
    a1 = base.a1
    r2 = pt[0] ** 2 + pt[1] ** 2
    l1, l5, l9 = arm.l1, arm.l5, arm.l9
    lengths = arm.scalars[:3]
    c = (r2 - l1**2 - l5**2 - l9**2 + base.num) / base.den
    extra = []
    for target in (1.0, -1.0):
        g = c - target
        for k in np.nonzero(g[:-1] * g[1:] < 0)[0]:
            extra.append(
                brentq(lambda a, t=target: cos_scalar(lengths, r2, a) - t,
                       a1[k], a1[k + 1], xtol=1e-15, rtol=8.9e-16)
            )
    if not extra:
        return base, np.zeros(a1.shape, dtype=bool)
    return _insert_turning(arm, base, extra)

