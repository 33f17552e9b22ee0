"""The text of the report: ``report.md``, each section's text put together in order, and the short table
``zrm reproduce`` prints."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._common import _iv
from .compliant import format_compliant
from .design import format_design_section
from .floating import format_floating
from .motions import format_motions
from .not_decoupled import format_not_decoupled
from .pages import format_pages
from .reach import format_reach
from .real_arm import format_real_arm
from .spatial import format_spatial_section
from .tolerances import format_tolerances
from .toppra import format_toppra
from .workspace import format_workspace


def format_summary(s: dict[str, Any]) -> str:
    """Return the short table ``zrm reproduce`` prints."""
    lines = [f"{'case':<14} {'design':<8} {'peak n_B [N m]':>15} {'peak dyn. force [N]':>20} "
             f"{'closure [m]':>12} {'duration [s]':>12} {'torque/limit':>12}"]
    limit = np.asarray(s["timing"]["torque_limit"])
    for key, label in (("cases", "exact"), ("cases_table_i", "table-i")):
        for name, c in s[key].items():
            lines.append(f"{name:<14} {label:<8} {c['peak_base_moment']:15.3e} {c['peak_dynamic_base_force']:20.3e} "
                         f"{c['max_constraint_violation']:12.1e} {c['duration']:12.3f}"
                         + (f" {np.max(np.asarray(c['peak_torque']) / limit):12.4f}"
                            if key == "cases" and name.startswith("toppra") else ""))
    r, paper = s["reach"], s["paper"]
    lines.append(f"Fig. 3: b overlap {_iv(r['overlap'])} rad; initial q1 (at A) {_iv(r['q1_start'])} rad "
                 f"(paper: {paper['q1_start'][0]:g} to {paper['q1_start'][1]:g})")
    w = s["workspace"]
    lines.append(f"Fig. 4: workspace of b = {w['b']:g} rad: {w['area']:.4f} m^2 (estimated error {w['area_error']:.1e} "
                 f"m^2) in {len(w['pieces'])} pieces; A in piece {w['piece']['A']}, B in piece {w['piece']['B']}")
    t, h = s["timing"], s["timing"]["held"]
    lines.append(f"TOPPRA: {t['toppra_duration']:.3f} s against the quintic's {t['quintic_duration']:.3f} s; "
                 f"peak torque over the limits (the quintic's peaks): planned {t['toppra_peak_torque_ratio']:.4f}, "
                 f"simulated in closed loop {t['simulated_peak_torque_ratio']:.4f}")
    lines.append(f"toppra-held: {h['duration']:.3f} s ({h['duration_ratio']:.5f} of TOPPRA's), simulated in closed "
                 f"loop {t['held_simulated_peak_torque_ratio']:.4f} of the limits")
    fl = s["floating"]
    lines.append(f"on the example spacecraft {fl['base']['name']} (gravity off): peak attitude " + ", ".join(
        f"{name} {m['base_attitude_peak']:.3g} rad" for name, m in fl["motions"].items()))
    if "compliant" in s:
        nominal = {r["motion"]: r for r in s["compliant"]["rows"] if r["frequency_factor"] == 1.0}
        lines.append("on the example compliant base, residual rotation after the motion: " + ", ".join(
            f"{name} {r['base_residual_attitude']:.3g} rad in {r['duration']:.4g} s" for name, r in nominal.items()))
    if "spatial" in s:
        line = s["spatial"]["line"]
        lines.append(f"spatial arm, a {line['length']:g} m tip line from home: peak base moment rns "
                     f"{line['rns']['peak_base_moment']:.3g} N m, "
                     f"min-norm {line['min-norm']['peak_base_moment']:.3g} N m")
    return "\n".join(lines)


def format_report(s: dict[str, Any]) -> str:
    """Return ``report.md``: each result beside what the paper states, with the figures embedded."""
    lines = [
        "# zrm_pin: the zero-reaction manipulator reproduced",
        "",
        "Papadopoulos and Abu-Abed, *Design and Motion Planning for a Zero-Reaction Manipulator*. "
        "Every number below was computed by `zrm reproduce` and is in `summary.json` (SI units: rad, m, kg, s, N, "
        "N m; a few shown in ms or %). Two designs: **exact** (Table I's lc moved to the nearest exact solution of "
        "Eq. 10) and **Table I as printed**.",
        "",
    ]
    lines += format_design_section(s)
    lines += format_reach(s)
    lines += format_workspace(s)
    lines += format_motions(s)
    lines += format_toppra(s)
    lines += format_real_arm(s["real_arm"])
    lines += format_tolerances(s["tolerances"])
    lines += format_not_decoupled(s["not_decoupled"])
    lines += format_floating(s["floating"])
    if "compliant" in s:
        lines += format_compliant(s["compliant"])
    if "spatial" in s:
        lines += format_spatial_section(s["spatial"])
    if "pages" in s:
        lines += format_pages(s)
    return "\n".join(lines)
