"""The paper's Figs. 3 and 4 remade with matplotlib (no pyplot state, Agg-safe).

* :func:`plot_reach` (Fig. 3): ``q1`` [rad] against the pose constant ``b``
  [rad] over each point's self-motion, with the common ``b`` range shaded.
* :func:`plot_workspace` (Fig. 4): the reactionless workspace of one plane in
  the Cartesian plane [m], with optional labelled points.

Both return a :class:`matplotlib.figure.Figure`; pass ``ax`` to draw into an
existing axes instead. Save with ``fig.savefig(path)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from .kinematics import DEFAULT_LIMITS, Limits, self_motion
from .parameters import Params
from .planning import Workspace, reach

__all__ = ["plot_reach", "plot_workspace"]

_COLORS = ("tab:blue", "tab:red")


def _axes(ax: Axes | None, size: tuple[float, float]) -> tuple[Figure, Axes]:
    if ax is not None:
        fig = ax.get_figure()
        assert isinstance(fig, Figure)
        return fig, ax
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()


def plot_reach(
    params: Params, start: ArrayLike, goal: ArrayLike, limits: Limits = DEFAULT_LIMITS,
    ax: Axes | None = None, b_mark: float | None = None,
) -> Figure:
    """Plot feasible ``q1`` against ``b`` for two points, common ``b`` range shaded (Fig. 3).

    Args:
        params: Parameter set.
        start: Start point (x, y) [m].
        goal: Goal point (x, y) [m].
        limits: Joint limits.
        ax: Axes to draw into (a new figure if None).
        b_mark: Optional plane to mark with a vertical line [rad] (e.g. 2.4).
    """
    fig, ax = _axes(ax, (6.4, 4.8))
    r = reach(params, start, goal, limits)
    for point, color, name in ((r.start, _COLORS[0], "start"), (r.goal, _COLORS[1], "goal")):
        first = True
        for piece in self_motion(params, point, limits):
            style = "-" if piece.branch == "elbow+" else "--"
            ax.plot(piece.b, piece.q[:, 0], style, color=color, lw=1.8,
                    label=f"{name} ({point[0]:.2f}, {point[1]:.2f}) m" if first else None)
            first = False
    for i, (lo, hi) in enumerate(r.overlap):
        ax.axvspan(lo, hi, color="0.8", alpha=0.6, zorder=0,
                   label=f"common b: [{lo:.3f}, {hi:.3f}] rad" if i == 0 else None)
    for i, (lo, hi) in enumerate(r.q1_start):
        ax.axhspan(lo, hi, color=_COLORS[0], alpha=0.08, zorder=0,
                   label=f"start q1 reaching goal: [{lo:.3f}, {hi:.3f}] rad" if i == 0 else None)
    if b_mark is not None:
        ax.axvline(float(b_mark), color="k", lw=0.8, ls=":", label=f"b = {float(b_mark):g} rad")
    ax.set_xlabel("pose constant b [rad]")
    ax.set_ylabel(r"$q_1$ [rad]")
    ax.set_title("Range of $q_1$ and pose constants b for two (x, y) points (Fig. 3)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize="small", title="solid: elbow+, dashed: elbow-", title_fontsize="small")
    return fig


def plot_workspace(
    ws: Workspace, ax: Axes | None = None,
    points: Mapping[str, Sequence[float]] | Sequence[Sequence[float]] | None = None,
) -> Figure:
    """Plot the reactionless workspace of a plane (Fig. 4).

    Args:
        ws: Workspace from :func:`zrm_pin.planning.workspace`.
        ax: Axes to draw into (a new figure if None).
        points: Points to mark, either ``{"A": (x, y), ...}`` or a list of (x, y) [m].
    """
    fig, ax = _axes(ax, (6.0, 6.0))
    cmap = ListedColormap(["white", "0.45"])
    ax.imshow(ws.occupancy, origin="lower", extent=ws.extent, cmap=cmap, vmin=0, vmax=1,
              interpolation="nearest")
    ax.plot([], [], "s", color="0.45", label=f"reactionless workspace ({ws.area:.3f} m$^2$)")
    ax.plot(0, 0, "k+", ms=10, label="base axis O")
    if points is not None:
        items = points.items() if isinstance(points, Mapping) else ((None, p) for p in points)
        for name, (x, y) in items:
            ax.plot(x, y, "o", ms=7, mec="k", label=f"{name} ({x:.2f}, {y:.2f}) m" if name else f"({x:.2f}, {y:.2f}) m")
    occ = np.argwhere(ws.occupancy)
    if occ.size:
        x0, _, y0, _ = ws.extent
        lo = occ.min(axis=0) * ws.resolution
        hi = (occ.max(axis=0) + 1) * ws.resolution
        pad = 0.05
        ax.set_xlim(x0 + lo[1] - pad, x0 + hi[1] + pad)
        ax.set_ylim(y0 + lo[0] - pad, y0 + hi[0] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"Reactionless workspace for b = {ws.b:g} rad (Fig. 4)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize="small", framealpha=0.9)
    return fig
