"""The design section: Eq. (10)'s designs and their Pinocchio checks, the design objectives, Appendix A's
agreement with Pinocchio, their text tables (``zrm design``) and their section of ``report.md``."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from ..arm import Arm
from ..model.design import balance_residual, solve_balance
from ..model.parameters import TABLE_I, Params
from ..model.robot import CHECK_GRAVITY, check_balance, gravity_check_text, load_robot

#: Weightings of Eq. (10)'s weighted minimum-norm solution tried against Table I's lc (name -> w_i).
_WEIGHTINGS = {"1": lambda p: np.ones(9), "m": lambda p: np.asarray(p.m), "m^2": lambda p: np.asarray(p.m) ** 2,
               "1/m": lambda p: 1.0 / np.asarray(p.m), "I": lambda p: np.asarray(p.I), "l": lambda p: np.asarray(p.l)}


def design_summary(params: Params, n: int = 1000, objective: str | None = None,
                   counter_mass_links: Iterable[int] = (), mass_budget: float | None = None,
                   links: str = "uniform") -> dict[str, Any]:
    """Return the designs of Eq. (10) for a parameter set and their Pinocchio checks.

    Args:
        params: The design as given (Table I by default on the CLI).
        n: Random configurations for each check.
        objective: A design objective (:data:`~zrm_pin.model.design.OBJECTIVES`), or None for none; with
            ``counter_mass_links``, ``mass_budget`` and ``links`` as :func:`~zrm_pin.model.design.balance`
            takes them.

    Returns:
        ``table_i`` (the given design: ``lc``, ``lambda``, ``h_diagonal``
        [kg m^2], ``residual`` = max |A lc - r| [kg m], ``check``);
        ``exact`` (Eq. 10's solution nearest the given ``lc``: ``lc`` [m],
        ``residual``, ``max_change`` [m], ``lambda``, ``h_diagonal``);
        ``paper_method`` (the weighted minimum-norm solution from scratch,
        weights m_i); ``weightings`` (for the weightings 1, m, m^2, 1/m, I, l:
        the largest distance of their minimum-norm lc from the given lc [m]);
        ``check`` (Pinocchio check of ``exact``). With an objective also ``objective`` (the chosen design,
        :meth:`~zrm_pin.model.design.Balanced.as_dict`, with ``check``, its Pinocchio check) and
        ``objectives`` (each of the three objectives on the same links, keyed ``"least-mass (counter-masses)"``
        and so on, and with counter-masses also the paper's ``"min-norm (moved CMs)"``: ``realisation``,
        ``statement``, ``penalty``, ``counter_masses``, ``mass_budget``, or ``error``, the one-line reason it
        has no solution).
    """
    extra = {} if objective is None else _objective_summary(params, n, objective, counter_mass_links,
                                                             mass_budget, links)
    exact = solve_balance(params, near=params.lc)
    scratch = solve_balance(params)

    def block(p: Params) -> dict[str, Any]:
        arm = Arm(p)
        return {"lc": list(p.lc), "lambda": arm.lam.tolist(), "h_diagonal": arm.h_diagonal.tolist(),
                "residual": float(np.abs(balance_residual(p)).max())}

    given = block(params) | {"check": check_balance(load_robot(params), n)}
    ex = block(exact) | {"max_change": float(np.abs(np.subtract(exact.lc, params.lc)).max())}
    weightings = {name: float(np.abs(np.subtract(solve_balance(params, weights=w(params)).lc, params.lc)).max())
                  for name, w in _WEIGHTINGS.items()}
    return {"table_i": given, "exact": ex, "paper_method": block(scratch) | {"weights": "m_i"},
            "weightings": weightings, "check": check_balance(load_robot(exact), n),
            "params": params.as_dict(),
            **extra}


def _objective_summary(params: Params, n: int, objective: str, counter_mass_links: Iterable[int],
                       mass_budget: float | None, links: str) -> dict[str, Any]:
    """Return ``objective`` (the chosen design and its Pinocchio check) and ``objectives`` (all compared)."""
    from ..errors import ZrmError
    from ..model.design import OBJECTIVES, balance

    chosen = balance(params, objective, counter_mass_links, mass_budget, links)
    chosen_links = list(chosen.counter_mass_links)  # checked by balance
    compared: list[tuple[str, list[int]]] = [("min-norm", [])] if chosen_links else []
    rows: dict[str, Any] = {}
    for name, cm in [*compared, *((name, chosen_links) for name in OBJECTIVES)]:
        key = f"{name} ({'counter-masses' if cm else 'moved CMs'})"
        try:
            b = balance(params, name, cm, mass_budget if name == "least-inertia" and cm else None, links)
        except ZrmError as exc:
            rows[key] = {"error": str(exc)}
            continue
        rows[key] = {"realisation": b.realisation, "statement": b.statement, "penalty": b.penalty.as_dict(),
                     "counter_masses": b.as_dict()["counter_masses"], "mass_budget": b.mass_budget}
    return {"objective": chosen.as_dict() | {"check": chosen.check(n)},
            "objectives": rows}


def format_design(s: dict[str, Any]) -> str:
    """Return the design summary as text tables."""
    p = s["params"]
    lines = ["Design (Eq. 10): CM distances lc [m]",
             f"{'i':>2} {'l [m]':>7} {'m [kg]':>7} {'I [kg m^2]':>10} {'lc given':>10} {'lc exact':>10} "
             f"{'lc min-norm':>11}"]
    for i in range(9):
        lines.append(f"{i + 1:>2} {p['l'][i]:7.3f} {p['m'][i]:7.3f} {p['I'][i]:10.4f} "
                     f"{s['table_i']['lc'][i]:10.4f} {s['exact']['lc'][i]:10.6f} {s['paper_method']['lc'][i]:11.4f}")
    lines.append("")
    lines.append(f"{'design':<22} {'Eq.10 residual':>14} {'lambda2':>9} {'lambda3':>9}")
    given = "given (Table I)" if p == TABLE_I.as_dict() else "given (the file's)"
    for key, label in (("table_i", given), ("exact", "exact (nearest)"),
                       ("paper_method", "min-norm, w = m")):
        b = s[key]
        lines.append(f"{label:<22} {b['residual']:14.3e} {b['lambda'][1]:9.6f} {b['lambda'][2]:9.6f}")
    lines.append(f"exact design: largest change from the given lc = {s['exact']['max_change']:.3e} m")
    lines.append("")
    lines.append(f"Pinocchio check on {s['check']['configurations']} random configurations:")
    lines.append(f"{'':<16} {'max |h_ij|':>12} {'max dh_ii':>12} {'max |G|':>12} {'max |r_cm|':>12}")
    for key, label in (("table_i", "given"), ("check", "exact")):
        c = s[key]["check"] if key == "table_i" else s[key]
        lines.append(f"{label:<16} {c['max_off_diagonal']:12.3e} {c['max_diagonal_change']:12.3e} "
                     f"{c['max_gravity_torque_at_g']:12.3e} {c['max_cm_offset']:12.3e}")
    lines.append(f"(kg m^2, kg m^2, N m at g = {p['g']:g} m/s^2, m)")
    if p["g"] == 0:
        lines.append("g = 0: the gravity torques are zero by construction; the CM offset max |r_cm| is the balance "
                     f"that holds for any g (at g = {CHECK_GRAVITY:g} m/s^2 it gives max |G| "
                     f"{s['table_i']['check']['max_gravity_torque']:.3e} N m given, "
                     f"{s['check']['max_gravity_torque']:.3e} N m exact)")
    if "objective" in s:
        lines += ["", *_format_objective(s["objective"], s["objectives"])]
    return "\n".join(lines)


def _format_objective(o: dict[str, Any], rows: dict[str, Any]) -> list[str]:
    """Return the lines of a design objective's result and of the objectives compared."""
    from ..model.design import BALANCE_RTOL
    from ..rebalancing import POSITIONS

    how = o["realisation"] + (f" on {o['links']} links" if o["links"] else "")
    lines = [f"Objective {o['objective']}, by {how}:", f"  solves: {o['statement']}"]
    if o["counter_masses"]:
        lines.append(f"  {'link':>4} {'position [m]':>13} {'from':>5} {'to':>3} {'mass [kg]':>10}")
        for c in o["counter_masses"]:
            frm, to = POSITIONS[c["link"]]
            lines.append(f"  {c['link']:>4} {c['position']:13.4g} {frm:>5} {to:>3} {c['mass']:10.4g}")
    q = o["params"]
    lines.append(f"  {'i':>2} {'m [kg]':>9} {'I [kg m^2]':>11} {'lc [m]':>10}  (the balanced links)")
    for i in range(9):
        lines.append(f"  {i + 1:>2} {q['m'][i]:9.4g} {q['I'][i]:11.4g} {q['lc'][i]:10.4g}")
    pen = o["penalty"]
    lines.append(f"  Eq. (10) residual {o['residual']:.3e} kg m")
    lines.append(f"  penalty: added mass {pen['added_mass']:.4g} kg; sum h_ii {pen['inertia_sum']:.4g} kg m^2 against "
                 f"{pen['baseline_inertia_sum']:.4g} kg m^2 for the baseline (x {pen['inertia_ratio']:.4g})")
    lines.append(f"  baseline: {o['baseline']}")
    c = o["check"]
    h, reach = pen["inertia_sum"], max(q["l"])  # balanced: H diagonal and constant, CM at O, to BALANCE_RTOL
    ok = (max(c["max_off_diagonal"], c["max_diagonal_change"]) <= BALANCE_RTOL * h
          and c["max_cm_offset"] <= BALANCE_RTOL * reach)
    lines.append(f"  Pinocchio check on {c['configurations']} configurations: max |h_ij| {c['max_off_diagonal']:.3e} "
                 f"kg m^2, max dh_ii {c['max_diagonal_change']:.3e} kg m^2, max |r_cm| {c['max_cm_offset']:.3e} m, "
                 f"{gravity_check_text(c)}: " + ("balanced" if ok else "NOT balanced"))
    lines += ["", "Objectives compared (same links and baseline):",
              f"  {'objective':<30} {'added mass [kg]':>15} {'sum h_ii [kg m^2]':>17} {'ratio':>7}"]
    for name, row in rows.items():
        if "error" in row:
            lines.append(f"  {name:<30} no solution: {row['error']}")
            continue
        r = row["penalty"]
        lines.append(f"  {name:<30} {r['added_mass']:15.4g} {r['inertia_sum']:17.4g} {r['inertia_ratio']:7.4g}")
    return lines


def appendix_agreement(params: Params, n: int = 200, seed: int = 0) -> dict[str, Any]:
    """Return how far Appendix A (corrected, and as printed) is from Pinocchio on random states.

    The corrected H, V, G against CRBA and RNEA come from :func:`zrm_pin.bench.verify_dynamics`
    (``max_dH`` [kg m^2], ``max_dV``, ``max_dG`` [N m], with the largest terms ``max_V``, ``max_G``
    to read them against); ``printed_v_error`` [N m] is the largest difference of the printed V
    (the erratum's sign) from Pinocchio's on the same kind of states.
    """
    from ..bench import verify_dynamics
    from ..model import analytic

    arm = Arm(params)
    out: dict[str, Any] = dict(verify_dynamics(arm, n, seed))
    rng = np.random.default_rng(seed)
    robot, zero = arm.robot, np.zeros(3)
    worst = 0.0
    for q, qd in zip(rng.uniform(-np.pi, np.pi, (n, 3)), rng.uniform(-5.0, 5.0, (n, 3)), strict=True):
        v_pin = robot.inverse_dynamics(q, qd, zero) - robot.gravity(q)
        worst = max(worst, float(np.abs(analytic.coriolis_as_printed(params, q, qd) - v_pin).max()))
    out["printed_v_error"] = worst
    return out


def design_section(configurations: int) -> dict[str, Any]:
    """Return the report's ``design`` (:func:`design_summary` of Table I, ``configurations`` random
    configurations for each check) and ``appendix`` (:func:`appendix_agreement` on Table I)."""
    return {"design": design_summary(TABLE_I, n=configurations), "appendix": appendix_agreement(TABLE_I)}


def format_design_section(s: dict[str, Any]) -> list[str]:
    """Return the report's section on the design (Section III, Eq. 10, Table I) and the erratum of Appendix A."""
    d, a = s["design"], s["appendix"]
    closest = min(d["weightings"], key=d["weightings"].get)
    return [
        "## Design (Section III, Eq. 10, Table I)",
        "",
        "| what | paper | computed |",
        "|---|---|---|",
        f"| Table I satisfies Eq. (10) | stated | to {d['table_i']['residual']:.2e} kg m only (the printed digits) |",
        f"| Table I made exact | - | largest lc change {d['exact']['max_change']:.2e} m |",
        f"| H diagonal (exact design, {d['check']['configurations']} random q) | Eq. (9) | largest off-diagonal "
        f"{d['check']['max_off_diagonal']:.1e} kg m^2 (Table I as printed: "
        f"{d['table_i']['check']['max_off_diagonal']:.1e}) |",
        f"| G = 0, CM fixed at O | stated | max torque {d['check']['max_gravity_torque']:.1e} N m, CM offset "
        f"{d['check']['max_cm_offset']:.1e} m (printed: {d['table_i']['check']['max_gravity_torque']:.1e} N m, "
        f"{d['table_i']['check']['max_cm_offset']:.1e} m) |",
        f"| lambda = [1, h22/h11, h33/h11] | - | [1, {d['exact']['lambda'][1]:.6f}, {d['exact']['lambda'][2]:.6f}] |",
        "| weighted minimum-norm solution | weights not given | none of the weightings "
        + ", ".join(d["weightings"]) + f" gives Table I's lc: the closest ({closest}) is "
        f"{d['weightings'][closest]:.3f} m away; zrm_pin's w = m solution is in `zrm design` |",
        "",
        "**Erratum.** Appendix A prints the second term of v2 as `-(m8 l7 lc8 + m9 l5 lc9) sin(q2-q3) qd3^2`; "
        "Lagrange's equations and Pinocchio's RNEA give `-(m8 l7 lc8 - m9 l5 lc9) sin(q2-q3) qd3^2`. "
        f"On {a['states']} random states of Table I, H (A1), the corrected V (A2) and G (A3) agree with Pinocchio "
        f"to {a['max_dH']:.1e} kg m^2, {a['max_dV']:.1e} N m and {a['max_dG']:.1e} N m (against terms up to "
        f"{a['max_offdiag_H']:.1e} kg m^2, {a['max_V']:.1e} N m and {a['max_G']:.1e} N m); V as printed is off by "
        f"up to {a['printed_v_error']:.1e} N m.",
        "",
    ]
