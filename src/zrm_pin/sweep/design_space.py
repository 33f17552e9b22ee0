"""The design space of a sweep: its variables, what every design is measured on, the designs it draws and how a
draw becomes a parameter set.

A parameter set's lengths are tied by the parallelograms (``l1 = l4 = l6``, ``l5 = l8``, ``l3 = l7``,
:data:`~zrm_pin.model.parameters.SHARED_LENGTHS`): varying ``l1`` moves ``l4`` and ``l6`` with it, and naming
``l4`` is refused (vary ``l1``). A mass is varied alone (its link's inertia about its CM stays), and the CMs
``lc`` are never variables: the balance solves them. ``payload`` is a mass [kg] at the end effector, on link
9's line (the base file's payload inertia and offset, if it has one), lumped into link 9 before balancing.

The draws (:meth:`Space.designs`): design 0 is the base design itself (so a sweep around Table I evaluates
Table I made exact); designs 1, 2, ... are the points of a scrambled Sobol sequence
(:class:`scipy.stats.qmc.Sobol`, seeded) mapped onto the ranges, so design i depends on the seed and i alone,
not on ``n`` nor on the workers.

A space is read from its file by :func:`zrm_pin.sweep.space.load_space`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import count
from ..cases import PAPER_DURATION, POINT_A, POINT_B
from ..errors import SweepError
from ..limits import DEFAULT_LIMITS, Limits
from ..model.hardware import Friction, Motors, Payload
from ..model.parameters import SHARED_LENGTHS, TABLE_I, Params
from ..robustness import DEFAULT_TOLERANCES

__all__ = ["BALANCE_NEAREST", "FOLLOWS", "MAX_DESIGNS", "MAX_SEED", "VARIABLES", "ReferenceMotion", "Robustness",
           "Space", "SweepError"]

#: Most designs one sweep evaluates.
MAX_DESIGNS = 100_000

#: Largest seed of the draws.
MAX_SEED = 2**32 - 1

#: The balance that keeps the CMs nearest the base design's (the way ``zrm design`` makes Table I exact).
BALANCE_NEAREST = "nearest"

#: The lengths that follow another (1-based link -> the link it follows).
FOLLOWS = {k: group[0] for group in SHARED_LENGTHS for k in group[1:]}

#: Every design variable, in the order of a design's vector, with its kind in :data:`BOUNDS`.
VARIABLES: dict[str, str] = {
    **{f"l{i}": "length" for i in range(1, 10) if i not in FOLLOWS},
    **{f"m{i}": "mass" for i in range(1, 10)},
    **{f"I{i}": "inertia" for i in range(1, 10)},
    "payload": "payload",
}


@dataclass(frozen=True)
class ReferenceMotion:
    """The reference motion every design is timed on.

    Attributes:
        start, goal: Points (x, y) [m].
        b: Its plane [rad], or None: chosen per design (:func:`zrm_pin.planning.reach.choose_plane`).
        duration: The quintic whose peak torques size the motors when ``tau_max`` is None [s].
        tau_max: The motors' torque limits [N m], or None: the base design's quintic peaks (one set for all).
        vel_max: Joint rate limits [rad/s], or None.
    """

    start: tuple[float, float] = POINT_A
    goal: tuple[float, float] = POINT_B
    b: float | None = None
    duration: float = PAPER_DURATION
    tau_max: tuple[float, float, float] | None = None
    vel_max: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class Robustness:
    """The optional robustness analysis per design (:func:`zrm_pin.robustness.robustness`, linear map off)."""

    n: int = 20
    seed: int = 0
    sigma_lc: float = DEFAULT_TOLERANCES.lc
    sigma_m: float = DEFAULT_TOLERANCES.m
    sigma_I: float = DEFAULT_TOLERANCES.I  # noqa: N815 - the option's name
    sigma_l: float = DEFAULT_TOLERANCES.l
    budget: float = 1e-6

    def kwargs(self) -> dict[str, Any]:
        """Return the keyword arguments of :func:`zrm_pin.robustness.robustness`."""
        return {"n": self.n, "seed": self.seed, "sigma_lc": self.sigma_lc, "sigma_m": self.sigma_m,
                "sigma_I": self.sigma_I, "sigma_l": self.sigma_l, "budget": self.budget}


@dataclass(frozen=True)
class Space:
    """A design space: the base design, the variables' ranges and what every design is measured on.

    Attributes:
        base: The base parameter set (Table I, or the ``base`` file's).
        ranges: Each variable's ``(low, high)``, in the order of :data:`VARIABLES` [SI].
        motion: The reference motion.
        limits: The joint limits.
        objective: The balance: :data:`BALANCE_NEAREST` or one of ``zrm_pin.model.design.OBJECTIVES``.
        counter_mass_links: The links that may carry counter-masses (with an objective), 1..9.
        mesh: The converged workspace area's mesh step [rad].
        robustness: The robustness analysis per design, or None.
        payload: The base design's payload (the ``payload`` variable sets its mass), or None.
        motors: The base design's motors, or None.
        friction: The base design's friction, or None.
        name: Where the space came from (its file, or ``"space"``).
    """

    base: Params = TABLE_I
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    motion: ReferenceMotion = field(default_factory=ReferenceMotion)
    limits: Limits = DEFAULT_LIMITS
    objective: str = BALANCE_NEAREST
    counter_mass_links: tuple[int, ...] = ()
    mesh: float = 0.04
    robustness: Robustness | None = None
    payload: Payload | None = None
    motors: Motors | None = None
    friction: Friction | None = None
    name: str = "space"

    @property
    def variables(self) -> tuple[str, ...]:
        """The varied names, in the order of :data:`VARIABLES`."""
        return tuple(name for name in VARIABLES if name in self.ranges)

    def base_values(self) -> NDArray[np.float64]:
        """Return the base design's value of each variable [SI] (design 0)."""
        return np.array([self._base_value(name) for name in self.variables], dtype=float)

    def _base_value(self, name: str) -> float:
        if name == "payload":
            return 0.0 if self.payload is None else self.payload.mass
        return float(getattr(self.base, name[0])[int(name[1:]) - 1])

    def designs(self, n: int, seed: int = 0) -> NDArray[np.float64]:
        """Return the values of ``n`` designs, one row each (columns :attr:`variables`) [SI], (n, d).

        Row 0 is the base design; row ``i >= 1`` is point ``i - 1`` of the scrambled Sobol sequence of ``seed``
        mapped linearly onto the ranges (the same whatever ``n``: the first points of a longer draw).

        Raises:
            SweepError: ``n`` is not from 1 to :data:`MAX_DESIGNS` or ``seed`` not from 0 to :data:`MAX_SEED`.
        """
        n = count(n, "n", 1, SweepError, maximum=MAX_DESIGNS, what="designs")
        seed = count(seed, "seed", 0, SweepError, maximum=MAX_SEED)
        out = np.empty((n, len(self.variables)))
        out[0] = self.base_values()
        if n > 1 and self.variables:
            from scipy.stats import qmc

            sobol = qmc.Sobol(len(self.variables), scramble=True, seed=np.random.default_rng(seed))
            with warnings.catch_warnings():  # the balance of a power of 2 is not needed for a prefix
                warnings.simplefilter("ignore", UserWarning)
                unit = sobol.random(n - 1)
            low = np.array([self.ranges[v][0] for v in self.variables])
            high = np.array([self.ranges[v][1] for v in self.variables])
            out[1:] = low + unit * (high - low)
        elif n > 1:
            out[1:] = out[0]
        return out

    def params_of(self, values: NDArray[np.float64] | list[float]) -> tuple[Params, Payload | None]:
        """Return the parameter set of one design's values (tied lengths following) and its payload.

        The CMs are the base design's (the balance then solves them).

        Raises:
            ParamsError: The values give an arm that cannot be built.
        """
        lengths, masses, inertias = list(self.base.l), list(self.base.m), list(self.base.I)
        payload = self.payload
        for name, value in zip(self.variables, values, strict=True):
            v = float(value)
            if name == "payload":
                payload = replace(payload, mass=v) if payload is not None else Payload(v)
                continue
            k = int(name[1:]) - 1
            if name[0] == "l":
                for j in range(9):
                    if j == k or FOLLOWS.get(j + 1) == k + 1:
                        lengths[j] = v
            elif name[0] == "m":
                masses[k] = v
            else:
                inertias[k] = v
        p = replace(self.base, l=tuple(lengths), m=tuple(masses), I=tuple(inertias))
        return p, (None if payload is None or payload.mass == 0 and payload.inertia == 0 else payload)
