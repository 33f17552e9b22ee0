"""The design and its dynamics: the arm's constants, Pinocchio against the paper's Appendix A, the base wrench,
and a balance by counter-masses with its penalty.

Run: python examples/design_and_dynamics.py
"""

import numpy as np

from zrm_pin import Arm, analytic, balance


def main() -> None:
    arm = Arm.exact()  # Table I made exact (Eq. 10); Arm.table_i(), Arm.from_file("my.toml")
    print("plane normal lambda = [1, h22/h11, h33/h11] (Eq. 14):", np.round(arm.lam, 4))
    narrow = arm.with_limits(alpha1=(0.3, 2.8))  # a new arm under other joint limits [rad]
    print("joint limits of the narrower arm: alpha1 in", narrow.limits.alpha1, "rad")

    q, qd, qdd = np.array([1.7, 3.0, 4.0]), np.zeros(3), np.array([1.0, -2.0, 0.5])  # [rad, rad/s, rad/s^2]
    H = arm.robot.mass_matrix(q)  # CRBA [kg m^2]
    print("H from Pinocchio [kg m^2]:", np.round(np.diag(H), 6), "on the diagonal, "
          f"largest coupling {np.abs(H - np.diag(np.diag(H))).max():.1e}")
    print(f"Pinocchio against the paper's Appendix A: H agrees to "
          f"{np.abs(H - analytic.mass_matrix(arm.params, q)).max():.1e} kg m^2")
    print("motor torques (RNEA) [N m]:", np.round(arm.robot.inverse_dynamics(q, qd, qdd), 6))
    w = arm.robot.base_wrench(q, qd, qdd)  # [fx, fy, fz, nx, ny, nz] on the base, about O [N, N m]
    print(f"base moment nz of this acceleration [N m]: {w[5]:.4f} (off the plane: lambda . qdd = "
          f"{float(arm.lam @ qdd):.3f} rad/s^2)")
    on_plane = np.array([1.0, -2.0, (2.0 * arm.lam[1] - 1.0) / arm.lam[2]])  # lambda . qdd = 0
    print(f"base moment nz of an acceleration on the plane [N m]: "
          f"{arm.robot.base_wrench(q, qd, on_plane)[5]:.1e}")

    # Eq. (10) by counter-masses on every link, the least added mass
    b = balance(Arm.table_i().params, "least-mass", counter_mass_links=range(1, 10))
    p = b.penalty
    print(f"least-mass counter-masses: {p.added_mass:.4f} kg added, sum h_ii {p.inertia_sum:.4f} kg m^2 "
          f"against {p.baseline_inertia_sum:.4f} kg m^2 for uniform links (x {p.inertia_ratio:.3f})")


if __name__ == "__main__":
    main()
