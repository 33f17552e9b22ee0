"""Tests of zrm_pin.arm.arm: the arm owns its parameters, limits and every constant derived from them."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import zrm_pin
from zrm_pin import TABLE_I, Arm, ChoiceError, Limits, ParamsError, PlanningError
from zrm_pin.model import analytic
from zrm_pin.model.design import solve_balance
from zrm_pin.model.hardware import Friction, Motors, Payload
from zrm_pin.model.parameter_file import save_params
from zrm_pin.planning.selfmotion import self_motion
from zrm_pin.simulation import simulate

from ..conftest import random_params


def test_paper_designs_by_name():
    """Arm.exact() is Table I made exact (Eq. 10), Arm.table_i() is Table I; both by name, and a bad name is refused."""
    assert Arm.exact().params == solve_balance(TABLE_I, near=TABLE_I.lc)
    assert Arm.table_i().params == TABLE_I
    assert Arm.design("exact").params == Arm.exact().params and Arm.design("table-i").params == TABLE_I
    assert Arm.exact(gravity=False).params.g == 0.0
    with pytest.raises(ChoiceError, match="exact, table-i"):
        Arm.design("nope")


def test_derived_constants_equal_appendix_a():
    """On random parameter sets, h_ii, k, lambda (from Pinocchio) equal Appendix A's to rounding, and are read-only."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        p = random_params(rng)
        arm = Arm(p)
        h = analytic.mass_matrix_diagonal(p)
        np.testing.assert_allclose(arm.h_diagonal, h, rtol=1e-13, atol=0)
        np.testing.assert_allclose(arm.momentum_row, h, rtol=1e-13, atol=0)
        np.testing.assert_allclose(arm.lam, h / h[0], rtol=1e-13, atol=0)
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


def test_a_robot_unwraps_an_arm_unless_told_to_take_the_robot_itself():
    """a_robot gives an arm's own robot; with arm=False it passes a robot through and refuses the arm in one line."""
    from zrm_pin.arm import a_robot

    arm = Arm.exact()
    assert a_robot(arm, PlanningError) is arm.robot
    assert a_robot(arm.robot, PlanningError, arm=False) is arm.robot
    with pytest.raises(PlanningError, match=r"^robot is a Arm, not a Robot; give an arm's \.robot") as err:
        a_robot(arm, PlanningError, arm=False)
    assert "\n" not in str(err.value)


def test_from_file_reads_a_parameter_file(tmp_path):
    """Arm.from_file reads a TOML parameter file and names the arm after it."""
    path = tmp_path / "space.toml"
    save_params(dataclasses.replace(TABLE_I, g=0.0), path)
    arm = Arm.from_file(path)
    assert arm.params.g == 0.0 and arm.params.l == TABLE_I.l and arm.name == "space.toml"


# --------------------------------------------------------------------------- payload, motors, friction

#: Geared motors: rotor inertia 1e-4 kg m^2 and gear ratio 50 on every motor.
GEARED = Motors(1e-4, 50.0)
A, B = (0.50, 0.50), (0.55, 0.90)


def test_an_arm_carries_its_payload_motors_and_friction():
    """with_payload/with_motors/with_friction make new arms (None removes); the other derivations keep them."""
    arm = Arm.exact()
    assert (arm.payload, arm.motors, arm.friction) == (None, None, None) and arm.ideal is arm
    p, m, f = Payload(0.5, 1e-3, (0.02, 0.0)), GEARED, Friction(0.01, 0.002)
    real = arm.with_payload(p).with_motors(m).with_friction(f)
    assert (real.payload, real.motors, real.friction) == (p, m, f) and (arm.payload, arm.motors) == (None, None)
    assert real.params == arm.params and real.name == arm.name and real.robot.payload == p and real.robot.motors == m
    assert real.with_friction(None).robot is real.robot  # friction is not in the model: the robot is shared
    assert real.with_payload(None).payload is None and real.with_motors(None).motors is None
    for other in (real.with_limits(alpha1=(0.3, 2.5)), real.without_gravity()):
        assert (other.payload, other.motors, other.friction) == (p, m, f)
    assert real.with_limits(margin=0.2).robot is real.robot
    assert (real.ideal.payload, real.ideal.motors, real.ideal.friction) == (None, None, None)
    assert arm.with_payload(Payload(0.0)).payload is None and arm.with_friction(Friction()).friction is None
    with pytest.raises(AttributeError):
        real.payload = None  # type: ignore[misc]
    for bad in ({"payload": 0.5}, {"motors": (1e-4, 50)}, {"friction": 0.1}):
        with pytest.raises(ParamsError, match="is not a") as exc:
            Arm(TABLE_I, **bad)  # type: ignore[arg-type]
        assert "\n" not in str(exc.value)


def test_the_plane_of_an_arm_with_motors_comes_from_the_rotor_momentum():
    """With rotors, lambda = (h_ii + J N) / (h11 + J1 N1) by hand: not h_ii / h11, nor the ratio of diag(H)."""
    rng = np.random.default_rng(50)
    for p in (solve_balance(TABLE_I, near=TABLE_I.lc), random_params(rng)):
        motors = Motors(tuple(rng.uniform(1e-5, 5e-4, 3)), tuple(rng.uniform(2, 100, 3)))
        arm = Arm(p, motors=motors)
        h = analytic.mass_matrix_diagonal(p)
        k = h + np.array(motors.momentum_gain)
        np.testing.assert_allclose(arm.momentum_row, k, rtol=1e-13)
        np.testing.assert_allclose(arm.lam, k / k[0], rtol=1e-13)
        np.testing.assert_allclose(arm.h_diagonal, h + np.array(motors.reflected_inertia), rtol=1e-13)
        assert np.abs(arm.lam - h / h[0]).max() > 1e-4
        assert np.abs(arm.lam - arm.h_diagonal / arm.h_diagonal[0]).max() > 1e-4


def test_the_motor_aware_plane_is_reactionless_in_simulation_and_the_naive_plane_is_not():
    """With J = 1e-4 kg m^2, N = 50: the motor-aware plane's run stays within 1e-9 N m; that of h_ii alone does not.

    The naive run's moment is predicted by the momentum: on a balanced arm n_z = -k . qdd, k = h_ii + J N.
    """
    arm = Arm.exact().with_motors(GEARED)
    aware = zrm_pin.plan(arm, A, B, b=2.4)
    run = simulate(arm, aware.trajectory)
    assert run.summary()["peak_base_moment"] <= 1e-9 and run.reaction.reactionless
    naive = zrm_pin.plan(arm.ideal, A, B, b=2.4)  # planned on lambda = h_ii / h11, as if there were no rotors
    run = simulate(arm, naive.trajectory)
    peak = run.summary()["peak_base_moment"]
    predicted = float(np.abs(naive.qdd @ arm.momentum_row).max())
    assert peak == pytest.approx(predicted, rel=0.02) and peak > 1e3 * run.reaction.tolerance
    assert not run.reaction.reactionless


def test_a_payload_moves_the_plane_and_plan_reads_the_loaded_arm():
    """A payload's effects match the point mass by hand, and plan's motion on the loaded arm's plane has its moment."""
    arm = Arm.exact()
    payload = Payload(0.5, 2e-3, (0.03, -0.01))
    loaded = arm.with_payload(payload)
    fx = loaded.balance_effects(n=3000, seed=1)
    p = arm.params
    u = np.array([p.l[0], p.l[4], math.hypot(payload.offset[0] - p.l[8], payload.offset[1])])  # |u1|, |u2|, |u3|
    pairs = payload.mass * max(u[0] * u[1], u[0] * u[2], u[1] * u[2])  # the largest |m u_i . u_j|
    assert pairs * 0.999 <= fx.off_diagonal <= pairs * (1 + 1e-12)
    reach = payload.mass * u.sum() / loaded.robot.mass  # the CM is at m r_p / M: largest when u1, u2, u3 line up
    assert reach * 0.99 <= fx.cm_offset <= reach * (1 + 1e-12)
    assert fx.ideal_cm_offset < 1e-12 and fx.ideal_off_diagonal < 1e-12 and fx.mass == pytest.approx(sum(p.m) + 0.5)
    h = np.diag(analytic.mass_matrix(p, np.zeros(3), payload))  # constant: h_ii + m |u_i|^2 (+ J on h33)
    np.testing.assert_allclose(loaded.lam, h / h[0], rtol=1e-12)
    assert fx.lam_change == pytest.approx(float(np.abs(h / h[0] - arm.lam).max()), rel=1e-12)
    assert fx.lam_variation > 1e-3
    motion = zrm_pin.plan(loaded, A, B)
    assert np.ptp(motion.q @ loaded.lam) < 1e-9  # on the loaded arm's plane
    tau = [analytic.inverse_dynamics(p, *s, payload=payload) for s in zip(motion.q, motion.qd, motion.qdd, strict=True)]
    peak = float(np.abs(np.sum(tau, axis=1)).max())  # n_z = -(tau1 + tau2 + tau3)
    assert motion.summary()["peak_base_moment"] == pytest.approx(peak, rel=1e-9)
    assert not motion.reaction.reactionless and motion.reaction.peak_base_moment == pytest.approx(peak, rel=1e-9)


def test_from_file_reads_the_payload_motors_and_friction(tmp_path):
    """Arm.from_file builds the arm of a file's tables; a file without them is the paper's arm."""
    path = tmp_path / "real.toml"
    payload, friction = Payload(0.5, 1e-3, (0.01, 0.02)), Friction(0.02, [0.001] * 9)
    save_params(TABLE_I, path, payload=payload, motors=GEARED, friction=friction)
    arm = Arm.from_file(path)
    assert (arm.params, arm.payload, arm.motors, arm.friction) == (TABLE_I, payload, GEARED, friction)
    assert arm.robot.mass == pytest.approx(sum(TABLE_I.m) + 0.5)
    save_params(TABLE_I, path)
    assert (Arm.from_file(path).payload, Arm.from_file(path).motors, Arm.from_file(path).friction) == (None,) * 3


def test_an_arm_pickles_without_its_robot_and_rebuilds_it():
    """An arm with its robot built pickles (for worker processes); the copy rebuilds an equal robot, keeps its plane."""
    import pickle

    arm = Arm.exact().with_payload(Payload(0.5, 1e-3, (0.01, 0.0))).with_motors(GEARED)
    q, qd, qdd = np.array([0.4, 1.9, 3.3]), np.array([0.5, -1.0, 2.0]), np.array([1.0, 2.0, -3.0])
    wrench = arm.robot.base_wrench(q, qd, qdd)
    copy = pickle.loads(pickle.dumps(arm))
    assert copy.payload == arm.payload and copy.motors == arm.motors
    np.testing.assert_array_equal(copy.lam, arm.lam)
    np.testing.assert_allclose(copy.robot.base_wrench(q, qd, qdd), wrench, rtol=0, atol=1e-15)
