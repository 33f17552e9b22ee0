"""Tests of zrm_pin.timing.torques: the motor torques along a trajectory, batched or state by state."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.errors import TimingError
from zrm_pin.model.analytic import InverseDynamicsFunction
from zrm_pin.planning import LinePath
from zrm_pin.timing import max_limit_excess, peak_torques, quintic, sampled_torques, torques_at

from .support import UNBALANCED, WavyPath, assert_clean_error, idyn

PATH = WavyPath([0.3, 1.0, -0.5], [1.0, 0.2, 0.4], [0.4, -0.3, 0.2], 9.0)


class _Counting:
    """A per-state inverse dynamics that counts its calls."""

    def __init__(self) -> None:
        self.inv = idyn(UNBALANCED)
        self.calls = 0

    def __call__(self, q, qd, qdd):
        self.calls += 1
        return self.inv(q, qd, qdd)


def test_torques_at_batch_equals_per_state():
    """torques_at gives the same torques through a callable's batch as state by state, to rounding."""
    q, qd, qdd = quintic(PATH, 0.8).sample(np.linspace(0.0, 0.8, 97))
    per_state = torques_at(idyn(UNBALANCED), q, qd, qdd)
    batched = torques_at(InverseDynamicsFunction(UNBALANCED), q, qd, qdd)
    assert per_state.shape == batched.shape == (97, 3)
    np.testing.assert_allclose(batched, per_state, rtol=1e-13, atol=1e-13)


def test_torques_at_calls_once_per_state_without_batch():
    """Without a batch method, torques_at calls the dynamics once per state, in order."""
    q, qd, qdd = quintic(PATH, 0.8).sample(np.linspace(0.0, 0.8, 13))
    counting = _Counting()
    tau = torques_at(counting, q, qd, qdd)
    assert counting.calls == 13
    np.testing.assert_array_equal(tau[5], counting.inv(q[5], qd[5], qdd[5]))


def test_torques_at_rejects_a_batch_of_the_wrong_shape():
    """A batch method that returns another shape than (N, 3) raises TimingError naming batch."""

    class Bad(InverseDynamicsFunction):
        def batch(self, q, qd, qdd):
            return super().batch(q, qd, qdd)[:, :2]

    q, qd, qdd = quintic(PATH, 0.8).sample([0.1, 0.2])
    with pytest.raises(TimingError, match="batch"):
        torques_at(Bad(UNBALANCED), q, qd, qdd)


def test_peak_torques_is_the_largest_sampled_torque():
    """peak_torques is the per-motor maximum of |tau| over sampled_torques, at n samples or at given times."""
    traj = quintic(PATH, 0.8)
    inv = InverseDynamicsFunction(UNBALANCED)
    t, tau = sampled_torques(traj, inv, n=301)
    np.testing.assert_array_equal(t, traj.dense_times(301))
    np.testing.assert_array_equal(peak_torques(traj, inv, n=301), np.max(np.abs(tau), axis=0))
    np.testing.assert_array_equal(peak_torques(traj, inv, times=t), peak_torques(traj, inv, n=301))


def test_max_limit_excess_is_the_worst_ratio_over_one():
    """max_limit_excess is max_j peak_j / tau_max_j - 1, and 0 when every motor stays within its limit."""
    traj = quintic(LinePath([0.2, 1.9, 3.0], [1.0, 1.2, 2.0]), 1.0)
    inv = idyn(UNBALANCED)
    peaks = peak_torques(traj, inv, n=501)
    assert max_limit_excess(traj, inv, 2.0 * peaks, n=501) == 0.0
    lim = peaks / np.array([1.0, 1.25, 1.1])
    assert max_limit_excess(traj, inv, lim, n=501) == pytest.approx(0.25, rel=1e-12)


@pytest.mark.parametrize(("tau_max", "match"), [([1.0, 2.0], "three limits"), ([1.0, 0.0, 1.0], r"tau_max\[1\]")])
def test_max_limit_excess_bad_limits(tau_max, match):
    """Limits of the wrong shape or not positive raise TimingError naming tau_max."""
    traj = quintic(PATH, 0.8)
    with pytest.raises(TimingError, match=match):
        max_limit_excess(traj, idyn(UNBALANCED), tau_max)


Z = np.zeros((4, 3))
TRAJ = quintic(PATH, 1.0)


class _Batch:
    """Dynamics whose batch gives ``value`` for every state (the per-state call is the real one)."""

    def __init__(self, value):
        self.inv, self.value = idyn(UNBALANCED), value

    def __call__(self, q, qd, qdd):
        return self.inv(q, qd, qdd)

    def batch(self, q, qd, qdd):
        return np.full(np.shape(q), self.value)


#: Bad arguments of the torque evaluations: (class, what, the call, words the message must hold).
BAD_TORQUES = [
    ("wrong object", "dynamics 42", lambda: torques_at(42, Z, Z, Z), ["inverse_dynamics", "callable"]),
    ("wrong object", "trajectory 42", lambda: sampled_torques(42, idyn(UNBALANCED)), ["Trajectory"]),
    ("wrong object", "a path for a trajectory", lambda: peak_torques(PATH, idyn(UNBALANCED)), ["Trajectory"]),
    ("wrong shape", "states of (N, 2)", lambda: torques_at(idyn(UNBALANCED), Z[:, :2], Z[:, :2], Z[:, :2]),
     ["q ", "N x 3"]),
    ("wrong shape", "one state", lambda: torques_at(idyn(UNBALANCED), Z[0], Z[0], Z[0]), ["q ", "N x 3"]),
    ("wrong shape", "rates of another length", lambda: torques_at(idyn(UNBALANCED), Z, Z[:3], Z), ["qd ", "rows"]),
    ("wrong shape", "torques of four", lambda: torques_at(lambda q, qd, qdd: np.zeros(4), Z, Z, Z), ["three torques"]),
    ("wrong shape", "two limits", lambda: max_limit_excess(TRAJ, idyn(UNBALANCED), [1.0, 2.0]), ["three limits"]),
    ("complex", "complex angles", lambda: torques_at(idyn(UNBALANCED), Z + 1j, Z, Z), ["q ", "complex"]),
    ("complex", "complex torques", lambda: torques_at(lambda q, qd, qdd: np.zeros(3) + 1j, Z, Z, Z), ["complex"]),
    ("complex", "complex limits", lambda: max_limit_excess(TRAJ, idyn(UNBALANCED), np.array([1j, 1, 1])),
     ["tau_max", "complex"]),
    ("NaN or infinite", "NaN rate", lambda: torques_at(idyn(UNBALANCED), Z, np.where(Z == 0, np.nan, Z), Z),
     ["qd[0, 0]"]),
    ("NaN or infinite", "NaN torques", lambda: torques_at(lambda q, qd, qdd: np.full(3, np.nan), Z, Z, Z),
     ["not finite"]),
    ("NaN or infinite", "NaN batch torques", lambda: torques_at(_Batch(np.nan), Z, Z, Z), ["not finite"]),
    ("NaN or infinite", "NaN sample time", lambda: peak_torques(TRAJ, idyn(UNBALANCED), times=[0, np.nan]),
     ["t[1]"]),
    ("NaN or infinite", "NaN limit", lambda: max_limit_excess(TRAJ, idyn(UNBALANCED), [1.0, np.nan, 1.0]),
     ["tau_max[1]"]),
    ("text or flag", "limits as text", lambda: max_limit_excess(TRAJ, idyn(UNBALANCED), "1 2 3"), ["tau_max"]),
    ("text or flag", "times as text", lambda: sampled_torques(TRAJ, idyn(UNBALANCED), times="0.5"), ["t "]),
    ("out of range", "one sample", lambda: peak_torques(TRAJ, idyn(UNBALANCED), n=1), ["n "]),
    ("out of range", "a billion samples", lambda: peak_torques(TRAJ, idyn(UNBALANCED), n=10**9), ["n ", "at most"]),
    ("out of range", "zero limit", lambda: max_limit_excess(TRAJ, idyn(UNBALANCED), [1.0, 0.0, 1.0]), ["tau_max[1]"]),
]


@pytest.mark.parametrize(("kind", "what", "call", "words"), BAD_TORQUES, ids=[f"{k}: {w}" for k, w, *_ in BAD_TORQUES])
def test_bad_torque_inputs_are_refused_in_one_line(kind, what, call, words):
    """The torque evaluations refuse bad states, dynamics, trajectories and limits, never giving NaN."""
    with pytest.raises(TimingError) as err:
        call()
    assert_clean_error(err.value, *words)


def test_motor_friction_is_the_simulations_law_with_an_exact_sign():
    """MotorFriction's torques are what the motors supply against the simulation's friction (its sign made exact),
    and its Coulomb part and viscous gain split them on a path run forward."""
    from zrm_pin import Arm
    from zrm_pin.model.hardware import Friction
    from zrm_pin.simulation.friction import TreeFriction, tree_coefficients
    from zrm_pin.timing import MotorFriction

    rng = np.random.default_rng(3)
    fr = Friction(tuple(rng.uniform(0.0, 0.3, 9)), tuple(rng.uniform(0.0, 0.2, 9)))
    arm = Arm.exact().with_friction(fr)
    mf = MotorFriction(arm.robot.S, *tree_coefficients(arm, arm.friction))
    tree = TreeFriction(arm, fr, smoothing=1e-12)
    qd = rng.uniform(-2.0, 2.0, (50, 3))
    np.testing.assert_allclose(mf.torques(qd), [-tree.on_motors(v) for v in qd], rtol=1e-12, atol=1e-12)
    sd = rng.uniform(0.1, 5.0, (50, 1))  # qd = q' sd on a path run forward
    np.testing.assert_allclose(mf.torques(qd * sd), mf.coulomb_along(qd) + mf.viscous_gain(qd) * sd, rtol=1e-12,
                               atol=1e-12)


def test_with_friction_adds_the_friction_to_the_dynamics():
    """with_friction(ID, f) is ID plus f.torques(qd), per state and batched; None gives the dynamics back."""
    from zrm_pin.timing import MotorFriction, with_friction

    inv = idyn(UNBALANCED)
    assert with_friction(inv, None) is inv
    f = MotorFriction(np.vstack([np.eye(3), [[1.0, -1.0, 0.0]]]), [0.1, 0.2, 0.3, 0.4], [0.05, 0.0, 0.1, 0.2])
    both = with_friction(inv, f)
    rng = np.random.default_rng(4)
    q, qd, qdd = (rng.uniform(-1.0, 1.0, (20, 3)) for _ in range(3))
    expected = np.array([inv(*s) for s in zip(q, qd, qdd, strict=True)]) + f.torques(qd)
    np.testing.assert_allclose(torques_at(both, q, qd, qdd), expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(both(q[0], qd[0], qdd[0]), expected[0], rtol=1e-12, atol=1e-12)
    with pytest.raises(TimingError, match="not a MotorFriction"):
        with_friction(inv, "friction")
    with pytest.raises(TimingError, match="coulomb must be 4 values >= 0"):
        MotorFriction(f.S, [0.1, -0.2, 0.3, 0.4], [0.0] * 4)
