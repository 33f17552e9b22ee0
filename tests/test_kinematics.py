"""Tests of zrm_pin.kinematics: the plane normal and pose constant, forward kinematics, Jacobians and limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin.errors import PlanningError
from zrm_pin.kinematics import (
    Limits,
    angles_from_relative,
    augmented_jacobian,
    forward_kinematics,
    plane_normal,
    pose_constant,
    relative_angles,
)
from zrm_pin.parameters import TABLE_I


def test_plane_normal_is_mass_ratio():
    """lambda is [1, h22/h11, h33/h11] with the first entry exactly one."""
    lam = plane_normal(TABLE_I)
    assert lam[0] == 1.0
    assert lam == pytest.approx([1.0, 0.116746, 0.127920], abs=1e-5)


def test_forward_kinematics_matches_eq16_and_eq17():
    """FK of Eq. (16) equals the rotated v(alpha1, alpha2) of Eq. (17), vectorized."""
    rng = np.random.default_rng(0)
    q = rng.uniform(-4, 4, size=(5, 7, 3))
    p = forward_kinematics(TABLE_I, q)
    assert p.shape == (5, 7, 2)
    l1, l5, l9 = TABLE_I.l[0], TABLE_I.l[4], TABLE_I.l[8]
    a1, a2 = relative_angles(q)
    v = l1 - l5 * np.exp(1j * a1) + l9 * np.exp(1j * (a1 + a2))
    z = np.exp(1j * q[..., 0]) * v
    assert np.allclose(p[..., 0], z.real, atol=1e-14) and np.allclose(p[..., 1], z.imag, atol=1e-14)


def test_relative_angles_round_trip():
    """angles_from_relative inverts relative_angles (Eq. 15)."""
    q = angles_from_relative(0.3, 1.2, 2.5)
    a1, a2 = relative_angles(q)
    assert (float(a1), float(a2)) == pytest.approx((1.2, 2.5), abs=1e-15)
    assert q[0] == 0.3


def test_full_turn_shifts_b():
    """A full turn of the arm shifts b by 2 pi (1 + lambda2 + lambda3)."""
    q = np.array([0.1, 1.3, 2.0])
    shift = pose_constant(TABLE_I, q + 2 * math.pi) - pose_constant(TABLE_I, q)
    assert shift == pytest.approx(2 * math.pi * plane_normal(TABLE_I).sum(), abs=1e-12)


def test_augmented_jacobian_matches_finite_differences():
    """The augmented Jacobian is the derivative of (x, y, b) with respect to q."""
    q = np.array([0.4, 2.1, 2.9])
    h = 1e-7
    lam = plane_normal(TABLE_I)
    num = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        fp = np.r_[forward_kinematics(TABLE_I, q + e), lam @ (q + e)]
        fm = np.r_[forward_kinematics(TABLE_I, q - e), lam @ (q - e)]
        num[:, j] = (fp - fm) / (2 * h)
    assert np.allclose(augmented_jacobian(TABLE_I, q), num, atol=1e-7)


def test_limits_admit_checks_singularities():
    """Limits.admits rejects poses near any flat parallelogram, including alpha2 = pi."""
    wide = Limits(alpha1=(0.0, 2 * math.pi), alpha2=(0.0, 2 * math.pi), margin=0.1)
    good = angles_from_relative(0.0, 2.0, 2.0)
    assert wide.admits(good)
    assert not wide.admits(angles_from_relative(0.0, 2.0, math.pi))  # P-U-W-S flat, link 9 in line with 5
    assert not wide.admits(angles_from_relative(0.0, math.pi - 0.05, 2.0))  # O-P-R-Q
    assert not wide.admits(angles_from_relative(0.0, 1.0, math.pi - 1.0 + 0.05))  # O-P-U-T
    qs = angles_from_relative(np.zeros(3), np.array([2.0, 2.0, 1.1]), np.array([2.0, math.pi, 2.0]))
    assert wide.admits(qs).tolist() == [True, False, False]


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"alpha1": (2.0, 1.0)}, "alpha1"),
        ({"alpha2": (0.1, float("nan"))}, "alpha2"),
        ({"alpha1": (-0.5, 1.0)}, "alpha1"),
        ({"alpha2": (0.5, 7.0)}, "alpha2"),
        ({"margin": -0.1}, "margin"),
        ({"alpha1": (3.1, 3.14), "margin": 0.1}, "no admissible pose"),
    ],
)
def test_bad_limits_raise(kwargs, needle):
    """Invalid limits raise PlanningError naming the field or the empty result."""
    with pytest.raises(PlanningError, match=needle):
        Limits(**kwargs)

