"""The Fig. 5 motions section (Section V): the paper's cases simulated in closed loop on the exact design and on
Table I as printed, their comparison and their section of ``report.md``; and a simulated run as CSV."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..arm import Arm
from ..cases import CASES, PAPER_DURATION, Case, build_case
from ..files import csv_text
from ..planning.kinematics import pose_constant
from ..simulation import SimulationResult, simulate
from ._common import _fig


def simulation_csv(res: SimulationResult) -> str:
    """Return a simulated run as CSV: t, q, qd, qdd, q_ref, tau, base wrench, closure gap (SI units); on a floating
    base also the base's pose (x, y [m], theta [rad]) and the tip in the inertial frame [m]. Each header is
    ``name [unit]``."""
    head = (["t [s]"] + [f"{v}{i} [{unit}]" for v, unit in (("q", "rad"), ("qd", "rad/s"), ("qdd", "rad/s^2"),
                                                            ("q_ref", "rad"), ("tau", "N m")) for i in (1, 2, 3)]
            + [f"{f} [N]" for f in ("fx", "fy", "fz")] + [f"{n} [N m]" for n in ("nx", "ny", "nz")]
            + ["closure_gap [m]"])
    columns = [res.t, res.q, res.qd, res.qdd, res.q_ref, res.tau, res.wrench, res.closure_violation]
    if res.base_pose is not None and res.inertial_tip is not None:
        head += ["base_x [m]", "base_y [m]", "base_theta [rad]", "tip_x [m]", "tip_y [m]"]
        columns += [res.base_pose, res.inertial_tip]
    return csv_text(head, columns)


def motions_section(arm: Arm, out: Path, step: Callable[[str], None]
                    ) -> tuple[dict[str, Any], dict[str, dict[str, SimulationResult]], dict[str, Case]]:
    """Simulate every case of :data:`~zrm_pin.cases.CASES` on ``arm`` (exact) and on Table I as printed, draw
    Fig. 5 of each into the folder ``out`` and call ``step`` after each case.

    Returns:
        The report's ``cases``, ``cases_table_i`` and ``comparison``; the runs (design -> case -> run); the cases
        of the exact design.
    """
    from ..show.figures import plot_cases, save_png

    summary: dict[str, Any] = {}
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
            summary[key][name] = res.summary() | {
                "description": case.description, "b_start": float(pose_constant(arm_d, case.q_start)),
                "b_goal": float(pose_constant(arm_d, case.q_goal)),
                "peak_base_moment_time": float(res.t[np.argmax(np.abs(res.wrench[:, 5]))])}
            step(f"{design} {name}")
        tag = "exact" if design == "exact" else "table_i"
        fig = plot_cases(arm_d, {n: runs[design][n] for n in ("cartesian", "joint", "reactionless")},
                         f"Fig. 5 remade: {'Table I made exact' if design == 'exact' else 'Table I as printed'}, "
                         f"A to B in {PAPER_DURATION:g} s")
        save_png(fig, out / f"fig5_cases_{tag}.png")
    ex = summary["cases"]
    moment = {n: c["peak_base_moment"] for n, c in ex.items()}
    summary["comparison"] = {"joint_over_cartesian": moment["joint"] / moment["cartesian"],
                             "joint_nearest_over_cartesian": moment["joint-nearest"] / moment["cartesian"],
                             "cartesian_over_reactionless": moment["cartesian"] / max(moment["reactionless"], 1e-300),
                             "joint_over_reactionless": moment["joint"] / max(moment["reactionless"], 1e-300)}
    return summary, runs, cases


def _case_lines(cases: dict[str, Any]) -> list[str]:
    """Return one line per case: its name and how it was made."""
    return [f"- **{name}**: {c['description']}." for name, c in cases.items()]


def format_motions(s: dict[str, Any]) -> list[str]:
    """Return the report's section on the simulation of the paths (Section V, Fig. 5)."""
    ex, ti, cmp, paper = s["cases"], s["cases_table_i"], s["comparison"], s["paper"]
    rl = ex["reactionless"]["peak_base_moment"]
    lines = [
        "## Simulation of the paths (Section V, Fig. 5)",
        "",
        "Closed-loop mechanism (nine joints, three closures, Pinocchio constraint dynamics), computed torque, "
        f"A to B in {paper['duration']:g} s, quintic timing unless named, gravity on. The cases:",
        "",
        *_case_lines(ex),
        "",
        _fig("fig5_cases_exact.png"),
        "",
        _fig("fig5_cases_table_i.png"),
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
        f"{rl:.1e} N m (rounding), the Cartesian path's (case 1) {ex['cartesian']['peak_base_moment']:.3f} N m "
        f"({cmp['cartesian_over_reactionless']:.1e} times more) and the joint path's (case 2) "
        f"{ex['joint']['peak_base_moment']:.3f} N m ({cmp['joint_over_reactionless']:.1e} times more, "
        f"{cmp['joint_over_cartesian']:.2f} of case 1's): \"relatively high for cases 1 and 2\".",
        "- **Forces, unlike the paper's text:** the paper says non-reactionless motions transmit significant "
        "forces. They do not: the design fixes the CM whatever the path, so the dynamic base force is at "
        f"rounding level on all paths (at most {max(c['peak_dynamic_base_force'] for c in ex.values()):.1e}"
        " N on the exact design). Only the static weight "
        f"({ex['reactionless']['static_base_force']:.2f} N) remains.",
        f"- **Table I as printed** is not reactionless: its reactionless path puts "
        f"{ti['reactionless']['peak_base_moment']:.2e} N m on the base, "
        f"{ti['reactionless']['peak_dynamic_base_moment']:.1e} N m of it dynamic and the rest the weight acting "
        "at the CM offset of the rounded lc; its dynamic base force is "
        f"{ti['reactionless']['peak_dynamic_base_force']:.1e} N.",
        f"- **Where a joint path ends matters:** case 2 ends where case 1 ends, off the plane (b = "
        f"{ex['joint']['b_goal']:.4f} rad). The joint line to the configuration at B nearest q_A (joint-nearest) "
        f"ends close to the plane (b = {ex['joint-nearest']['b_goal']:.4f} rad), so its moment is only "
        f"{ex['joint-nearest']['peak_base_moment']:.4f} N m, {cmp['joint_nearest_over_cartesian']:.3f} of case 1's.",
        "",
    ]
    return lines
