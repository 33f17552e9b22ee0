"""Tests of zrm_pin.dynamics: the closed-loop tree, its reactions and the balance check."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st

from zrm_pin import TABLE_I, ParamsError, UrdfError, ZrmError
from zrm_pin.model import analytic
from zrm_pin.model.design import solve_balance
from zrm_pin.model.hardware import Motors, Payload
from zrm_pin.model.parameters import MAX_MAGNITUDE
from zrm_pin.model.robot import (
    CLOSURE_CHECK_QS,
    MAX_BALANCE_CONFIGURATIONS,
    MAX_MOMENTUM_GRID_STEPS,
    PROXIMAL,
    check_balance,
    load_robot,
)
from zrm_pin.model.urdf import urdf_string

from ..conftest import PROPERTY, random_params


@functools.cache
def _exact_robot():
    """The robot of Table I made exact (built once)."""
    return load_robot(solve_balance(TABLE_I, near=TABLE_I.lc))


def _rand_state(rng):
    return rng.uniform(-np.pi, np.pi, 3), rng.uniform(-4, 4, 3), rng.uniform(-15, 15, 3)


def _motor_torques_on_tree(robot, tau_m):
    tau = np.zeros(robot.model.nv)
    for k in range(3):
        tau[robot.model.idx_vs[robot.model.getJointId(f"j{k + 1}")]] = tau_m[k]
    return tau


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


def test_packaged_urdf_is_table_i():
    """The packaged URDF gives the same dynamics as the parameter set Table I."""
    a, b = load_robot(), load_robot(TABLE_I)
    q = np.array([0.4, 1.9, 3.3])
    np.testing.assert_allclose(a.mass_matrix(q), b.mass_matrix(q), atol=1e-15)
    np.testing.assert_allclose(a.gravity(q), b.gravity(q), atol=1e-14)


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


@pytest.mark.parametrize(
    ("source", "gravity", "pattern"),
    [(42, None, "neither a Params nor a path"), ("", None, "path is empty"), (None, "9.81", "gravity = '9.81'"),
     (TABLE_I, -1.0, "gravity = -1 is negative"), (TABLE_I, math.nan, "not finite"),
     (TABLE_I, 1e7, r"beyond 1e\+06 m/s\^2")],
)
def test_load_robot_refuses_what_is_neither_a_source_nor_a_gravity(source, gravity, pattern):
    """load_robot takes a Params, a path or nothing, and a gravity in the Params bounds; the rest is one line."""
    with pytest.raises(ZrmError, match=pattern):
        load_robot(source, gravity=gravity)


def test_motor_indices_drive_q(table_robot):
    """The motor joints' velocity indices are the rows of S that equal q1, q2, q3 themselves."""
    rows = table_robot.S[table_robot.motor_indices]
    np.testing.assert_array_equal(rows, np.eye(3))


def test_closure_tolerance_allows_rounding_at_the_mechanism_size(tmp_path):
    """A closure open by 5e-9 m is rounding on a 1e6 m arm but an error on Table I; 1e-6 m is refused on both."""
    big = dataclasses.replace(TABLE_I, l=(MAX_MAGNITUDE,) * 9)
    for p, small_ok in ((big, True), (TABLE_I, False)):
        text = urdf_string(p)
        closed = f'link2="link5" xyz2="{p.l[1]!r} 0.0 0.0"'
        assert text.count(closed) == 1
        for gap, ok in ((5e-9, small_ok), (1e-6, False)):
            path = tmp_path / "open.urdf"
            path.write_text(text.replace(closed, f'link2="link5" xyz2="{p.l[1]!r} {gap!r} 0.0"'))
            if ok:
                assert load_robot(path).closure_gaps(np.zeros(9)).max() == pytest.approx(gap, rel=0.1)
            else:
                with pytest.raises(UrdfError, match="closure 'R' .* is open by"):
                    load_robot(path)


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


def test_the_closure_check_configurations_decide_every_configuration():
    """Gaps sum_k R(q_k) v_k that vanish at the three check configurations vanish everywhere: the map is invertible."""
    E = np.exp(1j * np.array(CLOSURE_CHECK_QS))  # row c: e^{i q_k} at configuration c, v_k as complex numbers
    assert np.linalg.svd(E, compute_uv=False).min() > 1.0  # |gaps| >= |offsets|: no offsets hide from all three


# --------------------------------------------------------------------------- payload and rotors in the model

def _hardware(rng):
    """Return a random payload (mass, inertia, offset) and random rotors and gears (N from 0.5 to 100)."""
    payload = Payload(float(rng.uniform(0.05, 2.0)), float(rng.uniform(0.0, 0.01)), tuple(rng.uniform(-0.1, 0.1, 2)))
    motors = Motors(tuple(rng.uniform(1e-6, 5e-4, 3)), tuple(rng.uniform(0.5, 100.0, 3)))
    return payload, motors


def _literal_rotor_model(robot, motors):
    """Return the robot's model plus one rotor body per motor on the base, on a mimic joint of the motor (ratio N).

    This is the rotor as it is: a disc of inertia J on the base axis turning at N qd relative to the base.
    Pinocchio's CRBA, RNEA and centroidal algorithms take mimic joints (its constraint dynamics does not).
    """
    model = pin.Model(robot.model)
    pairs = []
    for k, joint in enumerate(robot.mechanism.motors):
        J = motors.rotor_inertia[k]
        jid = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), f"rotor{k + 1}")
        model.appendBodyToJoint(jid, pin.Inertia(0.0, np.zeros(3), np.diag([J / 2, J / 2, J])), pin.SE3.Identity())
        pairs.append((model.getJointId(joint), jid, motors.gear_ratio[k]))
    for primary, rotor, N in pairs:
        model = pin.transformJointIntoMimic(model, primary, rotor, N, 0.0)
    assert (model.nq, model.nv) == (robot.model.nq, robot.model.nv)
    return model


def test_rotors_equal_the_literal_mimic_rotor_model():
    """With rotors, CRBA, RNEA, the momentum about O and the base wrench equal a model with mimic rotor bodies."""
    rng = np.random.default_rng(21)
    for p in (solve_balance(TABLE_I, near=TABLE_I.lc), random_params(rng)):
        payload, motors = _hardware(rng)
        robot = load_robot(p, payload=payload, motors=motors)
        assert (robot.model.nq, robot.model.nv, robot.model.njoints) == (9, 9, 10)  # the tree is unchanged
        literal = _literal_rotor_model(load_robot(p, payload=payload), motors)
        data, S = literal.createData(), robot.S
        for _ in range(40):
            q, qd, qdd = _rand_state(rng)
            th, v, a = S @ q, S @ qd, S @ qdd
            M = pin.crba(literal, data, th)
            M = np.triu(M) + np.triu(M, 1).T
            np.testing.assert_allclose(robot.mass_matrix(q), S.T @ M @ S, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd), S.T @ pin.rnea(literal, data, th, v, a),
                                       rtol=1e-12, atol=1e-10)
            h = pin.computeCentroidalMomentum(literal, data, th, v)
            h_o = h.angular + np.cross(data.com[0], h.linear)
            assert robot.momentum_row(q) @ qd == pytest.approx(h_o[2], rel=1e-12, abs=1e-12)
            rate = pin.computeCentroidalMomentumTimeVariation(literal, data, th, v, a)
            wrench, _ = robot.wrenches_from_momentum([rate.linear], [rate.angular], [data.com[0]])
            np.testing.assert_allclose(robot.base_wrench(q, qd, qdd), wrench[0], rtol=1e-12, atol=1e-10)


def test_rotor_momentum_and_inertia_scale_apart():
    """The base moment is -sum(tau) + sum J N (N - 1) qdd: rotors add J N^2 to the torques, J N to the momentum."""
    rng = np.random.default_rng(22)
    p = random_params(rng)
    _, motors = _hardware(rng)
    robot = load_robot(p, motors=motors)
    JN1 = np.array(motors.rotor_inertia) * np.array(motors.gear_ratio) * (np.array(motors.gear_ratio) - 1.0)
    for _ in range(100):
        q, qd, qdd = _rand_state(rng)
        nz = robot.base_wrench(q, qd, qdd)[5]
        assert nz == pytest.approx(-robot.inverse_dynamics(q, qd, qdd).sum() + JN1 @ qdd, abs=1e-10)


def test_payload_and_rotors_equal_appendix_a_written_out_by_hand():
    """H, RNEA, gravity, the momentum row and the CM with a payload and rotors equal Appendix A plus terms by hand."""
    rng = np.random.default_rng(23)
    for _ in range(6):
        p = random_params(rng)
        payload, motors = _hardware(rng)
        robot = load_robot(p, payload=payload, motors=motors)
        assert robot.mass == pytest.approx(sum(p.m) + payload.mass, rel=1e-14)
        for _ in range(40):
            q, qd, qdd = _rand_state(rng)
            np.testing.assert_allclose(robot.mass_matrix(q), analytic.mass_matrix(p, q, payload, motors), atol=1e-10)
            np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd),
                                       analytic.inverse_dynamics(p, q, qd, qdd, payload, motors), atol=1e-9)
            np.testing.assert_allclose(robot.gravity(q), analytic.inverse_dynamics(p, q, np.zeros(3), np.zeros(3),
                                                                                   payload, motors), atol=1e-10)
            np.testing.assert_allclose(robot.momentum_row(q), analytic.momentum_row(p, q, payload, motors), atol=1e-10)
            cm = (sum(p.m) * analytic.links_center_of_mass(p, q) + payload.mass * analytic.payload_point(p, payload, q))
            np.testing.assert_allclose(robot.center_of_mass(q)[:2], cm / robot.mass, atol=1e-12)


def test_payload_sits_at_the_end_effector_plus_its_offset_in_link_9():
    """The payload sits at E + R(q3) offset: the CM moves by m (E + R(q3) offset) / M, E from the robot's FK."""
    rng = np.random.default_rng(24)
    p = random_params(rng)
    payload, _ = _hardware(rng)
    bare, loaded = load_robot(p), load_robot(p, payload=payload)
    for q in rng.uniform(-np.pi, np.pi, (30, 3)):
        c3, s3 = math.cos(q[2]), math.sin(q[2])
        point = bare.end_effector(q) + np.array([[c3, -s3], [s3, c3]]) @ np.array(payload.offset)
        moved = loaded.mass * loaded.center_of_mass(q)[:2] - bare.mass * bare.center_of_mass(q)[:2]
        np.testing.assert_allclose(moved, payload.mass * point, atol=1e-12)
        np.testing.assert_allclose(loaded.end_effector(q), bare.end_effector(q), atol=1e-15)


def test_constraint_dynamics_carry_the_payload_and_the_rotors():
    """constraintDynamics on the loaded tree (what the simulation integrates) gives Appendix A's accelerations."""
    rng = np.random.default_rng(25)
    p = solve_balance(TABLE_I, near=TABLE_I.lc)
    payload, motors = _hardware(rng)
    r = load_robot(p, payload=payload, motors=motors)
    m, d = r.model, r.data
    pin.initConstraintDynamics(m, d, r.constraint_models, r.constraint_datas)
    prox = pin.ProximalSettings(*PROXIMAL)
    for _ in range(30):
        q, qd, _ = _rand_state(rng)
        tau = rng.uniform(-5, 5, 3)
        H = analytic.mass_matrix(p, q, payload, motors)
        qdd = np.linalg.solve(H, tau - analytic.inverse_dynamics(p, q, qd, np.zeros(3), payload, motors))
        a = pin.constraintDynamics(m, d, r.tree_q(q), r.tree_q(qd), _motor_torques_on_tree(r, tau),
                                   r.constraint_models, r.constraint_datas, prox)
        np.testing.assert_allclose(a, r.tree_q(qdd), rtol=1e-7, atol=1e-7)


def test_balance_check_sees_a_payload_but_not_rotors():
    """Rotors keep the exact design balanced (constant, diagonal H and one plane); a payload breaks all of it."""
    rng = np.random.default_rng(26)
    payload, motors = _hardware(rng)
    p = solve_balance(TABLE_I, near=TABLE_I.lc)
    c = check_balance(load_robot(p, motors=motors), n=200)
    assert max(c["max_off_diagonal"], c["max_gravity_torque"], c["max_cm_offset"], c["max_plane_variation"]) < 1e-12
    c = check_balance(load_robot(p, payload=payload), n=200)
    assert min(c["max_off_diagonal"], c["max_gravity_torque"], c["max_cm_offset"], c["max_plane_variation"]) > 1e-4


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


def test_load_robot_refuses_hardware_of_the_wrong_kind():
    """A payload or motors that are not Payload / Motors are one-line errors."""
    with pytest.raises(ParamsError, match="not a Payload"):
        load_robot(TABLE_I, payload=0.5)  # type: ignore[arg-type]
    with pytest.raises(ParamsError, match="not a Motors"):
        load_robot(TABLE_I, motors=(1e-4, 50))  # type: ignore[arg-type]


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
