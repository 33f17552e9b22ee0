"""Tests of reaction-free feedback (simulate(..., control="reaction-free")) and of initial offsets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from zrm_pin import Arm, SimulationError
from zrm_pin.planning.kinematics import forward_kinematics
from zrm_pin.simulation import Gains, simulate
from zrm_pin.simulation.comparison import compare_controllers
from zrm_pin.simulation.reaction_free import ReactionFree

from ..timing.support import assert_clean_error

OFFSET = (0.005, 0.0)
HOLD = 0.5  # [s] held after the motion


@pytest.fixture(scope="module")
def nominal(space, reference):
    """Both controllers on the exact design from a 5 mm offset, the goal held 0.5 s after the motion."""
    return compare_controllers(space, reference, initial_offset=OFFSET, t_end=reference.duration + HOLD)


def _perturbed(arm, factor=1.01):
    """The arm with link 1's mass off by ``factor`` (unbalanced: its CM rows of Eq. (10) no longer hold)."""
    p = arm.params
    return Arm(dataclasses.replace(p, m=(p.m[0] * factor, *p.m[1:])), arm.limits, name="perturbed")


def test_the_run_starts_the_offset_away_from_the_reference(space, nominal):
    """The tip starts 5 mm (in x) from the reference's start tip, by the arm's own forward kinematics."""
    for run in (nominal.computed_torque, nominal.reaction_free):
        start = forward_kinematics(space, run.q[0])
        np.testing.assert_allclose(start - forward_kinematics(space, run.q_ref[0]), OFFSET, atol=1e-12)


def test_reaction_free_feedback_converges_without_loading_the_base(nominal):
    """Reaction-free: final tip error <= 1e-5 m, peak base moment <= 1e-8 N m; plain computed torque loads the base."""
    free, plain = nominal.reaction_free.summary(), nominal.computed_torque.summary()
    assert free["goal_tip_error"] <= 1e-5
    assert free["peak_base_moment"] <= 1e-8
    assert plain["goal_tip_error"] <= 1e-5
    assert plain["peak_base_moment"] > 1e6 * free["peak_base_moment"]
    assert plain["peak_base_moment"] > 1e-2


def test_the_base_moment_is_minus_the_sum_of_the_motor_torques(nominal):
    """Fixed base, no gravity: the plant's base moment (momentum rate) equals minus the sum of the applied torques."""
    for run in (nominal.computed_torque, nominal.reaction_free):
        scale = max(1.0, float(np.abs(run.tau).max()))
        np.testing.assert_allclose(run.wrench[:, 5], -run.tau.sum(axis=1), atol=1e-12 * scale)
    assert float(np.abs(nominal.reaction_free.tau.sum(axis=1)).max()) <= 1e-12


def test_the_plane_offset_stays_and_is_reported(space, nominal):
    """The reaction-free run keeps the start's plane offset (no reactionless motion corrects it) and reports it."""
    run = nominal.reaction_free
    offset = (run.q_ref - run.q) @ space.lam
    np.testing.assert_allclose(run.plane_offset, offset, atol=1e-15)
    assert abs(offset[0]) > 1e-4  # the minimum-norm start is off the plane
    np.testing.assert_allclose(offset, offset[0], atol=1e-9)
    assert run.summary()["final_plane_offset"] == pytest.approx(abs(offset[-1]))
    plain = nominal.computed_torque
    assert abs(float((plain.q_ref[-1] - plain.q[-1]) @ space.lam)) < 1e-6  # corrected, with reaction


@pytest.mark.parametrize("design", ["exact", "table-i"])
def test_the_projection_removes_exactly_the_momentum_changing_part(design):
    """On random states, the commanded acceleration changes no base momentum (Pinocchio's base wrench), and the
    removed moment is (1 - budget) times the plain command's."""
    arm = Arm.design(design, gravity=False)
    rng = np.random.default_rng(3)
    base = np.array([1.75, 2.95, 3.90])
    for budget in (0.0, 0.3):
        law = ReactionFree(arm, Gains(), budget=budget)
        plain = Gains()
        for _ in range(20):
            q_ref, q = base + rng.uniform(-0.2, 0.2, 3), base + rng.uniform(-0.2, 0.2, 3)
            qd_ref, qd, qdd_ref = rng.normal(0, 1, 3), rng.normal(0, 1, 3), rng.normal(0, 5, 3)
            a, removed = law.split(q_ref, qd_ref, qdd_ref, q, qd)
            w = plain.command(q_ref, qd_ref, qdd_ref, q, qd)
            rate = -arm.robot.base_wrench(q, qd, a)[5]  # dL/dt [N m] of the commanded motion
            rate_plain = -arm.robot.base_wrench(q, qd, w)[5]
            assert abs(rate - budget * rate_plain) <= 1e-10 * max(1.0, abs(rate_plain))
            assert removed == pytest.approx((1 - budget) * rate_plain, rel=1e-9, abs=1e-12)


def test_on_the_exact_design_only_the_feedback_is_projected(space):
    """Exact design (constant k): k^T (a - qdd_ref) = 0 for a reference with k^T qdd_ref = 0, and a - w is a common
    acceleration of the three motors (H^-1 k = 1)."""
    law = ReactionFree(space, Gains())
    k = space.robot.momentum_row(np.zeros(3))
    rng = np.random.default_rng(5)
    base = np.array([1.75, 2.95, 3.90])
    for _ in range(20):
        q_ref, q = base + rng.uniform(-0.2, 0.2, 3), base + rng.uniform(-0.2, 0.2, 3)
        qdd_ref = rng.normal(0, 5, 3)
        qdd_ref -= k * (k @ qdd_ref) / (k @ k)
        qd_ref, qd = rng.normal(0, 1, 3), rng.normal(0, 1, 3)
        a, _ = law.split(q_ref, qd_ref, qdd_ref, q, qd)
        assert abs(k @ (a - qdd_ref)) <= 1e-10 * float(np.abs(k).max() * np.abs(a - qdd_ref).max() + 1)
        diff = a - Gains().command(q_ref, qd_ref, qdd_ref, q, qd)
        np.testing.assert_allclose(diff, diff[0], atol=1e-9)


def test_with_a_mass_error_reaction_free_still_loads_no_base(space, reference):
    """A 1 % mass error on link 1 of the plant, the nominal controller: reaction-free keeps the base moment at
    rounding (it is minus the sum of the torques, which the law nulls), plain computed torque does not."""
    runs = compare_controllers(_perturbed(space), reference, controller=space, initial_offset=OFFSET,
                               t_end=reference.duration + HOLD)
    free, plain = runs.reaction_free.summary(), runs.computed_torque.summary()
    assert free["peak_base_moment"] <= 1e-8
    assert plain["peak_base_moment"] > 1e-2
    assert free["goal_tip_error"] <= 1e-5 and plain["goal_tip_error"] <= 1e-5
    assert free["peak_removed_moment"] > 0.0
    assert set(runs.summary()["reaction_free"]) >= {"peak_base_moment", "max_tracking_error", "goal_tip_error"}


def test_control_names_are_the_old_flags(table, reference):
    """control=True and control="computed-torque" give the default run bit for bit; False stays passive."""
    base = simulate(table, reference, t_end=0.2)
    for control in (True, "computed-torque"):
        other = simulate(table, reference, t_end=0.2, control=control)
        for field in ("q", "qd", "tau", "wrench"):
            np.testing.assert_array_equal(getattr(base, field), getattr(other, field))
    assert base.control == "computed-torque" and base.removed_moment is None
    assert simulate(table, reference, t_end=0.05, control=False).control == "passive"


def test_the_summary_splits_momentum_and_gravity(reference):
    """peak_momentum_moment and peak_gravity_moment are the peaks of the dynamic and static moments."""
    arm = Arm.exact().with_payload(None)
    run = simulate(_perturbed(arm, 1.2), reference, t_end=0.3, controller=arm)
    s = run.summary()
    assert s["peak_momentum_moment"] == pytest.approx(float(np.abs(run.wrench[:, 5] - run.static_wrench[:, 5]).max()))
    assert s["peak_gravity_moment"] == pytest.approx(float(np.abs(run.static_wrench[:, 5]).max()))
    assert s["peak_gravity_moment"] > 1e-3  # the unbalanced link 1 hangs off the axis


@pytest.mark.parametrize(("kwargs", "names", "error"), [
    ({"initial_offset": (5.0, 0.0)}, ("initial offset", "workspace"), SimulationError),
    ({"initial_offset": (0.005,)}, ("initial_offset",), SimulationError),
    ({"control": "reaction-free", "backend": "compiled"}, ("compiled", "python"), SimulationError),
    ({"control": "reaction-free", "reaction_budget": 2.0}, ("budget",), SimulationError),
    ({"reaction_budget": 0.5}, ("reaction_budget", "reaction-free"), SimulationError),
    ({"control": "gentle"}, ("control", "reaction-free"), SimulationError),
])
def test_bad_requests_are_one_line_errors(space, reference, kwargs, names, error):
    """Bad offsets, laws, budgets and backends are one-line errors naming the problem."""
    with pytest.raises(error) as info:
        simulate(space, reference, t_end=0.05, **kwargs)
    assert_clean_error(info.value, *names)


def test_an_offset_needs_the_arm(space, reference):
    """An initial offset on a Robot (no kinematics or limits of the arm) is refused in one line."""
    with pytest.raises(SimulationError) as info:
        simulate(space.robot, reference, t_end=0.05, initial_offset=OFFSET)
    assert_clean_error(info.value, "initial_offset", "Arm")
