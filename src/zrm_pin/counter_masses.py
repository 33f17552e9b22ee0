"""Where counter-masses go and how heavy they are: at fixed places, or placed freely by an exact linear programme.

**Fixed places** (:class:`CounterMass`, :func:`default_counter_masses`, :func:`fixed_place_masses`): the user names
points on links; the masses (>= 0) that restore Eq. (10) of the loaded links are solved for. Eq. (10)'s residual
is affine in those masses, so this is a linear programme (least total mass, HiGHS); with the five default places
of a payload the 6 x 5 system has rank 5 and its solution is unique: nothing is chosen.

**Default places** (:func:`default_counter_masses`), the parallelogram chain a builder would use: link 9 at W
(``s = -l3``, the far end of link 9 from E: balances the payload about S), link 5 at R (``s = -l2``, the far end
of link 5 from S: balances what link 5 carries at S about P), and links 1, 2, 3 at their own counterweights
behind O (``s = lc_i`` when ``lc_i < 0``, as in Table I, else ``-l_i / 2``). For a payload on link 9's line they
always suffice: masses at E and W balance about S, at S and R about P, and what is left at P is balanced behind O
by link 1 (links 2 and 3 take what the arm's own residual needs).

**Placed freely** (:func:`~zrm_pin.rebalancing.place_freely` builds the re-balanced arm): one counter-mass on each
allowed link, its position ``s_j`` and mass ``m_j`` both chosen, by default anywhere on the link's line with ``|s_j|
<= l_j`` (behind the joint too: :func:`~zrm_pin.model.design.counter_mass_reach`), or within bounds the user gives per
link. Eq. (10) is linear in the masses and the first moments ``u_j = m_j s_j``, and the bounds are ``lo_j m_j <= u_j
<= hi_j m_j``: least added mass is a linear programme in ``(m, u)``, solved exactly (scipy's HiGHS), the least-inertia
tie-break among its optima and the least-inertia objective (the added ``sum h_ii = sum u_j^2 / m_j + c_j m_j``,
convex, within a mass budget) by linear programmes of its tangent planes (cutting planes) refined by SLSQP
(:func:`~zrm_pin.model.design.place_counter_masses`, the same solver as ``zrm design --objective``).

When no solution exists (negative masses needed, or a condition untouched by the places or links allowed),
:class:`~zrm_pin.errors.ParamsError` names the condition of Eq. (10) left unmet and what to allow.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ._checks import shown
from .errors import ParamsError
from .model.design import (
    CONDITIONS,
    balance_residual,
    condition_text,
    links_text,
    unmet_conditions,
)
from .model.hardware import Payload
from .model.parameters import MAX_MAGNITUDE, Params, loaded_params, lump, payload_body

if TYPE_CHECKING:
    pass

__all__ = ["DEFAULT_LINKS", "CounterMass", "counter_mass_places", "default_counter_masses", "fixed_place_comparison",
           "fixed_place_masses", "with_masses"]

#: The links a payload's counter-masses go on by default, free or fixed: those of :func:`default_counter_masses`.
DEFAULT_LINKS = (1, 2, 3, 5, 9)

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


def counter_mass_places(value: object) -> tuple[CounterMass, ...]:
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


def fixed_place_masses(params: Params, payload: Payload | None, places: Sequence[CounterMass]) -> NDArray[np.float64]:
    """Return the counter-masses [kg] (>= 0) at fixed places that restore Eq. (10), or raise saying why not.

    The masses solve a linear programme (least total, HiGHS); with as many independent places as the conditions
    they touch, the balancing masses are unique and the programme chooses nothing.
    """
    from scipy.optimize import linprog, nnls

    k = len(places)
    res0, J = _unit_columns(params, payload, places)
    zero = np.zeros(k)

    def unmet(c: NDArray[np.float64]) -> list[int]:
        return unmet_conditions(loaded_params(with_masses(params, places, c), payload))

    if not unmet(zero):
        return zero
    c = None
    if k:
        lp = linprog(np.ones(k), A_eq=J, b_eq=-res0, bounds=(0, None), method="highs")
        if lp.status == 0:
            c = np.maximum(np.asarray(lp.x, dtype=float), 0.0)
            active = c > 1e-9 * max(float(c.max()), 1e-300)
            for _ in range(3):  # polish on the active places: the LP solves only to its feasibility tolerance
                left = balance_residual(loaded_params(with_masses(params, places, c), payload))
                step = np.linalg.lstsq(J[:, active], -left, rcond=None)[0]
                c[active] = np.maximum(c[active] + step, 0.0)
            if unmet(c):
                c = None
    if c is not None:
        return c
    # why not: the least-squares masses >= 0 and the conditions they leave
    c_nn = nnls(J, -res0)[0] if k else zero
    left = balance_residual(loaded_params(with_masses(params, places, c_nn), payload))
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


def with_masses(params: Params, places: Sequence[CounterMass], c: NDArray[np.float64]) -> Params:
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




def fixed_place_comparison(params: Params, payload: Payload | None,
                           links: Iterable[int] = DEFAULT_LINKS) -> dict[str, object]:
    """Return the fixed-place re-balancing of the same loaded links, to compare with a free placement.

    The places are :func:`default_counter_masses` on ``links`` (those of the free placement); their masses are
    :func:`fixed_place_masses`.

    Returns:
        ``places`` (words), ``added_mass`` [kg], ``rank`` of Eq. (10)'s 6 x k system at those places and
        ``unique`` (rank k: the masses are the one solution), ``h_sum`` (the loaded re-balanced arm's ``sum h_ii``
        [kg m^2]) and ``counter_masses`` (``link``, ``position`` [m], ``mass`` [kg]); or ``places`` and ``error``,
        the one-line reason the fixed places cannot balance it.
    """
    from .errors import ZrmError
    from .model.analytic import mass_matrix_diagonal

    allowed = set(links)
    places = tuple(c for c in default_counter_masses(params) if c.link in allowed)
    named = {9: "link 9 at W", 5: "link 5 at R"}
    words = ", ".join(named.get(c.link, f"link {c.link} behind O") for c in places) or "none on these links"
    try:
        c = fixed_place_masses(params, payload, places)
    except ZrmError as exc:
        return {"places": words, "error": str(exc)}
    new = with_masses(params, places, c)
    _, J = _unit_columns(params, payload, places)
    return {"places": words, "added_mass": float(c.sum()), "rank": int(np.linalg.matrix_rank(J)),
            "unique": bool(np.linalg.matrix_rank(J) == len(places)),
            "h_sum": float(mass_matrix_diagonal(loaded_params(new, payload)).sum()),
            "counter_masses": [{"link": p.link, "position": p.position, "mass": float(m)}
                               for p, m in zip(places, c, strict=True)]}
