"""The floating-base section (beyond the paper): the paper's motions on the example spacecraft, Fig. 6, and their
section of ``report.md``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..arm import Arm
from ..cases import PAPER_B, POINT_A, POINT_B, build_case
from ..simulation import SimulationResult, simulate
from ._common import _fig

#: The Fig. 5 motions the floating-base section runs.
FLOATING_MOTIONS = ("cartesian", "joint", "reactionless")


def floating_summary(arm: Arm) -> tuple[dict[str, Any], dict[str, SimulationResult]]:
    """Return what the paper's motions do to a satellite: ``arm`` (gravity off) on the example spacecraft.

    * ``motions``: each of :data:`FLOATING_MOTIONS` on the example base: peak and final attitude [rad], peak and
      final translation [m], the momentum drift (its runs, returned too, are what Fig. 6 plots);
    * ``table_i``: Table I as printed on the same base: the peak attitude of the plane's joint line and of the
      reaction null-space path planned with the floating base's attitude row, each tracked exactly
      (``floating_control="continuous"``).
    """
    from ..model.hardware import EXAMPLE_BASE
    from ..motion import plan

    sat = arm.without_gravity().with_base(EXAMPLE_BASE)
    runs = {name: simulate(sat, build_case(name, sat).trajectory) for name in FLOATING_MOTIONS}
    keys = ("base_attitude_peak", "base_attitude_final", "base_translation_peak", "base_translation_final",
            "momentum_drift", "max_inertial_tip_error")
    summaries = {name: run.summary() for name, run in runs.items()}
    motions = {name: {k: s[k] for k in keys} for name, s in summaries.items()}
    table = Arm.table_i(gravity=False).with_base(EXAMPLE_BASE)
    plans = {"plane": plan(table, POINT_A, POINT_B, b=PAPER_B), "rns": plan(table, POINT_A, POINT_B, b=PAPER_B,
                                                                             method="rns")}
    table_i = {name: simulate(table, m.trajectory, floating_control="continuous").summary()["base_attitude_peak"]
               for name, m in plans.items()}
    base = {"name": EXAMPLE_BASE.name, "mass": EXAMPLE_BASE.mass, "inertia": EXAMPLE_BASE.inertia,
            "cm": list(EXAMPLE_BASE.cm)}
    return {"base": base, "motions": motions, "table_i": table_i}, runs


def floating_section(arm: Arm, out: Path) -> dict[str, Any]:
    """Return the report's ``floating`` (:func:`floating_summary` of ``arm``) and draw Fig. 6 into the folder
    ``out``."""
    from ..show.figures import plot_attitude, save_png

    section, attitude_runs = floating_summary(arm)
    save_png(plot_attitude(attitude_runs), out / "fig6_attitude.png")
    return section


def format_floating(fl: dict[str, Any]) -> list[str]:
    """Return the report's section on the arm on a satellite (a free-floating base)."""
    b, m, ti = fl["base"], fl["motions"], fl["table_i"]
    lines = [
        "## Beyond the paper: the arm on a satellite (a free-floating base)",
        "",
        f"On orbit the base turns. The exact design, gravity off, on the example spacecraft `{b['name']}` (made-up "
        f"numbers, not a real mission's: {b['mass']:g} kg, {b['inertia']:g} kg m^2 about the motor axis, its CM at "
        f"({b['cm'][0]:g}, {b['cm'][1]:g}) m from it), simulated on the 12-velocity floating model (the derivation: "
        "zrm_pin's `docs/floating_base.md`):",
        "",
        "| motion | peak attitude [rad] | final attitude [rad] | peak translation [m] | momentum drift | "
        "tip from its reference [m] |",
        "|---|---|---|---|---|---|",
    ]
    lines += [f"| {name} | {r['base_attitude_peak']:.3g} | {r['base_attitude_final']:.3g} | "
              f"{r['base_translation_peak']:.3g} | {r['momentum_drift']:.2g} | {r['max_inertial_tip_error']:.3g} |"
              for name, r in m.items()]
    lines += [
        "",
        "The reactionless path leaves the spacecraft still; the others turn it and leave it turned. Table I as "
        f"printed on the same base: its plane path turns it by {ti['plane']:.3g} rad, the reaction null-space path "
        f"planned with the floating base's attitude row by {ti['rns']:.2g} rad.",
        "",
        _fig("fig6_attitude.png"),
        "",
    ]
    return lines
