"""Tests of zrm_pin.show._inputs: the viewer's input checks return clean values or one-line ViewerErrors."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.errors import ViewerError
from zrm_pin.model.robot import load_robot
from zrm_pin.show import _inputs


def test_robot_of_takes_an_arm_or_a_robot():
    """An Arm gives its own robot, a Robot is returned as is, anything else is a ViewerError naming both."""
    arm = Arm.exact()
    robot = load_robot()
    assert _inputs.robot_of(arm) is arm.robot
    assert _inputs.robot_of(robot) is robot
    for bad in (None, "zrm.urdf", robot.model):
        with pytest.raises(ViewerError, match=r"give a zrm_pin\.Arm .* or its \.robot") as info:
            _inputs.robot_of(bad)
        assert "\n" not in str(info.value)


def test_configuration_is_three_finite_angles():
    """One configuration comes back as a new float array of three angles; other shapes and NaN are refused."""
    q = [1, 2, 3]
    out = _inputs.configuration(q, "q")
    assert out.dtype == float and out.tolist() == [1.0, 2.0, 3.0]
    for bad in ([1, 2], [1, 2, np.nan], [1, 2, np.inf], "abc", None):
        with pytest.raises(ViewerError, match=r"q must be three .*angles q1, q2, q3 in rad"):
            _inputs.configuration(bad, "q")


def test_configurations_are_rows_of_three_finite_angles():
    """Configurations come back (N, 3) (one row for a single one); empty, wrong width and NaN are refused."""
    assert _inputs.configurations([1, 2, 3], "qs").shape == (1, 3)
    assert _inputs.configurations(np.zeros((5, 3)), "qs").shape == (5, 3)
    for bad, needle in [(np.zeros((0, 3)), "shape"), (np.zeros((4, 2)), "shape"), ([[1, 2, np.nan]], "NaN"),
                        ("abc", "array of angles")]:
        with pytest.raises(ViewerError, match=needle):
            _inputs.configurations(bad, "qs")


def test_moment_and_scale_checks_name_the_unit():
    """A moment must be finite and a scale positive; both messages give the unit N m."""
    assert _inputs.moment(-0.5) == -0.5 and _inputs.moment_scale(2) == 2.0
    for bad in (np.nan, np.inf, "x"):
        with pytest.raises(ViewerError, match=r"base moment \[N m\]"):
            _inputs.moment(bad)
    for bad in (0, -1, np.nan, True, "x"):
        with pytest.raises(ViewerError, match=r"moment scale = .*\[N m\]"):
            _inputs.moment_scale(bad)
