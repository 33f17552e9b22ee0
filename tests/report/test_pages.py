"""Tests of zrm_pin.report.pages: the report's motion pages and their section of report.md."""

from __future__ import annotations

import html

from zrm_pin.report import COMPARED, COMPARISON_PAGE, format_report


def test_every_page_is_written_with_its_case_and_one_moment_scale(report):
    """Each exact case has its page, titled with its name and description, and the comparison page shows the
    compared cases; their one bar scale is at or above every case's peak base moment and, as a 1-2-5 step, at most
    2.5 times the largest."""
    out, s = report
    for name, c in s["cases"].items():
        page = (out / f"motion_{name}.html").read_text()
        title = html.escape(name + ": " + c["description"])
        assert f"<title>{title}</title>" in page
    assert s["pages"]["compared"] == list(COMPARED)
    assert f"<title>{' vs '.join(COMPARED)}</title>" in (out / COMPARISON_PAGE).read_text()
    largest = max(c["peak_base_moment"] for c in s["cases"].values())
    assert largest <= s["pages"]["moment_scale"] <= 2.5 * largest


def test_a_report_without_pages_names_none(report):
    """report.md of a summary without pages (``html=False``) has no motion-page section and names no page."""
    _, s = report
    text = format_report({k: v for k, v in s.items() if k != "pages"})
    assert "## Motion pages" not in text and ".html" not in text
    assert "## Motion pages" in format_report(s)
