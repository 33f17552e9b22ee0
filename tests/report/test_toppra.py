"""Tests of zrm_pin.report.toppra: the report's TOPPRA timings and their closed-loop torques."""

from __future__ import annotations

import numpy as np
import pytest


def test_simulated_torque_ratios_are_the_runs(report):
    """The closed-loop torque ratios are the simulated peak torques over the limits, and only toppra-held keeps them."""
    _, s = report
    t, ex = s["timing"], s["cases"]
    limit = np.asarray(t["torque_limit"])
    for name, key in (("toppra", "simulated_peak_torque_ratio"), ("toppra-held", "held_simulated_peak_torque_ratio")):
        assert t[key] == pytest.approx(np.max(np.asarray(ex[name]["peak_torque"]) / limit), rel=1e-12)
    assert t["simulated_peak_torque_ratio"] > 1 + t["held"]["tolerance"] >= t["held_simulated_peak_torque_ratio"]
    assert ex["toppra-held"]["duration"] >= ex["toppra"]["duration"]
