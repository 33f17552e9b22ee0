"""Tests of zrm_pin.spatial.urdf: the 18-link tree with six closures, read by the general multibody layer."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from zrm_pin.multibody.urdf import parse_urdf
from zrm_pin.spatial.kinematics import reaction_free_basis, tip
from zrm_pin.spatial.urdf import MOTORS, joint_angles, link_names

from .conftest import near_home


def _full(body, qm):
    """The full configuration of the tree from the parallelograms' joint angles (the closures by construction)."""
    q = pin.neutral(body.model)
    for name, value in joint_angles(qm).items():
        q[body.model.joints[body.model.getJointId(name)].idx_q] = value
    return q


def test_the_file_declares_eighteen_links_and_six_closures(arm):
    """The URDF has the 18 links, six closures in both spellings, six motors and its assembly at home."""
    f = parse_urdf(arm.urdf())
    assert set(link_names()) <= set(f.links) and len(f.closures) == 6
    assert f.actuated == MOTORS and f.gravity_direction == (0.0, 0.0, -1.0)
    assert dict(f.assembly) == joint_angles(arm.home.q)
    text = arm.urdf()
    assert text.count("<zrm_loop_closure name=") == 6 and text.count("<drake:ball_constraint_body_A") == 6


def test_the_general_layer_moves_six_motors_and_follows_twelve_joints(arm):
    """Multibody reads the six motors as its moving joints, twelve passive joints on the loops, its mass the 18
    links' and the counter-masses'."""
    body = arm.multibody()
    assert body.joints == MOTORS and len(body.passive) == 12 and not body.locked
    assert abs(body.mass - arm.design.total_mass) < 1e-12


def test_the_cm_of_the_18_links_stays_at_o(arm):
    """On random configurations near home, the closures followed by the general layer, the CM is at O (1e-12 m)
    and the solved configuration is the parallelograms' own."""
    body = arm.multibody()
    for qm in near_home(arm, 12, seed=5):
        q = body.configuration(qm)
        assert body.closure_gap(q) < 1e-12
        assert np.linalg.norm(pin.centerOfMass(body.model, body.data, q)) <= 1e-12
        assert np.abs(pin.difference(body.model, q, _full(body, qm))).max() < 1e-9


def test_the_tip_is_module_2s_end_effector(arm):
    """The kinematics' tip is the end effector the file declares, placed by Pinocchio."""
    body = arm.multibody()
    fid = body.frame_id("m2_link9")
    for qm in near_home(arm, 5, seed=6):
        q = body.configuration(qm)
        pin.framesForwardKinematics(body.model, body.data, q)
        there = body.data.oMf[fid].act(np.array([-arm.design.module2.l[8], 0.0, 0.0]))
        assert np.abs(there - tip(arm.design, qm)).max() < 1e-12


def test_the_momentum_matrix_has_the_reaction_free_null_space(arm):
    """With the layers balanced, the angular momentum per motor rate K (Pinocchio) has rank 3 and vanishes on the
    structural set {qd3 = 0, h1.qd1 = 0, h2.qd2 = 0}; the linear momentum vanishes on every rate."""
    body = arm.multibody()
    N = reaction_free_basis(arm.design)
    for qm in near_home(arm, 10, spread=0.5, seed=7):
        q = body.configuration(qm)
        A = pin.computeCentroidalMap(body.model, body.data, q)[:, 6:] @ body.velocity_map(q)
        K = A[3:]
        sv = np.linalg.svd(K, compute_uv=False)
        assert sv[2] > 1e-9 * sv[0]
        assert np.abs(K @ N).max() < 1e-13 * sv[0]
        assert np.abs(A[:3]).max() < 1e-13


def test_unbalanced_layers_leak_momentum(arm):
    """The check above can fail: with module 2's links on the nominal stack (layers not balanced) K leaves the set."""
    import dataclasses

    from zrm_pin.spatial.arm import SpatialArm

    d = dataclasses.replace(arm.design, heights2=arm.design.nominal2)
    body = SpatialArm(d, arm.home).multibody()
    q = body.configuration(arm.home.q)
    K = (pin.computeCentroidalMap(body.model, body.data, q)[:, 6:] @ body.velocity_map(q))[3:]
    assert np.abs(K @ reaction_free_basis(d)).max() > 1e-4


def test_the_general_layers_planner_draws_a_reaction_free_line_from_home(arm):
    """From home, multibody's plan_line plans a 0.1 m tip line mostly along z with base force and moment below
    1e-9 (gravity off) and the tip within 1e-6 m of the line; min-norm on the same line pushes a moment orders of
    magnitude larger and still no force."""
    from zrm_pin.multibody.rns import plan_line

    body = arm.multibody()
    goal = arm.home.tip + 0.1 * np.array([0.3, -0.2, 0.93]) / np.linalg.norm([0.3, -0.2, 0.93])
    point = (-arm.design.module2.l[8], 0.0, 0.0)
    rns = plan_line(body, arm.home.q, goal, "m2_link9", point, method="rns", duration=2.0).summary()
    free = plan_line(body, arm.home.q, goal, "m2_link9", point, method="min-norm", duration=2.0).summary()
    assert rns["peak_base_moment"] < 1e-9 and rns["peak_base_force"] < 1e-9 and rns["tip_line_error"] < 1e-6
    assert free["peak_base_moment"] > 1e6 * rns["peak_base_moment"] and free["peak_base_force"] < 1e-9
