"""The motion pages: one animated page per case of the exact design and the comparison page, exported into the
report folder, and their section of ``report.md``."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..cases import Case
from ..simulation import SimulationResult

if TYPE_CHECKING:
    from ..model.robot import Robot

#: The cases the comparison page puts side by side, and its file name.
COMPARED = ("cartesian", "reactionless")
COMPARISON_PAGE = "motion_compare.html"


def export_pages(out: Path, robot: Robot, runs: dict[str, dict[str, SimulationResult]], cases: dict[str, Case],
                 step: Callable[[str], None]) -> dict[str, Any]:
    """Export the exact design's runs as animated pages into the folder ``out`` (``robot`` its Pinocchio model),
    calling ``step`` after each case's page; return the report's ``pages``."""
    from ..show.viewer import export_comparison_html, export_html, shared_moment_scale

    scale = shared_moment_scale(res.wrench[:, 5] for res in runs["exact"].values())
    pages = {"moment_scale": scale, "compared": list(COMPARED)}
    for name, res in runs["exact"].items():
        export_html(out / f"motion_{name}.html", robot, res.t, res.q, res.wrench[:, 5],
                    title=f"{name}: {cases[name].description}", moment_scale=scale)
        step(f"{name}.html")
    export_comparison_html(out / COMPARISON_PAGE, robot,
                           {n: (runs["exact"][n].t, runs["exact"][n].q, runs["exact"][n].wrench[:, 5])
                            for n in COMPARED}, moment_scale=scale)
    return pages


def format_pages(s: dict[str, Any]) -> list[str]:
    """Return the report's section on the motion pages."""
    ex = s["cases"]
    return [
        "## Motion pages",
        "",
        "One animated page per case on the exact design. Each is a self-contained HTML file (the viewer and the "
        "scene in one file, about 1 MB): open it in a web browser straight from this folder (double-click it, or "
        "`file://` its path), no server or network needed. It plays once on load; the time bar across the bottom "
        "replays, pauses and scrubs it and shows the time in seconds. Add `#t=<seconds>` to the address to open "
        "it paused at that time, e.g. "
        f"`motion_cartesian.html#t={ex['cartesian']['peak_base_moment_time']:.3f}` shows case 1 at its peak base "
        "moment.",
        "",
        *[f"- `motion_{name}.html`: {c['description']}." for name, c in ex.items()],
        f"- `{COMPARISON_PAGE}`: {' and '.join(s['pages']['compared'])} side by side, in step.",
        "",
        f"Every page draws the base moment as a bar on one scale, {s['pages']['moment_scale']:g} N m at full "
        "length, so that a near-zero moment looks near zero beside the others.",
        "",
    ]
