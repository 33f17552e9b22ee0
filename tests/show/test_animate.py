"""Tests of zrm_pin.show.animate's own bounds (its animations are tested through the viewer's names)."""

from __future__ import annotations

import pytest

from zrm_pin.errors import ViewerError
from zrm_pin.show import animate


def test_the_frame_bound_is_kept_at_its_edge():
    """A motion of exactly MAX_FRAMES frames is taken, one frame more is refused, for one arm and for two."""
    fps = 30.0
    last = (animate.MAX_FRAMES - 1) / fps  # frames 0 .. MAX_FRAMES - 1
    assert len(animate._frame_times(last, fps)) == animate.MAX_FRAMES
    with pytest.raises(ViewerError, match=rf"at most {animate.MAX_FRAMES} frames"):
        animate._frame_times(last + 1 / fps, fps)
    half = (animate.MAX_FRAMES // 2 - 1) / fps
    assert len(animate._frame_times(half, fps, arms=2)) * 2 == animate.MAX_FRAMES
    with pytest.raises(ViewerError, match=r"2 arms"):
        animate._frame_times(half + 1 / fps, fps, arms=2)
