"""Tests of zrm_pin.simulation.friction_study: friction and the base moment of the paper's reactionless motion."""

from __future__ import annotations

import json

import numpy as np
import pytest

from zrm_pin import Arm, SimulationError
from zrm_pin.model.hardware import Friction
from zrm_pin.simulation import DEFAULT_FRICTION, FrictionStudy, friction_study
from zrm_pin.simulation.friction_study import CASES, SETTLE

from ..timing.support import assert_clean_error


@pytest.fixture(scope="module")
def study() -> FrictionStudy:
    return friction_study()


def test_the_study_runs_the_paper_motion_with_the_default_friction(study):
    """The default study is the exact design's motion on b = 2.4 rad in 1.5 s, held 0.5 s, with 5 mN m and
    0.01 N m s/rad on every joint; every case is there, in order."""
    assert list(study.cases) == list(CASES)
    assert study.arm == "exact" and study.b == 2.4 and study.duration == pytest.approx(1.5)
    assert study.friction == DEFAULT_FRICTION
    for case in study.cases.values():
        assert case.result.t[-1] == pytest.approx(1.5 + SETTLE)
        assert case.peak_base_moment == pytest.approx(np.abs(case.result.wrench[:, 5]).max(), rel=1e-12)
        assert max(case.start_peak, case.stop_peak) == case.peak_base_moment


def test_friction_breaks_the_zero_moment_and_compensation_restores_most_of_it(study):
    """Frictionless and passive-only runs put no moment on the base; uncompensated friction does; exact
    compensation takes at least 95 % of it away; half the compensation leaves about half (the law is linear)."""
    c = study.cases
    assert c["frictionless"].peak_base_moment < 1e-10
    assert c["passive joints only"].peak_base_moment < 1e-10 < 1e-4 < c["passive joints only"].max_tracking_error
    assert c["uncompensated"].peak_base_moment > 1e-3
    assert c["compensated"].peak_base_moment < 0.05 * c["uncompensated"].peak_base_moment
    assert study.compensation_gain > 20
    half = c["half compensated"].peak_base_moment / c["uncompensated"].peak_base_moment
    assert half == pytest.approx(0.5, abs=0.05)
    base = c["base joints only"].peak_base_moment / c["uncompensated"].peak_base_moment
    assert base == pytest.approx(1.0, abs=0.05)  # the base joints make the moment, the passive ones none


def test_the_moment_is_the_base_joints_friction_through_the_feedbacks_high_pass(study):
    """The uncompensated base moment (from the multibody momentum) equals minus the base joints' friction filtered
    by s^2 / (s^2 + Kd s + Kp) (scipy's lsim) to 2 % of its peak: the mechanism the report explains."""
    nz = study.cases["uncompensated"].result.wrench[:, 5]
    peak = np.abs(nz).max()
    assert study.prediction_error < 0.02 * peak
    assert np.abs(study.predicted).max() == pytest.approx(peak, rel=0.02)
    assert np.abs(study.predicted_from_reference).max() == pytest.approx(peak, rel=0.1)
    assert np.abs(study.base_joint_friction).max() > 3 * peak  # the high-pass keeps only the changes


def test_the_summary_and_the_lines_carry_the_computed_figures(study):
    """The summary is JSON with each case's figures; the report lines print the same numbers."""
    s = json.loads(json.dumps(study.summary()))
    assert set(s["cases"]) == set(CASES)
    assert s["cases"]["uncompensated"]["peak_base_moment"] == study.cases["uncompensated"].peak_base_moment
    assert s["predicted_peak"] == float(np.abs(study.predicted).max())
    text = "\n".join(study.lines())
    for name, case in study.cases.items():
        assert f"{name}: peak base moment {case.start_peak:.3g} N m" in text
    assert f"{study.compensation_gain:.3g} times smaller" in text


def test_a_study_of_an_arm_uses_its_friction():
    """Given an arm with friction and none other, the study simulates that friction."""
    f = Friction(coulomb=0.002, viscous=0.005)
    s = friction_study(Arm.exact().with_friction(f))
    assert s.friction == f
    np.testing.assert_array_equal(s.cases["uncompensated"].result.q,
                                  friction_study(Arm.exact(), f).cases["uncompensated"].result.q)


@pytest.mark.parametrize(("what", "args", "words"), [
    ("arm a number", {"arm": 42}, ["arm", "Arm"]),
    ("no friction", {"friction": Friction()}, ["friction", "Friction"]),
    ("friction a number", {"friction": 0.005}, ["friction", "Friction"]),
], ids=["arm a number", "no friction", "friction a number"])
def test_bad_study_arguments_are_refused_in_one_line(what, args, words):
    """A study of something that is not an arm, or of no friction, is refused naming what to give."""
    with pytest.raises(SimulationError) as err:
        friction_study(**args)
    assert_clean_error(err.value, *words)
