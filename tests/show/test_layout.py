"""Tests of zrm_pin.show.layout: the framed box holds the arm, the bar and label below it and the caption above."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.show.layout import CAPTION_CHAR, CAPTION_LINE, HEADROOM, Layout


@pytest.mark.parametrize("alone", [True, False])
def test_the_box_frames_the_arm_with_the_bar_below_and_the_caption_above(alone):
    """On random arm boxes, the framed box holds the arm's box and the bar's half-length either side of its middle,
    the label is below the bar and the bar below the arm, the caption plate sits above the arm inside the box, and
    HEADROOM of the height is left above the caption."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        xmin, ymin = rng.uniform(-1.5, 0.5, 2)
        box = (xmin, xmin + rng.uniform(0.0, 2.0), ymin, ymin + rng.uniform(0.0, 2.0))
        layout = Layout(box, alone=alone)
        rows = int(rng.integers(1, 4))
        layout.set_caption(rows, box[3] + 0.03)
        x0, x1, y0, y1 = layout.box
        assert x0 <= box[0] and box[1] <= x1 and y0 < box[2] and box[3] < y1
        assert x0 <= layout.bar_x - layout.bar_half and layout.bar_x + layout.bar_half <= x1
        assert y0 < layout.label_y < layout.bar_y < box[2]
        assert layout.caption_h == pytest.approx(rows * layout.caption_line_h)
        top = layout.caption_bottom + layout.caption_h
        assert box[3] < layout.caption_bottom < top < y1
        assert y1 == pytest.approx(top + HEADROOM * (top - y0))


def test_a_line_height_sets_the_characters_of_a_caption_line():
    """A caption line is CAPTION_LINE of the drawing's size tall by default, and as many characters long as fit its
    plate at CAPTION_CHAR of a line's height each (at least 12); another line height rewraps it."""
    layout = Layout((0.0, 1.0, 0.0, 1.0))
    size = max(1.0 - (layout.label_y - layout.label_h), 0.75)
    assert layout.caption_line_h == pytest.approx(size * CAPTION_LINE)
    for height in (0.01, 0.05, 0.5, 5.0):
        layout.set_line(height)
        assert layout.caption_line_h == height
        assert layout.caption_chars == max(12, int(layout.caption_w / (CAPTION_CHAR * height)))
