"""Tests of zrm_pin.timing._toppra_backend: its toppra subclasses and its solve against stock toppra."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.model.analytic import InverseDynamicsFunction
from zrm_pin.timing._inputs import _checked_inverse_dynamics
from zrm_pin.timing._toppra_backend import _batch_torque_constraint, _seidel_toppra, _solve, _toppra_path

from .support import UNBALANCED, WavyPath, idyn, random_lines


def _toppra_cases():
    """Yield (constraints factory, path, grid) triples covering torque, velocity and infeasible problems."""
    import toppra.constraint as tconstraint

    inv = _checked_inverse_dynamics(InverseDynamicsFunction(UNBALANCED))
    interp = tconstraint.DiscretizationType.Interpolation

    def torque(lim, batch=True):
        kind = _batch_torque_constraint() if batch else tconstraint.JointTorqueConstraint
        return lambda: [kind(inv, np.column_stack([-np.asarray(lim), lim]), np.zeros(3),
                             discretization_scheme=interp)]

    def with_velocity(lim, vel):
        return lambda: torque(lim)() + [tconstraint.JointVelocityConstraint(np.column_stack([-vel, vel]))]

    wavy = _toppra_path(WavyPath([0.3, 1.0, -0.5], [1.0, 0.2, 0.4], [0.4, -0.3, 0.2], 9.0))
    for path, tau in random_lines(seed=21, count=3):
        tau = tau + np.array([20.0, 0.0, 0.0])
        yield torque(tau), _toppra_path(path), 31
        yield torque(tau, batch=False), _toppra_path(path), 11
        yield with_velocity(tau, np.array([0.3, 0.2, 0.4])), _toppra_path(path), 51
    yield torque([22.0, 1.5, 1.0]), wavy, 21
    yield torque([22.0, 1.5, 1.0]), wavy, 201
    yield torque([1e-3, 1.0, 1.0]), wavy, 21  # cannot hold the arm: no timing


def test_seidel_toppra_equals_toppra():
    """time_optimal's TOPPRA, built without the solver search, gives stock toppra's results bit for bit."""
    import toppra.algorithm as talgo

    failures = 0
    for make, path, n in _toppra_cases():
        grid = np.linspace(0.0, 1.0, n)
        ref = talgo.TOPPRA(make(), path, gridpoints=grid, solver_wrapper="seidel",
                           parametrizer="ParametrizeConstAccel")
        ours = _seidel_toppra()(make(), path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        out_ref, out_ours = ref.compute_trajectory(0.0, 0.0), ours.compute_trajectory(0.0, 0.0)
        assert ours.problem_data.return_code == ref.problem_data.return_code
        assert (out_ref is None) == (out_ours is None)
        if out_ref is None:
            failures += 1
            continue
        np.testing.assert_array_equal(ours.problem_data.K, ref.problem_data.K)
        np.testing.assert_array_equal(ours.problem_data.sd_vec, ref.problem_data.sd_vec)
        np.testing.assert_array_equal(ours.problem_data.sdd_vec, ref.problem_data.sdd_vec)
        assert out_ours.duration == out_ref.duration
        np.testing.assert_array_equal(ours.compute_controllable_sets(0.1, 0.2), ref.compute_controllable_sets(0.1, 0.2))
    assert failures == 1  # the infeasible case failed in both


@pytest.mark.parametrize("batched", [True, False], ids=["batch", "per-state"])
def test_solve_returns_stock_toppras_path_velocities(batched):
    """_solve's path velocities and return codes are stock toppra's with the same constraint, solved or failed."""
    import toppra.algorithm as talgo
    import toppra.constraint as tconstraint

    inv = _checked_inverse_dynamics(InverseDynamicsFunction(UNBALANCED) if batched else idyn(UNBALANCED))
    kind = _batch_torque_constraint() if batched else tconstraint.JointTorqueConstraint
    interp = tconstraint.DiscretizationType.Interpolation
    path = _toppra_path(WavyPath([0.3, 1.0, -0.5], [1.0, 0.2, 0.4], [0.4, -0.3, 0.2], 9.0))
    grid = np.linspace(0.0, 1.0, 41)
    failures = 0
    for tau, vel in ((np.array([22.0, 1.5, 1.0]), None), (np.array([22.0, 1.5, 1.0]), np.array([0.3, 0.2, 0.4])),
                     (np.array([1e-3, 1.0, 1.0]), None)):
        constraints = [kind(inv, np.column_stack([-tau, tau]), np.zeros(3), discretization_scheme=interp)]
        if vel is not None:
            constraints.append(tconstraint.JointVelocityConstraint(np.column_stack([-vel, vel])))
        ref = talgo.TOPPRA(constraints, path, gridpoints=grid, solver_wrapper="seidel",
                           parametrizer="ParametrizeConstAccel")
        out_ref = ref.compute_trajectory(0.0, 0.0)
        ours = _solve(path, inv, tau, vel, grid)
        assert ours.return_code == ref.problem_data.return_code
        if out_ref is None:
            assert ours.output is None and ours.sd is None
            failures += 1
            continue
        np.testing.assert_array_equal(ours.sd, ref.problem_data.sd_vec)
        assert ours.output.duration == out_ref.duration
    assert failures == 1  # the arm cannot be held with 1e-3 N m


def test_adapter_follows_the_path():
    """_toppra_path's adapter evaluates the wrapped path (q, dq/ds, d2q/ds2) over s in [0, 1] with 3 DOF."""
    wavy = WavyPath([0.3, 1.0, -0.5], [1.0, 0.2, 0.4], [0.4, -0.3, 0.2], 9.0)
    adapter = _toppra_path(wavy)
    s = np.linspace(0.0, 1.0, 7)
    assert adapter.dof == 3
    np.testing.assert_array_equal(adapter.path_interval, [0.0, 1.0])
    for order, method in ((0, adapter.eval), (1, adapter.evald), (2, adapter.evaldd)):
        np.testing.assert_array_equal(method(s), wavy(s, order))
