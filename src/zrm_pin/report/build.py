"""``zrm reproduce``: the report built section by section in a hidden temporary folder and swapped in whole, with
its progress bar and the names of the files it writes."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from ..arm import Arm
from ..cases import CASES, PAPER_B, PAPER_DURATION, POINT_A, POINT_B
from ..errors import ChoiceError
from ..files import atomic_folder, check_interrupt, json_text, write_atomic
from ..progress import step_bar
from ._common import FIGURES
from .compliant import compliant_section
from .design import design_section
from .floating import floating_section
from .markdown import format_report
from .motions import motions_section
from .not_decoupled import not_decoupled_summary
from .pages import COMPARISON_PAGE, export_pages
from .reach import PAPER_Q1_START, reach_section
from .real_arm import real_arm_summary
from .spatial import spatial_section
from .tolerances import tolerances_section
from .toppra import toppra_section
from .workspace import workspace_section


def report_files(html: bool = True) -> frozenset[str]:
    """Return the names of the files :func:`reproduce` writes (a folder holding only these is an old report)."""
    pages = {f"motion_{name}.html" for name in CASES} | {COMPARISON_PAGE} if html else set()
    return frozenset({*FIGURES, "summary.json", "report.md", *pages})


def reproduce(out_dir: str | os.PathLike[str] = "zrm-report", progress: bool | str = "auto", html: bool = True,
              configurations: int = 1000) -> dict[str, Any]:
    """Reproduce everything the paper reports, on the exact design and on Table I as printed.

    Writes into ``out_dir`` the figures of :data:`FIGURES`, ``motion_<case>.html`` (one animated page
    per case, exact design, when ``html``), ``summary.json`` and ``report.md`` (which embeds the
    figures): the names of :func:`report_files`. The report is built in a hidden temporary folder
    beside ``out_dir`` (``.<name>.<pid>.<host>.<random>.part``) and swapped in whole when it is
    complete, so an error or a signal leaves ``out_dir`` as it was (an older report stays intact)
    and no partial folder behind; a signal ends the build at the next section even where its
    exception was lost, and one that a SIGKILL left is removed by the next build (see
    :func:`zrm_pin.files.atomic_folder`). Two runs give byte-identical files.

    Args:
        out_dir: Report folder: a new name (its parent must exist), an empty folder, or an older
            report, which is replaced; a folder holding other files is refused.
        progress: Draw a progress bar on stderr: ``"auto"`` only when stderr is a terminal, True
            always, False never. An error is then printed on a line of its own.
        html: Export the animated pages.
        configurations: Random configurations of the design check.

    Returns:
        The summary written to ``summary.json``.

    Raises:
        InputFileError: ``out_dir`` cannot be written or replaced (checked before any work).
    """
    if progress not in (True, False, "auto"):
        raise ChoiceError("progress", progress, ("auto", "True", "False"))
    steps = 10 + 2 * len(CASES) + (len(CASES) if html else 0)
    with atomic_folder(out_dir, report_files(), what="zrm report") as out, _progress(progress, steps) as step:
        return _build(out, step, html, configurations)


@contextlib.contextmanager
def _progress(progress: bool | str, total: int) -> Iterator[Callable[[str], None]]:
    """Yield ``step(label)``, which advances a progress bar on stderr (drawn as ``progress`` says), and ends the
    build when a signal has arrived (:func:`~zrm_pin.files.check_interrupt`)."""
    with step_bar("zrm reproduce", "step", total, None if progress == "auto" else progress is True) as advance:

        def step(label: str) -> None:
            check_interrupt()
            advance(label)

        yield step


def _build(out: Path, step: Callable[[str], None], html: bool, configurations: int) -> dict[str, Any]:
    """Compute the report and write its files into the folder ``out``; return the summary."""
    summary: dict[str, Any] = {"units": "SI: rad, m, kg, s, N, N m",
                               "paper": {"start": POINT_A, "goal": POINT_B, "b": PAPER_B, "duration": PAPER_DURATION,
                                         "q1_start": PAPER_Q1_START}}
    summary.update(design_section(configurations))
    step("design")
    arm = Arm.exact()
    robot = arm.robot
    summary["reach"] = reach_section(arm, out)
    step("Fig. 3")
    summary["workspace"] = workspace_section(arm, out)
    step("Fig. 4")
    motions, runs, cases = motions_section(arm, out, step)
    summary.update(motions)
    summary["timing"] = toppra_section(robot, runs, cases, out)
    step("timing")
    summary["real_arm"] = real_arm_summary(arm, configurations)
    step("real arm")
    summary["tolerances"] = tolerances_section(arm)
    step("tolerances")
    summary["not_decoupled"] = not_decoupled_summary(arm)
    step("reaction null space")
    summary["floating"] = floating_section(arm, out)
    step("floating base")
    summary["compliant"] = compliant_section(arm, out)
    step("compliant base")
    summary["spatial"] = spatial_section(out)
    step("spatial arm")
    if html:
        summary["pages"] = export_pages(out, robot, runs, cases, step)
    write_atomic(out / "summary.json", json_text(summary))
    write_atomic(out / "report.md", format_report(summary))
    return summary
