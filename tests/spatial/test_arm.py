"""Tests of zrm_pin.spatial.arm: the spatial arm object, its summary and the printed text."""

from __future__ import annotations

import numpy as np

from zrm_pin.arm import Arm
from zrm_pin.spatial.arm import cm_offsets, format_spatial, paper_layer_moments
from zrm_pin.spatial.kinematics import tip
from zrm_pin.spatial.layers import cm_coefficients, nominal_heights


def test_the_summary_holds_home_its_tip_and_the_checks(arm):
    """The summary names six motor angles, the tip there, the penalty and a CM check within 1e-12 m."""
    s = arm.summary(n=5)
    assert len(s["home"]) == 6 and np.allclose(s["home_tip"], tip(arm.design, s["home"]), atol=0, rtol=0)
    assert s["check"]["max_cm_offset"] < 1e-12 and s["check"]["max_linear_momentum_per_rate"] < 1e-13
    assert s["penalty"]["added_mass"] == arm.design.added_mass and s["reach"]["ok"]
    text = format_spatial(s)
    assert "penalty" in text and "64 of 64" in text and "NOT" not in text


def test_the_fixed_places_cost_more_or_cannot_balance():
    """The fixed-place re-balancing adds more than the least-mass placement with O2 at S, and behind S (towards W)
    its places cannot balance module 2, which the summary says in its one line."""
    from zrm_pin.spatial.arm import fixed_place_penalty
    from zrm_pin.spatial.design import design_spatial

    at_s = design_spatial(mount=0.0)
    fixed = fixed_place_penalty(at_s)
    assert fixed["fixed_place_added_mass"] > at_s.added_mass and fixed["fixed_place_refusal"] is None
    behind = fixed_place_penalty(design_spatial(mount=-0.1))
    assert behind["fixed_place_added_mass"] is None and "no solution" in behind["fixed_place_refusal"]


def test_a_failed_reach_is_said(arm):
    """When the ball check fails, the printed text says that not every point is reachable, and where."""
    s = arm.summary(n=1)
    s["reach"] = dict(s["reach"], admissible=60, ok=False, first_failure="the line towards (1, 0, 0) fails")
    assert "NOT every point within 0.1 m is reachable: the line towards (1, 0, 0) fails" in format_spatial(s)


def test_the_cm_check_follows_the_closures(arm):
    """The check's CM offsets are at rounding level on configurations away from home too."""
    cm, momentum = cm_offsets(arm, 3, seed=4)
    assert cm < 1e-12 and momentum < 1e-13


def test_the_paper_arm_has_a_hidden_in_plane_moment():
    """On a stack of 1 cm layers the paper's arm has layer moments G_k, which centring does not change."""
    p = Arm.exact().params
    G = paper_layer_moments()
    direct = (np.asarray(p.m) * nominal_heights(1.0)) @ cm_coefficients(p)
    assert np.allclose(G, direct, atol=1e-15) and np.abs(G).max() > 1e-2
