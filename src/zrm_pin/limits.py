"""The relative angles of the arm (Eq. 15) and its joint limits (Eq. 20).

Conventions (angles [rad]):

* ``q = [q1, q2, q3]`` are the absolute angles of the link sets 1-4-6, 2-5-8 and 3-7-9, measured
  counter-clockwise from the base x axis.
* Relative angles (Eq. 15): ``alpha1 = q2 - q1``, ``alpha2 = q3 - q2 + pi``. ``alpha2 = pi`` means link 9
  lies in line with link 5 (arm stretched); ``alpha1 = pi`` means link 5 points back along link 1.
* Parallelogram singularities. O-P-R-Q is flat when ``alpha1`` is 0 or pi; O-P-U-T is flat when
  ``q3 - q1 = alpha1 + alpha2 - pi`` is 0 or pi (mod 2 pi); P-U-W-S is flat when ``q3 - q2 = alpha2 - pi``
  is 0 or pi, i.e. ``alpha2`` in {0, pi, 2 pi}. :meth:`Limits.admits` keeps all three at least ``margin``
  away from flat, besides checking the alpha limits. Every band is bounded by straight lines in
  (alpha1, alpha2), so the admissible set is a union of convex pieces that no motion crosses
  (:mod:`zrm_pin.planning.pieces`).

Default limits (:data:`DEFAULT_LIMITS`): ``alpha1`` in ``[0.2, pi - 0.2]``, ``alpha2`` in
``[0.2, pi - 0.2]``, margin 0.1 rad. Reason: the paper does not print its joint limits, so they were chosen
to be mechanically plausible and to reproduce the paper's statements. They keep every parallelogram at least
0.1 rad (about 6 deg) from flat, keep O-P-R-Q 0.2 rad from flat and let link 9 fold on one side of link 5
only (``alpha2 < pi``, the arm never passes through the stretched, singular ``alpha2 = pi``). With them
``b = 2.4`` rad lies in the b ranges of both A and B, and the configurations of A on the planes A and B share
have ``q1`` in about ``[1.59, 1.91]`` rad: the paper's "reachable if the initial angle q1 is between 1.6 and
1.9 rad" (A is the initial point of Section V). The result is insensitive to the exact numbers: upper limits
between 2.85 and 3.0 rad give ``[1.58..1.63, 1.89..1.91]``. B's own ``q1`` can never exceed 1.754 rad in any
configuration, so the paper's 1.6-1.9 cannot be B's ``q1``. The O-P-U-T band (``alpha1 + alpha2`` within
0.1 rad of pi) cuts the default box into two pieces, ``alpha1 + alpha2`` below and above pi; A and B lie in
the upper one on all their common planes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import broadcast, configuration, configurations, finite, flag, reals, shown
from .errors import PlanningError

__all__ = ["DEFAULT_LIMITS", "TWO_PI", "LimitBreach", "Limits", "angles_from_relative", "distance_to_multiple",
           "relative_angles"]

TWO_PI = 2.0 * math.pi


def relative_angles(q: ArrayLike, wrap: bool = False) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(alpha1, alpha2) = (q2 - q1, q3 - q2 + pi)`` (Eq. 15) [rad].

    Args:
        q: Absolute angles, shape (..., 3) [rad].
        wrap: If true, reduce both angles to ``[0, 2 pi)``.
    """
    qa = configurations(q)
    wrap = flag(wrap, "wrap", meaning="reduce both angles to [0, 2 pi)")
    a1 = qa[..., 1] - qa[..., 0]
    a2 = qa[..., 2] - qa[..., 1] + math.pi
    if wrap:
        a1, a2 = np.mod(a1, TWO_PI), np.mod(a2, TWO_PI)
    return a1, a2


def angles_from_relative(q1: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.float64]:
    """Return ``q = [q1, q1 + alpha1, q1 + alpha1 + alpha2 - pi]`` with shape (..., 3) [rad].

    The three take any shapes that broadcast together.
    """
    q1, a1, a2 = broadcast(("q1", q1), ("alpha1", alpha1), ("alpha2", alpha2))
    q2 = q1 + a1
    return np.stack([q1, q2, q2 + a2 - math.pi], axis=-1)


def distance_to_multiple(t: ArrayLike, period: float) -> NDArray[np.float64]:
    """Return the distance of angles ``t`` [rad] to the nearest multiple of ``period`` [rad] (> 0)."""
    p = finite(period, "period")
    if not p > 0:
        raise PlanningError(f"period = {shown(period)} rad must be > 0; give e.g. pi rad")
    return _distance_to_multiple(reals(t, "t"), p)


def _distance_to_multiple(t: ArrayLike, period: float) -> NDArray[np.float64]:
    """:func:`distance_to_multiple` without the checks (NaN gives NaN), for the vectorized internals."""
    r = np.mod(t, period)
    return np.minimum(r, period - r)


class LimitBreach(NamedTuple):
    """The first limit a configuration breaks (:meth:`Limits.breach`), as pink's ``NotWithinConfigurationLimits``.

    Attributes:
        joint: A relative angle (``"alpha1"``, ``"alpha2"``) or a parallelogram (``"O-P-R-Q"``, ``"P-U-W-S"``,
            ``"O-P-U-T"``).
        value: The relative angle, or the parallelogram's angle modulo pi [rad].
        lower: Its least admissible value [rad] (for a parallelogram, the margin).
        upper: Its largest admissible value [rad] (for a parallelogram, pi minus the margin).
    """

    joint: str
    value: float
    lower: float
    upper: float

    @property
    def text(self) -> str:
        """One line saying what is broken (:meth:`Limits.violation`)."""
        if self.joint.startswith("alpha"):
            if self.value < self.lower:
                return f"{self.joint} = {self.value:.4f} below its lower limit {self.lower:.4f} rad"
            return f"{self.joint} = {self.value:.4f} above its upper limit {self.upper:.4f} rad"
        return f"parallelogram {self.joint} within the margin of flat"


@dataclass(frozen=True)
class Limits:
    """Joint limits on the relative angles (Eq. 20) and a singularity margin.

    Attributes:
        alpha1: ``(lo, hi)`` for ``alpha1 = q2 - q1`` [rad], ``0 <= lo < hi <= 2 pi``.
        alpha2: ``(lo, hi)`` for ``alpha2 = q3 - q2 + pi`` [rad], same bounds.
        margin: Least distance [rad] every parallelogram keeps from flat
            (``alpha1``, ``alpha2 - pi`` and ``alpha1 + alpha2 - pi`` away from
            multiples of pi), ``0 <= margin < pi/2``.

    Raises:
        PlanningError: A field is not finite, not ordered, outside
            ``[0, 2 pi]``, or nothing is admissible after the margin.
    """

    alpha1: tuple[float, float] = (0.2, math.pi - 0.2)
    alpha2: tuple[float, float] = (0.2, math.pi - 0.2)
    margin: float = 0.1

    def __post_init__(self) -> None:
        for name in ("alpha1", "alpha2"):
            value = getattr(self, name)
            pair = reals(value, f"Limits.{name}", bound=None, fix="give a pair (lo, hi) of finite angles, e.g. "
                         "(0.2, 2.9) rad")
            if pair.shape != (2,):
                raise PlanningError(
                    f"Limits.{name} = {shown(value)} is not a pair (lo, hi) of numbers; give e.g. (0.2, 2.9) rad"
                )
            lo, hi = float(pair[0]), float(pair[1])
            if not lo < hi:
                raise PlanningError(f"Limits.{name} = {shown(value)} rad has lo >= hi; give lo < hi [rad]")
            if lo < 0.0 or hi > TWO_PI:
                raise PlanningError(
                    f"Limits.{name} = {shown(value)} rad is outside [0, 2 pi]; give bounds in [0, {TWO_PI:.6f}] rad"
                )
            object.__setattr__(self, name, (lo, hi))
        margin = reals(self.margin, "Limits.margin", bound=None, fix="give one number, e.g. 0.1 rad")
        if margin.shape != ():
            raise PlanningError(f"Limits.margin = {shown(self.margin)} is not one number; give e.g. 0.1 rad")
        m = float(margin)
        if not 0.0 <= m < math.pi / 2:
            raise PlanningError(f"Limits.margin = {shown(self.margin)} rad must be finite and in [0, pi/2); "
                                "give e.g. 0.1 rad")
        object.__setattr__(self, "margin", m)
        a1 = np.linspace(*self.alpha1, 401)
        a2 = np.linspace(*self.alpha2, 401)
        if not np.any(self._slack(a1[:, None], a2[None, :]) > 0):
            raise PlanningError(
                f"Limits alpha1 in [{self.alpha1[0]:.4g}, {self.alpha1[1]:.4g}] rad, alpha2 in [{self.alpha2[0]:.4g}, "
                f"{self.alpha2[1]:.4g}] rad leave no admissible pose after the margin {m:.4g} rad (every pose has a "
                "parallelogram within the margin of flat); widen the limits or lower the margin"
            )

    def slack_relative(self, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.float64]:
        """Return the least distance [rad] to any limit or singularity band; >= 0 means admissible.

        The angles are reduced to ``[0, 2 pi)`` first; they take any shapes that broadcast together.
        """
        return self._slack(*broadcast(("alpha1", alpha1), ("alpha2", alpha2)))

    def _slack(self, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.float64]:
        """:meth:`slack_relative` without the checks (NaN gives NaN), for the vectorized internals."""
        a1 = np.mod(np.asarray(alpha1, dtype=float), TWO_PI)
        a2 = np.mod(np.asarray(alpha2, dtype=float), TWO_PI)
        m = self.margin
        s = np.minimum(a1 - self.alpha1[0], self.alpha1[1] - a1)
        s = np.minimum(s, np.minimum(a2 - self.alpha2[0], self.alpha2[1] - a2))
        s = np.minimum(s, _distance_to_multiple(a1, math.pi) - m)  # O-P-R-Q
        s = np.minimum(s, _distance_to_multiple(a2, math.pi) - m)  # P-U-W-S
        s = np.minimum(s, _distance_to_multiple(a1 + a2, math.pi) - m)  # O-P-U-T
        return s

    def admits_relative(self, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.bool_]:
        """Return whether relative angles are admissible (vectorized)."""
        return self.slack_relative(alpha1, alpha2) >= 0.0

    def admits(self, q: ArrayLike) -> NDArray[np.bool_] | bool:
        """Return whether configurations ``q`` (..., 3) [rad] are admissible (vectorized).

        A configuration is admissible when its relative angles (reduced to
        ``[0, 2 pi)``) lie inside the alpha limits and all three
        parallelograms are at least ``margin`` from flat. ``q1`` is free.
        """
        a1, a2 = relative_angles(q)
        ok = self.admits_relative(a1, a2)
        return bool(ok) if ok.ndim == 0 else ok

    def breach(self, q: ArrayLike) -> LimitBreach | None:
        """Return the first limit a single configuration ``q`` [rad] breaks, or None.

        The alpha limits come first, then the parallelograms O-P-R-Q (``alpha1``), P-U-W-S (``alpha2``) and
        O-P-U-T (``alpha1 + alpha2``), each of whose angles modulo pi must stay in ``[margin, pi - margin]``.
        """
        a1, a2 = (float(v) for v in relative_angles(configuration(q, "q"), wrap=True))
        m = self.margin
        band = (m, math.pi - m)
        checks = [
            (a1 < self.alpha1[0] or a1 > self.alpha1[1], ("alpha1", a1, *self.alpha1)),
            (a2 < self.alpha2[0] or a2 > self.alpha2[1], ("alpha2", a2, *self.alpha2)),
            (_distance_to_multiple(a1, math.pi) < m, ("O-P-R-Q", a1 % math.pi, *band)),
            (_distance_to_multiple(a2, math.pi) < m, ("P-U-W-S", a2 % math.pi, *band)),
            (_distance_to_multiple(a1 + a2, math.pi) < m, ("O-P-U-T", (a1 + a2) % math.pi, *band)),
        ]
        for bad, (joint, value, lower, upper) in checks:
            if bad:
                return LimitBreach(joint, value, lower, upper)
        return None

    def violation(self, q: ArrayLike) -> str | None:
        """Return a short description of what a single configuration ``q`` [rad] violates, or None."""
        breach = self.breach(q)
        return None if breach is None else breach.text

    def describe(self) -> str:
        """Return a one-line human description of the limits."""
        return (
            f"alpha1 in [{self.alpha1[0]:.4g}, {self.alpha1[1]:.4g}], alpha2 in [{self.alpha2[0]:.4g}, "
            f"{self.alpha2[1]:.4g}] rad, margin {self.margin:.4g} rad"
        )


#: Default joint limits; see the module docstring for why these.
DEFAULT_LIMITS = Limits()


def a_limits(value: object, name: str = "limits") -> Limits:
    """Return ``value`` if it is a :class:`~zrm_pin.limits.Limits`; else say how to make one."""
    if not isinstance(value, Limits):
        raise PlanningError(f"{name} is a {type(value).__name__}, not a Limits; give "
                            "zrm_pin.Limits(alpha1=(lo, hi), alpha2=(lo, hi), margin=m) [rad]")
    return value
