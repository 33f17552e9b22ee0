"""Tests of zrm_pin.show.captions: a long caption wraps into few lines of readable text, as drawn in a scene."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.show import captions, scene
from zrm_pin.show.camera import FOV_DEG
from zrm_pin.show.scene import ROOT, Scene

from .support import recording_visualizer

Q = np.array([1.75, 2.95, 3.90])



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
    font = captions._font_size(drawn.caption_lines, 1024, int(texture_h / layout.rows))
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
