"""Results put together for people: the design table and the paper's report.

Functions here compose the lower modules into plain dictionaries (JSON-ready,
SI units) and format them as text tables; :func:`reproduce` is the main job,
``zrm reproduce``. Every number the report prints is in ``summary.json``
(some shown in ms or %), computed by :func:`reproduce`; the paper's own
statements are the constants of :mod:`zrm_pin.cases` and :data:`PAPER_Q1_START`.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar
from tqdm import tqdm

from .arm import Arm
from .cases import CASES, PAPER_B, PAPER_DURATION, POINT_A, POINT_B, Case, build_case
from .errors import ChoiceError
from .files import atomic_folder, check_interrupt, csv_text, json_text, write_atomic
from .model.design import balance_residual, solve_balance
from .model.parameters import TABLE_I, Params
from .model.robot import CHECK_GRAVITY, check_balance, gravity_check_text, load_robot
from .planning.kinematics import pose_constant
from .planning.selfmotion import self_motion
from .simulation import SimulationResult, diagnose_overrun, simulate
from .simulation.held_timing import peak_torque_ratio
from .timing import QUINTIC_FLOOR, peak_torques

#: The paper's "reachable if the initial angle q1 is between 1.6 and 1.9 rad" (Section IV) [rad].
PAPER_Q1_START = (1.6, 1.9)

#: The figures of the report folder, each with what it shows (the caption report.md embeds it with).
FIGURES = {
    "fig3_reach.png": "Fig. 3 remade: the pose constants b of the start and goal and their overlap",
    "fig4_workspace.png": "Fig. 4 remade: the reactionless workspace of the paper's plane",
    "fig5_cases_exact.png": "Fig. 5 remade on the exact design: snapshots, motor torques, base moment",
    "fig5_cases_table_i.png": "Fig. 5 remade on Table I as printed",
    "toppra.png": "TOPPRA-timed reactionless path, simulated in closed loop: torques against the limits",
    "toppra_held.png": "TOPPRA held on the control clock, simulated in closed loop: torques against the limits",
    "fig6_attitude.png": "Beyond the paper: the example spacecraft's attitude under the Fig. 5 motions",
}

#: The cases the comparison page puts side by side, and its file name.
COMPARED = ("cartesian", "reactionless")
COMPARISON_PAGE = "motion_compare.html"

#: Weightings of Eq. (10)'s weighted minimum-norm solution tried against Table I's lc (name -> w_i).
_WEIGHTINGS = {"1": lambda p: np.ones(9), "m": lambda p: np.asarray(p.m), "m^2": lambda p: np.asarray(p.m) ** 2,
               "1/m": lambda p: 1.0 / np.asarray(p.m), "I": lambda p: np.asarray(p.I), "l": lambda p: np.asarray(p.l)}


def design_summary(params: Params, n: int = 1000, objective: str | None = None,
                   counter_mass_links: Iterable[int] = (), mass_budget: float | None = None,
                   links: str = "uniform") -> dict[str, Any]:
    """Return the designs of Eq. (10) for a parameter set and their Pinocchio checks.

    Args:
        params: The design as given (Table I by default on the CLI).
        n: Random configurations for each check.
        objective: A design objective (:data:`~zrm_pin.model.design.OBJECTIVES`), or None for none; with
            ``counter_mass_links``, ``mass_budget`` and ``links`` as :func:`~zrm_pin.model.design.balance`
            takes them.

    Returns:
        ``table_i`` (the given design: ``lc``, ``lambda``, ``h_diagonal``
        [kg m^2], ``residual`` = max |A lc - r| [kg m], ``check``);
        ``exact`` (Eq. 10's solution nearest the given ``lc``: ``lc`` [m],
        ``residual``, ``max_change`` [m], ``lambda``, ``h_diagonal``);
        ``paper_method`` (the weighted minimum-norm solution from scratch,
        weights m_i); ``weightings`` (for the weightings 1, m, m^2, 1/m, I, l:
        the largest distance of their minimum-norm lc from the given lc [m]);
        ``check`` (Pinocchio check of ``exact``). With an objective also ``objective`` (the chosen design,
        :meth:`~zrm_pin.model.design.Balanced.as_dict`, with ``check``, its Pinocchio check) and
        ``objectives`` (each of the three objectives on the same links, keyed ``"least-mass (counter-masses)"``
        and so on, and with counter-masses also the paper's ``"min-norm (moved CMs)"``: ``realisation``,
        ``statement``, ``penalty``, ``counter_masses``, ``mass_budget``, or ``error``, the one-line reason it
        has no solution).
    """
    extra = {} if objective is None else _objective_summary(params, n, objective, counter_mass_links,
                                                             mass_budget, links)
    exact = solve_balance(params, near=params.lc)
    scratch = solve_balance(params)

    def block(p: Params) -> dict[str, Any]:
        arm = Arm(p)
        return {"lc": list(p.lc), "lambda": arm.lam.tolist(), "h_diagonal": arm.h_diagonal.tolist(),
                "residual": float(np.abs(balance_residual(p)).max())}

    given = block(params) | {"check": check_balance(load_robot(params), n)}
    ex = block(exact) | {"max_change": float(np.abs(np.subtract(exact.lc, params.lc)).max())}
    weightings = {name: float(np.abs(np.subtract(solve_balance(params, weights=w(params)).lc, params.lc)).max())
                  for name, w in _WEIGHTINGS.items()}
    return {"table_i": given, "exact": ex, "paper_method": block(scratch) | {"weights": "m_i"},
            "weightings": weightings, "check": check_balance(load_robot(exact), n),
            "params": params.as_dict(),
            **extra}


def _objective_summary(params: Params, n: int, objective: str, counter_mass_links: Iterable[int],
                       mass_budget: float | None, links: str) -> dict[str, Any]:
    """Return ``objective`` (the chosen design and its Pinocchio check) and ``objectives`` (all compared)."""
    from .errors import ZrmError
    from .model.design import OBJECTIVES, balance

    chosen = balance(params, objective, counter_mass_links, mass_budget, links)
    chosen_links = list(chosen.counter_mass_links)  # checked by balance
    compared: list[tuple[str, list[int]]] = [("min-norm", [])] if chosen_links else []
    rows: dict[str, Any] = {}
    for name, cm in [*compared, *((name, chosen_links) for name in OBJECTIVES)]:
        key = f"{name} ({'counter-masses' if cm else 'moved CMs'})"
        try:
            b = balance(params, name, cm, mass_budget if name == "least-inertia" and cm else None, links)
        except ZrmError as exc:
            rows[key] = {"error": str(exc)}
            continue
        rows[key] = {"realisation": b.realisation, "statement": b.statement, "penalty": b.penalty.as_dict(),
                     "counter_masses": b.as_dict()["counter_masses"], "mass_budget": b.mass_budget}
    return {"objective": chosen.as_dict() | {"check": chosen.check(n)},
            "objectives": rows}


def format_design(s: dict[str, Any]) -> str:
    """Return the design summary as text tables."""
    p = s["params"]
    lines = ["Design (Eq. 10): CM distances lc [m]",
             f"{'i':>2} {'l [m]':>7} {'m [kg]':>7} {'I [kg m^2]':>10} {'lc given':>10} {'lc exact':>10} "
             f"{'lc min-norm':>11}"]
    for i in range(9):
        lines.append(f"{i + 1:>2} {p['l'][i]:7.3f} {p['m'][i]:7.3f} {p['I'][i]:10.4f} "
                     f"{s['table_i']['lc'][i]:10.4f} {s['exact']['lc'][i]:10.6f} {s['paper_method']['lc'][i]:11.4f}")
    lines.append("")
    lines.append(f"{'design':<22} {'Eq.10 residual':>14} {'lambda2':>9} {'lambda3':>9}")
    for key, label in (("table_i", "given (Table I)"), ("exact", "exact (nearest)"),
                       ("paper_method", "min-norm, w = m")):
        b = s[key]
        lines.append(f"{label:<22} {b['residual']:14.3e} {b['lambda'][1]:9.6f} {b['lambda'][2]:9.6f}")
    lines.append(f"exact design: largest change from the given lc = {s['exact']['max_change']:.3e} m")
    lines.append("")
    lines.append(f"Pinocchio check on {s['check']['configurations']} random configurations:")
    lines.append(f"{'':<16} {'max |h_ij|':>12} {'max dh_ii':>12} {'max |G|':>12} {'max |r_cm|':>12}")
    for key, label in (("table_i", "given"), ("check", "exact")):
        c = s[key]["check"] if key == "table_i" else s[key]
        lines.append(f"{label:<16} {c['max_off_diagonal']:12.3e} {c['max_diagonal_change']:12.3e} "
                     f"{c['max_gravity_torque_at_g']:12.3e} {c['max_cm_offset']:12.3e}")
    lines.append(f"(kg m^2, kg m^2, N m at g = {p['g']:g} m/s^2, m)")
    if p["g"] == 0:
        lines.append("g = 0: the gravity torques are zero by construction; the CM offset max |r_cm| is the balance "
                     f"that holds for any g (at g = {CHECK_GRAVITY:g} m/s^2 it gives max |G| "
                     f"{s['table_i']['check']['max_gravity_torque']:.3e} N m given, "
                     f"{s['check']['max_gravity_torque']:.3e} N m exact)")
    if "objective" in s:
        lines += ["", *_format_objective(s["objective"], s["objectives"])]
    return "\n".join(lines)


def _format_objective(o: dict[str, Any], rows: dict[str, Any]) -> list[str]:
    """Return the lines of a design objective's result and of the objectives compared."""
    from .model.design import BALANCE_RTOL
    from .model.rebalance import POSITIONS

    how = o["realisation"] + (f" on {o['links']} links" if o["links"] else "")
    lines = [f"Objective {o['objective']}, by {how}:", f"  solves: {o['statement']}"]
    if o["counter_masses"]:
        lines.append(f"  {'link':>4} {'position [m]':>13} {'from':>5} {'to':>3} {'mass [kg]':>10}")
        for c in o["counter_masses"]:
            frm, to = POSITIONS[c["link"]]
            lines.append(f"  {c['link']:>4} {c['position']:13.4g} {frm:>5} {to:>3} {c['mass']:10.4g}")
    q = o["params"]
    lines.append(f"  {'i':>2} {'m [kg]':>9} {'I [kg m^2]':>11} {'lc [m]':>10}  (the balanced links)")
    for i in range(9):
        lines.append(f"  {i + 1:>2} {q['m'][i]:9.4g} {q['I'][i]:11.4g} {q['lc'][i]:10.4g}")
    pen = o["penalty"]
    lines.append(f"  Eq. (10) residual {o['residual']:.3e} kg m")
    lines.append(f"  penalty: added mass {pen['added_mass']:.4g} kg; sum h_ii {pen['inertia_sum']:.4g} kg m^2 against "
                 f"{pen['baseline_inertia_sum']:.4g} kg m^2 for the baseline (x {pen['inertia_ratio']:.4g})")
    lines.append(f"  baseline: {o['baseline']}")
    c = o["check"]
    h, reach = pen["inertia_sum"], max(q["l"])  # balanced: H diagonal and constant, CM at O, to BALANCE_RTOL
    ok = (max(c["max_off_diagonal"], c["max_diagonal_change"]) <= BALANCE_RTOL * h
          and c["max_cm_offset"] <= BALANCE_RTOL * reach)
    lines.append(f"  Pinocchio check on {c['configurations']} configurations: max |h_ij| {c['max_off_diagonal']:.3e} "
                 f"kg m^2, max dh_ii {c['max_diagonal_change']:.3e} kg m^2, max |r_cm| {c['max_cm_offset']:.3e} m, "
                 f"{gravity_check_text(c)}: " + ("balanced" if ok else "NOT balanced"))
    lines += ["", "Objectives compared (same links and baseline):",
              f"  {'objective':<30} {'added mass [kg]':>15} {'sum h_ii [kg m^2]':>17} {'ratio':>7}"]
    for name, row in rows.items():
        if "error" in row:
            lines.append(f"  {name:<30} no solution: {row['error']}")
            continue
        r = row["penalty"]
        lines.append(f"  {name:<30} {r['added_mass']:15.4g} {r['inertia_sum']:17.4g} {r['inertia_ratio']:7.4g}")
    return lines


def appendix_agreement(params: Params, n: int = 200, seed: int = 0) -> dict[str, Any]:
    """Return how far Appendix A (corrected, and as printed) is from Pinocchio on random states.

    The corrected H, V, G against CRBA and RNEA come from :func:`zrm_pin.bench.verify_dynamics`
    (``max_dH`` [kg m^2], ``max_dV``, ``max_dG`` [N m], with the largest terms ``max_V``, ``max_G``
    to read them against); ``printed_v_error`` [N m] is the largest difference of the printed V
    (the erratum's sign) from Pinocchio's on the same kind of states.
    """
    from .bench import verify_dynamics
    from .model import analytic

    arm = Arm(params)
    out: dict[str, Any] = dict(verify_dynamics(arm, n, seed))
    rng = np.random.default_rng(seed)
    robot, zero = arm.robot, np.zeros(3)
    worst = 0.0
    for q, qd in zip(rng.uniform(-np.pi, np.pi, (n, 3)), rng.uniform(-5.0, 5.0, (n, 3)), strict=True):
        v_pin = robot.inverse_dynamics(q, qd, zero) - robot.gravity(q)
        worst = max(worst, float(np.abs(analytic.coriolis_as_printed(params, q, qd) - v_pin).max()))
    out["printed_v_error"] = worst
    return out


def largest_q1(arm: Arm, point: tuple[float, float]) -> float:
    """Return the largest q1 over a point's admissible self-motion [rad] (refined between the samples)."""
    best = -np.inf
    for piece in self_motion(arm, point):
        k = int(np.argmax(piece.q[:, 0]))
        best = max(best, float(piece.q[k, 0]))
        lo, hi = piece.alpha1[max(k - 1, 0)], piece.alpha1[min(k + 1, len(piece.alpha1) - 1)]
        if hi > lo:
            res = minimize_scalar(lambda a, pc=piece: -pc.at_scalar(a)[0][0], bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-12})
            best = max(best, -float(res.fun))
    return best


def simulation_csv(res: SimulationResult) -> str:
    """Return a simulated run as CSV: t, q, qd, qdd, q_ref, tau, base wrench, closure gap (SI units); on a floating
    base also the base's pose (x, y [m], theta [rad]) and the tip in the inertial frame [m]. Each header is
    ``name [unit]``."""
    head = (["t [s]"] + [f"{v}{i} [{unit}]" for v, unit in (("q", "rad"), ("qd", "rad/s"), ("qdd", "rad/s^2"),
                                                            ("q_ref", "rad"), ("tau", "N m")) for i in (1, 2, 3)]
            + [f"{f} [N]" for f in ("fx", "fy", "fz")] + [f"{n} [N m]" for n in ("nx", "ny", "nz")]
            + ["closure_gap [m]"])
    columns = [res.t, res.q, res.qd, res.qdd, res.q_ref, res.tau, res.wrench, res.closure_violation]
    if res.base_pose is not None and res.inertial_tip is not None:
        head += ["base_x [m]", "base_y [m]", "base_theta [rad]", "tip_x [m]", "tip_y [m]"]
        columns += [res.base_pose, res.inertial_tip]
    return csv_text(head, columns)


def report_files(html: bool = True) -> frozenset[str]:
    """Return the names of the files :func:`reproduce` writes (a folder holding only these is an old report)."""
    pages = {f"motion_{name}.html" for name in CASES} | {COMPARISON_PAGE} if html else set()
    return frozenset({*FIGURES, "summary.json", "report.md", *pages})


def reproduce(out_dir: str | os.PathLike[str] = "zrm-report", progress: bool | str = "auto", html: bool = True,
              configurations: int = 1000) -> dict[str, Any]:
    """Reproduce everything the paper reports, on the exact design and on Table I as printed.

    Writes into ``out_dir`` the figures of :data:`FIGURES`, ``motion_<case>.html`` (one animated page
    per case, exact design, when ``html``), ``summary.json`` and ``report.md`` (which embeds the
    figures): the names of :func:`report_files`. The report is built in a hidden temporary folder
    beside ``out_dir`` (``.<name>.<pid>.<host>.<random>.part``) and swapped in whole when it is
    complete, so an error or a signal leaves ``out_dir`` as it was (an older report stays intact)
    and no partial folder behind; a signal ends the build at the next section even where its
    exception was lost, and one that a SIGKILL left is removed by the next build (see
    :func:`zrm_pin.files.atomic_folder`). Two runs give byte-identical files.

    Args:
        out_dir: Report folder: a new name (its parent must exist), an empty folder, or an older
            report, which is replaced; a folder holding other files is refused.
        progress: Draw a progress bar on stderr: ``"auto"`` only when stderr is a terminal, True
            always, False never. An error is then printed on a line of its own.
        html: Export the animated pages.
        configurations: Random configurations of the design check.

    Returns:
        The summary written to ``summary.json``.

    Raises:
        InputFileError: ``out_dir`` cannot be written or replaced (checked before any work).
    """
    if progress not in (True, False, "auto"):
        raise ChoiceError("progress", progress, ("auto", "True", "False"))
    steps = 7 + 2 * len(CASES) + (len(CASES) if html else 0)
    with atomic_folder(out_dir, report_files(), what="zrm report") as out, _progress(progress, steps) as step:
        return _build(out, step, html, configurations)


@contextlib.contextmanager
def _progress(progress: bool | str, total: int) -> Iterator[Callable[[str], None]]:
    """Yield ``step(label)``, which advances a progress bar on stderr (drawn as ``progress`` says), and ends the
    build when a signal has arrived (:func:`~zrm_pin.files.check_interrupt`)."""
    terminal = sys.stderr.isatty() if hasattr(sys.stderr, "isatty") else False
    drawn = progress is True or (progress == "auto" and terminal)
    try:
        with tqdm(total=total, desc="zrm reproduce", unit="step", disable=not drawn, leave=False) as bar:

            def step(label: str) -> None:
                check_interrupt()
                bar.set_postfix_str(label)
                bar.update()

            yield step
    finally:
        if drawn and not terminal:  # frames end in a carriage return: end the line, so the next one is its own
            with contextlib.suppress(OSError, ValueError):
                sys.stderr.write("\n")
                sys.stderr.flush()


def _build(out: Path, step: Callable[[str], None], html: bool, configurations: int) -> dict[str, Any]:
    """Compute the report and write its files into the folder ``out``; return the summary."""
    from .planning.reach import reach
    from .planning.workspace import workspace
    from .show.figures import plot_attitude, plot_cases, plot_reach, plot_trajectory, plot_workspace, save_png
    from .show.viewer import export_comparison_html, export_html, shared_moment_scale

    summary: dict[str, Any] = {"units": "SI: rad, m, kg, s, N, N m",
                               "paper": {"start": POINT_A, "goal": POINT_B, "b": PAPER_B, "duration": PAPER_DURATION,
                                         "q1_start": PAPER_Q1_START}}
    summary["design"] = design_summary(TABLE_I, n=configurations)
    summary["appendix"] = appendix_agreement(TABLE_I)
    step("design")
    arm = Arm.exact()
    robot = arm.robot
    forward, backward = reach(arm, POINT_A, POINT_B), reach(arm, POINT_B, POINT_A)
    summary["reach"] = {"start": POINT_A, "goal": POINT_B, "b_start": forward.b_start, "b_goal": forward.b_goal,
                        "overlap": forward.overlap, "connected": forward.connected_b,
                        "separated": forward.separated_b, "q1_start": forward.q1_start,
                        "reachable": forward.reachable, "b_paper_in_overlap": any(
                            lo <= PAPER_B <= hi for lo, hi in forward.overlap),
                        "b_paper_connected": any(lo <= PAPER_B <= hi for lo, hi in forward.connected_b),
                        "q1_start_from_b": backward.q1_start, "goal_q1_max": largest_q1(arm, POINT_B),
                        "limits": arm.limits.describe()}
    save_png(plot_reach(arm, POINT_A, POINT_B, b_mark=PAPER_B), out / "fig3_reach.png")
    step("Fig. 3")
    ws = workspace(arm, PAPER_B)
    piece_ab = [ws.pieces[i].label if i >= 0 else None for i in ws.piece_of(np.array([POINT_A, POINT_B]))]
    summary["workspace"] = {"b": PAPER_B, "area": ws.area, "area_error": ws.area_error,
                            "raster_area": ws.raster_area, "raster_resolution": ws.resolution,
                            "pieces": [{"label": p.label, "area": p.area, "area_error": p.area_error}
                                       for p in ws.pieces],
                            "piece": {"A": piece_ab[0], "B": piece_ab[1]}}
    save_png(plot_workspace(ws, points={"A": POINT_A, "B": POINT_B}), out / "fig4_workspace.png")
    step("Fig. 4")
    runs: dict[str, dict[str, SimulationResult]] = {}
    cases: dict[str, Case] = {}
    for design, key in (("exact", "cases"), ("table-i", "cases_table_i")):
        arm_d = arm if design == "exact" else Arm.design(design)
        runs[design], summary[key] = {}, {}
        for name in CASES:
            case = build_case(name, arm_d)
            if design == "exact":
                cases[name] = case
            res = simulate(arm_d, case.trajectory)
            runs[design][name] = res
            summary[key][name] = res.summary() | {
                "description": case.description, "b_start": float(pose_constant(arm_d, case.q_start)),
                "b_goal": float(pose_constant(arm_d, case.q_goal)),
                "peak_base_moment_time": float(res.t[np.argmax(np.abs(res.wrench[:, 5]))])}
            step(f"{design} {name}")
        tag = "exact" if design == "exact" else "table_i"
        fig = plot_cases(arm_d, {n: runs[design][n] for n in ("cartesian", "joint", "reactionless")},
                         f"Fig. 5 remade: {'Table I made exact' if design == 'exact' else 'Table I as printed'}, "
                         f"A to B in {PAPER_DURATION:g} s")
        save_png(fig, out / f"fig5_cases_{tag}.png")
    ex = summary["cases"]
    moment = {n: c["peak_base_moment"] for n, c in ex.items()}
    summary["comparison"] = {"joint_over_cartesian": moment["joint"] / moment["cartesian"],
                             "joint_nearest_over_cartesian": moment["joint-nearest"] / moment["cartesian"],
                             "cartesian_over_reactionless": moment["cartesian"] / max(moment["reactionless"], 1e-300),
                             "joint_over_reactionless": moment["joint"] / max(moment["reactionless"], 1e-300)}
    quintic_case, toppra_case, held = cases["reactionless"], cases["toppra"], cases["toppra-held"].held
    assert held is not None  # the toppra-held case always carries how it was made
    limit = peak_torques(quintic_case.trajectory, robot.inverse_dynamics)
    overrun = diagnose_overrun(robot, toppra_case.trajectory, limit)
    summary["timing"] = {"quintic_duration": quintic_case.trajectory.duration,
                         "toppra_duration": toppra_case.trajectory.duration,
                         "toppra_over_quintic": toppra_case.trajectory.duration / quintic_case.trajectory.duration,
                         "quintic_floor": QUINTIC_FLOOR, "torque_limit": limit.tolist(),
                         "toppra_peak_torque_ratio": float(np.max(
                             peak_torques(toppra_case.trajectory, robot.inverse_dynamics) / limit)),
                         "simulated_peak_torque_ratio": peak_torque_ratio(runs["exact"]["toppra"], limit),
                         "overrun": overrun.summary(), "held": held.summary(),
                         "held_simulated_peak_torque_ratio": peak_torque_ratio(runs["exact"]["toppra-held"], limit)}
    for name, png, label in (("toppra", "toppra.png", "TOPPRA-timed reactionless path"),
                             ("toppra-held", "toppra_held.png", "TOPPRA held on the control clock")):
        res = runs["exact"][name]
        title = f"{label} (closed loop): peak torque {peak_torque_ratio(res, limit):.4f} of the limits"
        save_png(plot_trajectory(res.t, res.q, res.tau, res.wrench[:, 5], title, limit), out / png)
    step("timing")
    summary["real_arm"] = real_arm_summary(arm, configurations)
    step("real arm")
    summary["not_decoupled"] = not_decoupled_summary(arm)
    step("reaction null space")
    summary["floating"], attitude_runs = floating_summary(arm)
    save_png(plot_attitude(attitude_runs), out / "fig6_attitude.png")
    step("floating base")
    if html:
        scale = shared_moment_scale(res.wrench[:, 5] for res in runs["exact"].values())
        summary["pages"] = {"moment_scale": scale, "compared": list(COMPARED)}
        for name, res in runs["exact"].items():
            export_html(out / f"motion_{name}.html", robot, res.t, res.q, res.wrench[:, 5],
                        title=f"{name}: {cases[name].description}", moment_scale=scale)
            step(f"{name}.html")
        export_comparison_html(out / COMPARISON_PAGE, robot,
                               {n: (runs["exact"][n].t, runs["exact"][n].q, runs["exact"][n].wrench[:, 5])
                                for n in COMPARED}, moment_scale=scale)
    write_atomic(out / "summary.json", json_text(summary))
    write_atomic(out / "report.md", format_report(summary))
    return summary


def _iv(intervals: list) -> str:
    return ", ".join(f"[{lo:.3f}, {hi:.3f}]" for lo, hi in intervals) or "none"


def _pt(p: Any) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f})"


#: The real arm of the report: a payload at the end effector [kg] and motors (rotor inertia [kg m^2], gear ratio).
REAL_PAYLOAD = 0.5
REAL_MOTORS = (1e-4, 50.0)


def real_arm_summary(arm: Arm, configurations: int = 1000) -> dict[str, Any]:
    """Return what a payload, geared motors and joint friction do to the paper's motion, and the cures.

    * ``payload``: a :data:`REAL_PAYLOAD` kg payload on ``arm``: its balance effects, the reactionless plan's
      peak base moment without re-balancing, and the re-balancing's penalty;
    * ``motors``: rotors of :data:`REAL_MOTORS`: the motor-aware plane's simulated peak base moment and the
      naive plane's (the plane of h_ii alone, planned on the ideal arm, run on the motored one);
    * ``friction``: :func:`~zrm_pin.simulation.friction_study` on ``arm`` (compensated exactly, half, not).
    """
    from .model.hardware import Motors, Payload
    from .model.rebalance import rebalance
    from .motion import plan
    from .simulation import friction_study

    loaded = arm.with_payload(Payload(REAL_PAYLOAD))
    effects = loaded.balance_effects(n=configurations)
    before = plan(loaded, POINT_A, POINT_B)
    r = rebalance(loaded)
    after = plan(r.arm, POINT_A, POINT_B)
    payload = {"mass": REAL_PAYLOAD, "cm_offset": effects.cm_offset, "off_diagonal": effects.off_diagonal,
               "lam": effects.lam.tolist(), "ideal_lam": effects.ideal_lam.tolist(),
               "lam_variation": effects.lam_variation,
               "b": before.b, "peak_base_moment": before.summary()["peak_base_moment"],
               "reactionless": before.summary()["reactionless"],
               "rebalanced_peak_base_moment": after.summary()["peak_base_moment"],
               "rebalanced_reactionless": after.summary()["reactionless"], "penalty": r.penalty(),
               "counter_masses": [{"link": c.link, "position": c.position, "mass": m}
                                  for c, m in zip(r.counter_masses, r.masses, strict=True)]}
    j, n = REAL_MOTORS
    motored = arm.with_motors(Motors((j, j, j), (n, n, n)))
    aware = simulate(motored, build_case("reactionless", motored).trajectory)
    naive = simulate(motored, build_case("reactionless", motored.ideal).trajectory)
    motors = {"rotor_inertia": j, "gear_ratio": n, "lam": motored.lam.tolist(), "naive_lam": arm.lam.tolist(),
              "aware_peak_base_moment": aware.summary()["peak_base_moment"],
              "naive_peak_base_moment": naive.summary()["peak_base_moment"]}
    return {"payload": payload, "motors": motors, "friction": friction_study(arm).summary()}


#: The initial tip offset [m] and the plant's mass error (fraction, every link) of the controller comparison.
OFFSET = (0.005, 0.0)
MASS_ERROR = 0.01


def not_decoupled_summary(arm: Arm) -> dict[str, Any]:
    """Return the reaction null space at work, gravity off: the plane and RNS plans on arms that are not
    decoupled (Table I as printed, a payload not re-balanced), and plain computed torque against reaction-free
    feedback from a tip offset of :data:`OFFSET`, on ``arm`` and on a plant :data:`MASS_ERROR` heavier."""
    from dataclasses import replace

    from .model.hardware import Payload
    from .motion import plan
    from .simulation import compare_controllers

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
    from .model.hardware import EXAMPLE_BASE
    from .motion import plan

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


def _format_floating(fl: dict[str, Any]) -> list[str]:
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
        "![" + FIGURES["fig6_attitude.png"] + "](fig6_attitude.png)",
        "",
    ]
    return lines


def _format_not_decoupled(nd: dict[str, Any]) -> list[str]:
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


def _format_real_arm(ra: dict[str, Any]) -> list[str]:
    """Return the report's section on the real arm (payload, motors, friction)."""
    p, mo, f = ra["payload"], ra["motors"], ra["friction"]
    pen = p["penalty"]
    cases = f["cases"]
    masses = ", ".join(f"{c['mass']:.3f} kg on link {c['link']}" for c in p["counter_masses"] if c["mass"] > 0)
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
        f"- **Re-balanced** (`zrm design --payload {p['mass']:g} --write-params FILE`) by counter-masses ({masses}; "
        f"{pen['added_mass']:.3f} kg added, sum of h_ii x {pen['h_ratio']:.3f}), the loaded arm's motion puts "
        f"**{p['rebalanced_peak_base_moment']:.2g} N m** on the base (reactionless: "
        f"{str(p['rebalanced_reactionless']).lower()}).",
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


def format_summary(s: dict[str, Any]) -> str:
    """Return the short table ``zrm reproduce`` prints."""
    lines = [f"{'case':<14} {'design':<8} {'peak n_B [N m]':>15} {'peak dyn. force [N]':>20} "
             f"{'closure [m]':>12} {'duration [s]':>12} {'torque/limit':>12}"]
    limit = np.asarray(s["timing"]["torque_limit"])
    for key, label in (("cases", "exact"), ("cases_table_i", "table-i")):
        for name, c in s[key].items():
            lines.append(f"{name:<14} {label:<8} {c['peak_base_moment']:15.3e} {c['peak_dynamic_base_force']:20.3e} "
                         f"{c['max_constraint_violation']:12.1e} {c['duration']:12.3f}"
                         + (f" {np.max(np.asarray(c['peak_torque']) / limit):12.4f}"
                            if key == "cases" and name.startswith("toppra") else ""))
    r, paper = s["reach"], s["paper"]
    lines.append(f"Fig. 3: b overlap {_iv(r['overlap'])} rad; initial q1 (at A) {_iv(r['q1_start'])} rad "
                 f"(paper: {paper['q1_start'][0]:g} to {paper['q1_start'][1]:g})")
    w = s["workspace"]
    lines.append(f"Fig. 4: workspace of b = {w['b']:g} rad: {w['area']:.4f} m^2 (estimated error {w['area_error']:.1e} "
                 f"m^2) in {len(w['pieces'])} pieces; A in piece {w['piece']['A']}, B in piece {w['piece']['B']}")
    t, h = s["timing"], s["timing"]["held"]
    lines.append(f"TOPPRA: {t['toppra_duration']:.3f} s against the quintic's {t['quintic_duration']:.3f} s; "
                 f"peak torque over the limits (the quintic's peaks): planned {t['toppra_peak_torque_ratio']:.4f}, "
                 f"simulated in closed loop {t['simulated_peak_torque_ratio']:.4f}")
    lines.append(f"toppra-held: {h['duration']:.3f} s ({h['duration_ratio']:.5f} of TOPPRA's), simulated in closed "
                 f"loop {t['held_simulated_peak_torque_ratio']:.4f} of the limits")
    fl = s["floating"]
    lines.append(f"on the example spacecraft {fl['base']['name']} (gravity off): peak attitude " + ", ".join(
        f"{name} {m['base_attitude_peak']:.3g} rad" for name, m in fl["motions"].items()))
    return "\n".join(lines)


def _case_lines(cases: dict[str, Any]) -> list[str]:
    """Return one line per case: its name and how it was made."""
    return [f"- **{name}**: {c['description']}." for name, c in cases.items()]


def format_report(s: dict[str, Any]) -> str:
    """Return ``report.md``: each result beside what the paper states, with the figures embedded."""
    d, a, r, w, t = s["design"], s["appendix"], s["reach"], s["workspace"], s["timing"]
    ex, ti, cmp, paper = s["cases"], s["cases_table_i"], s["comparison"], s["paper"]
    o, h = t["overrun"], t["held"]
    rl = ex["reactionless"]["peak_base_moment"]
    closest = min(d["weightings"], key=d["weightings"].get)
    q1_lo, q1_hi = paper["q1_start"]

    backed = (f"after {h['iterations']} timings, the limits backed off by {100 * h['backoff']:.2f} %"
              if h["iterations"] > 1 else "at the first timing, the limits not backed off")

    def fig(name: str) -> str:
        return f"![{FIGURES[name]}]({name})"

    lines = [
        "# zrm_pin: the zero-reaction manipulator reproduced",
        "",
        "Papadopoulos and Abu-Abed, *Design and Motion Planning for a Zero-Reaction Manipulator*. "
        "Every number below was computed by `zrm reproduce` and is in `summary.json` (SI units: rad, m, kg, s, N, "
        "N m; a few shown in ms or %). Two designs: **exact** (Table I's lc moved to the nearest exact solution of "
        "Eq. 10) and **Table I as printed**.",
        "",
        "## Design (Section III, Eq. 10, Table I)",
        "",
        "| what | paper | computed |",
        "|---|---|---|",
        f"| Table I satisfies Eq. (10) | stated | to {d['table_i']['residual']:.2e} kg m only (the printed digits) |",
        f"| Table I made exact | - | largest lc change {d['exact']['max_change']:.2e} m |",
        f"| H diagonal (exact design, {d['check']['configurations']} random q) | Eq. (9) | largest off-diagonal "
        f"{d['check']['max_off_diagonal']:.1e} kg m^2 (Table I as printed: "
        f"{d['table_i']['check']['max_off_diagonal']:.1e}) |",
        f"| G = 0, CM fixed at O | stated | max torque {d['check']['max_gravity_torque']:.1e} N m, CM offset "
        f"{d['check']['max_cm_offset']:.1e} m (printed: {d['table_i']['check']['max_gravity_torque']:.1e} N m, "
        f"{d['table_i']['check']['max_cm_offset']:.1e} m) |",
        f"| lambda = [1, h22/h11, h33/h11] | - | [1, {d['exact']['lambda'][1]:.6f}, {d['exact']['lambda'][2]:.6f}] |",
        "| weighted minimum-norm solution | weights not given | none of the weightings "
        + ", ".join(d["weightings"]) + f" gives Table I's lc: the closest ({closest}) is "
        f"{d['weightings'][closest]:.3f} m away; zrm_pin's w = m solution is in `zrm design` |",
        "",
        "**Erratum.** Appendix A prints the second term of v2 as `-(m8 l7 lc8 + m9 l5 lc9) sin(q2-q3) qd3^2`; "
        "Lagrange's equations and Pinocchio's RNEA give `-(m8 l7 lc8 - m9 l5 lc9) sin(q2-q3) qd3^2`. "
        f"On {a['states']} random states of Table I, H (A1), the corrected V (A2) and G (A3) agree with Pinocchio "
        f"to {a['max_dH']:.1e} kg m^2, {a['max_dV']:.1e} N m and {a['max_dG']:.1e} N m (against terms up to "
        f"{a['max_offdiag_H']:.1e} kg m^2, {a['max_V']:.1e} N m and {a['max_G']:.1e} N m); V as printed is off by "
        f"up to {a['printed_v_error']:.1e} N m.",
        "",
        "## Reachability (Section IV, Fig. 3)",
        "",
        f"Limits: {r['limits']} (the paper prints none).",
        "",
        fig("fig3_reach.png"),
        "",
        "| what | paper | computed |",
        "|---|---|---|",
        f"| b range of A {_pt(r['start'])} | Fig. 3 | {_iv(r['b_start'])} rad |",
        f"| b range of B {_pt(r['goal'])} | Fig. 3 | {_iv(r['b_goal'])} rad |",
        f"| b = {paper['b']:g} rad holds A and B | stated | {'yes' if r['b_paper_in_overlap'] else 'no'}: overlap "
        f"{_iv(r['overlap'])} rad |",
        f"| a motion joins A and B on b = {paper['b']:g} rad | implied | "
        f"{'yes' if r['b_paper_connected'] else 'no'}: both in one admissible piece for b in "
        f"{_iv(r['connected'])} rad (separated by a singular band: {_iv(r['separated'])}) |",
        f"| initial q1 from which the other point is reachable | {q1_lo:g} to {q1_hi:g} rad | {_iv(r['q1_start'])} "
        f"rad for start A; {_iv(r['q1_start_from_b'])} rad for start B |",
        "",
        f"The paper's sentence reads \"{_pt(paper['start'])} is reachable from {_pt(paper['goal'])} if the initial "
        f"angle q1 is between {q1_lo:g} and {q1_hi:g} rad\", which makes B the initial point; but no configuration of "
        f"B has q1 above {r['goal_q1_max']:.4f} rad, so {q1_lo:g}-{q1_hi:g} can only be the q1 of A, the initial "
        "point of Section V. The numbers match that reading.",
        "",
        "## Reactionless workspace (Fig. 4)",
        "",
        fig("fig4_workspace.png"),
        "",
        f"Area for b = {w['b']:g} rad: **{w['area']:.4f} m^2**, estimated error {w['area_error']:.1e} m^2 (the union "
        "of the images of the admissible (alpha1, alpha2) pieces, meshed at two steps; an occupancy raster of "
        f"{1e3 * w['raster_resolution']:g} mm cells reads {w['raster_area']:.4f} m^2, "
        f"{100 * (w['raster_area'] / w['area'] - 1):.1f} % high, the boundary cells counting whole). The paper gives "
        "the picture only, and says any two points of the workspace can be connected by a reactionless motion. "
        "That holds per piece: the bands where a parallelogram comes within the margin of flat split the plane's "
        f"admissible configurations into {len(w['pieces'])} pieces, and no motion on the plane crosses a band.",
        "",
        "| piece | area [m^2] | estimated error [m^2] |",
        "|---|---|---|",
        *[f"| {p['label']} | {p['area']:.4f} | {p['area_error']:.1e} |" for p in w["pieces"]],
        "",
        f"A lies in piece {w['piece']['A']}, B in piece {w['piece']['B']}.",
        "",
        "## Simulation of the paths (Section V, Fig. 5)",
        "",
        "Closed-loop mechanism (nine joints, three closures, Pinocchio constraint dynamics), computed torque, "
        f"A to B in {paper['duration']:g} s, quintic timing unless named, gravity on. The cases:",
        "",
        *_case_lines(ex),
        "",
        fig("fig5_cases_exact.png"),
        "",
        fig("fig5_cases_table_i.png"),
        "",
        "| case | design | peak base moment [N m] | of which dynamic | peak dynamic base force [N] | "
        "closure [m] | tracking [rad] | b at start / end [rad] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, cases in (("exact", ex), ("Table I", ti)):
        for name, c in cases.items():
            lines.append(f"| {name} | {label} | {c['peak_base_moment']:.3e} | {c['peak_dynamic_base_moment']:.3e} | "
                         f"{c['peak_dynamic_base_force']:.2e} | {c['max_constraint_violation']:.1e} | "
                         f"{c['max_tracking_error']:.1e} | {c['b_start']:.4f} / {c['b_goal']:.4f} |")
    lines += [
        "",
        f"- **Moments, as the paper says:** on the exact design the reactionless path's peak base moment is "
        f"{rl:.1e} N m (rounding), the Cartesian path's (case 1) {ex['cartesian']['peak_base_moment']:.3f} N m "
        f"({cmp['cartesian_over_reactionless']:.1e} times more) and the joint path's (case 2) "
        f"{ex['joint']['peak_base_moment']:.3f} N m ({cmp['joint_over_reactionless']:.1e} times more, "
        f"{cmp['joint_over_cartesian']:.2f} of case 1's): \"relatively high for cases 1 and 2\".",
        "- **Forces, unlike the paper's text:** the paper says non-reactionless motions transmit significant "
        "forces. They do not: the design fixes the CM whatever the path, so the dynamic base force is at "
        f"rounding level on all paths (at most {max(c['peak_dynamic_base_force'] for c in ex.values()):.1e}"
        " N on the exact design). Only the static weight "
        f"({ex['reactionless']['static_base_force']:.2f} N) remains.",
        f"- **Table I as printed** is not reactionless: its reactionless path puts "
        f"{ti['reactionless']['peak_base_moment']:.2e} N m on the base, "
        f"{ti['reactionless']['peak_dynamic_base_moment']:.1e} N m of it dynamic and the rest the weight acting "
        "at the CM offset of the rounded lc; its dynamic base force is "
        f"{ti['reactionless']['peak_dynamic_base_force']:.1e} N.",
        f"- **Where a joint path ends matters:** case 2 ends where case 1 ends, off the plane (b = "
        f"{ex['joint']['b_goal']:.4f} rad). The joint line to the configuration at B nearest q_A (joint-nearest) "
        f"ends close to the plane (b = {ex['joint-nearest']['b_goal']:.4f} rad), so its moment is only "
        f"{ex['joint-nearest']['peak_base_moment']:.4f} N m, {cmp['joint_nearest_over_cartesian']:.3f} of case 1's.",
        "",
        "## Beyond the paper: time-optimal reactionless motion (TOPPRA)",
        "",
        f"Under torque limits equal to the quintic's peak torques ({', '.join(f'{v:.4f}' for v in t['torque_limit'])}"
        f" N m), TOPPRA moves A to B in **{t['toppra_duration']:.3f} s** instead of {t['quintic_duration']:.3f} s "
        f"({t['toppra_over_quintic']:.4f} of it; the bound for a straight line with a constant mass matrix, "
        f"bang-bang against the quintic's peak acceleration, is sqrt(4 / (10 / sqrt(3))) = {t['quintic_floor']:.5f}) "
        f"and stays on the plane: simulated peak base moment {ex['toppra']['peak_base_moment']:.1e} N m. "
        f"Planned, its peak torque is {t['toppra_peak_torque_ratio']:.4f} of the limits; **simulated in closed loop it "
        f"is {t['simulated_peak_torque_ratio']:.4f}**: TOPPRA's timing breaks the limits it was made for.",
        "",
        fig("toppra.png"),
        "",
        f"**Where the overrun comes from.** The path acceleration switches sign at t = {o['switch_time']:.4f} s, "
        f"{1e3 * o['switch_lag']:.3f} ms before the next control instant (period {1e3 * o['dt']:g} ms); the planned "
        f"torque jumps there by {o['torque_jump']:.3f} times a limit while the controller holds the command of the "
        "instant before. At the next instant the rate error is the acceleration jump times that lag, and the "
        f"computed-torque feedback (Kd = {o['gains']['Kd']:g} 1/s, Kp = {o['gains']['Kp']:g} 1/s^2) adds "
        f"(Kd lag + Kp lag^2 / 2) times the jump: predicted peak {o['predicted_ratio']:.4f}, simulated "
        f"{o['closed_loop_ratio']:.4f} of the limits. The feedforward alone (zero gains) stays at "
        f"{o['feedforward_ratio']:.4f} of the limits (but drifts {o['feedforward_tracking_error']:.1e} rad off the "
        f"path), and at half the period the closed-loop peak falls to {o['half_period_ratio']:.4f}: the zero-order "
        "hold at the bang-bang switch makes the error, the feedback turns it into torque.",
        "",
        f"**A timing that keeps the limits in closed loop (toppra-held).** TOPPRA's timing stretched to a whole number "
        f"of {1e3 * h['dt']:g} ms control periods and resampled so that its path acceleration is constant over each "
        "period, as the controller holds its command: the feedback then has nothing to correct. It takes "
        f"**{h['duration']:.4f} s, {h['duration_ratio']:.5f} of TOPPRA's** (at most one control period longer), and "
        f"its simulated closed-loop peak torque is **{t['held_simulated_peak_torque_ratio']:.4f} of the limits** "
        f"(accepted within {100 * h['tolerance']:g} %, {backed}). It is made for "
        "that control period (and its divisors); `zrm simulate --case toppra-held` runs it.",
        "",
        fig("toppra_held.png"),
        "",
    ]
    lines += _format_real_arm(s["real_arm"])
    lines += _format_not_decoupled(s["not_decoupled"])
    lines += _format_floating(s["floating"])
    if "pages" in s:
        lines += [
            "## Motion pages",
            "",
            "One animated page per case on the exact design. Each is a self-contained HTML file (the viewer and the "
            "scene in one file, about 1 MB): open it in a web browser straight from this folder (double-click it, or "
            "`file://` its path), no server or network needed. It plays once on load; the time bar across the bottom "
            "replays, pauses and scrubs it and shows the time in seconds. Add `#t=<seconds>` to the address to open "
            "it paused at that time, e.g. "
            f"`motion_cartesian.html#t={ex['cartesian']['peak_base_moment_time']:.3f}` shows case 1 at its peak base "
            "moment.",
            "",
            *[f"- `motion_{name}.html`: {c['description']}." for name, c in ex.items()],
            f"- `{COMPARISON_PAGE}`: {' and '.join(s['pages']['compared'])} side by side, in step.",
            "",
            f"Every page draws the base moment as a bar on one scale, {s['pages']['moment_scale']:g} N m at full "
            "length, so that a near-zero moment looks near zero beside the others.",
            "",
        ]
    return "\n".join(lines)
