"""Results put together for people: the design table now, the paper's report later.

Functions here compose the lower modules into plain dictionaries (JSON-ready,
SI units) and format them as text tables.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .analytic import mass_matrix_diagonal
from .design import balance_residual, solve_balance
from .dynamics import check_balance, load_robot
from .parameters import Params


def _lam(p: Params) -> list[float]:
    h = mass_matrix_diagonal(p)
    return [1.0, float(h[1] / h[0]), float(h[2] / h[0])]


def design_summary(params: Params, n: int = 1000) -> dict[str, Any]:
    """Return the designs of Eq. (10) for a parameter set and their Pinocchio checks.

    Args:
        params: The design as given (Table I by default on the CLI).
        n: Random configurations for each check.

    Returns:
        ``table_i`` (the given design: ``lc``, ``lambda``, ``h_diagonal``
        [kg m^2], ``residual`` = max |A lc - r| [kg m], ``check``);
        ``exact`` (Eq. 10's solution nearest the given ``lc``: ``lc`` [m],
        ``residual``, ``max_change`` [m], ``lambda``, ``h_diagonal``);
        ``paper_method`` (the weighted minimum-norm solution from scratch,
        weights m_i); ``check`` (Pinocchio check of ``exact``).
    """
    exact = solve_balance(params, near=params.lc)
    scratch = solve_balance(params)

    def block(p: Params) -> dict[str, Any]:
        return {"lc": list(p.lc), "lambda": _lam(p), "h_diagonal": mass_matrix_diagonal(p).tolist(),
                "residual": float(np.abs(balance_residual(p)).max())}

    given = block(params) | {"check": check_balance(load_robot(params), n)}
    ex = block(exact) | {"max_change": float(np.abs(np.subtract(exact.lc, params.lc)).max())}
    return {"table_i": given, "exact": ex, "paper_method": block(scratch) | {"weights": "m_i"},
            "check": check_balance(load_robot(exact), n), "params": params.as_dict()}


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
    for key, label in (("table_i", "given (Table I)"), ("exact", "exact (nearest)"),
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
                     f"{c['max_gravity_torque']:12.3e} {c['max_cm_offset']:12.3e}")
    lines.append("(kg m^2, kg m^2, N m at g = 9.81 m/s^2, m)")
    return "\n".join(lines)
