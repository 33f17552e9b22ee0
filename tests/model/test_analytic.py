"""Tests of zrm_pin.analytic against the Pinocchio model (two independent computations)."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import TABLE_I, analytic
from zrm_pin.model.design import solve_balance
from zrm_pin.model.robot import load_robot

from ..conftest import random_params

N_STATES = 300


def _states(rng, n=N_STATES):
    return (rng.uniform(-np.pi, np.pi, (n, 3)), rng.uniform(-5, 5, (n, 3)), rng.uniform(-20, 20, (n, 3)))


def _compare(p, robot, rng):
    for q, qd, qdd in zip(*_states(rng), strict=True):
        np.testing.assert_allclose(robot.mass_matrix(q), analytic.mass_matrix(p, q), rtol=0, atol=1e-10)
        np.testing.assert_allclose(robot.gravity(q), analytic.gravity(p, q), rtol=0, atol=1e-10)
        np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd), analytic.inverse_dynamics(p, q, qd, qdd),
                                   rtol=0, atol=1e-10)
        # V alone: inverse dynamics at zero acceleration without gravity is H*0 + V
        np.testing.assert_allclose(robot.inverse_dynamics(q, qd, np.zeros(3)) - robot.gravity(q),
                                   analytic.coriolis(p, q, qd), rtol=0, atol=1e-10)


def test_appendix_matches_pinocchio_on_table_i(table_robot):
    """H, V and G of Appendix A (corrected) equal CRBA/RNEA on the URDF tree to 1e-10 on random states."""
    _compare(TABLE_I, table_robot, np.random.default_rng(10))


@pytest.mark.parametrize("seed", range(8))
def test_appendix_matches_pinocchio_on_random_designs(seed):
    """The agreement holds for randomly drawn masses, lengths, inertias and CMs, not only Table I."""
    rng = np.random.default_rng(100 + seed)
    p = random_params(rng)
    _compare(p, load_robot(p), rng)


def test_printed_v2_is_wrong(table_robot):
    """Appendix A's printed v2 disagrees with Pinocchio, by exactly the erratum term."""
    q, qd = np.array([0.3, 1.7, 2.9]), np.array([0.5, -1.0, 2.0])
    pin_v = table_robot.inverse_dynamics(q, qd, np.zeros(3)) - table_robot.gravity(q)
    printed = analytic.coriolis_as_printed(TABLE_I, q, qd)
    m9, l5, lc9 = TABLE_I.m[8], TABLE_I.l[4], TABLE_I.lc[8]
    np.testing.assert_allclose(pin_v[[0, 2]], printed[[0, 2]], atol=1e-12)
    np.testing.assert_allclose(printed[1] - pin_v[1], -2 * m9 * l5 * lc9 * np.sin(q[1] - q[2]) * qd[2] ** 2,
                               atol=1e-12)


def test_forward_dynamics_inverts_inverse_dynamics():
    """Forward dynamics of the torques from inverse dynamics returns the accelerations."""
    rng = np.random.default_rng(11)
    for q, qd, qdd in zip(*_states(rng, 50), strict=True):
        tau = analytic.inverse_dynamics(TABLE_I, q, qd, qdd)
        np.testing.assert_allclose(analytic.forward_dynamics(TABLE_I, q, qd, tau), qdd, atol=1e-9)


def test_diagonal_is_constant():
    """The diagonal of H does not depend on q (Eq. A1)."""
    rng = np.random.default_rng(12)
    d = analytic.mass_matrix_diagonal(TABLE_I)
    for q in rng.uniform(-np.pi, np.pi, (20, 3)):
        np.testing.assert_array_equal(np.diag(analytic.mass_matrix(TABLE_I, q)), d)


def test_batch_inverse_dynamics_equals_the_per_state_call():
    """The vectorized inverse dynamics equals the per-state call on random states (1e-13 N m)."""
    rng = np.random.default_rng(4)
    for params in (TABLE_I, solve_balance(TABLE_I, near=TABLE_I.lc)):
        f = analytic.InverseDynamicsFunction(params)
        q, qd, qdd = rng.uniform(-3, 3, (3, 100, 3))
        per_state = np.array([f(a, b, c) for a, b, c in zip(q, qd, qdd, strict=True)])
        np.testing.assert_allclose(f.batch(q, qd, qdd), per_state, rtol=0, atol=1e-13)


def test_payload_and_rotor_terms_equal_euler_lagrange_by_sympy():
    """The hand-written payload and rotor terms equal Euler-Lagrange (sympy) on their energy, and so does the momentum.

    T = m |r'|^2 / 2 + J q3'^2 / 2 + sum_k J_k (N_k q_k')^2 / 2 and V = m g r_y, with r = E + R(q3) offset; the
    angular momentum about the axis is m (r x r')_z + J q3' + sum_k J_k N_k q_k'.
    """
    sp = pytest.importorskip("sympy")
    from zrm_pin.model.hardware import Motors, Payload

    t = sp.symbols("t")
    q = [sp.Function(f"q{i}")(t) for i in (1, 2, 3)]
    m, J, g, ox, oy, l1, l5, l9 = sp.symbols("m J g ox oy l1 l5 l9")
    Jr, Nr = sp.symbols("J1:4"), sp.symbols("N1:4")

    def e(a):
        return sp.Matrix([sp.cos(a), sp.sin(a)])

    rot = sp.Matrix([[sp.cos(q[2]), -sp.sin(q[2])], [sp.sin(q[2]), sp.cos(q[2])]])
    r = l1 * e(q[0]) - l5 * e(q[1]) + rot * sp.Matrix([ox - l9, oy])
    rd = r.diff(t)
    qd = [qi.diff(t) for qi in q]
    T = m * (rd.T * rd)[0] / 2 + J * qd[2] ** 2 / 2 + sum(Jr[k] * (Nr[k] * qd[k]) ** 2 / 2 for k in range(3))
    L = T - m * g * r[1]
    tau = [sp.diff(L.diff(qd[i]), t) - L.diff(q[i]) for i in range(3)]
    momentum = m * (r[0] * rd[1] - r[1] * rd[0]) + J * qd[2] + sum(Jr[k] * Nr[k] * qd[k] for k in range(3))
    Q, QD, QDD = sp.symbols("Q1:4"), sp.symbols("QD1:4"), sp.symbols("QDD1:4")
    subs = {qi.diff(t, 2): a for qi, a in zip(q, QDD, strict=True)}
    subs |= {qi.diff(t): a for qi, a in zip(q, QD, strict=True)}
    subs |= {qi: a for qi, a in zip(q, Q, strict=True)}
    args = (*Q, *QD, *QDD, m, J, g, ox, oy, l1, l5, l9, *Jr, *Nr)
    f_tau = sp.lambdify(args, [x.subs(subs) for x in tau])
    f_mom = sp.lambdify(args, momentum.subs(subs))

    rng = np.random.default_rng(30)
    for _ in range(5):
        p = random_params(rng)
        payload = Payload(float(rng.uniform(0.1, 2)), float(rng.uniform(0, 0.01)), tuple(rng.uniform(-0.1, 0.1, 2)))
        motors = Motors(tuple(rng.uniform(1e-6, 1e-3, 3)), tuple(rng.uniform(0.5, 100, 3)))
        consts = (payload.mass, payload.inertia, p.g, *payload.offset, p.l[0], p.l[4], p.l[8], *motors.rotor_inertia,
                  *motors.gear_ratio)
        for q_, qd_, qdd_ in zip(*_states(rng, 20), strict=True):
            want = np.array(f_tau(*q_, *qd_, *qdd_, *consts), dtype=float)
            got = (analytic.inverse_dynamics(p, q_, qd_, qdd_, payload, motors)
                   - analytic.inverse_dynamics(p, q_, qd_, qdd_))
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-10)
            mom = (analytic.momentum_row(p, q_, payload, motors) - analytic.momentum_row(p, q_)) @ qd_
            assert mom == pytest.approx(float(f_mom(*q_, *qd_, *qdd_, *consts)), rel=1e-12, abs=1e-12)


def test_the_links_momentum_is_the_sum_of_the_columns_of_h():
    """Without hardware the momentum row is 1^T H(q); on the exact design, the constant diagonal [h11, h22, h33]."""
    rng = np.random.default_rng(31)
    exact = solve_balance(TABLE_I, near=TABLE_I.lc)
    for q in rng.uniform(-np.pi, np.pi, (20, 3)):
        np.testing.assert_allclose(analytic.momentum_row(TABLE_I, q), analytic.mass_matrix(TABLE_I, q).sum(axis=0),
                                   rtol=1e-15)
        np.testing.assert_allclose(analytic.momentum_row(exact, q), analytic.mass_matrix_diagonal(exact), rtol=1e-12)
