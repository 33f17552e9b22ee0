"""Tests of zrm_pin.report.real_arm: the report's real arm (payload, motors, friction)."""

from __future__ import annotations


def test_the_real_arm_section_breaks_the_motion_and_restores_it(report):
    """The report's real arm: the payload breaks the motion and re-balancing restores it; the motor-aware plane is
    reactionless where the naive plane is not; exact friction compensation cuts the moment."""
    out, s = report
    ra = s["real_arm"]
    p, mo, f = ra["payload"], ra["motors"], ra["friction"]
    assert not p["reactionless"] and p["peak_base_moment"] > 1e-3
    assert p["rebalanced_reactionless"] and p["rebalanced_peak_base_moment"] <= 1e-9
    assert mo["aware_peak_base_moment"] <= 1e-9 < 1e-3 < mo["naive_peak_base_moment"]
    assert f["cases"]["compensated"]["peak_base_moment"] < f["cases"]["uncompensated"]["peak_base_moment"] / 10
    assert "## Beyond the paper: the real arm" in (out / "report.md").read_text()
