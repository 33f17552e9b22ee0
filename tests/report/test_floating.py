"""Tests of zrm_pin.report.floating: the report's arm on a satellite (a free-floating base)."""

from __future__ import annotations

from zrm_pin.report import FLOATING_MOTIONS


def test_only_the_reactionless_motion_leaves_the_spacecraft_still(report):
    """On the example spacecraft the reactionless motion turns and moves the base by rounding only, where the
    Cartesian and joint motions turn it and leave it turned; every run keeps its momentum; on Table I as printed the
    reaction null-space path turns the base far less than the plane's."""
    _, s = report
    m = s["floating"]["motions"]
    assert list(m) == list(FLOATING_MOTIONS)
    still = m["reactionless"]
    assert abs(still["base_attitude_peak"]) <= 1e-12 and abs(still["base_translation_peak"]) <= 1e-12
    for name in ("cartesian", "joint"):
        r = m[name]
        assert r["base_attitude_peak"] > 1e-4 and abs(r["base_attitude_final"]) > 0.5 * r["base_attitude_peak"]
    assert all(r["momentum_drift"] <= 1e-9 for r in m.values())
    ti = s["floating"]["table_i"]
    assert abs(ti["rns"]) <= 1e-12 < 1e-9 < ti["plane"]
