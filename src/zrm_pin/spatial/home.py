"""A well-conditioned home of the spatial arm, and the check that every point near it has a reaction-free line.

**The reaction-free set is a flat.** Its joint rates are ``N x`` with ``N`` the constant basis of
:func:`~zrm_pin.spatial.kinematics.reaction_free_basis` (link 9 held, each module on its plane), so the
configurations reachable reaction-free from ``q0`` are ``q0 + N x``, ``x`` in R^3: a straight tip line is the
Newton solution of ``tip(q0 + N x) = point`` along it (:func:`lines_from`), exact to rounding, with no drift to
correct. A line is admissible while every point of it is solved, both modules keep their joint limits (Eq. 20 and
the parallelograms' margin, :data:`~zrm_pin.limits.DEFAULT_LIMITS`) and the square system keeps its smallest
singular value above :data:`SIGMA_FLOOR`. The parallelograms need their own check: neither the momentum nor the
Jacobian sees them.

**The ball check** (:func:`ball_check`): the lines of length ``radius`` from ``q0`` in :data:`DIRECTIONS`
directions spread evenly over the sphere (a Fibonacci lattice), each solved at ``steps`` points. A point within
the radius lies on one such line in its direction; between the directions sampled the check relies on the lines'
continuity, which it samples and does not prove.

**The home** (:func:`find_home`): random configurations (module 1 at ``q1 = 0``: a turn of the whole arm about z
changes no singular value), the best conditioned of those with joint-limit slack :data:`HOME_SLACK` ball-checked,
the one whose lines keep the largest smallest singular value chosen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import PlanningError
from ..limits import angles_from_relative
from .kinematics import conditioning, flat_margin, limit_slack, reaction_free_basis, tip, tip_jacobian

if TYPE_CHECKING:
    from .design import SpatialDesign

__all__ = ["DIRECTIONS", "HOME_SLACK", "RADIUS", "SIGMA_FLOOR", "BallCheck", "Home", "ball_check", "find_home",
           "lines_from", "sphere"]

#: The radius around home that reaction-free lines must reach [m].
RADIUS = 0.1

#: Directions of the ball check, and points solved on each line.
DIRECTIONS = 64
STEPS = 20

#: The least smallest singular value of the square system ``[J; C]`` a line keeps (J in m/rad, C unit rows).
SIGMA_FLOOR = 5e-3

#: Least joint-limit slack of a home candidate [rad] (room for the 0.1 m lines).
HOME_SLACK = 0.3

#: Joint-limit slack along the ball's lines [rad] that a home is preferred for before its conditioning: lines that
#: only just keep the limits on the directions sampled could break them between.
SLACK_RESERVE = 0.05

#: Coarse lines that screen home candidates, and their points.
PROBES = 14
PROBE_STEPS = 5

#: Newton steps per point, and the tip residual that counts as solved [m].
NEWTON_STEPS = 12
TIP_TOL = 1e-12


def sphere(n: int) -> NDArray[np.float64]:
    """Return ``n`` unit vectors spread evenly over the sphere (a Fibonacci lattice), shape (n, 3)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    r = np.sqrt(1.0 - z * z)
    t = math.pi * (3.0 - math.sqrt(5.0)) * k
    return np.stack([r * np.cos(t), r * np.sin(t), z], -1)


@dataclass(frozen=True)
class Lines:
    """Reaction-free tip lines from one configuration, solved point by point.

    Attributes:
        q: The configurations (points, lines, 6) [rad].
        solved: Per point and line, whether Newton met :data:`TIP_TOL`.
        residual: The largest tip residual of each line [m] (..., n).
        square: The square system's smallest singular value (points, lines).
        reduced: ``J N``'s smallest singular value (points, lines) [m/rad].
        slack: The joint-limit slack (points, lines) [rad].
        flat: The least parallelogram distance from flat (points, lines) [rad].
    """

    q: NDArray[np.float64]
    solved: NDArray[np.bool_]
    residual: NDArray[np.float64]
    square: NDArray[np.float64]
    reduced: NDArray[np.float64]
    slack: NDArray[np.float64]
    flat: NDArray[np.float64]

    def admissible(self) -> NDArray[np.bool_]:
        """Per point and line: solved, within the limits and above :data:`SIGMA_FLOOR`."""
        return self.solved & (self.slack >= 0.0) & (self.square >= SIGMA_FLOOR)


def lines_from(d: SpatialDesign, q0: ArrayLike, directions: ArrayLike, length: float = RADIUS,
               steps: int = STEPS) -> Lines:
    """Solve the reaction-free straight tip lines from ``q0`` (..., 6) [rad] along unit ``directions`` (n, 3),
    each ``length`` [m] long, at ``steps + 1`` points (see the module); every array of the result has the
    shape (points, ..., n) (configurations (points, ..., n, 6))."""
    q0 = np.asarray(q0, dtype=float)[..., None, :]
    dirs = np.asarray(directions, dtype=float).reshape(-1, 3)
    N = reaction_free_basis(d)
    p0 = tip(d, q0)
    x = np.zeros(np.broadcast_shapes(p0.shape, dirs.shape))
    qs, solved = [], []
    for k in range(steps + 1):
        target = p0 + dirs * (length * k / steps)
        for _ in range(NEWTON_STEPS):
            r = target - tip(d, q0 + x @ N.T)
            if np.all(np.linalg.norm(r, axis=-1) <= TIP_TOL):
                break
            A = tip_jacobian(d, q0 + x @ N.T) @ N
            ok = np.isfinite(r).all(axis=-1) & (np.abs(np.linalg.det(A)) > 1e-300)
            step = np.zeros_like(x)
            step[ok] = np.linalg.solve(A[ok], r[ok][..., None])[..., 0]
            x = x + np.clip(step, -0.2, 0.2)
        q = q0 + x @ N.T
        err = np.linalg.norm(target - tip(d, q), axis=-1)
        qs.append(q)
        solved.append(err <= 1e3 * TIP_TOL)
        if k == 0:
            res = np.where(np.isfinite(err), err, np.inf)
        else:
            res = np.maximum(res, np.where(np.isfinite(err), err, np.inf))
    qa = np.stack(qs)
    square, reduced = conditioning(d, qa)
    return Lines(qa, np.stack(solved), res, square, reduced, limit_slack(qa), flat_margin(qa))


@dataclass(frozen=True)
class BallCheck:
    """Whether every direction's reaction-free line of length :attr:`radius` from a home is admissible.

    Attributes:
        radius: The lines' length [m].
        directions: How many directions were solved.
        admissible: How many lines were admissible all along.
        square: The least smallest singular value of the square system over every point of every line.
        reduced: The least smallest singular value of ``J N`` there [m/rad].
        slack: The least joint-limit slack there [rad].
        flat: The least parallelogram distance from flat there [rad].
        residual: The largest tip residual [m].
        first_failure: One line naming the first direction that fails and where, or None.
    """

    radius: float
    directions: int
    admissible: int
    square: float
    reduced: float
    slack: float
    flat: float
    residual: float
    first_failure: str | None

    @property
    def ok(self) -> bool:
        """Whether every line was admissible."""
        return self.admissible == self.directions

    def as_dict(self) -> dict[str, Any]:
        """Return the check as JSON-ready values (SI)."""
        return {"radius": self.radius, "directions": self.directions, "admissible": self.admissible,
                "ok": self.ok, "min_sigma_square": self.square, "min_sigma_tip": self.reduced,
                "min_limit_slack": self.slack, "min_flat_margin": self.flat, "max_tip_residual": self.residual,
                "first_failure": self.first_failure}


def ball_check(d: SpatialDesign, q0: ArrayLike, radius: float = RADIUS, directions: int = DIRECTIONS,
               steps: int = STEPS) -> BallCheck:
    """Check the reaction-free lines of length ``radius`` [m] from ``q0`` in ``directions`` directions."""
    dirs = sphere(directions)
    lines = lines_from(d, q0, dirs, radius, steps)
    good = lines.admissible()
    whole = good.all(axis=0)
    failure = None
    if not whole.all():
        j = int(np.argmin(whole))
        k = int(np.argmin(good[:, j]))
        why = ("the tip equations have no solution" if not lines.solved[k, j] else
               "a joint limit or parallelogram margin is broken" if lines.slack[k, j] < 0 else
               f"the square system's smallest singular value falls to {lines.square[k, j]:.2e}")
        failure = (f"the line towards ({dirs[j, 0]:.3f}, {dirs[j, 1]:.3f}, {dirs[j, 2]:.3f}) fails "
                   f"{radius * k / steps:.3f} m from home: {why}")
    return BallCheck(float(radius), int(directions), int(whole.sum()), float(lines.square.min()),
                     float(lines.reduced.min()), float(lines.slack.min()), float(lines.flat.min()),
                     float(lines.residual.max()), failure)


@dataclass(frozen=True)
class Home:
    """A home configuration and what holds around it.

    Attributes:
        q: The six motor angles [rad].
        tip: The tip there [m].
        square: The square system's smallest singular value there.
        reduced: ``J N``'s smallest singular value there [m/rad].
        check: The ball check around it.
    """

    q: NDArray[np.float64]
    tip: NDArray[np.float64]
    square: float
    reduced: float
    check: BallCheck

    def as_dict(self) -> dict[str, Any]:
        """Return the home as JSON-ready values (SI)."""
        return {"home": self.q.tolist(), "home_tip": self.tip.tolist(), "home_sigma_square": self.square,
                "home_sigma_tip": self.reduced, "reach": self.check.as_dict()}


def _samples(n: int, rng: np.random.Generator) -> NDArray[np.float64]:
    a = rng.uniform(0.2, math.pi - 0.2, (n, 4))
    m1 = angles_from_relative(0.0, a[:, 0], a[:, 1])
    m2 = angles_from_relative(rng.uniform(-math.pi, math.pi, n), a[:, 2], a[:, 3])
    return np.concatenate([m1, m2], axis=-1)


def _merit(c: BallCheck) -> tuple[int, float, float]:
    """A ball check's merit: admissible lines, then the joint-limit slack up to :data:`SLACK_RESERVE`, then the
    least singular value."""
    return c.admissible, min(c.slack, SLACK_RESERVE), c.square


def find_home(d: SpatialDesign, samples: int = 1500, candidates: int = 8, seed: int = 0) -> Home:
    """Return the best home found (see the module).

    Of ``samples`` random configurations with joint-limit slack :data:`HOME_SLACK`, each is probed by
    :data:`PROBES` coarse lines (:data:`PROBE_STEPS` points each); the ``candidates`` with the most admissible
    probes (then the largest smallest singular value along them) are ball-checked, and the one with the most
    admissible lines wins, then the one keeping the joint limits by :data:`SLACK_RESERVE`, then the best
    conditioned.
    """
    rng = np.random.default_rng(seed)
    q = _samples(samples, rng)
    q = q[limit_slack(q) >= HOME_SLACK]
    probes = lines_from(d, q, sphere(PROBES), RADIUS, PROBE_STEPS)  # screened by conditioning and reach only
    good = probes.admissible().all(axis=0)  # (homes, probes)
    floor = np.where(good, probes.square.min(axis=0), 0.0).min(axis=-1)
    order = np.lexsort((-floor, -good.sum(axis=-1)))
    best: Home | None = None
    for i in order[:candidates]:
        check = ball_check(d, q[i])
        s, r = conditioning(d, q[i])
        home = Home(q[i].copy(), tip(d, q[i]), float(s), float(r), check)
        if best is None or _merit(check) > _merit(best.check):
            best = home
    if best is None:
        raise PlanningError(f"none of {samples} random configurations keeps {HOME_SLACK:g} rad from every joint "
                            "limit; give more samples")
    return best
