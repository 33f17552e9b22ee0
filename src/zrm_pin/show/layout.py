"""Where the overlay of one arm sits: its moment bar and label below it, its caption above, and the box framed.

:class:`Layout` places them for the arm's x-y bounding box [m]: the bar and its label below the arm, the caption's
plate above it (its line height a fixed fraction of the drawing's size, :data:`CAPTION_LINE`, so that text keeps
one size on screen), and :data:`HEADROOM` above all; :class:`~zrm_pin.show.scene.Scene` draws there.

Units: lengths [m].
"""

from __future__ import annotations

__all__ = ["CAPTION_CHAR", "CAPTION_LINE", "CAPTION_WIDTH", "HEADROOM", "Layout"]

#: Empty room left above the drawing, as a fraction of its height (where a page puts its text).
HEADROOM = 0.12

#: Height of one caption line, as a fraction of the drawing's size (the larger of its height and 3/4 of its
#: width, what the camera frames): the text keeps one size on screen, whatever the caption's length.
CAPTION_LINE = 1 / 18

#: Width of one caption character, as a fraction of a line's height (the font is 0.6 of the line): a caption
#: wraps between words at the characters that fit its width.
CAPTION_CHAR = 0.36

#: Widest caption of an arm drawn alone, as a multiple of the drawing's size (wider than a narrow arm).
CAPTION_WIDTH = 1.1


class Layout:
    """Where one arm's moment indicator, its label and its caption sit, for the arm's x-y bounding box [m].

    Args:
        box: The arm's own x-y box over its frame [m].
        alone: The arm is drawn alone (its caption may be wider than the arm, :data:`CAPTION_WIDTH`), not
            beside others (its caption is as wide as the arm).

    Attributes:
        box: The x-y box (xmin, xmax, ymin, ymax) framed for the arm, in its own frame [m]: everything
            drawn, and :data:`HEADROOM` above it.
        caption_line_h: The height of one caption line [m] (:data:`CAPTION_LINE` of the drawing's size).
        caption_chars: The characters of one caption line (:data:`CAPTION_CHAR`).
        rows: The caption plate's height in lines (0: no caption).
    """

    def __init__(self, box: tuple[float, float, float, float], alone: bool = True) -> None:
        xmin, xmax, ymin, ymax = box
        w = max(xmax - xmin, 0.2)
        self.bar_half = 0.4 * w
        self.bar_x = (xmin + xmax) / 2
        self.bar_y = ymin - 0.08 * w - 0.03
        self.label_y = self.bar_y - 0.05
        self.label_w = 0.9 * w
        self.label_h = self.label_w / 16
        self._bottom = self.label_y - self.label_h
        size = max(ymax - self._bottom, 0.75 * w)
        self.caption_w = max(w, CAPTION_WIDTH * size) if alone else w
        self.set_line(size * CAPTION_LINE)
        half = max(w, self.caption_w) / 2
        self._x = (min(xmin, self.bar_x - half), max(xmax, self.bar_x + half))
        self.set_caption(0, ymax + 0.03)

    def set_line(self, height: float) -> None:
        """Make one caption line ``height`` [m] tall, and so :attr:`caption_chars` characters long."""
        self.caption_line_h = height
        self.caption_chars = max(12, int(self.caption_w / (CAPTION_CHAR * height)))

    def set_caption(self, rows: int, bottom: float) -> None:
        """Make the caption ``rows`` lines tall, its lower edge at ``bottom`` [m], and frame the box up to it (and
        the headroom)."""
        self.rows = rows
        self.caption_h = self.caption_line_h * max(rows, 1)
        self.caption_bottom = bottom
        self.caption_y = bottom + self.caption_h / 2
        top = bottom + self.caption_h if rows else bottom - 0.03
        self.box = (*self._x, self._bottom, top + HEADROOM * (top - self._bottom))
