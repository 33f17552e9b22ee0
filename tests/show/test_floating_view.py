"""The viewer and figures on a floating base: the arm drawn at the base pose (magnified), the attitude plot."""

from __future__ import annotations

import re

import meshcat.path
import numpy as np
import pytest

from zrm_pin import Arm, simulate
from zrm_pin.cases import build_case
from zrm_pin.errors import ViewerError
from zrm_pin.model.hardware import FloatingBase
from zrm_pin.show import viewer
from zrm_pin.show.figures import plot_attitude
from zrm_pin.show.scene import ROOT

from .support import Q_A, Q_B, recording_visualizer


def _track(anim, *path: str):
    return anim.clips[meshcat.path.Path(("meshcat", ROOT, *path))].tracks


@pytest.fixture(scope="module")
def turning():
    """A 1 s joint line from q_A to q_B with a base that turns to 3e-3 rad and drifts 1e-4 m along x."""
    t = np.linspace(0.0, 1.0, 41)
    qs = Q_A + np.outer(t, Q_B - Q_A)
    pose = np.column_stack([1e-4 * t, np.zeros_like(t), 3e-3 * t])
    return t, qs, np.zeros_like(t), pose


@pytest.mark.parametrize(("peak", "factor"), [(3e-3, 100.0), (0.04, 10.0), (0.2, 1.0), (0.0, 1.0), (1e-12, 1.0)])
def test_exaggeration_is_the_power_of_ten_that_makes_the_turn_visible(peak, factor):
    """The factor is 1 for a visible turn or none, else the power of ten bringing the peak to >= 0.05 rad."""
    pose = np.column_stack([np.zeros(3), np.zeros(3), [0.0, peak, -peak / 2]])
    assert viewer.base_exaggeration(pose) == factor


def test_arm_and_tip_are_drawn_at_the_magnified_base_pose(robot, turning):
    """The links' group is keyed at the base pose times the factor, and the tip marker's last position is the
    base-frame tip turned and moved by that pose."""
    t, qs, moment, pose = turning
    vis, _ = recording_visualizer()
    anim = viewer.animation(vis, robot, t, qs, moment, fps=10, play=False, base_pose=pose, base_cm=(0.1, 0.0))
    factor = viewer.base_exaggeration(pose)
    assert factor == 100.0
    quats = _track(anim, "visuals")["quaternion"].values
    angle = 2 * np.arctan2(quats[-1][2], quats[-1][3])
    assert angle == pytest.approx(factor * pose[-1, 2], abs=1e-6)
    th, shift = factor * pose[-1, 2], factor * pose[-1, :2]
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    tip = _track(anim, "end_effector")["position"].values[-1][:2]
    np.testing.assert_allclose(tip, rot @ robot.end_effector(Q_B) + shift, atol=1e-6)
    assert _track(anim, "spacecraft")["quaternion"].values[-1] == pytest.approx(quats[-1])


def test_a_base_pose_of_the_wrong_shape_is_refused(robot, turning):
    """Base poses that are not one (x, y, theta) per sample raise a ViewerError."""
    t, qs, moment, pose = turning
    vis, _ = recording_visualizer()
    with pytest.raises(ViewerError):
        viewer.animation(vis, robot, t, qs, moment, play=False, base_pose=pose[:-1])


def test_attitude_plot_draws_each_run_in_microradians():
    """plot_attitude draws one line per run, 1e6 times its attitude, gives each peak in the axis's microradians,
    and refuses a fixed-base run."""
    arm = Arm.exact(gravity=False)
    floating = arm.with_base(FloatingBase(100.0, 10.0))
    runs = {name: simulate(floating, build_case(name, arm).trajectory, t_end=0.3) for name in ("cartesian", "joint")}
    fig = plot_attitude(runs)
    lines = fig.axes[0].get_lines()
    assert len(lines) == 2
    assert "rad" in fig.axes[0].get_ylabel() and "mu" in fig.axes[0].get_ylabel()
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    for line, run, label in zip(lines, runs.values(), labels, strict=True):
        np.testing.assert_allclose(line.get_ydata(), 1e6 * run.base_pose[:, 2])
        shown = re.search(r"= (\S+) \$\\mu\$rad", label)  # the peak in the axis's unit, microradians
        assert shown, label
        assert float(shown[1]) == pytest.approx(1e6 * np.abs(run.base_pose[:, 2]).max(), rel=1e-3)
    with pytest.raises(ValueError, match="fixed base"):
        plot_attitude({"fixed": simulate(arm, build_case("joint", arm).trajectory, t_end=0.1)})
