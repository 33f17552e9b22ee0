"""Reactionless planning: which planes join two points (Fig. 3), the workspace of a plane (Fig. 4), a motion on
it timed by TOPPRA, and the reaction null-space path of an arm that is not decoupled.

Run: python examples/planning.py
"""

import zrm_pin
from zrm_pin import Arm
from zrm_pin.planning.intervals import format_intervals

A, B = (0.50, 0.50), (0.55, 0.90)  # the paper's two points [m]


def main() -> None:
    arm = Arm.exact()
    r = zrm_pin.reach(arm, A, B)  # Fig. 3
    print(f"A to B: reachable {r.reachable}, on the planes b in {format_intervals(r.connected_b)} rad, "
          f"from q1 in {format_intervals(r.q1_start)} rad at A")
    qs = zrm_pin.ik_on_plane(arm, A, 2.4)  # every configuration at A on the plane b = 2.4 rad
    for sol in qs:
        print(f"  at A on b = 2.4 rad ({sol.label}): q = {[round(float(x), 4) for x in sol.q]} rad")

    ws = zrm_pin.workspace(arm, 2.4)  # Fig. 4
    print(f"reactionless workspace of b = 2.4 rad: {ws.area:.4f} m^2 (estimated error {ws.area_error:.1e} m^2), "
          f"{len(ws.pieces)} pieces; A and B lie in pieces {ws.piece_of([A, B]).tolist()} (-1: none)")

    m = zrm_pin.plan(arm, A, B, b=2.4, timing="toppra")
    s = m.summary()
    print(f"plan: {s['duration']:.4f} s, peak torques {[round(t, 4) for t in s['peak_torque']]} N m, "
          f"peak base moment {s['peak_base_moment']:.1e} N m, reactionless {s['reactionless']}")

    # Table I as printed satisfies Eq. (10) only to its digits: its plane is not exactly reactionless, the
    # reaction null space (the tip's straight line with k(q) . qd = 0) is, in space
    space = Arm.table_i().without_gravity()
    plane = zrm_pin.plan(space, A, B, b=2.4)
    rns = zrm_pin.plan(space, A, B, method="rns")
    print(f"Table I as printed, gravity off: the plane path's peak base moment "
          f"{plane.summary()['peak_base_moment']:.1e} N m, the reaction null-space path's "
          f"{rns.summary()['peak_momentum_moment']:.1e} N m")
    for line in plane.warnings:
        print("  the plane path:", line)


if __name__ == "__main__":
    main()
