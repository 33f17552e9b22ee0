"""Tests of zrm_pin.spatial.layers: the CM coefficients, the layer moments and the layer balance."""

from __future__ import annotations

import numpy as np

from zrm_pin.arm import Arm
from zrm_pin.spatial.layers import balance_layers, centred, cm_coefficients, layer_moments, nominal_heights


def test_cm_coefficients_carry_the_static_balance():
    """The exact design's first moments sum_i m_i c_ik vanish (its CM at O), Table I's only to its rounding."""
    exact = Arm.exact().params
    table = Arm.table_i().params
    assert np.abs(np.asarray(exact.m) @ cm_coefficients(exact)).max() < 1e-14
    assert np.abs(np.asarray(table.m) @ cm_coefficients(table)).max() > 1e-6


def test_cm_coefficients_give_the_pinocchio_cms():
    """The CM of every link from the coefficients is Pinocchio's CM of the planar arm at random configurations."""
    import pinocchio as pin

    a = Arm.exact()
    robot = a.robot
    rng = np.random.default_rng(3)
    c = cm_coefficients(a.params)
    for q in rng.uniform(-3, 3, (5, 3)):
        e = np.stack([np.cos(q), np.sin(q)], -1)  # (3, 2)
        mine = c @ e
        pin.forwardKinematics(robot.model, robot.data, robot.tree_q(q))
        joints = [robot.model.getJointId(f"j{i}") for i in range(1, 10)]
        theirs = [robot.data.oMi[j].act(robot.model.inertias[j].lever)[:2] for j in joints]
        assert np.abs(mine - np.array(theirs)).max() < 1e-12


def test_balanced_layers_leave_no_layer_moment_and_change_least():
    """The balanced heights make every G_k zero, and any other heights that do are farther from the nominal stack."""
    p = Arm.exact().params
    z0 = nominal_heights(1.0)
    z = balance_layers(p, z0)
    assert np.abs(layer_moments(p.m, z, cm_coefficients(p))).max() < 1e-15
    A = (np.asarray(p.m)[:, None] * cm_coefficients(p)).T
    null = np.linalg.svd(A)[2][3:]
    rng = np.random.default_rng(0)
    for w in rng.normal(size=(20, 6)):
        other = z + 0.01 * (w @ null)
        assert np.abs(A @ other).max() < 1e-15
        assert np.linalg.norm(other - z0) > np.linalg.norm(z - z0)


def test_a_carried_mass_enters_the_balance():
    """A point mass carried at a fixed height is balanced with the links: G of links and mass together is zero."""
    p = Arm.exact().params
    c9 = np.array([p.l[0], -p.l[4], -0.1])
    z = balance_layers(p, nominal_heights(1.0), [(2.0, 0.07, c9)])
    total = layer_moments([*p.m, 2.0], [*z, 0.07], np.vstack([cm_coefficients(p), c9]))
    assert np.abs(total).max() < 1e-15
    assert np.abs(layer_moments(p.m, z, cm_coefficients(p))).max() > 1e-3


def test_the_height_origin_is_free_on_a_balanced_module():
    """Moving every height by one amount leaves G unchanged (the static balance), and centring zeroes the mean."""
    p = Arm.exact().params
    z = nominal_heights(1.0)
    c = cm_coefficients(p)
    assert np.allclose(layer_moments(p.m, z + 0.37, c), layer_moments(p.m, z, c), atol=1e-14, rtol=0)
    assert abs(centred(p.m, z - centred(p.m, z))) < 1e-17
