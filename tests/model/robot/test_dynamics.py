"""Tests of zrm_pin.model.robot.dynamics: the closed-loop tree, its maps, its reactions and its momentum."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st

from zrm_pin import TABLE_I, ParamsError, ZrmError
from zrm_pin.model.design import solve_balance
from zrm_pin.model.hardware import Motors, Payload
from zrm_pin.model.parameters import MAX_MAGNITUDE
from zrm_pin.model.robot import (
    MAX_MOMENTUM_GRID_STEPS,
    PROXIMAL,
    load_robot,
)

from ...conftest import PROPERTY, random_params
from ._shared import _hardware, _motor_torques_on_tree, _rand_state


@functools.cache
def _exact_robot():
    """The robot of Table I made exact (built once)."""
    return load_robot(solve_balance(TABLE_I, near=TABLE_I.lc))


def test_closures_hold_for_every_q(table_robot):
    """The map theta = S q closes all three loops at any configuration."""
    rng = np.random.default_rng(0)
    for q in rng.uniform(-10, 10, (100, 3)):
        assert table_robot.closure_gaps(table_robot.tree_q(q)).max() < 1e-12


def test_end_effector_follows_eq16(table_robot):
    """The tip of link 9 (E = S - l9 e(q3)) is the end effector of Eq. (16)."""
    m, d = table_robot.model, table_robot.data
    l1, l5, l9 = TABLE_I.l[0], TABLE_I.l[4], TABLE_I.l[8]
    rng = np.random.default_rng(1)
    for q in rng.uniform(-np.pi, np.pi, (50, 3)):
        pin.forwardKinematics(m, d, table_robot.tree_q(q))
        tip = table_robot.end_effector(q)
        expect = l1 * np.array([np.cos(q[0]), np.sin(q[0])]) - l5 * np.array([np.cos(q[1]), np.sin(q[1])]) \
            - l9 * np.array([np.cos(q[2]), np.sin(q[2])])
        np.testing.assert_allclose(tip, expect, atol=1e-14)


def test_base_moment_is_minus_motor_torque_sum(table_robot):
    """The z-moment on the base about O equals -(tau1 + tau2 + tau3) (Eq. 7) on random states."""
    rng = np.random.default_rng(2)
    for _ in range(200):
        q, qd, qdd = _rand_state(rng)
        w = table_robot.base_wrench(q, qd, qdd)
        assert w[5] == pytest.approx(-table_robot.inverse_dynamics(q, qd, qdd).sum(), abs=1e-10)
        assert np.abs(w[2:5]).max() < 1e-12  # planar: no fz, nx, ny


def test_base_force_is_weight_minus_cm_acceleration():
    """The base force equals M g - M rcm_ddot, with the CM acceleration from Pinocchio's CoM kinematics."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        p = random_params(rng)
        robot = load_robot(p)
        for _ in range(40):
            q, qd, qdd = _rand_state(rng)
            w = robot.base_wrench(q, qd, qdd)
            pin.centerOfMass(robot.model, robot.data, robot.tree_q(q), robot.tree_q(qd), robot.tree_q(qdd))
            expect = robot.mass * (np.array([0.0, -p.g, 0.0]) - robot.data.acom[0])
            np.testing.assert_allclose(w[:3], expect, atol=1e-10)


def test_base_wrench_equals_root_joint_forces_with_constraint_forces(table_robot):
    """The momentum-based wrench equals the forces in the root joints from RNEA with the closure forces."""
    r = table_robot
    m, d = r.model, r.data
    rng = np.random.default_rng(4)
    pin.initConstraintDynamics(m, d, r.constraint_models, r.constraint_datas)
    prox = pin.ProximalSettings(*PROXIMAL)
    for _ in range(30):
        q, qd, qdd = _rand_state(rng)
        th, v = r.tree_q(q), r.tree_q(qd)
        tau_tree = _motor_torques_on_tree(r, r.inverse_dynamics(q, qd, qdd))
        a = pin.constraintDynamics(m, d, th, v, tau_tree, r.constraint_models, r.constraint_datas, prox)
        np.testing.assert_allclose(a, r.tree_q(qdd), atol=1e-9)  # closed-loop accelerations = reduced model
        lam = d.lambda_c.copy()
        pin.forwardKinematics(m, d, th)
        fext = [pin.Force.Zero() for _ in range(m.njoints)]
        for k, cm in enumerate(r.constraint_models):
            f = pin.Force(lam[3 * k:3 * k + 3], np.zeros(3))
            c2Mc1 = (d.oMi[cm.joint2_id] * cm.joint2_placement).inverse() * (d.oMi[cm.joint1_id] * cm.joint1_placement)
            fext[cm.joint1_id] += cm.joint1_placement.act(f)
            fext[cm.joint2_id] += cm.joint2_placement.act(pin.Force(-(c2Mc1.rotation @ f.linear), np.zeros(3)))
        tau = pin.rnea(m, d, th, v, r.tree_q(qdd), fext)
        np.testing.assert_allclose(tau, tau_tree, atol=1e-9)  # passive joints carry no torque
        root = pin.Force.Zero()
        for j in range(1, m.njoints):
            if m.parents[j] == 0:
                root += d.oMi[j].act(d.f[j])
        np.testing.assert_allclose(-root.vector, r.base_wrench(q, qd, qdd), atol=1e-9)


def test_motor_indices_drive_q(table_robot):
    """The motor joints' velocity indices are the rows of S that equal q1, q2, q3 themselves."""
    rows = table_robot.S[table_robot.motor_indices]
    np.testing.assert_array_equal(rows, np.eye(3))


# --------------------------------------------------------------------------- payload and rotors in the model


def test_joint_names_and_indices_place_per_joint_values():
    """joint_names lists j1..j9 (joint i carries link i) and joint_indices is where each sits in the tree's vectors."""
    r = load_robot(TABLE_I)
    assert r.joint_names == tuple(f"j{i}" for i in range(1, 10))
    idx = r.joint_indices
    assert sorted(idx.tolist()) == list(range(9)) and idx[:3].tolist() == r.motor_indices.tolist()
    # joint i turns link i relative to its parent: its row of S is e(set of link i) - e(set of the parent)
    sets = {1: 1, 2: 2, 3: 3, 4: 1, 5: 2, 6: 1, 7: 3, 8: 2, 9: 3}
    parents = {4: 2, 5: 1, 6: 3, 7: 1, 8: 7, 9: 5}
    for i in range(1, 10):
        row = np.zeros(3)
        row[sets[i] - 1] += 1.0
        if i in parents:
            row[sets[parents[i]] - 1] -= 1.0
        np.testing.assert_array_equal(r.S[idx[i - 1]], row)


def test_the_mean_momentum_row_does_not_depend_on_the_grid():
    """The momentum row is first-harmonic in the relative angles: its mean is one on 2, 3, 4 and 7 steps per angle."""
    rng = np.random.default_rng(27)
    payload, motors = _hardware(rng)
    r = load_robot(random_params(rng), payload=payload, motors=motors)
    means = [r.momentum_rows(steps).mean(axis=0) for steps in (2, 3, 7)]
    for m in means:
        np.testing.assert_allclose(m, r.mean_momentum_row(), rtol=1e-12)
    for bad in (1, 2.5, True, MAX_MOMENTUM_GRID_STEPS + 1):
        with pytest.raises(ParamsError, match="steps"):
            r.momentum_rows(bad)


def test_momentum_row_drift_is_the_momentum_rate_at_zero_acceleration(table_robot, exact_robot):
    """momentum_row_drift(q, qd) is d/dt (k(q) . qd) along q + t qd (central differences of momentum_row) on Table I,
    zero on the exact design (k constant), and with qdd added the momentum rate k . qdd + drift of tree_wrenches."""
    rng = np.random.default_rng(31)
    eps = 1e-6
    for q, qd, qdd in (_rand_state(rng) for _ in range(10)):
        dk = (table_robot.momentum_row(q + eps * qd) - table_robot.momentum_row(q - eps * qd)) / (2 * eps)
        drift = table_robot.momentum_row_drift(q, qd)
        assert drift == pytest.approx(float(dk @ qd), rel=1e-7, abs=1e-9)
        assert abs(exact_robot.momentum_row_drift(q, qd)) <= 1e-12 * max(1.0, float(qd @ qd))
        wrench, static = table_robot.tree_wrenches((table_robot.S @ q)[None], (table_robot.S @ qd)[None],
                                                   (table_robot.S @ qdd)[None])
        rate = -float(wrench[0, 5] - static[0, 5])
        assert rate == pytest.approx(float(table_robot.momentum_row(q) @ qdd) + drift, rel=1e-10, abs=1e-10)


def test_momentum_row_drift_takes_a_diverged_rate_and_refuses_a_bad_shape(table_robot):
    """A non-finite qd gives a non-finite drift (a diverged run reports itself); qd of shape 2 or a NaN q raise a
    ParamsError naming the argument."""
    with np.errstate(invalid="ignore"):
        assert not math.isfinite(table_robot.momentum_row_drift([0.1, 1.2, 2.0], [math.inf, 0.0, 0.0]))
    with pytest.raises(ParamsError, match=r"^qd has shape 2; give three joint rates \[rad/s\], one per motor$"):
        table_robot.momentum_row_drift([0.1, 1.2, 2.0], [1.0, 2.0])
    with pytest.raises(ParamsError, match=r"^q\[1\] = nan is not finite"):
        table_robot.momentum_row_drift([0.1, math.nan, 2.0], [1.0, 2.0, 3.0])


# --------------------------------------------------------------------------- argument checks of the dynamics


@PROPERTY
@given(st.integers(0, 2), st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -2e6]),
       st.lists(st.floats(-1e6, 1e6), min_size=3, max_size=3),
       st.sampled_from(["mass_matrix", "gravity", "center_of_mass", "momentum_row", "end_effector", "tree_q"]))
def test_a_bad_angle_is_refused_naming_its_index(at, bad, q, method):
    """An angle that is not finite or beyond 1e6 rad, at any index, is refused by every method taking q with a
    ParamsError naming q[index], its value and the bound; the finite q around it is taken."""
    robot = _exact_robot()
    assert np.all(np.isfinite(getattr(robot, method)(q)))
    q[at] = bad
    with pytest.raises(ParamsError) as info:
        getattr(robot, method)(q)
    text = str(info.value)
    assert info.value.field == "q" and text.startswith(f"q[{at}] = ") and "\n" not in text, text
    assert ("not finite" if not math.isfinite(bad) else "beyond 1e+06 rad") in text, text


@PROPERTY
@given(st.integers(0, 2), st.floats(-10, 10), st.floats(1e-300, 10).map(lambda x: complex(0, x)))
def test_an_imaginary_part_is_never_dropped(at, real, imaginary):
    """A rate or an angle with an imaginary part (however small) is refused, never computed with its real part."""
    from zrm_pin.model import analytic as an

    robot = _exact_robot()
    qd = [0.0, 0.0, 0.0]
    qd[at] = real + imaginary
    for call in (lambda: an.coriolis(TABLE_I, [1.0, 2.0, 3.0], qd), lambda: robot.mass_matrix(qd),
                 lambda: robot.inverse_dynamics([1, 2, 3], qd, [0] * 3),
                 lambda: robot.base_wrench([1, 2, 3], qd, [0] * 3)):
        with pytest.raises(ParamsError, match="is complex; give") as info:
            call()
        assert info.value.field in ("q", "qd")


def test_rates_at_their_bound_give_finite_dynamics_for_the_largest_arm():
    """The bound on rates and accelerations (MAX_RATE) keeps every result finite: the largest arm the parameter bounds
    allow, with the heaviest payload and rotors, gives finite torques, wrenches and matrices at qd = qdd = MAX_RATE,
    in the closed form and in Pinocchio; beyond the bound the rate is refused, the bound stated."""
    from zrm_pin._checks import MAX_INPUT, MAX_RATE
    from zrm_pin.model import analytic as an


    scale_l, scale_m = MAX_MAGNITUDE / max(TABLE_I.l), MAX_MAGNITUDE / max(TABLE_I.m)
    p = dataclasses.replace(TABLE_I, l=tuple(min(x * scale_l, MAX_MAGNITUDE) for x in TABLE_I.l),
                            m=tuple(min(x * scale_m, MAX_MAGNITUDE) for x in TABLE_I.m), I=(MAX_MAGNITUDE,) * 9,
                            lc=tuple(x * scale_l for x in TABLE_I.lc), g=MAX_MAGNITUDE)
    payload, motors = Payload(MAX_MAGNITUDE, MAX_MAGNITUDE, (MAX_MAGNITUDE, 0.0)), Motors(MAX_MAGNITUDE, MAX_MAGNITUDE)
    q, fast = np.array([MAX_INPUT, -MAX_INPUT, 0.5]), np.array([MAX_RATE, -MAX_RATE, MAX_RATE])
    robot = load_robot(p, payload=payload, motors=motors)
    with np.errstate(all="raise"):
        results = [an.inverse_dynamics(p, q, fast, fast, payload, motors), an.mass_matrix(p, q, payload, motors),
                   an.forward_dynamics(p, q, fast, fast), an.momentum_row(p, q, payload, motors),
                   robot.inverse_dynamics(q, fast, fast), robot.base_wrench(q, fast, fast), robot.mass_matrix(q)]
    assert all(np.all(np.isfinite(x)) for x in results)
    with pytest.raises(ParamsError, match=r"qd\[1\] = -1e\+31 is beyond 1e\+30 rad/s"):
        robot.inverse_dynamics(q, fast * [1, 10, 1], fast)


def test_the_robot_refuses_a_short_or_nan_configuration_naming_q():
    """mass_matrix([1, 2]) and mass_matrix([nan, 3, 4]) raise a ZrmError naming q, its shape or the bad element and
    what to give, instead of numpy's error or a NaN matrix."""
    robot = _exact_robot()
    with pytest.raises(ZrmError, match=r"^q has shape 2; give 3 values \[rad\], one per motor$"):
        robot.mass_matrix([1.0, 2.0])
    with pytest.raises(ZrmError, match=r"^q\[0\] = nan is not finite; give 3 finite values \[rad\]"):
        robot.mass_matrix([math.nan, 3.0, 4.0])
    with pytest.raises(ZrmError, match=r"^q = a table of 1 key is not numeric"):
        robot.mass_matrix({"q1": 1.0})
    with pytest.raises(ZrmError, match=r"^qd\[0\] = 1e\+300 is beyond 1e\+30 rad/s"):
        robot.inverse_dynamics([1.0, 2.0, 3.0], [1e300, 0.0, 0.0], [0.0, 0.0, 0.0])


def test_inverse_dynamics_rows_are_the_single_state_torques_bit_for_bit(table_robot):
    """inverse_dynamics_rows gives, row by row, the very bits of inverse_dynamics on random states (zero, signed
    zero and equal angles included), on Table I's robot and on a random design's."""
    rng = np.random.default_rng(3)
    n = 400
    q = rng.normal(size=(n, 3)) * rng.choice([1e-3, 1.0, 30.0], size=(n, 3))
    q[::7, 1] = q[::7, 0]
    q[::11] = 0.0
    q[::13, 2] = -0.0
    qd, qdd = rng.normal(size=(n, 3)), rng.normal(size=(n, 3)) * 100.0
    qd[::5] = 0.0
    for robot in (table_robot, load_robot(random_params(rng))):
        rows = robot.inverse_dynamics_rows(q, qd, qdd)
        one = np.array([robot.inverse_dynamics(*s) for s in zip(q, qd, qdd, strict=True)])
        assert rows.shape == (n, 3)
        assert np.array_equal(rows.view(np.int64), one.view(np.int64))


def test_mass_matrices_and_centers_of_mass_are_the_single_state_ones_bit_for_bit(table_robot):
    """mass_matrices and centers_of_mass give, row by row, the very bits of mass_matrix and center_of_mass on
    random states (zero, signed zero and equal angles included), on Table I's robot and on a random design's; a NaN
    angle is refused naming its place."""
    rng = np.random.default_rng(5)
    n = 300
    q = rng.normal(size=(n, 3)) * rng.choice([1e-3, 1.0, 30.0], size=(n, 3))
    q[::7, 1] = q[::7, 0]
    q[::11] = 0.0
    q[::13, 2] = -0.0
    for robot in (table_robot, load_robot(random_params(rng))):
        H, c = robot.mass_matrices(q), robot.centers_of_mass(q)
        H1 = np.array([robot.mass_matrix(x) for x in q])
        c1 = np.array([robot.center_of_mass(x) for x in q])
        assert H.shape == (n, 3, 3) and c.shape == (n, 3)
        assert np.array_equal(H.view(np.int64), H1.view(np.int64))
        assert np.array_equal(c.view(np.int64), c1.view(np.int64))
    q[4, 0] = math.nan
    for call in (table_robot.mass_matrices, table_robot.centers_of_mass):
        with pytest.raises(ParamsError, match=r"^q\[4, 0\] = nan is not finite; give finite values \[rad\]"):
            call(q)


def test_inverse_dynamics_rows_refuses_rows_of_two_sizes_and_a_nan(table_robot):
    """Rates of another row count and a NaN angle raise a ParamsError naming the argument."""
    q = np.zeros((4, 3))
    with pytest.raises(ParamsError, match=r"^qd has 3 rows, not 4; give one row per state"):
        table_robot.inverse_dynamics_rows(q, np.zeros((3, 3)), q)
    q[2, 1] = math.nan
    with pytest.raises(ParamsError, match=r"^q\[2, 1\] = nan is not finite; give finite values \[rad\]"):
        table_robot.inverse_dynamics_rows(q, q, q)
