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
