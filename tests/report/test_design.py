"""Tests of zrm_pin.report.design: the report's design section and Appendix A's agreement with Pinocchio."""

from __future__ import annotations

import numpy as np

from zrm_pin import TABLE_I, analytic
from zrm_pin.model.robot import load_robot


def test_the_appendix_agreement_matches_a_brute_force_check(report):
    """The Appendix agreement is the brute-force one: H (A1) against Pinocchio's on other random states."""
    _, s = report
    # the Appendix check, redone here on other states
    robot, rng = load_robot(TABLE_I), np.random.default_rng(7)
    worst = 0.0
    for q in rng.uniform(-np.pi, np.pi, (50, 3)):
        worst = max(worst, float(np.abs(robot.mass_matrix(q) - analytic.mass_matrix(TABLE_I, q)).max()))
    assert worst < 1e3 * max(s["appendix"]["max_dH"], np.finfo(float).eps)


def test_the_given_design_is_called_table_i_only_when_it_is(tmp_path):
    """format_design labels the given row "Table I" for Table I, and a file's own design as the file's."""
    import dataclasses

    from zrm_pin import TABLE_I
    from zrm_pin.report import design_summary, format_design

    assert "given (Table I)" in format_design(design_summary(TABLE_I, n=5))
    other = dataclasses.replace(TABLE_I, m=(7.5, *TABLE_I.m[1:]))
    text = format_design(design_summary(other, n=5))
    assert "given (the file's)" in text and "Table I" not in text.split("\n\n")[1]
