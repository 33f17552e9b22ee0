"""The arm on a satellite: a free-floating base of 100 kg and 10 kg m^2, turned by the Cartesian motion and left
still by the reactionless one; Table I as printed, and its reaction null-space path on the floating base.

Run: python examples/floating_base.py
"""

import zrm_pin
from zrm_pin import Arm, FloatingBase
from zrm_pin.cases import build_case


def main() -> None:
    base = FloatingBase(mass=100.0, inertia=10.0, cm=(0.0, 0.0))  # [kg], [kg m^2] about the motor axis, [m]
    sat = Arm.exact().without_gravity().with_base(base)
    for name in ("cartesian", "reactionless"):
        s = zrm_pin.simulate(sat, build_case(name, sat).trajectory).summary()
        print(f"{name:>12} on the floating base: attitude peak {s['base_attitude_peak']:.2e} rad, final "
              f"{s['base_attitude_final']:.2e} rad; momentum drift {s['momentum_drift']:.1e} (of the peak momentum)")

    # Table I as printed is not decoupled: its plane turns the base a little; the reaction null space of the
    # floating base's attitude row does not
    printed = Arm.table_i(gravity=False).with_base(base)
    plane = zrm_pin.plan(printed, (0.50, 0.50), (0.55, 0.90), b=2.4)
    rns = zrm_pin.plan(printed, (0.50, 0.50), (0.55, 0.90), method="rns")
    print(f"Table I as printed: planned attitude peak on the plane {plane.summary()['planned_base_attitude_peak']:.1e}"
          f" rad, on the reaction null-space path {rns.summary()['planned_base_attitude_peak']:.1e} rad "
          f"(row: {rns.row})")


if __name__ == "__main__":
    main()
