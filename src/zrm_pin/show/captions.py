"""The text of a scene: a caption wrapped between words into a few lines, and lines of text rendered as a PNG plate.

:func:`caption_lines` wraps the caption drawn above an arm (at most :data:`CAPTION_LINES` lines, a longer one cut
at a word with an ellipsis); :func:`label_png` renders lines of dark text on white, one font size for all, as the
texture of a plate in the scene (:class:`~zrm_pin.show.scene.Scene`: the caption, the moment bar's label).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from typing import Any

__all__ = ["CAPTION_LINES", "caption_lines", "label_png"]

#: Most lines of a caption; the rest of a longer one is cut at a word, and the last line ends with an ellipsis.
CAPTION_LINES = 3


def caption_lines(text: str, chars: int) -> list[str]:
    """Return a caption as the lines drawn: wrapped between words at ``chars`` characters, at most
    :data:`CAPTION_LINES` lines (a longer caption is cut at a word and ends with an ellipsis); none if empty."""
    import textwrap

    lines = textwrap.wrap(" ".join(str(text).split()), chars, break_on_hyphens=False)
    if len(lines) > CAPTION_LINES:
        last = textwrap.shorten(" ".join(lines[CAPTION_LINES - 1:]), chars, placeholder=" \u2026")
        lines = [*lines[:CAPTION_LINES - 1], last]
    return lines


def _font_size(lines: Sequence[str], width: int, line_height: int) -> int:
    """Return the font size [px] of text lines on a plate ``width`` px wide: 0.6 of ``line_height``, shrunk until
    the longest line fits (never below 8 px)."""
    from PIL import Image, ImageDraw, ImageFont

    draw = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    size = int(line_height * 0.6)
    room = width - 16
    try:
        while size > 8:
            longest = max((draw.textlength(line, font=ImageFont.load_default(size=size)) for line in lines), default=0)
            if longest <= room:
                break
            size = max(8, int(size * min(0.95, room / longest)))
    except TypeError:  # Pillow < 10.1: a small bitmap font, of one size
        return 11
    return size


def label_png(lines: Sequence[str], width: int = 1024, height: int = 64, centre: bool = False,
               rows: int | None = None) -> bytes:
    """Render lines of dark text on white as a PNG, ``rows`` lines tall (default: as many as given, the text at the
    top), one font size for all (see :func:`_font_size`)."""
    from PIL import Image, ImageDraw, ImageFont

    rows = max(rows or len(lines), 1)
    img = Image.new("RGB", (width, height), (255, 255, 255))
    draw = ImageDraw.Draw(img)
    pitch = height / rows
    size = _font_size(lines, width, int(pitch))
    try:
        font: Any = ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1
        font = ImageFont.load_default()
    for i, line in enumerate(lines):
        y = int(pitch * (i + 0.5))
        if centre:
            draw.text((width // 2, y), line, fill=(20, 20, 20), font=font, anchor="mm")
        else:
            draw.text((8, y), line, fill=(20, 20, 20), font=font, anchor="lm")
    out = io.BytesIO()
    img.save(out, format="PNG")
    return out.getvalue()
