"""The real-arm section (beyond the paper): a payload and its re-balancing, geared motors, joint friction, and
their section of ``report.md``."""

from __future__ import annotations

from typing import Any

from ..arm import Arm
from ..cases import POINT_A, POINT_B, build_case
from ..simulation import simulate

#: The real arm of the report: a payload at the end effector [kg] and motors (rotor inertia [kg m^2], gear ratio).
REAL_PAYLOAD = 0.5
REAL_MOTORS = (1e-4, 50.0)


def real_arm_summary(arm: Arm, configurations: int = 1000) -> dict[str, Any]:
    """Return what a payload, geared motors and joint friction do to the paper's motion, and the cures.

    * ``payload``: a :data:`REAL_PAYLOAD` kg payload on ``arm``: its balance effects, the reactionless plan's
      peak base moment without re-balancing, and the re-balancing's penalty: counter-masses placed freely (least
      mass, :func:`~zrm_pin.counter_masses.place_freely`) and, as ``fixed_places``, at the default fixed places
      on the same links (added mass [kg], sum h_ii ratio, the counter-masses), and as ``least_inertia`` the
      least-inertia placement within its default budget (added mass, budget [kg], sum h_ii ratio);
    * ``motors``: rotors of :data:`REAL_MOTORS`: the motor-aware plane's simulated peak base moment and the
      naive plane's (the plane of h_ii alone, planned on the ideal arm, run on the motored one);
    * ``friction``: :func:`~zrm_pin.simulation.friction_study` on ``arm`` (compensated exactly, half, not).
    """
    from ..counter_masses import fixed_place_comparison
    from ..model.hardware import Motors, Payload
    from ..motion import plan
    from ..rebalancing import rebalance
    from ..simulation import friction_study

    loaded = arm.with_payload(Payload(REAL_PAYLOAD))
    effects = loaded.balance_effects(n=configurations)
    before = plan(loaded, POINT_A, POINT_B)
    r = rebalance(loaded, objective="least-mass")
    fixed = rebalance(loaded)
    compared = fixed_place_comparison(loaded.params, loaded.payload)
    inertia = rebalance(loaded, objective="least-inertia")
    after = plan(r.arm, POINT_A, POINT_B)
    payload = {"mass": REAL_PAYLOAD, "cm_offset": effects.cm_offset, "off_diagonal": effects.off_diagonal,
               "lam": effects.lam.tolist(), "ideal_lam": effects.ideal_lam.tolist(),
               "lam_variation": effects.lam_variation,
               "b": before.b, "peak_base_moment": before.summary()["peak_base_moment"],
               "reactionless": before.summary()["reactionless"],
               "rebalanced_peak_base_moment": after.summary()["peak_base_moment"],
               "rebalanced_reactionless": after.summary()["reactionless"], "penalty": r.penalty(),
               "counter_masses": [{"link": c.link, "position": c.position, "mass": m}
                                  for c, m in zip(r.counter_masses, r.masses, strict=True)],
               "statement": r.statement,
               "least_inertia": {"added_mass": inertia.added_mass, "mass_budget": inertia.mass_budget,
                                 "h_ratio": inertia.h_sums()[1] / inertia.h_sums()[0]},
               "fixed_places": {"added_mass": fixed.added_mass, "h_ratio": fixed.h_sums()[1] / fixed.h_sums()[0],
                                "rank": compared["rank"], "unique": compared["unique"],
                                "places": len(fixed.counter_masses),
                                "counter_masses": [{"link": c.link, "position": c.position, "mass": m} for c, m
                                                   in zip(fixed.counter_masses, fixed.masses, strict=True)]}}
    j, n = REAL_MOTORS
    motored = arm.with_motors(Motors((j, j, j), (n, n, n)))
    aware = simulate(motored, build_case("reactionless", motored).trajectory)
    naive = simulate(motored, build_case("reactionless", motored.ideal).trajectory)
    motors = {"rotor_inertia": j, "gear_ratio": n, "lam": motored.lam.tolist(), "naive_lam": arm.lam.tolist(),
              "aware_peak_base_moment": aware.summary()["peak_base_moment"],
              "naive_peak_base_moment": naive.summary()["peak_base_moment"]}
    return {"payload": payload, "motors": motors, "friction": friction_study(arm).summary()}



def format_real_arm(ra: dict[str, Any]) -> list[str]:
    """Return the report's section on the real arm (payload, motors, friction)."""
    p, mo, f = ra["payload"], ra["motors"], ra["friction"]
    pen = p["penalty"]
    cases = f["cases"]
    masses = ", ".join(f"{c['mass']:.3f} kg on link {c['link']} at {c['position']:.3f} m" for c in p["counter_masses"]
                       if c["mass"] > 0)
    fx = p["fixed_places"]
    fixed = ", ".join(f"{c['mass']:.3f} kg on link {c['link']} at {c['position']:.4f} m" for c in fx["counter_masses"]
                      if c["mass"] > 0)
    return [
        "## Beyond the paper: the real arm (payload, motors, friction)",
        "",
        "The paper says that in practice a payload, unbalanced friction and manufacturing errors cause deviations, "
        "and that a payload \"can be compensated for by designing appropriately\". Computed on the exact design:",
        "",
        f"- **Payload.** {p['mass']:g} kg at the end effector moves the system CM up to {p['cm_offset']:.3g} m from O "
        f"and couples H (off-diagonal up to {p['off_diagonal']:.3g} kg m^2); the plane normal moves from "
        f"[1, {p['ideal_lam'][1]:.4f}, {p['ideal_lam'][2]:.4f}] to [1, {p['lam'][1]:.4f}, {p['lam'][2]:.4f}] and "
        f"varies over the configurations by {p['lam_variation']:.3g}"
        f"{' (no plane is reactionless)' if p['lam_variation'] > 1e-9 else ''}. The motion A to B "
        f"planned on it (b = {p['b']:.4f} rad) puts **{p['peak_base_moment']:.3g} N m** on the base "
        f"(reactionless: {str(p['reactionless']).lower()}).",
        f"- **Re-balanced** (`zrm design --payload {p['mass']:g} --write-params FILE`) by counter-masses placed "
        f"freely, each one's position and mass chosen by a linear programme in the masses and first moments, solved "
        f"exactly ({masses}; {pen['added_mass']:.3f} kg added, sum of h_ii x {pen['h_ratio']:.3f}), the loaded "
        f"arm's motion puts **{p['rebalanced_peak_base_moment']:.2g} N m** on the base (reactionless: "
        f"{str(p['rebalanced_reactionless']).lower()}). At fixed places on the same links (link 9 at W, link 5 at R, "
        f"links 1, 2, 3 behind O: `--counter-mass-at`) Eq. (10)'s 6 x {fx['places']} system has rank {fx['rank']}: "
        f"the masses are {'unique, nothing is chosen' if fx['unique'] else 'not unique'}; they take "
        f"**{fx['added_mass']:.3f} kg** "
        f"({fixed}; sum of h_ii x {fx['h_ratio']:.3f}): placed freely, "
        f"{pen['added_mass'] / fx['added_mass']:.3f} of that mass. `--objective least-inertia` spends its default "
        f"budget ({p['least_inertia']['mass_budget']:.3f} kg) for a sum of h_ii x {p['least_inertia']['h_ratio']:.3f}. "
        "The file written keeps the links' own values and lists the counter-masses as `[[counter_mass]]` entries, "
        "what to build.",
        f"- **Motors.** Rotors of {mo['rotor_inertia']:g} kg m^2 geared {mo['gear_ratio']:g}:1 add J N^2 to each "
        "joint's inertia but only J N to the angular momentum about the base axis, so the reactionless plane comes "
        f"from the momentum: [1, {mo['lam'][1]:.4f}, {mo['lam'][2]:.4f}]. Its motion puts "
        f"**{mo['aware_peak_base_moment']:.2g} N m** on the base; the naive plane of h_ii alone "
        f"([1, {mo['naive_lam'][1]:.4f}, {mo['naive_lam'][2]:.4f}]) puts **{mo['naive_peak_base_moment']:.3g} N m**.",
        f"- **Friction** (Coulomb {f['coulomb'][0]:g} N m, viscous {f['viscous'][0]:g} N m s/rad at all nine "
        "joints): uncompensated, the reactionless motion puts "
        f"{cases['uncompensated']['peak_base_moment']:.3g} N m on the base; compensated exactly, "
        f"{cases['compensated']['peak_base_moment']:.3g} N m. The friction of the six passive joints moves the arm "
        "along its plane only; the motor joints' friction reaches the base through the "
        f"computed-torque feedback, a high-pass s^2 / (s^2 + {f['Kd']:g} s + {f['Kp']:g}) that passes its sudden "
        f"changes (predicted peak {f['predicted_peak']:.3g} N m); what exact compensation leaves is the compensation "
        f"held over the {1e3 * f['dt']:g} ms control period.",
        "",
    ]
