"""The zero-reaction arm in a minute: its constant mass matrix, a reactionless motion, and a run of it.

Run: python examples/quickstart.py
"""

import numpy as np

import zrm_pin
from zrm_pin import Arm
from zrm_pin.cases import build_case


def main() -> None:
    arm = Arm.exact()  # Table I made exact (Eq. 10); Arm.table_i() is Table I as printed
    print("plane normal lambda = [1, h22/h11, h33/h11]:", np.round(arm.lam, 4))
    q = np.array([1.7, 3.0, 4.0])  # motor angles [rad]
    H = arm.robot.mass_matrix(q)  # CRBA on the closed chain [kg m^2]
    print("mass matrix at q = [1.7, 3.0, 4.0] rad [kg m^2]:\n", np.round(H, 6))
    other = np.random.default_rng(0).uniform(-np.pi, np.pi, (100, 3))
    change = max(float(np.abs(arm.robot.mass_matrix(p) - H).max()) for p in other)
    print(f"largest change of H over 100 random configurations: {change:.1e} kg m^2")

    # a reactionless motion from A to B on the plane b = 2.4 rad, timed time-optimally by TOPPRA
    m = zrm_pin.plan(arm, (0.50, 0.50), (0.55, 0.90), b=2.4, timing="toppra")
    s = m.summary()
    print(f"plan A -> B on b = 2.4 rad: {s['duration']:.3f} s, peak base moment {s['peak_base_moment']:.1e} N m, "
          f"reactionless: {s['reactionless']}")

    # the paper's Fig. 5a, the straight Cartesian line, simulated on the closed-loop mechanism at 1 kHz
    run = zrm_pin.simulate(arm, build_case("cartesian", arm).trajectory)
    print(f"cartesian line, simulated: peak base moment {run.summary()['peak_base_moment']:.3f} N m; "
          f"{run.goal_text}")


if __name__ == "__main__":  # Dask's workers (sweeps, robustness) import the script again: keep the work under it
    main()
