"""The figures of a motion: the paper's Fig. 5, one timed trajectory, and a floating base's attitude.

* :func:`plot_cases` (Fig. 5): snapshots of all nine links (placed by the
  robot's own forward kinematics, :func:`zrm_pin.show.links.link_segments`) and
  the motor torques and base moment [N m] against time [s], one column per
  case, the torque panels on one y scale.
* :func:`plot_trajectory`: one timed trajectory (angles, torques with their
  limits, base moment).
* :func:`plot_attitude`: a floating base's attitude, in the unit of its axis.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.transforms import Bbox
from numpy.typing import ArrayLike, NDArray

from ...simulation import SimulationResult
from ..links import link_segments
from ._common import DPI, axes_of, entry, legend_outside, phrase, set_colour, suptitle

if TYPE_CHECKING:
    from ...arm import Arm
    from ...model.robot import Robot

__all__ = ["plot_attitude", "plot_cases", "plot_trajectory"]

#: Line width of each link set in a snapshot (Fig. 5) [pt].
_SET_WIDTHS = {1: 2.4, 2: 1.9, 3: 1.5}

#: Opacity of the first and the last snapshot (Fig. 5): faint = start, dark = end.
_FADE = (0.2, 1.0)


def _snapshot(ax: Axes, robot: Robot, q: NDArray[np.float64], shade: float) -> None:
    """Draw all nine links for one configuration, at opacity ``shade``, each in its set's colour, placed by the
    robot's forward kinematics (:func:`~zrm_pin.show.links.link_segments`): the parallelograms close."""
    sets = robot.mechanism.link_sets
    for link, (a, b) in link_segments(robot, q).items():
        group = sets[link]
        ax.plot(*np.array([a, b]).T, color=set_colour(group), alpha=shade, lw=_SET_WIDTHS[group],
                solid_capstyle="round")


def _set_links(robot: Robot) -> dict[int, list[str]]:
    """Return the links of each set (1, 2, 3) by number, e.g. ``{1: ["1", "4", "6"], ...}``."""
    sets: dict[int, list[str]] = {1: [], 2: [], 3: []}
    for link, group in robot.mechanism.link_sets.items():
        sets[group].append(link.removeprefix("link"))
    return {group: sorted(links, key=lambda n: (len(n), n)) for group, links in sets.items()}


def _snapshot_legend(robot: Robot, snapshots: int) -> list[Artist]:
    """Return the legend entries of the snapshot panels: each link set's colour, the fading, the tip path, O."""
    faint, dark = _FADE
    entries: list[Artist] = [Line2D([], [], color=set_colour(group), lw=_SET_WIDTHS[group],
                                    label=f"links {', '.join(links)} (set {group}, turn with q{group})")
                             for group, links in _set_links(robot).items()]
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
    robot = arm.robot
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
            _snapshot(ax, robot, res.q[k], min(dark, faint + (dark - faint) * j / max(1, snapshots - 1)))
        ax.plot(*res.end_effector.T, "k--", lw=0.8)
        ax.plot(0, 0, "k+", ms=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"({letter}1) {name}: the nine links")
        ax.grid(True, alpha=0.3)
        ax = plots[col]
        for m in range(3):
            ax.plot(res.t, res.tau[:, m], lw=1.2, color=set_colour(m + 1), label=rf"motor torque $\tau_{m + 1}$")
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
        legend_outside(plots[0], _snapshot_legend(robot, snapshots) + plots[0].get_legend_handles_labels()[0])
    else:
        legend_outside(snaps[-1], _snapshot_legend(robot, snapshots))
        legend_outside(plots[-1])
    suptitle(fig, title)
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
        color = set_colour(m + 1)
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
        legend_outside(ax)
    suptitle(fig, title)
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
    fig, ax = axes_of(ax, (9.0, 4.5))
    base = None
    for name, run in results.items():
        if run.base_pose is None:
            raise ValueError(f"run {name!r} is on a fixed base; simulate the arm with a floating base (arm.with_base)")
        theta = run.base_pose[:, 2]
        ax.plot(run.t, 1e6 * theta,
                label=entry(name, f"peak |$\\theta$| = {1e6 * np.abs(theta).max():.4g} $\\mu$rad"))
        base = run.base
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"base attitude $\theta$ [$\mu$rad]")
    ax.grid(True, alpha=0.3)
    legend_outside(ax)
    default = ("" if base is None else f"attitude of the floating base {phrase(base.name)} "
               f"({phrase(f'{base.mass:g} kg')}, {phrase(f'{base.inertia:g} kg m^2 about the motor axis')})")
    suptitle(fig, title or default)
    return fig


