"""Results put together for people: the design table and the paper's report.

Functions here compose the lower modules into plain dictionaries (JSON-ready,
SI units) and format them as text tables; :func:`reproduce` is the main job,
``zrm reproduce``. Every number the report prints is in ``summary.json``
(some shown in ms or %), computed by :func:`reproduce`; the paper's own
statements are the constants of :mod:`zrm_pin.cases` and :data:`PAPER_Q1_START`.

The package holds one module per section of the report, each computing its part of the summary beside the
text that reports it: :mod:`~zrm_pin.report.design` (Eq. 10, Table I, Appendix A; also ``zrm design``'s
tables), :mod:`~zrm_pin.report.reach` (Fig. 3), :mod:`~zrm_pin.report.workspace` (Fig. 4),
:mod:`~zrm_pin.report.motions` (the Fig. 5 cases), :mod:`~zrm_pin.report.toppra`,
:mod:`~zrm_pin.report.real_arm`, :mod:`~zrm_pin.report.not_decoupled`, :mod:`~zrm_pin.report.floating`,
:mod:`~zrm_pin.report.compliant`, :mod:`~zrm_pin.report.spatial` (the two-module spatial arm) and
:mod:`~zrm_pin.report.pages` (the motion pages); :mod:`~zrm_pin.report.markdown` puts the text together and
:mod:`~zrm_pin.report.build` builds the folder.
"""

from __future__ import annotations

from ._common import FIGURES
from .build import report_files, reproduce
from .design import appendix_agreement, design_summary, format_design
from .floating import FLOATING_MOTIONS, floating_summary
from .markdown import format_report, format_summary
from .motions import simulation_csv
from .not_decoupled import MASS_ERROR, OFFSET, not_decoupled_summary
from .pages import COMPARED, COMPARISON_PAGE
from .reach import PAPER_Q1_START, largest_q1
from .real_arm import REAL_MOTORS, REAL_PAYLOAD, real_arm_summary

__all__ = [
    "COMPARED",
    "COMPARISON_PAGE",
    "FIGURES",
    "FLOATING_MOTIONS",
    "MASS_ERROR",
    "OFFSET",
    "PAPER_Q1_START",
    "REAL_MOTORS",
    "REAL_PAYLOAD",
    "appendix_agreement",
    "design_summary",
    "floating_summary",
    "format_design",
    "format_report",
    "format_summary",
    "largest_q1",
    "not_decoupled_summary",
    "real_arm_summary",
    "report_files",
    "reproduce",
    "simulation_csv",
]
