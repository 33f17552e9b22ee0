"""Pinocchio's check of a design (:func:`check_balance`): on random configurations, a balanced arm has a constant,
diagonal mass matrix, no gravity torque, its CM at O and a constant momentum row.
"""

from __future__ import annotations

import numpy as np

from ..._checks import shown
from ...errors import ParamsError
from .dynamics import Robot

#: Most random configurations :func:`check_balance` takes (about 30 us each: 30 s).
MAX_BALANCE_CONFIGURATIONS = 1_000_000


#: The gravity magnitude [m/s^2] at which :func:`check_balance` measures the gravity torques, whatever the
#: robot's own g (so that a design for space is checked too).
CHECK_GRAVITY = 9.81


def check_balance(robot: Robot, n: int = 1000, seed: int = 0) -> dict[str, float | int]:
    """Check a design with Pinocchio on random configurations.

    For a balanced design the reduced mass matrix is diagonal and constant,
    the gravity torques vanish, the system CM stays at O and the momentum row
    (:meth:`Robot.momentum_row`) is constant, so the plane normal is one.

    Args:
        robot: The robot to check.
        n: Number of random configurations (angles uniform in [-pi, pi)).
        seed: Random seed.

    Raises:
        ParamsError: ``robot`` is not a :class:`Robot`, ``n`` is not an integer in
            1..:data:`MAX_BALANCE_CONFIGURATIONS`, or ``seed`` is not an integer >= 0.

    Returns:
        ``configurations``; ``max_off_diagonal`` [kg m^2];
        ``max_diagonal_change`` (largest change of any h_ii from its value at
        q = 0) [kg m^2]; ``max_gravity_torque`` [N m] (at :data:`CHECK_GRAVITY`
        along -y whatever the robot's gravity); ``g``, the robot's own gravity
        [m/s^2], and ``max_gravity_torque_at_g`` [N m] there (gravity torques are
        linear in g); ``max_cm_offset`` [m];
        ``max_plane_variation``: the largest ``|k(q) / k1(q) - lambda|`` [-], the
        plane normal at a configuration against ``lambda``, the normal of the
        mean momentum row (:meth:`Robot.mean_momentum_row`).
    """
    if not isinstance(robot, Robot):
        raise ParamsError("robot", robot, f"robot = {shown(robot)} is not a Robot; give load_robot(...) or "
                          "arm.robot")
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParamsError("n", n, f"n = {shown(n)} configurations: give an integer >= 1 (none would check "
                          "nothing)")
    if n > MAX_BALANCE_CONFIGURATIONS:
        raise ParamsError("n", n, f"n = {shown(int(n))} configurations is more than {MAX_BALANCE_CONFIGURATIONS} "
                          "(each takes about 30 us); give at most that")
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParamsError("seed", seed, f"seed = {shown(seed)}: give an integer >= 0")
    rng = np.random.default_rng(seed)
    qs = rng.uniform(-np.pi, np.pi, size=(n, 3))
    H0 = np.diag(robot.mass_matrix(np.zeros(3)))
    k0 = robot.mean_momentum_row()
    lam = k0 / k0[0]
    saved = robot.model.gravity.linear.copy()
    robot.model.gravity.linear = np.array([0.0, -CHECK_GRAVITY, 0.0])
    off = diag = grav = cm = plane = 0.0
    try:
        for q in qs:
            H = robot.mass_matrix(q)
            off = max(off, float(np.abs(H - np.diag(np.diag(H))).max()))
            diag = max(diag, float(np.abs(np.diag(H) - H0).max()))
            grav = max(grav, float(np.abs(robot.gravity(q)).max()))
            cm = max(cm, float(np.linalg.norm(robot.center_of_mass(q))))
            k = robot.momentum_row(q)
            plane = max(plane, float(np.abs(k / k[0] - lam).max()))
    finally:
        robot.model.gravity.linear = saved
    g = float(np.linalg.norm(saved))
    return {"configurations": n, "max_off_diagonal": off, "max_diagonal_change": diag,
            "max_gravity_torque": grav, "g": g, "max_gravity_torque_at_g": grav * g / CHECK_GRAVITY,
            "max_cm_offset": cm, "max_plane_variation": plane}


def gravity_check_text(check: dict[str, float | int]) -> str:
    """Return what a balance check (:func:`check_balance`) says of gravity: the largest torque at the robot's g.

    At ``g = 0`` the gravity torques are zero by construction; the text says so and points at the CM offset,
    the figure that holds for any g (the torque it would give at :data:`CHECK_GRAVITY` is stated beside it).
    """
    g = check["g"]
    if g == 0:
        return (f"max |G| 0 N m at g = 0 m/s^2 (zero by construction; the CM offset is the balance that holds for "
                f"any g: it gives {check['max_gravity_torque']:.3e} N m at g = {CHECK_GRAVITY:g} m/s^2)")
    return f"max |G| {check['max_gravity_torque_at_g']:.3e} N m at g = {g:g} m/s^2"
