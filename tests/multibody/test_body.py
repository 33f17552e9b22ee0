"""Tests of zrm_pin.multibody.body: the base body, locked and passive joints, closures, the base override, the
base wrench and momentum, and the refusals of a bad URDF or bad arguments."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from zrm_pin.errors import ParamsError, PlanningError, UrdfError
from zrm_pin.multibody import Multibody, robot_urdf

ROOT = Path(__file__).resolve().parents[2]
PLANAR = ROOT / "urdf" / "zrm.urdf"
PANDA = [f"panda_joint{i}" for i in range(1, 8)]
FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]
Q_PANDA = np.array([0.2, -0.4, 0.3, -1.8, 0.5, 1.4, 0.3])

#: A 2 kg mount fixed to the Panda's root link, off its origin and turned.
MOUNT = """<link name="mount"><inertial><origin xyz="0.05 -0.02 0.1" rpy="0 0 0"/><mass value="2.0"/>
  <inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.04"/></inertial></link>
  <joint name="mount_joint" type="fixed"><parent link="panda_link0"/><child link="mount"/>
  <origin xyz="0.1 0.2 -0.05" rpy="0.3 0 0.5"/></joint>"""


def _panda_text(extra: str = "") -> str:
    return robot_urdf("panda").read_text().replace("</robot>", extra + "\n</robot>")


def test_the_base_body_is_the_root_link_and_the_links_fixed_to_it():
    """A massive link fixed to the root link joins the base body: its inertia (moved through the fixed joint) is
    added to the root link's, and none of it is counted in the arm's mass."""
    plain = Multibody.from_urdf(robot_urdf("panda"))
    mounted = Multibody.from_string(_panda_text(MOUNT))
    place = pin.SE3(pin.rpy.rpyToMatrix(0.3, 0.0, 0.5), np.array([0.1, 0.2, -0.05]))
    mount = place.act(pin.SE3(np.eye(3), np.array([0.05, -0.02, 0.1])).act(
        pin.Inertia(2.0, np.zeros(3), np.array([[0.03, 0.001, 0.0], [0.001, 0.02, 0.0], [0.0, 0.0, 0.04]]))))
    expected = plain.base_inertia + mount
    assert np.allclose(mounted.base_inertia.matrix(), expected.matrix(), rtol=0, atol=1e-12)
    assert mounted.mass == pytest.approx(plain.mass, rel=1e-14)


def test_locked_joints_keep_their_mass_and_change_nothing_at_zero():
    """Joints left out are locked at 0: the fingers of the Panda keep their mass, and the base wrench of the arm
    with them locked equals the one with them moving but held at 0."""
    locked = Multibody.from_urdf(robot_urdf("panda"), joints=PANDA)
    free = Multibody.from_urdf(robot_urdf("panda"), joints=PANDA + FINGERS)
    assert locked.locked == tuple(FINGERS) and free.locked == ()
    assert locked.mass == pytest.approx(free.mass, rel=1e-14)
    rng = np.random.default_rng(1)
    for _ in range(3):
        vm, am = rng.uniform(-1, 1, 7), rng.uniform(-2, 2, 7)
        a = locked.base_wrench(*locked.state(Q_PANDA, vm, am))
        b = free.base_wrench(*free.state(np.r_[Q_PANDA, 0, 0], np.r_[vm, 0, 0], np.r_[am, 0, 0]))
        assert np.abs(a.total - b.total).max() <= 1e-12 * np.abs(b.total).max()


def test_base_override_replaces_the_base_bodys_inertial():
    """``base_mass`` and ``base_inertia`` replace the base body's inertial (root link and mount together) by that
    mass at the root link's origin with that diagonal inertia, as a file written with them would."""
    M, I = 100.0, (10.0, 12.0, 8.0)
    over = Multibody.from_string(_panda_text(MOUNT), joints=PANDA, base="floating", base_mass=M, base_inertia=I,
                                 gravity=False)
    text = _panda_text().replace('<mass value="0.629769"/>', f'<mass value="{M}"/>', 1)
    written = Multibody.from_string(text, joints=PANDA, base="floating", gravity=False)
    written.model.inertias[1] = pin.Inertia(M, np.zeros(3), np.diag(I))  # the same, by hand
    assert over.base_inertia.mass == M and np.allclose(over.base_inertia.lever, 0.0)
    assert np.allclose(over.base_inertia.inertia, np.diag(I))
    q = over.configuration(Q_PANDA)
    vm = np.linspace(-1.0, 1.0, 7)
    assert np.allclose(over.base_velocity(q, vm), written.base_velocity(q, vm), rtol=0, atol=1e-13)


def test_planar_closures_follow_the_assembly_and_keep_the_loops_closed():
    """``urdf/zrm.urdf`` with j1, j2, j3 moving: the six others are passive, the configuration followed from the
    file's assembly is the planar layer's tree (parallelograms not crossed), the velocity map keeps the closures'
    points together, and the passive bias is the acceleration a finite difference of the velocity gives."""
    from zrm_pin.model.robot import load_robot

    body = Multibody.from_urdf(PLANAR, joints=["j1", "j2", "j3"])
    robot = load_robot(PLANAR)
    assert set(body.passive) == {f"j{i}" for i in range(4, 10)} and body.closed
    q = np.array([0.4, 2.3, 4.1])
    full = body.configuration(q)
    tree = robot.tree_q(q)
    for k, name in enumerate(robot.model.names[1:]):
        j = body.model.joints[body.model.getJointId(name)]
        assert float(np.arctan2(np.sin(full[j.idx_q] - tree[k]), np.cos(full[j.idx_q] - tree[k]))) \
            == pytest.approx(0.0, abs=1e-10)
    S = body.velocity_map(full)
    qd, qdd = np.array([0.3, -0.2, 0.5]), np.array([-0.4, 0.1, 0.2])
    h = 1e-6

    def closure_points(qq: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(body.model, body.data, qq)
        return np.concatenate([body.data.oMf[f1].translation - body.data.oMf[f2].translation
                               for f1, f2 in body._frames])

    v = np.r_[np.zeros(6), S @ qd]
    moved = pin.integrate(body.model, full, h * v)
    assert np.abs(closure_points(moved)).max() <= 1e-10  # second order in h only
    _, v0, a0 = body.state(q, qd, qdd)
    _, v1, _ = body.state(q + h * qd + 0.5 * h * h * qdd, qd + h * qdd, qdd, guess=full)
    assert np.allclose((v1 - v0) / h, a0, rtol=0, atol=1e-5)


def test_base_wrench_parts_are_the_momentum_rate_and_the_weight():
    """The gravity part is the arm's weight at its CM (force m g, moment c x m g at the base origin); the momentum
    part is minus the rate of the arm's momentum (a central difference of Pinocchio's centroidal momentum, moved
    to the base origin)."""
    body = Multibody.from_urdf(robot_urdf("panda"), joints=PANDA)
    vm, am = np.linspace(-0.8, 0.9, 7), np.linspace(1.0, -1.2, 7)
    q, v, a = body.state(Q_PANDA, vm, am)
    w = body.base_wrench(q, v, a)
    model, data = body.model, body.data
    g = model.gravity.linear
    arm = [j for j in range(2, model.njoints)]
    pin.forwardKinematics(model, data, q)
    m = sum(model.inertias[j].mass for j in arm)
    c = sum(model.inertias[j].mass * data.oMi[j].act(model.inertias[j].lever) for j in arm) / m
    assert np.allclose(w.gravity, np.r_[m * g, np.cross(c, m * g)], rtol=0, atol=1e-10)

    def arm_momentum(t: float) -> np.ndarray:
        qt, vt, _ = body.state(Q_PANDA + vm * t + 0.5 * am * t * t, vm + am * t)
        pin.forwardKinematics(model, data, qt, vt)
        total = pin.Force.Zero()
        for j in arm:
            total += data.oMi[j].act(model.inertias[j] * data.v[j])
        return total.vector.copy()

    h = 1e-5
    rate = (arm_momentum(h) - arm_momentum(-h)) / (2 * h)
    assert np.allclose(w.momentum, -rate, rtol=0, atol=1e-6 * np.abs(rate).max())
    assert np.allclose(w.total, w.momentum + w.gravity, rtol=0, atol=1e-12)


def test_base_velocity_keeps_the_total_momentum_zero():
    """On a floating base, the base velocity for any joint rates leaves the total momentum zero, at any base
    pose, while the base does move."""
    body = Multibody.from_urdf(robot_urdf("ur5"), base="floating", gravity=False)
    rng = np.random.default_rng(2)
    for _ in range(4):
        pose = pin.SE3ToXYZQUAT(pin.SE3.Random())
        q = body.configuration(rng.uniform(-2, 2, 6), base_pose=pose)
        vm = rng.uniform(-1, 1, 6)
        vb = body.base_velocity(q, vm)
        v = np.r_[vb, body.velocity_map(q) @ vm]
        assert np.abs(vb).max() > 1e-3
        assert np.abs(body.momentum(q, v)).max() <= 1e-12 * (1 + np.abs(vm).max() * body.mass)


def test_frames_are_found_by_name_or_refused():
    """A link's frame gives its origin in the world; a missing name is refused in one line naming links."""
    body = Multibody.from_urdf(robot_urdf("panda"), joints=PANDA)
    q = body.configuration(Q_PANDA)
    pin.framesForwardKinematics(body.model, body.data, q)
    fid = body.frame_id("panda_hand")
    assert np.allclose(body.frame_position(q, "panda_hand"), body.data.oMf[fid].translation)
    with pytest.raises(ParamsError, match="has no link or frame 'hand'; name one of its links"):
        body.frame_id("hand")


@pytest.mark.parametrize("kwargs, error, words", [
    ({"joints": ["panda_joint1", "nope"]}, UrdfError, "joint 'nope' is not in the file"),
    ({"joints": ["panda_joint8"]}, UrdfError, "joint 'panda_joint8' is fixed"),
    ({"joints": []}, UrdfError, "no moving joint named"),
    ({"joints": ["panda_joint1", "panda_joint1"]}, UrdfError, "is named twice"),
    ({"base": "wobbly"}, ParamsError, "is not one of fixed, floating"),
    ({"base": "floating", "base_mass": 0.0}, ParamsError, "base mass = 0 must be finite and > 0"),
    ({"base": "floating", "base_mass": -3.0}, ParamsError, "base mass = -3 must be finite and > 0"),
    ({"base_inertia": (1, 1, 1)}, ParamsError, "needs a base mass too"),
    ({"base_mass": 5.0, "base_inertia": (1, -1, 1)}, ParamsError, "must be three positive numbers"),
    ({"base_mass": 5.0, "base_inertia": (1, 1)}, ParamsError, "must be three positive numbers"),
])
def test_bad_arguments_are_refused_in_one_line(kwargs, error, words):
    """Missing, fixed, absent or repeated joint names, an unknown base, a base mass that is not positive and a bad
    base inertia are each refused with one line naming the problem."""
    with pytest.raises(error) as info:
        Multibody.from_urdf(robot_urdf("panda"), **kwargs)
    assert words in str(info.value) and "\n" not in str(info.value)


def test_bad_files_are_refused_in_one_line():
    """A massless base cannot float; a closure that does not close at the file's assembly, a tree Pinocchio cannot
    build and a joint of several degrees of freedom are refused in one line."""
    massless = _panda_text().replace('<mass value="0.629769"/>', '<mass value="0"/>', 1)
    with pytest.raises(ParamsError, match="has no mass, so it cannot float; give --base-mass M"):
        Multibody.from_string(massless, base="floating")
    assert Multibody.from_string(massless, base="floating", base_mass=50.0).base_inertia.mass == 50.0
    open_chain = PLANAR.read_text().replace('link2="link5" xyz2="0.18 0.0 0.0"', 'link2="link5" xyz2="5.18 0.0 0.0"')
    with pytest.raises(UrdfError, match="the closures do not close at the assembly the file gives"):
        Multibody.from_string(open_chain, joints=["j1", "j2", "j3"])
    broken = _panda_text().replace('<child link="panda_link1"/>', '<child link="panda_link9"/>', 1)
    with pytest.raises(UrdfError, match="Pinocchio cannot build a model from it"):
        Multibody.from_string(broken)
    planar_joint = _panda_text().replace('name="panda_joint1" type="revolute"', 'name="panda_joint1" type="planar"')
    with pytest.raises(UrdfError, match="has 3 degrees of freedom"):
        Multibody.from_string(planar_joint)


def test_wrong_value_counts_are_refused():
    """A configuration without one value per moving joint is refused in one line naming the joints."""
    body = Multibody.from_urdf(PLANAR, joints=["j1", "j2", "j3"])
    for qm in ([0.1, 0.2], [0.1, 0.2, 0.3, 0.4]):
        with pytest.raises(PlanningError, match=f"qm has {len(qm)} values; give one per moving joint .3: j1, j2, j3"):
            body.configuration(qm)


def test_a_joints_unit_follows_its_kind():
    """A revolute joint is in rad with an effort in N m, a prismatic finger (Pinocchio's axis-aligned prismatic
    joint) in m with an effort in N, and the moving joints' units come in their order; a prismatic joint moves its
    child along its axis by its value in metres."""
    from zrm_pin.multibody.body import EFFORT_UNITS

    body = Multibody.from_urdf(robot_urdf("panda"), joints=[*PANDA, FINGERS[0]])
    assert body.units == ("rad",) * 7 + ("m",)
    assert [EFFORT_UNITS[u] for u in body.units[-2:]] == ["N m", "N"]
    q = body.configuration([*Q_PANDA, 0.0])
    moved = body.configuration([*Q_PANDA, 0.03])
    shift = body.frame_position(moved, "panda_leftfinger") - body.frame_position(q, "panda_leftfinger")
    assert np.linalg.norm(shift) == pytest.approx(0.03, rel=1e-12)
