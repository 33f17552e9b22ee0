"""Tests of zrm_pin.cases: the motions of Fig. 5 are what their descriptions say."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm, ChoiceError
from zrm_pin.cases import CASES, PAPER_B, POINT_A, POINT_B, build_case
from zrm_pin.limits import DEFAULT_LIMITS
from zrm_pin.planning.kinematics import forward_kinematics, jacobian, pose_constant


@pytest.fixture(scope="module")
def cases():
    """Every case of Fig. 5 on the exact design."""
    arm = Arm.exact()
    return arm, {name: build_case(name, arm) for name in CASES}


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
    """The reactionless and TOPPRA cases keep b = 2.4 all along; the other two leave it."""
    p, cs = cases
    for name, c in cs.items():
        t = c.trajectory.dense_times(501)
        b = pose_constant(p, c.trajectory.sample(t)[0])
        if name in ("reactionless", "toppra"):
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


def test_joint_case_ends_nearest_the_start(cases):
    """Case 2 ends in the configuration at B nearest q_A: no nearby configuration at B is closer."""
    p, cs = cases
    c = cs["joint"]
    best = np.linalg.norm(c.q_goal - c.q_start)
    # nearby configurations at B: move along the self-motion (null space of the Jacobian) and re-solve
    null = np.linalg.svd(jacobian(p, c.q_goal))[2][-1]
    for eps in (-1e-3, 1e-3):
        q = c.q_goal + eps * null
        for _ in range(20):
            q = q - np.linalg.pinv(jacobian(p, q)) @ (forward_kinematics(p, q) - POINT_B)
        assert np.linalg.norm(q - c.q_start) >= best - 1e-12


def test_unknown_names_list_the_choices():
    """Unknown case or design names raise ChoiceError listing the valid ones."""
    arm = Arm.table_i(gravity=False)
    assert arm.params.g == 0.0
    with pytest.raises(ChoiceError, match="cartesian, joint, reactionless, toppra"):
        build_case("diagonal", arm)
    with pytest.raises(ChoiceError, match="exact, table-i"):
        Arm.design("paper")
