"""Tests of zrm_pin.timing.quintic_law: the paper's quintic timing and the quintic matched to peak torques."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from zrm_pin.errors import TimingError
from zrm_pin.planning import LinePath
from zrm_pin.timing import (
    DENSE_CHECK_SAMPLES,
    MatchedQuinticReport,
    matched_quintic,
    max_limit_excess,
    peak_torques,
    quintic,
)

from .support import N_TEST, UNBALANCED, WavyPath, assert_clean_error, idyn


def test_quintic_rest_to_rest():
    """A quintic trajectory starts and ends at rest at the path's end points and lasts its duration."""
    path = LinePath([0.1, 2.0, -1.0], [1.2, 1.5, 0.3])
    traj = quintic(path, 1.5)
    assert traj.duration == 1.5
    q, qd, qdd = traj.sample([0.0, 1.5, 2.0, -1.0])
    np.testing.assert_allclose(q[0], path.q_start, atol=1e-15)
    np.testing.assert_allclose(q[1], path.q_goal, atol=1e-15)
    np.testing.assert_allclose(q[2], path.q_goal, atol=1e-15)  # held after T
    np.testing.assert_allclose(q[3], path.q_start, atol=1e-15)  # held before 0
    assert np.all(qd == 0.0) and np.all(qdd == 0.0)
    t = traj.dense_times(1001)
    assert t[0] == 0.0 and t[-1] == 1.5 and len(t) == 1001
    assert len(traj.dense_times(per_second=100)) == 151
    s = traj.s(t)
    assert np.all(np.diff(s) >= 0) and s[-1] == 1.0
    # peak path acceleration 10/sqrt(3) / T^2 and peak velocity 15/8 / T
    assert np.max(traj.sdd(t)) == pytest.approx(10 / np.sqrt(3) / 1.5**2, rel=1e-5)
    assert np.max(traj.sd(t)) == pytest.approx(15 / 8 / 1.5, rel=1e-6)


def test_quintic_derivatives_consistent():
    """The quintic's qd and qdd are the time derivatives of its q (central differences)."""
    traj = quintic(WavyPath([0, 1, 2], [1, 0, 2.5], [0.2, -0.1, 0.3], 5.0), 2.0)
    t = np.linspace(0.1, 1.9, 50)
    h = 1e-5
    q_p, qd_p, _ = traj.sample(t + h)
    q_m, qd_m, _ = traj.sample(t - h)
    _, qd, qdd = traj.sample(t)
    np.testing.assert_allclose((q_p - q_m) / (2 * h), qd, atol=1e-8)
    np.testing.assert_allclose((qd_p - qd_m) / (2 * h), qdd, atol=1e-6)


@pytest.mark.parametrize("duration", [0.0, -1.0, float("nan"), float("inf"), "x", None])
def test_quintic_bad_duration(duration):
    """A non-finite or non-positive duration raises TimingError."""
    with pytest.raises(TimingError, match="duration"):
        quintic(LinePath([0, 0, 0], [1, 1, 1]), duration)


def test_quintic_has_no_report():
    """A quintic trajectory is labelled "quintic" and carries no report."""
    traj = quintic(LinePath([0, 0, 0], [1, 1, 1]), 2.0)
    assert traj.kind == "quintic"
    assert traj.report is None


def test_matched_quintic_hits_target():
    """matched_quintic returns the quintic whose worst peak torque ratio to the target is 1."""
    inv = idyn(UNBALANCED)
    path = LinePath([0.2, 1.9, 3.0], [1.0, 1.2, 2.0])
    target = np.array([20.0, 1.0, 1.5])
    traj = matched_quintic(path, target, inv)
    peaks = peak_torques(traj, inv, n=N_TEST)
    assert np.max(peaks / target) == pytest.approx(1.0, abs=1e-5)
    assert max_limit_excess(quintic(path, 0.99 * traj.duration), inv, target, n=N_TEST) > 0.0


def test_matched_quintic_report_is_what_was_measured():
    """matched_quintic's report holds the target, the sample count and the peak ratio measured on its trajectory."""
    inv = idyn(UNBALANCED)
    path = LinePath([0.2, 1.9, 3.0], [1.0, 1.2, 2.0])
    traj = matched_quintic(path, [20.0, 1.0, 1.5], inv)
    report = traj.report
    assert isinstance(report, MatchedQuinticReport)
    assert report.target == (20.0, 1.0, 1.5)
    assert report.n == DENSE_CHECK_SAMPLES
    assert report.peak_ratio == float(np.max(peak_torques(traj, inv, report.n) / np.array(report.target)))
    assert report.peak_ratio == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(dataclasses.FrozenInstanceError):
        report.n = 3
    assert matched_quintic(path, 20.0, inv, n=501).report.n == 501


def test_matched_quintic_with_friction_finds_the_duration_by_root_search():
    """With a Coulomb friction term (not a rigid-body model) matched_quintic still reaches the target ratio."""
    rigid = idyn(UNBALANCED)

    def with_friction(q, qd, qdd):
        return rigid(q, qd, qdd) + 0.3 * np.tanh(50.0 * np.asarray(qd))

    path = LinePath([0.2, 1.9, 3.0], [1.0, 1.2, 2.0])
    target = np.array([20.0, 1.0, 1.5])
    closed_form = matched_quintic(path, target, rigid)
    traj = matched_quintic(path, target, with_friction)
    assert traj.report.peak_ratio == pytest.approx(1.0, abs=1e-6)
    assert traj.duration > closed_form.duration  # friction takes torque from the motion


def test_matched_quintic_refuses_a_target_below_holding():
    """A target below the torque that holds the arm still on the path raises TimingError naming the motor."""
    inv = idyn(UNBALANCED)
    path = LinePath([0.2, 1.9, 3.0], [1.0, 1.2, 2.0])
    with pytest.raises(TimingError, match=r"motor 1 needs .* above its target 1 N m"):
        matched_quintic(path, [1.0, 1.0, 1.5], inv)


def test_a_target_below_holding_is_carried_with_the_motor_the_torque_and_where():
    """The refusal carries motor 1, the target it cannot keep, and the holding torque of the dynamics at the
    configuration carried, the path's at the s carried."""
    inv = idyn(UNBALANCED)
    path = LinePath([0.2, 1.9, 3.0], [1.0, 1.2, 2.0])
    with pytest.raises(TimingError, match="above its target") as err:
        matched_quintic(path, [1.0, 1.0, 1.5], inv)
    e = err.value
    assert e.motor == 0 and e.upper == 1.0 and 0.0 <= e.s <= 1.0
    np.testing.assert_allclose(e.q, path(e.s), atol=1e-12)
    assert e.value == pytest.approx(abs(inv(np.array(e.q), np.zeros(3), np.zeros(3))[0]), rel=1e-12)
    assert e.value >= e.upper


def test_matched_quintic_still_path():
    """A path that does not move raises TimingError."""
    with pytest.raises(TimingError, match="does not move"):
        matched_quintic(LinePath([0, 1, 2], [0, 1, 2]), [20.0, 1.0, 1.0], idyn(UNBALANCED))


#: Bad arguments of matched_quintic: (class, what, the arguments changed, words the message must hold).
BAD_MATCHED = [
    ("wrong object", "path 42", {"path": 42}, ["path"]),
    ("wrong object", "dynamics as text", {"inverse_dynamics": "rnea"}, ["callable"]),
    ("wrong shape", "two targets", {"peak_torques_target": [1.0, 1.0]}, ["peak_torques_target", "three"]),
    ("complex", "complex target", {"peak_torques_target": np.array([1j, 1.0, 1.0])}, ["complex"]),
    ("NaN or infinite", "NaN target", {"peak_torques_target": [np.nan, 1.0, 1.0]}, ["peak_torques_target[0]"]),
    ("NaN or infinite", "NaN torques", {"inverse_dynamics": lambda q, qd, qdd: np.full(3, np.nan)}, ["not finite"]),
    ("text or flag", "samples as text", {"n": "many"}, ["n "]),
    ("out of range", "zero target", {"peak_torques_target": 0.0}, ["peak_torques_target[0]"]),
    ("out of range", "a billion samples", {"n": 10**9}, ["n ", "at most"]),
]


@pytest.mark.parametrize(("kind", "what", "change", "words"), BAD_MATCHED,
                         ids=[f"{k}: {w}" for k, w, *_ in BAD_MATCHED])
def test_bad_matched_quintic_inputs_are_refused_in_one_line(kind, what, change, words):
    """Every bad argument of matched_quintic raises TimingError naming it and the fix."""
    args = {"path": LinePath([0, 1, 2], [1, 0, 2]), "peak_torques_target": [20.0, 5.0, 5.0],
            "inverse_dynamics": idyn(UNBALANCED)} | change
    with pytest.raises(TimingError) as err:
        matched_quintic(**args)
    assert_clean_error(err.value, *words)
