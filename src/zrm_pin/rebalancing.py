"""Re-balancing a loaded arm: counter-masses or moved CMs that restore Eq. (10), and what they cost.

A payload (:class:`~zrm_pin.model.hardware.Payload`) on link 9 breaks every condition of Eq. (10): the system
CM leaves O (gravity then loads the base) and H gets off-diagonal terms (a motion on the plane then pushes
the base). :func:`rebalance` restores Eq. (10) in one of two ways a builder can make:

(a) **Counter-masses** (the default): point masses at positions the user names on the links the user allows;
    their masses (>= 0) are solved for, with the least added mass when several choices balance.
(b) **Moved CMs** (``movable``): the CM distances ``lc`` of the links the user lets move change, by the least
    Euclidean change from the arm's own ``lc`` (:func:`~zrm_pin.model.design.solve_balance` with ``movable``);
    masses and inertias about the CMs stay.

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

**Default counter-masses** (:func:`default_counter_masses`), the parallelogram chain a builder would use:
link 9 at W (``s = -l3``, the far end of link 9 from E: balances the payload about S), link 5 at R
(``s = -l2``, the far end of link 5 from S: balances what link 5 carries at S about P), and links 1, 2, 3 at
their own counterweights behind O (``s = lc_i`` when ``lc_i < 0``, as in Table I, else ``-l_i / 2``). For a
payload on link 9's line they always suffice: masses at E and W balance about S, at S and R about P, and
what is left at P is balanced behind O by link 1 (links 2 and 3 take what the arm's own residual needs).

When no solution exists (negative masses needed, or a condition untouched by the counter-masses or links
allowed), :class:`~zrm_pin.errors.ParamsError` names the condition of Eq. (10) left unmet and what to allow.

The balancing penalty (:meth:`Rebalanced.penalty`): the added mass [kg], the sum of ``h_ii`` [kg m^2] before
and after (and their ratio), and the peak motor torques of the paper's motion (A to B in 1.5 s, planned on
the arm's reactionless plane) before and after.
"""

from __future__ import annotations

import functools
import itertools
import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ._checks import shown
from .errors import ParamsError
from .model.analytic import mass_matrix_diagonal
from .model.design import (
    CONDITIONS,
    balance_residual,
    condition_text,
    links_text,
    solve_balance,
    unmet_conditions,
)
from .model.hardware import Payload
from .model.parameters import MAX_MAGNITUDE, Params, loaded_params, lump, payload_body
from .model.robot import check_balance, gravity_check_text

if TYPE_CHECKING:
    from .arm import Arm

__all__ = ["PAPER_MOTION", "POSITIONS", "CounterMass", "Rebalanced", "default_counter_masses", "format_rebalanced",
           "loaded_params", "lump", "rebalance"]

#: Where a position on each link is measured from and towards (as its ``lc``): link -> (from, towards).
POSITIONS = {1: ("O", "P"), 2: ("O", "Q"), 3: ("O", "T"), 4: ("Q", "R"), 5: ("P", "S"), 6: ("T", "U"),
             7: ("P", "U"), 8: ("U", "W"), 9: ("S", "E")}

#: The paper's motion for the torque penalty: start and goal (x, y) [m] and the quintic's duration [s].
PAPER_MOTION = ((0.50, 0.50), (0.55, 0.90), 1.5)

#: Most counter-masses taken (a builder names a few).
MAX_COUNTER_MASSES = 64


def _joint_points(p: Params) -> dict[int, dict[str, float]]:
    """Return the joints of each link as positions measured like its ``lc`` [m] (mechanism notes)."""
    l1, l2, l3, _, l5, _, _, _, l9 = p.l
    return {1: {"P": l1}, 2: {"Q": l2}, 3: {"T": l3}, 4: {"Q": 0.0, "R": l1}, 5: {"R": -l2, "P": 0.0, "S": l5},
            6: {"T": 0.0, "U": l1}, 7: {"P": 0.0, "U": l3}, 8: {"U": 0.0, "W": l5}, 9: {"W": -l3, "S": 0.0, "E": l9}}


@dataclass(frozen=True)
class CounterMass:
    """A place for a counter-mass: a point on a link's line (its mass is solved for).

    Attributes:
        link: The link, 1..9.
        position: Where on the link [m], measured like the link's ``lc`` (:data:`POSITIONS`): on link 9,
            ``-l3`` is W and ``l9`` is E; on links 1..3, negative is behind O.
    """

    link: int
    position: float

    def __post_init__(self) -> None:
        link = self.link
        if isinstance(link, (bool, np.bool_)) or not isinstance(link, (int, np.integer)) or not 1 <= link <= 9:
            raise ParamsError("counter_masses", link, f"counter-mass link = {shown(link)} is not a link; give a "
                              "link number 1..9")
        pos = self.position
        if isinstance(pos, (bool, np.bool_, str, bytes)):
            raise ParamsError("counter_masses", pos, f"counter-mass position = {shown(pos)} is not a number; give "
                              "a position on the link [m]")
        try:
            s = float(pos)
        except (TypeError, ValueError, OverflowError):
            raise ParamsError("counter_masses", pos, f"counter-mass position = {shown(pos)} is not a number; give "
                              "a position on the link [m]") from None
        if not (math.isfinite(s) and abs(s) <= MAX_MAGNITUDE):
            raise ParamsError("counter_masses", pos, f"counter-mass position = {shown(pos)} on link {link} must be "
                              f"finite and at most {MAX_MAGNITUDE:g} m in magnitude; give a position on the link [m]")
        object.__setattr__(self, "link", int(link))
        object.__setattr__(self, "position", s)

    def describe(self) -> str:
        """Return ``"link 9 at -0.2 m"`` for messages and tables."""
        return f"link {self.link} at {self.position:.4g} m"


def default_counter_masses(params: Params) -> tuple[CounterMass, ...]:
    """Return the default places of counter-masses (the parallelogram chain of the module docstring).

    Link 9 at W (``-l3``), link 5 at R (``-l2``), links 1, 2, 3 at their counterweights behind O (``lc_i`` when
    negative, else ``-l_i / 2``).
    """
    l1, l2, l3 = params.l[:3]
    tails = [lc if lc < 0 else -length / 2 for lc, length in zip(params.lc[:3], (l1, l2, l3), strict=True)]
    return (CounterMass(9, -l3), CounterMass(5, -l2), CounterMass(1, tails[0]), CounterMass(2, tails[1]),
            CounterMass(3, tails[2]))


def _counter_masses(value: object) -> tuple[CounterMass, ...]:
    """Return the counter-masses given as CounterMass or ``(link, position)`` pairs."""
    if isinstance(value, (str, bytes, dict)) or not isinstance(value, Iterable):
        raise ParamsError("counter_masses", value, f"counter_masses = {shown(value)} is not a list; give "
                          "CounterMass(link, position) or (link, position [m]) pairs")
    items = list(itertools.islice(value, MAX_COUNTER_MASSES + 1))
    if len(items) > MAX_COUNTER_MASSES:
        raise ParamsError("counter_masses", value, f"more than {MAX_COUNTER_MASSES} counter-masses; give fewer")
    out = []
    for item in items:
        if isinstance(item, CounterMass):
            out.append(item)
            continue
        if isinstance(item, (str, bytes)) or not isinstance(item, Sequence) or len(item) != 2:
            raise ParamsError("counter_masses", item, f"counter-mass {shown(item)} is not (link, position); give "
                              "a link number 1..9 and a position on it [m]")
        out.append(CounterMass(item[0], item[1]))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class Rebalanced:
    """A loaded arm re-balanced (Eq. (10) restored), and what it took.

    Attributes:
        original: The loaded arm as given.
        params: The re-balanced links (counter-masses lumped, or CMs moved), without the payload.
        payload: The payload, unchanged (None: none).
        method: ``"counter-masses"`` or ``"moved CMs"``.
        counter_masses: The places of the counter-masses (none when CMs moved).
        masses: The solved mass of each counter-mass [kg], >= 0.
        moved: The links whose CM was allowed to move (none with counter-masses).
        residual_before: Eq. (10)'s ``A lc - r`` of the loaded arm as given, six rows [kg m].
        residual_after: The same for the re-balanced loaded arm [kg m].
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
            the arm's g too), ``params``.
        """

        return {
            "payload": None if self.payload is None else self.payload.as_dict(),
            "method": self.method,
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
        }

    def write_params(self, path: str | os.PathLike[str]) -> None:
        """Write the re-balanced parameter file, with its payload (and the arm's motors and friction), atomically."""
        from .model.parameter_file import save_params

        a = self.original
        save_params(self.params, path, payload=self.payload, motors=a.motors, friction=a.friction)


def format_rebalanced(s: dict[str, Any]) -> str:
    """Return a :meth:`Rebalanced.summary` as the text ``zrm design --payload`` prints."""
    pay = s["payload"]
    head = "no payload" if pay is None else (f"payload {pay['mass']:g} kg, {pay['inertia']:g} kg m^2, offset "
                                             f"({pay['offset'][0]:g}, {pay['offset'][1]:g}) m on link 9")
    lines = [f"Re-balancing (Eq. 10) for {head}, by {s['method']}"]
    if s["counter_masses"]:
        lines.append(f"{'link':>4} {'position [m]':>13} {'from':>5} {'to':>3} {'mass [kg]':>10}")
        for c in s["counter_masses"]:
            frm, to = POSITIONS[c["link"]]
            lines.append(f"{c['link']:>4} {c['position']:13.4f} {frm:>5} {to:>3} {c['mass']:10.4f}")
    lines.append(f"{'i':>2} {'lc given [m]':>13} {'lc re-balanced':>15}")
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


def _unit_columns(params: Params, payload: Payload | None,
                  places: Sequence[CounterMass]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(res0, J)``: Eq. (10)'s residual of the loaded links and its change per kg at each place.

    The residual is affine in the counter-masses (it is linear in the links' masses and first moments), so
    the columns are exact to rounding.
    """
    pay = payload_body(params, payload)
    res0 = balance_residual(lump(params, pay))
    cols = [balance_residual(lump(params, [*pay, (c.link, c.position, 1.0, 0.0)])) - res0 for c in places]
    return res0, np.array(cols).reshape(len(places), 6).T


def _solve_masses(params: Params, payload: Payload | None, places: Sequence[CounterMass]) -> NDArray[np.float64]:
    """Return the counter-masses [kg] (>= 0, least total) that restore Eq. (10), or raise saying why not."""
    from scipy.optimize import linprog, nnls

    k = len(places)
    res0, J = _unit_columns(params, payload, places)
    zero = np.zeros(k)

    def unmet(c: NDArray[np.float64]) -> list[int]:
        return unmet_conditions(loaded_params(_with_masses(params, places, c), payload))

    if not unmet(zero):
        return zero
    c = None
    if k:
        lp = linprog(np.ones(k), A_eq=J, b_eq=-res0, bounds=(0, None), method="highs")
        if lp.status == 0:
            c = np.maximum(np.asarray(lp.x, dtype=float), 0.0)
            active = c > 1e-9 * max(float(c.max()), 1e-300)
            for _ in range(3):  # polish on the active places: the LP solves only to its feasibility tolerance
                left = balance_residual(loaded_params(_with_masses(params, places, c), payload))
                step = np.linalg.lstsq(J[:, active], -left, rcond=None)[0]
                c[active] = np.maximum(c[active] + step, 0.0)
            if unmet(c):
                c = None
    if c is not None:
        return c
    # why not: the least-squares masses >= 0 and the conditions they leave
    c_nn = nnls(J, -res0)[0] if k else zero
    left = balance_residual(loaded_params(_with_masses(params, places, c_nn), payload))
    rows = unmet(c_nn) or list(range(6))
    worst = max(rows, key=lambda r: abs(left[r]))
    tiny = 1e-12 * max(float(np.abs(J).max()) if k else 0.0, 1.0)
    touched = k > 0 and bool(np.any(np.abs(J[worst]) > tiny))
    given = "counter-masses on " + ", ".join(c.describe() for c in places) if places else "no counter-masses"
    why = "it would need negative masses" if touched else "no counter-mass allowed touches it"
    exact = "" if not unmet_conditions(params) else (" (the links do not meet Eq. (10) without the payload either: "
                                                    "make them exact first, solve_balance(params, near=params.lc))")
    raise ParamsError("counter_masses", [(c.link, c.position) for c in places],
                      f"re-balancing has no solution with {given}: {condition_text(rows)} "
                      f"cannot be met ({CONDITIONS[worst][0]} stays at {left[worst]:.3g} kg m; {why}); "
                      f"allow {_suggest(params, payload, worst, left[worst])}{exact}")


def _with_masses(params: Params, places: Sequence[CounterMass], c: NDArray[np.float64]) -> Params:
    """Return the links with counter-masses ``c`` [kg] lumped at their places."""
    return lump(params, [(p.link, p.position, float(m), 0.0) for p, m in zip(places, c, strict=True) if m > 0])


def _suggest(params: Params, payload: Payload | None, row: int, left: float) -> str:
    """Return where counter-masses would move condition ``row`` the other way (joints of links, behind O)."""
    points = [(link, name, s) for link, joints in _joint_points(params).items() for name, s in joints.items()]
    points += [(i, "O-", -params.l[i - 1] / 2) for i in (1, 2, 3)]
    places = [CounterMass(link, s) for link, _, s in points]
    _, J = _unit_columns(params, payload, places)
    tiny = 1e-12 * max(float(np.abs(J).max()), 1.0)
    good = [(abs(J[row, j]), link, name, s) for j, (link, name, s) in enumerate(points)
            if J[row, j] * left < -tiny]
    good.sort(reverse=True)
    if not good:
        links = sorted({link for j, (link, _, _) in enumerate(points) if abs(J[row, j]) > tiny})
        return f"a counter-mass on {links_text(links)}"
    picks = ", ".join(f"link {link} {'behind O' if name == 'O-' else 'at ' + name} ({s:.4g} m)"
                      for _, link, name, s in good[:3])
    return f"a counter-mass that moves it the other way, e.g. on {picks}"


def rebalance(arm: Arm, counter_masses: Iterable[CounterMass | tuple[int, float]] | None = None,
              movable: Iterable[int] | None = None) -> Rebalanced:
    """Restore Eq. (10) for the loaded arm (its links plus ``arm.payload``) by counter-masses or moved CMs.

    Args:
        arm: The loaded arm (an :class:`~zrm_pin.arm.Arm`; its payload, if any, on link 9).
        counter_masses: The places of counter-masses (:class:`CounterMass` or ``(link, position [m])`` pairs);
            their masses >= 0 are solved for, the least total when several balance. Default (and when
            ``movable`` is None): :func:`default_counter_masses`.
        movable: Instead of counter-masses, the links (1..9) whose CM may move; the least Euclidean change of
            their ``lc`` [m] is taken. Not with ``counter_masses``.

    Returns:
        The re-balanced design (:class:`Rebalanced`): its links are again a ``Params``; the payload is unchanged.

    Raises:
        ParamsError: Both ways given, bad places or links, a payload offset off link 9's line, or no solution
            with what is allowed (the message names the condition of Eq. (10) left unmet and what to allow).
        PlanningError: ``arm`` is not an Arm.
    """
    from .arm import an_arm

    arm = an_arm(arm, "rebalance")
    params, payload = arm.params, arm.payload
    before = balance_residual(loaded_params(params, payload))  # refuses a payload off link 9's line
    if counter_masses is not None and movable is not None:
        raise ParamsError("movable", movable, "give counter_masses or movable, not both: counter-masses are added "
                          "to the links as they are, moved CMs change the links themselves")
    if movable is not None:
        if isinstance(movable, Iterable) and not isinstance(movable, (str, bytes)):
            movable = list(itertools.islice(movable, 10))  # read once: solve_balance checks the links
        loaded = loaded_params(params, payload)
        # solve on the equivalent links: link 9's equivalent lc moves by m9 / (m9 + mp) of its own CM's move,
        # so weighting it by ((m9 + mp) / m9)^2 makes the least change Euclidean in the links' own lc
        w = np.ones(9)
        w[8] = (loaded.m[8] / params.m[8]) ** 2
        solved = solve_balance(loaded, weights=w, near=loaded.lc, movable=movable)
        lc = list(solved.lc)
        body = payload_body(params, payload)
        if body:
            _, s, mp, _ = body[0]
            lc[8] = (loaded.m[8] * lc[8] - mp * s) / params.m[8]
        new = replace(params, lc=tuple(lc))
        moved = tuple(sorted({int(j) for j in movable}))  # checked by solve_balance
        return Rebalanced(arm, new, payload, "moved CMs", (), (), moved, before,
                          balance_residual(loaded_params(new, payload)))
    places = default_counter_masses(params) if counter_masses is None else _counter_masses(counter_masses)
    c = _solve_masses(params, payload, places)
    new = _with_masses(params, places, c)
    return Rebalanced(arm, new, payload, "counter-masses", places, tuple(float(v) for v in c), (), before,
                      balance_residual(loaded_params(new, payload)))
