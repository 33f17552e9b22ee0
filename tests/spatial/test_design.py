"""Tests of zrm_pin.spatial.design: module 2 scaled, module 1 re-balanced for it, the mount and the layers."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.arm import Arm
from zrm_pin.errors import ParamsError
from zrm_pin.model.design import balance_residual
from zrm_pin.model.hardware import Payload
from zrm_pin.rebalancing import rebalance
from zrm_pin.spatial.design import (
    COUNTER_MASS_LINKS,
    design_spatial,
    least_mass_placement,
    mount_rotation,
    scaled_module,
)
from zrm_pin.spatial.layers import cm_coefficients, point_on_link9


def test_a_scaled_copy_is_exact_and_scales_as_its_parts():
    """A copy at scale s meets Eq. (10) as the original does; masses scale as s^3, inertias as s^5."""
    p = Arm.exact().params
    for s in (0.3, 0.5):
        q = scaled_module(p, s)
        assert np.abs(balance_residual(q)).max() < 1e-13
        assert np.allclose(q.m, np.multiply(p.m, s**3)) and np.allclose(q.I, np.multiply(p.I, s**5))
        assert np.allclose(q.l, np.multiply(p.l, s)) and np.allclose(q.lc, np.multiply(p.lc, s))


def test_module_1_carries_module_2_balanced():
    """Module 1's links with M2 at O2 meet Eq. (10) (the 18 links' CM at O), module 2's CM is at O2 in 3-D."""
    d = design_spatial(scale=0.5, mount=0.15)
    c1 = np.vstack([cm_coefficients(d.module1), point_on_link9(d.module1, d.mount)])
    m1 = np.array([*d.module1.m, d.mass2])
    assert np.abs(m1 @ c1).max() < 1e-12
    assert abs(m1 @ np.array([*d.heights1, d.mount_height])) < 1e-14
    assert np.abs(np.asarray(d.module2.m) @ cm_coefficients(d.module2)).max() < 1e-13
    assert abs(np.asarray(d.module2.m) @ d.heights2) < 1e-15
    g1, g2 = d.layer_moments()
    assert np.abs(g1).max() < 1e-14 and np.abs(g2).max() < 1e-15


def test_least_mass_placement_adds_no_more_than_any_places_on_its_links():
    """The least-mass placement adds no more mass than the fixed default places, nor than a fine grid of places on
    the same links (the linear programme over the grid can only match it)."""
    p = Arm.exact().params
    arm = Arm(p, payload=Payload(2.0, 0.0, (p.l[8] - 0.15, 0.0)))
    free = least_mass_placement(arm)
    grid = [(j, x) for j in COUNTER_MASS_LINKS for x in np.linspace(-p.l[j - 1], p.l[j - 1], 9)]
    assert free.added_mass <= rebalance(arm, counter_masses=grid).added_mass + 1e-9
    assert free.added_mass < rebalance(arm).added_mass
    assert np.abs(free.residual_after).max() < 1e-12


def test_the_mount_rotation_puts_z2_on_the_axis():
    """Module 2's base frame is a rotation whose z is the axis and whose x is the part of z across it."""
    for u in ((1.0, 0.0, 0.0), (0.0, 0.6, 0.8), (-0.6, 0.0, 0.8)):
        R = mount_rotation(np.array(u))
        assert np.allclose(R.T @ R, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)
        assert np.allclose(R[:, 2], u) and R[2, 0] > 0 and abs(R[:, 0] @ np.array(u)) < 1e-15


def test_the_axis_is_made_a_unit_vector():
    """Any length of axis gives the same design as its unit vector."""
    a, b = design_spatial(axis=(0.0, 3.0, 0.0)), design_spatial(axis=(0.0, 1.0, 0.0))
    assert np.allclose(a.axis, b.axis) and np.linalg.norm(a.axis) == pytest.approx(1.0)


@pytest.mark.parametrize(("kwargs", "words"), [
    ({"axis": (0.0, 0.0, 0.0)}, "zero length"),
    ({"axis": (0.0, 0.001, 1.0)}, "along module 1's axis"),
    ({"axis": (1.0, 0.0)}, "give 3 values"),
    ({"mount": 0.31}, "off link 9"),
    ({"mount": -0.21}, "off link 9"),
    ({"mount": float("nan")}, "not finite"),
    ({"scale": 0.0}, "outside"),
    ({"scale": 1.5}, "outside"),
    ({"placement": "anywhere"}, "not one of"),
])
def test_bad_designs_are_refused_in_one_line(kwargs, words):
    """An axis of zero length or along z, a mount off link 9, a scale out of range: one line naming the fix."""
    with pytest.raises(ParamsError) as exc:
        design_spatial(**kwargs)
    text = str(exc.value)
    assert words in text and "\n" not in text and ("give" in text or "choose" in text)
