"""Tests of zrm_pin.multibody.reaction: the wrench a joint motion puts on a held base, the pose of a free one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from zrm_pin.errors import ChoiceError, ParamsError, PlanningError, TimingError
from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.reaction import Reaction, joint_motion, reaction

from ._reaction_support import merged_fixed_links, mujoco_base_wrench, mujoco_final_pose, mujoco_model

ROOT = Path(__file__).resolve().parents[2]
PLANAR = ROOT / "urdf" / "zrm.urdf"

PANDA = [f"panda_joint{i}" for i in range(1, 8)]
UR5 = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]

#: Joint lines inside the arms' URDF limits [rad].
LINES = {
    "panda": (PANDA, "panda_link0", [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.5], [1.0, 0.3, -0.8, -1.2, 0.9, 2.5, -0.7]),
    "ur5": (UR5, "base_link", [0.0, -1.2, 1.0, -0.5, 0.4, 0.0], [1.3, -0.4, 2.0, 0.6, -0.8, 1.1]),
}


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max())


@pytest.mark.parametrize("arm", ["panda", "ur5"])
def test_floating_final_pose_agrees_with_mujoco(arm):
    """On the URDF's own base, the free base's final position and rotation vector after a joint line agree with
    MuJoCo's (its URDF parser, free joint, zero momentum from its mass matrix) to 1e-8 relative."""
    joints, _, q0, q1 = LINES[arm]
    path = robot_urdf(arm)
    m = mujoco_model(path, free=True, gravity=False)
    body = Multibody.from_urdf(path, joints=joints, base="floating", gravity=False)
    assert float(m.body_mass.sum()) == pytest.approx(body.mass + body.base_inertia.mass, rel=1e-12)
    pos, rot = mujoco_final_pose(m, joints, np.array(q0), np.array(q1))
    r = reaction(body, q0, q1, duration=1.0, samples=5)
    assert np.linalg.norm(rot) > 0.05 and np.linalg.norm(pos) > 1e-3  # the motion turns and moves the base
    assert _relative(r.base_rotation[-1], rot) <= 1e-8
    assert _relative(r.base_position[-1], pos) <= 1e-8
    s = r.summary()
    assert s["base_attitude_final"] == pytest.approx(np.linalg.norm(rot), rel=1e-8)
    assert s["base_rotation_final"] == pytest.approx(rot.tolist(), rel=1e-8, abs=1e-10)


@pytest.mark.parametrize("arm", ["panda", "ur5"])
@pytest.mark.parametrize("gravity", [True, False])
def test_fixed_base_wrench_agrees_with_mujoco_inverse_dynamics(arm, gravity):
    """The held base's wrench at every sample equals minus MuJoCo's free-joint inverse dynamics beyond the base's
    weight, to 1e-9 of its peak, with and without gravity; without gravity it is the momentum part alone."""
    joints, root, q0, q1 = LINES[arm]
    path = robot_urdf(arm)
    m = mujoco_model(path, free=True, gravity=gravity)
    body = Multibody.from_urdf(path, joints=joints, gravity=gravity)
    assert float(m.body_mass.sum()) == pytest.approx(body.mass + body.base_inertia.mass, rel=1e-12)
    r = reaction(body, q0, q1, duration=0.8, samples=21)
    theirs = np.array([mujoco_base_wrench(m, root, joints, r.qm[k], r.vm[k], r.am[k]) for k in range(len(r.t))])
    assert _relative(r.wrench, theirs) <= 1e-9
    assert np.allclose(r.wrench, r.momentum_wrench + r.gravity_wrench, rtol=0, atol=1e-12)
    if not gravity:
        assert np.abs(r.gravity_wrench).max() == 0.0


def _time_integrated_final_pose(body: Multibody, q0, q1, duration: float, profile: str, steps: int) -> pin.SE3:
    """The free base's final pose by the project's RK4 in time on the position and the quaternion (renormalised),
    the base velocity from the joint rates of the profile: an integration independent of the one in ``s``."""
    from zrm_pin._integrate import rk4_step

    motion = joint_motion(body, q0, q1, duration, profile)
    last = [body.configuration(q0)]

    def rate(y: np.ndarray, t: float) -> np.ndarray:
        qm, vm, _ = motion.at(t)
        last[0] = body.configuration(qm[0], guess=last[0])
        vb = body.base_velocity(last[0], vm[0])
        quat = pin.Quaternion(y[6], *y[3:6]).normalized()
        w = np.r_[vb[3:], 0.0]
        spin = quat * pin.Quaternion(w[3], *w[:3])
        return np.r_[quat.toRotationMatrix() @ vb[:3], 0.5 * spin.coeffs()]

    y, h = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]), duration / steps
    for k in range(steps):
        y = rk4_step(rate, y, k * h, h)
    return pin.XYZQUATToSE3(np.r_[y[:3], y[3:] / np.linalg.norm(y[3:])])


def test_time_scaling_does_not_change_the_final_attitude():
    """The same joint line in 1 s and 2 s, quintic and linear, leaves the free base in the same final pose, and a
    time integration (RK4 on the Lie group) of each gives that pose too."""
    joints, _, q0, q1 = LINES["panda"]
    body = Multibody.from_urdf(robot_urdf("panda"), joints=joints, base="floating", base_mass=100.0,
                               base_inertia=(10.0, 12.0, 8.0), gravity=False)
    finals = {}
    for duration in (1.0, 2.0):
        for profile in ("quintic", "linear"):
            r = reaction(body, q0, q1, duration=duration, profile=profile, samples=11)
            finals[duration, profile] = r
            X = _time_integrated_final_pose(body, q0, q1, duration, profile, steps=200)
            assert _relative(pin.log3(X.rotation), r.base_rotation[-1]) <= 1e-8
            assert _relative(X.translation, r.base_position[-1]) <= 1e-8
    ref = finals[1.0, "quintic"]
    assert ref.summary()["base_attitude_final"] > 1e-3
    for r in finals.values():
        assert _relative(r.base_rotation[-1], ref.base_rotation[-1]) <= 1e-10
        assert _relative(r.base_position[-1], ref.base_position[-1]) <= 1e-10


@pytest.mark.parametrize("profile", ["quintic", "linear"])
def test_floating_base_keeps_the_system_cm_and_zero_momentum(profile):
    """On a free base the system CM stays where it starts and the total momentum stays zero at every sample,
    while the base itself moves."""
    joints, _, q0, q1 = LINES["ur5"]
    body = Multibody.from_urdf(robot_urdf("ur5"), joints=joints, base="floating", base_mass=30.0,
                               base_inertia=(2.0, 2.0, 1.5), gravity=False)
    r = reaction(body, q0, q1, duration=1.5, profile=profile, samples=61)
    s = r.summary()
    assert s["base_translation_peak"] > 1e-2
    assert s["cm_drift"] <= 1e-10
    assert s["momentum_drift"] <= 1e-12
    cm = np.array([pin.centerOfMass(body.model, body.data, _full(body, r, k)) for k in range(len(r.t))])
    assert np.abs(cm - cm[0]).max() <= 1e-10  # recomputed from the reported poses


def _full(body: Multibody, r: Reaction, k: int) -> np.ndarray:
    q = body.configuration(r.qm[k])
    q[:3], q[3:7] = r.base_position[k], r.base_quaternion[k]
    return q


def test_fixed_links_with_mass_match_the_urdf_merged_by_hand():
    """The Panda with its hand on fixed joints and its two fingers moving (a branched gripper) gives the same base
    wrench and the same free-base pose as its URDF with every fixed link merged into its parent by hand."""
    joints = [*PANDA, "panda_finger_joint1", "panda_finger_joint2"]
    _, _, q0, q1 = LINES["panda"]
    q0, q1 = [*q0, 0.0, 0.01], [*q1, 0.04, 0.03]
    path = robot_urdf("panda")
    merged = merged_fixed_links(path)
    assert b"panda_hand" not in merged
    for base, gravity in (("fixed", True), ("floating", False)):
        a = Multibody.from_urdf(path, joints=joints, base=base, gravity=gravity)
        b = Multibody.from_string(merged, joints=joints, base=base, gravity=gravity)
        assert a.mass == pytest.approx(b.mass, rel=1e-12)
        ra = reaction(a, q0, q1, duration=0.5, samples=21)
        rb = reaction(b, q0, q1, duration=0.5, samples=21)
        if base == "fixed":
            assert _relative(ra.wrench, rb.wrench) <= 1e-10
        else:
            assert _relative(ra.base_rotation, rb.base_rotation) <= 1e-9
            assert _relative(ra.base_position, rb.base_position) <= 1e-9
            assert _relative(ra.base_velocity, rb.base_velocity) <= 1e-9


def test_fingers_change_the_base_wrench():
    """Moving the two fingers of the branched gripper changes the base wrench (their velocities are seen), by the
    fingers' momentum alone: with the arm still, the wrench is the fingers' mass times their acceleration."""
    joints = [*PANDA, "panda_finger_joint1", "panda_finger_joint2"]
    q = LINES["panda"][2]
    body = Multibody.from_urdf(robot_urdf("panda"), joints=joints, gravity=False)
    r = reaction(body, [*q, 0.0, 0.0], [*q, 0.04, 0.0], duration=0.3, samples=31)
    force = r.wrench[:, :3]
    # one finger of 0.015 kg moving along its axis: the base feels minus m a along that axis
    full = body.configuration([*q, 0.0, 0.0])
    jid = body.model.getJointId("panda_finger_joint1")
    pin.computeJointJacobians(body.model, body.data, full)
    axis = pin.getJointJacobian(body.model, body.data, jid, pin.LOCAL_WORLD_ALIGNED)[:3, body.model.joints[jid].idx_v]
    mass = body.model.inertias[jid].mass
    expected = -mass * np.outer(r.am[:, 7], axis)
    assert np.abs(force - expected).max() <= 1e-12 * max(1.0, np.abs(expected).max())
    assert np.abs(force).max() > 0


def test_planar_arm_through_the_layer_equals_the_planar_base_moments():
    """``urdf/zrm.urdf`` with moving joints j1, j2, j3 (its three closures read from the file) gives the planar
    layer's base wrench along a motion, moment and force, to 1e-9 relative, with gravity and without."""
    from zrm_pin.model.robot import load_robot

    q0, q1 = [0.3, 2.2, 4.0], [0.8, 2.6, 4.5]
    for gravity in (True, False):
        body = Multibody.from_urdf(PLANAR, joints=["j1", "j2", "j3"], gravity=gravity)
        assert len(body.closures) == 3 and body.closed
        robot = load_robot(PLANAR, gravity=9.81 if gravity else 0.0)
        r = reaction(body, q0, q1, duration=1.5, samples=31)
        planar = robot.base_wrench(r.qm, r.vm, r.am)
        assert _relative(r.wrench, planar) <= 1e-9
        assert _relative(r.wrench[:, 5], planar[:, 5]) <= 1e-9


def test_planar_floating_base_equals_the_free_flyer_restricted_to_the_plane():
    """The satellite study's planar floating arm (base on a planar joint) and the general free-flyer restricted to
    the plane (x, y, yaw) give the same base velocity per joint rate; the free flyer turns only about z, and its
    final yaw equals the planar attitude rate integrated along the line."""
    from scipy.integrate import quad

    from zrm_pin.model.floating import load_floating
    from zrm_pin.model.hardware import FloatingBase
    from zrm_pin.model.robot import load_robot

    mass, inertia = 12.0, 0.9
    planar = load_floating(load_robot(PLANAR, gravity=0.0), FloatingBase(mass, inertia, (0.0, 0.0)))
    body = Multibody.from_urdf(PLANAR, joints=["j1", "j2", "j3"], base="floating", base_mass=mass,
                               base_inertia=(0.5, 0.7, inertia), gravity=False)
    rng = np.random.default_rng(3)
    plane = [0, 1, 5]
    for q in [0.3, 2.2, 4.0] + rng.uniform(-0.3, 0.3, (5, 3)):
        full = body.configuration(q)
        Ag = pin.computeCentroidalMap(body.model, body.data, full)
        S = body.velocity_map(full)
        restricted = -np.linalg.solve(Ag[np.ix_(plane, plane)], Ag[plane, 6:] @ S)
        assert np.abs(restricted - planar.base_map(q)).max() <= 1e-10 * np.abs(planar.base_map(q)).max()
    q0, q1 = np.array([0.3, 2.2, 4.0]), np.array([0.9, 2.0, 4.6])
    r = reaction(body, q0, q1, duration=1.0, samples=11)
    yaw = quad(lambda s: float(planar.attitude_row(q0 + s * (q1 - q0)) @ (q1 - q0)), 0.0, 1.0, epsabs=1e-13,
               epsrel=1e-12)[0]
    assert abs(yaw) > 1e-3
    assert np.abs(r.base_rotation[-1, :2]).max() <= 1e-9 * abs(yaw)
    assert r.base_rotation[-1, 2] == pytest.approx(yaw, rel=1e-9)


def test_summary_states_frames_and_peaks_as_norms():
    """The fixed summary's peaks are the largest norms of the wrench rows, the CSV holds every sample and the
    summary states its frames; the floating summary gives the final rotation vector's norm as the attitude."""
    joints, _, q0, q1 = LINES["ur5"]
    body = Multibody.from_urdf(robot_urdf("ur5"), joints=joints)
    r = reaction(body, q0, q1, duration=1.0, samples=41)
    s = r.summary()
    assert s["peak_base_force"] == pytest.approx(np.linalg.norm(r.wrench[:, :3], axis=1).max())
    assert s["peak_base_moment"] == pytest.approx(np.linalg.norm(r.wrench[:, 3:], axis=1).max())
    assert s["peak_base_moment"] <= s["peak_momentum_moment"] + s["peak_gravity_moment"] + 1e-12
    assert "base frame" in s["frames"] and s["samples"] == 41 and s["joints"] == joints
    lines = r.csv().splitlines()
    assert len(lines) == 42 and lines[0].startswith("t [s],q_shoulder_pan_joint [rad]")
    assert "nz_gravity [N m]" in lines[0]
    assert np.allclose(np.loadtxt(lines[1:], delimiter=",")[:, 1:7], r.qm, rtol=1e-11, atol=1e-12)


def test_bad_requests_are_refused_in_one_line():
    """Wrong value counts, values outside the URDF limits, a bad profile, duration or sample count, and a floating
    base in gravity are refused, each with a message that names it."""
    joints, _, q0, q1 = LINES["panda"]
    body = Multibody.from_urdf(robot_urdf("panda"), joints=joints)
    with pytest.raises(PlanningError, match="has 6 values; give one per moving joint"):
        reaction(body, q0[:6], q1)
    with pytest.raises(PlanningError, match="joint 'panda_joint4' = 0 is outside its URDF limits"):
        reaction(body, q0, [*q1[:3], 0.0, *q1[4:]])
    with pytest.raises(ChoiceError):
        reaction(body, q0, q1, profile="cubic")
    with pytest.raises(TimingError, match="duration"):
        reaction(body, q0, q1, duration=0.0)
    with pytest.raises(ParamsError, match="samples"):
        reaction(body, q0, q1, samples=1)
    falling = Multibody.from_urdf(robot_urdf("panda"), joints=joints, base="floating", gravity=True)
    with pytest.raises(ParamsError, match="free fall"):
        reaction(falling, q0, q1)
