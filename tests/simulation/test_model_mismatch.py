"""Tests of simulate(..., controller=...): a motion controlled on one model and run on another plant."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from zrm_pin import Arm, SimulationError
from zrm_pin.model.hardware import Motors
from zrm_pin.planning import LinePath
from zrm_pin.simulation import Gains, closed_loop, simulate
from zrm_pin.timing import quintic

from ..timing.support import assert_clean_error
from .support import Q_A, Q_GOAL

#: Every array a run carries.
FIELDS = ("t", "q", "qd", "qdd", "q_ref", "tau", "tau_wanted", "wrench", "static_wrench", "closure_violation",
          "end_effector", "joint_friction")


def assert_same_run(a, b):
    """Two runs are the same to the last bit."""
    for field in FIELDS:
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)


@pytest.mark.parametrize("backend", ["compiled", "python"])
@pytest.mark.parametrize("kind", ["controlled", "capped", "passive"])
def test_a_controller_that_is_the_plant_changes_nothing(exact, table, backend, kind):
    """controller=None, the plant itself and another arm of the same parameters give the same run, bit for bit."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.3)
    kwargs = {"capped": {"tau_max": (0.3, 0.2, 0.2)}, "passive": {"control": False}}.get(kind, {})
    plant = table.robot
    base = simulate(plant, traj, backend=backend, **kwargs)
    assert_same_run(base, simulate(plant, traj, backend=backend, controller=plant, **kwargs))
    assert_same_run(base, simulate(plant, traj, backend=backend, controller=Arm.table_i(), **kwargs))


def test_a_perturbed_plant_runs_differently_and_both_loops_agree(exact, table, paper):
    """Table I as printed driven by the exact design's controller: a different run, the same in both loops."""
    nominal = simulate(exact, paper)
    runs = {b: simulate(table, paper, controller=exact, backend=b) for b in ("compiled", "python")}
    a, b = runs["compiled"], runs["python"]
    for field in ("q", "qd", "tau", "tau_wanted", "end_effector"):
        np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=0, atol=1e-10, err_msg=field)
    np.testing.assert_allclose(a.wrench, b.wrench, rtol=0, atol=1e-8)  # accelerations: Baumgarte amplifies rounding
    assert np.abs(a.q - nominal.q).max() > 1e-6 and np.abs(a.tau - nominal.tau).max() > 1e-3
    assert a.summary()["peak_base_moment"] > 1e-3 > 1e-9 > nominal.summary()["peak_base_moment"]


def test_the_base_moment_of_a_perturbed_plant_is_the_plants_inverse_dynamics(exact, table, paper):
    """Along the run the base moment (from the momentum) is minus the sum of the plant's RNEA torques, not the
    controller's, and the torque applied is the controller's RNEA of the commanded acceleration."""
    res = simulate(table, paper, controller=exact)
    plant, ctrl = table.robot, exact.robot
    nz_plant = -np.array([plant.inverse_dynamics(*s).sum() for s in zip(res.q, res.qd, res.qdd, strict=True)])
    nz_ctrl = -np.array([ctrl.inverse_dynamics(*s).sum() for s in zip(res.q, res.qd, res.qdd, strict=True)])
    np.testing.assert_allclose(res.wrench[:, 5], nz_plant, rtol=0, atol=1e-9)
    assert np.abs(res.wrench[:, 5] - nz_ctrl).max() > 1e-4  # 1e5 times the tolerance: the check tells them apart
    _, qd_ref, qdd_ref = paper.sample(res.t)
    g = Gains()
    a_cmd = qdd_ref + g.Kd * (qd_ref - res.qd) + g.Kp * (res.q_ref - res.q)
    wanted = np.array([ctrl.inverse_dynamics(*s) for s in zip(res.q, res.qd, a_cmd, strict=True)])
    np.testing.assert_allclose(res.tau, wanted, rtol=0, atol=1e-11)


def test_the_verdict_judges_the_plant(exact, table, paper):
    """The run's verdict is the plant's: Table I's Eq. (10) residual and its couplings and gravity."""
    res = simulate(table, paper, controller=exact)
    v = res.reaction
    assert not v.reactionless
    assert v.balance_residual == pytest.approx(simulate(table, paper).reaction.balance_residual)
    assert {"gravity", "coupling"} <= {r.cause for r in v.reasons}


def test_a_plant_with_motors_runs_the_same_in_both_loops(exact, paper):
    """Geared rotors (armature and rotor bodies) in the plant, not in the controller: both loops agree."""
    plant = exact.with_motors(Motors(rotor_inertia=1e-4, gear_ratio=50))
    assert np.any(np.asarray(plant.robot.model.armature) > 0)  # the compiled model must carry it
    a = simulate(plant, paper, controller=exact, backend="compiled", t_end=0.5)
    b = simulate(plant, paper, controller=exact, backend="python", t_end=0.5)
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.wrench, b.wrench, rtol=0, atol=1e-8)
    own = simulate(plant, paper, t_end=0.5)  # controlled on its own model it tracks; on the rotorless one it lags
    assert a.summary()["max_tracking_error"] > 10 * own.summary()["max_tracking_error"]


def test_the_compiled_model_carries_the_armature(exact):
    """The model rebuilt in C++ gives Pinocchio's accelerations for a robot with armature (geared rotors)."""
    robot = exact.with_motors(Motors(rotor_inertia=(1e-4, 2e-4, 3e-4), gear_ratio=(50, 20, 10))).robot
    loop = closed_loop.ClosedLoop(robot)
    native = closed_loop.compiled_loop(robot)
    rng = np.random.default_rng(3)
    for _ in range(20):
        th, v, tau = robot.tree_q(rng.uniform(-np.pi, np.pi, 3)), rng.uniform(-3, 3, 9), rng.uniform(-5, 5, 9)
        expected = pin.constraintDynamics(loop.model, loop.data, th, v, tau, loop.cms, loop.cds, loop.prox)
        np.testing.assert_allclose(native.acceleration(th, v, tau), expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("controller", [42, "exact", np.zeros(3)], ids=["a number", "text", "an array"])
def test_a_controller_that_is_not_a_robot_is_refused(table, controller):
    """A controller that is neither a robot nor an arm is refused in one line naming it."""
    with pytest.raises(SimulationError) as err:
        simulate(table, quintic(LinePath(Q_A, Q_GOAL), 0.3), controller=controller)
    assert_clean_error(err.value, "controller", "Robot", "Arm")
