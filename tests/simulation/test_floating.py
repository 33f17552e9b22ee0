"""The arm on a free-floating base: conservation, the reactionless motions, the cross-check against the fixed base."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm, ChoiceError, SimulationError, plan, simulate
from zrm_pin.cases import build_case
from zrm_pin.model.hardware import FloatingBase
from zrm_pin.simulation.floating import fixed_base_attitude

#: A test base: 100 kg, 10 kg m^2 about the motor axis.
BASE = FloatingBase(100.0, 10.0)


@pytest.fixture(scope="module")
def exact_runs():
    """The exact design (gravity off) on the 100 kg base: the reactionless and the Cartesian case, simulated."""
    arm = Arm.exact(gravity=False).with_base(BASE)
    return {name: simulate(arm, build_case(name, arm).trajectory) for name in ("reactionless", "cartesian")}


def test_reactionless_case_leaves_the_base_still(exact_runs):
    """The reactionless case's peak base attitude is at most 1e-12 rad and its translation at rounding level."""
    s = exact_runs["reactionless"].summary()
    assert s["base_attitude_peak"] <= 1e-12
    assert s["base_translation_peak"] <= 1e-12


def test_cartesian_case_turns_the_base_far_more(exact_runs):
    """The Cartesian case turns the base by more than a microradian, a million times the reactionless case's."""
    peak = exact_runs["cartesian"].summary()["base_attitude_peak"]
    assert peak > 1e-6
    assert peak > 1e6 * max(exact_runs["reactionless"].summary()["base_attitude_peak"], 1e-18)


def test_momentum_is_conserved(exact_runs):
    """The total momentum stays at its start value to 1e-10 of the peak momentum in both runs."""
    for run in exact_runs.values():
        assert run.summary()["momentum_drift"] <= 1e-10
        assert run.summary()["max_constraint_violation"] < 1e-9


def test_zero_torque_from_rest_moves_nothing():
    """With zero motor torque and zero momentum, neither the base nor the arm moves, on a base with its CM off
    the axis and an arm off Eq. (10)."""
    arm = Arm.table_i(gravity=False).with_base(FloatingBase(50.0, 8.0, (0.2, -0.1)))
    run = simulate(arm, build_case("reactionless", arm).trajectory, control=False, t_end=0.5)
    assert np.abs(run.base_pose).max() < 1e-14
    assert np.abs(run.q - run.q[0]).max() < 1e-14


def test_momentum_is_conserved_off_the_axis_and_off_the_design():
    """On Table I with the base CM off the axis, a non-reactionless motion keeps the total momentum at its start
    value (1e-10 of the peak) while the base turns and translates."""
    arm = Arm.table_i(gravity=False).with_base(FloatingBase(30.0, 3.0, (0.2, 0.1)))
    s = simulate(arm, build_case("cartesian", arm).trajectory).summary()
    assert s["momentum_drift"] <= 1e-10
    assert s["base_attitude_peak"] > 1e-4 and s["base_translation_peak"] > 1e-5


def _fixed_and_floating(design: Arm, base: FloatingBase):
    trajectory = build_case("cartesian", design).trajectory
    return simulate(design, trajectory), simulate(design.with_base(base), trajectory)


def test_heavy_base_attitude_agrees_with_the_fixed_base_moment():
    """For a heavy base (1000 kg, 100 kg m^2, CM off the axis) on Table I as printed, the floating attitude agrees
    within 1 % with the fixed-base run's moment integrated twice over the total inertia about the system CM."""
    design = Arm.table_i(gravity=False)
    base = FloatingBase(1000.0, 100.0, (0.2, 0.1))
    fixed, floating = _fixed_and_floating(design, base)
    estimate = fixed_base_attitude(design.with_base(base), fixed.t, fixed.q, fixed.wrench[:, 5])
    theta = floating.base_pose[:, 2]
    assert np.abs(theta).max() < 0.01  # small angles
    assert np.abs(theta - estimate).max() <= 0.01 * np.abs(theta).max()


def test_floating_run_tends_to_the_fixed_one_as_the_base_grows():
    """As base mass and inertia grow tenfold, the floating run's attitude, motor torques and inertial tip approach
    the fixed-base run's about tenfold each step."""
    design = Arm.exact(gravity=False)
    fixed = simulate(design, build_case("cartesian", design).trajectory)
    gaps = []
    for factor in (1.0, 10.0, 100.0):
        run = simulate(design.with_base(BASE.scaled(factor)), build_case("cartesian", design).trajectory)
        gaps.append((np.abs(run.base_pose[:, 2]).max(), np.abs(run.tau - fixed.tau).max(),
                     np.hypot(*(run.inertial_tip - fixed.end_effector).T).max()))
    gaps = np.array(gaps)
    assert np.all(gaps[1] < gaps[0] / 5) and np.all(gaps[2] < gaps[1] / 5)


@pytest.fixture(scope="module")
def table_floating():
    """Table I as printed (gravity off) on the 100 kg base with its CM off the axis."""
    return Arm.table_i(gravity=False).with_base(FloatingBase(100.0, 10.0, (0.2, 0.1)))


def test_table_i_plane_turns_the_base_and_the_plan_predicts_it(table_floating):
    """Table I's plane path turns the floating base (more than 1e-8 rad), and the attitude the plan predicts from
    the attitude row agrees with the simulated one within 1e-6 of it."""
    motion = plan(table_floating, (0.50, 0.50), (0.55, 0.90), b=2.4)
    run = simulate(table_floating, motion.trajectory, floating_control="continuous")
    peak = run.summary()["base_attitude_peak"]
    assert peak > 1e-8
    assert abs(motion.summary()["planned_base_attitude_final"] - run.summary()["base_attitude_final"]) <= 1e-6 * peak


def test_rns_with_the_floating_row_keeps_table_i_attitude_still(table_floating):
    """plan(..., method='rns') on the floating base uses the attitude row, and tracked exactly its path leaves the
    base attitude within 1e-12 rad, while the fixed-base RNS path turns the same base far more."""
    motion = plan(table_floating, (0.50, 0.50), (0.55, 0.90), b=2.4, method="rns")
    assert motion.summary()["rns_row"] == "attitude" and "attitude row" in motion.reason
    run = simulate(table_floating, motion.trajectory, floating_control="continuous")
    s = run.summary()
    assert s["base_attitude_peak"] <= 1e-12
    assert s["momentum_drift"] <= 1e-10
    fixed_rns = plan(Arm.table_i(gravity=False), (0.50, 0.50), (0.55, 0.90), b=2.4, method="rns")
    assert fixed_rns.summary()["rns_row"] == "momentum"
    other = simulate(table_floating, fixed_rns.trajectory, floating_control="continuous").summary()
    assert other["base_attitude_peak"] > 1e3 * max(s["base_attitude_peak"], 1e-16)


def test_fixed_law_on_a_reactionless_motion_matches_the_floating_law(exact_runs):
    """On the reactionless case the fixed-base law (encoders only) gives the floating law's torques: the base
    does not move, so the two models agree."""
    arm = Arm.exact(gravity=False).with_base(BASE)
    run = simulate(arm, build_case("reactionless", arm).trajectory, floating_control="fixed")
    np.testing.assert_allclose(run.tau, exact_runs["reactionless"].tau, atol=1e-10)


def test_fixed_base_only_options_are_refused_on_a_floating_base():
    """Options of the fixed-base loop raise one-line errors on a floating base; an unknown law is a choice error."""
    arm = Arm.exact(gravity=False).with_base(BASE)
    trajectory = build_case("reactionless", arm).trajectory
    for kwargs in ({"control": "reaction-free"}, {"initial_offset": (0.001, 0.0)}, {"backend": "compiled"},
                   {"controller": Arm.exact(gravity=False)}):
        with pytest.raises(SimulationError) as exc:
            simulate(arm, trajectory, **kwargs)
        assert "\n" not in str(exc.value) and "floating base" in str(exc.value)
    with pytest.raises(ChoiceError):
        simulate(arm, trajectory, floating_control="ideal")


def test_decoupled_attitude_is_the_closed_form_of_the_plane_offset():
    """For the exact design on a base with its CM off the axis, the simulated attitude equals, at every sample,
    -k . (q - q0) / I_G, with I_G = I_b + 1^T H 1 - m |c|^2 about the system CM (H and k from the fixed robot)."""
    design = Arm.exact(gravity=False)
    base = FloatingBase(60.0, 8.0, (0.25, -0.1))
    run = simulate(design.with_base(base), build_case("joint", design).trajectory)
    H = design.robot.mass_matrix(run.q[0])
    m = base.mass + design.robot.mass
    c = base.mass * np.asarray(base.cm) / m
    inertia = base.inertia + H.sum() - m * c @ c
    expected = -(run.q - run.q[0]) @ design.momentum_row / inertia
    np.testing.assert_allclose(run.base_pose[:, 2], expected, atol=1e-12 * np.abs(expected).max())
    assert np.abs(expected).max() > 1e-3


def test_floating_rns_path_of_the_decoupled_design_is_the_fixed_one():
    """On the exact design the floating RNS path (attitude row) is the fixed-base RNS path, base CM off the axis."""
    design = Arm.exact(gravity=False)
    fixed = plan(design, (0.50, 0.50), (0.55, 0.90), b=2.4, method="rns").trajectory.path
    floating = plan(design.with_base(FloatingBase(60.0, 8.0, (0.25, -0.1))), (0.50, 0.50), (0.55, 0.90), b=2.4,
                    method="rns").trajectory.path
    assert floating.row == "attitude" and fixed.row == "momentum"
    np.testing.assert_allclose(floating.q_knots, fixed.q_knots, atol=1e-10)


def _cli(capsys, *argv: str) -> tuple[int, str, str]:
    from zrm_pin.cli import main

    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("argv", [("--base", "floating", "--base-mass", "0"),
                                  ("--base", "floating", "--base-inertia", "-1"),
                                  ("--base", "floating", "--gravity", "on"),
                                  ("--base-mass", "100")])
def test_cli_refuses_bad_base_input_with_one_line_and_status_2(capsys, argv):
    """zrm simulate with a non-positive base mass or inertia, a floating base in gravity, or base options on a
    fixed base prints one error line and exits 2."""
    rc, _, err = _cli(capsys, "simulate", *argv)
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("zrm: error:")


def test_cli_floating_json_has_the_base_keys_and_gravity_defaults_off(capsys):
    """zrm simulate --base floating --json reports the base keys, with gravity off by default; without --base the
    run is the fixed base's with gravity on."""
    import json

    rc, out, _ = _cli(capsys, "simulate", "--case", "reactionless", "--base", "floating", "--base-mass", "100",
                      "--base-inertia", "10", "--base-cm", "0", "0", "--json")
    s = json.loads(out)
    assert rc == 0
    for key in ("base_attitude_peak", "base_attitude_final", "base_translation_peak", "base_translation_final",
                "momentum_drift"):
        assert key in s
    assert s["base_attitude_peak"] <= 1e-12 and s["static_base_force"] == 0.0
    rc, out, _ = _cli(capsys, "simulate", "--case", "reactionless")
    from zrm_pin import Arm

    assert rc == 0 and f"gravity {Arm.exact().gravity:.4g} m/s^2" in out and "base attitude" not in out


def test_base_moment_about_its_cm_turns_the_base():
    """The moment the arm puts on the base body about the base's CM, integrated twice over the base's inertia about
    its CM, gives the simulated attitude (within 1e-4 of its peak; the moment summed per held control period)."""
    design = Arm.exact(gravity=False)
    base = FloatingBase(60.0, 8.0, (0.25, -0.1))
    run = simulate(design.with_base(base), build_case("cartesian", design).trajectory)
    n, t = run.wrench[:, 5], run.t
    rate = np.concatenate([[0.0], np.cumsum(n[:-1] * np.diff(t))]) / base.inertia_about_cm
    theta = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
    peak = np.abs(run.base_pose[:, 2]).max()
    assert np.abs(theta - run.base_pose[:, 2]).max() <= 1e-4 * peak


@pytest.fixture(scope="module")
def loaded_floating():
    """The exact design with a 0.5 kg payload it is not balanced for, on the 100 kg base: its CM moves, so the base
    translates under a plane motion."""
    from zrm_pin.model.hardware import Payload

    return Arm.exact(gravity=False).with_payload(Payload(0.5, 0.0, (0.0, 0.0))).with_base(BASE)


def test_goal_is_judged_in_the_inertial_frame(loaded_floating):
    """On a floating base the goal is the inertial one: the final tip placed by the base's pose (rotated and moved
    here by hand) misses the goal by the reported error, millimetres, while the base-frame miss is micrometres; the
    run says it missed, in the inertial frame."""
    from zrm_pin.cases import case_plane
    from zrm_pin.simulation.result import GOAL_TIP_TOLERANCE

    arm = loaded_floating
    run = simulate(arm, build_case("reactionless", arm, b=case_plane(arm)[0]).trajectory)
    x, y, theta = run.base_pose[-1]
    rot = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    by_hand = float(np.hypot(*(np.array([x, y]) + rot @ run.end_effector[-1] - run.goal_point)))
    assert run.goal_tip_error == pytest.approx(by_hand, rel=0, abs=1e-12)
    assert run.base_frame_goal_tip_error < GOAL_TIP_TOLERANCE < 1e-3 < run.goal_tip_error
    assert not run.goal_reached and run.goal_text.startswith("missed the goal") and "inertial frame" in run.goal_text
    s = run.summary()
    assert s["goal_tip_error"] == run.goal_tip_error and s["goal_reached"] is False
    assert s["base_frame_goal_tip_error"] == run.base_frame_goal_tip_error
    assert s["base_frame_goal_point"] == run.goal_point.tolist() == s["goal_point"]  # planned with the base at rest


def test_rns_goal_in_the_inertial_frame_is_the_point_asked_for(loaded_floating):
    """A floating reaction null-space path tracks its line in the inertial frame: the goal it is judged on is the
    point asked for (to 1e-9 m), not its base-frame end (which the base's translation moves by more than 1 mm), and
    the run reaches it; the inertial tip follows the planned one within the goal tolerance all along."""
    from zrm_pin.simulation.result import GOAL_TIP_TOLERANCE

    goal = np.array([0.55, 0.9])
    run = simulate(loaded_floating, plan(loaded_floating, (0.5, 0.5), tuple(goal), method="rns").trajectory)
    assert float(np.hypot(*(run.judged_goal_point - goal))) < 1e-9
    assert float(np.hypot(*(run.goal_point - goal))) > 1e-3
    assert run.goal_reached and run.goal_tip_error < GOAL_TIP_TOLERANCE
    assert run.summary()["max_inertial_tip_error"] < GOAL_TIP_TOLERANCE


def test_cli_names_the_floating_law_and_refuses_what_does_not_run_there(capsys):
    """`zrm simulate --method rns --base floating` says which law runs (computed torque on the floating model, not
    the reaction-free feedback of a fixed base); --controller reaction-free there, and --floating-control on a fixed
    base, are one error line each."""
    rc, out, _ = _cli(capsys, "simulate", "--method", "rns", "--base", "floating", "--duration", "0.5")
    head = out.splitlines()[0]
    assert rc == 0 and "computed torque on the floating model" in head and "--floating-control floating" in head
    assert "reaction-free" not in head and "inertial frame" in out
    for argv, needle in ((("--base", "floating", "--controller", "reaction-free"), "fixed base only"),
                         (("--floating-control", "continuous"), "base is fixed")):
        rc, out, err = _cli(capsys, "simulate", *argv)
        assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1 and needle in err


def test_floating_control_other_than_the_default_is_refused_on_a_fixed_base():
    """simulate(..., floating_control="fixed") on a fixed base would be ignored: it is refused in one line."""
    arm = Arm.exact(gravity=False)
    with pytest.raises(SimulationError, match="base is fixed"):
        simulate(arm, build_case("reactionless", arm).trajectory, floating_control="fixed")
