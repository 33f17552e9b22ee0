"""Tests of zrm_pin.spatial.plan: the timed straight tip line of the spatial arm and its measured base wrench."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.errors import PlanningError, ZrmError
from zrm_pin.spatial.home import sphere
from zrm_pin.spatial.kinematics import reaction_rows, tip, tip_jacobian
from zrm_pin.spatial.mjcf import qpos_order
from zrm_pin.spatial.plan import SpatialPlan, plan_spatial
from zrm_pin.spatial.replay import mujoco_replay

#: A goal offset from home [m] that both methods reach.
OFFSET = np.array([0.03, -0.04, 0.05])


@pytest.fixture(scope="module")
def lines(arm) -> dict[str, SpatialPlan]:
    """The same line planned both ways, gravity off."""
    goal = arm.home.tip + OFFSET
    return {m: plan_spatial(arm, goal, method=m, gravity=False) for m in ("rns", "min-norm")}


def test_rns_line_pushes_nothing_into_the_base(lines):
    """The rns line's base force and moment from the motion are <= 1e-9 (general layer), the tip stays within
    1e-6 m of the line and ends at the goal, and the CM stays at O."""
    s = lines["rns"].summary()
    assert s["peak_base_force"] <= 1e-9 and s["peak_base_moment"] <= 1e-9
    assert s["tip_line_error"] <= 1e-6 and s["goal_tip_error"] <= 1e-9
    assert s["max_cm_offset"] <= 1e-12 and s["reactionless"]


def test_rns_rates_keep_the_reaction_free_rows(arm, lines):
    """Every sampled rate of the rns line satisfies the three structural rows C qd = 0."""
    p = lines["rns"]
    assert np.abs(p.qd @ reaction_rows(arm.design).T).max() <= 1e-12 * max(1.0, np.abs(p.qd).max())


def test_min_norm_moves_the_base_but_not_the_cm(lines):
    """min-norm on the same line has a base moment orders of magnitude above rns's and still no dynamic force."""
    rns, mn = lines["rns"].summary(), lines["min-norm"].summary()
    assert mn["peak_base_moment"] > 1e-3 and mn["peak_base_moment"] > 1e6 * rns["peak_base_moment"]
    assert mn["peak_base_force"] <= 1e-9 and mn["max_cm_offset"] <= 1e-12
    assert mn["tip_line_error"] <= 1e-6 and not mn["reactionless"]


def test_min_norm_rates_have_no_null_space_part(arm, lines):
    """The min-norm rates lie in the row space of the tip Jacobian (least norm): their part in its null space is 0."""
    p = lines["min-norm"]
    worst = 0.0
    for q, qd in zip(p.q, p.qd, strict=True):
        J = tip_jacobian(arm.design, q)
        worst = max(worst, float(np.linalg.norm(qd - np.linalg.pinv(J) @ (J @ qd))))
    assert worst <= 1e-10 * max(1.0, np.abs(p.qd).max())


@pytest.mark.parametrize("method", ["rns", "min-norm"])
def test_rates_and_accelerations_are_the_derivatives_of_the_angles(lines, method):
    """qd and qdd agree with central differences in time of the sampled angles and rates."""
    p = lines[method]
    dt = p.t[1] - p.t[0]
    fd_qd = (p.q[2:] - p.q[:-2]) / (2 * dt)
    fd_qdd = (p.qd[2:] - p.qd[:-2]) / (2 * dt)
    assert np.abs(fd_qd - p.qd[1:-1]).max() <= 1e-3 * np.abs(p.qd).max()
    assert np.abs(fd_qdd - p.qdd[1:-1]).max() <= 1e-2 * np.abs(p.qdd).max()


#: Directions of lines from home: spread over the sphere, and one mostly along z.
DIRECTIONS = [*sphere(5), np.array([0.1, 0.2, 0.97]) / np.linalg.norm([0.1, 0.2, 0.97])]


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_rns_lines_in_several_directions_are_reaction_free(arm, direction):
    """0.08 m rns lines from home in directions spread over the sphere, one mostly along z, push nothing into the
    base (1e-9), stay on the line (1e-6 m) and within the limits; Pinocchio's tip is the kinematics' (1e-12 m)."""
    p = plan_spatial(arm, arm.home.tip + 0.08 * direction, samples=41)
    s = p.summary()
    assert s["peak_base_moment"] <= 1e-9 and s["peak_base_force"] <= 1e-9 and s["tip_line_error"] <= 1e-6
    assert np.abs(tip(arm.design, p.q) - p.tip).max() <= 1e-12 and s["min_limit_slack"] >= 0


def test_gravity_adds_the_weight_and_no_moment(arm):
    """With gravity on the base carries the arm's weight M g (the CM at O: no moment), the motion's part still 0."""
    p = plan_spatial(arm, arm.home.tip + OFFSET, gravity=True, samples=21)
    s = p.summary()
    assert abs(s["peak_gravity_force"] - 9.81 * arm.design.total_mass) <= 1e-9 * s["peak_gravity_force"]
    assert s["peak_total_base_moment"] <= 1e-9 and s["peak_base_moment"] <= 1e-9


def test_csv_replayed_in_mujoco_keeps_closures_cm_and_zero_momentum(arm, lines):
    """The rns CSV replayed in MuJoCo on the exported model (:func:`~zrm_pin.spatial.replay.mujoco_replay`, itself
    checked against MuJoCo summed body by body): closures closed, CM at O, angular momentum zero to the replay's
    accuracy (far below the min-norm line's, replayed the same way)."""
    rns, mn = (mujoco_replay(arm, lines[m]) for m in ("rns", "min-norm"))
    assert rns["max_closure_gap"] <= 1e-12 and rns["max_cm_offset"] <= 1e-12
    ang, ang_mn = rns["peak_angular_momentum"], mn["peak_angular_momentum"]
    assert ang_mn > 1e-3 and ang <= 1e-10 and ang <= 1e-8 * ang_mn


def test_csv_names_every_urdf_joint(arm, lines):
    """The CSV has t and one column per joint of the exported model (the 18 tree joints), named as there."""
    header = lines["rns"].csv().splitlines()[0].split(",")
    assert header[0] == "t" and sorted(header[1:]) == sorted(qpos_order(arm.design))


@pytest.mark.parametrize(("kwargs", "words"), [
    ({"goal": [0.5, 0.5, 0.5]}, "joint limit or parallelogram margin at s = "),
    ({"goal": [0.1, 0.2]}, "--goal has 2 values"),
    ({"goal": [0.1, 0.2, 0.0], "q_from": [0.0] * 5}, "--from has 5 values"),
    ({"goal": [0.1, 0.2, 0.0], "duration": -1.0}, "--duration"),
    ({"goal": [0.1, 0.2, 0.0], "method": "plane"}, "method"),
    ({"goal": [0.1, 0.2, float("nan")]}, "--goal"),
    ({"goal": [0.1, 0.2, 0.0], "samples": 2}, "samples"),
])
def test_bad_requests_are_one_line_errors(arm, kwargs, words):
    """An unreachable goal names where the line fails; wrong counts, a bad duration or method are refused."""
    with pytest.raises(ZrmError) as exc:
        plan_spatial(arm, **kwargs)
    assert words in str(exc.value) and "\n" not in str(exc.value)


def test_goal_at_the_start_and_a_start_off_the_limits_are_refused(arm):
    """A goal where the tip already is, and a start that breaks a joint limit, are refused in one line."""
    with pytest.raises(PlanningError, match="already is"):
        plan_spatial(arm, arm.home.tip)
    with pytest.raises(PlanningError, match="breaks a joint limit"):
        plan_spatial(arm, arm.home.tip + OFFSET, q_from=[0.0] * 6)
