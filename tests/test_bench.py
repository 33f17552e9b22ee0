"""Tests of zrm_pin.bench: it runs, its figures are sane, and its baseline is the model it claims.

No timing thresholds: the figures depend on the machine. The fast paths are
checked against the straightforward computations they replace.
"""

from __future__ import annotations

import math
import os
import re

import numpy as np
import pytest

from zrm_pin import Arm, bench, timing
from zrm_pin.bench import simulation as _bench_ivp
from zrm_pin.bench._measure import _cpu_clock, _load
from zrm_pin.cases import POINT_A, POINT_B, build_case
from zrm_pin.model import analytic
from zrm_pin.planning.kinematics import forward_kinematics
from zrm_pin.simulation import closed_loop_acceleration, simulate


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


@pytest.fixture(scope="module")
def bench_motion(arms):
    """The simulation benchmark's motion, built here: case 1 on Table I as printed, gravity on."""
    return build_case("cartesian", arms["table-i"])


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
        hvg = _bench_ivp.reduced_model(params)
        for q, qd in rng.uniform(-3, 3, (50, 2, 3)):
            H, vg = hvg(list(q), list(qd))
            np.testing.assert_allclose(H, analytic.mass_matrix(params, q), rtol=0, atol=1e-12)
            np.testing.assert_allclose(vg, analytic.coriolis(params, q, qd) + analytic.gravity(params, q),
                                       rtol=0, atol=1e-12)
            r = rng.normal(size=3)
            np.testing.assert_allclose(_bench_ivp.solve3(H, list(r)), np.linalg.solve(H, r), rtol=1e-10, atol=1e-12)


def test_simulation_bench_names_its_motion_and_runs_case_1_on_table_i_with_gravity(results, arms, bench_motion):
    """The JSON names the motion, and its peak base moment is the one Pinocchio gives along case 1 on Table I."""
    sim = results["details"]["simulation"]
    for word in ("cartesian", "Table I as printed", "gravity on"):
        assert word in sim["motion"], word
    arm = arms["table-i"]
    assert (sim["case"], sim["design"], sim["gravity_m_s2"]) == ("cartesian", arm.name, arm.gravity)
    ref = bench_motion.trajectory
    assert sim["sim_time_s"] == ref.duration
    # the reference's own base moment, from Pinocchio's RNEA on the tree (the loop tracks it from the start)
    q, qd, qdd = ref.sample(np.linspace(0.0, ref.duration, 1501))
    peak = float(np.abs(arm.robot.base_wrench(q, qd, qdd)[:, 5]).max())
    assert sim["peak_base_moment_nm"] == pytest.approx(peak, rel=1e-2)


def test_bench_motion_has_couplings_centripetal_and_gravity_terms_as_pinocchio_gives_them(results, arms,
                                                                                           bench_motion):
    """The sizes of H's couplings, V and G the JSON reports along the motion are Pinocchio's, and not zero."""
    m = results["details"]["simulation"]["reduced_model_along_motion"]
    robot = arms["table-i"].robot
    ref = bench_motion.trajectory
    dt = results["details"]["simulation"]["dt_s"]
    t = np.minimum(np.arange(results["details"]["simulation"]["steps"] + 1) * dt, ref.duration)
    off = v = g = 0.0
    zero = np.zeros(3)
    for q, qd in zip(*ref.sample(t)[:2], strict=True):
        H = robot.mass_matrix(q)
        G = robot.gravity(q)
        off = max(off, float(np.abs(H[[0, 0, 1], [1, 2, 2]]).max()))
        g = max(g, float(np.abs(G).max()))
        v = max(v, float(np.abs(robot.inverse_dynamics(q, qd, zero) - G).max()))
    assert min(off, v, g) > 0.0
    assert (m["max_offdiag_H"], m["max_V"], m["max_G"]) == pytest.approx((off, v, g), rel=1e-8)


def test_baseline_accelerations_equal_pinocchio_constraint_dynamics_on_the_bench_motion(arms, bench_motion):
    """The baseline's qdd = H^-1 (tau - V - G) equals Pinocchio's closed-loop dynamics near the bench motion.

    V and G matter there: leaving them (and H's couplings) out moves the accelerations by far more than the
    two models differ.
    """
    arm = arms["table-i"]
    qdd_of = _bench_ivp.forward_dynamics(arm.params)
    h = analytic.mass_matrix_diagonal(arm.params)
    ref = bench_motion.trajectory
    q_ref, qd_ref, _ = ref.sample(np.linspace(0.0, ref.duration, 301))
    rng = np.random.default_rng(11)
    worst = effect = 0.0
    for k in rng.integers(0, len(q_ref), 40):
        q = q_ref[k] + rng.uniform(-0.05, 0.05, 3)
        qd = qd_ref[k] + rng.uniform(-2.0, 2.0, 3)
        tau = rng.uniform(-1.0, 1.0, 3)
        a = np.array(qdd_of(q.tolist(), qd.tolist(), tau.tolist()))
        worst = max(worst, float(np.abs(a - closed_loop_acceleration(arm.robot, q, qd, tau)).max()))
        effect = max(effect, float(np.abs(a - tau / h).max()))
    assert worst < 1e-10
    assert effect > 1e4 * worst


def test_ladder_choice_meets_the_matched_accuracy_it_claims(results, arms, bench_motion):
    """RK45 at the chosen rtol is, by fresh references the bench did not use, at least as accurate as ours.

    The ladder is consistent too: the chosen rung is the first whose error is at most ours.
    """
    sim = results["details"]["simulation"]
    ladder = sim["solve_ivp_ladder"]
    errs = [err for _, err in ladder]
    assert ladder[-1][0] == sim["solve_ivp_rtol"] and errs[-1] == sim["solve_ivp_error_rad"]
    assert all(err > sim["error_rad"] for err in errs[:-1])
    assert sim["solve_ivp_accuracy_matched"] == (errs[-1] <= sim["error_rad"])
    assert sim["solve_ivp_accuracy_matched"]
    assert sim["solve_ivp_ladder_exercised"] == (len(ladder) > 1)
    assert sim["solve_ivp_steps_per_period"] >= 1.0
    # fresh: a DOP853 reference at another tolerance, and the tree on twice the bench's sub-steps
    arm, ref, dt = arms["table-i"], bench_motion.trajectory, sim["dt_s"]
    samples = ref.sample(np.minimum(np.arange(sim["steps"] + 1) * dt, ref.duration))
    q_rk45 = _bench_ivp.ivp_run(arm.params, samples, dt, "RK45", sim["solve_ivp_rtol"]).q
    q_dop = _bench_ivp.ivp_run(arm.params, samples, dt, "DOP853", 1e-11).q
    q_ours = simulate(arm.robot, ref, dt=dt, backend="compiled").q
    q_tree = simulate(arm.robot, ref, dt=dt, backend="python", substeps=2 * sim["reference_substeps"]).q
    assert float(np.abs(q_rk45 - q_dop).max()) <= max(float(np.abs(q_ours - q_tree).max()), sim["error_rad"])
    # both fine solutions are of one motion: the baseline simulates what we simulate
    assert float(np.abs(q_dop - q_tree).max()) < 1e-10


def test_time_optimality_bench_covers_a_path_where_the_dense_check_can_differ_from_the_grid(results):
    """The line is a double integrator (TOPPRA at its floor, exact on its grid); case 1's path is not."""
    d = results["details"]
    line, curved = d["time_optimality"], d["time_optimality_cartesian"]
    assert "reactionless" in line["motion"] and "Table I made exact" in line["motion"]
    assert "cartesian" in curved["motion"] and "Table I as printed" in curved["motion"]
    assert line["ratio"] == pytest.approx(timing.QUINTIC_FLOOR, abs=1e-3)
    assert curved["max_torque_excess"] > 1e3 * line["max_torque_excess"]
    assert results["toppra_max_torque_excess"] == max(line["max_torque_excess"], curved["max_torque_excess"])


def test_verification_bench_compares_non_zero_couplings_and_gravity(results, arms):
    """The dynamics check runs on Table I as printed, whose V and G are not zero, and bounds G by g |k|."""
    ver = results["details"]["verification"]
    arm = arms["table-i"]
    assert ver["design"] == arm.name
    assert ver["max_dH"] < 1e-8 * ver["max_offdiag_H"]
    assert ver["max_dV"] < 1e-8 * ver["max_V"]
    assert ver["max_dG"] < 1e-8 * ver["max_G"]
    k = arm.gravity * np.abs(analytic.gravity_coefficients(arm.params)).max()
    assert 0.5 * k < ver["max_G"] <= k * (1 + 1e-12)


def test_plan_query_reaches_both_points(arms):
    """The benchmark's planning query goes from A to B within the torque limits."""
    arm = arms["exact"]
    f = analytic.InverseDynamicsFunction(arm.params)
    traj = bench.plan_query(arm, POINT_A, POINT_B, (0.6, 0.2, 0.45), f)
    q0, q1 = traj.sample(np.array([0.0, traj.duration]))[0]
    np.testing.assert_allclose(forward_kinematics(arm, q0), POINT_A, atol=1e-12)
    np.testing.assert_allclose(forward_kinematics(arm, q1), POINT_B, atol=1e-12)
    assert traj.report.torque_excess <= timing.TORQUE_TOLERANCE


def test_robustness_bench_measures_one_core_and_all_cores_with_the_same_peaks(results):
    """The robustness figures are positive rates on one core and on every core the process may use, side by
    side, and both measurements simulated the same arms to the same peaks."""
    rob = results["details"]["robustness"]
    assert results["robustness_samples_per_s"] == rob["samples_per_s_one_core"]["median"] > 0
    assert results["robustness_samples_per_s_all_cores"] == rob["samples_per_s_all_cores"]["median"] > 0
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    assert rob["cores"] == cores
    assert rob["identical"]
    assert rob["arms"] == bench.ROBUSTNESS_ARMS[0]  # a quick run
    assert rob["speedup"] == pytest.approx(rob["samples_per_s_all_cores"]["median"]
                                           / rob["samples_per_s_one_core"]["median"])
    text = bench.format_table(results)
    assert "robustness, perturbed arms" in text and f"all {cores} cores" in text


def test_rns_bench_names_its_motion_and_its_timing_keeps_the_momentum_still(results):
    """The RNS planning query is timed on a named motion of an arm that is not decoupled, and the path it times
    is reaction-free: k(q)^T dq/ds = 0 along it (an independent check of what the benchmark measures)."""
    import numpy as np

    from zrm_pin import Arm
    from zrm_pin.cases import PAPER_B, POINT_A, POINT_B
    from zrm_pin.planning.reach import endpoints
    from zrm_pin.planning.rns import rns_cartesian_line

    rns = results["details"]["rns_planning"]
    assert "reaction null space" in rns["motion"] and "Table I as printed" in rns["motion"]
    assert results["rns_plan_latency_ms"] == rns["latency_ms"]["median"] > 0
    arm = Arm.table_i().without_gravity()
    path = rns_cartesian_line(arm, endpoints(arm, POINT_A, POINT_B, PAPER_B).q_start, POINT_B)
    s = np.linspace(0.0, 1.0, 41)
    rates = path.deriv(s)
    assert max(abs(float(arm.robot.momentum_row(q) @ dq)) for q, dq in zip(path(s), rates, strict=True)) < 1e-9


def test_the_sweep_bench_space_is_the_example_space_file():
    """The benchmark sweeps the space of examples/space.toml: the same Space, apart from its name."""
    from dataclasses import replace

    from zrm_pin.sweep import load_space, parse_space

    from .test_examples import EXAMPLES

    example = load_space(EXAMPLES / "space.toml")
    assert replace(parse_space(bench.SWEEP_SPACE), name="x") == replace(example, name="x")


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


def test_parallel_note_names_what_was_measured():
    """The note names the cores other programs kept busy when they did, the workers' extra CPU time per item when
    it was larger, and otherwise the workers' idle share; nothing measured gives no note."""
    one = {"wall_s": 2.0, "cpu_s": 2.0, "cpu_s_per_item": 0.25, "own_cores": 1.0, "other_cores": 0.1}
    busy = {"wall_s": 3.0, "cpu_s": 3.0, "cpu_s_per_item": 0.25, "own_cores": 1.0, "other_cores": 1.5}
    note = bench.parallel_note(one, busy, 2)
    assert note == "other programs kept 1.5 of the 2 cores busy during it (0.1 during the one-core run)"
    costly = dict(busy, other_cores=0.0, cpu_s_per_item=0.5)
    assert bench.parallel_note(one, costly, 2) == "its workers spent 2.00x the one-core run's CPU time per item"
    idle = dict(busy, other_cores=0.0, own_cores=0.5)
    assert "workers sat idle 75 % of the time" in bench.parallel_note(one, idle, 2)
    assert bench.parallel_note(None, busy, 2) == ""


def test_the_cpu_clock_counts_this_process_as_the_os_does():
    """Over a busy loop, the CPU time the bench's clock gives this process tree is at least this process's own
    (time.process_time), and the machine's busy time is at least both."""
    import time

    c0, p0 = _cpu_clock(), time.process_time()
    x = 0.0
    while time.process_time() - p0 < 0.3:
        x += math.sqrt(x + 1.0)
    c1, p1 = _cpu_clock(), time.process_time()
    load = _load(c0, c1, 1)
    assert load is not None
    assert load["cpu_s"] >= (p1 - p0) - 0.05  # the kernel's CPU clocks tick every 10 ms
    assert (load["other_cores"] + load["own_cores"]) * load["wall_s"] >= load["cpu_s"] - 0.05


def test_the_quick_option_says_what_it_does_from_the_sizes_it_uses(results, capsys):
    """`zrm bench --help` describes --quick by the sizes the run uses (no time is promised), and a quick run uses
    the quick sizes."""
    from zrm_pin.cli import main

    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert " ".join(bench.quick_text().split()) in help_text
    for what, (quick, full) in bench.SIZES.items():
        assert f"{quick} {what} instead of {full}" in bench.quick_text() or what == "repeats"
    assert not re.search(r"\d+ ?s\b|seconds|minute", bench.quick_text())
    d, quick = results["details"], {what: sizes[0] for what, sizes in bench.SIZES.items()}
    assert d["robustness"]["arms"] == quick["perturbed arms"] and d["sweep"]["designs"] == quick["sweep designs"]
    assert d["verification"]["states"] == quick["random states"]
    assert d["simulation"]["reference_substeps"] == quick["accuracy reference sub-steps"]
    assert d["planning"]["queries"] <= quick["planning queries"]
