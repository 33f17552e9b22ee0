"""What the figure tests read from a drawn figure: its legends and their handles, colours, texts kept inside,
legends off the data, and its width in pixels."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from PIL import Image

from zrm_pin.show.figures import DPI, save_png


def rendered(fig: Figure) -> Figure:
    FigureCanvasAgg(fig).draw()
    return fig


def legends_of(fig: Figure):
    return [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)


def handles_of(fig: Figure):
    return [h for legend in legends_of(fig) for h in legend.legend_handles]


def assert_texts_inside(fig: Figure) -> None:
    """Every title, axis label and legend lies inside the figure (nothing cut at an edge)."""
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    texts = [t for t in ([fig._suptitle] if fig._suptitle is not None else [])]
    for ax in fig.axes:
        texts += [ax.title, ax._left_title, ax.xaxis.label, ax.yaxis.label]
    items = [t for t in texts if t.get_text()] + legends_of(fig)
    assert items
    for item in items:
        ext = item.get_window_extent(renderer)
        assert box.x0 - 0.5 <= ext.x0 and ext.x1 <= box.x1 + 0.5, f"{item} cut left/right: {ext} vs {box}"
        assert box.y0 - 0.5 <= ext.y0 and ext.y1 <= box.y1 + 0.5, f"{item} cut top/bottom: {ext} vs {box}"


def assert_legends_off_the_data(fig: Figure) -> None:
    """No legend overlaps the data area of any axes."""
    renderer = fig.canvas.get_renderer()
    for legend in legends_of(fig):
        ext = legend.get_window_extent(renderer)
        for ax in fig.axes:
            assert not ext.overlaps(ax.bbox), "a legend covers the data of an axes"


def assert_wide(fig: Figure, tmp_path) -> None:
    """At the default size and DPI the figure, and the PNG save_png writes, are at least 1600 px wide."""
    assert fig.get_figwidth() * DPI >= 1600
    save_png(fig, tmp_path / "f.png")
    with Image.open(tmp_path / "f.png") as img:
        assert img.width >= 1600
        assert img.width == pytest.approx(fig.get_figwidth() * DPI, abs=1)


def rgb_of(artist) -> tuple[float, ...]:
    colour = artist.get_facecolor() if isinstance(artist, Patch) else artist.get_color()
    return tuple(np.round(to_rgb(colour), 3))

