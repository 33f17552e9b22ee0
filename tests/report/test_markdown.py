"""Tests of zrm_pin.report.markdown: report.md and the console table of `zrm reproduce`."""

from __future__ import annotations

import json
import re

import numpy as np

from zrm_pin.cases import CASES
from zrm_pin.report import format_summary

#: A number as the report prints it: 0.484, 1.2e-05, 4.7e+12 (integers are counts, equation and figure numbers).
NUMBER = re.compile(r"(?<![\w.])-?(?:\d+\.\d+(?:e[-+]?\d+)?|\d+e[-+]?\d+)(?![\w.])")


def _numbers(value):
    """Yield every number in a JSON value: its numbers, and the numbers written in its strings."""
    if isinstance(value, bool):
        return
    if isinstance(value, (int, float)):
        yield float(value)
    elif isinstance(value, str):
        yield from (float(m) for m in NUMBER.findall(value))
    elif isinstance(value, dict):
        for v in value.values():
            yield from _numbers(v)
    elif isinstance(value, (list, tuple)):
        for v in value:
            yield from _numbers(v)


def _half_unit(token: str) -> float:
    """Return half a unit in the last printed digit of a number token."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)

def test_the_simulated_ratio_is_printed_wherever_the_limit_is(report):
    """report.md and the console table state the closed-loop torque ratio of TOPPRA and of the held timing."""
    out, s = report
    text, console = (out / "report.md").read_text(), format_summary(s)
    t = s["timing"]
    for ratio in (t["simulated_peak_torque_ratio"], t["held_simulated_peak_torque_ratio"]):
        assert f"{ratio:.4f}" in text and f"{ratio:.4f}" in console


def test_report_puts_results_beside_the_paper(report):
    """report.md names the paper's statements and the places where the results differ, and says what each case is."""
    out, _ = report
    text = (out / "report.md").read_text()
    for phrase in ("1.6 to 1.9 rad", "Erratum", "unlike the paper", "Table I as printed", "TOPPRA",
                   "Where the overrun comes from"):
        assert phrase in text
    for name in CASES:
        assert f"- **{name}**: " in text


def test_report_embeds_every_figure_and_explains_the_pages(report):
    """report.md embeds each PNG of the folder as an image and tells how to open each motion page."""
    out, _ = report
    text = (out / "report.md").read_text()
    embedded = re.findall(r"!\[[^\]]+\]\(([^)]+)\)", text)
    assert sorted(embedded) == sorted(p.name for p in out.glob("*.png"))
    assert "browser" in text and "no server" in text and "#t=" in text
    for page in out.glob("*.html"):
        assert f"`{page.name}`" in text


def test_every_number_in_the_report_is_in_the_summary(report):
    """Each decimal number report.md prints is a number of summary.json at its printed precision (or in ms or %)."""
    out, _ = report
    text = (out / "report.md").read_text()
    known = np.array(sorted(set(_numbers(json.loads((out / "summary.json").read_text())))))
    missing = []
    for token in NUMBER.findall(text):
        x, tol = float(token), _half_unit(token) * (1 + 1e-9)
        if not any(np.any(np.abs(known * scale - x) <= tol) for scale in (1.0, 1e3, 1e2)):
            missing.append(token)
    assert not missing, f"numbers in report.md that summary.json does not hold: {missing}"
