"""The figures of ``zrm bench`` as a text table, and the goals they are held to.

:data:`KEYS` are the headline figures of :func:`~zrm_pin.bench.run_benchmarks`, :data:`GOALS` the performance goals
of those that have one; :func:`format_table` prints each figure's median, spread, goal and status, then the
footnotes (the simulation's accuracies, the time optimality, the dynamics check), the machine and the run's wall
time. The JSON output is the figures' dict itself.
"""

from __future__ import annotations

import math
from typing import Any

from ..timing import QUINTIC_FLOOR
from ._common import _DESIGN_WORDS

#: The performance goals the figures are held to, where they have one: (key, comparison, value, text).
GOALS: dict[str, tuple[str, float, str]] = {
    "sim_realtime_factor": (">=", 60.0, ">= 60x real time"),
    "sim_speedup_vs_solve_ivp": (">=", 4.0, ">= 4x solve_ivp"),
    "sim_speedup_vs_mujoco": (">=", 3.0, ">= 3x MuJoCo"),
    "plan_latency_ms": ("<=", 5.0, "<= 5 ms"),
    "workspace_samples_per_s": (">=", 1e7, "1e6 samples <= 100 ms"),
    "toppra_max_torque_excess": ("<=", 0.005, "<= 0.5 %"),
    "robustness_samples_per_s_all_cores": (">=", 100.0, ">= 100 samples/s"),
    "sweep_designs_per_s_all_cores": (">=", 16.0, ">= 16 designs/s"),
}

#: The goal of the sweep's all-cores rate over its one-core rate (``details.sweep.speedup``) on two or more cores.
SWEEP_SPEEDUP_GOAL = 1.8

KEYS = ("sim_realtime_factor", "sim_speedup_vs_solve_ivp", "sim_speedup_vs_mujoco",
        "plan_latency_ms", "workspace_samples_per_s",
        "toppra_over_quintic", "toppra_max_torque_excess", "verify_states_per_s", "robustness_samples_per_s",
        "robustness_samples_per_s_all_cores", "rns_plan_latency_ms", "rns_urdf_line_ms", "sweep_designs_per_s",
        "sweep_designs_per_s_all_cores", "reaction_query_ms")


def format_table(results: dict[str, Any]) -> str:
    """Return the figures as a text table: figure, median, spread, goal, status; then the machine."""
    d = results.get("details", {})
    sim, plan, ws = d.get("simulation", {}), d.get("planning", {}), d.get("workspace", {})
    opt, ver = d.get("time_optimality", {}), d.get("verification", {})
    rob, rns, swp = d.get("robustness", {}), d.get("rns_planning", {}), d.get("sweep", {})
    react = d.get("reaction", {})

    def spread(stats: dict[str, float] | None, fmt: str) -> str:
        if not stats:
            return ""
        return f"IQR {fmt.format(stats['q1'])}-{fmt.format(stats['q3'])}, min {fmt.format(stats['min'])}"

    rows = [
        ("simulation speed [x real time]", f"{results['sim_realtime_factor']:.1f}",
         spread(sim.get("realtime_factor"), "{:.1f}"), "sim_realtime_factor"),
        ("  vs solve_ivp RK45, matched accuracy [x]", f"{results['sim_speedup_vs_solve_ivp']:.1f}",
         f"RK45 rtol {sim.get('solve_ivp_rtol', float('nan')):.0e}", "sim_speedup_vs_solve_ivp"),
        ("  vs MuJoCo's export, same 1 ms step, loop against loop [x]", f"{results['sim_speedup_vs_mujoco']:.2f}",
         spread(sim.get("mujoco", {}).get("speedup_spread"), "{:.2f}"), "sim_speedup_vs_mujoco"),
        ("planning query, 2 points -> TOPPRA [ms]", f"{results['plan_latency_ms']:.2f}",
         spread(plan.get("latency_ms"), "{:.2f}"), "plan_latency_ms"),
        ("workspace map [samples/s]", f"{results['workspace_samples_per_s']:.3g}",
         f"1e6 samples in {ws.get('time_ms', {}).get('median', float('nan')):.1f} ms", "workspace_samples_per_s"),
        ("TOPPRA / quintic duration, same peaks", f"{results['toppra_over_quintic']:.4f}",
         f"floor {opt.get('floor', float('nan')):.4f}", "toppra_over_quintic"),
        ("TOPPRA largest torque-limit excess", f"{100 * results['toppra_max_torque_excess']:.2e} %",
         f"{opt.get('dense_samples', 0)} samples, worst of 2 paths", "toppra_max_torque_excess"),
        ("dynamics check, analytic vs Pinocchio [states/s]", f"{results['verify_states_per_s']:.3g}",
         spread(ver.get("states_per_s"), "{:.3g}"), "verify_states_per_s"),
        ("robustness, perturbed arms [1/s], one core", f"{results['robustness_samples_per_s']:.3g}",
         spread(rob.get("samples_per_s_one_core"), "{:.3g}"), "robustness_samples_per_s"),
        (f"  the same on all {rob.get('cores', '?')} cores [1/s]",
         f"{results['robustness_samples_per_s_all_cores']:.3g}",
         f"{rob.get('speedup', float('nan')):.2f}x one core{_slower(rob)}, same peaks: "
         f"{'yes' if rob.get('identical') else 'NO'}", "robustness_samples_per_s_all_cores"),
        ("RNS planning query, Cartesian line + TOPPRA [ms]", f"{results['rns_plan_latency_ms']:.0f}",
         spread(rns.get("latency_ms"), "{:.0f}"), "rns_plan_latency_ms"),
        ("RNS tip line, Panda URDF, floating base [ms]", f"{results['rns_urdf_line_ms']:.0f}",
         spread(d.get("rns_urdf_line", {}).get("latency_ms"), "{:.0f}"), "rns_urdf_line_ms"),
        ("floating-base reaction query, Panda [ms]", f"{results['reaction_query_ms']:.1f}",
         spread(react.get("latency_ms"), "{:.1f}"), "reaction_query_ms"),
        ("design sweep [designs/s], one core", f"{results['sweep_designs_per_s']:.3g}",
         f"{swp.get('designs', '?')} designs of {swp.get('space', '?')}, areas converged for "
         f"{swp.get('areas', {}).get('converged', '?')}", "sweep_designs_per_s"),
        (f"  the same on all {swp.get('cores', '?')} cores (Dask) [designs/s]",
         f"{results['sweep_designs_per_s_all_cores']:.3g}",
         f"{swp.get('speedup', float('nan')):.2f}x one core (goal >= {SWEEP_SPEEDUP_GOAL:g}x: "
         f"{'met' if swp.get('speedup', 0.0) >= SWEEP_SPEEDUP_GOAL else 'not met'}){_slower(swp)}, same table: "
         f"{'yes' if swp.get('identical') else 'NO'}", "sweep_designs_per_s_all_cores"),
    ]
    head = ("figure", "median", "spread", "goal", "status")
    lines = []
    table = [head]
    notes = {"robustness_samples_per_s_all_cores": rob.get("slower_because", ""),
             "sweep_designs_per_s_all_cores": swp.get("slower_because", "")}
    keys = [""]
    for name, value, extra, key in rows:
        goal, status = _goal(key, results)
        table.append((name, value, extra, goal, status))
        keys.append(key)
    widths = [max(len(r[i]) for r in table) for i in range(len(head))]
    for i, r in enumerate(table):
        lines.append("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
        if i == 0:
            lines.append("  ".join("-" * w for w in widths))
        if notes.get(keys[i]):  # beside a parallel figure slower than its one-core one: what was measured
            lines.append(f"    slower than one core: {notes[keys[i]]}")
    lines.extend(_notes(results, d))
    return "\n".join(lines)


def _notes(results: dict[str, Any], d: dict[str, Any]) -> list[str]:
    """Return the lines under the table: the cluster, the simulation's accuracy, time optimality, the dynamics
    check, the machine and this run's wall times."""
    sim, opt, ver = d.get("simulation", {}), d.get("time_optimality", {}), d.get("verification", {})
    rob, swp = d.get("robustness", {}), d.get("sweep", {})
    lines: list[str] = []
    cluster = d.get("cluster")
    if cluster:
        lines.append(f"all cores: {cluster['engine']}, started once in {cluster['startup_s']:.2f} s and warmed "
                     f"by one untimed run of each measurement (robustness {rob.get('warm_up_s', math.nan):.2f} s, "
                     f"sweep {swp.get('warm_up_s', math.nan):.2f} s); neither is in the rates")
    if swp.get("cpu_ms_per_design"):
        cpu, idle = swp["cpu_ms_per_design"], swp["idle_s_all_cores"]
        lines.append(f"sweep: CPU time per design {cpu['one_core']:.1f} ms on one core, {cpu['all_cores']:.1f} ms "
                     f"on the workers; the workers sat idle {idle['idle_s']:.2f} s of {swp.get('cores', '?')} x "
                     f"{idle['wall_s']:.2f} s; {idle['ahead']:.0f} areas computed ahead of their round, "
                     f"{idle['unused']:.0f} not needed")
    if sim:
        lines.append("")
        lines.extend(_simulation_lines(sim))
    opt_c = d.get("time_optimality_cartesian")
    if opt and opt_c:
        lines.append(f"time optimality: {opt['motion']}: TOPPRA {opt['toppra_duration_s']:.4f} s, "
                     f"{opt['ratio']:.4f} of the quintic (double integrator, floor {opt['floor']:.4f}), largest "
                     f"torque excess {100 * opt['max_torque_excess']:.1e} %; {opt_c['motion']} (curved joint path, "
                     f"torque bounds varying along it): TOPPRA {opt_c['toppra_duration_s']:.4f} s, "
                     f"{opt_c['ratio']:.4f} of the quintic, largest torque excess "
                     f"{100 * opt_c['max_torque_excess']:.1e} %")
    if ver:
        design = _DESIGN_WORDS.get(ver["design"], f"design {ver['design']}")
        lines.append(f"dynamics check on {ver['states']} random states of {design} (g = "
                     f"{ver['gravity_m_s2']:.2f} m/s^2): H to {ver['max_dH']:.0e} kg m^2 (off-diagonal terms up to "
                     f"{ver['max_offdiag_H']:.1e}), V to {ver['max_dV']:.0e} N m (up to {ver['max_V']:.1e}), G to "
                     f"{ver['max_dG']:.0e} N m (up to {ver['max_G']:.1e})")
    m = results.get("machine", {})
    if m:
        lines.append(f"machine: {m.get('cpu_model')} ({m.get('processor') or m.get('machine')}), one core of "
                     f"{m.get('cpu_count')}; Python {m.get('python')}, pin {m.get('pinocchio')}, numpy "
                     f"{m.get('numpy')}, scipy {m.get('scipy')}, toppra {m.get('toppra')}"
                     + ("; quick run" if results.get("quick") else ""))
    wall = d.get("wall_s")
    if wall:
        parts = ", ".join(f"{k} {v:.1f} s" for k, v in wall.items() if k != "total")
        load = d.get("load")
        busy = (f"; other programs kept {load['other_cores']:.1f} of the {m.get('cpu_count', '?')} cores busy on "
                "average" if load else "")
        lines.append(f"this run: {wall['total']:.1f} s ({parts}){busy}")
    return lines


def _slower(figures: dict[str, Any]) -> str:
    """Return ``" (slower: see below)"`` when an all-cores figure is below its one-core one, else ``""``."""
    return " (slower: see below)" if figures.get("speedup", 1.0) < 1.0 else ""


def _simulation_lines(sim: dict[str, Any]) -> list[str]:
    """Return the simulation benchmark's footnote: the motion, the loops, the baseline and the accuracies."""
    m = sim["reduced_model_along_motion"]
    ladder = sim["solve_ivp_ladder"]
    rung = ("the first rung of its ladder" if not sim["solve_ivp_ladder_exercised"]
            else f"rung {len(ladder)} of its ladder")
    return [
        f"simulation: {sim['motion']}, {sim['sim_time_s']:.2f} s, peak base moment "
        f"{sim['peak_base_moment_nm']:.3f} N m; along it the reduced model has couplings |h_ij| up to "
        f"{m['max_offdiag_H']:.1e} kg m^2 (diagonal >= {m['min_diag_H']:.3f}), |V| up to {m['max_V']:.1e} N m "
        f"and |G| up to {m['max_G']:.1e} N m, against inertial torques |H qdd| up to {m['max_H_qdd']:.3f} N m",
        f"  compiled loop: {1e3 * sim['wall_s']['median']:.1f} ms ({sim['step_us']:.1f} us per 1 ms step: 4 "
        f"constraint solves, the law from the first one's passes, then the wrench and the verdict; proximal "
        f"passes per solve {_counts(sim.get('proximal_passes_per_solve'))}, Pinocchio's own loop "
        f"{_counts(sim.get('pinocchio_iterations_per_solve'))}); the Python loop "
        f"{sim['python_loop_realtime_factor']:.1f}x real time, {sim['compiled_over_python_loop']:.1f}x slower, "
        f"same angles to "
        f"{sim['python_loop_max_difference_rad']:.0e} rad; solve_ivp {1e3 * sim['solve_ivp_wall_s']['median']:.0f} ms",
        f"  largest angle error against a fine solution of its own model: ours {sim['error_rad']:.1e} rad, RK45 "
        f"{sim['solve_ivp_error_rad']:.1e} rad at rtol {sim['solve_ivp_rtol']:.0e} ({rung}; "
        f"{sim['solve_ivp_steps_per_period']:.3f} RK45 steps per control period); rounding scale "
        f"{sim['rounding_scale_rad']:.1e} rad; the two models' fine solutions agree to "
        f"{sim['models_agree_rad']:.1e} rad",
        *_mujoco_lines(sim),
    ]


def _counts(counts: dict[str, int] | None) -> str:
    """Return a count of solves per number of passes as ``"2 (6001)"``, or ``"-"``."""
    return ", ".join(f"{k} ({v})" for k, v in counts.items()) if counts else "-"


def _mujoco_lines(sim: dict[str, Any]) -> list[str]:
    """Return the MuJoCo comparison's footnote: what MuJoCo ran, both loops' times and both accuracies."""
    mj = sim.get("mujoco")
    if not mj:
        return []
    load = sim.get("load_average", {}).get("before", [math.nan])
    return [
        f"  MuJoCo {mj['mujoco_version']} on the export ({mj['integrator']}, {1e3 * mj['step_s']:g} ms steps, "
        f"solver tolerance {mj['solver_tolerance']:.0e}) replaying our run's torques open loop, base wrench "
        f"recorded each step: {1e3 * mj['wall_s']['median']:.1f} ms ({mj['step_us']:.1f} us per step, "
        f"{mj['realtime_factor']:.1f}x real time); our compiled loop alone (law, dynamics, base wrench) "
        f"{1e3 * mj['loop_wall_s']['median']:.1f} ms ({mj['loop_step_us']:.1f} us per step): "
        f"{mj['speedup']:.2f}x MuJoCo's speed, the whole simulate() {mj['speedup_whole_simulate']:.2f}x; "
        f"timed alternately (load average {load[0]:.1f} over the last minute)",
        f"  against a fine run of its own model: ours {sim['error_rad']:.1e} rad and {sim['moment_error_nm']:.1e} "
        f"N m ({sim['reference_substeps']} sub-steps); MuJoCo {mj['error_rad']:.1e} rad and "
        f"{mj['moment_error_nm']:.1e} N m ({mj['fine_steps_per_period']} steps per period); the two fine "
        f"solutions agree to {mj['fine_solutions_agree_rad']:.1e} rad and {mj['fine_moments_agree_nm']:.1e} N m "
        f"(MuJoCo's soft closures) of a {mj['peak_base_moment_nm']:.3f} N m peak",
        *_mujoco_variant_lines(mj),
    ]


def _mujoco_variant_lines(mj: dict[str, Any]) -> list[str]:
    """Return MuJoCo's step on the export by integrator, with and without the base sensors, or nothing."""
    v = mj.get("step_us_by_variant")
    if not v:
        return []
    return [f"  MuJoCo's step replaying the run: RK4 {v['rk4_sensors']:.1f} us with the base sensors, "
            f"{v['rk4_no_sensors']:.1f} us without; Euler {v['euler_sensors']:.1f} us and "
            f"{v['euler_no_sensors']:.1f} us"]


def _goal(key: str, results: dict[str, Any]) -> tuple[str, str]:
    if key == "toppra_over_quintic":
        floor = results.get("details", {}).get("time_optimality", {}).get("floor", QUINTIC_FLOOR)
        ok = results[key] >= floor - 1e-3
        return f">= floor {floor:.4f}", "ok" if ok else "BELOW FLOOR"
    if key not in GOALS:
        return "-", "-"
    op, value, text = GOALS[key]
    v = results[key]
    ok = v >= value if op == ">=" else v <= value
    return text, "met" if ok else "not met"
