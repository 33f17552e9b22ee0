"""Tests of zrm_pin.timing.trajectory: the time scalings and q(t) = path(s(t))."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.errors import TimingError
from zrm_pin.model.analytic import gravity_coefficients, mass_matrix, mass_matrix_diagonal
from zrm_pin.model.parameters import TABLE_I
from zrm_pin.planning import LinePath
from zrm_pin.timing import ConstAccelScaling, QuinticScaling, Trajectory, quintic, sampled_torques, time_optimal

from .support import assert_clean_error, exact_design, idyn


def test_base_moment_zero_on_plane():
    """Along any timing of a line on the reactionless plane the exact design's base moment is ~0."""
    params = exact_design(TABLE_I)
    assert np.max(np.abs(gravity_coefficients(params))) < 1e-12
    H = mass_matrix(params, [0.3, 1.1, 2.5])
    assert np.max(np.abs(H - np.diag(np.diag(H)))) < 1e-12
    h = mass_matrix_diagonal(params)
    lam = np.array([1.0, h[1] / h[0], h[2] / h[0]])
    inv = idyn(params)
    rng = np.random.default_rng(2)
    for _ in range(2):
        q0 = rng.uniform(-np.pi, np.pi, 3)
        d = rng.normal(size=3)
        d -= lam * (lam @ d) / (lam @ lam)  # in the plane lam . q = b
        path = LinePath(q0, q0 + 1.2 * d / np.linalg.norm(d))
        b = lam @ q0
        for traj in (quintic(path, 1.5), time_optimal(path, [2.0, 0.5, 0.5], inv)):
            t, tau = sampled_torques(traj, inv, n=2001)
            q, _, _ = traj.sample(t)
            assert np.max(np.abs(q @ lam - b)) < 1e-12
            assert np.max(np.abs(tau.sum(axis=1))) < 1e-10 * np.max(np.abs(tau))


def test_trajectory_is_exported_type():
    """quintic and time_optimal both return Trajectory objects with the duration of their scaling."""
    path = LinePath([0, 1, 2], [1, 0, 2])
    for traj in (quintic(path, 2.0), time_optimal(path, [1.0, 1.0, 1.0], idyn(TABLE_I), grid_points=21)):
        assert isinstance(traj, Trajectory)
        assert traj.duration == traj.scaling.duration > 0


def test_custom_trajectory_defaults():
    """A trajectory built from a path and a scaling alone is labelled "custom" and has no report."""
    traj = Trajectory(LinePath([0, 1, 2], [1, 0, 2]), QuinticScaling(1.0))
    assert traj.kind == "custom"
    assert traj.report is None and traj.toppra_trajectory is None
    assert not hasattr(traj, "info")


def test_const_accel_scaling_passes_its_grid():
    """ConstAccelScaling reaches each grid point at its grid time with its velocity, at constant acceleration."""
    grid = np.array([0.0, 0.2, 0.5, 1.0])
    sd = np.array([0.0, 1.0, 1.5, 0.0])
    scaling = ConstAccelScaling(grid, sd)
    s, v, a = scaling.evaluate(scaling.t_grid)
    np.testing.assert_allclose(s, grid, atol=1e-15)
    np.testing.assert_allclose(v, sd, atol=1e-15)
    assert scaling.duration == scaling.t_grid[-1] > 0
    mid = 0.5 * (scaling.t_grid[:-1] + scaling.t_grid[1:])
    np.testing.assert_array_equal(scaling.evaluate(mid)[2], scaling.u)
    np.testing.assert_allclose(scaling.u, 0.5 * np.diff(sd**2) / np.diff(grid), rtol=1e-15)
    s, v, a = scaling.evaluate([-1.0, scaling.duration + 1.0])  # held at the ends, at rest
    np.testing.assert_array_equal(s, [0.0, 1.0])
    np.testing.assert_array_equal(v, [0.0, 0.0])
    np.testing.assert_array_equal(a, [0.0, 0.0])


@pytest.mark.parametrize(
    ("grid", "sd", "match"),
    [
        ([0.0, 1.0], [1.0], "matching"),
        ([0.0, 0.0, 1.0], [1.0, 1.0, 1.0], "increasing"),
        ([0.0, 1.0], [1.0, float("nan")], "finite"),
        ([0.0, 1.0], [1.0, -1.0], ">= 0"),
        ([0.0, 1.0], [0.0, 0.0], "never ends"),
    ],
)
def test_const_accel_scaling_bad_inputs(grid, sd, match):
    """Mismatched, unordered, non-finite, negative or all-zero grid velocities raise TimingError."""
    with pytest.raises(TimingError, match=match):
        ConstAccelScaling(grid, sd)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n": 10, "per_second": 5.0}, "not both"),
        ({"n": 1}, "n = 1"),
        ({"n": 2.5}, "integer"),
        ({"per_second": 0.0}, "per_second"),
    ],
)
def test_dense_times_bad_arguments(kwargs, match):
    """dense_times refuses both counts at once, fewer than two samples and a non-positive rate."""
    traj = quintic(LinePath([0, 1, 2], [1, 0, 2]), 1.0)
    with pytest.raises(TimingError, match=match):
        traj.dense_times(**kwargs)


class _NoEvaluate:
    """A scaling with a duration and nothing to evaluate."""

    duration = 1.0


class _NanDuration:
    """A scaling whose duration is not finite."""

    duration = float("nan")

    def evaluate(self, t):
        return QuinticScaling(1.0).evaluate(t)


LINE = LinePath([0, 1, 2], [1, 0, 2])

#: Bad arguments of a trajectory: (class, what, the call, words the message must hold).
BAD_TRAJECTORY = [
    ("wrong object", "path 42", lambda tr: Trajectory(42, QuinticScaling(1.0)), ["path"]),
    ("wrong object", "scaling 42", lambda tr: Trajectory(LINE, 42), ["scaling", "evaluate"]),
    ("wrong object", "scaling without evaluate", lambda tr: Trajectory(LINE, _NoEvaluate()), ["scaling"]),
    ("wrong object", "kind 3", lambda tr: Trajectory(LINE, QuinticScaling(1.0), kind=3), ["kind"]),
    ("wrong shape", "times as a matrix", lambda tr: tr.sample(np.zeros((2, 2))), ["t ", "2 x 2"]),
    ("wrong shape", "grid and velocities of two lengths", lambda tr: ConstAccelScaling([0, 0.5, 1], [1, 1]),
     ["matching"]),
    ("wrong shape", "ragged grid", lambda tr: ConstAccelScaling([[0, 1], [1]], [1, 1]), ["gridpoints"]),
    ("complex", "complex time", lambda tr: tr.sample(0.5 + 0.1j), ["t ", "complex"]),
    ("complex", "complex times of s", lambda tr: tr.s(np.array([0.1, 0.2j])), ["complex"]),
    ("complex", "complex velocities", lambda tr: ConstAccelScaling([0, 1], np.array([1, 1 + 1j])), ["sd", "complex"]),
    ("complex", "complex duration", lambda tr: QuinticScaling(1.0 + 1j), ["duration"]),
    ("NaN or infinite", "NaN time", lambda tr: tr.sd([0.1, np.nan]), ["t[1]", "not finite"]),
    ("NaN or infinite", "infinite time", lambda tr: tr.sdd(np.inf), ["t ", "not finite"]),
    ("NaN or infinite", "NaN duration of a scaling", lambda tr: Trajectory(LINE, _NanDuration()), ["duration"]),
    ("NaN or infinite", "NaN grid point", lambda tr: ConstAccelScaling([0, np.nan], [1, 1]), ["gridpoints[1]"]),
    ("text or flag", "time as text", lambda tr: tr.sample("0.5"), ["t ", "text"]),
    ("text or flag", "times as flags", lambda tr: tr.sample([True, False]), ["t ", "true/false"]),
    ("text or flag", "duration as text", lambda tr: QuinticScaling("1"), ["duration"]),
    ("text or flag", "boolean duration", lambda tr: QuinticScaling(True), ["duration"]),
    ("text or flag", "grid as text", lambda tr: ConstAccelScaling("01", [1, 1]), ["gridpoints"]),
    ("out of range", "a trillion samples", lambda tr: tr.dense_times(10**12), ["n ", "at most"]),
    ("out of range", "a trillion samples a second", lambda tr: tr.dense_times(per_second=1e12), ["per_second"]),
    ("out of range", "zero duration", lambda tr: QuinticScaling(0.0), ["duration"]),
]


@pytest.mark.parametrize(("kind", "what", "call", "words"), BAD_TRAJECTORY,
                         ids=[f"{k}: {w}" for k, w, *_ in BAD_TRAJECTORY])
def test_bad_trajectory_inputs_are_refused_in_one_line(kind, what, call, words):
    """Trajectories, their scalings and their sampling refuse bad arguments with a TimingError naming them."""
    with pytest.raises(TimingError) as err:
        call(quintic(LINE, 1.0))
    assert_clean_error(err.value, *words)
