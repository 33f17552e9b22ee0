"""Tests of zrm_pin.report.not_decoupled: the report's arms that are not decoupled (reaction null space)."""

from __future__ import annotations


def test_the_reaction_null_space_section_is_reaction_free_where_the_plane_is_not(report):
    """Arms that are not decoupled: the RNS plans are reaction-free (quintic and TOPPRA) where the plane's are not;
    reaction-free feedback reaches the goal without loading the base, on the nominal and the heavier plant."""
    _, s = report
    nd = s["not_decoupled"]
    for p in nd["plans"].values():
        assert p["rns"] <= 1e-9 and p["rns_toppra"] <= 1e-9 < 1e-6 < p["plane"]
    for c in (nd["controllers"], nd["controllers_mass_error"]):
        assert c["reaction_free"]["peak_base_moment"] <= 1e-8 < 1e-3 < c["computed_torque"]["peak_base_moment"]
    assert nd["controllers"]["reaction_free"]["goal_tip_error"] <= 1e-5
