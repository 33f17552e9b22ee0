"""Tests of zrm_pin.simulation.closed_loop: the closed-loop tree against the reduced model, and both loops."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from zrm_pin import Arm, simulation
from zrm_pin.cases import build_case
from zrm_pin.errors import SimulationError
from zrm_pin.model import analytic
from zrm_pin.model.hardware import Friction
from zrm_pin.model.parameters import TABLE_I
from zrm_pin.model.robot import load_robot
from zrm_pin.planning import LinePath
from zrm_pin.simulation import BAUMGARTE, ClosedLoop, Gains, closed_loop, closed_loop_acceleration, simulate
from zrm_pin.timing import quintic

from ..conftest import random_params
from ..timing.support import assert_clean_error
from .support import Q_A, Q_GOAL, other_fold


class Coast:
    """A reference moving at constant joint rates (the arm starts with them)."""

    def __init__(self, q0, rate, duration):
        self.q0, self.rate, self.duration = np.asarray(q0), np.asarray(rate), duration

    def sample(self, t):
        t = np.atleast_1d(t)[:, None]
        return self.q0 + self.rate * t, np.broadcast_to(self.rate, (len(t), 3)).copy(), np.zeros((len(t), 3))


def energy(robot, res) -> np.ndarray:
    """Kinetic plus potential energy [J] at every sample of a run."""
    model, data = robot.model, robot.model.createData()
    return np.array([pin.computeKineticEnergy(model, data, robot.tree_q(q), robot.tree_q(qd))
                     + pin.computePotentialEnergy(model, data, robot.tree_q(q))
                     for q, qd in zip(res.q, res.qd, strict=True)])


@pytest.fixture(scope="module")
def arms():
    return {"exact": Arm.exact(), "table-i": Arm.table_i()}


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


def test_compiled_loop_is_built():
    """The install built the compiled control loop (a lost compiler step fails here, it is not skipped)."""
    assert simulation.compiled_available()


@pytest.mark.parametrize("seed", range(3))
def test_compiled_model_gives_pinocchios_constraint_dynamics(seed):
    """The model rebuilt in C++ gives pin.constraintDynamics' accelerations on random states and torques."""
    rng = np.random.default_rng(seed)
    robot = load_robot(TABLE_I if seed == 0 else random_params(rng))
    native = simulation.compiled_loop(robot, simulation.BAUMGARTE)
    loop = ClosedLoop(robot, simulation.BAUMGARTE)
    for _ in range(50):
        th = robot.tree_q(rng.uniform(-np.pi, np.pi, 3)) + rng.normal(0.0, 1e-3, 9)  # off the closures too
        v, tau = rng.uniform(-3, 3, 9), rng.uniform(-5, 5, 9)
        expected = pin.constraintDynamics(loop.model, loop.data, th, v, tau, loop.cms, loop.cds, loop.prox)
        np.testing.assert_allclose(native.acceleration(th, v, tau), expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_compiled_solves_two_halves_are_pinocchios_constraint_dynamics_to_the_bit(seed):
    """The compiled solve (Pinocchio's constraintDynamics written out in two halves) gives the accelerations of
    pin::constraintDynamics compiled alike: to the last bit on the same two proximal passes, and to rounding
    where its passes stop by their estimated error, never later than Pinocchio's own loop and never before the
    second pass.

    On random designs and states off the closures, with and without Baumgarte gains.
    """
    rng = np.random.default_rng(seed)
    robot = load_robot(TABLE_I if seed == 0 else random_params(rng))
    for baumgarte in (simulation.BAUMGARTE, (0.0, 0.0)):
        native = closed_loop._native(robot, baumgarte)
        two = closed_loop._native(robot, baumgarte, (1e-12, 1e-12, 2))  # both loops take exactly two passes
        for _ in range(60):
            th = robot.tree_q(rng.uniform(-np.pi, np.pi, 3)) + rng.normal(0.0, 1e-3, 9)
            v, tau = rng.uniform(-3, 3, 9), rng.uniform(-5, 5, 9)
            np.testing.assert_array_equal(two.acceleration(th, v, tau), two.pinocchio_acceleration(th, v, tau))
            a = native.acceleration(th, v, tau)
            passes = native.passes
            expected = native.pinocchio_acceleration(th, v, tau)
            np.testing.assert_allclose(a, expected, rtol=0, atol=1e-14 * np.abs(expected).max())
            assert 2 <= passes <= native.pinocchio_iterations


def _bench_like_run(robot, proximal=closed_loop.PROXIMAL):
    """The compiled loop's run of a 0.4 s line on Table I with friction, with the given proximal settings."""
    loop = ClosedLoop(robot, BAUMGARTE, Friction(coulomb=0.02, viscous=0.003))
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.4)
    t = np.arange(401) * 1e-3
    q_ref, qd_ref, qdd_ref = (np.ascontiguousarray(x) for x in traj.sample(np.minimum(t, traj.duration)))
    return closed_loop._native(robot, BAUMGARTE, proximal).run(
        robot.S, [int(i) for i in loop.motor], q_ref, qd_ref, qdd_ref, 1e-3, 400.0, 40.0, None, True,
        friction=(loop.friction.coulomb, loop.friction.viscous, loop.friction.smoothing))


def test_proximal_settings_change_the_run_by_rounding_only(arms):
    """The proximal passes' stop and mu move a controlled run by rounding only: passes to the end, or mu a hundred
    times smaller or ten thousand times larger, give its angles to 1e-14 rad and torques to 1e-12 N m.

    Every solve of the run is counted once (four per period but the last's), each with at least two passes.
    """
    robot = arms["table-i"].robot
    run = _bench_like_run(robot)
    counts = np.asarray(run["proximal_passes"])
    assert counts.sum() == 4 * 400 + 1 and counts[:2].sum() == 0
    for proximal in ((0.0, 1e-12, 20), (1e-12, 1e-14, 20), (1e-12, 1e-8, 20)):
        other = _bench_like_run(robot, proximal)
        np.testing.assert_allclose(other["theta"], run["theta"], rtol=0, atol=1e-14, err_msg=str(proximal))
        np.testing.assert_allclose(other["tau"], run["tau"], rtol=0, atol=1e-12, err_msg=str(proximal))
    with pytest.raises(ValueError, match="2 passes"):
        closed_loop._native(robot, BAUMGARTE, (1e-12, 1e-12, 1))


def test_compiled_law_from_the_first_solves_passes_is_rnea_on_the_motor_state(arms):
    """The compiled law's torque, taken from the first solve's M and bias forces at the sampled tree state, is
    RNEA's on the sampled motor state (Robot.inverse_dynamics) to rounding, at every control instant of a run."""
    robot = arms["table-i"].robot
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.4)
    res = simulate(robot, traj, backend="compiled")
    q_ref, qd_ref, qdd_ref = traj.sample(np.minimum(res.t, traj.duration))
    g = Gains()
    scale = float(np.abs(res.tau).max())
    assert scale > 0.1
    for k in range(0, len(res.t), 5):
        a_cmd = g.command(q_ref[k], qd_ref[k], qdd_ref[k], res.q[k], res.qd[k])
        np.testing.assert_allclose(res.tau_wanted[k], robot.inverse_dynamics(res.q[k], res.qd[k], a_cmd), rtol=0,
                                   atol=1e-13 * scale)


@pytest.mark.parametrize("kind", ["controlled", "capped", "passive"])
def test_compiled_and_python_loops_give_the_same_run(arms, kind):
    """The compiled loop and the Python loop give the same states, torques and base wrench along a run."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.6)
    kwargs = {"capped": {"tau_max": (0.3, 0.2, 0.2)}, "passive": {"control": False}}.get(kind, {})
    a = simulate(arms["table-i"].robot, traj, backend="compiled", **kwargs)
    b = simulate(arms["table-i"].robot, traj, backend="python", **kwargs)
    for field in ("q", "qd", "qdd", "tau", "tau_wanted", "wrench", "closure_violation", "end_effector"):
        np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=0, atol=1e-9, err_msg=field)
    assert a.summary()["torque_saturated"] == (kind == "capped")


@pytest.mark.parametrize("design", ["table-i", "exact"])
def test_compiled_loops_momentum_rates_are_pinocchios_centroidal_momentum_rates(arms, design):
    """The momentum rates the compiled loop reads from its constraint solve equal Pinocchio's own centroidal pass.

    The loop takes the rate from what constraintDynamics leaves in its data (bias forces, composite inertias)
    instead of calling computeCentroidalMomentumTimeVariation; at every recorded state, with friction on the
    joints and an unbalanced design under gravity, both give the same rate about the same centre of mass.
    """
    arm = arms[design].with_friction(Friction(coulomb=0.02, viscous=0.003))
    robot = arm.robot
    loop = ClosedLoop(robot, BAUMGARTE, arm.friction)
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.4)
    t = np.arange(401) * 1e-3
    q_ref, qd_ref, qdd_ref = (np.ascontiguousarray(x) for x in traj.sample(np.minimum(t, traj.duration)))
    out = closed_loop._native(robot, BAUMGARTE).run(
        robot.S, [int(i) for i in loop.motor], q_ref, qd_ref, qdd_ref, 1e-3, 400.0, 40.0, None, True,
        friction=(loop.friction.coulomb, loop.friction.viscous, loop.friction.smoothing))
    model, data = robot.model, robot.model.createData()
    scale = float(np.abs(out["momentum_rate_angular"]).max() + np.abs(out["momentum_rate_linear"]).max())
    assert scale > 0.0
    for k in range(0, len(t), 7):
        rate = pin.computeCentroidalMomentumTimeVariation(model, data, out["theta"][k], out["v"][k], out["a"][k])
        np.testing.assert_allclose(out["momentum_rate_linear"][k], rate.linear, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(out["momentum_rate_angular"][k], rate.angular, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(out["com"][k], data.com[0], rtol=0, atol=1e-15)


def _textbook_simulation(robot, reference, dt, gains, cap, control, n, substeps=1):
    """The simulation loop as first written (per-call numpy, np.clip), with RK4 on sub-steps, for comparison."""
    loop = ClosedLoop(robot, BAUMGARTE)
    t = np.arange(n + 1) * dt
    q_ref, qd_ref, qdd_ref = (np.asarray(x, dtype=float) for x in reference.sample(np.minimum(t, reference.duration)))
    S = robot.S
    th, v = S @ q_ref[0], S @ qd_ref[0]
    m = loop.motor
    h = dt / substeps
    qs, taus, accs = [], [], []
    for k in range(n + 1):
        q, qd = th[m], v[m]
        if control:
            a_cmd = qdd_ref[k] + gains.Kd * (qd_ref[k] - qd) + gains.Kp * (q_ref[k] - q)
            wanted = robot.inverse_dynamics(q, qd, a_cmd)
        else:
            wanted = np.zeros(3)
        tau = wanted if cap is None else np.clip(wanted, -cap, cap)
        a0 = loop.acceleration(th, v, tau)
        qs.append(q)
        taus.append(tau)
        accs.append(a0[m])
        if k == n:
            break
        for i in range(substeps):
            if i:
                a0 = loop.acceleration(th, v, tau)
            k2v = v + 0.5 * h * a0
            k2a = loop.acceleration(th + 0.5 * h * v, k2v, tau)
            k3v = v + 0.5 * h * k2a
            k3a = loop.acceleration(th + 0.5 * h * k2v, k3v, tau)
            k4v = v + h * k3a
            k4a = loop.acceleration(th + h * k3v, k4v, tau)
            th = th + h / 6.0 * (v + 2 * k2v + 2 * k3v + k4v)
            v = v + h / 6.0 * (a0 + 2 * k2a + 2 * k3a + k4a)
    return np.array(qs), np.array(taus), np.array(accs)


@pytest.mark.parametrize(("design", "cap", "control"), [("exact", None, True), ("table-i", (0.3, 0.1, 0.2), True),
                                                        ("table-i", None, False)])
def test_fast_simulation_loop_equals_the_textbook_loop(arms, design, cap, control):
    """simulate() (the compiled loop) equals a loop written here from Robot.inverse_dynamics and one-call steps."""
    arm = arms[design]
    robot = arm.robot
    ref = build_case("joint", arm).trajectory
    T = 0.3
    res = simulate(robot, ref, t_end=T, tau_max=cap, control=control)
    n = len(res.t) - 1
    q, tau, qdd = _textbook_simulation(robot, ref, 1e-3, Gains(), None if cap is None else np.array(cap), control, n)
    np.testing.assert_allclose(res.q, q, rtol=0, atol=1e-13)
    np.testing.assert_allclose(res.tau, tau, rtol=0, atol=1e-11)
    np.testing.assert_allclose(res.qdd, qdd, rtol=0, atol=1e-9)  # Baumgarte gains amplify 1-ulp state differences


@pytest.mark.parametrize(("design", "cap", "control", "substeps"),
                         [("exact", None, True, 1), ("table-i", (0.3, 0.1, 0.2), True, 1), ("table-i", None, False, 1),
                          ("exact", None, True, 4), ("table-i", (0.3, 0.1, 0.2), True, 3)])
def test_python_loop_is_the_textbook_loop_bit_for_bit(arms, design, cap, control, substeps):
    """The Python loop does the textbook loop's operations in its order: the same run to the last bit."""
    arm = arms[design]
    ref = build_case("joint", arm).trajectory
    res = simulate(arm, ref, t_end=0.2, tau_max=cap, control=control, backend="python", substeps=substeps)
    q, tau, qdd = _textbook_simulation(arm.robot, ref, 1e-3, Gains(), None if cap is None else np.array(cap),
                                       control, len(res.t) - 1, substeps)
    np.testing.assert_array_equal(res.q, q)
    np.testing.assert_array_equal(res.tau, tau)
    np.testing.assert_array_equal(res.qdd, qdd)


def test_substeps_converge_to_the_closed_loop_solution(arms):
    """More RK4 sub-steps per control period approach a fine solution of the same loop at RK4's fourth order."""
    coast = Coast(Q_A, [3.0, 2.0, 3.5], 1.0)  # passive: nothing but the integrator changes between the runs
    arm = other_fold(arms["table-i"])
    q = {s: simulate(arm, coast, dt=0.05, control=False, backend="python", substeps=s).q
         for s in (1, 2, 4, 64)}
    err1, err2, err4 = (float(np.abs(q[s] - q[64]).max()) for s in (1, 2, 4))
    assert err1 > 8 * err2 > 64 * err4 > 0.0  # about 16 times smaller per halving of the sub-step
    auto = simulate(arm, coast, dt=0.05, control=False, substeps=2)  # "auto" runs substeps > 1 in Python
    np.testing.assert_array_equal(auto.q, q[2])


def test_halving_the_step_does_not_change_the_base_moment(arms):
    """The base moment history converges with the step (the figures are about the mechanism)."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 1.5)
    a = simulate(arms["table-i"].robot, traj, dt=1e-3)
    b = simulate(arms["table-i"].robot, traj, dt=5e-4)
    np.testing.assert_allclose(b.wrench[::2, 5], a.wrench[:, 5], atol=2e-3 * np.abs(a.wrench[:, 5]).max())


def test_sixty_second_passive_run_keeps_closures_and_energy(arms):
    """A 60 s passive run of the exact design under gravity stays closed (< 1e-9 m), keeps its energy and coasts."""
    robot = arms["exact"].robot
    # the whole arm turns at about 1 rad/s; the relative angles drift slowly and stay clear of flat
    res = simulate(robot, Coast(Q_A, [1.0, 1.004, 0.997], 60.0), dt=2e-3, control=False)
    assert res.t[-1] == pytest.approx(60.0)
    e = energy(robot, res)
    closure = float(res.closure_violation.max())
    drift = float(np.abs(e - e[0]).max() / abs(e[0]))
    print(f"\n60 s passive run: worst closure violation {closure:.3e} m, relative energy drift {drift:.3e} "
          f"(energy {e[0]:.6f} J)")
    assert closure < 1e-9
    assert np.abs(e - e[0]).max() < 1e-8 * max(1.0, abs(e[0]))
    assert drift < 1e-7
    assert np.all(np.isfinite(res.q)) and np.abs(res.qd[-1] - res.qd[0]).max() < 1e-3  # still coasting


def test_passive_run_under_gravity_work_keeps_closures_and_energy(arms):
    """A passive run of Table I as printed, whose weight does work, keeps the loops closed and the energy constant."""
    robot = arms["table-i"].robot
    res = simulate(robot, Coast(Q_A, [1.0, 1.004, 0.997], 10.0), dt=2e-3, control=False)
    model, data = robot.model, robot.model.createData()
    potential = np.array([pin.computePotentialEnergy(model, data, robot.tree_q(q)) for q in res.q])
    assert np.ptp(potential) > 1e-3  # kinetic and potential energy are exchanged
    e = energy(robot, res)
    assert res.closure_violation.max() < 1e-9
    assert np.abs(e - e[0]).max() < 1e-8 * max(1.0, abs(e[0]))


def _loop_call(fn):
    """Return a call of a control loop (python_loop or compiled_run) on 5 instants, with ``change`` applied."""
    def call(robot, **change):
        loop = ClosedLoop(robot)
        z = np.zeros((5, 3))
        args = {"robot": robot, "loop": loop, "q_ref": np.tile(Q_A, (5, 1)), "qd_ref": z, "qdd_ref": z, "dt": 1e-3,
                "law": None} | change
        if fn is closed_loop.compiled_run:
            args["baumgarte"] = BAUMGARTE
        return fn(**args)
    return call


PY, CPP = _loop_call(closed_loop.python_loop), _loop_call(closed_loop.compiled_run)

#: Bad arguments of the closed loop: (class, what, the call on a robot, words the message must hold).
BAD_LOOP = [
    ("wrong object", "robot 42", lambda r: ClosedLoop(42), ["robot"]),
    ("wrong object", "robot 42 for the accelerations", lambda r: closed_loop_acceleration(None, Q_A, Z3, Z3),
     ["robot"]),
    ("wrong object", "robot 42 for the compiled loop", lambda r: simulation.compiled_loop("robot"), ["robot"]),
    ("wrong object", "another robot's loop", lambda r: PY(r, loop=ClosedLoop(load_robot(TABLE_I))), ["loop"]),
    ("wrong object", "a law that is not one", lambda r: CPP(r, law=Gains()), ["law", "ComputedTorque"]),
    ("wrong shape", "q of 2", lambda r: closed_loop_acceleration(r, np.zeros(2), Z3, Z3), ["q ", "3 values"]),
    ("wrong shape", "a scalar torque", lambda r: closed_loop_acceleration(r, Q_A, Z3, 1.0), ["tau ", "single"]),
    ("wrong shape", "tree angles of 3", lambda r: ClosedLoop(r).acceleration(Z3, np.zeros(9), Z3), ["th ", "9"]),
    ("wrong shape", "one Baumgarte gain", lambda r: ClosedLoop(r, (1.0,)), ["baumgarte"]),
    ("wrong shape", "references of (N, 2)", lambda r: PY(r, q_ref=np.zeros((5, 2))), ["q_ref", "N x 3"]),
    ("wrong shape", "references of two lengths", lambda r: CPP(r, qd_ref=np.zeros((4, 3))), ["qd_ref", "rows"]),
    ("complex", "complex q", lambda r: closed_loop_acceleration(r, Q_A + 1j, Z3, Z3), ["q ", "complex"]),
    ("complex", "complex Baumgarte gain", lambda r: ClosedLoop(r, (1j, 1.0)), ["baumgarte Kp"]),
    ("NaN or infinite", "NaN qd", lambda r: closed_loop_acceleration(r, Q_A, [0, np.nan, 0], Z3), ["qd[1]"]),
    ("NaN or infinite", "NaN torque", lambda r: ClosedLoop(r).acceleration(r.tree_q(Q_A), np.zeros(9),
                                                                            [np.nan] * 3), ["tau_motor[0]"]),
    ("NaN or infinite", "NaN reference", lambda r: PY(r, qdd_ref=np.full((5, 3), np.nan)), ["qdd_ref[0, 0]"]),
    ("NaN or infinite", "NaN dt", lambda r: CPP(r, dt=np.nan), ["dt"]),
    ("text or flag", "Baumgarte gains as text", lambda r: ClosedLoop(r, "25"), ["baumgarte"]),
    ("text or flag", "boolean Baumgarte gain", lambda r: simulation.compiled_loop(r, (True, 1.0)), ["baumgarte"]),
    ("text or flag", "float sub-steps", lambda r: PY(r, substeps=1.5), ["substeps"]),
    ("out of range", "negative Baumgarte gain", lambda r: ClosedLoop(r, (1.0, -1.0)), ["baumgarte", ">= 0"]),
    ("out of range", "zero dt", lambda r: PY(r, dt=0.0), ["dt"]),
]

Z3 = np.zeros(3)


@pytest.mark.parametrize(("kind", "what", "call", "words"), BAD_LOOP, ids=[f"{k}: {w}" for k, w, *_ in BAD_LOOP])
def test_bad_closed_loop_inputs_are_refused_in_one_line(arms, kind, what, call, words):
    """The constrained dynamics and both control loops refuse bad arguments, naming them, never giving NaN."""
    with pytest.raises(SimulationError) as err:
        call(arms["exact"].robot)
    assert_clean_error(err.value, *words)


def test_an_arm_stands_for_its_robot_in_the_loop_functions(arms):
    """closed_loop_acceleration, ClosedLoop and compiled_loop take an arm as its robot, with the same results."""
    arm = arms["table-i"]
    qd, tau = np.array([0.3, -0.2, 0.1]), np.array([0.2, 0.1, -0.3])
    np.testing.assert_array_equal(closed_loop_acceleration(arm, Q_A, qd, tau),
                                  closed_loop_acceleration(arm.robot, Q_A, qd, tau))
    th, v9 = arm.robot.tree_q(Q_A), arm.robot.tree_q(qd)
    np.testing.assert_array_equal(simulation.compiled_loop(arm).acceleration(th, v9, np.zeros(9)),
                                  simulation.compiled_loop(arm.robot).acceleration(th, v9, np.zeros(9)))


def test_the_loop_built_on_the_robot_itself_equals_the_loop_built_on_its_arm(arms):
    """ClosedLoop._on(robot), the simulation's own door, gives the loop ClosedLoop(arm) gives, to the bit."""
    arm = arms["table-i"].with_friction(Friction(coulomb=0.02, viscous=0.003))
    th, v = arm.robot.tree_q(Q_A), arm.robot.tree_q(np.array([0.3, -0.2, 0.1]))
    tau = np.array([0.2, 0.1, -0.3])
    door = ClosedLoop(arm, BAUMGARTE, arm.friction, 1e-2)
    inner = ClosedLoop._on(arm.robot, BAUMGARTE, arm.friction, 1e-2)
    np.testing.assert_array_equal(door.acceleration(th, v, tau), inner.acceleration(th, v, tau))
    assert inner.model is arm.robot.model and inner.baumgarte == door.baumgarte
    np.testing.assert_array_equal(inner.friction.coulomb, door.friction.coulomb)


def test_the_loops_take_the_robot_itself_and_refuse_an_arm(arms):
    """python_loop and compiled_run take the robot their caller unwrapped: an arm is refused, naming its robot."""
    arm = arms["exact"]
    z = np.zeros((5, 3))
    for fn, more in ((closed_loop.python_loop, {}), (closed_loop.compiled_run, {"baumgarte": BAUMGARTE})):
        with pytest.raises(SimulationError) as err:
            fn(arm, ClosedLoop(arm), np.tile(Q_A, (5, 1)), z, z, 1e-3, None, **more)
        assert_clean_error(err.value, "robot is a Arm", ".robot")
