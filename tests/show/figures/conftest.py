"""Fixtures of the figure tests: the exact arm and two timed motions of it."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.planning.kinematics import forward_kinematics

Q_A = np.array([1.69, 3.72, 2.18])


@pytest.fixture(scope="module")
def arm():
    return Arm.exact()


def _run(arm, q_goal, duration=1.5, n=121):
    """A quintic joint line from Q_A to q_goal with its inverse-dynamics torques and base wrench."""
    t = np.linspace(0.0, duration, n)
    s = t / duration
    shape = 10 * s**3 - 15 * s**4 + 6 * s**5
    d1 = (30 * s**2 - 60 * s**3 + 30 * s**4) / duration
    d2 = (60 * s - 180 * s**2 + 120 * s**3) / duration**2
    dq = np.asarray(q_goal) - Q_A
    q, qd, qdd = Q_A + np.outer(shape, dq), np.outer(d1, dq), np.outer(d2, dq)
    robot = arm.robot
    tau = np.array([robot.inverse_dynamics(*k) for k in zip(q, qd, qdd, strict=True)])
    wrench = np.array([robot.base_wrench(*k) for k in zip(q, qd, qdd, strict=True)])
    return SimpleNamespace(t=t, q=q, tau=tau, wrench=wrench, end_effector=forward_kinematics(arm, q))


@pytest.fixture(scope="module")
def runs(arm):
    """Two motions with very different torques: a slow small move and a fast large one."""
    return {"small": _run(arm, Q_A + [-0.05, 0.10, 0.10], 2.0),
            "large": _run(arm, Q_A + [-0.20, 0.50, 0.95], 1.0)}
