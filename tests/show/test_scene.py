"""Tests of zrm_pin.show.scene: the overlay and the moment bar, the arm placed live and in animation frames, through a
meshcat window that records."""

from __future__ import annotations

import meshcat.animation
import meshcat.path
import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.errors import ViewerError
from zrm_pin.model.robot import load_robot
from zrm_pin.show import scene
from zrm_pin.show.scene import ROOT, Scene

from .support import children, matrix, recording_visualizer, visual_placements

Q = np.array([1.75, 2.95, 3.90])


def test_set_configuration_moves_the_links_and_the_end_effector_ball(robot):
    """set_configuration puts every visual at Pinocchio's placement for q, and the magenta ball at E."""
    vis, window = recording_visualizer()
    scene.draw_robot(vis, robot)
    q = Q + [0.3, -0.2, 0.1]
    scene.set_configuration(vis, robot, q)
    for name, expected in visual_placements(robot, q).items():
        got = matrix(window.last("set_transform", f"/meshcat/{ROOT}/visuals/{name}"))
        np.testing.assert_allclose(got, expected, atol=1e-12)
    ee = matrix(window.last("set_transform", f"/meshcat/{ROOT}/end_effector"))[:2, 3]
    np.testing.assert_allclose(ee, robot.end_effector(q), atol=1e-12)


@pytest.mark.parametrize(("moment", "scale_x"), [(0.5, 0.5), (-0.25, -0.25), (3.0, 1.0), (-3.0, -1.0), (0.0, 1e-6)])
def test_moment_bar_grows_right_for_positive_and_clips_at_the_end_ticks(robot, moment, scale_x):
    """The bar's x scale is moment / scale, clipped to [-1, 1], never exactly zero (three.js must invert it)."""
    vis, window = recording_visualizer()
    scene.draw_robot(vis, robot, moment_scale=1.0)
    scene.set_base_moment(vis, moment)
    value = window.last("set_property", f"/meshcat/{ROOT}/base_moment/bar", "scale")["value"]
    assert value == pytest.approx([scale_x, 1.0, 1.0])
    if moment:
        scene.set_base_moment(vis, moment, scale=2 * abs(moment))
        half = window.last("set_property", f"/meshcat/{ROOT}/base_moment/bar", "scale")["value"]
        assert half == pytest.approx([np.sign(moment) * 0.5, 1.0, 1.0])


def test_label_gives_the_scale(robot):
    """The label under the bar is a PNG texture, and the scene remembers the scale it shows."""
    vis, window = recording_visualizer()
    drawn = scene.draw_robot(vis, robot, moment_scale=0.02)
    label = window.last("set_object", f"/meshcat/{ROOT}/label")["object"]
    assert label["images"][0]["url"].startswith("data:image/png;base64,")
    assert drawn.scale == 0.02 and Scene.drawn_in(vis) is drawn


def test_an_arm_is_drawn_like_its_robot():
    """draw_robot takes an Arm, draws its robot, and set_configuration accepts either the arm or its robot."""
    arm = Arm.exact()
    vis, window = recording_visualizer()
    drawn = scene.draw_robot(vis, arm)
    assert drawn.robot is arm.robot
    scene.set_configuration(vis, arm, Q)
    scene.set_configuration(vis, arm.robot, Q, base_moment=0.1)
    ee = matrix(window.last("set_transform", f"/meshcat/{ROOT}/end_effector"))[:2, 3]
    np.testing.assert_allclose(ee, arm.robot.end_effector(Q), atol=1e-12)


def test_placing_into_an_animation_frame_keys_the_ball_and_the_bar(robot):
    """Scene.place and show_moment into a meshcat animation frame key E's ball and the bar there, not live."""
    vis, window = recording_visualizer()
    drawn = scene.draw_robot(vis, robot)
    anim = meshcat.animation.Animation()
    sent = len(window.commands)
    with anim.at_frame(vis, 7) as frame:
        ee = drawn.place(Q, into=frame)
        drawn.show_moment(-0.5, into=frame)
    assert len(window.commands) == sent
    ball = anim.clips[meshcat.path.Path(("meshcat", ROOT, "end_effector"))].tracks["position"]
    assert ball.frames == [7] and ball.values[0] == pytest.approx(list(ee))
    np.testing.assert_allclose(ee[:2], robot.end_effector(Q), atol=1e-12)
    bar = anim.clips[meshcat.path.Path(("meshcat", ROOT, "base_moment", "bar"))].tracks["scale"]
    assert bar.values == [[-0.5, 1.0, 1.0]]


def test_not_drawn_or_another_robot_is_an_error(robot):
    """Moving or showing a moment in a visualizer where this robot is not drawn says to call draw_robot first."""
    vis, _ = recording_visualizer()
    with pytest.raises(ViewerError, match=r"call draw_robot\(vis, robot\) first"):
        scene.set_configuration(vis, robot, Q)
    with pytest.raises(ViewerError, match=r"call draw_robot\(vis, robot\) first"):
        scene.set_base_moment(vis, 0.1)
    scene.draw_robot(vis, robot)
    with pytest.raises(ViewerError, match=r"call draw_robot\(vis, robot\) first"):
        scene.set_configuration(vis, load_robot(), Q)


def test_bad_inputs_are_one_line_viewer_errors_and_start_no_server(robot):
    """No visualizer, bad angles, scale or moment: a one-line ViewerError, and no meshcat server is started."""
    before = children()
    vis, _ = recording_visualizer()
    calls = [lambda: scene.draw_robot(None, robot), lambda: scene.draw_robot("vis", robot),
             lambda: scene.draw_robot(vis, robot, [1.0, 2.0]), lambda: scene.draw_robot(vis, robot, moment_scale=0),
             lambda: scene.draw_robot(vis, robot, frame=np.full((2, 3), np.nan)),
             lambda: scene.draw_robot(vis, "robot")]
    for call in calls:
        with pytest.raises(ViewerError) as info:
            call()
        assert "\n" not in str(info.value)
    scene.draw_robot(vis, robot)
    for call in [lambda: scene.set_base_moment(vis, np.nan), lambda: scene.set_base_moment(vis, 0.1, scale=-1),
                 lambda: scene.set_configuration(vis, robot, [np.inf, 0, 0])]:
        with pytest.raises(ViewerError):
            call()
    assert children() <= before


@pytest.mark.parametrize("root", ["zrm\nmotion0", "other", "zrm/", None, 42])
def test_a_bad_root_is_one_line_naming_the_paths_to_give(robot, root):
    """A root outside zrm (or not text) is a one-line ViewerError that gives the valid paths without Python quotes."""
    vis, window = recording_visualizer()
    with pytest.raises(ViewerError, match=r"is not a meshcat path inside zrm; give zrm or e\.g\. zrm/motion0$") as info:
        scene.Scene(vis, robot, [Q], 1.0, root=root)
    assert "\n" not in str(info.value) and "None" not in str(info.value) and window.commands == []
