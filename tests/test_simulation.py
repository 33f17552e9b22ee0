"""Tests of zrm_pin.simulation: the closed-loop tree against the reduced model."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from zrm_pin import TABLE_I, ChoiceError, SimulationError, analytic, simulation
from zrm_pin.model.robot import load_robot
from zrm_pin.planning import LinePath
from zrm_pin.simulation import Gains, closed_loop_acceleration, simulate
from zrm_pin.timing import quintic

from .conftest import random_params

Q_A = np.array([1.75, 2.95, 3.90])


def _on_plane(params, q_start, q_goal):
    """Move q_goal's first angle so that it lies on q_start's reactionless plane."""
    lam = analytic.mass_matrix_diagonal(params) / analytic.mass_matrix_diagonal(params)[0]
    q = np.array(q_goal, dtype=float)
    q[0] = lam @ q_start - lam[1:] @ q[1:]
    return q


class _Coast:
    """A reference moving at constant joint rates (the arm starts with them)."""

    def __init__(self, q0, rate, duration):
        self.q0, self.rate, self.duration = np.asarray(q0), np.asarray(rate), duration

    def sample(self, t):
        t = np.atleast_1d(t)[:, None]
        return self.q0 + self.rate * t, np.broadcast_to(self.rate, (len(t), 3)).copy(), np.zeros((len(t), 3))


@pytest.mark.parametrize("seed", range(4))
def test_closed_loop_accelerations_equal_the_reduced_model(seed):
    """constraintDynamics on the nine-joint tree gives the reduced model's accelerations on random states."""
    rng = np.random.default_rng(seed)
    p = TABLE_I if seed == 0 else random_params(rng)
    robot = load_robot(p)
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, 3)
        qd, tau = rng.uniform(-3, 3, 3), rng.uniform(-5, 5, 3)
        if min(abs(np.sin(q[1] - q[0])), abs(np.sin(q[2] - q[0])), abs(np.sin(q[2] - q[1]))) < 0.05:
            continue  # a flat parallelogram is singular
        np.testing.assert_allclose(closed_loop_acceleration(robot, q, qd, tau),
                                   analytic.forward_dynamics(p, q, qd, tau), atol=1e-8)


def test_reactionless_line_puts_no_moment_on_the_base(exact_params, exact_robot):
    """On the exact design a joint line on the plane gives base moment at noise level, off it a large one."""
    q_off = np.array([1.55, 3.30, 4.20])
    on = simulate(exact_robot, quintic(LinePath(Q_A, _on_plane(exact_params, Q_A, q_off)), 1.5)).summary()
    off = simulate(exact_robot, quintic(LinePath(Q_A, q_off), 1.5)).summary()
    assert on["peak_base_moment"] < 1e-10
    assert off["peak_base_moment"] > 1e-2
    for s in (on, off):  # the CM is fixed by design: no dynamic force whatever the path
        assert s["peak_dynamic_base_force"] < 1e-9
        assert s["max_constraint_violation"] < 1e-12
        assert s["static_base_force"] == pytest.approx(sum(TABLE_I.m) * 9.81)


def test_tracking_starts_and_ends_on_the_reference(exact_robot):
    """The simulated arm follows the quintic from its first to its last point within 1e-5 rad."""
    q_goal = np.array([1.55, 3.30, 4.20])
    res = simulate(exact_robot, quintic(LinePath(Q_A, q_goal), 1.5))
    np.testing.assert_allclose(res.q[0], Q_A, atol=1e-12)
    np.testing.assert_allclose(res.q[-1], q_goal, atol=1e-5)
    assert res.summary()["max_tracking_error"] < 1e-5
    assert res.t[-1] == pytest.approx(1.5)


def test_halving_the_step_does_not_change_the_base_moment(table_robot):
    """The base moment history converges with the step (the figures are about the mechanism)."""
    traj = quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 1.5)
    a = simulate(table_robot, traj, dt=1e-3)
    b = simulate(table_robot, traj, dt=5e-4)
    np.testing.assert_allclose(b.wrench[::2, 5], a.wrench[:, 5], atol=2e-3 * np.abs(a.wrench[:, 5]).max())


def test_long_run_keeps_closures_and_energy():
    """A 60 s passive run of Table I under gravity keeps the loops closed and the energy constant."""
    robot = load_robot(TABLE_I)
    # the whole arm turns at about 1 rad/s; the relative angles drift slowly and stay clear of flat
    res = simulate(robot, _Coast(Q_A, [1.0, 1.004, 0.997], 60.0), dt=2e-3, control=False)
    assert res.closure_violation.max() < 1e-9
    model, data = robot.model, robot.model.createData()
    energy = []
    for q, qd in zip(res.q, res.qd, strict=True):
        th, v = robot.tree_q(q), robot.tree_q(qd)
        energy.append(pin.computeKineticEnergy(model, data, th, v) + pin.computePotentialEnergy(model, data, th))
    energy = np.array(energy)
    assert np.abs(energy - energy[0]).max() < 1e-8 * max(1.0, abs(energy[0]))


def test_torque_cap_is_reported():
    """Capping the motors below what the path needs clips the torque and says by how much."""
    robot = load_robot(dataclasses.replace(TABLE_I, g=0.0))
    traj = quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 1.5)
    free = simulate(robot, traj).summary()
    cap = tuple(0.5 * np.array(free["peak_torque"]))
    capped = simulate(robot, traj, tau_max=cap)
    s = capped.summary()
    assert s["torque_saturated"] and s["torque_excess"] > 0.5
    assert np.all(np.abs(capped.tau) <= np.array(cap) + 1e-12)
    assert s["max_tracking_error"] > free["max_tracking_error"]


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [({"dt": 0.0}, "dt"), ({"dt": np.nan}, "dt"), ({"tau_max": (1.0, -1.0, 1.0)}, "tau_max"),
     ({"t_end": -1.0}, "positive"), ({"gains": None, "tau_max": (1.0, 1.0)}, "tau_max")],
)
def test_bad_simulation_requests_are_refused(table_robot, kwargs, pattern):
    """Bad steps, caps and times raise SimulationError naming the problem."""
    traj = quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 1.5)
    with pytest.raises(SimulationError, match=pattern):
        simulate(table_robot, traj, **kwargs)
    with pytest.raises(SimulationError, match="Kp"):
        Gains(Kp=-1.0)


def test_compiled_loop_is_built():
    """The install built the compiled control loop (a lost compiler step fails here, it is not skipped)."""
    assert simulation.compiled_available()


@pytest.mark.parametrize("seed", range(3))
def test_compiled_model_gives_pinocchios_constraint_dynamics(seed):
    """The model rebuilt in C++ gives pin.constraintDynamics' accelerations on random states and torques."""
    rng = np.random.default_rng(seed)
    robot = load_robot(TABLE_I if seed == 0 else random_params(rng))
    native = simulation.compiled_loop(robot, simulation.BAUMGARTE)
    loop = simulation._ClosedLoop(robot, simulation.BAUMGARTE)
    for _ in range(50):
        th = robot.tree_q(rng.uniform(-np.pi, np.pi, 3)) + rng.normal(0.0, 1e-3, 9)  # off the closures too
        v, tau = rng.uniform(-3, 3, 9), rng.uniform(-5, 5, 9)
        expected = pin.constraintDynamics(loop.model, loop.data, th, v, tau, loop.cms, loop.cds, loop.prox)
        np.testing.assert_allclose(native.acceleration(th, v, tau), expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("kind", ["controlled", "capped", "passive"])
def test_compiled_and_python_loops_give_the_same_run(table_robot, kind):
    """The compiled loop and the Python loop give the same states, torques and base wrench along a run."""
    traj = quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 0.6)
    kwargs = {"capped": {"tau_max": (0.3, 0.2, 0.2)}, "passive": {"control": False}}.get(kind, {})
    a = simulate(table_robot, traj, backend="compiled", **kwargs)
    b = simulate(table_robot, traj, backend="python", **kwargs)
    for field in ("q", "qd", "qdd", "tau", "tau_wanted", "wrench", "closure_violation", "end_effector"):
        np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=0, atol=1e-9, err_msg=field)
    assert a.summary()["torque_saturated"] == (kind == "capped")


def test_a_diverging_run_is_refused_by_both_loops(table_robot):
    """Gains far too high for the step make the run diverge: both loops raise SimulationError saying when."""
    traj = quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 0.5)
    for backend in ("compiled", "python"):
        with pytest.raises(SimulationError, match=r"diverged at t = [0-9.]+ s"):
            simulate(table_robot, traj, gains=Gains(Kp=1e9, Kd=1e5), backend=backend)


def test_unknown_backend_is_refused(table_robot):
    """An unknown backend name raises ChoiceError listing the valid ones."""
    traj = quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 0.5)
    with pytest.raises(ChoiceError, match="python"):
        simulate(table_robot, traj, backend="fortran")
