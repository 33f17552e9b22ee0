"""What the tests of the robot's modules share: random states and hardware, torques on the tree's motors."""

from __future__ import annotations

import numpy as np

from zrm_pin.model.hardware import Motors, Payload


def _rand_state(rng):
    return rng.uniform(-np.pi, np.pi, 3), rng.uniform(-4, 4, 3), rng.uniform(-15, 15, 3)


def _motor_torques_on_tree(robot, tau_m):
    tau = np.zeros(robot.model.nv)
    for k in range(3):
        tau[robot.model.idx_vs[robot.model.getJointId(f"j{k + 1}")]] = tau_m[k]
    return tau


def _hardware(rng):
    """Return a random payload (mass, inertia, offset) and random rotors and gears (N from 0.5 to 100)."""
    payload = Payload(float(rng.uniform(0.05, 2.0)), float(rng.uniform(0.0, 0.01)), tuple(rng.uniform(-0.1, 0.1, 2)))
    motors = Motors(tuple(rng.uniform(1e-6, 5e-4, 3)), tuple(rng.uniform(0.5, 100.0, 3)))
    return payload, motors
