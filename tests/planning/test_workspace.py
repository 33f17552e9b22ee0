"""Tests of zrm_pin.planning.workspace: the reactionless workspace of a plane (Eq. 19, Fig. 4)."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from zrm_pin import Arm
from zrm_pin.errors import PlanningError, ZrmError
from zrm_pin.limits import DEFAULT_LIMITS, angles_from_relative, relative_angles
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant
from zrm_pin.planning.workspace import workspace

from ..conftest import ALPHA, EXACT, PROPERTY, on_plane

ARM = Arm.table_i()
A = (0.50, 0.50)
B = (0.55, 0.90)



@pytest.fixture(scope="module")
def ws24():
    """The reactionless workspace of b = 2.4 rad with default settings."""
    return workspace(ARM, 2.4)


def test_workspace_area_is_plausible(ws24):
    """10^6 samples of Eq. (19) give over half a million admissible points, a plausible area and both paper points."""
    ws = ws24
    assert ws.points.shape[0] > 500_000
    assert 0.6 < ws.area < 0.75
    assert ws.contains([A, B]).all()


def test_workspace_points_are_on_the_plane(ws24):
    """Workspace samples are FK of admissible configurations on the plane b."""
    a1, a2 = ws24.alphas[::5000].T
    q0 = angles_from_relative(0.0, a1, a2)
    # shifting all three angles by d moves b by d (1 + lambda2 + lambda3): put q0 on b = 2.4
    qs = q0 + ((2.4 - pose_constant(ARM, q0)) / ARM.lam.sum())[:, None]
    assert np.allclose(forward_kinematics(ARM, qs), ws24.points[::5000], atol=1e-12)
    assert np.abs(pose_constant(ARM, qs) - 2.4).max() < 1e-12
    assert np.all(DEFAULT_LIMITS.slack_relative(*relative_angles(qs)) > -1e-12)
    assert np.all((qs[:, 0] > -math.pi) & (qs[:, 0] <= math.pi))


@settings(max_examples=400, deadline=None)
@given(x=st.floats(-0.3, 0.8), y=st.floats(-0.3, 1.25))
def test_workspace_raster_agrees_with_ik(ws24, x, y):
    """Away from the boundary (one raster cell), raster membership equals IK solvability on the plane."""
    h = ws24.resolution
    assume(math.hypot(x, y) > 2 * h)  # the base axis O itself is a degenerate point (q1 undetermined)
    offs = np.array([(dx, dy) for dx in (-h, 0, h) for dy in (-h, 0, h)])
    near = ws24.contains(np.array([x, y]) + offs)
    if near.all():
        assert ik_on_plane(ARM, (x, y), 2.4)
    elif not near.any():
        with pytest.raises(PlanningError):
            ik_on_plane(ARM, (x, y), 2.4)


def test_workspace_rejects_bad_input():
    """Non-finite b or a non-positive resolution raise PlanningError."""
    with pytest.raises(PlanningError, match="not finite"):
        workspace(ARM, float("nan"))
    with pytest.raises(PlanningError, match="resolution"):
        workspace(ARM, 2.4, resolution=0.0)


PLANES = (2.0, 2.4, 2.8)


@cache
def _workspace(b: float):
    return workspace(EXACT, b)


@settings(PROPERTY, max_examples=250)
@given(k=st.sampled_from(PLANES), a1=ALPHA, a2=ALPHA, x=st.floats(-1.4, 1.4), y=st.floats(-1.4, 1.4),
       which=st.booleans())
def test_workspace_contains_agrees_with_ik(k, a1, a2, x, y, which):
    """Workspace membership agrees with IK on the plane, for poses on it and random points away from its boundary."""
    ws = _workspace(k)
    if which:  # a pose on the plane, 0.03 rad inside the limits: its point is in the workspace
        q = on_plane(k, a1, a2)
        assume(-math.pi < q[0] <= math.pi)
        assume(float(DEFAULT_LIMITS.slack_relative(a1, a2)) > 0.03)
        pt = forward_kinematics(EXACT, q)
        assert bool(ws.contains(pt))
        sols = ik_on_plane(EXACT, pt, k)
        assert min(np.abs(s.q - q).max() for s in sols) < 1e-9
        return
    # a random point: IK there and on a ring 2 cells around it must agree before the raster is asked
    ring = [(x + dx, y + dy) for dx in (-0.01, 0.0, 0.01) for dy in (-0.01, 0.0, 0.01)]

    def has_ik(p):
        try:
            return bool(ik_on_plane(EXACT, p, k))
        except ZrmError:
            return False

    first = has_ik((x, y))
    assume(all(has_ik(p) == first for p in ring))
    assert bool(ws.contains(np.array([x, y]))) == first


def test_fast_angle_band_test_equals_the_modulo_form():
    """The workspace's fast test of the distance to a multiple of pi equals the modulo form, bit for bit."""
    from zrm_pin.limits import distance_to_multiple
    from zrm_pin.planning.workspace import _dist_at_least

    rng = np.random.default_rng(6)
    t = np.concatenate([rng.uniform(0, 2 * np.pi, 10000), [0.0, np.pi, np.nextafter(np.pi, 0), 0.1, 3.0]])
    for m in (0.0, 0.1, 0.5):
        np.testing.assert_array_equal(_dist_at_least(t, m), distance_to_multiple(t, np.pi) >= m)
    wide = np.array([-1.0, 7.0, 12.0])
    np.testing.assert_array_equal(_dist_at_least(wide, 0.1), distance_to_multiple(wide, np.pi) >= 0.1)
