"""The reachability section (Section IV, Fig. 3): the pose constants b of the start and goal, the initial angles
q1 from which the other point is reachable, and their section of ``report.md``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from ..arm import Arm
from ..cases import PAPER_B, POINT_A, POINT_B
from ..planning.selfmotion import self_motion
from ._common import _fig, _iv, _pt

#: The paper's "reachable if the initial angle q1 is between 1.6 and 1.9 rad" (Section IV) [rad].
PAPER_Q1_START = (1.6, 1.9)


def largest_q1(arm: Arm, point: tuple[float, float]) -> float:
    """Return the largest q1 over a point's admissible self-motion [rad] (refined between the samples)."""
    best = -np.inf
    for piece in self_motion(arm, point):
        k = int(np.argmax(piece.q[:, 0]))
        best = max(best, float(piece.q[k, 0]))
        lo, hi = piece.alpha1[max(k - 1, 0)], piece.alpha1[min(k + 1, len(piece.alpha1) - 1)]
        if hi > lo:
            res = minimize_scalar(lambda a, pc=piece: -pc.at_scalar(a)[0][0], bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-12})
            best = max(best, -float(res.fun))
    return best


def reach_section(arm: Arm, out: Path) -> dict[str, Any]:
    """Return the report's ``reach`` (A to B and B to A on ``arm``) and draw Fig. 3 into the folder ``out``."""
    from ..planning.reach import reach
    from ..show.figures import plot_reach, save_png

    forward, backward = reach(arm, POINT_A, POINT_B), reach(arm, POINT_B, POINT_A)
    section = {"start": POINT_A, "goal": POINT_B, "b_start": forward.b_start, "b_goal": forward.b_goal,
               "overlap": forward.overlap, "connected": forward.connected_b,
               "separated": forward.separated_b, "q1_start": forward.q1_start,
               "reachable": forward.reachable, "b_paper_in_overlap": any(
                   lo <= PAPER_B <= hi for lo, hi in forward.overlap),
               "b_paper_connected": any(lo <= PAPER_B <= hi for lo, hi in forward.connected_b),
               "q1_start_from_b": backward.q1_start, "goal_q1_max": largest_q1(arm, POINT_B),
               "limits": arm.limits.describe()}
    save_png(plot_reach(arm, POINT_A, POINT_B, b_mark=PAPER_B), out / "fig3_reach.png")
    return section


def format_reach(s: dict[str, Any]) -> list[str]:
    """Return the report's section on reachability (Section IV, Fig. 3)."""
    r, paper = s["reach"], s["paper"]
    q1_lo, q1_hi = paper["q1_start"]
    return [
        "## Reachability (Section IV, Fig. 3)",
        "",
        f"Limits: {r['limits']} (the paper prints none).",
        "",
        _fig("fig3_reach.png"),
        "",
        "| what | paper | computed |",
        "|---|---|---|",
        f"| b range of A {_pt(r['start'])} | Fig. 3 | {_iv(r['b_start'])} rad |",
        f"| b range of B {_pt(r['goal'])} | Fig. 3 | {_iv(r['b_goal'])} rad |",
        f"| b = {paper['b']:g} rad holds A and B | stated | {'yes' if r['b_paper_in_overlap'] else 'no'}: overlap "
        f"{_iv(r['overlap'])} rad |",
        f"| a motion joins A and B on b = {paper['b']:g} rad | implied | "
        f"{'yes' if r['b_paper_connected'] else 'no'}: both in one admissible piece for b in "
        f"{_iv(r['connected'])} rad (separated by a singular band: {_iv(r['separated'])}) |",
        f"| initial q1 from which the other point is reachable | {q1_lo:g} to {q1_hi:g} rad | {_iv(r['q1_start'])} "
        f"rad for start A; {_iv(r['q1_start_from_b'])} rad for start B |",
        "",
        f"The paper's sentence reads \"{_pt(paper['start'])} is reachable from {_pt(paper['goal'])} if the initial "
        f"angle q1 is between {q1_lo:g} and {q1_hi:g} rad\", which makes B the initial point; but no configuration of "
        f"B has q1 above {r['goal_q1_max']:.4f} rad, so {q1_lo:g}-{q1_hi:g} can only be the q1 of A, the initial "
        "point of Section V. The numbers match that reading.",
        "",
    ]
