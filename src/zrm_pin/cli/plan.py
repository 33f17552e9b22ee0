"""``zrm reach``, ``zrm workspace`` and ``zrm plan``: whether a goal can be reached on a reactionless plane
(Fig. 3), the reactionless workspace of a plane (Fig. 4), and a planned and timed reactionless motion."""

from __future__ import annotations

import argparse

from ..errors import PlanningError
from ..files import output_batch, write_atomic
from ._common import (
    Command,
    _add_design,
    _add_limits,
    _add_tolerance,
    _arm,
    _emit,
    _fields,
    _finite,
    _output,
    _outputs,
    _point,
    _warn,
)

#: Most ``--point`` options ``zrm workspace`` takes.
MAX_POINTS = 10_000


def _cmd_reach(args: argparse.Namespace) -> None:
    from ..planning.reach import reach
    from ..show.figures import plot_reach, save_png

    _outputs(args, "png")
    arm = _arm(args)
    lim = arm.limits
    r = reach(arm, args.start, args.goal)
    obj = {"start": r.start, "goal": r.goal, "b_start": r.b_start, "b_goal": r.b_goal, "overlap": r.overlap,
           "connected": [c._asdict() for c in r.connected], "separated": r.separated_b,
           "start_pieces": r.start_pieces, "goal_pieces": r.goal_pieces, "separation": r.separation,
           "q1_start": r.q1_start, "q1_goal": r.q1_goal, "reachable": r.reachable, "limits": lim.describe()}
    if args.png:
        with output_batch():
            save_png(plot_reach(arm, args.start, args.goal), args.png)
    _emit(args, obj, r.summary() + f"\nlimits: {lim.describe()}")


def _cmd_workspace(args: argparse.Namespace) -> None:
    import numpy as np

    from ..planning.workspace import workspace
    from ..show.figures import plot_workspace, save_png

    _outputs(args, "png")
    points = [(x, y) for x, y in (args.point or [])]
    if len(points) > MAX_POINTS:
        raise PlanningError(f"--point is given {len(points)} times; give at most {MAX_POINTS} points")
    ws = workspace(_arm(args), args.b)
    contains = ws.contains(np.array(points)).tolist() if points else []
    piece = [ws.pieces[i].label if i >= 0 else None for i in ws.piece_of(np.array(points))] if points else []
    obj = {"b": args.b, "area": ws.area, "area_error": ws.area_error, "raster_area": ws.raster_area,
           "pieces": [{"label": p.label, "area": p.area, "area_error": p.area_error} for p in ws.pieces],
           "points": points, "contains": contains, "piece": piece, "limits": ws.limits.describe()}
    if args.png:
        with output_batch():
            save_png(plot_workspace(ws, points=points or None), args.png)
    lines = [f"reactionless workspace of b = {args.b:g} rad: {ws.area:.4f} m^2 (estimated error {ws.area_error:.1e} "
             f"m^2), in {len(ws.pieces)} pieces; a motion joins two points of one piece"]
    lines += [f"  piece {p.label}: {p.area:.4f} m^2" for p in ws.pieces]
    lines += [f"  point ({x:g}, {y:g}) m: " + (f"in piece {pc}" if pc else "outside")
              for (x, y), pc in zip(points, piece, strict=True)]
    lines.append(f"limits: {ws.limits.describe()}")
    _emit(args, obj, "\n".join(lines))


def _cmd_plan(args: argparse.Namespace) -> None:
    from ..motion import plan
    from ..show.figures import plot_trajectory, save_png

    _outputs(args, "csv", "png")
    m = plan(_arm(args), args.start, args.goal, b=args.b, timing=args.timing, duration=args.duration,
             tau_max=args.tau_max, vel_max=args.vel_max, tolerance=args.tolerance, method=args.method, path=args.path)
    with output_batch():  # both or neither
        if args.csv:
            write_atomic(args.csv, m.csv())
        if args.png:
            save_png(plot_trajectory(m.t, m.q, m.tau, m.wrench[:, 5],
                                     f"{m.trajectory.kind} motion on b = {m.b:.4f} rad", m.tau_max), args.png)
    s = m.summary()
    rounding = m.reaction.reactionless and m.reaction.peak_base_moment > m.reaction.tolerance  # judged by the floor
    _emit(args, s, f"{s['reason']}\n" + _fields(s) + (f"\n{m.reaction.text}" if rounding else ""))
    _warn(m.warnings)
    if args.method == "plane" and any(r.cause == "coupling" for r in m.reaction.reasons):
        _warn(["the plane is reactionless only for a decoupled arm (H constant and diagonal) and this one is not; "
               "--method rns --path cartesian plans a reaction-free motion for it"])


def add_reach_command(command: Command) -> None:
    """``zrm reach``: its subcommand, handler and options."""
    p = command("reach", _cmd_reach, "can the goal be reached from the start on a reactionless plane (Fig. 3)")
    _point(p, "start")
    _point(p, "goal")
    _add_limits(p)
    _add_design(p)
    _output(p, "--png", "write Fig. 3 (q1 against b) there")


def add_workspace_command(command: Command) -> None:
    """``zrm workspace``: its subcommand, handler and options."""
    p = command("workspace", _cmd_workspace, "the reactionless workspace of a plane (Fig. 4)")
    p.add_argument("--b", type=_finite, required=True, help="pose constant [rad]")
    p.add_argument("--point", nargs=2, type=_finite, action="append", metavar=("X", "Y"),
                   help=f"a point to test [m] (repeatable, at most {MAX_POINTS} times)")
    _add_limits(p)
    _add_design(p)
    _output(p, "--png", "write Fig. 4 there")


def add_plan_command(command: Command) -> None:
    """``zrm plan``: its subcommand, handler and options."""
    p = command("plan", _cmd_plan, "plan and time a reactionless motion between two points")
    _point(p, "start")
    _point(p, "goal")
    p.add_argument("--b", type=_finite, help="pose constant [rad] (default: chosen, and said why)")
    p.add_argument("--method", choices=("plane", "rns"), default="plane",
                   help="plane: a joint path on the plane lambda . q = b (reactionless for a decoupled arm, the "
                   "default); rns: the reaction null space, k(q)^T qd = 0, for any arm")
    p.add_argument("--path", choices=("joint", "cartesian"),
                   help="joint: the straight joint line (plane only, its default); cartesian: the straight tip "
                   "line (the rns default)")
    p.add_argument("--timing", choices=("quintic", "toppra"), default="quintic", help="time scaling")
    p.add_argument("--duration", type=_finite, default=1.5, help="quintic travel time [s] (default 1.5)")
    p.add_argument("--tau-max", nargs=3, type=_finite, metavar=("T1", "T2", "T3"),
                   help="TOPPRA motor torque limits [N m], any finite size > 0, held by the rigid-body torques plus "
                   "the arm's joint friction (default: the quintic's peak torques, friction included)")
    p.add_argument("--vel-max", nargs=3, type=_finite, metavar=("V1", "V2", "V3"),
                   help="TOPPRA joint rate limits [rad/s]")
    _add_limits(p)
    _add_design(p, gravity=True)
    _add_tolerance(p)
    _output(p, "--csv", "write t, q, qd, qdd, tau, base wrench per sample")
    _output(p, "--png", "write a plot of the trajectory")
