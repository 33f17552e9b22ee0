"""The planning figures: the paper's Figs. 3 and 4 remade with matplotlib.

* :func:`plot_reach` (Fig. 3): ``q1`` [rad] against the pose constant ``b``
  [rad] over each point's self-motion, with the common ``b`` range shaded.
* :func:`plot_workspace` (Fig. 4): the reactionless workspace of one plane in
  the Cartesian plane [m], with optional labelled points.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, PathPatch
from matplotlib.path import Path as MplPath
from numpy.typing import ArrayLike

from ...planning.reach import reach
from ...planning.selfmotion import self_motion
from ...planning.workspace import Workspace
from ._common import axes_of, entry, legend_outside

if TYPE_CHECKING:
    from ...arm import Arm

__all__ = ["plot_reach", "plot_workspace"]

#: Colours of the start and goal points (Fig. 3).
_COLORS = ("tab:blue", "tab:red")

#: Colours of the workspace's pieces (Fig. 4), by piece index.
_PIECE_COLOURS = ("tab:green", "tab:purple", "tab:orange", "tab:cyan", "tab:olive", "tab:pink")

#: Line style of each self-motion branch (Fig. 3).
_BRANCH_STYLES = {"elbow+": ("-", "solid"), "elbow-": ("--", "dashed")}


def _intervals(intervals: Sequence[tuple[float, float]]) -> str:
    return ", ".join(f"[{lo:.3f}, {hi:.3f}]" for lo, hi in intervals)


def plot_reach(
    arm: Arm, start: ArrayLike, goal: ArrayLike, ax: Axes | None = None, b_mark: float | None = None,
) -> Figure:
    """Plot feasible ``q1`` against ``b`` for two points, common ``b`` range shaded (Fig. 3).

    Colour tells the point (blue start, red goal), line style the branch (solid elbow+,
    dashed elbow-; a branch with no admissible configuration of either point is not drawn, and the
    legend says so); grey shades the planes on which a reactionless motion joins the points,
    hatching the common planes on which none does (the points lie in pieces apart), blue the start
    q1 from which the goal is reachable. The legend, right of the axes, lists only what is drawn.

    Args:
        arm: The arm (parameters and joint limits).
        start: Start point (x, y) [m].
        goal: Goal point (x, y) [m].
        ax: Axes to draw into (a new figure if None).
        b_mark: Optional plane to mark with a vertical line [rad] (e.g. 2.4).
    """
    fig, ax = axes_of(ax, (9.6, 5.4))
    r = reach(arm, start, goal)
    points: list[Artist] = []
    branches: set[str] = set()
    missing = []
    for point, color, name in ((r.start, _COLORS[0], "start"), (r.goal, _COLORS[1], "goal")):
        pieces = self_motion(arm, point)
        for piece in pieces:
            ax.plot(piece.b, piece.q[:, 0], _BRANCH_STYLES[piece.branch][0], color=color, lw=1.8)
            branches.add(piece.branch)
        label = f"{name} ({point[0]:.2f}, {point[1]:.2f}) m"
        if pieces:
            points.append(Patch(color=color, label=label))
        else:
            missing.append(label)
    styles: list[Artist] = [Line2D([], [], color="k", ls=style, lw=1.8, label=f"{word}: {branch} branch")
                            for branch, (style, word) in _BRANCH_STYLES.items() if branch in branches]
    absent = [branch for branch in _BRANCH_STYLES if branch not in branches]
    if branches and absent:  # say why the other branch is not drawn, with no line style of its own
        styles.append(Patch(color="none", label=f"no {' or '.join(absent)} branch: neither point\n"
                            "has one within the joint limits"))
    shades: list[Artist] = []
    for intervals, style, label in (
            (r.connected_b, {"color": "0.8", "alpha": 0.6}, "b where a motion joins them"),
            (r.separated_b, {"facecolor": "none", "edgecolor": "0.6", "hatch": "//", "lw": 0.0},
             "b common to both, no motion (pieces apart)")):
        for i, (lo, hi) in enumerate(intervals):
            span = ax.axvspan(lo, hi, zorder=0, **style)  # type: ignore[arg-type]
            if i == 0:
                span.set_label(entry(label, f"{_intervals(intervals)} rad"))
                shades.append(span)
    for i, (lo, hi) in enumerate(r.q1_start):
        span = ax.axhspan(lo, hi, color=_COLORS[0], alpha=0.12, zorder=0)
        if i == 0:
            span.set_label(entry("start q1 from which the goal is reachable", f"{_intervals(r.q1_start)} rad"))
            shades.append(span)
    if b_mark is not None:
        shades.append(ax.axvline(float(b_mark), color="k", lw=0.8, ls=":", label=f"plane b = {float(b_mark):g} rad"))
    if missing:
        ax.text(0.02, 0.98, "\n".join(f"{m}: no admissible configuration" for m in missing),
                transform=ax.transAxes, va="top", fontsize="small")
    ax.set_xlabel("pose constant b [rad]")
    ax.set_ylabel(r"$q_1$ [rad]")
    ax.set_title("Range of $q_1$ and pose constants b for two (x, y) points (Fig. 3)")
    ax.grid(True, alpha=0.3)
    legend_outside(ax, points + styles + shades)
    return fig


def plot_workspace(
    ws: Workspace, ax: Axes | None = None,
    points: Mapping[str, Sequence[float]] | Sequence[Sequence[float]] | None = None,
) -> Figure:
    """Plot the reactionless workspace of a plane (Fig. 4), one colour per connected piece.

    Two points are joined by a reactionless motion on this plane when one piece reaches both (pieces may
    overlap: a point can be reached in several of them). Each piece is filled in its colour and outlined,
    its area and the estimated error in the legend.

    Args:
        ws: Workspace from :func:`zrm_pin.planning.workspace.workspace`.
        ax: Axes to draw into (a new figure if None).
        points: Points to mark, either ``{"A": (x, y), ...}`` or a list of (x, y) [m]; the legend says
            which pieces reach each.
    """
    fig, ax = axes_of(ax, (10.0, 7.5))
    handles: list[Artist] = []
    for wp in ws.pieces:
        colour = _PIECE_COLOURS[wp.index % len(_PIECE_COLOURS)]
        for poly in getattr(wp.region, "geoms", [wp.region]):
            patch = PathPatch(_polygon_path(poly), facecolor=colour, edgecolor=colour, alpha=0.45, lw=1.0)
            ax.add_patch(patch)
        handles.append(Patch(facecolor=colour, edgecolor=colour, alpha=0.45,
                             label=f"piece {wp.label}: {wp.area:.4f} $\\pm$ {wp.area_error:.1e} m$^2$"))
    handles += ax.plot(0, 0, "k+", ms=10, label="base axis O")
    if points is not None:
        items = list(points.items() if isinstance(points, Mapping) else ((None, p) for p in points))
        for name, (x, y) in items:
            reached = [wp.label for wp, hit in zip(ws.pieces, ws.pieces_of((x, y)), strict=True) if hit]
            where = f"in piece {', '.join(reached)}" if reached else "outside"
            text = f"{name} ({x:.2f}, {y:.2f}) m" if name else f"({x:.2f}, {y:.2f}) m"
            handles += ax.plot(x, y, "o", ms=7, mec="k", label=f"{text}: {where}")
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"Reactionless workspace of b = {ws.b:g} rad (Fig. 4): {ws.area:.4f} $\\pm$ {ws.area_error:.1e} m$^2$")
    ax.grid(True, alpha=0.3)
    legend = legend_outside(ax, handles)
    legend.set_title("a motion joins points of one piece")
    return fig


def _polygon_path(poly: Any) -> MplPath:
    """Return a matplotlib path of a shapely polygon with its holes (outer ring counter-clockwise, holes clockwise)."""
    import shapely

    poly = shapely.orient_polygons(poly)
    rings = [np.asarray(poly.exterior.coords)] + [np.asarray(r.coords) for r in poly.interiors]
    verts = np.concatenate(rings)
    codes = np.concatenate([[MplPath.MOVETO] + [MplPath.LINETO] * (len(r) - 2) + [MplPath.CLOSEPOLY] for r in rings])
    return MplPath(verts, codes)
