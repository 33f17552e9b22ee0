"""The spatial-arm section (beyond the paper, its last paragraph): two planar modules of the paper's kind in series,
a part of the design search run here, the penalty, the layer balance, the conditioning figure (Fig. 8), a
reaction-free 3-D tip line against the min-norm line on the same path, and the rns line's joint angles replayed in
MuJoCo; and their section of ``report.md``.

The search here is the default design against the few :data:`ALTERNATIVES` of the search's grid, ranked by
:func:`~zrm_pin.spatial.search.rank` (few enough for ``zrm reproduce``); the whole grid is
``python -m zrm_pin.spatial.search`` (``docs/spatial.md``). The penalty of every mount of the grid is computed
beside it (a design without its home costs little). The lines are replayed in MuJoCo from their CSV
(:func:`~zrm_pin.spatial.replay.mujoco_replay`: the joint angles and times only, as another engine would read them).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._common import _fig

__all__ = ["ALTERNATIVES", "LINE_DIRECTION", "LINE_LENGTH", "format_spatial_section", "spatial_section"]

#: The alternatives the section evaluates beside the default design, each differing from it in one respect (all of
#: the search's grid, :mod:`zrm_pin.spatial.search`): module 2's axis diagonal to link 9, its axis across link 9
#: (both in link 9's plane, across z), and the next smaller scale.
ALTERNATIVES: tuple[dict[str, Any], ...] = ({"axis": (-1.0, 1.0, 0.0)}, {"axis": (0.0, 1.0, 0.0)}, {"scale": 0.35})

#: The tip line of the section: from home, :data:`LINE_LENGTH` [m] along this direction (normalised; mostly along
#: z, so that the tip leaves module 1's plane).
LINE_DIRECTION = (0.1, 0.2, 0.97)
LINE_LENGTH = 0.1

#: The section's figure.
FIGURE = "fig8_spatial.png"

#: The plans' keys the section keeps.
_PLAN_KEYS = ("peak_base_force", "peak_base_moment", "tip_line_error", "goal_tip_error", "max_cm_offset",
              "min_sigma", "min_limit_slack", "min_flat_margin", "peak_joint_rate", "reactionless",
              "reactionless_tolerance", "duration", "samples")


def spatial_section(out: Path) -> dict[str, Any]:
    """Return the report's ``spatial`` and draw Fig. 8 into the folder ``out`` (see the module).

    Returns:
        ``designs`` (the default design and the :data:`ALTERNATIVES`: ``axis``, ``mount`` [m], ``scale``), ``rows``
        (:meth:`~zrm_pin.spatial.search.Candidate.as_dict`, best first), ``default_first`` (whether the default
        design ranks first), the default arm's :meth:`~zrm_pin.spatial.arm.SpatialArm.summary` (``design``,
        ``penalty``, ``layers``, ``check``, ``home``, ``home_tip``, ``reach``, ...), ``mounts`` (each mount's
        least-mass and fixed-place added mass [kg]),
        ``line`` (its direction, length [m], goal [m] and each method's plan summary), ``replay`` (each method's
        :func:`~zrm_pin.spatial.replay.mujoco_replay`), ``sigma_floor``, ``slack_reserve`` [rad] and ``figure``.
    """
    from ..show.figures import save_png
    from ..show.figures.spatial import plot_conditioning
    from ..spatial.arm import SpatialArm, fixed_place_penalty
    from ..spatial.design import DEFAULT_AXIS, DEFAULT_MOUNT, DEFAULT_SCALE, design_spatial
    from ..spatial.home import SIGMA_FLOOR, SLACK_RESERVE
    from ..spatial.plan import METHODS, plan_spatial
    from ..spatial.replay import mujoco_replay
    from ..spatial.search import MOUNTS, evaluate, rank

    default: dict[str, Any] = {"axis": DEFAULT_AXIS, "mount": DEFAULT_MOUNT, "scale": DEFAULT_SCALE}
    designs = [default, *({**default, **change} for change in ALTERNATIVES)]
    chosen, *others = (evaluate(k["axis"], k["mount"], k["scale"]) for k in designs)
    rows = rank([chosen, *others])
    arm = SpatialArm(chosen.design, chosen.home)
    summary = arm.summary()
    mounts = []
    for m in MOUNTS:
        d = design_spatial(DEFAULT_AXIS, m, DEFAULT_SCALE)
        mounts.append({"mount": m, "added_mass": d.added_mass, "added_per_module2_mass": d.added_mass / d.mass2}
                      | fixed_place_penalty(d))
    u = np.asarray(LINE_DIRECTION, dtype=float) / np.linalg.norm(LINE_DIRECTION)
    goal = arm.home.tip + LINE_LENGTH * u
    plans = {m: plan_spatial(arm, goal, method=m, gravity=False) for m in METHODS}
    line = {"direction": u.tolist(), "length": LINE_LENGTH, "goal": goal.tolist(),
            **{m: {k: p.summary()[k] for k in _PLAN_KEYS} for m, p in plans.items()}}
    axes = [c for c in rows if c.design.scale == DEFAULT_SCALE and c is not chosen]
    save_png(plot_conditioning([chosen, *axes]), out / FIGURE)
    return {"designs": [{k: list(v) if k == "axis" else v for k, v in d.items()} for d in designs],
            "rows": [c.as_dict() for c in rows], "default_first": rows[0] is chosen,
            **summary, "mounts": mounts, "line": line,
            "replay": {m: mujoco_replay(arm, p) for m, p in plans.items()},
            "sigma_floor": SIGMA_FLOOR, "slack_reserve": SLACK_RESERVE, "figure": FIGURE}


def _vec(v: list[float], fmt: str = ".2f") -> str:
    return "(" + ", ".join(f"{x:{fmt}}" for x in v) + ")"


def format_spatial_section(sp: dict[str, Any]) -> list[str]:
    """Return the report's section on the spatial arm."""
    d, pen, lay, reach, check = sp["design"], sp["penalty"], sp["layers"], sp["reach"], sp["check"]
    best = sp["rows"][0]
    lines = [
        "## Beyond the paper: the spatial arm, two modules in series",
        "",
        "The paper ends (Section V) with a manipulator of two reactionless planar modules in series, whose "
        "\"design would be far from trivial\". zrm_pin designs it (`zrm design --arm spatial`; the physics: zrm_pin's "
        "`docs/spatial.md`): module 1 is the exact design, module 2 its copy at a scale s (lengths x s, masses x "
        "s^3, inertias x s^5) on module 1's link 9, its motor axis u fixed in link 9's frame. Module 2's CM stays at "
        "its base point O2, so module 1 is re-balanced for it as for a point mass there (counter-masses of least "
        "added mass): the CM of all 18 links stays at O. Each link sits at its layer height and the layers are "
        "balanced, so the motion pushes no moment into the base on the flat qd3 = 0, h1 . qd1 = 0, h2 . pd = 0, "
        "which with the tip's three rows makes a square 6 x 6 system `[J; C]` for a reaction-free 3-D tip line.",
        "",
        "**The design search.** The default design (`spatial.design.DEFAULT_*`, the first row of the search's whole "
        "grid, `python -m zrm_pin.spatial.search`, which takes minutes) against alternatives of that grid run here, "
        "each differing from it in one respect. Each candidate gets its best home and is ranked by whether every "
        f"reaction-free straight line of {reach['radius']:g} m from home is admissible ({best['lines']} directions: "
        "solved, within both modules' joint limits, the smallest singular value of `[J; C]` above "
        f"{sp['sigma_floor']:g}), then by the added mass, then by whether the lines keep the joint limits by "
        f"{sp['slack_reserve']:g} rad, then by the conditioning:",
        "",
        "| axis (link 9 frame) | mount [m] | scale | module 2 [kg] | added [kg] | lines admissible | least sigma | "
        "least flat margin [rad] | least limit slack [rad] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    lines += [f"| {_vec(r['axis'])} | {r['mount']:g} | {r['scale']:g} | {r['module2_mass']:.3f} | "
              f"{r['added_mass']:.3f} | {r['admissible_lines']}/{r['lines']} | {r['min_sigma_square']:.3g} | "
              f"{r['min_flat_margin']:.3f} | {r['min_limit_slack']:.3f} |" for r in sp["rows"]]
    first = ("ranks first here too" if sp["default_first"] else
             "does NOT rank first here: the search's default needs rerunning")
    lines += [
        "",
        f"The default design (module 2 at scale {d['scale']:g}, {d['module2_mass']:.3f} kg, at "
        f"{d['mount']:g} m from S, axis {_vec(d['axis'])}) {first}.",
        "",
        f"**The penalty.** Module 1 carries {pen['added_mass']:.3f} kg of counter-mass for it "
        f"({pen['added_per_module2_mass']:.3f} times module 2's mass: " + ", ".join(
            f"{c['mass']:.3f} kg on link {c['link']} at {c['position']:.3f} m" for c in pen["counter_masses"])
        + f"), {pen['total_mass']:.3f} kg in all against the paper's arm's {pen['paper_arm_mass']:.3f} kg; module "
        f"1's sum of h_ii grows {pen['h_sum_ratio']:.3f} times. The mount sets the penalty (the fixed places of the "
        "planar re-balancing beside the least-mass placement, the same module 2):",
        "",
        "| mount on link 9 [m from S] | least-mass added [kg] | x module 2's mass | fixed places added [kg] |",
        "|---|---|---|---|",
    ]
    for m in sp["mounts"]:
        fixed = ("cannot balance it" if m["fixed_place_added_mass"] is None
                 else f"{m['fixed_place_added_mass']:.3f}")
        lines.append(f"| {m['mount']:g} | {m['added_mass']:.3f} | {m['added_per_module2_mass']:.3f} | {fixed} |")
    g = lay["paper_arm_nominal_G"]
    ln, rns, mn = sp["line"], sp["line"]["rns"], sp["line"]["min-norm"]
    rep, rep_mn = sp["replay"]["rns"], sp["replay"]["min-norm"]
    lines += [
        "",
        f"**The layers.** Balancing them moves a layer height by at most {pen['height_change'][0]:.4f} m in module 1 "
        f"and {pen['height_change'][1]:.4f} m in module 2, and leaves G_k = sum m_i z_i c_ik at "
        f"{max(lay['G1'] + lay['G2'], key=abs):.1e} kg m^2. The paper's planar arm has these terms too: on "
        f"a 1 cm stack of its links G = ({g[0]:.4f}, {g[1]:.4f}, {g[2]:.4f}) kg m^2, an angular momentum about "
        "the in-plane axes that its planar model does not see.",
        "",
        f"**Reach and conditioning.** From home (tip at {_vec(sp['home_tip'], '.3f')} m) {reach['admissible']} of "
        f"{reach['directions']} reaction-free lines of {reach['radius']:g} m are admissible, the least singular value "
        f"along them {reach['min_sigma_square']:.3g}, every parallelogram at least {reach['min_flat_margin']:.3f} rad "
        f"from flat and every joint limit at least {reach['min_limit_slack']:.3f} rad away. Fig. 8 shows the "
        "reaction-free tips around each searched axis's home, coloured by the square system's smallest singular "
        f"value, and the default design's lines. Pinocchio on {check['configurations']} configurations near home "
        f"puts the CM of the 18 links {check['max_cm_offset']:.1e} m from O at most.",
        "",
        _fig(FIGURE),
        "",
        f"**A reaction-free 3-D line.** From home, {ln['length']:g} m along {_vec(ln['direction'], '.3f')} (mostly "
        f"along z), a {rns['duration']:g} s quintic, gravity off, on the same straight path both ways; the base "
        "wrench measured by the general multibody layer on the 18-link URDF, and the CSV of joint angles replayed "
        "kinematically in MuJoCo on the exported model (velocities from the angles' differences in time):",
        "",
        "| method | peak base moment [N m] | peak base force [N] | tip from the line [m] | MuJoCo: closure gap [m] | "
        "CM from O [m] | angular momentum [kg m^2/s] |",
        "|---|---|---|---|---|---|---|",
        *(f"| {name} | {p['peak_base_moment']:.3g} | {p['peak_base_force']:.3g} | {p['tip_line_error']:.3g} | "
          f"{r['max_closure_gap']:.2g} | {r['max_cm_offset']:.2g} | {r['peak_angular_momentum']:.3g} |"
          for name, p, r in (("rns", rns, rep), ("min-norm", mn, rep_mn))),
        "",
        ("The rns line pushes no moment into the base (its peak within the reactionless tolerance "
         if rns["reactionless"] else "The rns line is NOT reactionless here (beyond the tolerance ")
        + f"{rns['reactionless_tolerance']:g} N m); the min-norm line's peak is {mn['peak_base_moment']:.3g} N m. "
        f"Neither pushes more than {max(rns['peak_base_force'], mn['peak_base_force']):.2g} N of dynamic force "
        "into the base: the CM stays at O whatever the joints do. Replayed in MuJoCo, the rns line's closures stay "
        f"within {rep['max_closure_gap']:.2g} m, its CM within {rep['max_cm_offset']:.2g} m of O, and its angular "
        f"momentum is {rep['peak_angular_momentum']:.2g} kg m^2/s against the min-norm line's "
        f"{rep_mn['peak_angular_momentum']:.3g}.",
        "",
    ]
    return lines
