"""The paper's Figs. 3, 4 and 5 remade with matplotlib (no pyplot state, Agg-safe).

* :func:`plot_reach` (Fig. 3): ``q1`` [rad] against the pose constant ``b``
  [rad] over each point's self-motion, with the common ``b`` range shaded.
* :func:`plot_workspace` (Fig. 4): the reactionless workspace of one plane in
  the Cartesian plane [m], with optional labelled points.
* :func:`plot_cases` (Fig. 5): snapshots of all nine links (placed by the
  robot's own forward kinematics, :func:`zrm_pin.show.links.link_segments`) and
  the motor torques and base moment [N m] against time [s], one column per
  case, the torque panels on one y scale.
* :func:`plot_trajectory`: one timed trajectory (angles, torques with their
  limits, base moment).
* :func:`plot_robustness` (``zrm robustness --png``): :func:`plot_peak_histogram`,
  the peak base moment [N m] of the perturbed arms against the budget, beside
  :func:`plot_sensitivity`, the moment each tolerance causes alone; the peaks on
  a log axis, so that a budget far below them is still seen.
* :func:`plot_pareto` (``zrm sweep``): a design sweep's fronts, the workspace
  area against the added inertia and against the motion time, each front design
  numbered, the base design marked.
* :func:`plot_attitude`: a floating base's attitude, in the unit of its axis.

Every figure explains itself: each colour, line style and fading has a legend
entry, the legends sit outside the data (right of the axes, or below them in the
two-panel figures of ``zrm robustness`` and ``zrm sweep``), long titles wrap
between phrases,
and at the default size and :data:`DPI` a figure is at least 1600 px wide.
Each returns a :class:`matplotlib.figure.Figure`; :func:`plot_reach` and
:func:`plot_workspace` can draw into an existing ``ax`` instead. Save with
:func:`save_png` (atomic, at :data:`DPI`).
"""

from __future__ import annotations

import io
import os
import textwrap
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, PathPatch
from matplotlib.path import Path as MplPath
from matplotlib.transforms import Bbox
from numpy.typing import ArrayLike, NDArray

from ..arm import Arm
from ..files import write_atomic
from ..model.urdf import SET_COLOURS
from ..planning.reach import reach
from ..planning.selfmotion import self_motion
from ..planning.workspace import Workspace
from ..robustness import KINDS, PARAMETER_KINDS, PARAMETERS, RobustnessResult
from ..simulation import SimulationResult
from .links import link_segments

__all__ = ["DPI", "plot_attitude", "plot_cases", "plot_pareto", "plot_peak_histogram", "plot_reach", "plot_robustness",
           "plot_sensitivity", "plot_trajectory", "plot_workspace", "save_png"]

#: Resolution of the figures and of :func:`save_png` [dots per inch]; the default sizes give >= 1600 px across.
DPI = 200

#: Colours of the start and goal points (Fig. 3).
_COLORS = ("tab:blue", "tab:red")

#: Colours of the workspace's pieces (Fig. 4), by piece index.
_PIECE_COLOURS = ("tab:green", "tab:purple", "tab:orange", "tab:cyan", "tab:olive", "tab:pink")

#: Line style of each self-motion branch (Fig. 3).
_BRANCH_STYLES = {"elbow+": ("-", "solid"), "elbow-": ("--", "dashed")}

#: Characters of a wrapped title per inch of figure width (12 pt text is about 11).
_TITLE_CHARS_PER_INCH = 9

#: Line width of each link set in a snapshot (Fig. 5) [pt].
_SET_WIDTHS = {1: 2.4, 2: 1.9, 3: 1.5}

#: Longest line of a legend entry before it wraps [characters].
_LEGEND_CHARS = 50

#: Opacity of the first and the last snapshot (Fig. 5): faint = start, dark = end.
_FADE = (0.2, 1.0)


def _axes(ax: Axes | None, size: tuple[float, float]) -> tuple[Figure, Axes]:
    if ax is not None:
        fig = ax.get_figure()
        assert isinstance(fig, Figure)
        return fig, ax
    fig = Figure(figsize=size, dpi=DPI, layout="constrained")
    return fig, fig.add_subplot()


def _set_colour(group: int) -> tuple[float, float, float]:
    """Return the RGB colour of link set ``group`` (1, 2, 3: the links turning with q1, q2, q3)."""
    r, g, b, _ = SET_COLOURS[group]
    return (r, g, b)


def _legend_outside(ax: Axes, handles: Sequence[Artist] | None = None, below: bool = False) -> Legend:
    """Put the legend of ``ax`` right of it, or ``below`` it (in two columns), outside the data (constrained
    layout makes room)."""
    if handles is None:
        handles = ax.get_legend_handles_labels()[0]
    if below:
        return ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.08), borderaxespad=0.0,
                         fontsize="small", ncols=2)
    return ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                     fontsize="small")


def _phrase(text: str) -> str:
    """Return ``text`` as one phrase that a wrapped title never breaks (its spaces made non-breaking)."""
    return text.replace(" ", "\u00a0")


def _suptitle(fig: Figure, title: str) -> None:
    """Give the figure a title wrapped to its width (never cut at the edges); each line of ``title`` wraps on
    its own, and a :func:`_phrase` stays whole."""
    if title:
        width = max(20, int(fig.get_figwidth() * _TITLE_CHARS_PER_INCH))
        fig.suptitle("\n".join(textwrap.fill(line, width=width, break_long_words=False)
                               for line in title.split("\n")))


def _entry(what: str, values: str) -> str:
    """Return a legend entry ``what: values``, the values on a line of their own if it is long."""
    one = f"{what}: {values}"
    return one if len(one) <= _LEGEND_CHARS else f"{what}:\n{values}"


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
    fig, ax = _axes(ax, (9.6, 5.4))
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
                span.set_label(_entry(label, f"{_intervals(intervals)} rad"))
                shades.append(span)
    for i, (lo, hi) in enumerate(r.q1_start):
        span = ax.axhspan(lo, hi, color=_COLORS[0], alpha=0.12, zorder=0)
        if i == 0:
            span.set_label(_entry("start q1 from which the goal is reachable", f"{_intervals(r.q1_start)} rad"))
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
    _legend_outside(ax, points + styles + shades)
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
    fig, ax = _axes(ax, (10.0, 7.5))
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
    legend = _legend_outside(ax, handles)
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

def _snapshot(ax: Axes, arm: Arm, q: NDArray[np.float64], shade: float) -> None:
    """Draw all nine links for one configuration, at opacity ``shade``, each in its set's colour, placed by the
    robot's forward kinematics (:func:`~zrm_pin.show.links.link_segments`): the parallelograms close."""
    sets = arm.robot.mechanism.link_sets
    for link, (a, b) in link_segments(arm.robot, q).items():
        group = sets[link]
        ax.plot(*np.array([a, b]).T, color=_set_colour(group), alpha=shade, lw=_SET_WIDTHS[group],
                solid_capstyle="round")


def _set_links(arm: Arm) -> dict[int, list[str]]:
    """Return the links of each set (1, 2, 3) by number, e.g. ``{1: ["1", "4", "6"], ...}``."""
    sets: dict[int, list[str]] = {1: [], 2: [], 3: []}
    for link, group in arm.robot.mechanism.link_sets.items():
        sets[group].append(link.removeprefix("link"))
    return {group: sorted(links, key=lambda n: (len(n), n)) for group, links in sets.items()}


def _snapshot_legend(arm: Arm, snapshots: int) -> list[Artist]:
    """Return the legend entries of the snapshot panels: each link set's colour, the fading, the tip path, O."""
    faint, dark = _FADE
    entries: list[Artist] = [Line2D([], [], color=_set_colour(group), lw=_SET_WIDTHS[group],
                                    label=f"links {', '.join(links)} (set {group}, turn with q{group})")
                             for group, links in _set_links(arm).items()]
    entries += [Line2D([], [], color="0.2", alpha=faint, lw=2.2, label="faint: start (first snapshot)"),
                Line2D([], [], color="0.2", alpha=dark, lw=2.2,
                       label=f"dark: end ({snapshots} snapshots evenly in time)"),
                Line2D([], [], color="k", ls="--", lw=0.8, label="tip path"),
                Line2D([], [], color="k", marker="+", ms=9, ls="none", label="base axis O")]
    return entries


def plot_cases(arm: Arm, results: Mapping[str, SimulationResult], title: str = "",
               snapshots: int = 6) -> Figure:
    """Remake Fig. 5: per case, snapshots of the nine links, then motor torques and base moment.

    Several cases: one column each, panel (x1) the snapshots above panel (x2) the torques, with
    x = a, b, c, ... per case; the snapshot panels share their axes and the torque panels one y
    scale, so the cases compare at a glance. One case: the two panels (a1), (a2) side by side.
    The legends (right of the last column, one per row; with one case, one legend) give each
    link set's colour (also the colour of the motor torque turning it), the fading
    (faint = start, dark = end), the tip path, the torques and the base moment.

    Args:
        arm: The arm (its robot places the links of the snapshots).
        results: Case name -> simulated run (:class:`zrm_pin.simulation.SimulationResult`).
        title: Figure title (wrapped to the figure's width).
        snapshots: Snapshots per case.
    """
    names = list(results)
    n = len(names)
    if n == 1:
        fig = Figure(figsize=(12.0, 5.8), dpi=DPI, layout="constrained")
        row = fig.subplots(1, 2, width_ratios=[1.0, 1.2])
        snaps, plots = [row[0]], [row[1]]
    else:
        fig = Figure(figsize=(4.3 * n + 2.6, 8.6), dpi=DPI, layout="constrained")
        grid = fig.subplots(2, n, squeeze=False, height_ratios=[1.15, 1.0])
        snaps, plots = list(grid[0]), list(grid[1])
    for ax in plots[1:]:
        ax.sharey(plots[0])
    faint, dark = _FADE
    for col, name in enumerate(names):
        res, letter = results[name], chr(97 + col % 26)
        ax = snaps[col]
        for j, k in enumerate(np.linspace(0, len(res.t) - 1, snapshots).astype(int)):
            _snapshot(ax, arm, res.q[k], min(dark, faint + (dark - faint) * j / max(1, snapshots - 1)))
        ax.plot(*res.end_effector.T, "k--", lw=0.8)
        ax.plot(0, 0, "k+", ms=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"({letter}1) {name}: the nine links")
        ax.grid(True, alpha=0.3)
        ax = plots[col]
        for m in range(3):
            ax.plot(res.t, res.tau[:, m], lw=1.2, color=_set_colour(m + 1), label=rf"motor torque $\tau_{m + 1}$")
        ax.plot(res.t, res.wrench[:, 5], "k", lw=2.2, label=r"base moment $n_B$")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("torque, moment [N m]")
        ax.set_title(f"({letter}2) {name}: peak |n_B| = {np.abs(res.wrench[:, 5]).max():.3g} N m")
        ax.grid(True, alpha=0.3)
    box = Bbox.union([ax.dataLim for ax in snaps])
    pad = 0.05 * max(box.width, box.height)
    for ax in snaps:  # one picture scale for every case
        ax.set_xlim(box.x0 - pad, box.x1 + pad)
        ax.set_ylim(box.y0 - pad, box.y1 + pad)
        ax.set_aspect("equal")
    if n == 1:  # one legend right of the pair, not between the panels
        _legend_outside(plots[0], _snapshot_legend(arm, snapshots) + plots[0].get_legend_handles_labels()[0])
    else:
        _legend_outside(snaps[-1], _snapshot_legend(arm, snapshots))
        _legend_outside(plots[-1])
    _suptitle(fig, title)
    return fig


def plot_trajectory(times: NDArray[np.float64], q: NDArray[np.float64], tau: NDArray[np.float64],
                    base_moment: NDArray[np.float64], title: str = "", tau_max: ArrayLike | None = None) -> Figure:
    """Plot a timed trajectory: (a) joint angles, (b) motor torques with their limits, (c) the base moment.

    Joint i is drawn in the colour of its link set in every panel; the torque limits are dotted lines
    in the joint's colour, each with its legend entry; the legends sit right of the panels.

    Args:
        times: Times [s], (N,).
        q: Joint angles [rad], (N, 3).
        tau: Motor torques [N m], (N, 3).
        base_moment: Base moment about O [N m], (N,).
        title: Figure title (wrapped to the figure's width).
        tau_max: Optional torque limits [N m] (one value or three), drawn as dotted lines at +-tau_max.
    """
    fig = Figure(figsize=(10.0, 7.5), dpi=DPI, layout="constrained")
    ax_q, ax_t, ax_m = fig.subplots(3, 1, sharex=True)
    limits = None if tau_max is None else np.broadcast_to(np.asarray(tau_max, dtype=float), (3,))
    for m in range(3):
        color = _set_colour(m + 1)
        ax_q.plot(times, q[:, m], color=color, label=rf"$q_{m + 1}$")
        ax_t.plot(times, tau[:, m], color=color, label=rf"$\tau_{m + 1}$")
        if limits is not None:
            lim = float(limits[m])
            for sign in (1, -1):
                ax_t.axhline(sign * lim, color=color, ls=":", lw=1.1,
                             label=rf"limit $\pm\tau_{{{m + 1},max}}$ = {lim:.3g} N m" if sign > 0 else None)
    ax_m.plot(times, base_moment, "k", label=r"base moment $n_B$")
    peak = float(np.max(np.abs(base_moment))) if len(base_moment) else 0.0
    ax_q.set_title("(a) joint angles", loc="left")
    ax_t.set_title("(b) motor torques" + (" and their limits (dotted)" if limits is not None else ""), loc="left")
    ax_m.set_title(f"(c) base moment: peak |n_B| = {peak:.3g} N m", loc="left")
    ax_q.set_ylabel("q [rad]")
    ax_t.set_ylabel("motor torque [N m]")
    ax_m.set_ylabel("base moment [N m]")
    ax_m.set_xlabel("t [s]")
    for ax in (ax_q, ax_t, ax_m):
        ax.grid(True, alpha=0.3)
        _legend_outside(ax)
    _suptitle(fig, title)
    return fig


#: The colour of each kind of tolerance (the sensitivity chart).
_KIND_COLOURS = {"lc": "tab:blue", "m": "tab:orange", "I": "tab:green", "l": "tab:purple"}

#: The error each kind's bar shows when it has no tolerance: 1 mm of a length, 1 % of a mass or an inertia.
_UNIT_ERRORS = {"m": (1e-3, "1 mm"), "fraction": (1e-2, "1 %")}

#: What each kind of tolerance is, in the legend (its symbol in mathtext: I and l differ there).
_KIND_WORDS = {"lc": r"$l_c$, CM distance", "m": "$m$, mass", "I": "$I$, inertia", "l": "$l$, length"}


def _parameter_label(name: str) -> str:
    """Return a parameter of :data:`~zrm_pin.robustness.PARAMETERS` in mathtext: ``lc3`` -> $l_{c3}$, ``I3`` ->
    $I_{3}$, ``l3=l7`` -> $l_{3} = l_{7}$ (so that I and l look apart)."""
    if name.startswith("lc"):
        return f"$l_{{c{name[2:]}}}$"
    return "$" + " = ".join(f"{part[0]}_{{{part[1:]}}}" for part in name.split("=")) + "$"


def _log_bins(values: NDArray[np.float64], also: float, count: int) -> NDArray[np.float64]:
    """Return log-spaced bin edges [N m] over the positive ``values`` and the value ``also`` (the budget): ``count``
    bins across the values' own span (at least a twentieth of a decade each), continued out to ``also``."""
    positive = values[values > 0]
    lo_v, hi_v = (float(positive.min()), float(positive.max())) if positive.size else (also, also)
    step = max(np.log10(hi_v / lo_v) / count, 0.05)
    lo = np.log10(min(lo_v, also)) - step
    hi = np.log10(max(hi_v, also)) + step
    return np.asarray(10.0 ** np.arange(lo, hi + step / 2, step), dtype=float)


def plot_peak_histogram(result: RobustnessResult, ax: Axes | None = None, legend_below: bool = False) -> Figure:
    """Plot the histogram of the perturbed arms' peak base moment [N m] on a log axis, with the budget.

    The simulated arms are filled; the linear model on the same errors, when computed, is the black outline;
    vertical lines mark the budget (red), the simulated p50 and p95 and the linear model's p95. The axis is
    logarithmic and reaches the budget, so that a budget decades below the arms' moments (1e-6 N m, the
    reactionless tolerance, against moments of 0.01 N m) is still seen, apart from them; the legend says so.
    A peak of exactly 0 (an arm with no error) is counted in the lowest bin.

    Args:
        result: What :func:`zrm_pin.robustness.robustness` returned.
        ax: Axes to draw into (a new figure if None).
        legend_below: Put the legend below the axes (else right of them).
    """
    fig, ax = _axes(ax, (10.0, 6.0))
    peaks = np.asarray(result.peaks, dtype=float)
    every = peaks if result.linear_peaks is None else np.concatenate([peaks, np.asarray(result.linear_peaks)])
    bins = _log_bins(every, float(result.budget) if result.budget > 0 else float(every.max() or 1.0),
                     int(np.clip(2 * np.sqrt(result.n), 10, 60)))

    def floor(values: Any) -> NDArray[np.float64]:
        return np.maximum(np.asarray(values, dtype=float), bins[0])

    ax.hist(floor(peaks), bins=bins.tolist(), color="tab:blue", alpha=0.6, label=f"simulated arms ({result.n})")
    p = result.percentiles
    if result.linear_peaks is not None:
        ax.hist(floor(result.linear_peaks), bins=bins.tolist(), histtype="step", color="k", lw=1.4,
                label="linear model, same errors")
    within = f"{result.within_budget_count} of {result.n} arms within ({100 * result.within_budget:.3g} %)"
    ax.axvline(max(result.budget, bins[0]), color="tab:red", lw=2.2,
               label=_entry(f"budget {result.budget:.3g} N m (log x axis)", within))
    ax.axvline(p["p50"], color="tab:blue", ls="--", lw=1.4, label=f"simulated p50 = {p['p50']:.3g} N m")
    ax.axvline(p["p95"], color="tab:blue", ls="-.", lw=1.4, label=f"simulated p95 = {p['p95']:.3g} N m")
    if result.linear_p95 is not None:
        ax.axvline(result.linear_p95, color="k", ls=":", lw=1.4, label=f"linear p95 = {result.linear_p95:.3g} N m")
    ax.set_xscale("log")
    ax.set_xlim(float(bins[0]), float(bins[-1]))
    ax.set_xlabel(r"peak base moment max$_t |n_z|$ [N m], log scale")
    ax.set_ylabel("arms")
    ax.set_title(f"(a) peak base moment of {result.n} perturbed arms (seed {result.seed})", loc="left")
    ax.grid(True, alpha=0.3)
    _legend_outside(ax, below=legend_below)
    return fig


def plot_sensitivity(result: RobustnessResult, ax: Axes | None = None, legend_below: bool = False) -> Figure:
    """Plot, per parameter, the peak base moment its error alone causes [N m]: which tolerance matters most.

    Each bar is the linear sensitivity (N m per unit error) times an error of the parameter's kind: its
    standard deviation when the analysis has one, else 1 mm (lengths, CM distances) or 1 % (masses,
    inertias), as the legend says for each colour. Bars are sorted, the largest on top.

    Args:
        result: What :func:`zrm_pin.robustness.robustness` returned (with its linear map).
        ax: Axes to draw into (a new figure if None).
        legend_below: Put the legend below the axes (else right of them).
    """
    fig, ax = _axes(ax, (8.0, 9.0))
    ax.set_title("(b) sensitivity: the peak base moment of each error alone", loc="left")
    sens = result.sensitivity
    if sens is None:
        ax.text(0.5, 0.5, "no linear map (computed with linear=False)", transform=ax.transAxes, ha="center")
        ax.set_axis_off()
        return fig
    kinds = dict(zip(PARAMETERS, PARAMETER_KINDS, strict=True))
    sizes, handles = {}, []
    for kind, unit in KINDS.items():
        sigma = result.tolerances.as_dict()[kind]
        size, text = _UNIT_ERRORS[unit]
        if sigma > 0:
            size, text = sigma, (f"sigma = {1e3 * sigma:.3g} mm" if unit == "m" else f"sigma = {100 * sigma:.3g} %")
        else:
            text += " (no tolerance given)"
        sizes[kind] = size
        handles.append(Patch(color=_KIND_COLOURS[kind], label=f"{_KIND_WORDS[kind]}: an error of {text}"))
    value = {name: sens[name] * sizes[kinds[name]] for name in PARAMETERS}
    order = sorted(PARAMETERS, key=lambda name: value[name])
    ax.barh(range(len(order)), [value[name] for name in order], color=[_KIND_COLOURS[kinds[name]] for name in order])
    ax.set_yticks(range(len(order)), [_parameter_label(name) for name in order], fontsize="small")
    ax.set_ylim(-0.6, len(order) - 0.4)
    ax.set_xlabel("peak base moment [N m]")
    ax.grid(True, axis="x", alpha=0.3)
    _legend_outside(ax, handles, below=legend_below)
    return fig


def plot_robustness(result: RobustnessResult, title: str = "") -> Figure:
    """Plot :func:`plot_peak_histogram` and :func:`plot_sensitivity` side by side (``zrm robustness --png``), each
    legend below its panel (the panels take the figure's width).

    Args:
        result: What :func:`zrm_pin.robustness.robustness` returned.
        title: Figure title (wrapped to the figure's width); default two lines: the motion and the design, then
            the errors' standard deviations (each a phrase the wrapping keeps whole).
    """
    fig = Figure(figsize=(17.0, 9.5), dpi=DPI, layout="constrained")
    ax_h, ax_s = fig.subplots(1, 2, width_ratios=(1.25, 1.0))
    plot_peak_histogram(result, ax_h, legend_below=True)
    plot_sensitivity(result, ax_s, legend_below=True)
    tol = result.tolerances
    errors = ", ".join(_phrase(e) for e in (f"lc {1e3 * tol.lc:.3g} mm", f"m {100 * tol.m:.3g} %",
                                            f"I {100 * tol.I:.3g} %", f"l {1e3 * tol.l:.3g} mm"))
    _suptitle(fig, title or f"{result.motion}, design {result.design}, on {result.n} perturbed arms\n"
                            f"errors of standard deviation {errors}")
    return fig


def plot_pareto(result: Any, title: str = "") -> Figure:
    """Plot a design sweep's two fronts (``zrm sweep``): the workspace area [m^2] against the added inertia
    [kg m^2] and against the reference motion's TOPPRA duration [s].

    Each point is one design of the sweep: every feasible design a grey dot, the designs of each front (no other
    design has both a larger area and a smaller cost) blue dots joined in order and numbered with their design
    index, design 0 (the base design: Table I made exact by default) the red star, labelled, with whether it
    is on the front; infeasible designs have no point, and the legend counts them. Each panel's title says
    which way is better; the legends sit below the panels.

    Args:
        result: What :func:`zrm_pin.sweep.sweep` returned (a :class:`~zrm_pin.sweep.run.SweepResult`).
        title: Figure title (default: the designs, the space and the feasible count).
    """
    fig = Figure(figsize=(17.0, 8.0), dpi=DPI, layout="constrained")
    axes = fig.subplots(1, len(result.front_columns))
    fronts = result.fronts()
    ok = result.feasible
    area = result.column("area").astype(float)
    position = result.base_position()
    labels = {"added_inertia": "added inertia: sum $h_{ii}$ minus the unbalanced baseline's [kg m$^2$]",
              "duration": "TOPPRA duration of the reference motion [s]"}
    costs = {"added_inertia": "less added inertia", "duration": "a shorter motion"}
    for k, (ax, (name, (_, other))) in enumerate(zip(axes, result.front_columns.items(), strict=True)):
        letter = chr(97 + k)
        x = result.column(other).astype(float)
        ax.scatter(x[ok], area[ok], s=12, color="0.6",
                   label=f"a feasible design (one point each: {int(ok.sum())} of {result.n})")
        idx = sorted(fronts[name], key=lambda i: x[i])
        plural = "s" if len(idx) != 1 else ""
        ax.plot(x[idx], area[idx], "o-", color="tab:blue", ms=5, lw=1.5,
                label=f"Pareto front ({len(idx)} design{plural}), numbered by design index")
        for i in idx:
            ax.annotate(str(i), (x[i], area[i]), xytext=(4, 4), textcoords="offset points", color="tab:blue",
                        fontsize="small")
        where = position[name]
        beaten = where["dominated_by"]
        text = ("on the front" if where["on_front"] else f"dominated by {beaten} design{'s' if beaten > 1 else ''}"
                if position["feasible"] else "infeasible")
        if position["feasible"]:
            ax.plot([x[0]], [area[0]], "*", color="tab:red", ms=16, label=_entry("design 0, the base design", text))
            ax.annotate("base", (x[0], area[0]), xytext=(8, -12), textcoords="offset points", color="tab:red",
                        fontsize="small")
        else:
            ax.plot([], [], "*", color="tab:red", ms=16, label=_entry("design 0, the base design", text))
        if int((~ok).sum()):
            ax.plot([], [], ls="none", label=f"infeasible designs: {int((~ok).sum())}, not drawn")
        ax.set_xlabel(labels[other])
        ax.set_ylabel("reactionless workspace area [m$^2$]")
        ax.set_title(f"({letter}) area against {other.replace('_', ' ')}: better is up (more area) and left "
                     f"({costs[other]})", loc="left", fontsize="medium")
        ax.grid(True, alpha=0.3)
        _legend_outside(ax, below=True)
    _suptitle(fig, title or (f"design sweep of {result.n} designs of {result.space.name} "
                             f"({', '.join(result.space.variables)}): {int(ok.sum())} feasible"))
    return fig


def plot_attitude(results: Mapping[str, SimulationResult], title: str = "", ax: Axes | None = None) -> Figure:
    """Plot a floating base's attitude over time for several motions, in microradians, peak in each legend entry.

    Every number shown is in the axis's unit, microradians (the legend's peaks too).

    Args:
        results: Motion name -> its run on a floating base (``simulate(arm.with_base(...), ...)``).
        title: Figure title (default: the base's name, mass and inertia).
        ax: Axes to draw into (default: a new figure).

    Raises:
        ValueError: No runs, or a run on a fixed base (it has no attitude).
    """
    if not results:
        raise ValueError("plot_attitude takes at least one run on a floating base")
    fig, ax = _axes(ax, (9.0, 4.5))
    base = None
    for name, run in results.items():
        if run.base_pose is None:
            raise ValueError(f"run {name!r} is on a fixed base; simulate the arm with a floating base (arm.with_base)")
        theta = run.base_pose[:, 2]
        ax.plot(run.t, 1e6 * theta,
                label=_entry(name, f"peak |$\\theta$| = {1e6 * np.abs(theta).max():.4g} $\\mu$rad"))
        base = run.base
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"base attitude $\theta$ [$\mu$rad]")
    ax.grid(True, alpha=0.3)
    _legend_outside(ax)
    default = ("" if base is None else f"attitude of the floating base {_phrase(base.name)} "
               f"({_phrase(f'{base.mass:g} kg')}, {_phrase(f'{base.inertia:g} kg m^2 about the motor axis')})")
    _suptitle(fig, title or default)
    return fig


def save_png(fig: Figure, path: str | os.PathLike[str], dpi: int = DPI) -> None:
    """Write a figure as PNG atomically (a temporary file, then a rename), at ``dpi`` [dots per inch].

    The file holds the pixels and the resolution only, no text chunk (matplotlib's default
    ``Software`` names its version): the same figure gives the same bytes on every run.
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    write_atomic(path, buf.getvalue())
