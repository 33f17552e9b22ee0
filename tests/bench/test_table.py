"""Tests of zrm_pin.bench.table: the printed table names every figure, its goal and the machine."""

from __future__ import annotations

from zrm_pin import bench


def test_format_table_lists_figures_goals_and_machine(results):
    """The printed table names every figure, its goal and status, and the machine."""
    text = bench.format_table(results)
    for word in ("simulation speed", "solve_ivp", "planning query", "workspace", "TOPPRA / quintic",
                 "torque-limit excess", "analytic vs Pinocchio", "goal", "status", "machine:"):
        assert word in text, word
    assert len(text.splitlines()) >= 10


def test_mujoco_row_and_footnote_print_the_figures_measured(results):
    """The table's MuJoCo row prints the measured speed-up with its goal, and its footnote both accuracies."""
    text = bench.format_table(results)
    sim = results["details"]["simulation"]
    row = next(line for line in text.splitlines() if "vs MuJoCo" in line)
    assert f"{results['sim_speedup_vs_mujoco']:.2f}" in row and ">= 3x MuJoCo" in row
    note = next(line for line in text.splitlines() if line.strip().startswith("against a fine run"))
    for value in (sim["error_rad"], sim["mujoco"]["error_rad"]):
        assert f"{value:.1e} rad" in note


def test_the_sweep_lines_state_their_goals_and_whether_the_run_met_them(results):
    """The sweep's all-cores line states the designs-per-second goal and the speed-up goal, each met exactly when
    the run's figure reaches it, and the one-core line how many areas were converged."""
    from zrm_pin.bench.table import GOALS, SWEEP_SPEEDUP_GOAL

    text = bench.format_table(results)
    swp = results["details"]["sweep"]
    line = next(x for x in text.splitlines() if x.startswith("  the same on all") and "designs/s" in x)
    speed_met = swp["speedup"] >= SWEEP_SPEEDUP_GOAL
    assert f"(goal >= {SWEEP_SPEEDUP_GOAL:g}x: {'met' if speed_met else 'not met'})" in line
    op, goal, words = GOALS["sweep_designs_per_s_all_cores"]
    rate_met = results["sweep_designs_per_s_all_cores"] >= goal
    status = line.rstrip().rsplit("  ", 1)[-1].strip()  # the last column
    assert op == ">=" and words in line and status == ("met" if rate_met else "not met")
    assert f"areas converged for {swp['areas']['converged']}" in text
