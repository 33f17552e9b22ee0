"""The reaction null-space section (beyond the paper): plans on arms that are not decoupled, and reaction-free
feedback against computed torque, with their section of ``report.md``."""

from __future__ import annotations

from typing import Any

from ..arm import Arm
from ..cases import POINT_A, POINT_B, build_case
from .real_arm import REAL_PAYLOAD

#: The initial tip offset [m] and the plant's mass error (fraction, every link) of the controller comparison.
OFFSET = (0.005, 0.0)
MASS_ERROR = 0.01


def not_decoupled_summary(arm: Arm) -> dict[str, Any]:
    """Return the reaction null space at work, gravity off: the plane and RNS plans on arms that are not
    decoupled (Table I as printed, a payload not re-balanced), and plain computed torque against reaction-free
    feedback from a tip offset of :data:`OFFSET`, on ``arm`` and on a plant :data:`MASS_ERROR` heavier."""
    from dataclasses import replace

    from ..model.hardware import Payload
    from ..motion import plan
    from ..simulation import compare_controllers

    plans: dict[str, Any] = {}
    for name, other in (("table-i", Arm.table_i()), ("payload", arm.with_payload(Payload(REAL_PAYLOAD)))):
        space = other.without_gravity()
        plane = plan(space, POINT_A, POINT_B, method="plane", path="cartesian").summary()
        rns = plan(space, POINT_A, POINT_B, method="rns").summary()
        rns_toppra = plan(space, POINT_A, POINT_B, method="rns", timing="toppra").summary()
        plans[name] = {"plane": plane["peak_base_moment"], "rns": rns["peak_base_moment"],
                       "rns_toppra": rns_toppra["peak_base_moment"], "rns_toppra_duration": rns_toppra["duration"]}
    space = arm.without_gravity()
    reference = build_case("reactionless", space).trajectory
    heavy = Arm(replace(space.params, m=tuple((1 + MASS_ERROR) * m for m in space.params.m)), space.limits)
    nominal = compare_controllers(space, reference, initial_offset=OFFSET).summary()
    mismatch = compare_controllers(heavy, reference, initial_offset=OFFSET, controller=space).summary()
    return {"plans": plans, "offset": list(OFFSET), "mass_error": MASS_ERROR, "controllers": nominal,
            "controllers_mass_error": mismatch}



def format_not_decoupled(nd: dict[str, Any]) -> list[str]:
    """Return the report's section on arms that are not decoupled (the reaction null space)."""
    lines = [
        "## Beyond the paper: arms that are not decoupled (reaction null space)",
        "",
        "The plane is reactionless only while H is constant and diagonal. With the base fixed and no gravity the "
        "base moment is the rate of change of the angular momentum k(q)^T qd, so the straight tip line solved with "
        "[J; k^T] dq/ds = [dx/ds; 0] is reaction-free for any arm. A to B, gravity off, peak base moment [N m]:",
        "",
        "| arm | plane, Cartesian line | reaction null space | the same, TOPPRA-timed |",
        "|---|---|---|---|",
    ]
    labels = {"table-i": "Table I as printed", "payload": f"exact + {REAL_PAYLOAD:g} kg, not re-balanced"}
    for name, label in labels.items():
        p = nd["plans"][name]
        lines.append(f"| {label} | {p['plane']:.3g} | {p['rns']:.2g} | {p['rns_toppra']:.2g} "
                     f"({p['rns_toppra_duration']:.3f} s) |")
    c, cm = nd["controllers"], nd["controllers_mass_error"]
    lines += [
        "",
        f"Feedback that pushes nothing into the base: the exact design, gravity off, the reactionless motion started "
        f"with the tip {1e3 * nd['offset'][0]:g} mm off. Plain computed torque corrects the offset with a peak base "
        f"moment of {c['computed_torque']['peak_base_moment']:.3g} N m; reaction-free feedback (its feedback "
        f"acceleration projected so that it changes no base momentum) with "
        f"{c['reaction_free']['peak_base_moment']:.2g} N m, reaching the goal within "
        f"{c['reaction_free']['goal_tip_error']:.2g} m (computed torque: {c['computed_torque']['goal_tip_error']:.2g}"
        " m). It leaves in place the part of the error no reactionless motion can correct (the offset off the "
        "plane).",
        "",
        f"On a plant {100 * nd['mass_error']:g} % heavier than the controller's model: computed torque "
        f"{cm['computed_torque']['peak_base_moment']:.3g} N m and tracking error "
        f"{cm['computed_torque']['max_tracking_error']:.2g} rad; reaction-free "
        f"{cm['reaction_free']['peak_base_moment']:.2g} N m and {cm['reaction_free']['max_tracking_error']:.2g} rad.",
        "",
    ]
    return lines
