"""Tests of zrm_pin.multibody.figures: the peaks of a base wrench, a free base's pose figures, the momentum drift
and the frames the summaries state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.figures import frames, frames_text, gross_momentum, momentum_drift, pose_figures, wrench_peaks


def test_wrench_peaks_are_the_largest_norms():
    """Each peak is the largest norm of its rows' force or moment, and the total's peak is at most the sum of the
    parts' when the total is their sum."""
    rng = np.random.default_rng(1)
    momentum, gravity = rng.normal(size=(50, 6)), rng.normal(size=(50, 6))
    total = momentum + gravity
    p = wrench_peaks(total, momentum, gravity)
    assert p["peak_momentum_moment"] == np.linalg.norm(momentum[:, 3:], axis=1).max()
    assert p["peak_gravity_force"] == np.linalg.norm(gravity[:, :3], axis=1).max()
    for what in ("force", "moment"):
        assert p[f"peak_base_{what}"] <= p[f"peak_momentum_{what}"] + p[f"peak_gravity_{what}"] + 1e-12


def test_pose_figures_are_the_final_and_peak_attitudes():
    """The final rotation vector and position are the last rows; the attitude is the rotation vector's norm, at the
    end and at its largest."""
    rotation = np.array([[0.0, 0.0, 0.0], [0.3, 0.4, 0.0], [0.0, 0.0, 0.2]])
    position = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, -0.1, 0.05]])
    f = pose_figures(rotation, position)
    assert f["base_rotation_final"] == [0.0, 0.0, 0.2] and f["base_position_final"] == [0.2, -0.1, 0.05]
    assert f["base_attitude_final"] == pytest.approx(0.2) and f["base_attitude_peak"] == pytest.approx(0.5)


def test_the_bodies_momenta_bound_the_total_and_scale_the_drift():
    """On random states of the Panda on a free base the bodies' momenta added in magnitude are at least the total
    momentum's (linear and angular about the system CM) and zero at rest; the drift is the largest change over
    their peak, 0 over 0 is 0 and a change over 0 is infinite."""
    body = Multibody.from_urdf(robot_urdf("panda"), joints=[f"panda_joint{i}" for i in range(1, 8)], base="floating",
                               base_mass=50.0, gravity=False)
    rng = np.random.default_rng(2)
    for _ in range(5):
        q = body.configuration(rng.uniform(-1.0, 1.0, body.nm) * 0.5 + [0, 0, 0, -2, 0, 1.5, 0])
        v = rng.normal(size=body.model.nv)
        h = body.momentum(q, v)
        lin, ang = gross_momentum(body, q, v)
        assert lin >= np.linalg.norm(h[:3]) - 1e-12 and ang >= np.linalg.norm(h[3:]) - 1e-12
        assert gross_momentum(body, q, np.zeros(body.model.nv)) == (0.0, 0.0)
    momentum = np.zeros((4, 6))
    momentum[2] = [3e-9, 0, 0, 0, 4e-9, 0]
    drift, dlin, dang = momentum_drift(momentum, np.array([[1.0, 2.0], [2.0, 8.0], [1.0, 1.0], [0.0, 0.0]]))
    assert (dlin, dang) == (3e-9, 4e-9) and drift == pytest.approx(max(3e-9 / 2.0, 4e-9 / 8.0))
    assert momentum_drift(np.zeros((3, 6)), np.zeros((3, 2)))[0] == 0.0
    assert math.isinf(momentum_drift(momentum, np.zeros((4, 2)))[0])


def test_frames_state_each_base_and_its_figures():
    """A held base's frames name the base frame and its wrench, a free one's the inertial frame, the rotation
    vector log R and the momentum; the one-line text holds every entry and the caller's own."""
    fixed, floating = frames("fixed"), frames("floating")
    assert "base frame" in fixed and "base_wrench" in fixed and "inertial frame" not in fixed
    assert {"inertial frame", "base_rotation_final", "base_position_final", "momentum"} <= set(floating)
    assert "log R(t)" in floating["base_rotation_final"] and "[N m]" in fixed["base_wrench"]
    text = frames_text("floating", {"points": "in the inertial frame"})
    assert text.startswith("inertial frame: ") and text.endswith("points: in the inertial frame")
    assert all(f"{k}: {v}" in text for k, v in floating.items())
