"""Tests of zrm_pin.report.workspace: the report's reactionless workspace (Fig. 4)."""

from __future__ import annotations

import re

from zrm_pin.report.workspace import format_workspace


def test_the_workspace_section_lists_every_piece_and_where_a_and_b_lie(report):
    """The workspace section has one table row per piece of the summary, at its area, and A and B lie in pieces of
    that table."""
    _, s = report
    w = s["workspace"]
    rows = re.findall(r"^\| (\S+) \| (\d+\.\d{4}) \| ", "\n".join(format_workspace(s)), re.M)
    assert rows == [(p["label"], f"{p['area']:.4f}") for p in w["pieces"]]
    assert {w["piece"]["A"], w["piece"]["B"]} <= {p["label"] for p in w["pieces"]}
