"""The paper's Figs. 3, 4 and 5 remade with matplotlib (no pyplot state, Agg-safe), and the figures of
a motion and of the studies of a design.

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
* :func:`plot_conditioning`: the spatial arm's design search, the reaction-free tips around each design's home
  in 3-D coloured by the square system's smallest singular value, and the chosen design's ball of lines.

Every figure explains itself: each colour, line style and fading has a legend
entry, the legends sit outside the data (right of the axes, or below them in the
two-panel figures of ``zrm robustness`` and ``zrm sweep``), long titles wrap
between phrases,
and at the default size and :data:`DPI` a figure is at least 1600 px wide.
Each returns a :class:`matplotlib.figure.Figure`; :func:`plot_reach` and
:func:`plot_workspace` can draw into an existing ``ax`` instead. Save with
:func:`save_png` (atomic, at :data:`DPI`).

Each family of figures is a module of its own: :mod:`~zrm_pin.show.figures.planning` (Figs. 3 and 4),
:mod:`~zrm_pin.show.figures.motions` (Fig. 5, a trajectory, an attitude),
:mod:`~zrm_pin.show.figures.studies` (robustness, design sweep), :mod:`~zrm_pin.show.figures.compliant` (a
compliant base) and :mod:`~zrm_pin.show.figures.spatial` (the spatial arm's conditioning); what they share (the
resolution, legends, titles, :func:`save_png`) is in the private :mod:`~zrm_pin.show.figures._common`. This
package gives every public name of them.
"""

from __future__ import annotations

from ._common import DPI, save_png
from .motions import plot_attitude, plot_cases, plot_trajectory
from .planning import plot_reach, plot_workspace
from .spatial import plot_conditioning
from .studies import plot_pareto, plot_peak_histogram, plot_robustness, plot_sensitivity

__all__ = ["DPI", "plot_attitude", "plot_cases", "plot_conditioning", "plot_pareto", "plot_peak_histogram",
           "plot_reach", "plot_robustness", "plot_sensitivity", "plot_trajectory", "plot_workspace", "save_png"]
