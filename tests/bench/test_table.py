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
