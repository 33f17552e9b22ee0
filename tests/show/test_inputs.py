"""Tests of zrm_pin.show._inputs: the viewer's input checks return clean values or one-line ViewerErrors."""

from __future__ import annotations

import re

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
        with pytest.raises(ViewerError, match=r"not a Robot or an Arm; give zrm_pin\.Arm\.exact\(\) .* its \.robot") \
                as info:
            _inputs.robot_of(bad)
        assert "\n" not in str(info.value)


def test_visualizer_takes_a_meshcat_visualizer_only():
    """A meshcat visualizer is returned as it is; None (which would start meshcat's own server) or anything else is a
    one-line ViewerError that says which visualizer to give."""
    from .support import recording_visualizer

    vis, _ = recording_visualizer()
    assert _inputs.visualizer(vis) is vis
    for bad in (None, "vis", 42):
        with pytest.raises(ViewerError, match=r"^vis must be a meshcat\.Visualizer, got \w+; use LoopbackServer\(\)"
                           r"\.visualizer\(\)$"):
            _inputs.visualizer(bad)


def test_configuration_is_three_finite_angles():
    """One configuration comes back as a new float array of three angles; other shapes, NaN, non-numbers are refused."""
    q = [1, 2, 3]
    out = _inputs.configuration(q, "q")
    assert out.dtype == float and out.tolist() == [1.0, 2.0, 3.0]
    for bad, needle in [([1, 2], r"q must be three angles q1, q2, q3 in rad, got 2 values"),
                        ([1, 2, np.nan], r"q holds NaN or infinite values; give finite numbers in rad"),
                        ([1, 2, np.inf], r"q holds NaN or infinite values"),
                        ("abc", r"q must be real numbers in rad"), (None, r"q must be real numbers in rad")]:
        with pytest.raises(ViewerError, match=needle):
            _inputs.configuration(bad, "q")


@pytest.mark.parametrize("bad", [np.array([1 + 2j, 2, 3]), [1 + 0j, 2, 3], np.array([True, False, True]),
                                 ["1", "2", "3"], [[1, 2], [3]], {"q1": 1}])
def test_complex_boolean_text_and_ragged_angles_are_refused(bad):
    """Complex angles (numpy drops the imaginary part), booleans, text and ragged lists: one line, no repr of numpy."""
    for check in (_inputs.configuration, _inputs.configurations):
        with pytest.raises(ViewerError, match=r"^q must be real numbers in rad, got ") as info:
            check(bad, "q")
        assert "\n" not in str(info.value) and "array(" not in str(info.value) and "np." not in str(info.value)


def test_an_integer_too_large_for_a_float_is_refused_in_one_line():
    """An integer beyond a float's range (10**400) in the angles is a one-line ViewerError saying they must be real
    numbers in rad, naming the integer by its digit count, not an OverflowError."""
    for check in (_inputs.configuration, _inputs.configurations):
        with pytest.raises(ViewerError, match=r"^q must be real numbers in rad, got \[1, 2, an integer of about 401 "
                           r"digits\]$"):
            check([1, 2, 10**400], "q")


def test_bounds_are_stated_and_kept():
    """Angles beyond MAX_ANGLE and moments beyond MAX_MOMENT are refused with the bound and unit; those at it pass."""
    rng = np.random.default_rng(12)
    for _ in range(20):
        q = rng.uniform(-1, 1, 3) * _inputs.MAX_ANGLE
        assert np.array_equal(_inputs.configuration(q, "q"), q)
        over = q.copy()
        over[rng.integers(3)] = rng.choice([-1, 1]) * _inputs.MAX_ANGLE * (1 + rng.uniform(1e-9, 10))
        with pytest.raises(ViewerError, match=re.escape(f"beyond {_inputs.MAX_ANGLE:g} rad; give values within")):
            _inputs.configuration(over, "q")
    assert _inputs.moment(-_inputs.MAX_MOMENT) == -_inputs.MAX_MOMENT
    assert _inputs.moment_scale(_inputs.MAX_MOMENT) == _inputs.MAX_MOMENT
    with pytest.raises(ViewerError, match=re.escape(f"beyond {_inputs.MAX_MOMENT:g} N m")):
        _inputs.moment(2 * _inputs.MAX_MOMENT)
    with pytest.raises(ViewerError, match=re.escape(f"beyond {_inputs.MAX_MOMENT:g} N m")):
        _inputs.moment_scale(1e300)


def test_configurations_are_rows_of_three_finite_angles():
    """Configurations come back (N, 3) (one row for a single one); empty, wrong width and NaN are refused."""
    assert _inputs.configurations([1, 2, 3], "qs").shape == (1, 3)
    assert _inputs.configurations(np.zeros((5, 3)), "qs").shape == (5, 3)
    for bad, needle in [(np.zeros((0, 3)), r"shape \[0, 3\]"), (np.zeros((4, 2)), r"shape \[4, 2\]"),
                        ([[1, 2, np.nan]], "NaN"), ("abc", "real numbers in rad")]:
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
