"""Tests of zrm_pin.cases: the motions of Fig. 5 are what their descriptions say."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from zrm_pin import TABLE_I, Arm, ChoiceError, analytic, simulate
from zrm_pin.cases import CASES, PAPER_B, POINT_A, POINT_B, build_case, case_plane
from zrm_pin.limits import DEFAULT_LIMITS
from zrm_pin.model.design import solve_balance
from zrm_pin.planning.kinematics import forward_kinematics, jacobian, pose_constant
from zrm_pin.planning.reach import choose_plane

ON_PLANE = ("reactionless", "toppra", "toppra-held")


@pytest.fixture(scope="module")
def cases():
    """Every case of Fig. 5 on the exact design."""
    arm = Arm.exact()
    return arm, {name: build_case(name, arm) for name in CASES}


@pytest.fixture(scope="module")
def runs(cases):
    """Closed-loop runs of cases 1, 2 and 3 on the exact design."""
    arm, cs = cases
    return {name: simulate(arm, cs[name].trajectory) for name in ("cartesian", "joint", "reactionless")}


def test_all_cases_go_from_a_to_b_from_one_start(cases):
    """Every case starts at A in the same configuration and ends at B."""
    p, cs = cases
    for c in cs.values():
        q0, _, _ = c.trajectory.sample(np.array([0.0]))
        q1, _, _ = c.trajectory.sample(np.array([c.trajectory.duration]))
        np.testing.assert_allclose(forward_kinematics(p, q0[0]), POINT_A, atol=1e-12)
        np.testing.assert_allclose(forward_kinematics(p, q1[0]), POINT_B, atol=1e-9)
        np.testing.assert_allclose(q0[0], cs["reactionless"].q_start, atol=1e-12)


def test_only_the_reactionless_cases_stay_on_the_plane(cases):
    """The reactionless and both TOPPRA cases keep b = 2.4 all along; the others leave it."""
    p, cs = cases
    for name, c in cs.items():
        t = c.trajectory.dense_times(501)
        b = pose_constant(p, c.trajectory.sample(t)[0])
        if name in ON_PLANE:
            assert np.abs(b - PAPER_B).max() < 1e-12
        else:
            assert np.abs(b - PAPER_B).max() > 1e-3


def test_cartesian_case_is_a_straight_line(cases):
    """Case 1's tip moves on the straight segment from A to B, inside the limits."""
    p, cs = cases
    c = cs["cartesian"]
    q = c.trajectory.sample(c.trajectory.dense_times(501))[0]
    x = forward_kinematics(p, q)
    d = np.subtract(POINT_B, POINT_A)
    normal = np.array([-d[1], d[0]]) / np.linalg.norm(d)
    assert np.abs((x - POINT_A) @ normal).max() < 1e-8
    assert np.all(DEFAULT_LIMITS.admits(q))


def test_joint_case_has_case_1s_ends_and_a_straight_joint_path(cases):
    """Case 2 runs from case 1's first to case 1's last configuration, on the straight joint line between them."""
    _, cs = cases
    c1, c2 = cs["cartesian"], cs["joint"]
    for traj in (c1.trajectory, c2.trajectory):
        q_ends = traj.sample(np.array([0.0, traj.duration]))[0]
        np.testing.assert_allclose(q_ends, [c1.q_start, c1.q_goal], atol=1e-12)
    np.testing.assert_allclose([c2.q_start, c2.q_goal], [c1.q_start, c1.q_goal], atol=0)
    q = c2.trajectory.sample(c2.trajectory.dense_times(301))[0]
    d = c1.q_goal - c1.q_start
    off_line = (q - c1.q_start) - np.outer((q - c1.q_start) @ d / (d @ d), d)
    assert np.abs(off_line).max() < 1e-12


def test_joint_case_moment_is_of_the_order_of_case_1s(runs):
    """Cases 1 and 2 put base moments within a decade of each other, both far above the reactionless path's."""
    peak = {name: np.abs(r.wrench[:, 5]).max() for name, r in runs.items()}
    assert 0.1 < peak["joint"] / peak["cartesian"] < 10.0
    for name in ("cartesian", "joint"):
        assert peak["reactionless"] < 1e-9 * peak[name]


def test_joint_case_moment_agrees_with_appendix_a(cases, runs):
    """Case 2's base moment -(tau1 + tau2 + tau3) from Appendix A's H, V, G matches Pinocchio's and the simulation's."""
    arm, cs = cases
    run = runs["joint"]
    q, qd, qdd = cs["joint"].trajectory.sample(run.t)
    moment = -analytic.inverse_dynamics_batch(arm.params, q, qd, qdd).sum(axis=1)  # Eq. (7)
    np.testing.assert_allclose(arm.robot.base_wrench(q, qd, qdd)[:, 5], moment, rtol=0, atol=1e-10)
    # the closed loop tracks the reference to about 1e-5 rad: its peak moment is the reference's to 1e-3
    assert np.abs(run.wrench[:, 5]).max() == pytest.approx(np.abs(moment).max(), rel=1e-3)


def test_joint_nearest_case_ends_nearest_the_start(cases):
    """joint-nearest ends in the configuration at B nearest q_A: no nearby configuration at B is closer."""
    p, cs = cases
    c = cs["joint-nearest"]
    best = np.linalg.norm(c.q_goal - c.q_start)
    # nearby configurations at B: move along the self-motion (null space of the Jacobian) and re-solve
    null = np.linalg.svd(jacobian(p, c.q_goal))[2][-1]
    for eps in (-1e-3, 1e-3):
        q = c.q_goal + eps * null
        for _ in range(20):
            q = q - np.linalg.pinv(jacobian(p, q)) @ (forward_kinematics(p, q) - POINT_B)
        assert np.linalg.norm(q - c.q_start) >= best - 1e-12


def test_descriptions_name_the_real_plane(cases):
    """Each description gives the case's own pose constants, as computed from its end configurations."""
    p, cs = cases
    for name, c in cs.items():
        if name in ("cartesian", "joint", "joint-nearest"):
            assert f"to {float(pose_constant(p, c.q_goal)):.4f} rad" in c.description
    assert f"b = {PAPER_B:g} rad" in cs["reactionless"].description


@pytest.mark.parametrize(("start", "goal"), [((0.5, 0.5), (0.6, 0.7)), ((0.45, 0.6), (0.3, 0.8))])
def test_any_points_on_a_chosen_plane(start, goal):
    """With b=None the cases use choose_plane's plane: the reactionless one stays on it, with no base moment."""
    arm = Arm.exact()
    b, _ = choose_plane(arm, start, goal)
    c = build_case("reactionless", arm, start, goal, b=None)
    q = c.trajectory.sample(c.trajectory.dense_times(201))[0]
    np.testing.assert_allclose(pose_constant(arm, q), b, atol=1e-12)
    np.testing.assert_allclose(forward_kinematics(arm, q[[0, -1]]), [start, goal], atol=1e-9)
    run = simulate(arm, c.trajectory)
    assert np.abs(run.wrench[:, 5]).max() < 1e-9 * np.abs(simulate(arm, build_case(
        "joint", arm, start, goal, b=None).trajectory).wrench[:, 5]).max()


def test_a_users_own_balanced_design_is_reactionless():
    """A design other than Table I, balanced by Eq. (10), gets zero base moment on its own chosen plane."""
    m = tuple(np.array(TABLE_I.m) * np.linspace(0.8, 1.2, 9))
    own = solve_balance(dataclasses.replace(TABLE_I, m=m), near=TABLE_I.lc)
    arm = Arm(own)
    run = simulate(arm, build_case("reactionless", arm, b=None).trajectory)
    assert np.abs(run.wrench[:, 5]).max() < 1e-10


def test_unknown_names_list_the_choices():
    """Unknown case or design names raise ChoiceError listing the valid ones."""
    arm = Arm.table_i(gravity=False)
    assert arm.params.g == 0.0
    with pytest.raises(ChoiceError, match=", ".join(CASES)):
        build_case("diagonal", arm)
    with pytest.raises(ChoiceError, match="exact, table-i"):
        Arm.design("paper")


def test_case_plane_keeps_the_papers_b_only_while_it_joins_a_and_b():
    """For A and B the paper's b is kept on the exact design; a 0.5 kg payload turns the plane off it, and the plane
    is then choose_plane's (the one zrm plan takes), with why; other points, paper=False and a given b say so."""
    from zrm_pin.errors import PlanningError
    from zrm_pin.model.hardware import Payload
    from zrm_pin.planning.reach import endpoints

    arm = Arm.exact()
    assert case_plane(arm) == (PAPER_B, f"b = {PAPER_B:g} rad, the paper's plane for its A and B")
    loaded = arm.with_payload(Payload(0.5, 0.0, (0.0, 0.0)))
    with pytest.raises(PlanningError):
        endpoints(loaded, POINT_A, POINT_B, PAPER_B)
    b, reason = case_plane(loaded)
    chosen, why = choose_plane(loaded, POINT_A, POINT_B)
    assert b == chosen and reason.startswith(f"the paper's b = {PAPER_B:g} rad does not join A and B") and why in reason
    assert case_plane(arm, paper=False) == choose_plane(arm, POINT_A, POINT_B)
    assert case_plane(arm, (0.5, 0.5), (0.6, 0.7)) == choose_plane(arm, (0.5, 0.5), (0.6, 0.7))
    assert case_plane(loaded, b=2.7) == (2.7, "b = 2.7000 rad as given")
    case = build_case("reactionless", loaded, b=b)
    assert case.plane == b and np.allclose(pose_constant(loaded, case.q_start), b, atol=1e-12)


def test_the_toppra_case_keeps_its_limits_with_the_arms_friction_included(cases):
    """On an arm with joint friction, the toppra case's limits are the quintic's peaks with the friction, and its
    rigid-body plus friction torques keep them, which the same limits timed without the friction break."""
    from zrm_pin import Friction
    from zrm_pin.arm import motor_friction
    from zrm_pin.timing import TORQUE_TOLERANCE, peak_torques, time_optimal, with_friction

    arm, cs = cases
    rough = arm.with_friction(Friction(coulomb=0.05, viscous=0.05))
    case = build_case("toppra", rough)
    supplied = with_friction(rough.robot.inverse_dynamics, motor_friction(rough))
    limits = peak_torques(build_case("reactionless", rough).trajectory, supplied)
    assert np.all(peak_torques(case.trajectory, supplied) <= limits * (1 + TORQUE_TOLERANCE))
    blind = time_optimal(case.trajectory.path, limits, rough.robot.inverse_dynamics)
    assert np.any(peak_torques(blind, supplied) > limits * (1 + 10 * TORQUE_TOLERANCE))
