"""Tests of zrm_pin.planning.kinematics: the pose constant, forward kinematics and Jacobians."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from zrm_pin import Arm
from zrm_pin.limits import relative_angles
from zrm_pin.model.chain import chain_tip
from zrm_pin.planning.kinematics import augmented_jacobian, forward_kinematics, pose_constant

ARM = Arm.table_i()



def test_plane_normal_is_mass_ratio():
    """lambda is [1, h22/h11, h33/h11] with the first entry exactly one."""
    lam = ARM.lam
    assert lam[0] == 1.0
    assert lam == pytest.approx([1.0, 0.116746, 0.127920], abs=1e-5)


def test_forward_kinematics_matches_eq16_and_eq17():
    """FK of Eq. (16) equals the rotated v(alpha1, alpha2) of Eq. (17), vectorized."""
    rng = np.random.default_rng(0)
    q = rng.uniform(-4, 4, size=(5, 7, 3))
    p = forward_kinematics(ARM, q)
    assert p.shape == (5, 7, 2)
    l1, l5, l9 = ARM.params.l[0], ARM.params.l[4], ARM.params.l[8]
    a1, a2 = relative_angles(q)
    v = l1 - l5 * np.exp(1j * a1) + l9 * np.exp(1j * (a1 + a2))
    z = np.exp(1j * q[..., 0]) * v
    assert np.allclose(p[..., 0], z.real, atol=1e-14) and np.allclose(p[..., 1], z.imag, atol=1e-14)


def test_chain_tip_on_floats_equals_forward_kinematics_bit_for_bit():
    """chain_tip on float cosines gives forward_kinematics's numbers exactly, and in link 1's frame its radius."""
    rng = np.random.default_rng(3)
    lengths = ARM.scalars[:3]
    for q in rng.uniform(-math.pi, math.pi, (50, 3)):
        q = q.tolist()
        tip = chain_tip(lengths, np.cos(q).tolist(), np.sin(q).tolist())  # floats, not arrays
        assert tip == tuple(forward_kinematics(ARM, q).tolist())
        a1, a2 = (float(v) for v in relative_angles(np.array(q)))
        local = chain_tip(lengths, (1.0, math.cos(a1), -math.cos(a1 + a2)), (0.0, math.sin(a1), -math.sin(a1 + a2)))
        assert math.hypot(*local) == pytest.approx(math.hypot(*tip), abs=1e-14)


def test_full_turn_shifts_b():
    """A full turn of the arm shifts b by 2 pi (1 + lambda2 + lambda3)."""
    q = np.array([0.1, 1.3, 2.0])
    shift = pose_constant(ARM, q + 2 * math.pi) - pose_constant(ARM, q)
    assert shift == pytest.approx(2 * math.pi * ARM.lam.sum(), abs=1e-12)


def test_augmented_jacobian_matches_finite_differences():
    """The augmented Jacobian is the derivative of (x, y, b) with respect to q."""
    q = np.array([0.4, 2.1, 2.9])
    h = 1e-7
    lam = ARM.lam
    num = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        fp = np.r_[forward_kinematics(ARM, q + e), lam @ (q + e)]
        fm = np.r_[forward_kinematics(ARM, q - e), lam @ (q - e)]
        num[:, j] = (fp - fm) / (2 * h)
    assert np.allclose(augmented_jacobian(ARM, q), num, atol=1e-7)


@settings(deadline=None, derandomize=True, max_examples=150)
@given(shape=st.lists(st.integers(1, 4), min_size=0, max_size=2), seed=st.integers(0, 2**16),
       bad=st.sampled_from([math.nan, math.inf, -math.inf, 1e300]))
def test_a_bad_angle_anywhere_in_a_batch_is_named_never_computed(shape, seed, bad):
    """A NaN, infinite or huge angle anywhere in a batch of configurations makes every vectorized function raise a
    PlanningError naming that element; the same batch without it gives finite results of the batch's shape."""
    from zrm_pin.errors import PlanningError
    from zrm_pin.limits import DEFAULT_LIMITS
    from zrm_pin.planning.kinematics import jacobian
    from zrm_pin.planning.pieces import plane_pieces

    rng = np.random.default_rng(seed)
    q = rng.uniform(-3.0, 3.0, (*shape, 3))
    funcs = [lambda x: pose_constant(ARM, x), lambda x: forward_kinematics(ARM, x), lambda x: jacobian(ARM, x),
             lambda x: augmented_jacobian(ARM, x), lambda x: relative_angles(x)[0], DEFAULT_LIMITS.admits,
             plane_pieces(ARM).of_configurations]
    for f in funcs:
        out = np.asarray(f(q))
        assert out.shape[:len(shape)] == tuple(shape) and np.all(np.isfinite(out.astype(float)))
    where = tuple(int(rng.integers(0, n)) for n in (*shape, 3))
    q[where] = bad
    index = "[" + ", ".join(map(str, where)) + "]"
    for f in funcs:
        with pytest.raises(PlanningError, match=re.escape(f"q{index} = ")):
            f(q)


def test_jacobian_drift_is_the_tip_acceleration_at_zero_joint_acceleration():
    """jacobian_drift(q, qd) is d2/dt2 FK(q + t qd) at t = 0 (central differences), vectorized over a batch, and
    J qdd + jacobian_drift is the tip acceleration of q + t qd + t^2 qdd / 2."""
    from zrm_pin.planning.kinematics import jacobian, jacobian_drift

    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-3, 3, (4, 6, 3)), rng.uniform(-2, 2, (4, 6, 3)), rng.uniform(-2, 2, (4, 6, 3))
    drift = jacobian_drift(ARM, q, qd)
    assert drift.shape == (4, 6, 2)
    h = 1e-4
    fk = [forward_kinematics(ARM, q + t * qd + 0.5 * t**2 * qdd) for t in (-h, 0.0, h)]
    second = (fk[0] - 2 * fk[1] + fk[2]) / h**2
    want = np.einsum("...ij,...j->...i", jacobian(ARM, q), qdd) + drift
    np.testing.assert_allclose(second, want, atol=1e-6)
    np.testing.assert_allclose(jacobian_drift(ARM, q[1, 2], qd[1, 2]), drift[1, 2], rtol=0, atol=0)


def test_jacobian_drift_refuses_rates_of_another_shape():
    """Rates of a shape other than the configurations' raise a PlanningError that names both shapes."""
    from zrm_pin.errors import PlanningError
    from zrm_pin.planning.kinematics import jacobian_drift

    with pytest.raises(PlanningError, match=r"^q has shape 2 x 3 and qd has shape 3; give one rate per angle"):
        jacobian_drift(ARM, np.zeros((2, 3)), np.zeros(3))
