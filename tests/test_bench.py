"""Tests of zrm_pin.bench: it runs, its figures are sane, and its baseline is the model it claims.

No timing thresholds: the figures depend on the machine. The fast paths are
checked against the straightforward computations they replace.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from zrm_pin import Arm, bench, timing
from zrm_pin.cases import POINT_A, POINT_B
from zrm_pin.model import analytic
from zrm_pin.planning.kinematics import forward_kinematics


@pytest.fixture(scope="module")
def results():
    before = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    out = bench.run_benchmarks(quick=True, repeats=1)
    if before is not None:
        assert os.sched_getaffinity(0) == before  # the pinning to one core is undone
    return out


@pytest.fixture(scope="module")
def arms():
    return {d: Arm.design(d) for d in ("exact", "table-i")}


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
    for k, v in results["machine"].items():
        assert v is not None, k


def test_format_table_lists_figures_goals_and_machine(results):
    """The printed table names every figure, its goal and status, and the machine."""
    text = bench.format_table(results)
    for word in ("simulation speed", "solve_ivp", "planning query", "workspace", "TOPPRA / quintic",
                 "torque-limit excess", "analytic vs Pinocchio", "goal", "status", "machine:"):
        assert word in text, word
    assert len(text.splitlines()) >= 10


def test_bench_rejects_zero_repeats():
    """Zero repeats is refused."""
    with pytest.raises(ValueError):
        bench.run_benchmarks(quick=True, repeats=0)




def test_solve_ivp_baseline_model_equals_the_appendix(arms):
    """The baseline's lean reduced model gives the appendix's H and V + G on random states."""
    rng = np.random.default_rng(5)
    for params in (arm.params for arm in arms.values()):
        hvg = bench._reduced_model(params)
        for q, qd in rng.uniform(-3, 3, (50, 2, 3)):
            H, vg = hvg(list(q), list(qd))
            np.testing.assert_allclose(H, analytic.mass_matrix(params, q), rtol=0, atol=1e-12)
            np.testing.assert_allclose(vg, analytic.coriolis(params, q, qd) + analytic.gravity(params, q),
                                       rtol=0, atol=1e-12)
            r = rng.normal(size=3)
            np.testing.assert_allclose(bench._solve3(H, list(r)), np.linalg.solve(H, r), rtol=1e-10, atol=1e-12)


def test_plan_query_reaches_both_points(arms):
    """The benchmark's planning query goes from A to B within the torque limits."""
    arm = arms["exact"]
    f = analytic.InverseDynamicsFunction(arm.params)
    traj = bench.plan_query(arm, POINT_A, POINT_B, (0.6, 0.2, 0.45), f)
    q0, q1 = traj.sample(np.array([0.0, traj.duration]))[0]
    np.testing.assert_allclose(forward_kinematics(arm, q0), POINT_A, atol=1e-12)
    np.testing.assert_allclose(forward_kinematics(arm, q1), POINT_B, atol=1e-12)
    assert traj.report.torque_excess <= timing.TORQUE_TOLERANCE
