"""Tests of zrm_pin.report.reach: the report's reachability (Fig. 3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.planning.kinematics import forward_kinematics


def test_the_largest_q1_at_b_matches_a_brute_force_sweep(report):
    """B's largest q1 is the brute-force largest q1 at B."""
    _, s = report
    arm = Arm.exact()
    # brute force: sweep q1; the tip l1 e(q1) - l5 e(q2) - l9 e(q3) then leaves a two-link problem in closed form
    l1, l5, l9 = arm.params.l[0], arm.params.l[4], arm.params.l[8]
    goal = np.asarray(s["paper"]["goal"])
    q1 = np.linspace(-np.pi, np.pi, 200_001)
    w = l1 * np.column_stack([np.cos(q1), np.sin(q1)]) - goal  # = l5 e(q2) + l9 e(q3)
    r = np.hypot(w[:, 0], w[:, 1])
    cos_in = (r**2 + l5**2 - l9**2) / (2 * r * l5)
    ok = np.abs(cos_in) <= 1
    best = -math.inf
    for sign in (1, -1):
        q2 = np.arctan2(w[:, 1], w[:, 0]) + sign * np.arccos(np.clip(cos_in, -1, 1))
        rest = (w - l5 * np.column_stack([np.cos(q2), np.sin(q2)])) / l9
        q = np.column_stack([q1, q2, np.arctan2(rest[:, 1], rest[:, 0])])
        good = ok & np.asarray(arm.limits.admits(q))
        np.testing.assert_allclose(forward_kinematics(arm, q[good]), np.broadcast_to(goal, (good.sum(), 2)),
                                   atol=1e-12)
        best = max([best, *q1[good]])
    assert s["reach"]["goal_q1_max"] == pytest.approx(best, abs=2 * np.pi / 200_000)  # the sweep's step
