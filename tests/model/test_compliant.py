"""The compliant base's model: its checks, its modes (rigid arm and servo-held), gravity's preload and stiffness."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin import Arm, ParamsError
from zrm_pin.model.compliant import EXAMPLE_COMPLIANT, CompliantBase, load_compliant
from zrm_pin.model.hardware import FloatingBase

Q0 = np.array([0.3, 1.4, 2.6])


def test_rigid_arm_mode_is_the_spring_on_the_whole_inertia():
    """With the joints held rigidly the rocking mode is ``sqrt(K / (I_base + sum H))`` and its damping ratio
    ``C / (2 sqrt(K I))``, ``sum H`` the arm's reduced mass matrix summed (its inertia about O as one body)."""
    arm = Arm.exact()
    cr = load_compliant(arm.robot, EXAMPLE_COMPLIANT, Q0)
    inertia = EXAMPLE_COMPLIANT.body.inertia + arm.robot.mass_matrix(Q0).sum()
    modes = cr.modes()
    assert modes.inertia == pytest.approx(inertia, rel=1e-12)
    assert modes.frequencies[0] == pytest.approx(math.sqrt(EXAMPLE_COMPLIANT.stiffness / inertia), rel=1e-12)
    assert modes.damping_ratios[0] == pytest.approx(
        EXAMPLE_COMPLIANT.damping / (2 * math.sqrt(EXAMPLE_COMPLIANT.stiffness * inertia)), rel=1e-12)


def test_servo_held_mode_tends_to_the_rigid_one_as_the_servo_stiffens():
    """The servo-held rocking mode is below the rigid arm's (the servo gives) and tends to it as ``Kp`` grows."""
    cr = load_compliant(Arm.exact().robot, EXAMPLE_COMPLIANT, Q0)
    rigid = cr.modes().frequencies[0]
    soft, stiff = (cr.modes(servo=(kp, 2 * math.sqrt(kp))).frequencies[0] for kp in (400.0, 4e6))
    assert soft < rigid
    assert abs(stiff - rigid) < 1e-3 * abs(soft - rigid) + 1e-6 * rigid


def test_translational_springs_give_three_modes():
    """On translational springs the base has three modes; with its CM on the axis and the exact design the
    translations are ``sqrt(KX / m_total)`` and ``sqrt(KY / m_total)``."""
    arm = Arm.exact()
    base = CompliantBase(FloatingBase(60.0, 6.0), 800.0, 2.0, (4e4, 9e4), (0.0, 0.0))
    modes = load_compliant(arm.robot, base, Q0).modes()
    m = 60.0 + arm.robot.mass
    assert len(modes.frequencies) == 3
    assert sorted(modes.frequencies)[1:] == pytest.approx([math.sqrt(4e4 / m), math.sqrt(9e4 / m)], rel=1e-9)


def test_gravity_preloads_the_springs_and_adds_its_pendulum_stiffness():
    """With the base's CM 0.1 m above the axis the preload holds its weight's moment at the start (zero) and
    gravity softens the rotation by ``m g d``: the rigid mode is ``sqrt((K - m g d) / I)``."""
    arm = Arm.exact()
    base = CompliantBase(FloatingBase(50.0, 5.0, (0.0, 0.1)), 1000.0, 0.0)
    cr = load_compliant(arm.robot, base, Q0)
    assert cr.preload[2] == pytest.approx(0.0, abs=1e-9)
    modes = cr.modes()
    assert modes.frequencies[0] == pytest.approx(math.sqrt((1000.0 - 50 * 9.81 * 0.1) / modes.inertia), rel=1e-6)
    assert cr.equilibrium(Q0) == pytest.approx(0.0, abs=1e-12)


def test_base_that_gravity_tips_over_is_refused():
    """A spring weaker than gravity's pendulum stiffness raises a ParamsError saying the base would tip over."""
    base = CompliantBase(FloatingBase(50.0, 20.0, (0.0, 0.5)), 100.0, 1.0)
    with pytest.raises(ParamsError, match="would tip over"):
        load_compliant(Arm.exact().robot, base, Q0).modes()


def test_overdamped_base_is_allowed_and_said():
    """A damping past critical builds; its mode reports a ratio of at least 1 and ``overdamped``, no damped period."""
    base = CompliantBase(FloatingBase(50.0, 5.0), 1000.0, 500.0)
    modes = load_compliant(Arm.exact().robot, base, Q0).modes()
    assert modes.overdamped and modes.damping_ratios[0] >= 1
    assert modes.damped_period() == math.inf


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"stiffness": 0.0}, "base stiffness K = 0 must be finite and > 0"),
    ({"stiffness": -5.0}, "base stiffness K = -5 must be finite and > 0"),
    ({"damping": -1.0}, "base damping C = -1 must be >= 0"),
    ({"translational_stiffness": (1.0, 0.0)}, "base stiffness KY = 0 must be finite and > 0"),
    ({"translational_stiffness": (1.0,)}, "is not two values"),
    ({"body": "truck"}, "is not a FloatingBase"),
])
def test_bad_base_is_refused(kwargs, message):
    """A stiffness that is not > 0, a damping below 0, a bad pair or body raises a ParamsError naming it."""
    args = {"body": FloatingBase(50.0, 5.0), "stiffness": 1000.0, "damping": 1.0} | kwargs
    with pytest.raises(ParamsError, match=message):
        CompliantBase(**args)


def test_zero_inertia_is_refused():
    """A base body of zero inertia is refused by its own check."""
    with pytest.raises(ParamsError, match="must be > 0"):
        CompliantBase(FloatingBase(50.0, 0.0), 1000.0)
