"""The reactionless workspace section (Fig. 4): the area of the paper's plane and of its pieces, and their section
of ``report.md``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..arm import Arm
from ..cases import PAPER_B, POINT_A, POINT_B
from ._common import _fig


def workspace_section(arm: Arm, out: Path) -> dict[str, Any]:
    """Return the report's ``workspace`` (the plane b = :data:`~zrm_pin.cases.PAPER_B` on ``arm``) and draw Fig. 4
    into the folder ``out``."""
    from ..planning.workspace import workspace
    from ..show.figures import plot_workspace, save_png

    ws = workspace(arm, PAPER_B)
    piece_ab = [ws.pieces[i].label if i >= 0 else None for i in ws.piece_of(np.array([POINT_A, POINT_B]))]
    section = {"b": PAPER_B, "area": ws.area, "area_error": ws.area_error,
               "raster_area": ws.raster_area, "raster_resolution": ws.resolution,
               "pieces": [{"label": p.label, "area": p.area, "area_error": p.area_error}
                          for p in ws.pieces],
               "piece": {"A": piece_ab[0], "B": piece_ab[1]}}
    save_png(plot_workspace(ws, points={"A": POINT_A, "B": POINT_B}), out / "fig4_workspace.png")
    return section


def format_workspace(s: dict[str, Any]) -> list[str]:
    """Return the report's section on the reactionless workspace (Fig. 4)."""
    w = s["workspace"]
    return [
        "## Reactionless workspace (Fig. 4)",
        "",
        _fig("fig4_workspace.png"),
        "",
        f"Area for b = {w['b']:g} rad: **{w['area']:.4f} m^2**, estimated error {w['area_error']:.1e} m^2 (the union "
        "of the images of the admissible (alpha1, alpha2) pieces, meshed at two steps; an occupancy raster of "
        f"{1e3 * w['raster_resolution']:g} mm cells reads {w['raster_area']:.4f} m^2, "
        f"{100 * (w['raster_area'] / w['area'] - 1):.1f} % high, the boundary cells counting whole). The paper gives "
        "the picture only, and says any two points of the workspace can be connected by a reactionless motion. "
        "That holds per piece: the bands where a parallelogram comes within the margin of flat split the plane's "
        f"admissible configurations into {len(w['pieces'])} pieces, and no motion on the plane crosses a band.",
        "",
        "| piece | area [m^2] | estimated error [m^2] |",
        "|---|---|---|",
        *[f"| {p['label']} | {p['area']:.4f} | {p['area_error']:.1e} |" for p in w["pieces"]],
        "",
        f"A lies in piece {w['piece']['A']}, B in piece {w['piece']['B']}.",
        "",
    ]
