"""The compliant-base section (beyond the paper): the paper's motions on a base that rocks on its springs (a truck,
a rover), the reactionless motion against input shaping, Fig. 7, and their section of ``report.md``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..arm import Arm
from ..cases import build_case
from ._common import _fig


def compliant_section(arm: Arm, out: Path) -> dict[str, Any]:
    """Return the report's ``compliant``: ``arm`` (a fixed-base arm, gravity as it has) on the example platform,
    the Cartesian motion unshaped, ZV- and ZVD-shaped, and the reactionless motion, on the nominal base and on the
    base mistuned by +-20 % in frequency; Table I as printed on the nominal base; and Fig. 7 drawn into ``out``.

    The rows are :meth:`~zrm_pin.compliant_study.CompliantComparison.rows`; ``modes`` the nominal base's
    servo-held modes at the start (what the shapers are tuned to), ``rigid_mode_hz`` its rigid-arm mode.
    """
    from ..compliant_study import MISTUNING, compare_on_compliant
    from ..model.compliant import EXAMPLE_COMPLIANT, load_compliant
    from ..show.figures import save_png
    from ..show.figures.compliant import plot_compliant
    from ..simulation.compliant import simulate_compliant

    base = EXAMPLE_COMPLIANT
    studies = {kind: compare_on_compliant(arm, base, kind) for kind in ("zv", "zvd")}
    zv = studies["zv"]
    q0 = build_case("cartesian", arm).trajectory.sample([0.0])[0][0]
    rigid = load_compliant(arm.robot, base, q0).modes()
    shapers = {kind: {"cut": s.cut, "lengthening": s.runs["cartesian shaped"].duration - s.runs["cartesian"].duration,
                      "mistuned_left": [r["cartesian shaped"].residual_attitude / r["cartesian"].residual_attitude
                                        for _, r in sorted(s.mistuned.items())]}
               for kind, s in studies.items()}
    table = Arm.table_i(gravity=arm.gravity != 0)
    table_run = simulate_compliant(table, build_case("reactionless", table).trajectory, base, name="Table I")
    runs = {"cartesian": zv.runs["cartesian"], "cartesian ZV-shaped": zv.runs["cartesian shaped"],
            "cartesian ZVD-shaped": studies["zvd"].runs["cartesian shaped"], "reactionless": zv.runs["reactionless"]}
    save_png(plot_compliant(runs, f"the Fig. 5 motions on the {base.describe()}"), out / "fig7_compliant.png")
    named = {"zv": "cartesian ZV-shaped", "zvd": "cartesian ZVD-shaped"}
    rows: list[dict[str, Any]] = [
        r | {"motion": named[kind]} if r["motion"] == "cartesian shaped" else r
        for kind, s in studies.items() for r in s.rows() if kind == "zv" or r["motion"] == "cartesian shaped"]
    order = ("cartesian", "cartesian ZV-shaped", "cartesian ZVD-shaped", "reactionless")
    rows.sort(key=lambda r: (abs(r["frequency_factor"] - 1.0) > 1e-12, r["frequency_factor"], order.index(r["motion"])))
    return {"base": base.describe(), "gravity": arm.gravity, "mistuning": MISTUNING, "modes": zv.modes.summary(),
            "rigid_mode_hz": float(rigid.hertz[0]), "damped_period": zv.modes.damped_period(),
            "rows": rows, "shapers": shapers,
            "table_i_reactionless": {"base_residual_attitude": table_run.residual_attitude,
                                     "tip_residual": table_run.tip_residual},
            "reactionless_tip_residual": zv.runs["reactionless"].tip_residual,
            "energy_balance_error": max(r.energy_balance_error / r.energy_scale for r in zv.runs.values())}


def format_compliant(c: dict[str, Any]) -> list[str]:
    """Return the report's section on the arm on a compliant base."""
    hz, zeta = c["modes"]["base_mode_frequencies_hz"][0], c["modes"]["base_mode_damping_ratios"][0]
    m = c["mistuning"]
    zv, zvd = c["shapers"]["zv"], c["shapers"]["zvd"]
    lines = [
        "## Beyond the paper: the arm on a compliant base (a truck, a rover)",
        "",
        f"On a vehicle the base rocks on its suspension. The exact design (gravity {c['gravity']:g} m/s^2) on the "
        f"example {c['base']} (made-up numbers, no real vehicle's), its motors tracking the planned joint angles "
        "relative to the base under the fixed-base computed torque (the derivation: zrm_pin's "
        "`docs/compliant_base.md`). The base's mode at the start, the servo holding the joints: "
        f"{hz:.4g} Hz, damping ratio {zeta:.3g} (with the joints rigid: {c['rigid_mode_hz']:.4g} Hz); the shapers "
        f"are tuned to it (damped period {c['damped_period']:.4g} s). Residuals after each motion ends: the largest "
        "base rotation from its final equilibrium and the tip's largest distance from the goal in the ground frame; "
        f"the mistuned bases have springs ({1 - m:g})^2 and ({1 + m:g})^2 times as stiff, the shaper still tuned to "
        "the nominal one:",
        "",
        "| base frequency | motion | duration [s] | residual rotation [rad] | tip residual [m] | "
        "vibration energy [J] |",
        "|---|---|---|---|---|---|",
    ]
    lines += [f"| x{r['frequency_factor']:g} ({r['base_mode_hz']:.3g} Hz) | {r['motion']} | {r['duration']:.4g} | "
              f"{r['base_residual_attitude']:.3g} | {r['tip_residual']:.3g} | {r['base_residual_energy']:.3g} |"
              for r in c["rows"]]
    left, zvd_left = zv["mistuned_left"], zvd["mistuned_left"]
    lines += [
        "",
        f"ZV shaping cuts the Cartesian motion's residual rotation by {100 * zv['cut']:.2f} % at the modelled "
        f"frequency, for a move {zv['lengthening']:.4g} s longer (half the damped period); ZVD by "
        f"{100 * zvd['cut']:.2f} %, {zvd['lengthening']:.4g} s longer. On the base {100 * m:g} % lower in frequency "
        f"ZV leaves {100 * left[0]:.3g} % of the unshaped residual, {100 * m:g} % higher {100 * left[1]:.3g} % (ZVD "
        f"{100 * zvd_left[0]:.3g} % and {100 * zvd_left[1]:.3g} %). The reactionless "
        "motion needs no tuning and no extra time: it puts no moment on the base, whatever its springs (its tip "
        f"residual, {c['reactionless_tip_residual']:.3g} m, is the servo's own tracking error at the end of the move, "
        "the same on every base). Table I as "
        "printed, not exactly balanced, leaves "
        f"{c['table_i_reactionless']['base_residual_attitude']:.3g} rad on the nominal base after its reactionless "
        "motion. The energy balance of these runs closes to "
        f"{c['energy_balance_error']:.1g} of their energy flow.",
        "",
        _fig("fig7_compliant.png"),
        "",
    ]
    return lines
