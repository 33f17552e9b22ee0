"""Tests of zrm_pin.bench.simulation: the benchmark's motion, and its solve_ivp baseline is the model it
claims at the accuracy it claims.

The fast paths are checked against the straightforward computations they replace.
"""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import crosscheck
from zrm_pin.bench.simulation import (
    MUJOCO_FINE,
    MujocoExport,
    forward_dynamics,
    ivp_run,
    loop_call,
    mujoco_run,
    reduced_model,
    solve3,
)
from zrm_pin.model import analytic
from zrm_pin.simulation import ClosedLoop, closed_loop_acceleration, simulate


@pytest.fixture(scope="module")
def bench_run(arms, bench_motion):
    """The bench's compiled run of its motion, and the MuJoCo export with its base sensors."""
    arm = arms["table-i"]
    return simulate(arm.robot, bench_motion.trajectory, dt=1e-3, backend="compiled"), MujocoExport(arm)


def test_solve_ivp_baseline_model_equals_the_appendix(arms):
    """The baseline's lean reduced model gives the appendix's H and V + G on random states."""
    rng = np.random.default_rng(5)
    for params in (arm.params for arm in arms.values()):
        hvg = reduced_model(params)
        for q, qd in rng.uniform(-3, 3, (50, 2, 3)):
            H, vg = hvg(list(q), list(qd))
            np.testing.assert_allclose(H, analytic.mass_matrix(params, q), rtol=0, atol=1e-12)
            np.testing.assert_allclose(vg, analytic.coriolis(params, q, qd) + analytic.gravity(params, q),
                                       rtol=0, atol=1e-12)
            r = rng.normal(size=3)
            np.testing.assert_allclose(solve3(H, list(r)), np.linalg.solve(H, r), rtol=1e-10, atol=1e-12)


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
    qdd_of = forward_dynamics(arm.params)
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
    q_rk45 = ivp_run(arm.params, samples, dt, "RK45", sim["solve_ivp_rtol"]).q
    q_dop = ivp_run(arm.params, samples, dt, "DOP853", 1e-11).q
    q_ours = simulate(arm.robot, ref, dt=dt, backend="compiled").q
    q_tree = simulate(arm.robot, ref, dt=dt, backend="python", substeps=2 * sim["reference_substeps"]).q
    assert float(np.abs(q_rk45 - q_dop).max()) <= max(float(np.abs(q_ours - q_tree).max()), sim["error_rad"])
    # both fine solutions are of one motion: the baseline simulates what we simulate
    assert float(np.abs(q_dop - q_tree).max()) < 1e-10


def test_mujoco_bench_replay_records_the_crosschecks_angles_and_base_moment(arms, bench_run):
    """MuJoCo's compiled replay with base sensors gives the motor angles and base moment of the crosscheck's replay.

    The crosscheck steps the export in Python and reads the moment from ``cfrc_int``; the bench rolls it out in
    MuJoCo's compiled loop and reads force and torque sensors on the base: the same run, and the same moment
    zrm_pin records.
    """
    res, mj = bench_run
    run = mujoco_run(mj, res.q[0], res.qd[0], res.tau, 1e-3)
    rep = crosscheck.replay(arms["table-i"], "cartesian", res)
    peak = float(np.abs(rep.mujoco_moment).max())
    assert peak > 0.1
    assert run.q.shape == (len(res.t), 3) and run.wrench.shape == (len(res.t), 6)
    np.testing.assert_allclose(run.q, rep.mujoco_q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.wrench[:, 5], rep.mujoco_moment, rtol=0, atol=1e-12 * peak)
    # and zrm_pin's own wrench along its run: the moment to MuJoCo's soft closures, the weight's force
    np.testing.assert_allclose(run.wrench[:, 5], res.wrench[:, 5], rtol=0, atol=1e-6 * peak)
    np.testing.assert_allclose(run.wrench[:, :2], res.wrench[:, :2], rtol=1e-4, atol=1e-6)


def test_mujoco_fine_reference_converges_and_is_closer_than_the_bench_step(bench_run):
    """MuJoCo's fine run (0.1 ms steps) is a reference: closer to a twice finer run than the 1 ms run is to it."""
    res, mj = bench_run
    coarse, fine, finer = (mujoco_run(mj, res.q[0], res.qd[0], res.tau, 1e-3, n) for n in (1, MUJOCO_FINE,
                                                                                           2 * MUJOCO_FINE))
    err_coarse = float(np.abs(coarse.q - fine.q).max())
    assert float(np.abs(fine.q - finer.q).max()) < err_coarse
    with pytest.raises(ValueError, match="step"):
        mujoco_run(mj, res.q[0], res.qd[0], res.tau, 2e-3)


def test_mujoco_figures_are_those_of_fresh_runs(results, bench_run, arms, bench_motion):
    """The JSON's MuJoCo accuracies are those fresh runs give, its speed-up one of the measured ratios' median,
    and the loop timed against MuJoCo's is the one simulate() runs (the same angles to the bit)."""
    res, mj = bench_run
    sim = results["details"]["simulation"]
    m = sim["mujoco"]
    assert results["sim_speedup_vs_mujoco"] == sim["speedup_vs_mujoco"] == m["speedup"] > 0.0
    assert m["speedup_spread"]["min"] <= m["speedup"] <= m["speedup_spread"]["max"]
    assert m["speedup_whole_simulate"] > 0.0 and m["steps"] == len(res.t) == sim["steps"] + 1
    coarse = mujoco_run(mj, res.q[0], res.qd[0], res.tau, 1e-3)
    fine = mujoco_run(mj, res.q[0], res.qd[0], res.tau, 1e-3, m["fine_steps_per_period"])
    assert m["error_rad"] == float(np.abs(coarse.q - fine.q).max())
    assert m["moment_error_nm"] == float(np.abs(coarse.wrench[:, 5] - fine.wrench[:, 5]).max())
    ours_fine = simulate(arms["table-i"].robot, bench_motion.trajectory, dt=1e-3, backend="python",
                         substeps=sim["reference_substeps"])
    assert m["fine_solutions_agree_rad"] == float(np.abs(fine.q - ours_fine.q).max())
    assert sim["moment_error_nm"] == float(np.abs(res.wrench[:, 5] - ours_fine.wrench[:, 5]).max())
    robot = arms["table-i"].robot
    run = loop_call(robot, bench_motion.trajectory, res.t, 1e-3)()
    np.testing.assert_array_equal(run.thetas[:, ClosedLoop(robot).motor], res.q)
    np.testing.assert_array_equal(run.tau, res.tau)
    np.testing.assert_array_equal(run.wrench, res.wrench)


def test_bench_counts_the_proximal_passes_of_a_fresh_run(results, arms, bench_run, bench_motion):
    """The JSON's proximal passes per solve are a fresh compiled run's, every solve counted once (four per period
    but the last's), each stopped no later than Pinocchio's own loop, whose iterations are counted at every
    sampled state; MuJoCo's step is given for both integrators with and without the base sensors."""
    res, _ = bench_run
    sim = results["details"]["simulation"]
    run = loop_call(arms["table-i"].robot, bench_motion.trajectory, res.t, sim["dt_s"])()
    passes, iterations = sim["proximal_passes_per_solve"], sim["pinocchio_iterations_per_solve"]
    assert passes == {str(p): int(c) for p, c in enumerate(run.proximal_passes) if c}
    assert sum(passes.values()) == 4 * sim["steps"] + 1 and sum(iterations.values()) == sim["steps"] + 1
    assert min(map(int, passes)) >= 2 and max(map(int, passes)) <= max(map(int, iterations))
    variants = sim["mujoco"]["step_us_by_variant"]
    assert set(variants) == {"rk4_sensors", "rk4_no_sensors", "euler_sensors", "euler_no_sensors"}
    assert all(v > 0.0 for v in variants.values())
