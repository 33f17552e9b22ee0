"""Tests of zrm_pin.spatial.kinematics: the tip, its Jacobian, the reaction-free rows and the conditioning."""

from __future__ import annotations

import numpy as np

from zrm_pin.spatial import kinematics as k
from zrm_pin.spatial.design import design_spatial


def test_the_jacobian_is_the_tips_derivative():
    """The analytic Jacobian matches central differences of the tip at random configurations."""
    d = design_spatial(axis=(0.3, 0.5, 0.6), mount=0.1, scale=0.45)
    rng = np.random.default_rng(1)
    q = rng.uniform(-3, 3, (8, 6))
    h = 1e-6
    fd = np.stack([(k.tip(d, q + h * e) - k.tip(d, q - h * e)) / (2 * h) for e in np.eye(6)], -1)
    assert np.abs(k.tip_jacobian(d, q) - fd).max() < 1e-8


def test_the_jacobian_rate_is_the_tips_acceleration_at_zero_joint_acceleration():
    """Jdot v equals the second derivative of the tip along q + v t at t = 0 (second central differences of the
    tip, an independent computation) at random configurations and rates, to 1e-5 of its size."""
    d = design_spatial(axis=(0.3, 0.5, 0.6), mount=0.1, scale=0.45)
    rng = np.random.default_rng(4)
    q, v = rng.uniform(-3, 3, (8, 6)), rng.normal(size=(8, 6))
    h = 1e-4
    fd = (k.tip(d, q + h * v) - 2 * k.tip(d, q) + k.tip(d, q - h * v)) / h**2
    rate = k.tip_jacobian_rate(d, q, v)
    assert rate.shape == (8, 3)
    assert np.abs(rate - fd).max() <= 1e-5 * np.abs(fd).max()


def test_the_tip_is_vectorized():
    """The tip of a batch of configurations is the tip of each one."""
    d = design_spatial()
    q = np.random.default_rng(2).uniform(-3, 3, (4, 6))
    assert np.allclose(k.tip(d, q), [k.tip(d, qi) for qi in q], atol=1e-15, rtol=0)


def test_the_reaction_free_basis_spans_the_structural_set():
    """The basis is orthonormal, holds link 9 (qd3 = 0) and keeps both momentum rows h1.qd1 and h2.pd at zero."""
    d = design_spatial()
    N = k.reaction_free_basis(d)
    assert np.allclose(N.T @ N, np.eye(3), atol=1e-14)
    assert np.abs(N[2]).max() < 1e-15
    assert np.abs(d.h1 @ N[:3]).max() < 1e-14 and np.abs(d.h2 @ N[3:]).max() < 1e-14


def test_conditioning_is_the_smallest_singular_values():
    """conditioning gives the least singular value of [J; C] and of J N, computed here directly."""
    d = design_spatial()
    q = np.random.default_rng(4).uniform(-3, 3, 6)
    J = k.tip_jacobian(d, q)
    square, reduced = k.conditioning(d, q)
    assert np.isclose(square, np.linalg.svd(np.vstack([J, k.reaction_rows(d)]), compute_uv=False)[-1])
    assert np.isclose(reduced, np.linalg.svd(J @ k.reaction_free_basis(d), compute_uv=False)[-1])


def test_margins_see_a_flat_parallelogram():
    """A flat parallelogram of either module shows as zero margin and a broken limit."""
    q = np.array([0.0, 1.2, 0.8, 0.3, 1.5, 1.0])
    flat = q.copy()
    flat[5] = flat[4]  # module 2's P-U-W-S flat (q3 - q2 = 0)
    assert k.flat_margin(q) > 0.1 and k.limit_slack(q) > 0
    assert k.flat_margin(flat) < 1e-15 and k.limit_slack(flat) < 0
