"""Tests of zrm_pin.report.tolerances: the report's manufacturing tolerances."""

from __future__ import annotations

from zrm_pin.report.tolerances import REPORT_ARMS, REPORT_BUDGET, format_tolerances


def test_the_tolerance_section_states_its_intervals_prediction_and_budget(report):
    """The report's tolerances: the p95 interval holds the Monte Carlo p95 and the linear prediction on fresh
    draws, each allocation's check holds the budget in its interval, and report.md prints the summary's figures."""
    out, s = report
    t = s["tolerances"]
    g, b = t["given"], t["budget"]
    low, high = g["p95_ci"]
    assert g["n"] == REPORT_ARMS and low <= g["peak_base_moment"]["p95"] <= high
    assert g["linear_p95_in_p95_ci"] and low <= g["linear_p95"] <= high and g["linear_draws"] > 100 * g["n"]
    assert b["budget"] == REPORT_BUDGET and b["predicted_p95"] <= REPORT_BUDGET
    for check in (b["check"], b["per_group"]["check"]):
        assert check["budget_in_p95_ci"] and check["p95_ci"][0] <= REPORT_BUDGET <= check["p95_ci"][1]
    text = (out / "report.md").read_text()
    assert "\n".join(format_tolerances(t)) in text
    assert f"p95 **{g['peak_base_moment']['p95']:.3g} N m**" in text and "### Manufacturing tolerances" in text
