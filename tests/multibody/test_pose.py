"""Tests of zrm_pin.multibody.pose: the free base's pose rate on SE(3), its integration in s, its rotation vector."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from zrm_pin.errors import PlanningError
from zrm_pin.multibody.pose import integrate_pose, quaternion_rate, rotation_vector


def _quat(R: np.ndarray) -> np.ndarray:
    return np.asarray(pin.Quaternion(R).coeffs())  # (x, y, z, w)


def test_a_constant_velocity_integrates_to_the_exponential():
    """A base moving at a constant velocity in its own frame reaches the SE(3) exponential of that twist at every
    s, position and rotation vector, to 1e-10."""
    vb = np.array([0.3, -0.2, 0.5, 0.4, -0.7, 0.9])
    s = np.linspace(0.0, 1.0, 7)
    poses = integrate_pose(lambda si, pose: vb, s, PlanningError, "a test path")
    for si, pose in zip(s, poses, strict=True):
        X = pin.exp6(pin.Motion(vb * si))
        assert np.allclose(pose[:3], X.translation, atol=1e-10)
        assert np.allclose(rotation_vector(pose[3:]), pin.log3(X.rotation), atol=1e-10)
        assert np.linalg.norm(pose[3:]) == pytest.approx(1.0, abs=1e-15)
    assert np.array_equal(poses[0], [0, 0, 0, 0, 0, 0, 1])


def test_the_rotation_vector_inverts_the_exponential_and_the_rate_keeps_the_norm():
    """The rotation vector of a quaternion is the log of its rotation (random rotations under pi), and the
    quaternion's rate at any angular velocity is orthogonal to it (the norm stays 1)."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        w = rng.normal(size=3)
        w *= rng.uniform(0.0, 3.0) / np.linalg.norm(w)
        quat = _quat(pin.exp3(w))
        assert np.allclose(rotation_vector(quat), w, atol=1e-12)
        assert abs(float(quat @ quaternion_rate(quat, rng.normal(size=3)))) <= 1e-15


def test_a_failed_integration_is_refused_with_the_callers_class():
    """A velocity that turns non-finite stops the integration with one line of the caller's class naming what it
    was integrated along."""
    def velocity(si: float, pose: np.ndarray) -> np.ndarray:
        return np.full(6, np.nan if si > 0.5 else 0.1)

    with pytest.raises(PlanningError, match="along the test line"):
        integrate_pose(velocity, [0.0, 1.0], PlanningError, "the test line")
