"""The real arm: a payload breaks the balance and counter-masses restore it, geared rotors move the plane, and
manufacturing tolerances spread the base moment (a Monte Carlo on Dask's local workers).

Run: python examples/real_arm.py
"""

import numpy as np

from zrm_pin import Arm, Motors, Payload, rebalance
from zrm_pin.robustness import robustness


def main() -> None:
    arm = Arm.exact()
    loaded = arm.with_payload(Payload(0.5))  # 0.5 kg at the end effector
    e = loaded.balance_effects()
    print(f"0.5 kg payload: the CM leaves O by up to {e.cm_offset:.4f} m, couplings of H up to "
          f"{e.off_diagonal:.4f} kg m^2, gravity torque up to {e.gravity_torque:.3f} N m")
    r = rebalance(loaded)  # counter-masses: r.arm is the loaded arm balanced again
    pen = r.penalty()
    print(f"re-balanced by counter-masses: {pen['added_mass']:.4f} kg added, sum h_ii {pen['h_sum_before']:.4f} -> "
          f"{pen['h_sum_after']:.4f} kg m^2 (x {pen['h_ratio']:.3f}), the paper's motion reactionless again: "
          f"{pen['reactionless_after']}")

    geared = arm.with_motors(Motors(rotor_inertia=(1e-4, 1e-4, 1e-4), gear_ratio=(50.0, 50.0, 50.0)))  # [kg m^2], [-]
    print("geared rotors: the plane from the angular momentum k =", np.round(geared.momentum_row, 4), "kg m^2, "
          "lambda =", np.round(geared.lam, 4), "against", np.round(arm.lam, 4), "direct drive")

    # 1 mm CM errors on 16 arms; workers=2 runs them on a local Dask cluster of two processes, which import
    # this file again: the work must stay under `if __name__ == "__main__":`
    rob = robustness(arm, sigma_lc=1e-3, n=16, seed=0, workers=2, linear=False)
    p = rob.percentiles
    print(f"16 arms with 1 mm CM errors: peak base moment p50 {p['p50']:.2e}, p95 {p['p95']:.2e}, "
          f"max {p['max']:.2e} N m")


if __name__ == "__main__":
    main()
