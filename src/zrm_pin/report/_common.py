"""What the sections of the report share: the figures of the report folder with their captions, and the helpers
that write intervals, points and embedded figures into the report's text."""

from __future__ import annotations

from typing import Any

#: The figures of the report folder, each with what it shows (the caption report.md embeds it with).
FIGURES = {
    "fig3_reach.png": "Fig. 3 remade: the pose constants b of the start and goal and their overlap",
    "fig4_workspace.png": "Fig. 4 remade: the reactionless workspace of the paper's plane",
    "fig5_cases_exact.png": "Fig. 5 remade on the exact design: snapshots, motor torques, base moment",
    "fig5_cases_table_i.png": "Fig. 5 remade on Table I as printed",
    "toppra.png": "TOPPRA-timed reactionless path, simulated in closed loop: torques against the limits",
    "toppra_held.png": "TOPPRA held on the control clock, simulated in closed loop: torques against the limits",
    "fig6_attitude.png": "Beyond the paper: the example spacecraft's attitude under the Fig. 5 motions",
    "fig7_compliant.png": "Beyond the paper: a compliant base's rotation and the tip's error, shaped and reactionless",
    "fig8_spatial.png": "Beyond the paper: the spatial arm's reaction-free tips around each searched design's home in "
                        "3-D, coloured by the square system's smallest singular value, and the default design's lines",
}


def _iv(intervals: list) -> str:
    return ", ".join(f"[{lo:.3f}, {hi:.3f}]" for lo, hi in intervals) or "none"


def _pt(p: Any) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f})"


def _fig(name: str) -> str:
    """Return the markdown that embeds a figure of :data:`FIGURES` with its caption."""
    return f"![{FIGURES[name]}]({name})"
