"""Tests of zrm_pin.model.robot.balance_check: Pinocchio's check of a design."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from zrm_pin import TABLE_I, ParamsError
from zrm_pin.model import analytic
from zrm_pin.model.design import solve_balance
from zrm_pin.model.robot import (
    MAX_BALANCE_CONFIGURATIONS,
    check_balance,
    load_robot,
)

from ...conftest import random_params
from ._shared import _hardware


def test_exact_design_is_balanced_and_decoupled(exact_robot):
    """For Table I made exact, H is diagonal and constant, G = 0 and the CM stays at O."""
    c = check_balance(exact_robot, n=500, seed=7)
    assert c["configurations"] == 500
    assert c["max_off_diagonal"] < 1e-12
    assert c["max_diagonal_change"] < 1e-12
    assert c["max_gravity_torque"] < 1e-12
    assert c["max_cm_offset"] < 1e-12


def test_table_i_as_printed_is_only_nearly_balanced(table_robot):
    """Table I as printed leaves small but non-zero coupling, gravity torque and CM offset."""
    c = check_balance(table_robot, n=500, seed=7)
    assert 1e-7 < c["max_off_diagonal"] < 1e-3
    assert 1e-5 < c["max_gravity_torque"] < 1e-1
    assert 1e-7 < c["max_cm_offset"] < 1e-3
    assert c["max_diagonal_change"] < 1e-12


def test_unbalanced_design_fails_the_check():
    """A design with all lc = 0 is far from balanced, so the check can fail."""
    c = check_balance(load_robot(dataclasses.replace(TABLE_I, lc=(0.0,) * 9)), n=50)
    assert c["max_off_diagonal"] > 1e-2 and c["max_gravity_torque"] > 1.0 and c["max_cm_offset"] > 1e-2


@pytest.mark.parametrize(
    ("n", "pattern"),
    [(10**12, "more than 1000000"), (MAX_BALANCE_CONFIGURATIONS + 1, "more than 1000000"), (0, "n = 0"),
     (2.5, "integer >= 1"), (True, "integer >= 1"), (10**5000, "about 5001 digits")],
    ids=["1e12", "bound+1", "zero", "float", "bool", "int-5001-digits"],
)
def test_check_balance_counts_are_bounded(table_robot, n, pattern):
    """A configuration count past the stated bound, or not a positive integer, is refused before any work."""
    with pytest.raises(ParamsError, match=pattern) as info:
        check_balance(table_robot, n)
    assert "\n" not in str(info.value)


def test_check_balance_refuses_a_bad_seed_or_robot(table_robot):
    """A negative or non-integer seed, or something that is not a robot, is a one-line error."""
    for seed in (-1, 0.5, "x"):
        with pytest.raises(ParamsError, match="seed"):
            check_balance(table_robot, 5, seed=seed)
    with pytest.raises(ParamsError, match="not a Robot"):
        check_balance(TABLE_I, 5)  # type: ignore[arg-type]


def test_check_balance_reports_the_maxima_over_its_configurations():
    """The check's figures are Appendix A's maxima over its seeded uniform configurations (CM from Eq. A3's k)."""
    rng = np.random.default_rng(8)
    for p in (TABLE_I, random_params(rng), random_params(rng)):
        c = check_balance(load_robot(p), n=40, seed=3)
        qs = np.random.default_rng(3).uniform(-np.pi, np.pi, (40, 3))
        H = [analytic.mass_matrix(p, q) for q in qs]
        off = max(np.abs(h - np.diag(np.diag(h))).max() for h in H)
        grav = max(np.abs(analytic.gravity(dataclasses.replace(p, g=9.81), q)).max() for q in qs)
        k = analytic.gravity_coefficients(p)  # M c = sum k_i e(q_i): the weight's moment about O is g M c_x
        cm = max(np.hypot(k @ np.cos(q), k @ np.sin(q)) for q in qs) / sum(p.m)
        h = analytic.mass_matrix_diagonal(p)  # the mean momentum row: its cos(q_i - q_j) terms average out
        plane = max(np.abs(analytic.momentum_row(p, q) / analytic.momentum_row(p, q)[0] - h / h[0]).max() for q in qs)
        np.testing.assert_allclose([c["max_off_diagonal"], c["max_gravity_torque"], c["max_cm_offset"],
                                    c["max_plane_variation"]], [off, grav, cm, plane], rtol=1e-9)
        assert c["max_diagonal_change"] < 1e-12 * max(np.diag(H[0]))


def test_balance_check_sees_a_payload_but_not_rotors():
    """Rotors keep the exact design balanced (constant, diagonal H and one plane); a payload breaks all of it."""
    rng = np.random.default_rng(26)
    payload, motors = _hardware(rng)
    p = solve_balance(TABLE_I, near=TABLE_I.lc)
    c = check_balance(load_robot(p, motors=motors), n=200)
    assert max(c["max_off_diagonal"], c["max_gravity_torque"], c["max_cm_offset"], c["max_plane_variation"]) < 1e-12
    c = check_balance(load_robot(p, payload=payload), n=200)
    assert min(c["max_off_diagonal"], c["max_gravity_torque"], c["max_cm_offset"], c["max_plane_variation"]) > 1e-4
