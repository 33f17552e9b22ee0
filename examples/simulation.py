"""The paper's Fig. 5 on the closed-loop mechanism: the Cartesian, joint and reactionless motions simulated at
1 kHz under computed torque, and the moment each puts on the base.

Run: python examples/simulation.py
"""

import zrm_pin
from zrm_pin import Arm
from zrm_pin.cases import build_case


def main() -> None:
    arm = Arm.exact()
    for name in ("cartesian", "joint", "reactionless"):
        case = build_case(name, arm)  # from A = (0.50, 0.50) to B = (0.55, 0.90) m in 1.5 s
        run = zrm_pin.simulate(arm, case.trajectory)
        s = run.summary()
        print(f"{name:>12}: peak base moment {s['peak_base_moment']:.2e} N m, peak dynamic base force "
              f"{s['peak_dynamic_base_force']:.1e} N, closure gap {s['max_constraint_violation']:.1e} m, "
              f"reactionless {s['reactionless']}")
        print(f"{'':>12}  {run.goal_text}")


if __name__ == "__main__":
    main()
