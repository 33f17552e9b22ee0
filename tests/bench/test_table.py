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
