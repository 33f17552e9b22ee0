"""``zrm reach``, ``zrm workspace`` and ``zrm plan``: whether a goal can be reached on a reactionless plane
(Fig. 3), the reactionless workspace of a plane (Fig. 4), and a planned and timed reactionless motion."""

from __future__ import annotations

import argparse

from ..errors import ParamsError, PlanningError
from ..files import output_batch, write_atomic
from . import spatial
from ._common import (
    PLAN_PLANAR_ONLY,
    PLAN_URDF_ONLY,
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
    _path,
    _point,
    _warn,
)
from .reaction import URDF_LABELS, joint_names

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


#: How the console shows the fields of a URDF plan (label, unit), beside the figures' (URDF_LABELS; a plan's
#: peak base moment and force are the motion's part) and :data:`_common._FIELDS`.
_URDF_FIELDS: dict[str, tuple[str, str]] = URDF_LABELS | {
    "offset": ("point in the frame", "m"),
    "q_start": ("start configuration", "rad or m"),
    "q_goal": ("goal configuration", "rad or m"),
    "tip_line_error": ("largest distance from the line", "m"),
    "peak_base_moment": ("peak base moment from the motion", "N m"),
    "peak_base_force": ("peak base force from the motion", "N"),
    "peak_total_base_moment": ("peak base moment, weight included", "N m"),
    "attitude_tolerance": ("reaction-free tolerance", "rad"),
    "sigma_min": ("smallest scaled singular value", ""),
    "rank": ("rank of the rows", ""),
    "effort_limit_use": ("largest share of an effort limit", "%"),
    "velocity_limit_use": ("largest share of a velocity limit", "%"),
}


def _option(name: str) -> str:
    return "--" + {"q_from": "from"}.get(name, name).replace("_", "-")


def _cmd_plan(args: argparse.Namespace) -> None:
    if spatial.run_spatial(args):
        return
    if args.urdf is not None:
        _cmd_plan_urdf(args)
        return
    given = [n for n in PLAN_URDF_ONLY if getattr(args, n, None) is not None]
    if given:
        raise ParamsError(given[0], None, f"{_option(given[0])} is for an arm read from a URDF; add --urdf FILE "
                          "(or leave it out for the planar arm)")
    if args.method == "min-norm":
        raise ParamsError("method", "min-norm", "--method min-norm is for an arm read from a URDF (add --urdf "
                          "FILE); the planar arm takes plane or rns")
    if args.start is None:
        raise ParamsError("start", None, "the planar arm needs --start X Y [m] (or give --urdf FILE for an arm "
                          "from its URDF)")
    if len(args.goal) != 2:
        raise ParamsError("goal", args.goal, f"--goal has {len(args.goal)} values; the planar arm takes X Y [m] "
                          "(X Y Z is for --urdf)")
    from ..reaction import DEFAULT_TOLERANCE

    args.method = args.method or "plane"
    args.timing = args.timing or "quintic"
    args.duration = 1.5 if args.duration is None else args.duration
    args.design = args.design or "exact"
    args.tolerance = DEFAULT_TOLERANCE if args.tolerance is None else args.tolerance
    _cmd_plan_planar(args)


def _cmd_plan_planar(args: argparse.Namespace) -> None:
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


def _urdf_file(text: str) -> str:
    """The URDF a ``--urdf`` names: a file, else a short name of example-robot-data's arms."""
    import os

    from ..multibody import ARMS, robot_urdf

    if not os.path.exists(text) and text in ARMS:
        return str(robot_urdf(text))
    return text


def _cmd_plan_urdf(args: argparse.Namespace) -> None:
    import numpy as np

    from ..multibody.rns import plan_line
    from .reaction import urdf_body

    planar = [n for n, default in PLAN_PLANAR_ONLY.items() if getattr(args, n, default) != default]
    if planar:
        raise ParamsError(planar[0], None, f"{_option(planar[0])} is for the planar arm; an arm from --urdf takes "
                          "--joints, --from, --goal X Y Z, --frame, --method rns|min-norm, --base, --duration")
    if args.method == "plane":
        raise ParamsError("method", "plane", "--method plane is the planar arm's; an arm from --urdf takes rns or "
                          "min-norm")
    for name in ("q_from", "frame"):
        if getattr(args, name) is None:
            raise ParamsError(name, None, f"--urdf needs {_option(name)} "
                              + ("Q... (the moving joints' start values [rad or m])" if name == "q_from" else
                                 "LINK (the link whose origin moves along the line)"))
    if len(args.goal) != 3:
        raise ParamsError("goal", args.goal, f"--goal has {len(args.goal)} values; an arm from --urdf takes X Y Z "
                          "[m] in the inertial frame")
    if args.timing == "toppra" and args.duration is not None:
        raise ParamsError("duration", args.duration, "--duration sets a quintic's time; TOPPRA chooses its own: "
                          "give one of --timing toppra and --duration")
    duration = (1.5 if args.duration is None else args.duration) if args.timing == "quintic" else args.duration
    _outputs(args, "csv")
    body = urdf_body(args, _urdf_file(args.urdf))
    m = plan_line(body, args.q_from, args.goal, args.frame, offset=np.zeros(3) if args.offset is None else
                  args.offset, method=args.method or "rns", duration=duration)
    with output_batch():
        if args.csv:
            write_atomic(args.csv, m.csv())
    s = m.summary()
    text = {k: v for k, v in s.items() if k != "frames"}
    _emit(args, s, f"{s['reason']}\n" + _fields(text, _URDF_FIELDS) + f"\nframes: {s['frames']}")
    _warn(m.warnings)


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
    """``zrm plan``: its subcommand, handler and options (the planar arm's, and with ``--urdf`` any arm's)."""
    p = command("plan", _cmd_plan, "plan and time a reactionless motion between two points (the planar arm), or "
                "with --urdf a reaction-free straight tip line of any arm, or with --arm spatial of the two-module "
                "arm")
    _point(p, "start", required=False, default=" (the planar arm; required there)")
    p.add_argument("--goal", nargs="+", type=_finite, metavar="X", required=True,
                   help="goal point [m]: X Y for the planar arm; X Y Z in the inertial frame with --urdf or "
                   "--arm spatial")
    p.add_argument("--b", type=_finite, help="pose constant [rad] (default: chosen, and said why)")
    p.add_argument("--method", choices=("plane", "rns", "min-norm"),
                   help="plane: a joint path on the plane lambda . q = b (reactionless for a decoupled arm, the "
                   "planar default); rns: the reaction null space, k(q)^T qd = 0, for any arm (the --urdf default: "
                   "the base's angular momentum kept zero); min-norm (--urdf): the same line without the momentum "
                   "rows, for comparison")
    p.add_argument("--path", choices=("joint", "cartesian"),
                   help="joint: the straight joint line (plane only, its default); cartesian: the straight tip "
                   "line (the rns default)")
    p.add_argument("--timing", choices=("quintic", "toppra"),
                   help="time scaling (default: quintic for the planar arm; toppra with --urdf, against the "
                   "URDF's velocity and effort limits)")
    p.add_argument("--duration", type=_finite, help="quintic travel time [s] (default 1.5; with --urdf it asks for "
                   "a quintic instead of TOPPRA, the limits then checked, not imposed)")
    p.add_argument("--tau-max", nargs=3, type=_finite, metavar=("T1", "T2", "T3"),
                   help="TOPPRA motor torque limits [N m], any finite size > 0, held by the rigid-body torques plus "
                   "the arm's joint friction (default: the quintic's peak torques, friction included)")
    p.add_argument("--vel-max", nargs=3, type=_finite, metavar=("V1", "V2", "V3"),
                   help="TOPPRA joint rate limits [rad/s]")
    _add_limits(p)
    _add_design(p, gravity=True)
    _add_tolerance(p)
    g = p.add_argument_group(
        "any arm from its URDF (--urdf)", "the straight line of LINK's origin from where it is at --from to --goal, "
        "in the inertial frame (the base frame at the start); fixed base: no moment from the motion (the weight's "
        "static moment, gravity on, is reported apart); floating base (free flight, gravity off): the attitude "
        "does not change and the line is straight in the inertial frame as the base moves; --gravity along the "
        "URDF's -z (or its <zrm_gravity>), on by default on a fixed base, off (free flight) on a floating one")
    g.add_argument("--urdf", type=_path, metavar="FILE",
                   help="the arm's URDF (or a short name of example-robot-data's: panda, ur5, ur5_gripper)")
    g.add_argument("--joints", type=joint_names, metavar="J1,J2,...",
                   help="the moving joints (default: the file's actuated ones); other movable joints are locked at 0")
    g.add_argument("--from", dest="q_from", nargs="+", type=_finite, metavar="Q",
                   help="the moving joints' start values [rad or m], one per joint (--arm spatial: the six motor "
                   "angles [rad], default the design's home)")
    g.add_argument("--frame", metavar="LINK", help="the link whose origin moves along the line")
    g.add_argument("--offset", nargs=3, type=_finite, metavar=("X", "Y", "Z"),
                   help="move this point of LINK instead of its origin [m, LINK's frame]")
    g.add_argument("--base", choices=("fixed", "floating"), help="fixed (the default) or floating (free flight)")
    g.add_argument("--base-mass", type=_finite, metavar="M",
                   help="floating base: the base body's mass [kg], its CM at the root link's origin (replaces the "
                   "file's)")
    g.add_argument("--base-inertia", nargs=3, type=_finite, metavar=("IXX", "IYY", "IZZ"),
                   help="its diagonal inertia about that point [kg m^2] (needs --base-mass)")
    spatial.add_arm_options(p)
    p.set_defaults(gravity=None, design=None, tolerance=None)  # each kind's own defaults (see _cmd_plan)
    _output(p, "--csv", "write the samples (t, q, qd, qdd, tau, base wrench or base pose) there")
    _output(p, "--png", "write a plot of the trajectory (the planar arm)")
