"""Benchmarks (``zrm bench``): speed and accuracy figures, side by side, on one core.

:func:`run_benchmarks` measures, in one process pinned to one CPU core (and
with ``OMP_NUM_THREADS`` / ``OPENBLAS_NUM_THREADS`` = 1 for libraries loaded
afterwards), every figure several times and reports its median and spread
(interquartile range, min, max):

1. ``sim_realtime_factor``: simulated seconds per wall second of
   :func:`zrm_pin.simulation.simulate` (1 kHz computed-torque control, RK4 on
   Pinocchio's constraint dynamics, observation pass included) by the compiled
   loop, beside the same loop in Python (``details``), on a motion where the
   dynamics matter: case 1 (:data:`SIM_CASE`, the Cartesian line) on Table I as
   printed with gravity, whose H is not diagonal and whose V and G are not zero
   (``details.simulation.motion`` names it; ``reduced_model_along_motion`` gives
   the size of those terms along it). ``sim_speedup_vs_solve_ivp``: the same
   motion and controller (computed torque, same gains, zero-order hold at
   1 kHz) on the analytic reduced equations in full (H, V, G;
   :mod:`zrm_pin._bench_ivp`), integrated by ``scipy.integrate.solve_ivp``
   (RK45) over each control period, timed in the same run, at matched
   accuracy: each method's error is the largest motor-angle difference at the
   control instants from a fine solution of *its own* model (ours: the same
   closed loop with RK4 on ``substeps`` sub-steps per period; RK45's: DOP853
   at rtol = atol = 1e-13), and RK45 gets the loosest rtol (atol = rtol / 100)
   of a decade ladder whose error is at most ours. The two fine solutions are
   compared too (``models_agree_rad``): the baseline simulates the same motion.
   On a smooth motion the ladder stops at its first rung, whatever the design:
   the zero-order hold restarts solve_ivp every period, so RK45 takes at least
   one step per period (``solve_ivp_steps_per_period``), and one 5th-order step
   of 1 ms is then as accurate as our one RK4 step or more; the speed-up is
   against RK45 at its cheapest matched setting. ``solve_ivp_ladder_exercised``
   says whether it went further, ``rounding_scale_rad`` (one unit in the last
   place of the largest angle per step, accumulated as a random walk) is the
   size below which an error is rounding.
2. ``plan_latency_ms``: one query from two points to a TOPPRA-timed
   trajectory: :func:`~zrm_pin.planning.reach.choose_plane` (reachability of both
   points, the plane), :func:`~zrm_pin.planning.reach.endpoints` (IK at both ends on
   it) and :func:`~zrm_pin.timing.time_optimal` on the straight joint line,
   under fixed motor limits, with the closed-form dynamics
   (:class:`zrm_pin.model.analytic.InverseDynamicsFunction`, whose vectorized form
   computes TOPPRA's coefficients and the dense torque check; it equals
   Pinocchio to 1e-10, tests/test_analytic.py) and :data:`PLAN_GRID_POINTS`
   grid points. Median over distinct random point pairs near the paper's A
   and B; the arm's self-motion curves are cleared before every query, so each
   starts cold.
3. ``workspace_samples_per_s``: :func:`~zrm_pin.planning.workspace.workspace` with
   10^6 samples (b = 2.4 rad).
4. ``toppra_over_quintic``: TOPPRA's duration over the quintic's at the same
   peak torques (:func:`~zrm_pin.timing.matched_quintic`), TOPPRA timing a
   quintic case's path under that quintic's peak torques (Pinocchio dynamics),
   on the reactionless line of the balanced design: a double integrator
   (constant H, V = G = 0), whose bang-bang optimum is the known floor
   :data:`~zrm_pin.timing.QUINTIC_FLOOR`. ``toppra_max_torque_excess``: the
   largest excess over a torque limit under :data:`DENSE_SAMPLES` samples, the
   worse of that line and case 1's curved path on Table I as printed with
   gravity (``details.time_optimality_cartesian``), where the torque bounds
   vary along the path and the dense check can find what TOPPRA's grid
   missed (on the line the grid is exact). Deterministic: no spread.
5. ``verify_states_per_s``: random states per second of the
   analytic-versus-Pinocchio check of H, V and G (:func:`verify_dynamics`), on
   Table I as printed with gravity (on the balanced design V and G vanish, and
   the check would compare zeros).
6. ``robustness_samples_per_s`` and ``robustness_samples_per_s_all_cores``:
   perturbed arms per second of :func:`zrm_pin.robustness.robustness` (the
   paper's reactionless motion on the exact design, ``sigma_lc`` = 1 mm, each arm
   one closed-loop run under the nominal arm's computed torque), side by side in
   the same run: in this process on its one core, and on a pool of one worker
   process per core the process may use (its affinity is restored while the
   pool starts); the linear map (33 more runs) is left out, so the
   figure is the sampling rate. ``details.robustness.identical`` says whether
   the two gave the same peaks (they must).
7. ``sweep_designs_per_s`` and ``sweep_designs_per_s_all_cores``: designs per
   second of :func:`zrm_pin.sweep.sweep` (:data:`SWEEP_SPACE`, the space of
   ``examples/space.toml``: l1, l5, l9 and m9 varied around Table I; each design
   balanced, its reactionless workspace area converged, the paper's A to B timed
   by TOPPRA), side by side in the same run: in this process on its one core,
   and on the same pool. ``details.sweep.identical`` says whether the two gave
   the same table (they must).

The pool of 6 and 7 is one local Dask cluster (:class:`zrm_pin.cluster.Engine`),
opened once before their timed runs, and each measurement runs once on it
untimed first (its workers' caches are cold on their first items): the start-up
(``details.cluster.startup_s``) and the warm-up runs (``warm_up_s``) are
reported apart, not in the rates. On a machine whose other programs keep its
cores busy, the pool can be slower than one core: every one-core and all-cores
measurement records the CPU time this run's processes and the machine as a whole
spent during it (``load``: the cores busy elsewhere on average), and the table
says beside a parallel figure below its one-core one what was measured during it
(:func:`parallel_note`). The run's wall time, per benchmark, is in
``details.wall_s`` and on the table's last line.
"""

from __future__ import annotations

import contextlib
import math
import os
import platform
import sys
import time
from collections.abc import Callable
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from ._bench_ivp import ivp_run, reduced_model
from .timing import QUINTIC_FLOOR

#: The performance goals the figures are held to, where they have one: (key, comparison, value, text).
GOALS: dict[str, tuple[str, float, str]] = {
    "sim_realtime_factor": (">=", 30.0, ">= 30x real time"),
    "sim_speedup_vs_solve_ivp": (">=", 4.0, ">= 4x solve_ivp"),
    "plan_latency_ms": ("<=", 5.0, "<= 5 ms"),
    "workspace_samples_per_s": (">=", 1e7, "1e6 samples <= 100 ms"),
    "toppra_max_torque_excess": ("<=", 0.005, "<= 0.5 %"),
}

#: TOPPRA grid points of the planning query. A reactionless line of a balanced design has constant
#: acceleration bounds (H constant, V = G = 0), so a coarse grid with the midpoint on it loses nothing:
#: the benchmark reports the duration against the default grid (``duration_vs_default_grid``), and
#: time_optimal's dense check still holds every result to the limits.
PLAN_GRID_POINTS = 21

#: Samples of the dense torque-limit check of the time-optimality figure.
DENSE_SAMPLES = 20001

#: The case of the simulation benchmark, on Table I as printed with gravity (see :func:`run_benchmarks`).
SIM_CASE = "cartesian"

#: RK45 relative tolerances tried for the matched-accuracy baseline, loosest first.
RTOL_LADDER = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)

KEYS = ("sim_realtime_factor", "sim_speedup_vs_solve_ivp", "plan_latency_ms", "workspace_samples_per_s",
        "toppra_over_quintic", "toppra_max_torque_excess", "verify_states_per_s", "robustness_samples_per_s",
        "robustness_samples_per_s_all_cores", "rns_plan_latency_ms", "sweep_designs_per_s",
        "sweep_designs_per_s_all_cores")

#: Perturbed arms of each robustness measurement (quick, full), and their CM-distance tolerance [m].
ROBUSTNESS_ARMS = (8, 48)
ROBUSTNESS_SIGMA_LC = 1e-3

#: Designs of each sweep measurement (quick, full), and the space: that of ``examples/space.toml`` (four
#: variables around Table I, every other key at its default; tests/test_bench.py holds the two equal).
SWEEP_DESIGNS = (8, 32)
SWEEP_SPACE: dict[str, Any] = {"vary": {"l1": [0.40, 0.60], "l5": [0.36, 0.56], "l9": [0.25, 0.40],
                                        "m9": [0.15, 0.40]}}

#: What ``--quick`` makes smaller: what -> (quick, full).
SIZES: dict[str, tuple[int, int]] = {
    "repeats": (3, 7),
    "planning queries": (12, 60),
    "random states": (2000, 20000),
    "perturbed arms": ROBUSTNESS_ARMS,
    "sweep designs": SWEEP_DESIGNS,
    "accuracy reference sub-steps": (4, 8),
}


def quick_text() -> str:
    """Return what ``zrm bench --quick`` does, from :data:`SIZES` (the option's help)."""
    reps = SIZES["repeats"]
    rest = ", ".join(f"{quick} {what} instead of {full}" for what, (quick, full) in SIZES.items() if what != "repeats")
    return (f"fewer repeats ({reps[0]} instead of {reps[1]}) and smaller sizes: {rest}, a shorter RK45 ladder; "
            "the last line says how long the run took")


#: The sweep space's name in the figures.
SWEEP_SPACE_NAME = "the space of examples/space.toml (l1, l5, l9, m9 around Table I)"


def run_benchmarks(quick: bool = False, repeats: int | None = None) -> dict[str, Any]:
    """Run every benchmark and return the figures.

    Args:
        quick: Fewer repeats and smaller sizes (:data:`SIZES`, :func:`quick_text`):
            planning queries, random states, perturbed arms, sweep designs, and a
            coarser accuracy reference (fewer sub-steps, a shorter RK45 ladder).
        repeats: Timed repetitions of each measurement (default 3 quick, 7 full).

    Returns:
        A dict with the keys of :data:`KEYS` (each a median; larger is better
        except ``plan_latency_ms`` and ``toppra_max_torque_excess``), a
        ``details`` dict per benchmark (all samples' statistics, accuracies,
        the chosen tolerances), ``machine`` and ``quick``.
    """
    reps = SIZES["repeats"][0 if quick else 1] if repeats is None else int(repeats)
    if reps < 1:
        raise ValueError(f"repeats = {repeats!r}: give at least 1")
    saved_env = {var: os.environ.get(var) for var in _THREAD_VARS}
    saved = _one_core()
    try:
        from .arm import Arm
        from .cases import build_case

        wall: dict[str, float] = {}
        clock = time.perf_counter()
        cpu_start = _cpu_clock()

        def lap(name: str) -> None:
            nonlocal clock
            now = time.perf_counter()
            wall[name] = now - clock
            clock = now

        arm = Arm.exact()
        # the motion where the dynamics matter: Table I as printed (H not diagonal, V and G non-zero), case 1
        table_i = Arm.table_i()
        cartesian = build_case(SIM_CASE, table_i)
        details: dict[str, Any] = {}
        out: dict[str, Any] = {}
        lap("set-up")

        sim = _bench_simulation(table_i, cartesian, reps, quick)
        out["sim_realtime_factor"] = sim["realtime_factor"]["median"]
        out["sim_speedup_vs_solve_ivp"] = sim["speedup_vs_solve_ivp"]
        details["simulation"] = sim
        lap("simulation")
        plan = _bench_planning(arm, SIZES["planning queries"][0 if quick else 1])
        out["plan_latency_ms"] = plan["latency_ms"]["median"]
        details["planning"] = plan
        lap("planning")
        ws = _bench_workspace(arm, reps)
        out["workspace_samples_per_s"] = ws["samples_per_s"]["median"]
        details["workspace"] = ws
        lap("workspace")
        # the reactionless line of the balanced design is a double integrator (constant H, V = G = 0): TOPPRA
        # must reach the bang-bang floor; case 1's curved path on Table I as printed has varying torque
        # bounds, where the grid and the dense torque check can differ
        opt = _bench_time_optimality(arm, build_case("reactionless", arm), floor=QUINTIC_FLOOR)
        opt_cart = _bench_time_optimality(table_i, cartesian)
        out["toppra_over_quintic"] = opt["ratio"]
        out["toppra_max_torque_excess"] = max(opt["max_torque_excess"], opt_cart["max_torque_excess"])
        details["time_optimality"] = opt
        details["time_optimality_cartesian"] = opt_cart
        lap("time optimality")
        ver = _bench_verification(table_i, reps, SIZES["random states"][0 if quick else 1])
        out["verify_states_per_s"] = ver["states_per_s"]["median"]
        details["verification"] = ver
        lap("dynamics check")
        rns = _bench_rns(table_i.without_gravity(), 3 if quick else reps)
        out["rns_plan_latency_ms"] = rns["latency_ms"]["median"]
        details["rns_planning"] = rns
        lap("RNS planning")
        engine, cluster = _open_pool(saved)
        lap("cluster start-up")
        try:
            rob = _bench_robustness(arm, build_case("reactionless", arm), reps, quick, engine)
            lap("robustness")
            swp = _bench_sweep(quick, engine)
            lap("sweep")
        finally:
            engine.close()
        rob["startup_s"] = swp["startup_s"] = cluster["startup_s"]
        out["robustness_samples_per_s"] = rob["samples_per_s_one_core"]["median"]
        out["robustness_samples_per_s_all_cores"] = rob["samples_per_s_all_cores"]["median"]
        details["robustness"] = rob
        out["sweep_designs_per_s"] = swp["designs_per_s_one_core"]
        out["sweep_designs_per_s_all_cores"] = swp["designs_per_s_all_cores"]
        details["sweep"] = swp
        details["cluster"] = cluster
        details["wall_s"] = {"total": math.fsum(wall.values()), **wall}
        details["load"] = _load(cpu_start, _cpu_clock(), 1)
        out["details"] = details
        out["machine"] = machine_info()
        out["quick"] = bool(quick)
        out["repeats"] = reps
        return out
    finally:
        if saved is not None:
            os.sched_setaffinity(0, saved)
        for var, value in saved_env.items():
            if value is None:
                os.environ.pop(var, None)
            else:
                os.environ[var] = value


def _bench_rns(arm: Any, reps: int) -> dict[str, Any]:
    """Time the reaction null-space planning query: A to B's straight tip line with ``k(q)^T qd = 0`` on an
    arm that is not decoupled (Table I as printed, gravity off), timed by TOPPRA under the quintic's peaks."""
    from .cases import PAPER_B, PAPER_DURATION, POINT_A, POINT_B
    from .planning.reach import endpoints
    from .planning.rns import rns_cartesian_line
    from .timing import peak_torques, quintic, time_optimal

    q_start = endpoints(arm, POINT_A, POINT_B, PAPER_B).q_start
    inv = arm.robot.inverse_dynamics
    tau_max = peak_torques(quintic(rns_cartesian_line(arm, q_start, POINT_B), PAPER_DURATION), inv)

    def query() -> Any:
        return time_optimal(rns_cartesian_line(arm, q_start, POINT_B), tau_max, inv)

    times, traj = _timed(query, reps)
    return {"motion": "A to B, the straight tip line in the reaction null space, Table I as printed, gravity off",
            "latency_ms": _stats([1e3 * t for t in times]), "duration_s": traj.duration}


# --------------------------------------------------------------------------- table


def format_table(results: dict[str, Any]) -> str:
    """Return the figures as a text table: figure, median, spread, goal, status; then the machine."""
    d = results.get("details", {})
    sim, plan, ws = d.get("simulation", {}), d.get("planning", {}), d.get("workspace", {})
    opt, ver = d.get("time_optimality", {}), d.get("verification", {})
    rob, rns, swp = d.get("robustness", {}), d.get("rns_planning", {}), d.get("sweep", {})

    def spread(stats: dict[str, float] | None, fmt: str) -> str:
        if not stats:
            return ""
        return f"IQR {fmt.format(stats['q1'])}-{fmt.format(stats['q3'])}, min {fmt.format(stats['min'])}"

    rows = [
        ("simulation speed [x real time]", f"{results['sim_realtime_factor']:.1f}",
         spread(sim.get("realtime_factor"), "{:.1f}"), "sim_realtime_factor"),
        ("  vs solve_ivp RK45, matched accuracy [x]", f"{results['sim_speedup_vs_solve_ivp']:.1f}",
         f"RK45 rtol {sim.get('solve_ivp_rtol', float('nan')):.0e}", "sim_speedup_vs_solve_ivp"),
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
        ("design sweep [designs/s], one core", f"{results['sweep_designs_per_s']:.3g}",
         f"{swp.get('designs', '?')} designs of {swp.get('space', '?')}", "sweep_designs_per_s"),
        (f"  the same on all {swp.get('cores', '?')} cores (Dask) [designs/s]",
         f"{results['sweep_designs_per_s_all_cores']:.3g}",
         f"{swp.get('speedup', float('nan')):.2f}x one core{_slower(swp)}, same table: "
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
    cluster = d.get("cluster")
    if cluster:
        lines.append(f"all cores: {cluster['engine']}, started once in {cluster['startup_s']:.2f} s and warmed "
                     f"by one untimed run of each measurement (robustness {rob.get('warm_up_s', math.nan):.2f} s, "
                     f"sweep {swp.get('warm_up_s', math.nan):.2f} s); neither is in the rates")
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
    return "\n".join(lines)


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
        f"constraintDynamics calls, RNEA, momentum); the Python loop {sim['python_loop_realtime_factor']:.1f}x real "
        f"time, {sim['compiled_over_python_loop']:.1f}x slower, same angles to "
        f"{sim['python_loop_max_difference_rad']:.0e} rad; solve_ivp {1e3 * sim['solve_ivp_wall_s']['median']:.0f} ms",
        f"  largest angle error against a fine solution of its own model: ours {sim['error_rad']:.1e} rad, RK45 "
        f"{sim['solve_ivp_error_rad']:.1e} rad at rtol {sim['solve_ivp_rtol']:.0e} ({rung}; "
        f"{sim['solve_ivp_steps_per_period']:.3f} RK45 steps per control period); rounding scale "
        f"{sim['rounding_scale_rad']:.1e} rad; the two models' fine solutions agree to "
        f"{sim['models_agree_rad']:.1e} rad",
    ]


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


# --------------------------------------------------------------------------- helpers


def machine_info() -> dict[str, Any]:
    """Return the machine and the versions the figures were measured with."""
    import pinocchio
    import scipy

    model = None
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    from importlib import metadata

    try:
        toppra_version: str | None = metadata.version("toppra")
    except metadata.PackageNotFoundError:  # pragma: no cover - a dependency
        toppra_version = None
    return {
        "cpu_model": model or platform.processor() or platform.machine(),
        "processor": platform.processor(),
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "cores_used": 1,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "pinocchio": pinocchio.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "toppra": toppra_version,
    }


_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _one_core() -> set[int] | None:
    """Pin this process to one core (returning the old affinity) and ask later-loaded libraries for one thread."""
    for var in _THREAD_VARS:
        os.environ.setdefault(var, "1")
    if not hasattr(os, "sched_setaffinity"):
        return None
    try:
        old = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {min(old)})
    except OSError:
        return None
    return old


def _stats(values: list[float]) -> dict[str, float]:
    arr = np.asarray(values, dtype=float)
    q1, med, q3 = np.percentile(arr, [25, 50, 75])
    return {"median": float(med), "q1": float(q1), "q3": float(q3), "min": float(arr.min()), "max": float(arr.max()),
            "n": int(arr.size)}


def _timed(fn: Callable[[], Any], repeats: int, warmup: int = 1) -> tuple[list[float], Any]:
    out = None
    for _ in range(warmup):
        out = fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


# --------------------------------------------------------------------------- 1. simulation


def motion_name(case_name: str, arm: Any) -> str:
    """Return the name of a benchmark motion: its case, the design and gravity (e.g. ``"cartesian, ..."``).

    Args:
        case_name: The case of :data:`zrm_pin.cases.CASES`.
        arm: The arm it is built and simulated on.
    """
    design = _DESIGN_WORDS.get(arm.name, f"design {arm.name}")
    return f"{case_name}, {design}, gravity {'on' if arm.gravity != 0.0 else 'off'}"


_DESIGN_WORDS = {"exact": "Table I made exact", "table-i": "Table I as printed"}


def _bench_simulation(arm: Any, case: Any, reps: int, quick: bool) -> dict[str, Any]:
    from .simulation import simulate

    robot, params = arm.robot, arm.params
    ref = case.trajectory
    T = ref.duration
    dt = 1e-3
    times, res = _timed(lambda: simulate(robot, ref, dt=dt, backend="compiled"), reps)
    # side by side: the same control loop in Python (the reference the compiled loop is tested against)
    py_times, res_py = _timed(lambda: simulate(robot, ref, dt=dt, backend="python"), max(1, min(reps, 3)))
    n = len(res.t) - 1
    # accuracy of ours: against the same closed loop integrated with RK4 on sub-steps
    substeps = SIZES["accuracy reference sub-steps"][0 if quick else 1]
    q_fine = simulate(robot, ref, dt=dt, backend="python", substeps=substeps).q
    err_ours = float(np.max(np.abs(res.q - q_fine)))
    # the baseline: solve_ivp RK45 on the analytic equations, per control period
    samples = ref.sample(np.minimum(np.arange(n + 1) * dt, T))
    q_ivp_fine = ivp_run(params, samples, dt, "DOP853", 1e-12 if quick else 1e-13).q
    ladder = RTOL_LADDER[::2] if quick else RTOL_LADDER
    chosen, err_ivp, steps, tried = ladder[-1], math.inf, 0, []
    for rtol in ladder:
        run = ivp_run(params, samples, dt, "RK45", rtol)
        err = float(np.max(np.abs(run.q - q_ivp_fine)))
        tried.append((rtol, err))
        chosen, err_ivp, steps = rtol, err, run.steps
        if err <= err_ours:
            break
    ivp_times, _ = _timed(lambda: ivp_run(params, samples, dt, "RK45", chosen), max(1, min(reps, 3)), warmup=0)
    rounding = float(np.spacing(np.max(np.abs(res.q))) * math.sqrt(n))
    factor = [T / t for t in times]
    return {
        "motion": motion_name(case.name, arm),
        "case": case.name,
        "design": arm.name,
        "gravity_m_s2": arm.gravity,
        "sim_time_s": T,
        "dt_s": dt,
        "peak_base_moment_nm": float(np.max(np.abs(res.wrench[:, 5]))),
        "reduced_model_along_motion": _model_magnitudes(params, samples),
        "wall_s": _stats(times),
        "realtime_factor": _stats(factor),
        "steps": n,
        "step_us": 1e6 * float(np.median(times)) / n,
        "python_loop_realtime_factor": T / float(np.median(py_times)),
        "compiled_over_python_loop": float(np.median(py_times) / np.median(times)),
        "python_loop_max_difference_rad": float(np.max(np.abs(res.q - res_py.q))),
        "error_rad": err_ours,
        "reference_substeps": substeps,
        "models_agree_rad": float(np.max(np.abs(q_fine - q_ivp_fine))),
        "rounding_scale_rad": rounding,
        "solve_ivp_rtol": chosen,
        "solve_ivp_atol": chosen / 100,
        "solve_ivp_error_rad": err_ivp,
        "solve_ivp_ladder": tried,
        "solve_ivp_accuracy_matched": bool(err_ivp <= err_ours),
        "solve_ivp_ladder_exercised": bool(chosen != ladder[0]),
        "solve_ivp_steps_per_period": steps / n,
        "solve_ivp_wall_s": _stats(ivp_times),
        "speedup_vs_solve_ivp": float(np.median(ivp_times) / np.median(times)),
    }


def _model_magnitudes(params: Any, samples: tuple[NDArray[np.float64], ...]) -> dict[str, float]:
    """Return the largest coupling, centripetal and gravity terms of the baseline's model along a reference.

    ``max_offdiag_H`` [kg m^2] (against the smallest diagonal term ``min_diag_H``), ``max_V`` and
    ``max_G`` [N m] (against ``max_H_qdd``, the inertial torque): how far the motion's reduced
    dynamics are from the double integrator of a balanced design.
    """
    hvg = reduced_model(params)
    zero = [0.0, 0.0, 0.0]
    off, v, g, hqdd = 0.0, 0.0, 0.0, 0.0
    for q, qd, qdd in zip(*(x.tolist() for x in samples), strict=True):
        H, vg = hvg(q, qd)
        _, grav = hvg(q, zero)
        off = max(off, abs(H[0][1]), abs(H[0][2]), abs(H[1][2]))
        v = max(v, *(abs(a - b) for a, b in zip(vg, grav, strict=True)))
        g = max(g, *(abs(x) for x in grav))
        hqdd = max(hqdd, *(abs(sum(H[i][j] * qdd[j] for j in range(3))) for i in range(3)))
    H0, _ = hvg(samples[0][0].tolist(), zero)
    diag = float(min(H0[i][i] for i in range(3)))
    return {"max_offdiag_H": off, "min_diag_H": diag, "max_V": v, "max_G": g, "max_H_qdd": hqdd}


# --------------------------------------------------------------------------- 2. planning


def plan_query(arm: Any, start: Any, goal: Any, tau_max: Any, inverse_dynamics: Any,
               grid_points: int = PLAN_GRID_POINTS) -> Any:
    """Plan from two points to a TOPPRA-timed reactionless trajectory (the timed query); return it."""
    from .planning.paths import LinePath
    from .planning.reach import choose_plane, endpoints
    from .timing import time_optimal

    b, _ = choose_plane(arm, start, goal)
    ends = endpoints(arm, start, goal, b)
    return time_optimal(LinePath(ends.q_start, ends.q_goal), tau_max, inverse_dynamics, grid_points=grid_points)


def _bench_planning(arm: Any, n_queries: int) -> dict[str, Any]:
    from .cases import PAPER_B, PAPER_DURATION, POINT_A, POINT_B
    from .errors import ZrmError
    from .model.analytic import InverseDynamicsFunction
    from .planning.paths import LinePath
    from .planning.reach import choose_plane, endpoints
    from .timing import DEFAULT_GRID_POINTS, peak_torques, quintic, time_optimal

    inv = InverseDynamicsFunction(arm.params)
    line = LinePath(*endpoints(arm, POINT_A, POINT_B, PAPER_B))
    tau_max = peak_torques(quintic(line, PAPER_DURATION), inv)
    rng = np.random.default_rng(2024)
    pairs: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = [(np.array(POINT_A), np.array(POINT_B))]
    tries = 0
    while len(pairs) < n_queries and tries < 50 * n_queries:
        tries += 1
        a = np.array(POINT_A) + rng.uniform(-0.06, 0.06, 2)
        g = np.array(POINT_B) + rng.uniform(-0.06, 0.06, 2)
        try:
            plan_query(arm, a, g, tau_max, inv)
        except ZrmError:
            continue
        pairs.append((a, g))
    times, excess, grid_gap = [], [], []
    phases: dict[str, list[float]] = {"choose_plane": [], "endpoints": [], "time_optimal": []}
    for a, g in pairs:
        arm.curves.clear()
        t0 = time.perf_counter()
        traj = plan_query(arm, a, g, tau_max, inv)
        times.append(time.perf_counter() - t0)
        excess.append(traj.report.torque_excess)
        # the same query again, cold, phase by phase
        arm.curves.clear()
        t0 = time.perf_counter()
        b, _ = choose_plane(arm, a, g)
        t1 = time.perf_counter()
        ends = endpoints(arm, a, g, b)
        t2 = time.perf_counter()
        time_optimal(LinePath(ends.q_start, ends.q_goal), tau_max, inv, grid_points=PLAN_GRID_POINTS)
        t3 = time.perf_counter()
        for key, dt_ in zip(phases, (t1 - t0, t2 - t1, t3 - t2), strict=True):
            phases[key].append(1e3 * dt_)
    # what the small grid costs in duration, against the default grid, on a few queries
    for a, g in pairs[:5]:
        fine = plan_query(arm, a, g, tau_max, inv, grid_points=DEFAULT_GRID_POINTS)
        coarse = plan_query(arm, a, g, tau_max, inv)
        grid_gap.append(coarse.duration / fine.duration - 1.0)
    return {
        "latency_ms": _stats([1e3 * t for t in times]),
        "phase_ms": {k: _stats(v)["median"] for k, v in phases.items()},
        "queries": len(pairs),
        "grid_points": PLAN_GRID_POINTS,
        "max_torque_excess": float(max(excess)),
        "duration_vs_default_grid": {"grid_points": DEFAULT_GRID_POINTS, "max_rel": float(max(np.abs(grid_gap)))},
        "dynamics": "zrm_pin.model.analytic.InverseDynamicsFunction (vectorized TOPPRA coefficients and dense check)",
    }


# --------------------------------------------------------------------------- 3. workspace


def _bench_workspace(arm: Any, reps: int) -> dict[str, Any]:
    from .cases import PAPER_B
    from .planning.workspace import workspace

    n = 1_000_000
    times, ws = _timed(lambda: workspace(arm, PAPER_B, n=n), reps)
    return {
        "samples": n,
        "admissible": int(len(ws.points)),
        "time_ms": _stats([1e3 * t for t in times]),
        "samples_per_s": _stats([n / t for t in times]),
    }


# --------------------------------------------------------------------------- 4. time optimality


def _bench_time_optimality(arm: Any, case: Any, floor: float | None = None) -> dict[str, Any]:
    """TOPPRA on a quintic case's path under the quintic's peak torques, against the quintic at TOPPRA's peaks.

    ``floor``: the known lower bound of the ratio, where there is one (a double integrator).
    """
    from .timing import TimeOptimalReport, matched_quintic, max_limit_excess, peak_torques, time_optimal

    inv = arm.robot.inverse_dynamics
    tau_lim = peak_torques(case.trajectory, inv)
    traj = time_optimal(case.trajectory.path, tau_lim, inv)
    report = cast(TimeOptimalReport, traj.report)
    dense_t = traj.dense_times(DENSE_SAMPLES)
    excess = max_limit_excess(traj, inv, tau_lim, times=dense_t)
    peaks = peak_torques(traj, inv, times=dense_t)
    quint = matched_quintic(traj.path, peaks, inv)
    out = {
        "motion": motion_name(case.name, arm),
        "ratio": float(traj.duration / quint.duration),
        "max_torque_excess": float(excess),
        "toppra_duration_s": traj.duration,
        "quintic_duration_s": quint.duration,
        "tau_max_nm": [float(x) for x in tau_lim],
        "dense_samples": DENSE_SAMPLES,
        "grid_points": report.grid_points,
        "dynamics": "Pinocchio RNEA (robot.inverse_dynamics)",
    }
    if floor is not None:
        out["floor"] = floor
    return out


# --------------------------------------------------------------------------- 5. verification


def verify_dynamics(arm: Any, n: int, seed: int = 0) -> dict[str, float]:
    """Compare H, V, G of the analytic equations with Pinocchio (CRBA, RNEA) on ``n`` random states.

    States: angles uniform in [-pi, pi), rates in [-5, 5] rad/s. Pinocchio is
    called per state on the tree (``S q``); the analytic side is vectorized.

    Returns:
        ``states``; the largest absolute differences ``max_dH`` [kg m^2], ``max_dV`` and
        ``max_dG`` [N m]; and, to read them against, the largest terms Pinocchio gives:
        ``max_offdiag_H`` [kg m^2], ``max_V`` and ``max_G`` [N m] (near zero on a balanced design,
        where the check says little about V and G).
    """
    import pinocchio as pin

    from .model import analytic

    robot, params = arm.robot, arm.params
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (n, 3))
    qd = rng.uniform(-5.0, 5.0, (n, 3))
    model, data, S = robot.model, robot.model.createData(), robot.S
    St = np.ascontiguousarray(S.T)
    th, vv = q @ S.T, qd @ S.T
    zero = np.zeros(model.nv)
    Hp, Gp, Vp = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3))
    for k in range(n):
        M = pin.crba(model, data, th[k])
        M = np.triu(M) + np.triu(M, 1).T
        Hp[k] = St @ M @ S
        g = pin.computeGeneralizedGravity(model, data, th[k])
        Gp[k] = St @ g
        Vp[k] = St @ (pin.rnea(model, data, th[k], vv[k], zero) - g)
    c12, c13, c23 = analytic.coupling_coefficients(params)
    h = analytic.mass_matrix_diagonal(params)
    Ha = np.empty((n, 3, 3))
    Ha[:, 0, 0], Ha[:, 1, 1], Ha[:, 2, 2] = h
    Ha[:, 0, 1] = Ha[:, 1, 0] = c12 * np.cos(q[:, 0] - q[:, 1])
    Ha[:, 0, 2] = Ha[:, 2, 0] = c13 * np.cos(q[:, 0] - q[:, 2])
    Ha[:, 1, 2] = Ha[:, 2, 1] = c23 * np.cos(q[:, 1] - q[:, 2])
    Ga = params.g * analytic.gravity_coefficients(params) * np.cos(q)
    zeros = np.zeros_like(q)
    Va = analytic.inverse_dynamics_batch(params, q, qd, zeros) - Ga
    off = np.abs(Hp[:, [0, 0, 1], [1, 2, 2]])
    return {"states": n, "max_dH": float(np.abs(Hp - Ha).max()), "max_dV": float(np.abs(Vp - Va).max()),
            "max_dG": float(np.abs(Gp - Ga).max()), "max_offdiag_H": float(off.max()),
            "max_V": float(np.abs(Vp).max()), "max_G": float(np.abs(Gp).max())}


def _bench_verification(arm: Any, reps: int, n: int) -> dict[str, Any]:
    times, res = _timed(lambda: verify_dynamics(arm, n), reps)
    return {"design": arm.name, "gravity_m_s2": arm.gravity, "states_per_s": _stats([n / t for t in times]), **res}


# --------------------------------------------------------------------------- 6. robustness


def _open_pool(cores: set[int] | None) -> tuple[Any, dict[str, Any]]:
    """Open the local Dask cluster of one worker per core the process may use, timed; return it and its figures.

    ``cores``: the CPUs the process may use (restored while the workers are spawned, so that they run on every
    core, then the process is pinned to one again), or None where the system has no affinity (then
    :func:`os.cpu_count` workers).
    """
    from .cluster import Engine

    many = len(cores) if cores else (os.cpu_count() or 1)
    if cores:
        os.sched_setaffinity(0, cores)
    try:
        start = time.perf_counter()
        engine = Engine(workers=many)
        engine.open()  # spawned after the affinity is restored: on every core; the workers import zrm_pin
        startup = time.perf_counter() - start
    finally:
        if cores:
            os.sched_setaffinity(0, {min(cores)})
    return engine, {"workers": many, "startup_s": startup, "engine": engine.describe()}


def _cpu_clock() -> tuple[float, float, float] | None:
    """Return (wall [s], CPU time of this process and its children [s], busy CPU time of the whole machine [s]),
    or None where psutil cannot tell."""
    try:
        import psutil  # type: ignore[import-untyped,unused-ignore]
    except ImportError:  # pragma: no cover - distributed brings it
        return None
    try:
        me = psutil.Process()
        own = 0.0
        for proc in (me, *me.children(recursive=True)):
            with contextlib.suppress(psutil.Error):
                t = proc.cpu_times()
                own += t.user + t.system
        m = psutil.cpu_times()
        busy = sum(m) - m.idle - getattr(m, "iowait", 0.0)
    except (psutil.Error, OSError):  # pragma: no cover - /proc unreadable
        return None
    return time.perf_counter(), own, float(busy)


def _load(before: tuple[float, float, float] | None, after: tuple[float, float, float] | None,
          items: int) -> dict[str, float] | None:
    """Return what the CPU clocks measured over a timed run of ``items`` items: its wall time [s], the CPU time
    of this run's processes [s] and per item [s], and the cores busy on average in this run's processes and in
    the machine's other programs."""
    if before is None or after is None:
        return None
    wall, own, busy = (a - b for a, b in zip(after, before, strict=True))
    if wall <= 0:
        return None
    return {"wall_s": wall, "cpu_s": own, "cpu_s_per_item": own / max(items, 1), "own_cores": own / wall,
            "other_cores": max(busy - own, 0.0) / wall}


def parallel_note(one: dict[str, float] | None, many: dict[str, float] | None, cores: int) -> str:
    """Return why an all-cores measurement was slower than the one-core one, from what was measured during both.

    Args:
        one, many: :func:`_load` of the one-core and the all-cores runs (None: not measured).
        cores: Worker processes of the all-cores run.

    Returns:
        One clause: the cores other programs kept busy during the all-cores run (out of ``cores``), and the CPU
        time per item the workers spent against the one-core run's; "" when nothing was measured.
    """
    if one is None or many is None:
        return ""
    parts = []
    if many["other_cores"] >= 0.25:
        parts.append(f"other programs kept {many['other_cores']:.1f} of the {cores} cores busy during it "
                     f"({one['other_cores']:.1f} during the one-core run)")
    per_item = many["cpu_s_per_item"] / one["cpu_s_per_item"] if one["cpu_s_per_item"] > 0 else math.nan
    if per_item >= 1.25:
        parts.append(f"its workers spent {per_item:.2f}x the one-core run's CPU time per item")
    idle = 1.0 - many["own_cores"] / cores
    if not parts:
        parts.append(f"with the machine otherwise idle ({many['other_cores']:.1f} cores busy elsewhere), its "
                     f"workers sat idle {100 * max(idle, 0.0):.0f} % of the time (Dask's scheduling and transfer)")
    return "; ".join(parts)


def _why_slower(load: dict[str, dict[str, float] | None], cores: int, speedup: float) -> str:
    """Return :func:`parallel_note` of a measurement whose all-cores figure is below its one-core one, else ""."""
    if speedup >= 1:
        return ""
    return (parallel_note(load["one_core"], load["all_cores"], cores)
            or "the load during it could not be measured (psutil could not read the CPU times)")


def _bench_robustness(arm: Any, case: Any, reps: int, quick: bool, engine: Any) -> dict[str, Any]:
    """Perturbed arms per second of :func:`~zrm_pin.robustness.robustness`, on one core and on the pool ``engine``
    (:func:`_open_pool`)."""
    from .cluster import Engine
    from .robustness import robustness

    n = ROBUSTNESS_ARMS[0 if quick else 1]
    reps = max(1, min(reps, 3))

    def run(eng: Engine) -> Any:
        return robustness(arm, case.trajectory, sigma_lc=ROBUSTNESS_SIGMA_LC, n=n, seed=0, engine=eng,
                          linear=False)

    c0 = _cpu_clock()
    one_times, one = _timed(lambda: run(Engine(workers=1)), reps, warmup=0)
    c1 = _cpu_clock()
    start = time.perf_counter()
    run(engine)  # untimed: the workers' first runs (their caches cold) are not the rate
    warm_up = time.perf_counter() - start
    c2 = _cpu_clock()
    many_times, res = _timed(lambda: run(engine), reps, warmup=0)
    c3 = _cpu_clock()
    one_rate, many_rate = _stats([n / t for t in one_times]), _stats([n / t for t in many_times])
    load = {"one_core": _load(c0, c1, n * reps), "all_cores": _load(c2, c3, n * reps)}
    speedup = many_rate["median"] / one_rate["median"]
    return {
        "motion": motion_name(case.name, arm),
        "sigma_lc_m": ROBUSTNESS_SIGMA_LC,
        "arms": n,
        "cores": engine.workers,
        "samples_per_s_one_core": one_rate,
        "samples_per_s_all_cores": many_rate,
        "speedup": speedup,
        "identical": bool(np.array_equal(one.peaks, res.peaks)),
        "p95_nm": res.percentiles["p95"],
        "linear_map_runs": "left out (33 more runs per analysis)",
        "warm_up_s": warm_up,
        "load": load,
        "slower_because": _why_slower(load, engine.workers, speedup),
    }


# --------------------------------------------------------------------------- 7. design sweep


def _bench_sweep(quick: bool, engine: Any = None) -> dict[str, Any]:
    """Designs per second of :func:`~zrm_pin.sweep.sweep` in this process on one core and on the pool ``engine``
    (:func:`_open_pool`; None: a pool of :func:`os.cpu_count` workers opened here, its start-up in ``startup_s``);
    the rates are the sweeps' own wall times (the base design's motor sizing left out)."""
    from .cluster import Engine
    from .sweep import parse_space, sweep

    n = SWEEP_DESIGNS[0 if quick else 1]
    space = parse_space(SWEEP_SPACE, name=SWEEP_SPACE_NAME)
    own: dict[str, Any] = {}
    if engine is None:
        engine, own = _open_pool(None)
    try:
        c0 = _cpu_clock()
        one = sweep(space, n, engine=Engine(workers=1))
        c1 = _cpu_clock()
        start = time.perf_counter()
        sweep(space, engine.workers, engine=engine)  # untimed: each worker's first designs (cold caches)
        warm_up = time.perf_counter() - start
        c2 = _cpu_clock()
        res = sweep(space, n, engine=engine)
        c3 = _cpu_clock()
    finally:
        if own:
            engine.close()
    one_rate, many_rate = n / one.wall_s, n / res.wall_s
    load = {"one_core": _load(c0, c1, n), "all_cores": _load(c2, c3, n)}
    speedup = many_rate / one_rate
    return {
        "space": space.name,
        "variables": list(space.variables),
        "designs": n,
        "cores": engine.workers,
        "designs_per_s_one_core": one_rate,
        "designs_per_s_all_cores": many_rate,
        "speedup": speedup,
        "identical": one.csv() == res.csv(),
        "feasible": int(one.feasible.sum()),
        "engine": res.engine,
        "warm_up_s": warm_up,
        "load": load,
        "slower_because": _why_slower(load, engine.workers, speedup),
        **({"startup_s": own["startup_s"]} if own else {}),
    }


if __name__ == "__main__":  # pragma: no cover - manual use: python -m zrm_pin.bench [--quick]
    print(format_table(run_benchmarks(quick="--quick" in sys.argv)))
