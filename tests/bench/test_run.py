"""Tests of zrm_pin.bench.run: a quick run has every figure, sane, shares one cluster and reports its
wall time.

No timing thresholds: the figures depend on the machine.
"""

from __future__ import annotations

import math
import os

import pytest

from zrm_pin import bench, timing


def test_quick_benchmark_has_every_figure_finite_and_positive(results):
    """Every figure of a quick run is there and finite, and every rate or ratio positive."""
    for key in bench.KEYS:
        assert key in results, key
        assert math.isfinite(results[key]), key
    for key in ("sim_realtime_factor", "sim_speedup_vs_solve_ivp", "plan_latency_ms", "workspace_samples_per_s",
                "toppra_over_quintic", "verify_states_per_s"):
        assert results[key] > 0, key
    assert results["toppra_max_torque_excess"] >= 0


def test_quick_benchmark_figures_are_sane(results):
    """A quick run's figures keep their bounds: the TOPPRA floor and limits, matched accuracy, the dynamics check."""
    assert results["toppra_over_quintic"] >= timing.QUINTIC_FLOOR - 1e-3
    assert results["toppra_over_quintic"] <= 1.0
    assert results["toppra_max_torque_excess"] <= timing.TORQUE_TOLERANCE
    d = results["details"]
    assert d["planning"]["max_torque_excess"] <= timing.TORQUE_TOLERANCE
    assert d["planning"]["duration_vs_default_grid"]["max_rel"] < 1e-3
    assert d["workspace"]["admissible"] > 0
    sim = d["simulation"]
    assert sim["solve_ivp_accuracy_matched"]
    assert sim["error_rad"] < 1e-9  # RK4 at 1 kHz against sub-stepped RK4 on the same closed loop
    ver = d["verification"]
    assert max(ver["max_dH"], ver["max_dV"], ver["max_dG"]) < 1e-10
    assert d["time_optimality_cartesian"]["max_torque_excess"] <= timing.TORQUE_TOLERANCE
    assert d["time_optimality_cartesian"]["ratio"] <= 1.0
    for k, v in results["machine"].items():
        assert v is not None, k


def test_bench_rejects_zero_repeats():
    """Zero repeats is refused."""
    with pytest.raises(ValueError):
        bench.run_benchmarks(quick=True, repeats=0)


def test_the_parallel_figures_share_one_cluster_whose_start_up_is_apart_and_say_why_when_slower(results):
    """Robustness and sweep ran on one cluster of a worker per core, started once (its start-up printed apart);
    each side carries its measured load, and a note says why exactly when the all-cores figure is the slower."""
    d = results["details"]
    cluster = d["cluster"]
    assert cluster["startup_s"] > 0 and d["robustness"]["startup_s"] == d["sweep"]["startup_s"] == cluster["startup_s"]
    assert d["robustness"]["cores"] == d["sweep"]["cores"] == cluster["workers"]
    text = bench.format_table(results)
    assert f"started once in {cluster['startup_s']:.2f} s" in text
    for key in ("robustness", "sweep"):
        assert d[key]["warm_up_s"] > 0 and f"{key} {d[key]['warm_up_s']:.2f} s" in text
    for key, figures in (("robustness", d["robustness"]), ("sweep", d["sweep"])):
        for side in ("one_core", "all_cores"):
            load = figures["load"][side]
            assert load["wall_s"] > 0 and load["cpu_s"] > 0 and load["other_cores"] >= 0, (key, side)
            assert load["own_cores"] == pytest.approx(load["cpu_s"] / load["wall_s"])
        slower = figures["speedup"] < 1
        assert bool(figures["slower_because"]) is slower, key
        if slower:
            assert f"slower than one core: {figures['slower_because']}" in text
    assert text.count("slower than one core:") == sum(d[k]["speedup"] < 1 for k in ("robustness", "sweep"))


def test_the_run_reports_its_own_wall_time_per_benchmark(results):
    """The run's wall time is the sum of its benchmarks' laps, and the table's last line prints it with the cores
    other programs kept busy meanwhile."""
    wall = results["details"]["wall_s"]
    laps = {k: v for k, v in wall.items() if k != "total"}
    assert {"simulation", "cluster start-up", "sweep"} <= set(laps) and min(laps.values()) > 0
    assert wall["total"] == pytest.approx(sum(laps.values()))
    last = bench.format_table(results).splitlines()[-1]
    assert last.startswith(f"this run: {wall['total']:.1f} s (set-up ")
    load = results["details"]["load"]
    assert last.endswith(f"kept {load['other_cores']:.1f} of the {os.cpu_count()} cores busy on average")
