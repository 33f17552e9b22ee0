"""Re-balancing a loaded arm: counter-masses or moved CMs that restore Eq. (10), and what they cost.

A payload (:class:`~zrm_pin.model.hardware.Payload`) on link 9 breaks every condition of Eq. (10): the system
CM leaves O (gravity then loads the base) and H gets off-diagonal terms (a motion on the plane then pushes
the base). :func:`rebalance` restores Eq. (10) in one of three ways a builder can make
(:mod:`zrm_pin.counter_masses` says where counter-masses go):

(a) **Counter-masses at fixed places** (the default of :func:`rebalance`): point masses at positions the user
    names on the links (:func:`~zrm_pin.counter_masses.default_counter_masses` without any); their masses
    (>= 0) are solved for, unique when the places are as many as the conditions they touch.
(b) **Counter-masses placed freely** (``objective``): on the links allowed, each counter-mass's position and
    mass both chosen, least added mass by an exact linear programme (or least added inertia within a mass
    budget): :func:`place_freely`. ``zrm design --payload`` does this by default and
    compares the fixed places.
(c) **Moved CMs** (``movable``): the CM distances ``lc`` of the links the user lets move change, by the least
    Euclidean change from the arm's own ``lc`` (:func:`~zrm_pin.model.design.solve_balance` with ``movable``),
    or from scratch (``scratch``: the least ``sum m_i lc_i^2`` of the links' own CMs); masses and inertias
    about the CMs stay.

Counter-masses stay apart from the links in a parameter file (``[[counter_mass]]`` entries,
:meth:`Rebalanced.write_params`): what to build is in the file, and loading it folds them in.

**Equivalent link parameters.** A body (mass ``m_b`` [kg], inertia ``I_b`` about its own CM [kg m^2]) fixed
on link i at position ``s`` [m] on the link's line, measured like ``lc_i`` (:data:`POSITIONS`: from the same
point, in the same direction, so that a body at ``s = lc_i`` sits at the link's CM), lumped into the link
is the same rigid body as the two apart: mass ``m_i + m_b``, CM ``lc' = (m_i lc_i + m_b s) / (m_i + m_b)``,
inertia about the new CM ``I_i + m_i (lc_i - lc')^2 + I_b + m_b (s - lc')^2`` (parallel axis). So a
counter-weighted arm is again a :class:`~zrm_pin.model.parameters.Params`, a loaded arm is one too
(:func:`~zrm_pin.model.parameters.loaded_params`), and Eq. (10) (:func:`~zrm_pin.model.design.balance_residual`)
applies unchanged.
The payload's CM sits on link 9 at ``s = l9 - offset[0]`` (E is at ``s = l9``; the offset is in link 9's
frame, whose x axis points from E towards S).

**Perpendicular offsets are refused.** A payload offset perpendicular to link 9 (``offset[1] != 0``) moves
link 9's CM off its line. Eq. (10)'s ``lc`` (and a ``Params``) hold CMs on the link lines only; balancing
that offset would take perpendicular first moments on other links (a second set of six conditions, decoupled
from Eq. (10)), which a ``Params`` cannot carry. :func:`loaded_params` and :func:`rebalance` refuse it in one
line; counter-masses lie on the link lines.

The balancing penalty (:meth:`Rebalanced.penalty`): the added mass [kg], the sum of ``h_ii`` [kg m^2] before
and after (and their ratio), and the peak motor torques of the paper's motion (A to B in 1.5 s, planned on
the arm's reactionless plane) before and after.
"""

from __future__ import annotations

import functools
import itertools
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .counter_masses import (
    DEFAULT_LINKS,
    CounterMass,
    counter_mass_places,
    default_counter_masses,
    fixed_place_comparison,
    fixed_place_masses,
    with_masses,
)
from .errors import ParamsError
from .model.analytic import mass_matrix_diagonal
from .model.design import CONDITIONS, balance_residual, place_counter_masses, solve_balance
from .model.hardware import POSITIONS, CounterMassBody, Payload
from .model.parameters import Params, loaded_params, lump, payload_body
from .model.robot import check_balance, gravity_check_text

if TYPE_CHECKING:
    from .arm import Arm

__all__ = ["PAPER_MOTION", "POSITIONS", "CounterMass", "Rebalanced", "default_counter_masses", "format_rebalanced",
           "loaded_params", "lump", "place_freely", "rebalance"]

#: The paper's motion for the torque penalty: start and goal (x, y) [m] and the quintic's duration [s].
PAPER_MOTION = ((0.50, 0.50), (0.55, 0.90), 1.5)

@dataclass(frozen=True, eq=False)
class Rebalanced:
    """A loaded arm re-balanced (Eq. (10) restored), and what it took.

    Attributes:
        original: The loaded arm as given.
        params: The re-balanced links (counter-masses lumped, or CMs moved), without the payload.
        payload: The payload, unchanged (None: none).
        method: ``"counter-masses"`` (at fixed places), ``"counter-masses placed freely"`` or ``"moved CMs"``.
        counter_masses: The places of the counter-masses (placed freely: the solved positions; none when CMs moved).
        masses: The solved mass of each counter-mass [kg], >= 0.
        moved: The links whose CM was allowed to move (none with counter-masses).
        residual_before: Eq. (10)'s ``A lc - r`` of the loaded arm as given, six rows [kg m].
        residual_after: The same for the re-balanced loaded arm [kg m].
        objective: Placed freely: the objective (``"least-mass"``, ``"least-inertia"``, ``"min-norm"``), else None.
        statement: Placed freely: the optimisation solved, in one line; else ``""``.
        least_mass: Placed freely: the least added mass with those links [kg] (the linear programme's optimum).
        mass_budget: Placed freely by least-inertia: the most added mass allowed [kg], else None.
        counter_mass_links: Placed freely: the links allowed to carry one, else none.
    """

    original: Arm
    params: Params
    payload: Payload | None
    method: str
    counter_masses: tuple[CounterMass, ...]
    masses: tuple[float, ...]
    moved: tuple[int, ...]
    residual_before: NDArray[np.float64]
    residual_after: NDArray[np.float64]
    objective: str | None = None
    statement: str = ""
    least_mass: float | None = None
    mass_budget: float | None = None
    counter_mass_links: tuple[int, ...] = ()

    @functools.cached_property
    def arm(self) -> Arm:
        """The re-balanced arm carrying the payload (the original's limits, motors and friction)."""
        from .arm import Arm

        a = self.original
        return Arm(self.params, a.limits, name=f"{a.name} re-balanced", payload=self.payload, motors=a.motors,
                   friction=a.friction)

    @property
    def added_mass(self) -> float:
        """The mass added by re-balancing [kg] (0 when CMs moved)."""
        return float(sum(self.masses))

    def bodies(self) -> tuple[CounterMassBody, ...]:
        """Return the counter-masses to build (mass > 0), as a parameter file's ``[[counter_mass]]`` entries."""
        return tuple(CounterMassBody(c.link, m, c.position) for c, m in zip(self.counter_masses, self.masses,
                                                                              strict=True) if m > 0)

    @property
    def lc_change(self) -> NDArray[np.float64]:
        """How far each link's CM moved, re-balanced minus given ``lc`` (counter-masses lumped) [m]."""
        return np.subtract(self.params.lc, self.original.params.lc)

    def h_sums(self) -> tuple[float, float]:
        """Return the sum of ``h_ii`` of the links and payload (Eq. A1 on the equivalent links), before and after
        [kg m^2]."""
        before = loaded_params(self.original.params, self.payload)
        after = loaded_params(self.params, self.payload)
        return float(mass_matrix_diagonal(before).sum()), float(mass_matrix_diagonal(after).sum())

    def penalty(self, start: Sequence[float] = PAPER_MOTION[0], goal: Sequence[float] = PAPER_MOTION[1],
                duration: float = PAPER_MOTION[2]) -> dict[str, Any]:
        """Return the balancing penalty, with the paper's motion planned on the loaded arm before and after.

        Each motion is :func:`zrm_pin.motion.plan` (quintic, plane chosen for that arm) from ``start`` to
        ``goal`` [m] in ``duration`` [s], under the arm's gravity and again in space (g = 0): with gravity the
        arm as given also holds the payload's weight, which the re-balanced arm does not; in space the torques
        are the inertial part alone, which the added inertia raises.

        Returns:
            ``added_mass`` [kg]; ``h_sum_before``, ``h_sum_after`` [kg m^2], ``h_ratio``;
            ``peak_torque_before``, ``peak_torque_after`` (per motor [N m]), ``torque_ratio`` (per motor),
            and the same in space with the suffix ``_space``; ``peak_base_moment_before``,
            ``peak_base_moment_after`` [N m]; ``reactionless_before``, ``reactionless_after``; ``motion``
            (``start``, ``goal``, ``duration``, ``b_before``, ``b_after`` [rad]).
        """
        from .motion import plan

        h0, h1 = self.h_sums()
        out: dict[str, Any] = {"added_mass": self.added_mass, "h_sum_before": h0, "h_sum_after": h1,
                               "h_ratio": h1 / h0}
        runs = {}
        for suffix, (a0, a1) in (("", (self.original, self.arm)),
                                 ("_space", (self.original.without_gravity(), self.arm.without_gravity()))):
            m0 = plan(a0, start, goal, duration=duration).summary()
            m1 = plan(a1, start, goal, duration=duration).summary()
            t0, t1 = np.array(m0["peak_torque"]), np.array(m1["peak_torque"])
            out |= {f"peak_torque_before{suffix}": t0.tolist(), f"peak_torque_after{suffix}": t1.tolist(),
                    f"torque_ratio{suffix}": (t1 / t0).tolist()}
            runs[suffix] = (m0, m1)
        m0, m1 = runs[""]
        return out | {"peak_base_moment_before": m0["peak_base_moment"],
                      "peak_base_moment_after": m1["peak_base_moment"],
                      "reactionless_before": m0["reactionless"], "reactionless_after": m1["reactionless"],
                      "motion": {"start": [float(v) for v in start], "goal": [float(v) for v in goal],
                                 "duration": float(duration), "b_before": m0["b"], "b_after": m1["b"]}}

    def summary(self, n: int = 1000) -> dict[str, Any]:
        """Return everything ``zrm design --payload M`` prints (JSON-ready, SI units).

        Args:
            n: Random configurations of the Pinocchio check of the re-balanced loaded arm.

        Returns:
            ``payload``, ``method``, ``counter_masses`` (``link``, ``position`` [m], ``mass`` [kg]), ``moved``,
            ``lc_before``, ``lc_after`` [m], ``conditions`` (names), ``residual_before``, ``residual_after``
            (six rows [kg m]), ``unloaded_residual`` (the re-balanced links without the payload, [kg m]),
            ``lambda_before``, ``lambda_after``, ``penalty`` (:meth:`penalty`), ``check`` (Pinocchio's
            :func:`~zrm_pin.model.robot.check_balance` on the loaded re-balanced robot, with its gravity torque at
            the arm's g too), ``params``; ``added_mass`` [kg], ``objective``, ``statement``, ``least_mass`` [kg],
            ``mass_budget`` [kg] (placed freely, else None); ``fixed_places``: placed freely, the fixed places on
            the same links compared (:func:`~zrm_pin.counter_masses.fixed_place_comparison`), else None.
        """

        return {
            "payload": None if self.payload is None else self.payload.as_dict(),
            "method": self.method,
            "added_mass": self.added_mass, "objective": self.objective, "statement": self.statement,
            "least_mass": self.least_mass, "mass_budget": self.mass_budget,
            "counter_masses": [{"link": c.link, "position": c.position, "mass": mass}
                               for c, mass in zip(self.counter_masses, self.masses, strict=True)],
            "moved": list(self.moved),
            "lc_before": list(self.original.params.lc), "lc_after": list(self.params.lc),
            "conditions": [name for name, _ in CONDITIONS],
            "residual_before": self.residual_before.tolist(), "residual_after": self.residual_after.tolist(),
            "unloaded_residual": balance_residual(self.params).tolist(),
            "lambda_before": self.original.lam.tolist(), "lambda_after": self.arm.lam.tolist(),
            "penalty": self.penalty(),
            "check": check_balance(self.arm.robot, n),
            "params": self.params.as_dict(),
            "fixed_places": (fixed_place_comparison(self.original.params, self.payload, self.counter_mass_links)
                             if self.method == "counter-masses placed freely" else None),
        }

    def write_params(self, path: str | os.PathLike[str], links: Params | None = None,
                     earlier: Sequence[CounterMassBody] = ()) -> None:
        """Write the re-balanced parameter file, with its payload (and the arm's motors and friction), atomically.

        Counter-masses are written as ``[[counter_mass]]`` entries beside the links' own ``l``, ``m``, ``I`` and
        ``lc`` (the arm's as given); loading the file folds them in again. Moved CMs are written as the links' new
        ``lc``.

        Args:
            path: Where to write [a TOML file].
            links: The links' own values when the arm's already hold ``earlier`` counter-masses folded in (a
                parameter file with ``[[counter_mass]]`` entries); default the arm's.
            earlier: Those counter-masses, written before the new ones.
        """
        from .model.parameter_file import save_params

        a = self.original
        if self.method == "moved CMs":
            save_params(self.params, path, payload=self.payload, motors=a.motors, friction=a.friction)
            return
        own = a.params if links is None else links
        save_params(own, path, payload=self.payload, motors=a.motors, friction=a.friction,
                    counter_masses=(*earlier, *self.bodies()))


def format_rebalanced(s: dict[str, Any]) -> str:
    """Return a :meth:`Rebalanced.summary` as the text ``zrm design --payload`` prints."""
    pay = s["payload"]
    head = "no payload" if pay is None else (f"payload {pay['mass']:g} kg, {pay['inertia']:g} kg m^2, offset "
                                             f"({pay['offset'][0]:g}, {pay['offset'][1]:g}) m on link 9")
    lines = [f"Re-balancing (Eq. 10) for {head}, by {s['method']}"
             + (f" ({s['objective']})" if s.get("objective") else "")]
    if s.get("statement"):
        lines.append(f"  solves: {s['statement']}")
    if s.get("lc_solved"):
        lines.append(f"  {s['lc_solved']}")
    if s["counter_masses"]:
        lines.append("what to build: a point mass on each link below, at its position on the link's line (measured "
                     "from the joint 'from' towards 'to'; negative is behind 'from')")
        lines.append(f"{'link':>4} {'position [m]':>13} {'from':>5} {'to':>3} {'mass [kg]':>10}")
        for c in s["counter_masses"]:
            frm, to = POSITIONS[c["link"]]
            lines.append(f"{c['link']:>4} {c['position']:13.4f} {frm:>5} {to:>3} {c['mass']:10.4f}")
    fixed = s.get("fixed_places")
    if fixed:
        lines.append(_fixed_text(fixed, s))
    lines.append(f"{'i':>2} {'lc start [m]' if s.get('lc_solved') else 'lc given [m]':>13} {'lc re-balanced':>15}")
    for i in range(9):
        lines.append(f"{i + 1:>2} {s['lc_before'][i]:13.6f} {s['lc_after'][i]:15.6f}")
    lines.append(f"{'condition':<10} {'loaded, given':>14} {'re-balanced':>12} {'without payload':>16}  [kg m]")
    for k, name in enumerate(s["conditions"]):
        lines.append(f"{name:<10} {s['residual_before'][k]:14.3e} {s['residual_after'][k]:12.3e} "
                     f"{s['unloaded_residual'][k]:16.3e}")
    pen = s["penalty"]
    lam0, lam1 = s["lambda_before"], s["lambda_after"]
    lines.append(f"plane normal lambda: given {lam0[1]:.6f} {lam0[2]:.6f}, re-balanced {lam1[1]:.6f} {lam1[2]:.6f}")
    lines.append(f"penalty: added mass {pen['added_mass']:.4f} kg; sum h_ii {pen['h_sum_before']:.5f} -> "
                 f"{pen['h_sum_after']:.5f} kg m^2 (x {pen['h_ratio']:.3f})")
    mo = pen["motion"]
    lines.append(f"motion ({mo['start'][0]:g}, {mo['start'][1]:g}) -> ({mo['goal'][0]:g}, {mo['goal'][1]:g}) m in "
                 f"{mo['duration']:g} s on each arm's plane:")
    for suffix, label in (("", "peak torques [N m]"), ("_space", "in space (g = 0)")):
        t0, t1, ratio = (pen[f"{key}{suffix}"] for key in ("peak_torque_before", "peak_torque_after", "torque_ratio"))
        lines.append(f"  {label + ':':<20} " + ", ".join(f"{a:.4f} -> {b:.4f} (x {q:.3f})"
                                                          for a, b, q in zip(t0, t1, ratio, strict=True)))
    lines.append(f"  peak base moment [N m]: {pen['peak_base_moment_before']:.3e} -> "
                 f"{pen['peak_base_moment_after']:.3e} (reactionless: {str(pen['reactionless_before']).lower()} -> "
                 f"{str(pen['reactionless_after']).lower()})")
    c = s["check"]
    lines.append(f"Pinocchio check of the loaded re-balanced arm on {c['configurations']} configurations: "
                 f"max |h_ij| {c['max_off_diagonal']:.3e} kg m^2, max dh_ii {c['max_diagonal_change']:.3e} kg m^2, "
                 f"max |r_cm| {c['max_cm_offset']:.3e} m, {gravity_check_text(c)}")
    return "\n".join(lines)


def _fixed_text(fixed: dict[str, Any], s: dict[str, Any]) -> str:
    """Return the line comparing a free placement with the fixed places on the same links."""
    if "error" in fixed:
        return f"fixed places ({fixed['places']}): no solution ({fixed['error']})"
    pen = s["penalty"]
    if fixed["added_mass"] == 0:
        return (f"fixed places ({fixed['places']}): no mass added, as placed freely: the loaded arm meets Eq. (10) "
                "already")
    return (f"fixed places ({fixed['places']}): added mass {fixed['added_mass']:.4f} kg, sum h_ii "
            f"{fixed['h_sum']:.5f} kg m^2; placed freely: {pen['added_mass']:.4f} kg "
            f"(x {pen['added_mass'] / fixed['added_mass']:.3f}), {pen['h_sum_after']:.5f} kg m^2 "
            f"(x {pen['h_sum_after'] / fixed['h_sum']:.3f})")


def place_freely(arm: Arm, objective: str = "least-mass", counter_mass_links: Iterable[int] | None = None,
                 reach: Sequence[tuple[float, float]] | None = None,
                 mass_budget: float | None = None) -> Rebalanced:
    """Re-balance the loaded arm by counter-masses whose places and masses are both chosen (module docstring).

    Args:
        arm: The loaded arm (an :class:`~zrm_pin.arm.Arm`; its payload, if any, on link 9).
        objective: ``"least-mass"`` (the linear programme, exact), ``"least-inertia"`` (least added ``sum h_ii``
            within ``mass_budget``) or ``"min-norm"`` (least ``sum m_j^2``); :data:`~zrm_pin.model.design.OBJECTIVES`.
        counter_mass_links: The links (1..9) that may carry one counter-mass each (default :data:`DEFAULT_LINKS`).
        reach: Per allowed link (sorted by link), ``(lo, hi)`` [m] measured like ``lc`` (default ``(-l_j, l_j)``;
            ``lo == hi`` names a point).
        mass_budget: Most added mass [kg], least-inertia only (default twice the least).

    Returns:
        The re-balanced design (:class:`~zrm_pin.rebalancing.Rebalanced`, method ``"counter-masses placed
        freely"``), its places the solved positions.

    Raises:
        ParamsError: Bad links, reach or budget, a payload off link 9's line, or no solution (the message names
            the conditions of Eq. (10) left unmet and the links to allow, or the least mass the budget needs).
    """
    from .arm import an_arm

    arm = an_arm(arm, "place_freely")
    params, payload = arm.params, arm.payload
    loaded = loaded_params(params, payload)  # refuses a payload off link 9's line
    links: Any = DEFAULT_LINKS if counter_mass_links is None else counter_mass_links
    if isinstance(links, Iterable) and not isinstance(links, (str, bytes, dict)):
        links = tuple(itertools.islice(links, 10))  # read once: place_counter_masses checks them
    used, least, budget, statement = place_counter_masses(loaded, objective, links, mass_budget, reach)
    places = tuple(CounterMass(j, s) for j, s, _ in used)
    masses = tuple(m for _, _, m in used)
    new = with_masses(params, places, np.array(masses))
    return Rebalanced(arm, new, payload, "counter-masses placed freely", places, masses, (),
                      balance_residual(loaded), balance_residual(loaded_params(new, payload)), objective=objective,
                      statement=statement, least_mass=least, mass_budget=budget,
                      counter_mass_links=tuple(sorted(int(j) for j in links)))


def rebalance(arm: Arm, counter_masses: Iterable[CounterMass | tuple[int, float]] | None = None,
              movable: Iterable[int] | None = None, *, objective: str | None = None,
              counter_mass_links: Iterable[int] | None = None, reach: Sequence[tuple[float, float]] | None = None,
              mass_budget: float | None = None, scratch: bool = False) -> Rebalanced:
    """Restore Eq. (10) for the loaded arm (its links plus ``arm.payload``) by counter-masses or moved CMs.

    Args:
        arm: The loaded arm (an :class:`~zrm_pin.arm.Arm`; its payload, if any, on link 9).
        counter_masses: The fixed places of counter-masses (:class:`CounterMass` or ``(link, position [m])``
            pairs); their masses >= 0 are solved for. Default (when neither ``movable`` nor ``objective`` is
            given): :func:`default_counter_masses`.
        movable: Instead of counter-masses, the links (1..9) whose CM may move; the least Euclidean change of
            their ``lc`` [m] is taken (``scratch``: the least ``sum m_i lc_i^2``). Not with ``counter_masses``.
        objective: Counter-masses placed freely by this objective (:func:`place_freely`),
            with ``counter_mass_links``, ``reach`` [m] and ``mass_budget`` [kg]. Not with the other two ways.
        counter_mass_links: With ``objective``: the links that may carry one (default 1, 2, 3, 5, 9).
        reach: With ``objective``: per allowed link (sorted by link), ``(lo, hi)`` [m] (default ``(-l_j, l_j)``).
        mass_budget: With ``objective`` least-inertia: the most added mass [kg].
        scratch: With ``movable``: design the ``lc`` from scratch (the weighted minimum norm, ``w = m``, of the
            links' own CMs) rather than nearest the arm's.

    Returns:
        The re-balanced design (:class:`Rebalanced`): its links are again a ``Params``; the payload is unchanged.

    Raises:
        ParamsError: Two ways given, bad places or links, a payload offset off link 9's line, or no solution
            with what is allowed (the message names the condition of Eq. (10) left unmet and what to allow).
        PlanningError: ``arm`` is not an Arm.
    """
    from .arm import an_arm

    arm = an_arm(arm, "rebalance")
    params, payload = arm.params, arm.payload
    before = balance_residual(loaded_params(params, payload))  # refuses a payload off link 9's line
    ways = [name for name, v in (("counter_masses", counter_masses), ("movable", movable), ("objective", objective))
            if v is not None]
    if len(ways) > 1:
        raise ParamsError(ways[1], None, "give one of counter_masses (fixed places), objective (placed freely) or "
                          f"movable (moved CMs), not both {' and '.join(ways[:2])}: counter-masses are added to the "
                          "links as they are, moved CMs change the links themselves")
    free = {"counter_mass_links": counter_mass_links, "reach": reach, "mass_budget": mass_budget}
    stray = [name for name, v in free.items() if v is not None]
    if objective is None and stray:
        raise ParamsError(stray[0], free[stray[0]], f"{stray[0]} places counter-masses freely; give objective = "
                          "'least-mass' (or 'least-inertia') with it, or leave it out")
    if objective is not None:
        return place_freely(arm, objective, counter_mass_links, reach, mass_budget)
    if movable is not None:
        return _moved_cms(arm, movable, before, scratch)
    places = default_counter_masses(params) if counter_masses is None else counter_mass_places(counter_masses)
    c = fixed_place_masses(params, payload, places)
    new = with_masses(params, places, c)
    return Rebalanced(arm, new, payload, "counter-masses", places, tuple(float(v) for v in c), (), before,
                      balance_residual(loaded_params(new, payload)))


def _moved_cms(arm: Arm, movable: Iterable[int], before: NDArray[np.float64], scratch: bool) -> Rebalanced:
    """Return the arm re-balanced by moving the CMs of ``movable`` (least change, or from scratch)."""
    params, payload = arm.params, arm.payload
    if isinstance(movable, Iterable) and not isinstance(movable, (str, bytes)):
        movable = list(itertools.islice(movable, 10))  # read once: solve_balance checks the links
    loaded = loaded_params(params, payload)
    body = payload_body(params, payload)
    # solve on the equivalent links: link 9's equivalent lc moves by m9 / (m9 + mp) of its own CM's move,
    # so weighting it by ((m9 + mp) / m9)^2 makes the least change Euclidean in the links' own lc
    w = np.ones(9)
    w[8] = (loaded.m[8] / params.m[8]) ** 2
    near = np.asarray(loaded.lc, dtype=float)
    if scratch:  # m_i lc_i^2 of the links' own CMs: link 9's is (m9' / m9) m9' (lc9' - mp s / m9')^2
        w = np.asarray(params.m, dtype=float)
        w[8] = loaded.m[8] ** 2 / params.m[8]
        near = np.zeros(9)
        if body:
            near[8] = body[0][2] * body[0][1] / loaded.m[8]
    solved = solve_balance(loaded, weights=w, near=near, movable=movable)
    lc = list(solved.lc)
    if body:
        _, s, mp, _ = body[0]
        lc[8] = (loaded.m[8] * lc[8] - mp * s) / params.m[8]
    new = replace(params, lc=tuple(lc))
    moved = tuple(sorted({int(j) for j in movable}))  # checked by solve_balance
    return Rebalanced(arm, new, payload, "moved CMs", (), (), moved, before,
                      balance_residual(loaded_params(new, payload)))
