"""The figure of motions on a compliant base: the base's rotation and the tip's error over time, one line per motion.

:func:`plot_compliant` draws two panels sharing the time axis: the base rotation [microradians] and the tip's distance
from the goal in the ground frame [mm], each motion's end marked by a dotted line of its colour, and each legend
entry giving the residual after the end (the largest |rotation| from the final equilibrium, the largest tip error).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from ._common import entry, legend_outside, suptitle

if TYPE_CHECKING:
    from ...simulation.compliant import CompliantResult

__all__ = ["plot_compliant"]


def plot_compliant(results: Mapping[str, CompliantResult], title: str = "") -> Figure:
    """Plot the base rotation [urad] and the tip error [mm] over time [s] for runs on a compliant base.

    Args:
        results: Motion name -> its run (:func:`~zrm_pin.simulation.compliant.simulate_compliant`).
        title: Figure title (default: the base's line).

    Raises:
        ValueError: No runs.
    """
    if not results:
        raise ValueError("plot_compliant takes at least one run on a compliant base")
    fig = Figure(figsize=(10.0, 6.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    base = None
    for name, run in results.items():
        theta = run.pose[:, 2]
        (line,) = top.plot(run.t, 1e6 * theta, label=entry(
            name, f"residual {1e6 * run.residual_attitude:.4g} urad, move {run.duration:.3g} s"))
        bottom.plot(run.t, 1e3 * run.tip_error, color=line.get_color(),
                    label=entry(name, f"tip residual {1e3 * run.tip_residual:.4g} mm"))
        for ax in (top, bottom):
            ax.axvline(run.duration, color=line.get_color(), linestyle=":", linewidth=1.0)
        base = run.base
    top.set_ylabel(r"base rotation $\theta$ [$\mu$rad]")
    bottom.set_ylabel("tip distance from the goal [mm]")
    bottom.set_xlabel("t [s] (dotted: each motion's end)")
    bottom.set_yscale("log")
    bottom.set_ylim(bottom=max(1e-6, float(min(np.min(r.tip_error[r.tip_error > 0]) for r in results.values()))))
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        legend_outside(ax)
    suptitle(fig, title or ("" if base is None else base.describe()))
    return fig
