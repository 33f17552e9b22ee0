"""The paper's Figs. 3, 4 and 5 remade with matplotlib (no pyplot state, Agg-safe).

* :func:`plot_reach` (Fig. 3): ``q1`` [rad] against the pose constant ``b``
  [rad] over each point's self-motion, with the common ``b`` range shaded.
* :func:`plot_workspace` (Fig. 4): the reactionless workspace of one plane in
  the Cartesian plane [m], with optional labelled points.
* :func:`plot_cases` (Fig. 5): snapshots of links 1, 5, 9 and the motor
  torques and base moment [N m] against time [s], one column per case.
* :func:`plot_trajectory`: one timed trajectory (angles, torques with their
  limits, base moment).

Both return a :class:`matplotlib.figure.Figure`; pass ``ax`` to draw into an
existing axes instead. Save with ``fig.savefig(path)``.
"""

from __future__ import annotations

import io
import os
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from ..arm import Arm
from ..files import write_atomic
from ..model.urdf import SET_COLOURS
from ..planning.reach import reach
from ..planning.selfmotion import self_motion
from ..planning.workspace import Workspace
from ..simulation import SimulationResult

__all__ = ["plot_cases", "plot_reach", "plot_trajectory", "plot_workspace", "save_png"]

_COLORS = ("tab:blue", "tab:red")


def _axes(ax: Axes | None, size: tuple[float, float]) -> tuple[Figure, Axes]:
    if ax is not None:
        fig = ax.get_figure()
        assert isinstance(fig, Figure)
        return fig, ax
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()


def plot_reach(
    arm: Arm, start: ArrayLike, goal: ArrayLike, ax: Axes | None = None, b_mark: float | None = None,
) -> Figure:
    """Plot feasible ``q1`` against ``b`` for two points, common ``b`` range shaded (Fig. 3).

    Args:
        arm: The arm (parameters and joint limits).
        start: Start point (x, y) [m].
        goal: Goal point (x, y) [m].
        ax: Axes to draw into (a new figure if None).
        b_mark: Optional plane to mark with a vertical line [rad] (e.g. 2.4).
    """
    fig, ax = _axes(ax, (6.4, 4.8))
    r = reach(arm, start, goal)
    for point, color, name in ((r.start, _COLORS[0], "start"), (r.goal, _COLORS[1], "goal")):
        first = True
        for piece in self_motion(arm, point):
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
        ws: Workspace from :func:`zrm_pin.planning.workspace.workspace`.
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


def _snapshot(ax: Axes, arm: Arm, q: NDArray[np.float64], shade: float) -> None:
    """Draw links 1, 5 and 9 (the paper's snapshots) for one configuration."""
    l1, l2, l3, l5, l9 = arm.params.l[0], arm.params.l[1], arm.params.l[2], arm.l5, arm.l9
    e1, e2, e3 = (np.array([np.cos(a), np.sin(a)]) for a in q)
    P = l1 * e1
    S = P - l5 * e2
    for (a, b), group, width in (((np.zeros(2), P), 1, 2.6), ((P + l2 * e2, S), 2, 2.0),
                                 ((S + l3 * e3, S - l9 * e3), 3, 1.6)):
        ax.plot(*np.array([a, b]).T, color=SET_COLOURS[group][:3], alpha=shade, lw=width, solid_capstyle="round")


def plot_cases(arm: Arm, results: Mapping[str, SimulationResult], title: str = "",
               snapshots: int = 6) -> Figure:
    """Remake Fig. 5: per case, snapshots of links 1, 5, 9, then motor torques and base moment.

    Args:
        arm: The arm (its link lengths draw the snapshots).
        results: Case name -> simulated run (:class:`zrm_pin.simulation.SimulationResult`).
        title: Figure title.
        snapshots: Snapshots per case.
    """
    names = list(results)
    fig = Figure(figsize=(4.2 * len(names), 7.4), layout="constrained")
    axes = fig.subplots(2, len(names), squeeze=False, gridspec_kw={"height_ratios": [1.15, 1.0]})
    for col, name in enumerate(names):
        res = results[name]
        ax = axes[0, col]
        for j, k in enumerate(np.linspace(0, len(res.t) - 1, snapshots).astype(int)):
            _snapshot(ax, arm, res.q[k], 0.25 + 0.75 * j / max(1, snapshots - 1))
        ax.plot(*res.end_effector.T, "k--", lw=0.8, label="tip path")
        ax.plot(0, 0, "k+", ms=9)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"({chr(97 + col)}) {name}")
        ax.grid(True, alpha=0.3)
        ax = axes[1, col]
        for m in range(3):
            ax.plot(res.t, res.tau[:, m], lw=1.2, label=rf"$\tau_{m + 1}$")
        ax.plot(res.t, res.wrench[:, 5], "k", lw=2.2, label=r"base moment $n_B$")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("torque [N m]")
        ax.set_title(f"peak |n_B| = {np.abs(res.wrench[:, 5]).max():.2e} N m", fontsize=9)
        ax.grid(True, alpha=0.3)
        if col == 0:
            ax.legend(fontsize="small")
    if title:
        fig.suptitle(title)
    return fig


def plot_trajectory(times: NDArray[np.float64], q: NDArray[np.float64], tau: NDArray[np.float64],
                    base_moment: NDArray[np.float64], title: str = "", tau_max: ArrayLike | None = None) -> Figure:
    """Plot a timed trajectory: joint angles, motor torques (with limits) and the base moment.

    Args:
        times: Times [s], (N,).
        q: Joint angles [rad], (N, 3).
        tau: Motor torques [N m], (N, 3).
        base_moment: Base moment about O [N m], (N,).
        title: Figure title.
        tau_max: Optional torque limits [N m] drawn as dotted lines.
    """
    fig = Figure(figsize=(7.0, 7.5), layout="constrained")
    ax_q, ax_t, ax_m = fig.subplots(3, 1, sharex=True)
    for m in range(3):
        ax_q.plot(times, q[:, m], label=rf"$q_{m + 1}$")
        line, = ax_t.plot(times, tau[:, m], label=rf"$\tau_{m + 1}$")
        if tau_max is not None:
            lim = float(np.broadcast_to(np.asarray(tau_max, dtype=float), (3,))[m])
            for sign in (1, -1):
                ax_t.axhline(sign * lim, color=line.get_color(), ls=":", lw=0.9)
    ax_m.plot(times, base_moment, "k")
    ax_q.set_ylabel("q [rad]")
    ax_t.set_ylabel("motor torque [N m]")
    ax_m.set_ylabel("base moment [N m]")
    ax_m.set_xlabel("t [s]")
    for ax in (ax_q, ax_t, ax_m):
        ax.grid(True, alpha=0.3)
    ax_q.legend(fontsize="small")
    ax_t.legend(fontsize="small")
    if title:
        fig.suptitle(title)
    return fig


def save_png(fig: Figure, path: str | os.PathLike[str], dpi: int = 110) -> None:
    """Write a figure as PNG atomically (a temporary file, then a rename)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    write_atomic(path, buf.getvalue())
