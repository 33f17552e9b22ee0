"""Tests of zrm_pin.bench.planning: the planning query, the time optimality paths, the RNS query."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm, bench, timing
from zrm_pin.cases import POINT_A, POINT_B
from zrm_pin.model import analytic
from zrm_pin.planning.kinematics import forward_kinematics


def test_plan_query_reaches_both_points(arms):
    """The benchmark's planning query goes from A to B within the torque limits."""
    arm = arms["exact"]
    f = analytic.InverseDynamicsFunction(arm.params)
    traj = bench.plan_query(arm, POINT_A, POINT_B, (0.6, 0.2, 0.45), f)
    q0, q1 = traj.sample(np.array([0.0, traj.duration]))[0]
    np.testing.assert_allclose(forward_kinematics(arm, q0), POINT_A, atol=1e-12)
    np.testing.assert_allclose(forward_kinematics(arm, q1), POINT_B, atol=1e-12)
    assert traj.report.torque_excess <= timing.TORQUE_TOLERANCE


def test_time_optimality_bench_covers_a_path_where_the_dense_check_can_differ_from_the_grid(results):
    """The line is a double integrator (TOPPRA at its floor, exact on its grid); case 1's path is not."""
    d = results["details"]
    line, curved = d["time_optimality"], d["time_optimality_cartesian"]
    assert "reactionless" in line["motion"] and "Table I made exact" in line["motion"]
    assert "cartesian" in curved["motion"] and "Table I as printed" in curved["motion"]
    assert line["ratio"] == pytest.approx(timing.QUINTIC_FLOOR, abs=1e-3)
    assert curved["max_torque_excess"] > 1e3 * line["max_torque_excess"]
    assert results["toppra_max_torque_excess"] == max(line["max_torque_excess"], curved["max_torque_excess"])


def test_rns_bench_names_its_motion_and_its_timing_keeps_the_momentum_still(results):
    """The RNS planning query is timed on a named motion of an arm that is not decoupled, and the path it times
    is reaction-free: k(q)^T dq/ds = 0 along it (an independent check of what the benchmark measures)."""
    import numpy as np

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


def test_urdf_rns_bench_times_a_reaction_free_line_of_the_panda():
    """The URDF line's figure times a named motion of the Panda on a free base, and the plan it times keeps the
    base attitude within 1e-9 rad and the tip within 1e-6 m of the line (recomputed here from the plan API)."""
    import numpy as np

    from zrm_pin.bench.planning import PANDA_START, PANDA_STEP, SPACECRAFT, _bench_urdf_rns
    from zrm_pin.multibody import Multibody, robot_urdf
    from zrm_pin.multibody.rns import plan_line

    line = _bench_urdf_rns(1)
    assert "Panda" in line["motion"] and "free-floating" in line["motion"] and line["latency_ms"]["median"] > 0
    assert line["base_attitude_peak_rad"] <= 1e-9 and line["tip_line_error_m"] <= 1e-6
    mass, inertia = SPACECRAFT
    body = Multibody.from_urdf(robot_urdf("panda"), joints=[f"panda_joint{i}" for i in range(1, 8)],
                               base="floating", base_mass=mass, base_inertia=inertia, gravity=False)
    goal = body.frame_position(body.configuration(PANDA_START), "panda_hand_tcp") + np.array(PANDA_STEP)
    s = plan_line(body, PANDA_START, goal, "panda_hand_tcp").summary()
    assert s["duration"] == line["duration_s"] and s["base_attitude_peak"] <= 1e-9


def test_rns_bench_times_the_query_with_either_dynamics_to_one_duration_and_states_the_lines_accuracy():
    """The RNS query's figure is the sum of its two phases' runs, TOPPRA with the closed form and with Pinocchio's RNEA
    give one duration (1e-9 relative), and the line it times is within 1e-11 rad of the finest integration, its tip
    within 1e-11 m of the line and its momentum at rounding (recomputed here from the path API)."""
    from zrm_pin.bench.planning import _bench_rns
    from zrm_pin.cases import PAPER_B
    from zrm_pin.planning.reach import endpoints
    from zrm_pin.planning.rns import RTOL_RANGE, rns_cartesian_line

    arm = Arm.table_i().without_gravity()
    rns = _bench_rns(arm, 2)
    assert rns["latency_ms"]["n"] == 2 and rns["grid_points"] == timing.DEFAULT_GRID_POINTS
    assert rns["phase_ms"]["line"] > 0 and rns["phase_ms"]["time_optimal"] > 0
    assert rns["pinocchio"]["duration_s"] == pytest.approx(rns["duration_s"], rel=1e-9)
    path = rns["path"]
    assert path["error_vs_finest_rad"] <= 1e-11 and path["tip_line_error_m"] <= 1e-11
    assert path["momentum_max_kg_m2"] <= 1e-14 and path["finest_rtol"] == RTOL_RANGE[0]
    line = rns_cartesian_line(arm, endpoints(arm, POINT_A, POINT_B, PAPER_B).q_start, POINT_B)
    assert path["steps"] == len(line.s_steps) - 1 and path["rtol"] == line.rtol and path["gain"] == line.gain
    s = np.linspace(0.0, 1.0, 2001)
    finest = rns_cartesian_line(arm, line.q_knots[0], POINT_B, rtol=RTOL_RANGE[0])
    assert float(np.abs(line(s, 0) - finest(s, 0)).max()) == path["error_vs_finest_rad"]
