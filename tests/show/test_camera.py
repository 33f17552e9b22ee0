"""Tests of zrm_pin.show.camera: the camera looks down -z with y up, and the drawing is centred on what is framed,
through a meshcat window that records."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.show import scene
from zrm_pin.show.camera import FOV_DEG
from zrm_pin.show.links import Links
from zrm_pin.show.scene import ROOT

from .support import matrix, recording_visualizer, visual_placements

Q = np.array([1.75, 2.95, 3.90])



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
