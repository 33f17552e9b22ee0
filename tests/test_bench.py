"""Tests of zrm_pin.bench (it runs, its figures are sane) and of the fast paths it measures.

No timing thresholds: the figures depend on the machine. The fast paths are
checked against the straightforward computations they replace.
"""

from __future__ import annotations

import functools
import math
import os

import numpy as np
import pytest

from zrm_pin import analytic, bench, kinematics, planning, selfmotion, simulation, timing
from zrm_pin.cases import POINT_A, POINT_B, build_case, paper_robot
from zrm_pin.planning import LinePath


@pytest.fixture(scope="module")
def results():
    before = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    out = bench.run_benchmarks(quick=True, repeats=1)
    if before is not None:
        assert os.sched_getaffinity(0) == before  # the pinning to one core is undone
    return out


@pytest.fixture(scope="module")
def robots():
    return {d: paper_robot(d) for d in ("exact", "table-i")}


def test_quick_benchmark_has_every_figure_finite_and_positive(results):
    for key in bench.KEYS:
        assert key in results, key
        assert math.isfinite(results[key]), key
    for key in ("sim_realtime_factor", "sim_speedup_vs_solve_ivp", "plan_latency_ms", "workspace_samples_per_s",
                "toppra_over_quintic", "verify_states_per_s"):
        assert results[key] > 0, key
    assert results["toppra_max_torque_excess"] >= 0


def test_quick_benchmark_figures_are_sane(results):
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
    text = bench.format_table(results)
    for word in ("simulation speed", "solve_ivp", "planning query", "workspace", "TOPPRA / quintic",
                 "torque-limit excess", "analytic vs Pinocchio", "goal", "status", "machine:"):
        assert word in text, word
    assert len(text.splitlines()) >= 10


def test_bench_rejects_zero_repeats():
    with pytest.raises(ValueError):
        bench.run_benchmarks(quick=True, repeats=0)


# --------------------------------------------------------------------------- fast paths


def _textbook_simulation(robot, reference, dt, gains, cap, control, n):
    """The simulation loop as first written (per-call numpy, np.clip), for comparison."""
    loop = simulation._ClosedLoop(robot, simulation.BAUMGARTE)
    t = np.arange(n + 1) * dt
    q_ref, qd_ref, qdd_ref = (np.asarray(x, dtype=float) for x in reference.sample(np.minimum(t, reference.duration)))
    S = robot.S
    th, v = S @ q_ref[0], S @ qd_ref[0]
    m = loop.motor
    qs, taus, accs = [], [], []
    for k in range(n + 1):
        q, qd = th[m], v[m]
        if control:
            a_cmd = qdd_ref[k] + gains.Kd * (qd_ref[k] - qd) + gains.Kp * (q_ref[k] - q)
            wanted = robot.inverse_dynamics(q, qd, a_cmd)
        else:
            wanted = np.zeros(3)
        tau = wanted if cap is None else np.clip(wanted, -cap, cap)
        a0 = loop.acceleration(th, v, tau)
        qs.append(q)
        taus.append(tau)
        accs.append(a0[m])
        if k == n:
            break
        k2v = v + 0.5 * dt * a0
        k2a = loop.acceleration(th + 0.5 * dt * v, k2v, tau)
        k3v = v + 0.5 * dt * k2a
        k3a = loop.acceleration(th + 0.5 * dt * k2v, k3v, tau)
        k4v = v + dt * k3a
        k4a = loop.acceleration(th + dt * k3v, k4v, tau)
        th = th + dt / 6.0 * (v + 2 * k2v + 2 * k3v + k4v)
        v = v + dt / 6.0 * (a0 + 2 * k2a + 2 * k3a + k4a)
    return np.array(qs), np.array(taus), np.array(accs)


@pytest.mark.parametrize(("design", "cap", "control"), [("exact", None, True), ("table-i", (0.3, 0.1, 0.2), True),
                                                        ("table-i", None, False)])
def test_fast_simulation_loop_equals_the_textbook_loop(robots, design, cap, control):
    """simulate() (the compiled loop) equals a loop written here from Robot.inverse_dynamics and one-call steps."""
    robot, params = robots[design]
    ref = build_case("joint", robot, params).trajectory
    T = 0.3
    res = simulation.simulate(robot, ref, t_end=T, tau_max=cap, control=control)
    n = len(res.t) - 1
    q, tau, qdd = _textbook_simulation(robot, ref, 1e-3, simulation.Gains(), None if cap is None else np.array(cap),
                                       control, n)
    np.testing.assert_allclose(res.q, q, rtol=0, atol=1e-13)
    np.testing.assert_allclose(res.tau, tau, rtol=0, atol=1e-11)
    np.testing.assert_allclose(res.qdd, qdd, rtol=0, atol=1e-9)  # Baumgarte gains amplify 1-ulp state differences


@pytest.mark.parametrize("design", ["exact", "table-i"])
def test_observation_pass_equals_the_robot_methods(robots, design):
    """The simulation's vectorized closure gaps and tip equal Robot.closure_gaps and tree_end_effector per state."""
    robot, _ = robots[design]
    rng = np.random.default_rng(3)
    n = 200
    th = rng.uniform(-3, 3, (n, 3)) @ robot.S.T + 1e-6 * rng.standard_normal((n, 9))  # slightly open closures
    gaps, tip = simulation._closures_and_tip(robot, th)
    for k in range(n):
        assert gaps[k] == pytest.approx(robot.closure_gaps(th[k]).max(), abs=1e-15)
        np.testing.assert_allclose(tip[k], robot.tree_end_effector(th[k]), rtol=0, atol=1e-15)


def test_batch_inverse_dynamics_equals_the_per_state_call(robots):
    rng = np.random.default_rng(4)
    for _, params in robots.values():
        f = analytic.InverseDynamicsFunction(params)
        q, qd, qdd = rng.uniform(-3, 3, (3, 100, 3))
        per_state = np.array([f(a, b, c) for a, b, c in zip(q, qd, qdd, strict=True)])
        np.testing.assert_allclose(f.batch(q, qd, qdd), per_state, rtol=0, atol=1e-13)


def test_solve_ivp_baseline_model_equals_the_appendix(robots):
    """The baseline's lean reduced model gives the appendix's H and V + G on random states."""
    rng = np.random.default_rng(5)
    for _, params in robots.values():
        hvg = bench._reduced_model(params)
        for q, qd in rng.uniform(-3, 3, (50, 2, 3)):
            H, vg = hvg(list(q), list(qd))
            np.testing.assert_allclose(H, analytic.mass_matrix(params, q), rtol=0, atol=1e-12)
            np.testing.assert_allclose(vg, analytic.coriolis(params, q, qd) + analytic.gravity(params, q),
                                       rtol=0, atol=1e-12)
            r = rng.normal(size=3)
            np.testing.assert_allclose(bench._solve3(H, list(r)), np.linalg.solve(H, r), rtol=1e-10, atol=1e-12)


def test_time_optimal_with_batch_dynamics_equals_per_call_dynamics(robots):
    _, params = robots["table-i"]
    line = LinePath(*planning.endpoints(params, POINT_A, POINT_B, 2.4))
    per_call = functools.partial(analytic.inverse_dynamics, params)
    batched = analytic.InverseDynamicsFunction(params)
    tau = timing.peak_torques(timing.quintic(line, 1.5), per_call)
    np.testing.assert_allclose(timing.peak_torques(timing.quintic(line, 1.5), batched), tau, rtol=1e-13)
    a = timing.time_optimal(line, tau, per_call, grid_points=51)
    b = timing.time_optimal(line, tau, batched, grid_points=51)
    assert b.duration == pytest.approx(a.duration, rel=1e-12)
    assert b.info["torque_excess"] <= timing.TORQUE_TOLERANCE
    qa = timing.matched_quintic(line, tau, per_call)
    qb = timing.matched_quintic(line, tau, batched)
    assert qb.duration == pytest.approx(qa.duration, rel=1e-12)


def test_time_optimal_rejects_a_batch_of_the_wrong_shape(robots):
    _, params = robots["exact"]
    line = LinePath(*planning.endpoints(params, POINT_A, POINT_B, 2.4))

    class Bad(analytic.InverseDynamicsFunction):
        def batch(self, q, qd, qdd):
            return super().batch(q, qd, qdd)[:, :2]

    with pytest.raises(timing.TimingError, match="batch"):
        timing.time_optimal(line, 1.0, Bad(params))


def test_self_motion_cache_hands_out_copies(robots):
    _, params = robots["exact"]
    first = selfmotion.self_motion(params, POINT_A)
    first[0].q[:] = 0.0
    first.clear()
    again = selfmotion.self_motion(params, POINT_A)
    selfmotion._self_motion_cached.cache_clear()
    fresh = selfmotion.self_motion(params, POINT_A)
    assert len(again) == len(fresh)
    for x, y in zip(again, fresh, strict=True):
        np.testing.assert_array_equal(x.q, y.q)
        assert x.b_range == y.b_range


def test_plan_query_reaches_both_points(robots):
    robot, params = robots["exact"]
    f = analytic.InverseDynamicsFunction(params)
    traj = bench.plan_query(params, POINT_A, POINT_B, (0.6, 0.2, 0.45), f)
    q0, q1 = traj.sample(np.array([0.0, traj.duration]))[0]
    np.testing.assert_allclose(kinematics.forward_kinematics(params, q0), POINT_A, atol=1e-12)
    np.testing.assert_allclose(kinematics.forward_kinematics(params, q1), POINT_B, atol=1e-12)
    assert traj.info["torque_excess"] <= timing.TORQUE_TOLERANCE


def test_fast_angle_band_test_equals_the_modulo_form():
    rng = np.random.default_rng(6)
    t = np.concatenate([rng.uniform(0, 2 * np.pi, 10000), [0.0, np.pi, np.nextafter(np.pi, 0), 0.1, 3.0]])
    for m in (0.0, 0.1, 0.5):
        np.testing.assert_array_equal(planning._dist_at_least(t, m), planning._dist(t) >= m)
    wide = np.array([-1.0, 7.0, 12.0])
    np.testing.assert_array_equal(planning._dist_at_least(wide, 0.1), planning._dist(wide) >= 0.1)
