"""Tests of zrm_pin.bench.verification: the dynamics check compares terms that are not zero."""

from __future__ import annotations

import numpy as np

from zrm_pin.model import analytic


def test_verification_bench_compares_non_zero_couplings_and_gravity(results, arms):
    """The dynamics check runs on Table I as printed, whose V and G are not zero, and bounds G by g |k|."""
    ver = results["details"]["verification"]
    arm = arms["table-i"]
    assert ver["design"] == arm.name
    assert ver["max_dH"] < 1e-8 * ver["max_offdiag_H"]
    assert ver["max_dV"] < 1e-8 * ver["max_V"]
    assert ver["max_dG"] < 1e-8 * ver["max_G"]
    k = arm.gravity * np.abs(analytic.gravity_coefficients(arm.params)).max()
    assert 0.5 * k < ver["max_G"] <= k * (1 + 1e-12)
