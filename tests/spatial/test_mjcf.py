"""Tests of zrm_pin.spatial.mjcf: the MuJoCo model of the spatial arm, checked by MuJoCo itself."""

from __future__ import annotations

import mujoco
import numpy as np

from zrm_pin.spatial.kinematics import tip
from zrm_pin.spatial.mjcf import qpos_order
from zrm_pin.spatial.urdf import joint_angles, module_closures

from .conftest import near_home


def _forward(arm, qm, gravity=False):
    m = mujoco.MjModel.from_xml_string(arm.mjcf(gravity))
    data = mujoco.MjData(m)
    angles = joint_angles(qm)
    data.qpos[:] = [angles[j] for j in qpos_order(arm.design)]
    mujoco.mj_forward(m, data)
    return m, data


def test_mujoco_loads_six_closures_and_six_motors(arm):
    """The model compiles with 18 hinges, six connect equalities, six motors and the links' mass."""
    m, _ = _forward(arm, arm.home.q)
    assert (m.nq, m.neq, m.nu) == (18, 6, 6)
    assert abs(m.body_mass.sum() - arm.design.total_mass) < 1e-12
    assert all(m.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT for i in range(6))


def test_mujoco_sees_the_cm_at_o_and_the_closures_closed(arm):
    """On random configurations MuJoCo puts the 18 links' CM at O (1e-12 m), every closure's two sites together
    and the tip where the kinematics put it."""
    for qm in near_home(arm, 10, seed=11):
        m, data = _forward(arm, qm)
        com = (m.body_mass[:, None] * data.xipos).sum(0) / m.body_mass.sum()
        assert np.linalg.norm(com) <= 1e-12

        def site(name, m=m, data=data):
            return data.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)]

        gaps = [np.linalg.norm(site(f"{c}_{a}") - site(f"{c}_{b}")) for c, a, _, b, _ in module_closures(arm.design)]
        assert max(gaps) < 1e-12
        assert np.abs(site("tip") - tip(arm.design, qm)).max() < 1e-12


def test_mujoco_momentum_of_a_reaction_free_rate_is_zero(arm):
    """MuJoCo's subtree momentum of the whole arm moving along the reaction-free set is zero (linear and angular)."""
    from zrm_pin.spatial.kinematics import reaction_free_basis

    body = arm.multibody()
    N = reaction_free_basis(arm.design)
    for qm in near_home(arm, 4, seed=12):
        m, data = _forward(arm, qm)
        q = body.configuration(qm)
        v = body.velocity_map(q) @ (N @ np.array([0.3, -0.5, 0.7]))
        names = [body.model.names[j] for j in range(2, body.model.njoints)]
        rate = dict(zip(names, v, strict=True))
        data.qvel[:] = [rate[j] for j in qpos_order(arm.design)]
        mujoco.mj_forward(m, data)
        mujoco.mj_subtreeVel(m, data)
        assert np.abs(data.subtree_linvel[1]).max() < 1e-13
        assert np.abs(data.subtree_angmom[1]).max() < 1e-13
        data.qvel[:] = np.linspace(-1, 1, 18)  # the check can fail: a rate off the closures' and the set's
        mujoco.mj_forward(m, data)
        mujoco.mj_subtreeVel(m, data)
        assert np.abs(data.subtree_angmom[1]).max() > 1e-3


def test_the_keyframe_is_home_and_gravity_is_along_minus_z(arm):
    """The keyframe holds the tree's angles at home; gravity is 9.81 m/s^2 along -z when on, none when off."""
    on = mujoco.MjModel.from_xml_string(arm.mjcf(gravity=True))
    off = mujoco.MjModel.from_xml_string(arm.mjcf(gravity=False))
    angles = joint_angles(arm.home.q)
    assert np.allclose(on.key_qpos[0], [angles[j] for j in qpos_order(arm.design)], atol=0, rtol=0)
    assert np.allclose(on.opt.gravity, [0, 0, -9.81]) and np.allclose(off.opt.gravity, 0)
