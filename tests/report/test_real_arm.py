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


def test_the_real_arm_places_counter_masses_freely_beside_the_fixed_places():
    """The real-arm section's re-balancing is the free placement (least mass, less than the fixed places on the same
    links, its sum h_ii ratio lower too), and its text prints both masses as computed."""
    from zrm_pin import Arm
    from zrm_pin.model.hardware import Payload
    from zrm_pin.rebalancing import rebalance
    from zrm_pin.report.real_arm import REAL_PAYLOAD, format_real_arm, real_arm_summary

    ra = real_arm_summary(Arm.exact(), configurations=20)
    p = ra["payload"]
    loaded = Arm.exact().with_payload(Payload(REAL_PAYLOAD))
    free, fixed = rebalance(loaded, objective="least-mass"), rebalance(loaded)
    assert p["penalty"]["added_mass"] == free.added_mass < fixed.added_mass == p["fixed_places"]["added_mass"]
    assert p["penalty"]["h_ratio"] < p["fixed_places"]["h_ratio"]
    text = "\n".join(format_real_arm(ra))
    assert f"{free.added_mass:.3f} kg added" in text and f"take **{fixed.added_mass:.3f} kg**" in text
    assert f"{free.added_mass / fixed.added_mass:.3f} of that mass" in text
    fx = p["fixed_places"]
    assert f"6 x {fx['places']} system has rank {fx['rank']}" in text and fx["unique"] == (fx["rank"] == fx["places"])
    li = p["least_inertia"]
    assert li["h_ratio"] < p["penalty"]["h_ratio"] and li["added_mass"] <= li["mass_budget"] * (1 + 1e-9)
