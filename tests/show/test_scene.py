"""Tests of zrm_pin.show.scene: the overlay, camera and moment bar, through a meshcat window that records."""

from __future__ import annotations

import meshcat.animation
import meshcat.path
import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.errors import ViewerError
from zrm_pin.model.robot import load_robot
from zrm_pin.show import scene
from zrm_pin.show.links import Links
from zrm_pin.show.scene import FOV_DEG, ROOT, Scene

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


def test_camera_looks_down_minus_z_with_y_up_and_the_bar_below_the_arm(robot):
    """The camera is on the z axis, tilted 1 degree to fix y up, looking at the plane; the bar is below E and O."""
    vis, window = recording_visualizer()
    scene.draw_robot(vis, robot, Q)
    position = window.last("set_property", "/Cameras/default/rotated/<object>", "position")["value"]
    x, y_up, z = position  # three.js axes: (x, y, z) is meshcat's (x, -z, y)
    assert x == 0.0 and y_up > 0 and np.degrees(np.arctan2(z, y_up)) == pytest.approx(1.0)
    assert window.last("set_property", "/Cameras/default/rotated/<object>", "fov")["value"] == FOV_DEG
    for hidden in ("/Grid", "/Axes", "/Background"):
        assert window.last("set_property", hidden, "visible")["value"] is False
    bar_y = matrix(window.last("set_transform", f"/meshcat/{ROOT}/base_moment"))[1, 3]
    lowest = min(m[1, 3] for m in visual_placements(robot, Q).values())
    assert bar_y < min(lowest, robot.end_effector(Q)[1], 0.0)


def test_the_drawing_is_centred_on_the_framed_motion(robot):
    """The scene root is shifted left by the middle of the links' x range over the frame, and down into the picture."""
    vis, window = recording_visualizer()
    frame = np.array([Q, Q + [0.5, 0.5, 0.5]])
    scene.draw_robot(vis, robot, Q, frame=frame)
    shift = matrix(window.last("set_transform", f"/meshcat/{ROOT}"))[:3, 3]
    xmin, xmax, ymin, ymax = Links(robot).extent(frame)
    assert shift[0] == pytest.approx(-(xmin + xmax) / 2, abs=1e-12)
    assert -shift[1] < (ymin + ymax) / 2 and shift[2] == 0.0  # lowered: the bar and label are below the arm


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


#: A caption as long as a title may be (200 characters), the way `zrm view` titles a floating-base case.
LONG_CAPTION = ("cartesian: straight Cartesian line, minimum-norm joint rates (b from 2.4000 to 2.3187 rad, quintic "
                "1.5 s); floating base, peak attitude 0.00366 rad, drawn x10; peak |n_z| = 0.484 N m, and so on and on")


def _caption_font_px(window, drawn: Scene, height_px: int = 600) -> float:
    """Return the caption's font height on screen [px] in a window ``height_px`` tall: the texture's font size
    scaled by the plate's width on screen, from the camera distance the scene sent."""
    distance = np.linalg.norm(window.last("set_property", "/Cameras/default/rotated/<object>", "position")["value"])
    px_per_m = height_px / (2 * distance * np.tan(np.radians(FOV_DEG / 2)))
    layout = drawn._layout
    texture_h = max(16, int(round(1024 * layout.caption_h / layout.caption_w)))
    font = scene._font_size(drawn.caption_lines, 1024, int(texture_h / layout.rows))
    return font * layout.caption_w * px_per_m / 1024


def test_a_long_caption_wraps_into_few_lines_of_readable_text(robot):
    """A 200-character caption is drawn in at most CAPTION_LINES lines, each within the plate's characters, cut at
    words (an ellipsis where the text goes on), in text at least 11 px tall at the default 800 x 600 window, the same
    size as a short caption's."""
    assert len(LONG_CAPTION) == 200
    vis, window = recording_visualizer()
    drawn = scene.draw_robot(vis, robot, Q, caption=LONG_CAPTION)
    lines = drawn.caption_lines
    assert 2 <= len(lines) <= scene.CAPTION_LINES
    assert all(len(line) <= drawn._layout.caption_chars for line in lines)
    words = " ".join(lines).removesuffix(" \u2026").split()
    assert words == LONG_CAPTION.split()[:len(words)]
    assert (words == LONG_CAPTION.split()) != lines[-1].endswith("\u2026")
    long_px = _caption_font_px(window, drawn)
    assert long_px >= 11
    vis, window = recording_visualizer()
    short = scene.draw_robot(vis, robot, Q, caption="joint: peak |n_z| = 0.285 N m")
    assert len(short.caption_lines) == 1
    assert _caption_font_px(window, short) == pytest.approx(long_px, rel=0.15)
    plate = window.last("set_object", f"/meshcat/{ROOT}/caption")["object"]["geometries"][0]
    assert plate["height"] == pytest.approx(short._layout.caption_line_h)  # one line, one line's height
