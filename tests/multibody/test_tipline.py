"""Tests of zrm_pin.multibody.tipline: the joint path of a straight tip line, its rows and its refusals."""

from __future__ import annotations

import re

import numpy as np
import pytest

from zrm_pin.errors import ParamsError, PlanningError
from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.tipline import tip_line

from ._line_support import PANDA, Q0, STEP, TCP, line_goal


def test_the_base_rate_of_the_centroidal_map_is_the_rows_own(floating):
    """Along a floating RNS line the base velocity the centroidal map gives (what the plan integrates) equals the
    one the rows solve with (the mass matrix's ``B f``) to 1e-10, and its angular part, the rows kept zero, is
    zero to 1e-12."""
    line = tip_line(floating, Q0, line_goal(floating), TCP)
    for s in (0.0, 0.3, 0.7, 1.0):
        p = line.point(s)
        vb = line.base_rate(s, np.r_[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
        assert np.abs(vb - p.B @ p.f).max() <= 1e-10 * max(1.0, np.abs(vb).max())
        assert np.abs(vb[3:]).max() <= 1e-12
        assert np.abs(vb[:3]).max() > 1e-4  # the base does translate


def test_a_rank_loss_is_refused_naming_where(fixed):
    """A line into a rank loss of the tip and momentum rows is refused with its path fraction, tip point and
    joints; the same line stopped before that fraction is planned."""
    goal = line_goal(fixed, step=np.array([0.1, 0.1, -0.1]))
    with pytest.raises(PlanningError, match="rank loss") as err:
        tip_line(fixed, Q0, goal, TCP)
    text = str(err.value)
    s = float(re.search(r"at s = ([0-9.]+)", text).group(1))
    assert 0.0 < s < 1.0 and "tip point" in text and "moving joints" in text
    p0 = line_goal(fixed, step=np.zeros(3))
    line = tip_line(fixed, Q0, p0 + 0.95 * s * (goal - p0), TCP)
    assert line.sigma_min >= 1e-3


def test_a_joint_limit_is_refused_and_a_start_outside_them(fixed):
    """A line that would take panda_joint1 past its URDF limit is refused naming the joint and where; a start
    outside the limits is refused."""
    qm = np.array([2.75, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8])
    x0 = line_goal(fixed, qm, np.zeros(3))
    a = np.arctan2(x0[1], x0[0])
    limit = r"a joint limit \(joint 'panda_joint1' = \S+ is outside its URDF limits .* at s = 0\.\d+"
    with pytest.raises(PlanningError, match=limit):
        tip_line(fixed, qm, x0 + 0.2 * np.array([-np.sin(a), np.cos(a), 0.0]), TCP, method="min-norm")
    with pytest.raises(PlanningError, match="joint 'panda_joint4' = 0 is outside its URDF limits"):
        tip_line(fixed, np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.5, 0.8]), x0, TCP)


def test_bad_requests_are_refused_in_one_line(fixed, floating):
    """Wrong value counts, a goal at the start, an unknown frame, a floating base with gravity and an unknown
    method are refused with a message naming the problem."""
    x0 = line_goal(fixed, step=np.zeros(3))
    with pytest.raises(PlanningError, match=r"the start \(--from\) has 6 values"):
        tip_line(fixed, Q0[:6], x0, TCP)
    with pytest.raises(PlanningError, match="the goal has 2 values"):
        tip_line(fixed, Q0, x0[:2], TCP)
    with pytest.raises(PlanningError, match="already is"):
        tip_line(fixed, Q0, x0, TCP)
    with pytest.raises(ParamsError, match="no link or frame 'hand'"):
        tip_line(fixed, Q0, x0 + STEP, "hand")
    with pytest.raises(ParamsError, match="a floating base in gravity is in free fall"):
        tip_line(Multibody.from_urdf(robot_urdf("panda"), joints=PANDA, base="floating", base_mass=100.0), Q0,
                 x0 + STEP, TCP)
    with pytest.raises(Exception, match="min-norm"):
        tip_line(floating, Q0, x0 + STEP, TCP, method="least")
