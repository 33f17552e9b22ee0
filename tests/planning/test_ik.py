"""Tests of zrm_pin.planning.ik: inverse kinematics on a plane and the Newton solver on it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from zrm_pin import Arm
from zrm_pin.errors import PlanningError
from zrm_pin.limits import DEFAULT_LIMITS, Limits, angles_from_relative
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant
from zrm_pin.planning.selfmotion import pose_constant_range

from ..conftest import ALPHA, EXACT, PROPERTY, Q1, config_within_limits

ARM = Arm.table_i()
A = (0.50, 0.50)
B = (0.55, 0.90)
_WIDE = Limits(alpha1=(0.05, 2 * math.pi - 0.05), alpha2=(0.05, 2 * math.pi - 0.05), margin=0.05)



def test_paper_points_on_b_2_4():
    """b = 2.4 rad lies in the b ranges of both A and B, and IK there hits both exactly."""
    for pt in (A, B):
        ranges = pose_constant_range(ARM, pt)
        assert any(lo < 2.4 < hi for lo, hi in ranges)
        sols = ik_on_plane(ARM, pt, 2.4)
        assert sols
        for s in sols:
            assert np.abs(forward_kinematics(ARM, s.q) - pt).max() < 1e-12
            assert abs(pose_constant(ARM, s.q) - 2.4) < 1e-12
            assert DEFAULT_LIMITS.admits(s.q)
            assert -math.pi < s.q[0] <= math.pi


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    a1=st.floats(0.3, 2.8),
    a2=st.floats(0.3, 2.8),
    q1=st.floats(-3.0, 3.0),
    wide=st.booleans(),
)
def test_ik_hits_point_and_plane(a1, a2, q1, wide):
    """For random admissible poses, IK on their plane returns them among solutions hitting point and plane."""
    limits = _WIDE if wide else DEFAULT_LIMITS
    q0 = angles_from_relative(q1, a1, a2)
    if not limits.admits(q0) or limits.slack_relative(a1, a2) < 1e-3:
        return
    pt = forward_kinematics(ARM, q0)
    b = float(pose_constant(ARM, q0))
    sols = ik_on_plane(ARM.with_limits(limits), pt, b)
    for s in sols:
        assert np.abs(forward_kinematics(ARM, s.q) - pt).max() < 1e-10
        assert abs(pose_constant(ARM, s.q) - b) < 1e-10
        assert limits.slack_relative(s.alpha1, s.alpha2) > -1e-9
    assert min(np.abs(s.q - q0).max() for s in sols) < 1e-8
    assert len({s.label for s in sols}) == len(sols)


def test_ik_errors_are_useful():
    """Unreachable points, bad b and non-finite input raise PlanningError with what would work."""
    with pytest.raises(PlanningError, match=r"reachable radius range \[0\.\d+, 1\.\d+\] m"):
        ik_on_plane(ARM, (2.0, 0.0), 2.4)
    with pytest.raises(PlanningError, match=r"b in \[1\.7\d+, 2\.8\d+\] rad would work"):
        ik_on_plane(ARM, A, 1.0)
    with pytest.raises(PlanningError, match="not finite"):
        ik_on_plane(ARM, (float("nan"), 0.1), 2.4)
    with pytest.raises(PlanningError, match="not finite"):
        ik_on_plane(ARM, A, float("inf"))
    with pytest.raises(PlanningError, match="shape"):
        ik_on_plane(ARM, (0.1, 0.2, 0.3), 2.4)


@pytest.mark.parametrize("q1", [math.pi, 3.140625])
def test_ik_next_to_the_q1_wrap(q1):
    """IK finds a configuration with q1 at or just below pi on its own plane (a piece ends at the wrap there)."""
    q = angles_from_relative(q1, 1.0, 2.0)
    sols = ik_on_plane(EXACT, forward_kinematics(EXACT, q), float(pose_constant(EXACT, q)))
    assert min(np.abs(s.q - q).max() for s in sols) < 1e-9


@settings(PROPERTY, max_examples=450)
@given(q1=Q1, a1=ALPHA, a2=ALPHA)
def test_ik_recovers_random_configurations(q1, a1, a2):
    """IK on a random configuration's own plane returns it (1e-9), and every solution hits point and plane (1e-10)."""
    q = config_within_limits(q1, a1, a2)
    pt, b = forward_kinematics(EXACT, q), float(pose_constant(EXACT, q))
    sols = ik_on_plane(EXACT, pt, b)
    assert min(np.abs(s.q - q).max() for s in sols) < 1e-9
    for s in sols:
        assert np.abs(forward_kinematics(EXACT, s.q) - pt).max() < 1e-10
        assert abs(float(pose_constant(EXACT, s.q)) - b) < 1e-10
        assert DEFAULT_LIMITS.slack_relative(s.alpha1, s.alpha2) > -1e-9
