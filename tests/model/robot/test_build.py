"""Tests of zrm_pin.model.robot.build: load_robot, its closures checked, its payload and rotors in the model."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from zrm_pin import TABLE_I, ParamsError, UrdfError, ZrmError
from zrm_pin.model import analytic
from zrm_pin.model.design import solve_balance
from zrm_pin.model.parameters import MAX_MAGNITUDE
from zrm_pin.model.robot import (
    CLOSURE_CHECK_QS,
    PROXIMAL,
    load_robot,
)
from zrm_pin.model.urdf import urdf_string

from ...conftest import random_params
from ._shared import _hardware, _motor_torques_on_tree, _rand_state


def test_packaged_urdf_is_table_i():
    """The packaged URDF gives the same dynamics as the parameter set Table I."""
    a, b = load_robot(), load_robot(TABLE_I)
    q = np.array([0.4, 1.9, 3.3])
    np.testing.assert_allclose(a.mass_matrix(q), b.mass_matrix(q), atol=1e-15)
    np.testing.assert_allclose(a.gravity(q), b.gravity(q), atol=1e-14)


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


def test_the_closure_check_configurations_decide_every_configuration():
    """Gaps sum_k R(q_k) v_k that vanish at the three check configurations vanish everywhere: the map is invertible."""
    E = np.exp(1j * np.array(CLOSURE_CHECK_QS))  # row c: e^{i q_k} at configuration c, v_k as complex numbers
    assert np.linalg.svd(E, compute_uv=False).min() > 1.0  # |gaps| >= |offsets|: no offsets hide from all three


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


def test_load_robot_refuses_hardware_of_the_wrong_kind():
    """A payload or motors that are not Payload / Motors are one-line errors."""
    with pytest.raises(ParamsError, match="not a Payload"):
        load_robot(TABLE_I, payload=0.5)  # type: ignore[arg-type]
    with pytest.raises(ParamsError, match="not a Motors"):
        load_robot(TABLE_I, motors=(1e-4, 50))  # type: ignore[arg-type]
