"""Tests of zrm_pin.mjcf: the MuJoCo export loads as the arm (tree, closures, motors, rotors, gravity)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from zrm_pin import TABLE_I, Arm, PlanningError
from zrm_pin.cli import main
from zrm_pin.limits import angles_from_relative
from zrm_pin.mjcf import HOME_Q, JOINTS, load_mujoco, mjcf_string, qpos_map, write_mjcf
from zrm_pin.model.hardware import Friction, Motors, Payload

from .conftest import random_params

MOTORS = Motors(rotor_inertia=(2e-5, 3e-5, 1e-5), gear_ratio=(50.0, 30.0, 80.0))


def _id(model, kind, name):
    return mujoco.mj_name2id(model, kind, name)


def _at(model, arm, q, qd=(0.0, 0.0, 0.0)):
    """Return MuJoCo data at the configuration ``q`` (and rates ``qd``) of the arm, forward dynamics computed."""
    data = mujoco.MjData(model)
    P = qpos_map(arm)
    data.qpos[:], data.qvel[:] = P @ np.asarray(q), P @ np.asarray(qd)
    mujoco.mj_forward(model, data)
    return data


def _random_qs(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, 3))


def test_the_export_loads_with_the_arms_joints_motors_closures_and_gravity():
    """MuJoCo loads the text unedited: nine hinges about z in JOINTS order, three motors, three connects, g along -y."""
    arm = Arm.exact()
    model = mujoco.MjModel.from_xml_string(mjcf_string(arm))
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(model.njnt)]
    assert names == list(JOINTS)
    assert np.all(model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE) and np.allclose(model.jnt_axis, [0, 0, 1])
    assert model.nu == 3
    driven = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(model.actuator_trnid[i, 0])) for i in range(3)]
    assert driven == ["j1", "j2", "j3"]
    assert np.allclose(model.actuator_gear[:, 0], 1.0) and not model.actuator_ctrllimited.any()
    assert list(model.eq_type) == [mujoco.mjtEq.mjEQ_CONNECT] * 3
    np.testing.assert_array_equal(model.opt.gravity, [0.0, -arm.gravity, 0.0])
    assert np.array_equal(load_mujoco(arm.without_gravity()).opt.gravity, [0.0, 0.0, 0.0])


def test_the_closure_points_meet_and_the_tip_is_the_robots_at_every_configuration():
    """At qpos = P q the three closure sites coincide and the end-effector site is zrm_pin's tip."""
    arm = Arm.exact()
    model = load_mujoco(arm)
    sites = [(f"{n}_{a}", f"{n}_{b}") for n, a, b in (("R", "link4", "link5"), ("U", "link6", "link7"),
                                                      ("W", "link8", "link9"))]
    tip = _id(model, mujoco.mjtObj.mjOBJ_SITE, "end_effector")
    for q in _random_qs(50):
        data = _at(model, arm, q)
        for a, b in sites:
            ia, ib = (_id(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in (a, b))
            assert np.linalg.norm(data.site_xpos[ia] - data.site_xpos[ib]) < 1e-14
        np.testing.assert_allclose(data.site_xpos[tip][:2], arm.robot.end_effector(q), atol=1e-14)


@pytest.mark.parametrize("seed", range(4))
def test_reduced_mass_matrix_and_gravity_equal_pinocchios_on_random_unbalanced_arms(seed):
    """P^T M P and P^T qfrc_bias at rest equal robot.mass_matrix and robot.gravity within 1e-9 (payload, rotors)."""
    rng = np.random.default_rng(seed)
    arm = Arm(random_params(rng), payload=Payload(float(rng.uniform(0.1, 2)), float(rng.uniform(0, 0.05)),
                                                   tuple(rng.uniform(-0.05, 0.05, 2))),
              motors=Motors(tuple(rng.uniform(1e-6, 1e-4, 3)), tuple(rng.uniform(1, 100, 3))))
    model = load_mujoco(arm)
    P = qpos_map(arm)
    full = np.zeros((model.nv, model.nv))
    for q in _random_qs(10, seed):
        data = _at(model, arm, q)
        mujoco.mj_fullM(model, data, full)
        np.testing.assert_allclose(P.T @ full @ P, arm.robot.mass_matrix(q), rtol=0, atol=1e-9)
        g = arm.robot.gravity(q)
        assert np.abs(g).max() > 1e-3  # an unbalanced arm: the comparison is not of two zeros
        np.testing.assert_allclose(P.T @ data.qfrc_bias, g, rtol=0, atol=1e-9)


def test_geared_rotors_add_reflected_inertia_and_their_momentum():
    """Rotor bodies coupled at N add J N^2 to MuJoCo's reduced h_ii and J N to its angular momentum about O."""
    ideal, geared = Arm.exact(), Arm.exact().with_motors(MOTORS)
    J, N = np.array(MOTORS.rotor_inertia), np.array(MOTORS.gear_ratio)
    models = {arm: load_mujoco(arm) for arm in (ideal, geared)}
    for q in _random_qs(5):
        H, L = {}, {}
        for arm, model in models.items():
            P = qpos_map(arm)
            full = np.zeros((model.nv, model.nv))
            mujoco.mj_fullM(model, _at(model, arm, q), full)
            H[arm] = P.T @ full @ P
            rows = []
            base = _id(model, mujoco.mjtObj.mjOBJ_BODY, "base_link")
            for i in range(3):
                data = _at(model, arm, q, np.eye(3)[i])
                mujoco.mj_subtreeVel(model, data)
                c, v = data.subtree_com[base], data.subtree_linvel[base]
                rows.append(data.subtree_angmom[base][2] + model.body_subtreemass[base] * (c[0] * v[1] - c[1] * v[0]))
            L[arm] = np.array(rows)
        np.testing.assert_allclose(np.diag(H[geared] - H[ideal]), J * N**2, rtol=1e-12)
        np.testing.assert_allclose(L[geared] - L[ideal], J * N, rtol=1e-9)
        np.testing.assert_allclose(L[geared], geared.robot.momentum_row(q), atol=1e-12)


def test_a_rotor_turns_n_times_its_joint():
    """Driven from rest, each rotor joint of the export turns N times its motor joint (the gear coupling holds)."""
    arm = Arm.exact().with_motors(MOTORS)
    model = load_mujoco(arm)
    data = _at(model, arm, HOME_Q)
    start = data.qpos.copy()
    data.ctrl[:] = [0.2, -0.1, 0.05]
    for _ in range(300):
        mujoco.mj_step(model, data)
    turned = data.qpos - start
    motor = [JOINTS.index(j) for j in ("j1", "j2", "j3")]
    assert np.abs(turned[motor]).min() > 1e-3
    np.testing.assert_allclose(turned[9:], np.array(MOTORS.gear_ratio) * turned[motor], rtol=1e-6)


def test_zrm_pins_gravity_torque_holds_an_unbalanced_arm_in_mujoco():
    """Table I with a payload stays put under robot.gravity(q) and falls under no torque: the gravity is the arm's."""
    arm = Arm.table_i().with_payload(Payload(0.5, 0.01, (0.02, 0.0)))
    model = load_mujoco(arm)
    q = np.array(HOME_Q)
    motor = [JOINTS.index(j) for j in ("j1", "j2", "j3")]
    moved = {}
    for name, tau in (("held", arm.robot.gravity(q)), ("free", np.zeros(3))):
        data = _at(model, arm, q)
        data.ctrl[:] = tau
        for _ in range(200):
            mujoco.mj_step(model, data)
        moved[name] = float(np.abs(data.qpos[motor] - q).max())
    assert moved["held"] < 1e-6 < 1e-3 < moved["free"], moved


def test_the_home_keyframe_is_admissible_and_closed():
    """The keyframe ``home`` is HOME_Q: inside the default limits, its closures closed in MuJoCo."""
    arm = Arm.exact().with_motors(MOTORS)
    assert arm.limits.admits(np.array(HOME_Q))
    model = load_mujoco(arm)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    np.testing.assert_allclose(data.qpos, qpos_map(arm) @ np.array(HOME_Q), atol=0)
    mujoco.mj_forward(model, data)
    assert np.abs(data.efc_pos).max() < 1e-12


def test_friction_becomes_damping_and_frictionloss():
    """An arm's viscous and Coulomb friction at j1..j9 are the joints' damping and frictionloss."""
    coulomb, viscous = tuple(np.linspace(0.01, 0.09, 9)), tuple(np.linspace(0.1, 0.9, 9))
    arm = Arm.exact().with_friction(Friction(coulomb, viscous))
    model = load_mujoco(arm)
    for i in range(9):
        dof = model.jnt_dofadr[_id(model, mujoco.mjtObj.mjOBJ_JOINT, f"j{i + 1}")]
        assert model.dof_damping[dof] == pytest.approx(viscous[i])
        assert model.dof_frictionloss[dof] == pytest.approx(coulomb[i])
    assert not load_mujoco(Arm.exact()).dof_damping.any()


def test_a_payload_is_a_body_at_the_tip_plus_its_offset():
    """The payload body carries its mass at the end effector plus the offset, in link 9's frame."""
    arm = Arm.exact().with_payload(Payload(0.7, 0.02, (0.03, -0.01)))
    model = load_mujoco(arm)
    body = _id(model, mujoco.mjtObj.mjOBJ_BODY, "payload")
    assert model.body_mass[body] == 0.7 and model.body_inertia[body][2] == pytest.approx(0.02)
    q = angles_from_relative(0.4, 1.9, 2.0)
    data = _at(model, arm, q)
    tip = data.site_xpos[_id(model, mujoco.mjtObj.mjOBJ_SITE, "end_effector")]
    R = data.xmat[_id(model, mujoco.mjtObj.mjOBJ_BODY, "link9")].reshape(3, 3)
    np.testing.assert_allclose(data.xipos[body], tip + R @ [0.03, -0.01, 0.0], atol=1e-14)


def test_write_and_the_command_write_the_same_model(tmp_path):
    """write_mjcf and `zrm export --format mjcf --out F` write mjcf_string of the arm, which MuJoCo loads."""
    arm = Arm.exact()
    a, b = tmp_path / "a.xml", tmp_path / "b.xml"
    write_mjcf(arm, a)
    assert main(["export", "--format", "mjcf", "--out", str(b)]) == 0
    assert a.read_text() == b.read_text() == mjcf_string(arm)
    assert mujoco.MjModel.from_xml_path(str(b)).nq == 9
    c = tmp_path / "c.xml"
    assert main(["export", "--out", str(c), "--gravity", "off", "--rotor-inertia", "1e-5", "1e-5", "1e-5",
                 "--gear-ratio", "10", "20", "30"]) == 0
    assert c.read_text() == mjcf_string(arm.without_gravity().with_motors(Motors((1e-5,) * 3, (10.0, 20.0, 30.0))))


@pytest.mark.parametrize(("argv", "words"), [
    (["export", "--format", "sdf", "--out", "{o}/x.xml"], "invalid choice: 'sdf'"),
    (["export", "--out", "{o}/missing/x.xml"], "does not exist"),
    (["export", "--out", "{o}"], "is a directory"),
    (["export"], "needs --out"),
])
def test_bad_export_requests_are_one_line_errors(tmp_path, capsys, argv, words):
    """An unknown format, an output that cannot be written or none: one line on stderr, status 2, nothing written."""
    argv = [a.replace("{o}", str(tmp_path)) for a in argv]
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's errors
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("zrm: error:") and words in err, err
    assert list(tmp_path.iterdir()) == []


def test_the_export_takes_only_an_arm():
    """Anything but an Arm is refused with one line saying what to give."""
    with pytest.raises(PlanningError, match="takes an Arm"):
        mjcf_string(TABLE_I)  # type: ignore[arg-type]


def test_the_urdf_export_carries_the_gears_and_refuses_what_it_cannot_hold(tmp_path, capsys):
    """`zrm export --format urdf` writes urdf_string with the motors; a payload (which it cannot hold) is refused."""
    from zrm_pin.model.urdf import urdf_string

    out = tmp_path / "arm.urdf"
    assert main(["export", "--format", "urdf", "--out", str(out), "--rotor-inertia", "1e-5", "1e-5", "1e-5",
                 "--gear-ratio", "10", "20", "30"]) == 0
    assert out.read_text() == urdf_string(Arm.exact().params, motors=Motors((1e-5,) * 3, (10.0, 20.0, 30.0)))
    capsys.readouterr()
    assert main(["export", "--format", "urdf", "--out", str(tmp_path / "p.urdf"), "--payload", "0.5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not the payload" in err and "--format mjcf" in err
    assert not (tmp_path / "p.urdf").exists()
