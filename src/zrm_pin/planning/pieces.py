"""The admissible pieces of a reactionless plane, in the relative angles (alpha1, alpha2) (paper Section IV).

On a plane ``b = lambda . q`` [rad] (Eq. 14) a configuration is fixed by its relative angles (Eq. 15):
``q1`` follows linearly (Eq. 18), ``b = S q1 + (lambda2 + lambda3) alpha1 + lambda3 (alpha2 - pi)`` with
``S = 1 + lambda2 + lambda3`` (:func:`plane_q1`). The admissible set (:meth:`zrm_pin.limits.Limits.admits_relative`)
is the limit box minus the bands where a parallelogram is within the margin of flat: ``alpha1``, ``alpha2 - pi``
and ``alpha1 + alpha2 - pi`` near multiples of pi. Every band is bounded by straight lines, so the admissible
set is a union of convex polygons, one for each strip it lies in, ``(k1, k2, k3) = (floor(alpha1 / pi),
floor(alpha2 / pi), floor((alpha1 + alpha2) / pi))`` (angles reduced to ``[0, 2 pi)``): the pieces
(:class:`PlanePiece`, :func:`plane_pieces`). They depend on the limits only, not on ``b``.

What follows for motions on one plane:

* Two configurations of a plane in one piece are joined by the straight joint line: the relative angles are
  linear in ``q``, so the line is a segment in ``(alpha1, alpha2)``, inside the convex piece, and it stays on
  the plane (the plane is flat). That is the reactionless line of the paper's case 3.
* Configurations in different pieces cannot be joined by any continuous motion inside the limits (a band
  lies between them), on that plane or any other.
* ``q1`` is no barrier. Motor 1 turns past pi continuously: the representation ``q1`` in ``(-pi, pi]`` of
  :mod:`zrm_pin.planning.kinematics` only names the plane. A pose of the plane ``b`` with ``q1`` beyond pi is,
  in that representation, a pose of the plane ``b - 2 pi S`` turned by a full turn. So the plane ``b`` holds
  the poses of every plane ``b + 2 pi S k`` (integer ``k``, :func:`turn_period`), and a motion on it may
  cross ``q1 = pi``. :mod:`~zrm_pin.planning.workspace` and :mod:`~zrm_pin.planning.reach` follow this.
* With ``margin = 0`` the bands are lines that :meth:`~zrm_pin.limits.Limits.admits` admits (a flat
  parallelogram is allowed), so the whole box is one piece, labelled ``"all"``.

A strip whose part of the box has no area (the box only touches it) makes no piece: its admissible points
(a segment or a corner) are in no piece (:meth:`PlanePieces.piece_of` gives -1 there).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import broadcast, shown
from ..arm import an_arm
from ..errors import PlanningError
from ..limits import TWO_PI, Limits, a_limits, relative_angles

if TYPE_CHECKING:
    import shapely

    from ..arm import Arm

__all__ = ["PARALLELOGRAMS", "PlanePiece", "PlanePieces", "plane_pieces", "plane_q1", "turn_period"]

#: The parallelogram whose band bounds each strip index: ``k1`` (alpha1), ``k2`` (alpha2), ``k3`` (alpha1 + alpha2).
PARALLELOGRAMS = ("O-P-R-Q (alpha1)", "P-U-W-S (alpha2 - pi)", "O-P-U-T (alpha1 + alpha2 - pi)")


def plane_q1(arm: Arm, b: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.float64]:
    """Return ``q1`` [rad] of the configurations with relative angles (alpha1, alpha2) on the plane ``b`` (Eq. 18).

    ``q = [q1, q1 + alpha1, q1 + alpha1 + alpha2 - pi]`` on ``lambda . q = b`` gives
    ``q1 = (b - (lambda2 + lambda3) alpha1 - lambda3 (alpha2 - pi)) / (1 + lambda2 + lambda3)``, any real value
    (not reduced to ``(-pi, pi]``). The three take any shapes that broadcast together.
    """
    return _plane_q1(an_arm(arm, "plane_q1"), b, alpha1, alpha2)


def _plane_q1(arm: Arm, b: ArrayLike, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.float64]:
    """:func:`plane_q1` of an Arm (the angles are checked here)."""
    lam = arm.lam
    bt, a1, a2 = broadcast(("b", b), ("alpha1", alpha1), ("alpha2", alpha2))
    return np.asarray((bt - (lam[1] + lam[2]) * a1 - lam[2] * (a2 - math.pi)) / float(lam.sum()))


def turn_period(arm: Arm) -> float:
    """Return ``2 pi (1 + lambda2 + lambda3)`` [rad]: the shift of ``b`` when the whole arm turns once."""
    return _turn_period(an_arm(arm, "turn_period"))


def _turn_period(arm: Arm) -> float:
    """:func:`turn_period` of an Arm."""
    return TWO_PI * float(arm.lam.sum())


@dataclass(frozen=True, eq=False)
class PlanePiece:
    """One admissible piece of a plane: a convex polygon in (alpha1, alpha2).

    Attributes:
        index: Position in :class:`PlanePieces` (0, 1, ...).
        label: The strip indices as three digits ``"k1k2k3"`` (e.g. ``"001"``: alpha1 and alpha2 below pi,
            alpha1 + alpha2 between pi and 2 pi), or ``"all"`` when the margin is 0.
        strips: ``(k1, k2, k3)``, or None when the margin is 0.
        vertices: Corners, counter-clockwise, shape (n, 2) [rad].
        area: Area in (alpha1, alpha2) [rad^2].
    """

    index: int
    label: str
    strips: tuple[int, int, int] | None
    vertices: NDArray[np.float64] = field(repr=False)
    area: float

    @property
    def polygon(self) -> shapely.Polygon:
        """Return the piece as a shapely polygon in (alpha1, alpha2) [rad]."""
        import shapely

        return shapely.Polygon(self.vertices)

    def ranges(self) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        """Return the ranges [rad] of alpha1, alpha2 and alpha1 + alpha2 over the piece."""
        v = self.vertices
        s = v[:, 0] + v[:, 1]
        return ((float(v[:, 0].min()), float(v[:, 0].max())), (float(v[:, 1].min()), float(v[:, 1].max())),
                (float(s.min()), float(s.max())))

    def describe(self) -> str:
        """Return the piece in words: its label and the ranges of alpha1, alpha2 and alpha1 + alpha2 [rad]."""
        (a, b), (c, d), (e, f) = self.ranges()
        return (f"piece {self.label}: alpha1 in [{a:.4f}, {b:.4f}], alpha2 in [{c:.4f}, {d:.4f}], "
                f"alpha1 + alpha2 in [{e:.4f}, {f:.4f}] rad")


@dataclass(frozen=True, eq=False)
class PlanePieces(Sequence[PlanePiece]):
    """The admissible pieces of a plane under one set of limits (a sequence of :class:`PlanePiece`).

    Attributes:
        limits: The joint limits.
        pieces: The pieces, ordered by ``(k1, k2, k3)``.
    """

    limits: Limits
    pieces: tuple[PlanePiece, ...]
    _table: NDArray[np.int64] = field(repr=False)

    @classmethod
    def from_limits(cls, limits: Limits) -> PlanePieces:
        """Return the pieces of ``limits`` (polygons by exact clipping of the box; no sampling)."""
        limits = a_limits(limits)
        table = np.full((2, 2, 4), -1, dtype=np.int64)
        lo1, hi1 = limits.alpha1
        lo2, hi2 = limits.alpha2
        m = limits.margin
        pieces: list[PlanePiece] = []
        if m == 0.0:
            box = np.array([(lo1, lo2), (hi1, lo2), (hi1, hi2), (lo1, hi2)])
            pieces.append(PlanePiece(0, "all", None, box, (hi1 - lo1) * (hi2 - lo2)))
            return cls(limits, tuple(pieces), table)
        pi = math.pi
        for k1 in range(2):
            x0, x1 = max(lo1, k1 * pi + m), min(hi1, (k1 + 1) * pi - m)
            if not x0 < x1:
                continue
            for k2 in range(2):
                y0, y1 = max(lo2, k2 * pi + m), min(hi2, (k2 + 1) * pi - m)
                if not y0 < y1:
                    continue
                for k3 in range(4):
                    if not (k3 * pi + m < x1 + y1 and x0 + y0 < (k3 + 1) * pi - m):
                        continue
                    corners = _clip_sum([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], k3 * pi + m, (k3 + 1) * pi - m)
                    area = _shoelace(corners)
                    if not area > 0.0:
                        continue
                    table[k1, k2, k3] = len(pieces)
                    pieces.append(PlanePiece(len(pieces), f"{k1}{k2}{k3}", (k1, k2, k3), np.array(corners), area))
        return cls(limits, tuple(pieces), table)

    # -- sequence --------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.pieces)

    @overload
    def __getitem__(self, i: int) -> PlanePiece: ...

    @overload
    def __getitem__(self, i: slice) -> Sequence[PlanePiece]: ...

    def __getitem__(self, i: int | slice) -> PlanePiece | Sequence[PlanePiece]:
        return self.pieces[i]

    def __iter__(self) -> Iterator[PlanePiece]:
        return iter(self.pieces)

    @property
    def labels(self) -> list[str]:
        """Return the labels, in order."""
        return [p.label for p in self.pieces]

    # -- membership ------------------------------------------------------------
    def piece_of(self, alpha1: ArrayLike, alpha2: ArrayLike) -> NDArray[np.int64]:
        """Return the index of the piece holding each (alpha1, alpha2) [rad], -1 where none (vectorized).

        The angles are reduced to ``[0, 2 pi)`` as :meth:`~zrm_pin.limits.Limits.slack_relative` does;
        admissibility is decided by it, the piece by the strip indices.
        """
        a1, a2 = (np.mod(a, TWO_PI) for a in broadcast(("alpha1", alpha1), ("alpha2", alpha2)))
        ok = self.limits.admits_relative(a1, a2)
        if self.limits.margin == 0.0:
            return np.where(ok, 0, -1).astype(np.int64)
        k1 = np.clip(np.floor(a1 / math.pi), 0, 1)
        k2 = np.clip(np.floor(a2 / math.pi), 0, 1)
        k3 = np.clip(np.floor((a1 + a2) / math.pi), 0, 3)
        k1, k2, k3 = (np.where(ok, k, 0).astype(np.int64) for k in (k1, k2, k3))
        return np.where(ok, self._table[k1, k2, k3], -1).astype(np.int64)

    def of_configurations(self, q: ArrayLike) -> NDArray[np.int64]:
        """Return the index of the piece holding each configuration ``q`` (..., 3) [rad], -1 where none."""
        return self.piece_of(*relative_angles(q))

    def separation(self, i: int, j: int) -> str:
        """Return which parallelograms' bands lie between pieces ``i`` and ``j``, in words."""
        for name, v in (("i", i), ("j", j)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 0 <= v < len(self.pieces):
                raise PlanningError(f"piece {name} = {shown(v)} is not the index of a piece; give 0 to "
                                    f"{len(self.pieces) - 1} (the pieces are {', '.join(self.labels)})")
        si, sj = self.pieces[i].strips, self.pieces[j].strips
        if i == j or si is None or sj is None:
            return "nothing (one piece)"
        names = [name for a, b, name in zip(si, sj, PARALLELOGRAMS, strict=True) if a != b]
        return "the band where " + " and ".join(names) + (" is" if len(names) == 1 else " are") + " flat"


def plane_pieces(arm: Arm) -> PlanePieces:
    """Return the admissible pieces of every plane of ``arm`` under its joint limits (see the module docstring)."""
    return PlanePieces.from_limits(an_arm(arm, "plane_pieces").limits)


def _clip_sum(verts: list[tuple[float, float]], c0: float, c1: float) -> list[tuple[float, float]]:
    """Return the convex polygon ``verts`` clipped to ``c0 <= x + y <= c1`` (counter-clockwise kept)."""
    for sign, c in ((1.0, c0), (-1.0, -c1)):  # keep sign * (x + y) >= c
        n = len(verts)
        if n == 0:
            break
        d = [sign * (x + y) - c for x, y in verts]
        out: list[tuple[float, float]] = []
        for k in range(n):
            (px, py), dp = verts[k], d[k]
            (rx, ry), dr = verts[(k + 1) % n], d[(k + 1) % n]
            if dp >= 0:
                out.append((px, py))
            if (dp >= 0) != (dr >= 0):
                t = dp / (dp - dr)
                out.append((px + (rx - px) * t, py + (ry - py) * t))
        # a corner on the line is kept once
        verts = [v for k, v in enumerate(out) if v != out[k - 1]] or out[:1]
    return verts


def _shoelace(verts: list[tuple[float, float]]) -> float:
    """Return the signed area of a polygon, positive when counter-clockwise."""
    n = len(verts)
    if n < 3:
        return 0.0
    return 0.5 * sum(verts[k][0] * verts[(k + 1) % n][1] - verts[(k + 1) % n][0] * verts[k][1] for k in range(n))
