"""What every figure of :mod:`zrm_pin.show.figures` shares: its resolution, the colour of each link set, legends
outside the data, wrapped titles and legend entries, and the PNG writer.

* :data:`DPI`: the resolution of the figures and of :func:`save_png` [dots per inch];
* :func:`axes_of`: the axes to draw into (a new constrained figure when none is given);
* :func:`set_colour`: the RGB colour of link set 1, 2 or 3 (:data:`zrm_pin.model.urdf.SET_COLOURS`);
* :func:`legend_outside`: a legend right of its axes, or below them, outside the data;
* :func:`phrase`, :func:`suptitle`, :func:`entry`: titles wrapped to the figure's width between phrases, and
  legend entries whose values go on a line of their own when long;
* :func:`save_png`: a figure written as PNG atomically, the same bytes on every run.
"""

from __future__ import annotations

import io
import os
import textwrap
from collections.abc import Sequence

from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.legend import Legend

from ...files import write_atomic
from ...model.urdf import SET_COLOURS

__all__ = ["DPI", "axes_of", "entry", "legend_outside", "phrase", "save_png", "set_colour", "suptitle"]

#: Resolution of the figures and of :func:`save_png` [dots per inch]; the default sizes give >= 1600 px across.
DPI = 200

#: Characters of a wrapped title per inch of figure width (12 pt text is about 11).
_TITLE_CHARS_PER_INCH = 9

#: Longest line of a legend entry before it wraps [characters].
_LEGEND_CHARS = 50


def axes_of(ax: Axes | None, size: tuple[float, float]) -> tuple[Figure, Axes]:
    """Return ``ax`` and its figure, or a new figure of ``size`` [in] at :data:`DPI` and its one axes."""
    if ax is not None:
        fig = ax.get_figure()
        assert isinstance(fig, Figure)
        return fig, ax
    fig = Figure(figsize=size, dpi=DPI, layout="constrained")
    return fig, fig.add_subplot()


def set_colour(group: int) -> tuple[float, float, float]:
    """Return the RGB colour of link set ``group`` (1, 2, 3: the links turning with q1, q2, q3)."""
    r, g, b, _ = SET_COLOURS[group]
    return (r, g, b)


def legend_outside(ax: Axes, handles: Sequence[Artist] | None = None, below: bool = False) -> Legend:
    """Put the legend of ``ax`` right of it, or ``below`` it (in two columns), outside the data (constrained
    layout makes room)."""
    if handles is None:
        handles = ax.get_legend_handles_labels()[0]
    if below:
        return ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.08), borderaxespad=0.0,
                         fontsize="small", ncols=2)
    return ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                     fontsize="small")


def phrase(text: str) -> str:
    """Return ``text`` as one phrase that a wrapped title never breaks (its spaces made non-breaking)."""
    return text.replace(" ", "\u00a0")


def suptitle(fig: Figure, title: str) -> None:
    """Give the figure a title wrapped to its width (never cut at the edges); each line of ``title`` wraps on
    its own, and a :func:`phrase` stays whole."""
    if title:
        width = max(20, int(fig.get_figwidth() * _TITLE_CHARS_PER_INCH))
        fig.suptitle("\n".join(textwrap.fill(line, width=width, break_long_words=False)
                               for line in title.split("\n")))


def entry(what: str, values: str) -> str:
    """Return a legend entry ``what: values``, the values on a line of their own if it is long."""
    one = f"{what}: {values}"
    return one if len(one) <= _LEGEND_CHARS else f"{what}:\n{values}"


def save_png(fig: Figure, path: str | os.PathLike[str], dpi: int = DPI) -> None:
    """Write a figure as PNG atomically (a temporary file, then a rename), at ``dpi`` [dots per inch].

    The file holds the pixels and the resolution only, no text chunk (matplotlib's default
    ``Software`` names its version): the same figure gives the same bytes on every run.
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    write_atomic(path, buf.getvalue())
