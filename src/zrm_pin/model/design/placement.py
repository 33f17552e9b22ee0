"""Counter-masses placed freely: the solver behind the design objectives' counter-mass designs.

One point mass ``dm_i >= 0`` at ``s_i`` on each allowed link, within a reach ``lo_i <= s_i <= hi_i`` (by default
:func:`counter_mass_reach`, ``|s_i| <= l_i``). With the added first moments ``n_i = dm_i s_i`` as unknowns, Eq. (10)
is linear in ``(n, dm)`` (:func:`_moment_system` reads ``B (m lc) = R m`` off the system) and the reach is
``lo_i dm_i <= n_i <= hi_i dm_i``: least added mass is a linear programme, solved exactly (scipy's HiGHS); the added
``sum h_ii = sum n_i^2 / dm_i + c_i dm_i`` (least-inertia, within a mass budget; among the least-mass designs, the
tie-break of least-mass) is convex: linear programmes of its tangent planes (cutting planes, HiGHS) bound it from
below until a design attains the bound, then SLSQP refines it. ``sum dm_i^2`` (min-norm) is solved by SLSQP from the
linear programme's solution. SLSQP works on an independent set of Eq. (10)'s rows (dependent rows make its
subproblem singular). Every design is polished with the positions fixed so that Eq. (10) holds to rounding.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from ..._checks import shown
from ...errors import ParamsError
from ..parameters import Params, a_params
from ._common import BALANCE_RTOL, _tolerance
from .conditions import balance_residual, balance_system, condition_text, links_text

#: Largest mass budget taken [kg].
MAX_BUDGET = 1e6

#: Least-inertia's default mass budget with counter-masses, in units of the least added mass (least-mass's).
BUDGET_FACTOR = 2.0


def counter_mass_reach(p: Params) -> tuple[tuple[float, float], ...]:
    """Return where a counter-mass may sit on each link: nine ``(-l_i, l_i)`` [m], measured like ``lc``.

    On the link's line, no farther from the point its ``lc`` is measured from than the link's length ``l_i``,
    on either side: a link may be extended past its joints as a counterweight arm, as Table I's links 1, 2, 3, 6
    and 7 are (their ``lc < 0``). Every joint of a link is within its reach (W and E of link 9, R and S of 5).
    """
    a_params(p)
    return tuple((-length, length) for length in p.l)


def _moment_system(p: Params) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(B, R, c)``: Eq. (10) in first moments, ``B (m * lc) = R m``, and sum h_ii's mass coefficients.

    ``A = B diag(m)`` and ``r = R m`` (Eq. (10)'s rows are linear in the masses and first moments), so both are
    read off :func:`balance_system` column by column; ``c`` is read off Eq. (A1) the same way:
    ``sum h_ii = sum_i (I_i + m_i lc_i^2) + c . m`` (``c_i`` [m^2]: where link i's mass is carried by the
    parallelograms; 0 on links 1..3).
    """
    from ..analytic import mass_matrix_diagonal

    m = np.asarray(p.m, dtype=float)
    A, r = balance_system(p)
    bare = replace(p, lc=(0.0,) * 9)
    h0 = float(mass_matrix_diagonal(bare).sum())
    R = np.zeros((6, 9))
    c = np.zeros(9)
    for j in range(9):
        bigger = list(p.m)
        bigger[j] = 2.0 * m[j]
        pj = replace(bare, m=tuple(bigger))
        R[:, j] = (balance_system(pj)[1] - r) / m[j]
        c[j] = (float(mass_matrix_diagonal(pj).sum()) - h0) / m[j]
    return A / m, R, c


def mass_budget_value(value: object) -> float:
    """Return a mass budget [kg] > 0, or raise."""
    from ..._checks import params_error, positive

    v = positive(value, "mass_budget", "kg", params_error("mass_budget", value))
    if v > MAX_BUDGET:
        raise ParamsError("mass_budget", value, f"mass_budget = {shown(value)} kg is more than {MAX_BUDGET:g} kg; "
                          "give a real mass [kg]")
    return v




def reach_bounds(p: Params, reach: Sequence[tuple[float, float]], cols: list[int]) -> NDArray[np.float64]:
    """Return the user's reach as a ``(k, 2)`` array [m], one ``(lo, hi)`` per allowed link (``cols``, 0-based),
    each checked by :func:`within_reach`."""
    if isinstance(reach, (str, bytes, dict)) or not isinstance(reach, Iterable):
        raise ParamsError("reach", reach, f"reach = {shown(reach)} is not a list; give one (lo, hi) [m] per link")
    rows = list(itertools.islice(reach, 10))
    if len(rows) != len(cols):
        raise ParamsError("reach", reach, f"reach has {len(rows)} intervals for {len(cols)} links; give one "
                          "(lo, hi) [m] per link allowed")
    out = np.zeros((len(cols), 2))
    for k, (j, pair) in enumerate(zip(cols, rows, strict=True)):
        if isinstance(pair, (str, bytes)) or not isinstance(pair, Sequence) or len(pair) != 2:
            raise ParamsError("reach", pair, f"reach[{k}] = {shown(pair)} is not (lo, hi); give two positions [m] "
                              f"on link {j + 1}")
        try:
            out[k] = within_reach(p, j + 1, pair[0], pair[1])
        except ParamsError as exc:
            raise ParamsError("reach", pair, f"reach[{k}] (link {j + 1}): {exc}") from None
    return out


def within_reach(p: Params, link: int, lo: float, hi: float) -> tuple[float, float]:
    """Return ``(lo, hi)`` [m], a place (``lo == hi``) or interval for a counter-mass on ``link`` (1..9), measured
    like its ``lc``, if it lies within the link's reach (:func:`counter_mass_reach`, ``|s| <= l``) with
    ``lo <= hi``; else raise naming the fix.

    Raises:
        ParamsError: ``p`` is not a Params, ``link`` not a link number, ``lo`` or ``hi`` not a finite number
            [m], ``lo > hi``, or the interval beyond the reach.
    """
    from ..._checks import count, params_error, real_number

    a_params(p)
    j = count(link, "link", 1, params_error("link", link), 9)
    ends = []
    for name, v in (("lo", lo), ("hi", hi)):
        x = real_number(v, name, params_error(name, v), "give a position [m]",
                        "is beyond every link; give a position on the link [m]", "give a finite position [m]")
        ends.append(x)
    lo, hi = ends
    if lo > hi:
        raise ParamsError("lo", (lo, hi), f"lo = {shown(lo)} m is beyond hi = {shown(hi)} m on link {j}; give "
                          "lo <= hi [m]")
    low, high = counter_mass_reach(p)[j - 1]
    if lo < low or hi > high:
        where = f"at {shown(lo)} m" if lo == hi else f"from {shown(lo)} m to {shown(hi)} m"
        name = "lo" if lo < low else "hi"
        raise ParamsError(name, (lo, hi), f"{name}: a counter-mass on link {j} {where} is beyond its reach |s| <= "
                          f"l{j} = {shown(high)} m from its joint; give positions from {shown(low)} to "
                          f"{shown(high)} m")
    return lo, hi


def counter_mass_design(p: Params, base: Params, objective: str, cols: list[int], budget: float | None,
                         reach: NDArray[np.float64] | None = None) -> tuple[
                             NDArray[np.float64], NDArray[np.float64], float | None, float]:
    """Return the positions [m] and masses [kg] of the counter-masses on ``cols`` that balance ``base`` best,
    the mass budget used (least-inertia: ``budget``, or twice the least mass when None) and the least mass."""
    from scipy.optimize import linprog

    B, R, c = _moment_system(p)
    k = len(cols)
    res0 = balance_residual(base)
    E = np.hstack([B[:, cols], -R[:, cols]])  # Eq. (10)'s residual is res0 + E [n; dm]
    if reach is None:
        reach = np.array(counter_mass_reach(p))[cols]
    lo, hi = reach[:, 0], reach[:, 1]
    eye = np.eye(k)
    G = np.vstack([np.hstack([eye, -np.diag(hi)]), np.hstack([-eye, np.diag(lo)])])  # G x <= 0: within reach
    bounds = [(None, None)] * k + [(0.0, None)] * k
    lp = linprog(np.r_[np.zeros(k), np.ones(k)], A_ub=G, b_ub=np.zeros(2 * k), A_eq=E, b_eq=-res0, bounds=bounds,
                 method="highs")
    if lp.status != 0:
        raise _no_solution(p, E, res0, G, cols, bounds)
    x = np.asarray(lp.x, dtype=float)
    least = float(x[k:].sum())
    if objective == "least-inertia" and budget is None:
        budget = BUDGET_FACTOR * least
    if objective == "least-inertia" and budget is not None and least > budget * (1 + 1e-9):
        raise ParamsError("mass_budget", budget, f"least-inertia with mass_budget = {budget:.4g} kg has no "
                          f"solution: balancing with counter-masses on {links_text([j + 1 for j in cols], 'and')} "
                          f"takes at least {least:.4g} kg (least-mass); give mass_budget >= that")
    A, r = balance_system(base)
    tol = max(_tolerance(A, r, np.asarray(base.lc, dtype=float)), BALANCE_RTOL * float(np.abs(E).max() *
                                                                                     np.abs(x).max()))
    if objective == "least-mass":  # the LP's optimum is often a face: of its designs, the one of least inertia
        x = _least_inertia(x, E, res0, G, c[cols], lo, hi, least, k, tol)
    elif objective == "least-inertia":
        x = _least_inertia(x, E, res0, G, c[cols], lo, hi, budget, k, tol)
    else:
        x = _convex_design(objective, x, E, res0, G, c[cols], budget, k, tol)
    n, dm = x[:k], np.maximum(x[k:], 0.0)
    return (*_polish(n, dm, lo, hi, B[:, cols], R[:, cols], res0, tol), budget, least)


def _least_inertia(x0: NDArray[np.float64], E: NDArray[np.float64], res0: NDArray[np.float64],
                   G: NDArray[np.float64], c: NDArray[np.float64], lo: NDArray[np.float64], hi: NDArray[np.float64],
                   budget: float | None, k: int, tol: float) -> NDArray[np.float64]:
    """Return the ``[n; dm]`` of least added ``sum h_ii = sum n_i^2 / dm_i + c_i dm_i`` within ``sum dm <= budget``.

    The perspective ``n^2 / d`` is the supremum of its tangent planes ``2 r n - r^2 d`` over the ratios ``r = n / d``
    (``(n - r d)^2 / d >= 0``), and ``r`` is a position within the reach: with a grid of ratios per link the problem
    is a linear programme (HiGHS) whose optimum is a lower bound; tangents added at the solution's own ratios make it
    tight there (cutting planes, until the bound and the design's true value agree to 1e-12). SLSQP then starts
    from that design; the better feasible one is kept (``x0``, the least-mass design, if neither is better).
    """
    from scipy.optimize import linprog

    def value(x: NDArray[np.float64]) -> float:
        n, dm = x[:k], x[k:]
        use = dm > 0
        return float(np.sum(n[use] ** 2 / dm[use]) + c @ dm)

    ratios = [list(np.linspace(lo[i], hi[i], 65)) for i in range(k)]
    row = np.r_[np.zeros(k), np.ones(k)]
    best = x0
    for _ in range(30):
        cuts = [(i, r) for i in range(k) for r in ratios[i]]
        A_cut = np.zeros((len(cuts), 3 * k))
        for m, (i, r) in enumerate(cuts):
            A_cut[m, [i, k + i, 2 * k + i]] = 2 * r, -r * r, -1.0
        A_ub = np.vstack([np.hstack([G, np.zeros((2 * k, k))]), A_cut])
        b_ub = np.zeros(2 * k + len(cuts))
        if budget is not None:
            A_ub, b_ub = np.vstack([A_ub, np.r_[row, np.zeros(k)]]), np.r_[b_ub, budget]
        lp = linprog(np.r_[np.zeros(k), c, np.ones(k)], A_ub=A_ub, b_ub=b_ub,
                     A_eq=np.hstack([E, np.zeros((E.shape[0], k))]), b_eq=-res0,
                     bounds=[(None, None)] * k + [(0.0, None)] * (2 * k), method="highs")
        if lp.status != 0:
            break
        x = np.asarray(lp.x[:2 * k], dtype=float)
        if value(x) < value(best):
            best = x
        if value(x) - float(lp.fun) <= 1e-12 * max(abs(float(lp.fun)), 1e-300):
            break
        for i in range(k):
            if x[k + i] > 0:
                ratios[i].append(float(np.clip(x[i] / x[k + i], lo[i], hi[i])))
    try:
        refined = _convex_design("least-inertia", best, E, res0, G, c, budget, k, tol)
    except ParamsError:
        return best
    return refined if value(refined) < value(best) else best


def _convex_design(objective: str, x0: NDArray[np.float64], E: NDArray[np.float64], res0: NDArray[np.float64],
                   G: NDArray[np.float64], c: NDArray[np.float64], budget: float | None, k: int,
                   tol: float) -> NDArray[np.float64]:
    """Return the least-inertia or min-norm ``[n; dm]`` (SLSQP from ``x0``, exact gradients) within ``sum dm <=
    budget``, feasible to ``tol`` [kg m, kg] (the polish then meets Eq. (10) to rounding)."""
    from scipy.optimize import minimize

    eps = 1e-12  # n^2 / (dm + eps): smooth where a counter-mass vanishes; its error is below s^2 eps [kg m^2]

    if objective == "least-inertia":
        def f(x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
            n, dm = x[:k], x[k:]
            d = dm + eps
            return float(np.sum(n * n / d + c * dm)), np.r_[2 * n / d, c - (n / d) ** 2]
    else:
        def f(x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
            dm = x[k:]
            return float(np.sum(dm * dm)), np.r_[np.zeros(k), 2 * dm]

    # Eq. (10)'s rows are often dependent on the links allowed (SLSQP's subproblem is then singular and it stops
    # where it started): keep an orthonormal set of independent combinations of them
    U, sv, _ = np.linalg.svd(E, full_matrices=False)
    rank = int(np.sum(sv > 1e-12 * max(float(sv.max(initial=0.0)), 1e-300)))
    Er, rr = U[:, :rank].T @ E, U[:, :rank].T @ res0
    cons = [{"type": "eq", "fun": lambda x: Er @ x + rr, "jac": lambda x: Er},
            {"type": "ineq", "fun": lambda x: -(G @ x), "jac": lambda x: -G}]
    if budget is not None:
        row = np.r_[np.zeros(k), np.ones(k)]
        cons.append({"type": "ineq", "fun": lambda x: np.array([budget - row @ x]), "jac": lambda x: -row[None, :]})
    bounds = [(None, None)] * k + [(0.0, None)] * k
    x = x0
    for ftol in (1e-15, 1e-12):  # SLSQP stops at the precision limit ("positive directional derivative")
        res = minimize(f, x0, jac=True, method="SLSQP", bounds=bounds, constraints=cons,
                       options={"ftol": ftol, "maxiter": 1000})
        x = np.asarray(res.x, dtype=float)
        feasible = float(np.abs(E @ x + res0).max()) <= tol and float((G @ x).max(initial=0.0)) <= tol
        within = budget is None or x[k:].sum() - budget <= tol
        if feasible and np.all(x[k:] >= -tol) and within:
            return x
    raise ParamsError("objective", objective, f"{objective}: the optimiser did not find a feasible optimum "
                      f"({res.message}); check the values and their units (SI), or try least-mass")


def _polish(n: NDArray[np.float64], dm: NDArray[np.float64], lo: NDArray[np.float64], hi: NDArray[np.float64],
            B: NDArray[np.float64], R: NDArray[np.float64], res0: NDArray[np.float64],
            tol: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(s, dm)``: positions kept within reach, masses refined so that Eq. (10) holds to rounding.

    With the positions fixed the residual ``res0 + (B diag(s) - R) dm`` is affine in the masses, so a few
    least-squares steps on the masses in use remove what the solver's tolerance left. Masses below 1e-9 of the
    total (an optimiser's leftovers) are dropped first when the others can then meet Eq. (10) to ``tol``.
    """
    total = max(float(dm.sum()), 1e-300)
    s = np.zeros_like(dm)
    out = s, np.zeros_like(dm)
    for share in (1e-9, 1e-12):
        use = dm > share * total
        s = np.zeros_like(dm)
        s[use] = np.clip(n[use] / dm[use], lo[use], hi[use])
        m = np.where(use, dm, 0.0)
        J = B * s - R
        for _ in range(3):
            if not use.any():
                break
            m[use] += np.linalg.lstsq(J[:, use], -(res0 + J @ m), rcond=None)[0]
            m = np.maximum(m, 0.0)
        out = s, m
        if float(np.abs(res0 + J @ m).max()) <= tol:
            break
    return out


def _no_solution(p: Params, E: NDArray[np.float64], res0: NDArray[np.float64], G: NDArray[np.float64],
                 cols: list[int], bounds: Sequence[tuple[float | None, float | None]]) -> ParamsError:
    """Return the error for counter-masses that cannot balance: the conditions left unmet and the links to allow."""
    from scipy.optimize import linprog

    k, rows = len(cols), E.shape[0]
    B_all, R_all, _ = _moment_system(p)
    touches = (np.abs(B_all) + np.abs(R_all)) > 0
    # the least total violation of Eq. (10) within reach: min sum t, -t <= res0 + E x <= t
    cost = np.r_[np.zeros(2 * k), np.ones(rows)]
    A_ub = np.vstack([np.hstack([E, -np.eye(rows)]), np.hstack([-E, -np.eye(rows)]),
                      np.hstack([G, np.zeros((2 * k, rows))])])
    b_ub = np.r_[-res0, res0, np.zeros(2 * k)]
    lp = linprog(cost, A_ub=A_ub, b_ub=b_ub, bounds=[*bounds, *[(0.0, None)] * rows], method="highs")
    t = np.asarray(lp.x[2 * k:], dtype=float) if lp.status == 0 else np.abs(res0)
    A, rhs = balance_system(p)
    tol = max(_tolerance(A, rhs, np.asarray(p.lc, dtype=float)), 1e-9 * float(np.abs(res0).max()))
    unmet = [row for row in range(rows) if t[row] > tol] or list(range(rows))
    given = links_text([j + 1 for j in cols], "and")
    untouched = all(not touches[row, cols].any() for row in unmet)
    others = sorted({j + 1 for row in unmet for j in np.flatnonzero(touches[row]) if j not in cols})
    why = "untouched by them" if untouched else "not within their reach |s_i| <= l_i with masses >= 0"
    fix = (f"also allow counter-masses on {links_text(others)}" if others else
           "every link that touches them may already carry one: move CMs instead (no counter-mass links)")
    return ParamsError("counter_mass_links", [j + 1 for j in cols], f"{condition_text(unmet)} cannot be met by "
                       f"counter-masses on {given} ({why}); {fix}")
