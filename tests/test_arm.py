"""Tests of zrm_pin.arm: the arm owns its parameters, limits and every constant derived from them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin import TABLE_I, Arm, ChoiceError, Limits, ParamsError, PlanningError
from zrm_pin.model import analytic
from zrm_pin.model.design import solve_balance
from zrm_pin.planning.selfmotion import self_motion

from .conftest import random_params


def test_paper_designs_by_name():
    """Arm.exact() is Table I made exact (Eq. 10), Arm.table_i() is Table I; both by name, and a bad name is refused."""
    assert Arm.exact().params == solve_balance(TABLE_I, near=TABLE_I.lc)
    assert Arm.table_i().params == TABLE_I
    assert Arm.design("exact").params == Arm.exact().params and Arm.design("table-i").params == TABLE_I
    assert Arm.exact(gravity=False).params.g == 0.0
    with pytest.raises(ChoiceError, match="exact, table-i"):
        Arm.design("nope")


def test_derived_constants_equal_appendix_a():
    """On random parameter sets, h_ii, lambda and the kinematic lengths equal Appendix A's, and are read-only."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        p = random_params(rng)
        arm = Arm(p)
        h = analytic.mass_matrix_diagonal(p)
        np.testing.assert_array_equal(arm.h_diagonal, h)
        np.testing.assert_array_equal(arm.lam, h / h[0])
        assert arm.lam[0] == 1.0 and (arm.l1, arm.l5, arm.l9) == (p.l[0], p.l[4], p.l[8])
        assert arm.scalars == (p.l[0], p.l[4], p.l[8], *arm.lam.tolist())
        with pytest.raises(ValueError):
            arm.lam[1] = 0.0


def test_plane_normal_is_the_mass_matrix_diagonal_ratio():
    """lambda = diag(H) / h11 to rounding, H from Appendix A's H(q) and from Pinocchio's CRBA, on several designs."""
    rng = np.random.default_rng(19)
    designs = [TABLE_I, solve_balance(TABLE_I, near=TABLE_I.lc)] + [random_params(rng) for _ in range(6)]
    for p in designs:
        arm = Arm(p)
        for q in rng.uniform(-math.pi, math.pi, (4, 3)):
            for H in (analytic.mass_matrix(p, q), arm.robot.mass_matrix(q)):
                h = np.diag(H)
                np.testing.assert_allclose(arm.lam, h / h[0], rtol=1e-13, atol=0)
                np.testing.assert_allclose(arm.h_diagonal, h, rtol=1e-13, atol=0)


def test_with_limits_and_without_gravity_make_new_arms():
    """with_limits and without_gravity return new arms; the original is unchanged and the robot shared where it can."""
    arm = Arm.exact()
    robot = arm.robot
    narrow = arm.with_limits(alpha1=(0.3, 2.5))
    assert narrow.limits == Limits(alpha1=(0.3, 2.5)) and arm.limits == Limits()
    assert narrow.robot is robot
    assert arm.with_limits(Limits(margin=0.2)).limits.margin == 0.2
    space = arm.without_gravity()
    assert space.params.g == 0.0 and arm.params.g == 9.81
    assert space.robot is not robot and float(space.robot.model.gravity.linear[1]) == 0.0


def test_robot_is_built_from_the_parameters():
    """The arm's robot has the arm's mass matrix (CRBA against Appendix A) and gravity."""
    arm = Arm.table_i()
    q = np.array([1.7, 3.0, 4.0])
    np.testing.assert_allclose(arm.robot.mass_matrix(q), analytic.mass_matrix(arm.params, q), atol=1e-12)
    assert arm.robot is arm.robot
    assert float(arm.robot.model.gravity.linear[1]) == -arm.gravity


def test_alpha1_grid_equals_fresh_terms_and_is_kept():
    """The arm's alpha1 grid equals the terms evaluated afresh, bit for bit, is read-only, and is built once per n."""
    arm = Arm.table_i()
    grid = arm.alpha1_grid(2001)
    fresh = arm.alpha1_terms(np.linspace(*arm.limits.alpha1, 2001))
    for got, want in zip(grid, fresh, strict=True):
        np.testing.assert_array_equal(got, want)
    assert arm.alpha1_grid(2001) is grid
    assert not grid.a1.flags.writeable


def test_reachable_radii_bound_the_self_motion():
    """Every admissible pose's radius lies in the arm's reachable radii, and points beyond them are unreachable."""
    arm = Arm.table_i()
    rmin, rmax = arm.reachable_radii
    rng = np.random.default_rng(2)
    for _ in range(20):
        r, th = rng.uniform(rmin + 1e-3, rmax - 1e-3), rng.uniform(-math.pi, math.pi)
        try:
            self_motion(arm, (r * math.cos(th), r * math.sin(th)))
        except PlanningError as exc:
            assert "not every direction" in str(exc)
    with pytest.raises(PlanningError, match="unreachable"):
        self_motion(arm, (rmax + 0.01, 0.0))


def test_curves_are_kept_per_arm_and_bounded():
    """Self-motion curves are kept by their arm only (no module-level cache), at most CURVES_KEPT of them."""
    from zrm_pin.arm import CURVES_KEPT

    a, b = Arm.table_i(), Arm.table_i()
    self_motion(a, (0.5, 0.5))
    assert len(a.curves) == 1 and len(b.curves) == 0
    for k in range(CURVES_KEPT + 5):
        self_motion(a, (0.5, 0.5 + 0.001 * k))
    assert len(a.curves) == CURVES_KEPT
    a.curves.clear()
    assert len(a.curves) == 0


def test_bad_arguments_are_refused():
    """An arm needs a Params and a Limits; anything else is a one-line error saying what to give."""
    with pytest.raises(ParamsError, match="Arm.exact"):
        Arm({"l": 1})  # type: ignore[arg-type]
    with pytest.raises(PlanningError, match="Limits"):
        Arm(TABLE_I, limits=(0.2, 2.9))  # type: ignore[arg-type]


def test_from_file_reads_a_parameter_file(tmp_path):
    """Arm.from_file reads a TOML parameter file (missing keys from Table I) and names the arm after it."""
    path = tmp_path / "space.toml"
    path.write_text("g = 0.0\n")
    arm = Arm.from_file(path)
    assert arm.params.g == 0.0 and arm.params.l == TABLE_I.l and arm.name == "space.toml"
