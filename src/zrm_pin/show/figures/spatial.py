"""The figure of the spatial arm's design search: how well conditioned the reaction-free set is around each
design's home, in 3-D, and the chosen design's ball of reaction-free lines.

:func:`plot_conditioning` draws one 3-D panel per candidate of the search
(:class:`~zrm_pin.spatial.search.Candidate`, the chosen design first): the tips of the admissible reaction-free
configurations around its home (:func:`~zrm_pin.spatial.search.conditioning_map`), relative to the home's tip [m],
each coloured by the square system ``[J; C]``'s smallest singular value there. A last panel is the chosen design's
ball check: its reaction-free straight lines of :data:`~zrm_pin.spatial.home.RADIUS` from home in the
:data:`~zrm_pin.spatial.home.DIRECTIONS` directions of :func:`~zrm_pin.spatial.home.ball_check`, every solved point
coloured the same way, an inadmissible point marked by a cross. Every panel shares one logarithmic colour scale,
on whose bar the ball check's floor :data:`~zrm_pin.spatial.home.SIGMA_FLOOR` is marked.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ._common import DPI, phrase, suptitle

if TYPE_CHECKING:
    from ...spatial.search import Candidate

__all__ = ["BALL_LINE_COLOUR", "COLOUR_MAP", "plot_conditioning"]

#: The colour map of the smallest singular value (dark: nearly singular).
COLOUR_MAP = "viridis"

#: The colour of the ball's lines drawn between their points.
BALL_LINE_COLOUR = "0.6"

#: The colour of the floor's mark on the colour bar, and of the crosses at inadmissible points.
_FLOOR_COLOUR = "tab:red"

#: Size of a plotted point [pt^2].
_POINT = 6.0


def _axis_text(c: Candidate) -> str:
    d = c.design
    return (f"axis ({', '.join(f'{v:.2f}' for v in d.axis)}), mount {d.mount:g} m, scale {d.scale:g} "
            f"({d.mass2:.3g} kg)")


def _style(ax: Any, title: str) -> None:
    ax.set_aspect("equal")
    ax.set_title(title, fontsize="small")
    ax.set_xlabel(r"$x - x_{home}$ [m]", fontsize="small")
    ax.set_ylabel(r"$y - y_{home}$ [m]", fontsize="small")
    ax.set_zlabel(r"$z - z_{home}$ [m]", fontsize="small")
    ax.tick_params(labelsize="x-small")


def plot_conditioning(candidates: Sequence[Candidate], n: int = 2000, spread: float = 0.5, seed: int = 0,
                      title: str = "") -> Figure:
    """Plot the conditioning maps of ``candidates`` around their homes and the first one's ball of lines (see the
    module).

    Args:
        candidates: Designs of the search with their homes, the chosen one first.
        n: Configurations sampled per map (:func:`~zrm_pin.spatial.search.conditioning_map`).
        spread: Their spread [rad] per reaction-free coordinate.
        seed: The samples' seed (the same for every candidate).
        title: Figure title (default: what the figure shows).

    Returns:
        The figure: one 3-D axes per candidate (its map: one scatter of the tips less the home's tip [m], the
        array the smallest singular values), then the ball's axes (a grey line per direction and one scatter of
        the solved points, in point-major order, with the singular values), then the colour bar.

    Raises:
        ValueError: No candidate.
    """
    from ...spatial.home import DIRECTIONS, RADIUS, SIGMA_FLOOR, STEPS, lines_from, sphere
    from ...spatial.kinematics import tip
    from ...spatial.search import conditioning_map

    if not candidates:
        raise ValueError("plot_conditioning takes at least one candidate of the design search")
    maps = [conditioning_map(c.design, c.home.q.tolist(), n=n, spread=spread, seed=seed) for c in candidates]
    chosen = candidates[0]
    d, home = chosen.design, chosen.home
    lines = lines_from(d, home.q, sphere(DIRECTIONS), RADIUS, STEPS)
    ball = tip(d, lines.q) - home.tip  # (points, directions, 3)
    good = lines.admissible()
    shown_sigma = [s[s > 0] for _, s in maps] + [lines.square[lines.solved & (lines.square > 0)]]
    lo = min(float(np.min(s)) for s in shown_sigma if s.size)
    hi = max(float(np.max(s)) for s in shown_sigma if s.size)
    norm = LogNorm(vmin=min(lo, SIGMA_FLOOR) / 1.5, vmax=max(hi, 2 * SIGMA_FLOOR))

    panels = len(candidates) + 1
    cols = 2
    rows = math.ceil(panels / cols)
    fig = Figure(figsize=(13.0, 5.6 * rows + 1.2), dpi=DPI, layout="constrained")
    axes = [fig.add_subplot(rows, cols, k + 1, projection="3d") for k in range(panels)]
    for ax in axes:
        ax.computed_zorder = False  # the home's star is drawn over the points
    mappable = None
    for k, (ax, c, (tips, sigma)) in enumerate(zip(axes, candidates, maps, strict=False)):
        rel = np.asarray(tips - c.home.tip, dtype=float)
        mappable = ax.scatter(rel[:, 0], rel[:, 1], rel[:, 2], c=sigma, cmap=COLOUR_MAP, norm=norm, s=_POINT,
                              depthshade=False, linewidths=0.0)
        ax.scatter([0.0], [0.0], [0.0], marker="*", s=200.0, color="black", depthshade=False,
                   edgecolors="white", zorder=5)
        which = "the chosen design" if k == 0 else f"alternative {k}"
        low = float(np.min(sigma)) if sigma.size else float("nan")
        check = c.home.check
        _style(ax, f"{which}: {_axis_text(c)}\n{len(sigma)} reaction-free configurations within {spread:g} rad, "
                   f"least sigma {low:.2g};\nits ball check: {check.admissible} of {check.directions} lines of "
                   f"{check.radius:g} m admissible, least sigma {check.square:.2g}")
    ax = axes[-1]
    for j in range(ball.shape[1]):
        keep = lines.solved[:, j]
        ax.plot(ball[keep, j, 0], ball[keep, j, 1], ball[keep, j, 2], color=BALL_LINE_COLOUR, linewidth=0.5)
    solved = lines.solved.reshape(-1)
    points = ball.reshape(-1, 3)[solved]
    mappable = ax.scatter(points[:, 0], points[:, 1], points[:, 2], c=lines.square.reshape(-1)[solved],
                          cmap=COLOUR_MAP, norm=norm, s=_POINT, depthshade=False, linewidths=0.0)
    bad = ball[~good & lines.solved]
    if bad.size:
        ax.scatter(bad[:, 0], bad[:, 1], bad[:, 2], marker="x", s=30.0, color=_FLOOR_COLOUR, depthshade=False)
    ax.scatter([0.0], [0.0], [0.0], marker="*", s=200.0, color="black", depthshade=False,
                   edgecolors="white", zorder=5)
    whole = good.all(axis=0)
    _style(ax, f"the chosen design's reaction-free lines of {RADIUS:g} m from home: {int(whole.sum())} of "
               f"{whole.size} directions admissible,\nleast sigma {float(lines.square.min()):.3g} "
               f"(the floor {SIGMA_FLOOR:g})")
    bar = fig.colorbar(mappable, ax=axes, shrink=0.7, pad=0.02)
    bar.set_label(r"smallest singular value of the square system $[J; C]$ (J in m/rad, C unit rows)")
    bar.ax.axhline(SIGMA_FLOOR, color=_FLOOR_COLOUR, linewidth=2.0)
    handles = [Line2D([], [], marker="*", markersize=11, color="black", linestyle="none",
                      label="home (its tip at the origin)"),
               Line2D([], [], marker="o", markersize=4, color=_colour(norm, home.square), linestyle="none",
                      label="a reaction-free configuration's tip, coloured by its smallest singular value"),
               Line2D([], [], color=BALL_LINE_COLOUR, linewidth=1.0,
                      label=f"a reaction-free straight line of {RADIUS:g} m from home (last panel)"),
               Line2D([], [], color=_FLOOR_COLOUR, linewidth=2.0,
                      label=f"on the bar: the floor {SIGMA_FLOOR:g} a line must keep")]
    if bad.size:
        handles.append(Line2D([], [], marker="x", color=_FLOOR_COLOUR, linestyle="none",
                              label="a point of a line that is not admissible"))
    fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize="small")
    suptitle(fig, title or "The design search's conditioning: " + phrase("the reaction-free tips around each "
                                                                         "design's home") + " in 3-D, coloured by "
             + phrase("the square system's smallest singular value"))
    return fig


def _colour(norm: LogNorm, value: float) -> tuple[float, float, float]:
    """Return the colour map's RGB colour of ``value`` on the scale ``norm``."""
    from matplotlib import colormaps

    r, g, b, _ = colormaps[COLOUR_MAP](float(norm(value)))
    return (r, g, b)
