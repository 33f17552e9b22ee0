"""Tests of zrm_pin.multibody.motion: the joint line and its time profiles, and the checks of a motion request."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.errors import ChoiceError, ParamsError, PlanningError, SimulationError, TimingError
from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.motion import MAX_DURATION, JointMotion, free_flight, joint_motion, limit_fault

PANDA = [f"panda_joint{i}" for i in range(1, 8)]
Q0 = [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.5]
Q1 = [1.0, 0.3, -0.8, -1.2, 0.9, 2.5, -0.7]


@pytest.fixture(scope="module")
def panda() -> Multibody:
    return Multibody.from_urdf(robot_urdf("panda"), joints=[*PANDA, "panda_finger_joint1"])


@pytest.mark.parametrize("profile", ["quintic", "linear"])
def test_the_rates_are_the_derivatives_of_the_line(profile):
    """The line's rates and accelerations are the time derivatives of its values (central differences), it runs
    from q0 to q1, the quintic starts and stops at rest and the linear one keeps the rate (q1 - q0) / T."""
    rng = np.random.default_rng(4)
    q0, q1 = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
    m = JointMotion(q0, q1, 1.7, profile)
    t, h = np.linspace(0.05, 1.65, 9), 1e-6
    q, v, a = m.at(t)
    assert np.allclose((m.at(t + h)[0] - m.at(t - h)[0]) / (2 * h), v, atol=1e-8)
    assert np.allclose((m.at(t + h)[1] - m.at(t - h)[1]) / (2 * h), a, atol=1e-6)
    ends = m.at([0.0, 1.7])
    assert np.allclose(ends[0], [q0, q1], atol=1e-15)
    if profile == "quintic":
        assert np.abs(ends[1]).max() == 0.0 and np.abs(ends[2]).max() == 0.0
    else:
        assert np.allclose(v, (q1 - q0) / 1.7, atol=1e-15)


def test_a_request_is_checked_and_refused_in_one_line(panda):
    """A wrong count, a value outside the URDF limits (the prismatic finger's said in m), a duration over the
    longest and an unknown profile are refused naming the problem; the caller's error class is kept."""
    fingers = ([*Q0, 0.0], [*Q1, 0.02])
    m = joint_motion(panda, *fingers, duration=1.0)
    assert np.array_equal(m.q1, np.array(fingers[1])) and m.profile == "quintic"
    with pytest.raises(PlanningError, match=r"the start \(--from\) has 7 values; give one per moving joint \(8:"):
        joint_motion(panda, Q0, fingers[1])
    with pytest.raises(PlanningError, match=r"the end \(--to\): joint 'panda_finger_joint1' = 0.05 is outside its "
                       r"URDF limits \[0, 0.04\] m; give values inside them"):
        joint_motion(panda, fingers[0], [*Q1, 0.05])
    with pytest.raises(TimingError, match="is more than 3600 s"):
        joint_motion(panda, *fingers, duration=2 * MAX_DURATION)
    with pytest.raises(ChoiceError):
        joint_motion(panda, *fingers, profile="cubic")
    with pytest.raises(SimulationError, match="joint 'panda_joint4' = 0 is outside its URDF limits"):
        joint_motion(panda, fingers[0], [*Q1[:3], 0.0, *Q1[4:], 0.0], error=SimulationError)


def test_joints_without_limits_take_any_value():
    """A continuous joint, and a revolute joint whose <limit> gives no lower and upper bound (an empty range), take
    any value; a revolute joint with a range refuses one outside it."""
    inertial = ('<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>'
                '</inertial>')
    links = "".join(f'<link name="{n}">{inertial}</link>' for n in ("base", "a", "b", "c"))
    joints = "".join(f'<joint name="{n}" type="{kind}"><parent link="{p}"/><child link="{c}"/><axis xyz="0 0 1"/>'
                     f'{limit}</joint>' for n, kind, p, c, limit in (
                         ("j1", "continuous", "base", "a", ""),
                         ("j2", "revolute", "a", "b", '<limit effort="1" velocity="1"/>'),
                         ("j3", "revolute", "b", "c", '<limit lower="-1" upper="1" effort="1" velocity="1"/>')))
    body = Multibody.from_string(f'<robot name="three">{links}{joints}</robot>')
    assert limit_fault(body, [("j1", 50.0), ("j2", -7.0), ("j3", 0.5)]) is None
    assert limit_fault(body, [("j3", 1.5)]) == "joint 'j3' = 1.5 is outside its URDF limits [-1, 1] rad"


def test_a_floating_base_in_gravity_is_refused():
    """A floating base in gravity is refused as free fall (ParamsError, or the caller's class); off gravity, or on a
    held base, it passes."""
    falling = Multibody.from_urdf(robot_urdf("panda"), joints=PANDA, base="floating", gravity=True)
    with pytest.raises(ParamsError, match="is in free fall"):
        free_flight(falling)
    with pytest.raises(SimulationError, match="gravity off"):
        free_flight(falling, SimulationError)
    free_flight(Multibody.from_urdf(robot_urdf("panda"), joints=PANDA, base="floating", gravity=False))
    free_flight(Multibody.from_urdf(robot_urdf("panda"), joints=PANDA))


def test_every_entry_refuses_what_is_not_an_arm():
    """The reaction, a closed-loop run and a tip line refuse an argument that is not a Multibody in one line, each
    with its own error class."""
    from zrm_pin.multibody import reaction, simulate_motion, tip_line
    from zrm_pin.multibody.motion import a_multibody

    for call, error in ((lambda: reaction("panda.urdf", Q0, Q1), ParamsError),
                        (lambda: simulate_motion(None, Q0, Q1), SimulationError),
                        (lambda: tip_line(3.0, Q0, (0.0, 0.0, 1.0), "panda_hand"), PlanningError),
                        (lambda: a_multibody([1, 2]), ParamsError)):
        with pytest.raises(error, match="is not a Multibody; build one with Multibody.from_urdf"):
            call()
