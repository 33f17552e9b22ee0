"""Results put together for people: the design table and the paper's report.

Functions here compose the lower modules into plain dictionaries (JSON-ready,
SI units) and format them as text tables; :func:`reproduce` is the main job,
``zrm reproduce``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from .arm import Arm
from .cases import CASES, PAPER_B, POINT_A, POINT_B, Case, build_case
from .errors import InputFileError
from .files import check_writable, csv_text, json_text, write_atomic
from .model.design import balance_residual, solve_balance
from .model.parameters import TABLE_I, Params
from .model.robot import check_balance, load_robot
from .motion import sample
from .planning.kinematics import pose_constant
from .simulation import SimulationResult, simulate
from .timing import QUINTIC_FLOOR, peak_torques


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
        arm = Arm(p)
        return {"lc": list(p.lc), "lambda": arm.lam.tolist(), "h_diagonal": arm.h_diagonal.tolist(),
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


def simulation_csv(res: SimulationResult) -> str:
    """Return a simulated run as CSV: t, q, qd, qdd, q_ref, tau, base wrench, closure gap (SI units)."""
    head = (["t"] + [f"{v}{i}" for v in ("q", "qd", "qdd", "q_ref", "tau") for i in (1, 2, 3)]
            + ["fx", "fy", "fz", "nx", "ny", "nz", "closure_gap"])
    return csv_text(head, [res.t, res.q, res.qd, res.qdd, res.q_ref, res.tau, res.wrench, res.closure_violation])


def reproduce(out_dir: str | os.PathLike[str] = "zrm-report", progress: bool = True, html: bool = True,
              configurations: int = 1000) -> dict[str, Any]:
    """Reproduce everything the paper reports, on the exact design and on Table I as printed.

    Writes into ``out_dir``: ``fig3_reach.png``, ``fig4_workspace.png``,
    ``fig5_cases_exact.png``, ``fig5_cases_table_i.png``, ``toppra.png``,
    ``motion_<case>.html`` (one animated page per case, exact design, when
    ``html``), ``summary.json`` and ``report.md``. Every file is written
    atomically.

    Args:
        out_dir: Report folder (created if missing; its parent must exist).
        progress: Show a progress bar on stderr.
        html: Export the animated pages.
        configurations: Random configurations of the design check.

    Returns:
        The summary written to ``summary.json``.
    """
    from .planning.reach import reach
    from .planning.workspace import workspace
    from .show.figures import plot_cases, plot_reach, plot_trajectory, plot_workspace, save_png
    from .show.viewer import export_html

    out = Path(out_dir)
    if not out.is_dir():
        check_writable(out)
        if out.exists() or out.is_symlink():
            raise InputFileError(str(out), f"{out} exists and is not a folder; give a folder for the report")
        out.mkdir()
    steps = 4 + 2 * len(CASES) + (len(CASES) if html else 0)
    bar = tqdm(total=steps, desc="zrm reproduce", unit="step", disable=not progress, leave=False)

    def step(label: str) -> None:
        bar.set_postfix_str(label)
        bar.update()

    summary: dict[str, Any] = {"units": "SI: rad, m, kg, s, N, N m"}
    summary["design"] = design_summary(TABLE_I, n=configurations)
    step("design")
    arm = Arm.exact()
    robot = arm.robot
    forward, backward = reach(arm, POINT_A, POINT_B), reach(arm, POINT_B, POINT_A)
    summary["reach"] = {"start": POINT_A, "goal": POINT_B, "b_start": forward.b_start, "b_goal": forward.b_goal,
                        "overlap": forward.overlap, "q1_start": forward.q1_start, "q1_goal": forward.q1_goal,
                        "reachable": forward.reachable, "b_paper_in_overlap": any(
                            lo <= PAPER_B <= hi for lo, hi in forward.overlap),
                        "q1_start_from_b": backward.q1_start, "limits": arm.limits.describe()}
    save_png(plot_reach(arm, POINT_A, POINT_B, b_mark=PAPER_B), out / "fig3_reach.png")
    step("Fig. 3")
    ws = workspace(arm, PAPER_B)
    inside = ws.contains(np.array([POINT_A, POINT_B])).tolist()
    summary["workspace"] = {"b": PAPER_B, "area": ws.area, "resolution": ws.resolution,
                            "contains": {"A": inside[0], "B": inside[1]}}
    save_png(plot_workspace(ws, points={"A": POINT_A, "B": POINT_B}), out / "fig4_workspace.png")
    step("Fig. 4")
    runs: dict[str, dict[str, SimulationResult]] = {}
    cases: dict[str, Case] = {}
    for design, key in (("exact", "cases"), ("table-i", "cases_table_i")):
        arm_d = arm if design == "exact" else Arm.design(design)
        runs[design], summary[key] = {}, {}
        for name in CASES:
            case = build_case(name, arm_d)
            if design == "exact":
                cases[name] = case
            res = simulate(arm_d, case.trajectory)
            runs[design][name] = res
            summary[key][name] = res.summary() | {"description": case.description,
                                                  "b_start": float(pose_constant(arm_d, case.q_start)),
                                                  "b_goal": float(pose_constant(arm_d, case.q_goal))}
            step(f"{design} {name}")
        tag = "exact" if design == "exact" else "table_i"
        fig = plot_cases(arm_d, {n: runs[design][n] for n in ("cartesian", "joint", "reactionless")},
                         f"Fig. 5 remade: {'Table I made exact' if design == 'exact' else 'Table I as printed'}, "
                         "A to B in 1.5 s")
        save_png(fig, out / f"fig5_cases_{tag}.png")
    quintic_run, toppra_run = runs["exact"]["reactionless"], runs["exact"]["toppra"]
    quintic_case, toppra_case = cases["reactionless"], cases["toppra"]
    tq = peak_torques(quintic_case.trajectory, robot.inverse_dynamics)
    tt = peak_torques(toppra_case.trajectory, robot.inverse_dynamics)
    summary["timing"] = {"quintic_duration": quintic_case.trajectory.duration,
                         "toppra_duration": toppra_case.trajectory.duration,
                         "toppra_over_quintic": toppra_case.trajectory.duration / quintic_case.trajectory.duration,
                         "toppra_peak_torque_ratio": float(np.max(tt / tq)),
                         "quintic_peak_torque": tq.tolist(), "toppra_peak_torque": tt.tolist(),
                         "simulated_peak_torque_ratio": float(np.max(
                             np.abs(toppra_run.tau).max(axis=0) / np.abs(quintic_run.tau).max(axis=0)))}
    t, q, _, _, tau, wrench = sample(robot, toppra_case.trajectory)
    save_png(plot_trajectory(t, q, tau, wrench[:, 5], "TOPPRA-timed reactionless path", tq), out / "toppra.png")
    step("timing")
    if html:
        for name, res in runs["exact"].items():
            export_html(out / f"motion_{name}.html", robot, res.t, res.q, res.wrench[:, 5])
            step(f"{name}.html")
    bar.close()
    write_atomic(out / "summary.json", json_text(summary))
    write_atomic(out / "report.md", format_report(summary))
    return summary


def _iv(intervals: list) -> str:
    return ", ".join(f"[{lo:.3f}, {hi:.3f}]" for lo, hi in intervals) or "none"


def format_summary(s: dict[str, Any]) -> str:
    """Return the short table ``zrm reproduce`` prints."""
    lines = [f"{'case':<14} {'design':<8} {'peak n_B [N m]':>15} {'peak dyn. force [N]':>20} "
             f"{'closure [m]':>12} {'duration [s]':>12}"]
    for key, label in (("cases", "exact"), ("cases_table_i", "table-i")):
        for name, c in s[key].items():
            lines.append(f"{name:<14} {label:<8} {c['peak_base_moment']:15.3e} {c['peak_dynamic_base_force']:20.3e} "
                         f"{c['max_constraint_violation']:12.1e} {c['duration']:12.3f}")
    r = s["reach"]
    lines.append(f"Fig. 3: b overlap {_iv(r['overlap'])} rad; initial q1 (at A) {_iv(r['q1_start'])} rad "
                 "(paper: 1.6 to 1.9)")
    lines.append(f"Fig. 4: workspace of b = {s['workspace']['b']} rad: {s['workspace']['area']:.3f} m^2")
    t = s["timing"]
    lines.append(f"TOPPRA: {t['toppra_duration']:.3f} s against the quintic's {t['quintic_duration']:.3f} s "
                 f"at {t['toppra_peak_torque_ratio']:.4f} of its peak torques")
    return "\n".join(lines)


def format_report(s: dict[str, Any]) -> str:
    """Return ``report.md``: each result beside what the paper states."""
    d, r, w, t = s["design"], s["reach"], s["workspace"], s["timing"]
    ex, ti = s["cases"], s["cases_table_i"]
    rl = ex["reactionless"]["peak_base_moment"]
    noise = max(rl, 1e-300)
    lines = [
        "# zrm_pin: the zero-reaction manipulator reproduced",
        "",
        "Papadopoulos and Abu-Abed, *Design and Motion Planning for a Zero-Reaction Manipulator*. "
        "Every number below was computed by `zrm reproduce` (SI units: rad, m, kg, s, N, N m). "
        "Two designs: **exact** (Table I's lc moved to the nearest exact solution of Eq. 10) and "
        "**Table I as printed**.",
        "",
        "## Design (Section III, Eq. 10, Table I)",
        "",
        "| what | paper | computed |",
        "|---|---|---|",
        f"| Table I satisfies Eq. (10) | stated | to {d['table_i']['residual']:.2e} kg m only (four printed digits) |",
        f"| Table I made exact | - | largest lc change {d['exact']['max_change']:.2e} m |",
        f"| H diagonal (exact design, {d['check']['configurations']} random q) | Eq. (9) | largest off-diagonal "
        f"{d['check']['max_off_diagonal']:.1e} kg m^2 (Table I as printed: "
        f"{d['table_i']['check']['max_off_diagonal']:.1e}) |",
        f"| G = 0, CM fixed at O | stated | max torque {d['check']['max_gravity_torque']:.1e} N m, CM offset "
        f"{d['check']['max_cm_offset']:.1e} m (printed: {d['table_i']['check']['max_gravity_torque']:.1e} N m, "
        f"{d['table_i']['check']['max_cm_offset']:.1e} m) |",
        f"| lambda = [1, h22/h11, h33/h11] | - | [1, {d['exact']['lambda'][1]:.6f}, {d['exact']['lambda'][2]:.6f}] |",
        "| weighted minimum-norm solution | weights not given | no simple weighting (1, m, m^2, 1/m, I, l, ...) "
        "gives Table I's lc; zrm_pin's w = m solution is in `zrm design` |",
        "",
        "**Erratum.** Appendix A prints the second term of v2 as `-(m8 l7 lc8 + m9 l5 lc9) sin(q2-q3) qd3^2`; "
        "Lagrange's equations and Pinocchio's RNEA give `-(m8 l7 lc8 - m9 l5 lc9) sin(q2-q3) qd3^2`. "
        "H (A1), the rest of V (A2) and G (A3) agree with Pinocchio to 1e-10 on random states.",
        "",
        "## Reachability (Section IV, Fig. 3) - `fig3_reach.png`",
        "",
        f"Limits: {r['limits']} (the paper prints none).",
        "",
        "| what | paper | computed |",
        "|---|---|---|",
        f"| b range of A (0.50, 0.50) | Fig. 3 | {_iv(r['b_start'])} rad |",
        f"| b range of B (0.55, 0.90) | Fig. 3 | {_iv(r['b_goal'])} rad |",
        f"| b = 2.4 rad holds A and B | stated | {'yes' if r['b_paper_in_overlap'] else 'no'}: overlap "
        f"{_iv(r['overlap'])} rad |",
        f"| initial q1 from which the other point is reachable | 1.6 to 1.9 rad | {_iv(r['q1_start'])} rad for "
        f"start A; {_iv(r['q1_start_from_b'])} rad for start B |",
        "",
        "The paper's sentence reads \"(0.50, 0.50) is reachable from (0.55, 0.90) if the initial angle q1 is "
        "between 1.6 and 1.9 rad\", which makes B the initial point; but no configuration of B has q1 above "
        "about 1.754 rad, so 1.6-1.9 can only be the q1 of A, the initial point of Section V. The numbers "
        "match that reading.",
        "",
        "## Reactionless workspace (Fig. 4) - `fig4_workspace.png`",
        "",
        f"Area for b = {w['b']} rad: **{w['area']:.3f} m^2** (raster {w['resolution']} m); A inside: "
        f"{w['contains']['A']}, B inside: {w['contains']['B']}. The paper gives the picture only.",
        "",
        "## Simulation of the three paths (Section V, Fig. 5) - `fig5_cases_exact.png`, `fig5_cases_table_i.png`",
        "",
        "Closed-loop mechanism (nine joints, three closures, Pinocchio constraint dynamics), computed torque, "
        "A to B in 1.5 s, quintic timing, gravity on.",
        "",
        "| case | design | peak base moment [N m] | of which dynamic | peak dynamic base force [N] | "
        "closure [m] | tracking [rad] | b at start / end [rad] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, cases in (("exact", ex), ("Table I", ti)):
        for name, c in cases.items():
            lines.append(f"| {name} | {label} | {c['peak_base_moment']:.3e} | {c['peak_dynamic_base_moment']:.3e} | "
                         f"{c['peak_dynamic_base_force']:.2e} | {c['max_constraint_violation']:.1e} | "
                         f"{c['max_tracking_error']:.1e} | {c['b_start']:.4f} / {c['b_goal']:.4f} |")
    lines += [
        "",
        f"- **Moments, as the paper says:** on the exact design the reactionless path's peak base moment is "
        f"{rl:.1e} N m (rounding), the Cartesian path's {ex['cartesian']['peak_base_moment']:.3f} N m "
        f"({ex['cartesian']['peak_base_moment'] / noise:.1e} times more) and the joint path's "
        f"{ex['joint']['peak_base_moment']:.4f} N m ({ex['joint']['peak_base_moment'] / noise:.1e} times more).",
        "- **Forces, unlike the paper's text:** the paper says non-reactionless motions transmit significant "
        "forces. They do not: the design fixes the CM whatever the path, so the dynamic base force is at "
        f"rounding level on all three paths (at most {max(c['peak_dynamic_base_force'] for c in ex.values()):.1e}"
        " N on the exact design). Only the static weight "
        f"({ex['reactionless']['static_base_force']:.2f} N) remains.",
        f"- **Table I as printed** is not reactionless: its reactionless path puts "
        f"{ti['reactionless']['peak_base_moment']:.2e} N m on the base, "
        f"{ti['reactionless']['peak_dynamic_base_moment']:.1e} N m of it dynamic and the rest the weight acting "
        "at the CM offset of the rounded lc; its dynamic base force is "
        f"{ti['reactionless']['peak_dynamic_base_force']:.1e} N.",
        "- The joint path's moment depends on which configuration at B it ends in; zrm_pin takes the one nearest "
        "q_A in joint space (what a planner that ignores reactions picks), which lies close to the plane, so "
        "its moment is small next to the Cartesian path's.",
        "",
        "## Beyond the paper: time-optimal reactionless motion (TOPPRA) - `toppra.png`",
        "",
        f"Under torque limits equal to the quintic's peak torques, TOPPRA moves A to B in "
        f"**{t['toppra_duration']:.3f} s** instead of {t['quintic_duration']:.3f} s "
        f"({t['toppra_over_quintic']:.4f} of it; the bound for a straight line with a constant mass matrix is "
        f"sqrt(4/5.7735) = {QUINTIC_FLOOR:.5f}), peak torque ratio {t['toppra_peak_torque_ratio']:.4f}, and "
        f"stays on the plane: simulated peak base moment {ex['toppra']['peak_base_moment']:.1e} N m.",
        "",
        "Animated pages (exact design): " + ", ".join(f"`motion_{n}.html`" for n in ex) + ".",
        "",
    ]
    return "\n".join(lines)
