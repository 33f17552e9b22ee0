"""The design search of the spatial arm: module 2's axis, its mount on link 9 and its scale, ranked.

Each candidate (:func:`evaluate`) is designed (:func:`~zrm_pin.spatial.design.design_spatial`, least-mass
counter-masses), given its best home (:func:`~zrm_pin.spatial.home.find_home`) and scored by what holds there:

* **reach**: whether every reaction-free straight line of :data:`~zrm_pin.spatial.home.RADIUS` from home is
  admissible (the ball check: solved, within both modules' joint limits, the square system's smallest singular
  value above :data:`~zrm_pin.spatial.home.SIGMA_FLOOR`);
* **penalty**: the counter-mass module 1 carries for module 2 [kg];
* **conditioning**: the least smallest singular value of ``[J; C]`` over the ball's lines.

The ranking (:func:`rank`): candidates that reach first, then the least added mass, then those whose lines keep
the joint limits by :data:`~zrm_pin.spatial.home.SLACK_RESERVE`, then the best conditioning.
:func:`search` runs a grid (default :data:`AXES` x :data:`MOUNTS` x :data:`SCALES`) and returns it ranked; its
first row is the default design of :mod:`zrm_pin.spatial.design`. ``python -m zrm_pin.spatial.search`` prints the
table (``docs/spatial.md`` cites it). :func:`conditioning_map` samples the conditioning over the 3-D region the
reaction-free set reaches from a home.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .design import SpatialDesign, design_spatial
from .home import SLACK_RESERVE, Home, ball_check, find_home
from .kinematics import conditioning, limit_slack, reaction_free_basis, tip

__all__ = ["AXES", "MOUNTS", "SCALES", "Candidate", "conditioning_map", "evaluate", "rank", "reach_radius",
           "search"]

#: Module 2's axes searched, in link 9's frame: across z along link 9 (x), across it (y), between them, and two
#: tilted 45 degrees towards z.
AXES = ((1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0), (-1.0, 1.0, 0.0), (1.0, 0.0, 1.0), (0.0, 1.0, 1.0))

#: Mounts searched on link 9 [m from S towards E]: W, S, the middle of S-E, E (Table I's l3 = 0.2, l9 = 0.3).
MOUNTS = (-0.2, 0.0, 0.15, 0.3)

#: Module 2's scales searched.
SCALES = (0.3, 0.35, 0.4, 0.5)

#: The radii tried by :func:`reach_radius` [m].
RADII = (0.05, 0.1, 0.15, 0.2)


@dataclass(frozen=True, eq=False)
class Candidate:
    """One design of the search and what holds at its home.

    Attributes:
        design: The design.
        home: Its best home and the ball check there.
    """

    design: SpatialDesign
    home: Home

    @property
    def reaches(self) -> bool:
        """Whether every reaction-free line of the ball check is admissible."""
        return self.home.check.ok

    def as_dict(self) -> dict[str, Any]:
        """Return the candidate's row (JSON-ready, SI)."""
        d, c = self.design, self.home.check
        return {"axis": d.axis.tolist(), "mount": d.mount, "scale": d.scale, "module2_mass": d.mass2,
                "added_mass": d.added_mass, "total_mass": d.total_mass, "reaches": c.ok,
                "admissible_lines": c.admissible, "lines": c.directions, "min_sigma_square": c.square,
                "min_sigma_tip": c.reduced, "min_flat_margin": c.flat, "min_limit_slack": c.slack,
                "home": self.home.q.tolist()}


def evaluate(axis: Sequence[float], mount: float, scale: float, samples: int = 1500, seed: int = 0) -> Candidate:
    """Design one candidate and find its home (see the module)."""
    d = design_spatial(axis, mount, scale)
    return Candidate(d, find_home(d, samples=samples, seed=seed))


def _key(c: Candidate) -> tuple[bool, float, float, float]:
    check = c.home.check
    return (not c.reaches, round(c.design.added_mass, 9), -min(check.slack, SLACK_RESERVE), -check.square)


def rank(candidates: Iterable[Candidate]) -> list[Candidate]:
    """Return the candidates best first: those that reach, then the least added mass, then those keeping the joint
    limits by :data:`~zrm_pin.spatial.home.SLACK_RESERVE` along the ball's lines, then the best conditioned."""
    return sorted(candidates, key=_key)


def search(axes: Iterable[Sequence[float]] = AXES, mounts: Iterable[float] = MOUNTS,
           scales: Iterable[float] = SCALES, samples: int = 1500, seed: int = 0) -> list[Candidate]:
    """Evaluate every axis x mount x scale and return them ranked (:func:`rank`)."""
    return rank(evaluate(a, m, s, samples, seed) for a in axes for m in mounts for s in scales)


def reach_radius(d: SpatialDesign, home: Sequence[float], radii: Sequence[float] = RADII) -> float:
    """Return the largest of ``radii`` [m] whose ball check passes from ``home`` (0 when none does)."""
    ok = [r for r in radii if ball_check(d, home, radius=r).ok]
    return float(max(ok, default=0.0))


def conditioning_map(d: SpatialDesign, home: Sequence[float], n: int = 2000, spread: float = 0.5,
                     seed: int = 0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Sample the reaction-free configurations around ``home``: ``q = home + N x``, ``x`` uniform within
    ``spread`` [rad] per coordinate, the admissible ones kept; return their tips (k, 3) [m] and the square
    system's smallest singular value there (k,)."""
    rng = np.random.default_rng(seed)
    q = np.asarray(home, dtype=float) + rng.uniform(-spread, spread, (n, 3)) @ reaction_free_basis(d).T
    q = q[limit_slack(q) >= 0.0]
    return tip(d, q), conditioning(d, q)[0]


def _table(rows: list[Candidate]) -> str:
    lines = [f"{'axis (link 9 frame)':>22} {'mount [m]':>9} {'scale':>5} {'M2 [kg]':>7} {'added [kg]':>10} "
             f"{'lines ok':>8} {'min sigma':>9} {'min flat [rad]':>14} {'min slack [rad]':>15}"]
    for c in rows:
        r = c.as_dict()
        axis = "(" + ", ".join(f"{v:.2f}" for v in r["axis"]) + ")"
        lines.append(f"{axis:>22} {r['mount']:9.3f} {r['scale']:5.2f} {r['module2_mass']:7.3f} "
                     f"{r['added_mass']:10.3f} {r['admissible_lines']:>4}/{r['lines']:<3} "
                     f"{r['min_sigma_square']:9.2e} {r['min_flat_margin']:14.3f} {r['min_limit_slack']:15.3f}")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover - the table docs/spatial.md cites
    print(_table(search()))
