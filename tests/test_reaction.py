"""Tests of zrm_pin.reaction: the reactionless verdict of plans and runs, and the reasons it gives."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from zrm_pin import TABLE_I, Arm, PlanningError, SimulationError
from zrm_pin.model import analytic
from zrm_pin.model.design import balance_residual, balance_system
from zrm_pin.motion import plan
from zrm_pin.planning import LinePath
from zrm_pin.planning.kinematics import pose_constant
from zrm_pin.reaction import DEFAULT_TOLERANCE, REASON_SHARE, ROUNDING_RTOL, reaction_verdict
from zrm_pin.simulation import simulate
from zrm_pin.timing import quintic

from .conftest import random_params
from .simulation.support import Q_A, other_fold
from .simulation.support import Q_GOAL as Q_OFF  # not on Q_A's plane for any design near Table I
from .timing.support import assert_clean_error

A, B = (0.50, 0.50), (0.55, 0.90)


def causes(verdict):
    """The causes the verdict names, largest first."""
    return [r.cause for r in verdict.reasons]


def sampled(arm, traj, n=1201):
    """Return q, qd, qdd, the base wrench and its static part along a timed path, from the arm's robot."""
    q, qd, qdd = traj.sample(np.linspace(0.0, traj.duration, n))
    S = arm.robot.S
    wrench, static = arm.robot.tree_wrenches(q @ S.T, qd @ S.T, qdd @ S.T)
    return q, qd, qdd, wrench, static


def cm_offset_design(excess):
    """Table I made exact, then moved (least change) so that Eq. (10)'s CM rows miss by ``excess`` [kg m]."""
    exact = Arm.exact().params
    A_, _ = balance_system(exact)
    target = np.array([excess, -excess, excess, 0.0, 0.0, 0.0])
    step = np.linalg.lstsq(A_, target, rcond=None)[0]
    return dataclasses.replace(exact, lc=tuple(np.asarray(exact.lc) + step))


@pytest.fixture(scope="module")
def table_plan():
    """The plan from A to B on Table I as printed, gravity on."""
    return plan(Arm.table_i(), A, B)


def test_exact_design_plan_is_reactionless():
    """The exact design's motion on its plane is reactionless: verdict true, no reason, no warning."""
    m = plan(Arm.exact(), A, B)
    s = m.summary()
    assert s["reactionless"] is True and s["reactionless_reasons"] == [] and m.warnings == ()
    assert s["reactionless_tolerance"] == DEFAULT_TOLERANCE
    assert m.reaction.peak_base_moment == s["peak_base_moment"] <= DEFAULT_TOLERANCE
    assert m.reaction.text.startswith("reactionless:")


def test_table_i_in_space_is_not_reactionless_for_its_couplings():
    """Without gravity, Table I's plan fails only through Eq. (10)'s coupling rows, with its residual named."""
    arm = Arm.table_i(gravity=False)
    m = plan(arm, A, B)
    v = m.reaction
    residual = balance_residual(TABLE_I)
    assert not v.reactionless and causes(v) == ["coupling"]
    assert v.balance_residual == pytest.approx(np.abs(residual).max(), rel=1e-12)
    assert v.coupling_residual == pytest.approx(np.abs(residual[3:]).max(), rel=1e-12)
    assert f"{v.coupling_residual:.3g} kg m" in v.reasons[0].text
    assert v.gravity_moment == 0.0 and v.off_plane < 1e-12
    assert len(m.warnings) == 1 and "\n" not in m.warnings[0] and m.warnings[0].startswith("not reactionless")


def test_table_i_with_gravity_names_gravity_then_couplings(table_plan):
    """With gravity, Table I's plan is off mostly by its weight on the CM offset, then by its couplings."""
    v = table_plan.reaction
    assert not v.reactionless and causes(v) == ["gravity", "coupling"]
    assert v.cm_residual == pytest.approx(np.abs(balance_residual(TABLE_I)[:3]).max(), rel=1e-12)
    assert table_plan.summary()["reactionless_reasons"][0]["cause"] == "gravity"


def test_moment_shares_agree_with_the_appendix_dynamics(table_plan):
    """The peak moment and its shares equal those of Appendix A: n = -sum(tau), static -sum(G), coupling the rest."""
    m, p = table_plan, Arm.table_i().params
    tau = analytic.inverse_dynamics_batch(p, m.q, m.qd, m.qdd)
    grav = p.g * analytic.gravity_coefficients(p) * np.cos(m.q)
    diag = m.qdd @ analytic.mass_matrix_diagonal(p)
    v = m.reaction
    assert v.peak_base_moment == pytest.approx(np.abs(tau.sum(axis=1)).max(), abs=1e-12)
    assert v.gravity_moment == pytest.approx(np.abs(grav.sum(axis=1)).max(), abs=1e-12)
    assert v.coupling_moment == pytest.approx(np.abs(tau.sum(axis=1) - diag - grav.sum(axis=1)).max(), abs=1e-12)
    np.testing.assert_allclose(m.wrench[:, 5], -tau.sum(axis=1), rtol=0, atol=1e-12)


def test_a_joint_line_off_the_plane_is_named_off_plane():
    """On the exact design a joint line between two planes fails by its plane change, as pose_constant gives it."""
    arm = Arm.exact()
    q, _, qdd, wrench, static = sampled(arm, quintic(LinePath(Q_A, Q_OFF), 1.5))
    v = reaction_verdict(arm, q, qdd, wrench, static)
    change = pose_constant(arm, Q_OFF) - pose_constant(arm, Q_A)
    assert not v.reactionless and causes(v) == ["off-plane"]
    assert v.plane_change == pytest.approx(change, abs=1e-12)
    assert v.off_plane == pytest.approx(abs(change), abs=1e-12)  # a line: b moves monotonically
    # on a balanced design the moment is h11 b'' exactly (the paper's result)
    assert v.off_plane_moment == pytest.approx(v.peak_base_moment, rel=1e-9)


def test_a_cm_offset_matters_only_under_gravity():
    """A design whose CM rows miss Eq. (10) (coupling rows met) is reactionless in space, not under gravity."""
    p = cm_offset_design(2e-3)
    space = plan(Arm(dataclasses.replace(p, g=0.0)), A, B).reaction
    ground = plan(Arm(p), A, B)
    v = ground.reaction
    assert space.reactionless
    assert not v.reactionless and causes(v) == ["gravity"]
    assert v.cm_residual == pytest.approx(2e-3, rel=1e-9)
    grav = p.g * analytic.gravity_coefficients(p) * np.cos(ground.q)
    assert v.gravity_moment == pytest.approx(np.abs(grav.sum(axis=1)).max(), rel=1e-9)
    # the CM from the appendix's first mass moments: M c = sum k_i (cos q_i, sin q_i)
    k = analytic.gravity_coefficients(p)
    cm = np.hypot(np.cos(ground.q) @ k, np.sin(ground.q) @ k) / sum(p.m)
    assert v.cm_offset == pytest.approx(cm.max(), rel=1e-3)


def test_the_tolerance_decides_the_verdict(table_plan):
    """A tolerance just above the peak moment makes the same plan reactionless, just below it not."""
    peak = table_plan.reaction.peak_base_moment
    above = plan(Arm.table_i(), A, B, tolerance=1.01 * peak)
    below = plan(Arm.table_i(), A, B, tolerance=0.99 * peak)
    assert above.summary()["reactionless"] is True and above.reaction.reasons == ()
    assert below.summary()["reactionless"] is False and below.summary()["reactionless_tolerance"] == 0.99 * peak


def test_bad_tolerances_are_refused_in_plain_words():
    """A negative or non-numeric tolerance is refused by plan and simulate, the value shown as a plain number."""
    with pytest.raises(PlanningError, match=r"tolerance = -1 N m is negative"):
        plan(Arm.exact(), A, B, tolerance=-1.0)
    with pytest.raises(SimulationError, match=r"tolerance = nan is not finite"):
        simulate(Arm.exact(), quintic(LinePath(Q_A, Q_OFF), 0.2), tolerance=np.float64("nan"))


def test_a_robot_gives_the_same_verdict_without_the_residual():
    """simulate(robot) judges like simulate(arm), but states the residual as unknown (a robot has no parameters)."""
    arm = other_fold(Arm.table_i(gravity=False))
    goal = Q_OFF.copy()
    goal[0] = arm.lam @ Q_A - arm.lam[1:] @ goal[1:]  # on Q_A's plane
    traj = quintic(LinePath(Q_A, goal), 0.8)
    by_arm, by_robot = simulate(arm, traj).reaction, simulate(arm.robot, traj).reaction
    assert abs(by_arm.plane_change) < 1e-12  # the reference stays on its plane
    assert by_robot.balance_residual is None and by_arm.balance_residual is not None
    assert causes(by_robot) == causes(by_arm) == ["coupling"]
    for name in ("peak_base_moment", "coupling_moment", "off_diagonal_inertia", "cm_offset", "off_plane"):
        assert getattr(by_robot, name) == pytest.approx(getattr(by_arm, name), rel=1e-9, abs=1e-15), name
    assert "residual unknown" in by_robot.reasons[0].text


def test_shares_bound_the_peak_and_a_failed_verdict_has_reasons():
    """On random designs and joint lines the four shares bound the peak moment, and every failure names a reason."""
    rng = np.random.default_rng(11)
    for _ in range(4):
        arm = Arm(random_params(rng))
        q0 = rng.uniform(-np.pi, np.pi, 3)
        q, _, qdd, wrench, static = sampled(arm, quintic(LinePath(q0, q0 + rng.uniform(-0.5, 0.5, 3)), 1.0), 401)
        v = reaction_verdict(arm, q, qdd, wrench, static)
        total = v.gravity_moment + v.off_plane_moment + v.feedback_moment + v.coupling_moment
        assert v.peak_base_moment <= total * (1 + 1e-12)
        assert not v.reactionless and v.reasons
        assert all(r.moment >= REASON_SHARE * v.peak_base_moment for r in v.reasons)
        assert [r.moment for r in v.reasons] == sorted((r.moment for r in v.reasons), reverse=True)


def test_reported_peak_is_the_peak_of_the_samples_for_plans_and_runs(table_plan):
    """The summaries' and verdicts' peak base moment is max |n_z| of the samples (Appendix A for the plan, minus
    the applied motor torques for the run, Eq. 11), not a mean or another reduction."""
    m = table_plan
    tau = analytic.inverse_dynamics_batch(Arm.table_i().params, m.q, m.qd, m.qdd)
    moment = -tau.sum(axis=1)
    assert np.abs(moment).max() > 1.2 * np.abs(moment).mean()  # a mean would be told apart
    assert m.summary()["peak_base_moment"] == pytest.approx(np.abs(moment).max(), rel=1e-9)
    assert m.reaction.peak_base_moment == pytest.approx(np.abs(moment).max(), rel=1e-9)
    run = simulate(Arm.table_i(), m.trajectory)
    moment = -run.tau.sum(axis=1)
    assert np.abs(moment).max() > 1.2 * np.abs(moment).mean()
    assert run.summary()["peak_base_moment"] == pytest.approx(np.abs(moment).max(), rel=1e-9)
    assert run.reaction.peak_base_moment == pytest.approx(np.abs(moment).max(), rel=1e-9)


def _verdict_args(arm, n=5):
    """Arguments of a plan's verdict: n samples at rest at Q_A (wrench and static part from the arm's robot)."""
    q = np.tile(Q_A, (n, 1))
    wrench, static = arm.robot.tree_wrenches(q @ arm.robot.S.T, np.zeros((n, 9)), np.zeros((n, 9)))
    return {"design": arm, "q": q, "qdd": np.zeros((n, 3)), "wrench": wrench, "static_wrench": static}


#: Bad arguments of the verdict: (class, what, the arguments changed, the error, words the message must hold).
BAD_VERDICTS = [
    ("wrong object", "design 42", {"design": 42}, PlanningError, ["design", "Arm"]),
    ("wrong object", "q_ref without qdd_ref", {"q_ref": np.tile(Q_A, (5, 1))}, SimulationError, ["qdd_ref"]),
    ("wrong shape", "q of (N, 2)", {"q": np.zeros((5, 2))}, PlanningError, ["q ", "N x 3"]),
    ("wrong shape", "a wrench of (N, 3)", {"wrench": np.zeros((5, 3))}, PlanningError, ["wrench", "N x 6"]),
    ("wrong shape", "samples of two lengths", {"qdd": np.zeros((4, 3))}, PlanningError, ["qdd", "rows"]),
    ("wrong shape", "no sample", {"q": np.zeros((0, 3))}, PlanningError, ["q "]),
    ("wrong shape", "one configuration", {"q": Q_A}, PlanningError, ["q "]),
    ("wrong shape", "a reference of other length", {"q_ref": np.zeros((3, 3)), "qdd_ref": np.zeros((5, 3))},
     SimulationError, ["q_ref", "rows"]),
    ("complex", "complex q", {"q": np.tile(Q_A, (5, 1)) + 1j}, PlanningError, ["q ", "complex"]),
    ("complex", "complex tolerance", {"tolerance": 1e-6j}, PlanningError, ["tolerance"]),
    ("NaN or infinite", "NaN q", {"q": np.where(np.eye(5, 3) > 0, np.nan, 1.0)}, PlanningError, ["q[0, 0]"]),
    ("NaN or infinite", "NaN static wrench", {"static_wrench": np.full((5, 6), np.nan)}, PlanningError,
     ["static_wrench[0, 0]"]),
    ("NaN or infinite", "NaN run accelerations", {"q_ref": np.tile(Q_A, (5, 1)), "qdd_ref": np.full((5, 3), np.inf)},
     SimulationError, ["qdd_ref[0, 0]"]),
    ("NaN or infinite", "NaN tolerance", {"tolerance": np.nan}, PlanningError, ["tolerance"]),
    ("text or flag", "saturated as text", {"saturated": "no"}, PlanningError, ["saturated"]),
    ("text or flag", "q as text", {"q": "Q_A"}, PlanningError, ["q "]),
    ("out of range", "negative tolerance", {"tolerance": -1.0}, PlanningError, ["tolerance", "negative"]),
]


@pytest.mark.parametrize(("kind", "what", "change", "error", "words"), BAD_VERDICTS,
                         ids=[f"{k}: {w}" for k, w, *_ in BAD_VERDICTS])
def test_bad_verdict_inputs_are_refused_in_one_line(kind, what, change, error, words):
    """The verdict refuses bad samples, designs and flags: PlanningError for a plan, SimulationError for a run."""
    args = _verdict_args(Arm.table_i()) | change
    with pytest.raises(error) as err:
        reaction_verdict(**args)
    assert_clean_error(err.value, *words)


def test_a_good_verdict_call_on_rest_samples_is_the_static_moment():
    """The argument set the bad cases start from is valid: at rest the peak moment is the static one."""
    v = reaction_verdict(**_verdict_args(Arm.table_i()))
    assert v.peak_base_moment == pytest.approx(v.gravity_moment, rel=1e-12) and v.dynamic_moment < 1e-12


def test_a_payload_shows_in_the_design_residual_of_the_verdict():
    """A payload not re-balanced is named as the cause: the loaded links' Eq. (10) residual, not the bare links'."""
    from zrm_pin import Arm, Payload, plan
    from zrm_pin.model.design import balance_residual
    from zrm_pin.model.parameters import loaded_params

    arm = Arm.exact().with_payload(Payload(0.5))
    v = plan(arm, (0.5, 0.5), (0.55, 0.9)).reaction
    assert not v.reactionless
    loaded = float(abs(balance_residual(loaded_params(arm.params, arm.payload))).max())
    assert v.balance_residual == pytest.approx(loaded)
    assert v.balance_residual > 1e3 * float(abs(balance_residual(arm.params)).max())


@pytest.mark.parametrize("duration", [1e-5, 1e-6])
def test_rounding_at_huge_torques_is_told_from_a_coupling(duration):
    """At 1e10 N m and more, the exact design's peak is rounding (within the floor) and Table I's coupling is not."""
    exact = plan(Arm.exact(), A, B, duration=duration)
    v = exact.reaction
    k = np.abs(np.asarray(Arm.exact().momentum_row))
    scale = float((np.abs(exact.qdd) @ k).max())
    assert v.moment_scale == pytest.approx(scale, rel=1e-12) and v.rounding_floor == ROUNDING_RTOL * v.moment_scale
    assert v.tolerance < v.peak_base_moment <= v.rounding_floor
    assert v.reactionless and not v.reasons and exact.warnings == ()
    assert v.text.startswith("reactionless to rounding") and "rounding floor" in v.text
    printed = plan(Arm.table_i(), A, B, duration=duration).reaction
    assert not printed.reactionless and causes(printed)[0] == "coupling"
    assert printed.peak_base_moment > 1e6 * printed.rounding_floor
    assert "and the rounding floor" in printed.text


def test_the_rounding_floor_is_far_below_the_tolerance_at_ordinary_speeds():
    """On the paper's 1.5 s motion the floor is orders below 1e-6 N m, so the tolerance alone judges it."""
    v = plan(Arm.exact(), A, B).reaction
    assert 0 < v.rounding_floor < 1e-6 * DEFAULT_TOLERANCE
    assert v.text.startswith("reactionless: ")
