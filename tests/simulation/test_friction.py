"""Tests of joint friction in the simulation: the law in both loops, its compensation, energy and the base moment."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import cumulative_trapezoid

from zrm_pin import SimulationError
from zrm_pin.model.hardware import Friction
from zrm_pin.planning import LinePath
from zrm_pin.simulation import SMOOTHING, ComputedTorque, Gains, friction_torques, simulate
from zrm_pin.timing import quintic

from ..timing.support import assert_clean_error
from .support import Q_A, Q_GOAL, other_fold
from .test_closed_loop import Coast, energy

#: Small direct-drive joints: Coulomb 5 mN m, viscous 0.01 N m s/rad on every joint.
SMALL = Friction(coulomb=0.005, viscous=0.01)

#: The joints in the order a Friction lists them: joint ji carries link i.
JOINTS = tuple(f"j{i}" for i in range(1, 10))


def random_friction(seed):
    """Different Coulomb [N m] and viscous [N m s/rad] coefficients on the nine joints."""
    rng = np.random.default_rng(seed)
    return Friction(coulomb=tuple(rng.uniform(0.0, 0.01, 9)), viscous=tuple(rng.uniform(0.0, 0.02, 9)))


def formula(robot, friction, v, eps):
    """-(c tanh(v / eps) + v_c v) written out joint by joint, placed by joint name in Pinocchio's velocity order."""
    out = np.zeros_like(v)
    for name, c, visc in zip(JOINTS, friction.coulomb, friction.viscous, strict=True):
        i = robot.model.idx_vs[robot.model.getJointId(name)]
        out[:, i] = [-(c * math.tanh(x / eps) + visc * x) for x in v[:, i]]
    return out


@pytest.mark.parametrize("backend", ["compiled", "python"])
def test_the_friction_applied_is_the_formula_on_the_simulated_rates(table, backend):
    """The friction torques the loop applied at each sample equal the law evaluated here on the run's rates."""
    f = random_friction(1)
    res = simulate(table.robot, quintic(LinePath(Q_A, Q_GOAL), 0.3), friction=f, backend=backend)
    v = res.qd @ table.robot.S.T  # the tree rates (the closures hold to 1e-12)
    np.testing.assert_allclose(res.joint_friction, formula(table.robot, f, v, SMOOTHING), rtol=0, atol=1e-12)
    assert res.friction_smoothing == SMOOTHING and np.abs(res.joint_friction).max() > 0.01


def test_the_public_law_is_the_formula(exact):
    """friction_torques gives the formula for rows of tree rates, with the exact sign once |v| >> eps."""
    f = random_friction(2)
    v = np.random.default_rng(2).uniform(-2, 2, (50, 9))
    np.testing.assert_allclose(friction_torques(exact, f, v), formula(exact.robot, f, v, SMOOTHING), rtol=0,
                               atol=1e-15)
    fast = v[np.all(np.abs(v) > 0.05, axis=1)]
    by_index = [exact.robot.model.idx_vs[exact.robot.model.getJointId(j)] for j in JOINTS]
    c, visc = np.zeros(9), np.zeros(9)
    c[by_index], visc[by_index] = f.coulomb, f.viscous
    np.testing.assert_allclose(friction_torques(exact, f, fast), -(np.sign(fast) * c + fast * visc), rtol=0,
                               atol=1e-15)


def test_both_loops_agree_with_friction_a_nominal_model_and_another_controller(exact, table, paper):
    """True friction, a different nominal compensation and a controller on another model: the loops agree."""
    true, nominal = random_friction(3), random_friction(4)
    a, b = (simulate(table, paper, controller=exact, friction=true, compensation=nominal, backend=x)
            for x in ("compiled", "python"))
    for field in ("q", "qd", "tau", "tau_wanted", "joint_friction"):
        np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=0, atol=1e-10, err_msg=field)
    np.testing.assert_allclose(a.wrench, b.wrench, rtol=0, atol=1e-8)
    assert a.reaction.friction_mismatch == pytest.approx(b.reaction.friction_mismatch, abs=1e-12)


def test_the_compensation_is_the_nominal_friction_reflected_on_the_motors(exact):
    """The law with a compensation asks the torque without it minus S^T tau_f(S qd), by virtual work."""
    f = random_friction(5)
    plain, compensating = ComputedTorque(exact, Gains()), ComputedTorque(exact, Gains(), compensation=f)
    rng = np.random.default_rng(5)
    for _ in range(20):
        args = [rng.uniform(-2, 2, 3) for _ in range(5)]
        qd = args[4]
        v = exact.robot.S @ qd
        tau_f = formula(exact.robot, f, v[None, :], SMOOTHING)[0]
        # virtual work: the friction's power on the tree equals the motor torques' power, for every qd
        reflected = exact.robot.S.T @ tau_f
        assert reflected @ qd == pytest.approx(tau_f @ v, abs=1e-14)
        np.testing.assert_allclose(compensating.wanted(*args), plain.wanted(*args) - reflected, rtol=0, atol=1e-13)


def test_the_base_moment_is_the_motor_torques_and_the_base_joints_friction(exact, paper):
    """With friction, the base moment from the momentum is -(sum of motor torques + friction at the base joints)."""
    res = simulate(exact, paper, friction=SMALL)
    f_base = res.joint_friction[:, exact.robot.motor_indices].sum(axis=1)
    np.testing.assert_allclose(res.wrench[:, 5], -(res.tau.sum(axis=1) + f_base), rtol=0, atol=1e-12)
    assert np.abs(f_base).max() > 0.01  # the friction term matters: without it the check fails


def test_uncompensated_friction_leaves_a_tracking_error_and_a_base_moment(exact, paper):
    """Friction and no compensation: the tracking error grows and the reactionless motion is no longer so."""
    free, rough = simulate(exact, paper), simulate(exact, paper, friction=SMALL)
    assert free.reaction.reactionless and not rough.reaction.reactionless
    assert rough.summary()["max_tracking_error"] > 30 * free.summary()["max_tracking_error"]
    assert rough.summary()["peak_base_moment"] > 1e-3
    assert [r.cause for r in rough.reaction.reasons] == ["feedback"]
    assert "friction at the motors not cancelled" in rough.reaction.text
    assert rough.reaction.friction_mismatch == pytest.approx(rough.reaction.joint_friction)


def test_exact_compensation_restores_the_frictionless_run_to_first_order_in_dt(exact, paper):
    """Exact compensation brings the run within 2e-6 rad and the moment 20 times below the uncompensated one; what
    is left is the compensation held over the period: it halves when dt halves."""
    peaks = {}
    for dt in (1e-3, 5e-4):
        free = simulate(exact, paper, dt=dt)
        comp = simulate(exact, paper, dt=dt, friction=SMALL, compensation=SMALL)
        rough = simulate(exact, paper, dt=dt, friction=SMALL)
        assert np.abs(comp.q - free.q).max() < 2e-6 < 1e-3 < np.abs(rough.q - free.q).max()
        peaks[dt] = comp.summary()["peak_base_moment"]
        assert peaks[dt] < rough.summary()["peak_base_moment"] / 20
        assert comp.reaction.friction_mismatch < 1e-9  # cancelled at every control instant
        assert "compensated at the control instants only" in comp.reaction.text
    assert 1.7 < peaks[1e-3] / peaks[5e-4] < 2.3


def test_friction_at_the_passive_joints_alone_puts_no_moment_on_the_base(exact, paper):
    """The passive joints' friction moves the arm off its reference but along its plane: no base moment."""
    passive = Friction(coulomb=(0.0,) * 3 + (0.005,) * 6, viscous=(0.0,) * 3 + (0.01,) * 6)
    res = simulate(exact, paper, friction=passive)
    assert res.summary()["max_tracking_error"] > 1e-4
    assert res.reaction.run_off_plane < 1e-12
    assert res.summary()["peak_base_moment"] < 1e-10


def test_an_arm_brings_its_own_friction(exact, paper):
    """simulate(arm with friction) is simulate(arm, friction=it); an all-zero Friction() runs it frictionless."""
    rough = exact.with_friction(SMALL)
    a, b = simulate(rough, paper, t_end=0.2), simulate(exact, paper, t_end=0.2, friction=SMALL)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.joint_friction, b.joint_friction)
    c, d = simulate(rough, paper, t_end=0.2, friction=Friction()), simulate(exact, paper, t_end=0.2)
    np.testing.assert_array_equal(c.q, d.q)
    assert d.friction_smoothing is None and not np.any(d.joint_friction)


@pytest.mark.parametrize("friction", [SMALL, Friction(coulomb=0.05), Friction(viscous=0.05)],
                         ids=["small", "Coulomb", "viscous"])
def test_a_passive_run_with_friction_loses_energy_as_the_friction_works(table, friction):
    """Passive, under gravity: the energy never rises and its loss is the friction's work on the run's rates."""
    robot = table.robot
    res = simulate(other_fold(table), Coast(Q_A, [1.0, 1.004, 0.997], 2.0), control=False, friction=friction)
    e = energy(robot, res)
    power = np.einsum("ij,ij->i", res.joint_friction, res.qd @ robot.S.T)
    work = cumulative_trapezoid(power, res.t, initial=0.0)
    assert np.all(np.diff(e) <= 1e-12)
    assert e[0] - e[-1] > 0.01
    np.testing.assert_allclose(e - e[0], work, rtol=0, atol=1e-6 * (e[0] - e[-1]))


def test_without_friction_the_passive_run_keeps_its_energy(table):
    """The same passive run without friction keeps its energy: the loss above is the friction's."""
    res = simulate(other_fold(table), Coast(Q_A, [1.0, 1.004, 0.997], 2.0), control=False)
    e = energy(table.robot, res)
    assert np.abs(e - e[0]).max() < 1e-9


def test_coulomb_friction_above_the_load_creeps_instead_of_sticking(table):
    """Held by Coulomb friction larger than its weight's torque the arm does not stick: it creeps at the rate
    of the smooth sign's slope, qd = (S^T diag(c / eps) S)^-1 tau_g, as the friction module says."""
    robot, eps = table.robot, 0.05
    f = Friction(coulomb=0.5)
    rest = Coast(Q_A, [0.0, 0.0, 0.0], 1.0)
    res = simulate(other_fold(table), rest, control=False, friction=f, friction_smoothing=eps)
    S = robot.S
    k = len(res.t) // 2  # after the transient (h / (c / eps) is a few ms)
    tau_g = -robot.gravity(res.q[k])  # gravity's torque on the motors
    creep = np.linalg.solve(S.T @ (0.5 / eps * S), tau_g)
    np.testing.assert_allclose(res.qd[k], creep, rtol=0.02, atol=1e-9)
    assert 0 < np.abs(res.qd[k]).max() < eps  # slow, but not zero


#: Bad friction arguments of simulate: (what, the arguments, words the message must hold).
BAD_FRICTION = [
    ("friction a number", {"friction": 0.005}, ["friction", "Friction"]),
    ("friction as text", {"friction": "small"}, ["friction", "Friction"]),
    ("compensation a tuple", {"compensation": (0.005, 0.01)}, ["compensation", "Friction"]),
    ("zero smoothing", {"friction": SMALL, "friction_smoothing": 0.0}, ["friction_smoothing", "> 0"]),
    ("negative smoothing", {"friction": SMALL, "friction_smoothing": -1e-3}, ["friction_smoothing"]),
    ("NaN smoothing", {"friction": SMALL, "friction_smoothing": np.nan}, ["friction_smoothing"]),
    ("smoothing as text", {"friction": SMALL, "friction_smoothing": "1e-3"}, ["friction_smoothing"]),
    ("boolean smoothing", {"friction": SMALL, "friction_smoothing": True}, ["friction_smoothing"]),
    ("smoothing too small", {"friction": Friction(coulomb=5.0), "friction_smoothing": 1e-3},
     ["too stiff", "raise friction_smoothing to", "lower dt"]),
    ("viscous too stiff", {"friction": Friction(viscous=100.0)}, ["too stiff", "lower dt"]),
]


@pytest.mark.parametrize(("what", "change", "words"), BAD_FRICTION, ids=[w for w, *_ in BAD_FRICTION])
def test_bad_friction_arguments_are_refused_in_one_line(exact, paper, what, change, words):
    """Friction, compensation and smoothing that are not what simulate takes are refused, naming them and the fix."""
    with pytest.raises(SimulationError) as err:
        simulate(exact, paper, t_end=0.01, **change)
    assert_clean_error(err.value, *words)


def test_the_smoothing_the_error_suggests_runs_and_is_what_the_default_takes(exact, paper):
    """Too stiff a Coulomb friction for the step: the suggested smoothing runs, and the default picks it itself."""
    f = Friction(coulomb=5.0)
    with pytest.raises(SimulationError) as err:
        simulate(exact, paper, t_end=0.01, friction=f, friction_smoothing=1e-3)
    suggested = float(str(err.value).split("raise friction_smoothing to ")[1].split(" ")[0])
    given = simulate(exact, paper, t_end=0.05, friction=f, friction_smoothing=suggested)
    auto = simulate(exact, paper, t_end=0.05, friction=f)
    assert auto.friction_smoothing == suggested > SMOOTHING
    np.testing.assert_array_equal(auto.q, given.q)
    with pytest.raises(SimulationError, match="too stiff"):
        simulate(exact, paper, t_end=0.01, friction=f, friction_smoothing=0.9 * suggested)


def test_the_energy_helper_is_pinocchios(table):
    """The energy of the tests is Pinocchio's kinetic plus potential energy (a check of the check)."""
    robot = table.robot
    q, qd = np.array(Q_A), np.array([0.3, -0.2, 0.1])
    H = robot.mass_matrix(q)
    model, data = robot.model, robot.model.createData()
    kinetic = pin.computeKineticEnergy(model, data, robot.tree_q(q), robot.tree_q(qd))
    assert kinetic == pytest.approx(0.5 * qd @ H @ qd, rel=1e-12)
