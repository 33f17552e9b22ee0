"""What the tip-line tests share: the Panda's joints, its tool centre point, a start and the step of its line."""

from __future__ import annotations

import numpy as np

from zrm_pin.multibody import Multibody

PANDA = [f"panda_joint{i}" for i in range(1, 8)]
TCP = "panda_hand_tcp"
Q0 = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8])
STEP = np.array([0.1, 0.0, 0.0])  # the tip's line from where it is at Q0 [m]


def line_goal(body: Multibody, qm: np.ndarray = Q0, step: np.ndarray = STEP) -> np.ndarray:
    """The point ``step`` [m] from where the TCP is at ``qm``, in the inertial frame."""
    return body.frame_position(body.configuration(qm), TCP) + step
