"""``zrm simulate`` and ``zrm view``: a motion (a Fig. 5 case, or a reaction null-space path) run on the
closed-loop mechanism under its controller, on a fixed or a floating base, and shown moving in a browser."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from ..errors import PlanningError
from ..files import output_batch, write_atomic
from ._common import (
    Command,
    _add_base,
    _add_design,
    _add_limits,
    _add_motion,
    _add_tolerance,
    _arm,
    _case,
    _Count,
    _emit,
    _ends,
    _fields,
    _finite,
    _output,
    _outputs,
    _warn,
)
from .simulate_urdf import add_urdf_options, cmd_simulate_urdf, cmd_view_urdf, planar_or_urdf

if TYPE_CHECKING:
    from ..arm import Arm


#: The labels of a floating-base run's tip fields, which say their frame (the goal is judged in the inertial one).
_BASE_FRAME_LABELS: dict[str, tuple[str, str]] = {
    "start_point": ("tip at start, base frame", "m"),
    "end_point": ("tip at end, base frame", "m"),
    "goal_point": ("goal tip, inertial frame", "m"),
    "max_tip_error": ("largest tip error, base frame", "m"),
}


#: What runs on a floating base for each ``--floating-control`` (``zrm simulate``).
_FLOATING_LAWS = {"floating": "computed torque on the floating model, held over each control period",
                  "continuous": "computed torque on the floating model at every integration step",
                  "fixed": "the fixed-base computed torque from the motor encoders alone"}


#: Summary keys ``zrm simulate`` leaves out of its console rows: the head states them (the goal line, the law),
#: or they repeat another row (the momentum-change moment is the dynamic base moment).
_SIMULATE_STATED = frozenset({"b", "plane_reason", "control", "floating_control", "goal_reached", "goal_tip_error",
                              "goal_joint_error", "goal_tip_tolerance", "goal_joint_tolerance",
                              "base_frame_goal_tip_error", "peak_momentum_moment"})


def _simulate_rows(summary: dict[str, Any], arm: Arm) -> dict[str, Any]:
    """Return the summary rows that apply to a ``zrm simulate`` run (the JSON keeps every key, None where one does
    not apply): no None, no cap rows without a cap, no gravity rows without gravity, nothing the head states."""
    no_cap = summary.get("torque_excess") is None
    return {key: value for key, value in summary.items()
            if value is not None and key not in _SIMULATE_STATED
            and not (no_cap and key == "torque_saturated")
            and not (arm.gravity == 0 and key in ("static_base_force", "peak_gravity_moment"))}


def _gravity_text(arm: Arm) -> str:
    """Return the gravity the arm has, as the head of a run says it."""
    return f"gravity {arm.gravity:.4g} m/s^2 along -y" if arm.gravity else "gravity off (g = 0)"


def _cmd_simulate(args: argparse.Namespace) -> None:
    from ..errors import SimulationError
    from ..report import simulation_csv
    from ..show.figures import plot_attitude, plot_cases, save_png
    from ..simulation import simulate
    from .spatial import run_spatial

    if run_spatial(args):
        return
    if planar_or_urdf(args):
        cmd_simulate_urdf(args)
        return
    _outputs(args, "csv", "png")
    arm = _arm(args)
    if args.base == "compliant":
        from .compliant import cmd_simulate_compliant

        name, description, reference, _, _ = _reference(args, arm)
        cmd_simulate_compliant(args, arm, name, description, reference)
        return
    if arm.base is None and args.floating_control is not None:
        raise SimulationError(f"--floating-control {args.floating_control} chooses the law on a floating base, and "
                              "this arm's base is fixed; add --base floating, or leave --floating-control out")
    if arm.base is not None and args.controller == "reaction-free":
        raise SimulationError("--controller reaction-free runs on a fixed base only; on a floating base "
                              "--floating-control chooses the law (floating, continuous or fixed)")
    name, description, reference, b, plane = _reference(args, arm)
    if args.controller is None:  # an RNS motion is reaction-free only if its feedback is too (fixed base only)
        args.controller = "reaction-free" if args.method == "rns" and arm.base is None else "computed-torque"
    law = args.floating_control or "floating"
    res = simulate(arm, reference, dt=args.dt, tau_max=args.tau_max, tolerance=args.tolerance,
                   compensation=arm.friction if args.compensation == "exact" else None, control=args.controller,
                   initial_offset=args.initial_offset, reaction_budget=args.reaction_budget,
                   floating_control=law)
    with output_batch():  # both or neither
        if args.csv:
            write_atomic(args.csv, simulation_csv(res))
        if args.png:
            fig = (plot_cases(arm, {name: res}, f"{name}: {description}") if arm.base is None else
                   plot_attitude({name: res}, f"{name} on the floating base {arm.base.name}: its attitude"))
            save_png(fig, args.png)
    s = {"b": b, "plane_reason": plane} | res.summary()
    control = (f"{args.controller} control" if arm.base is None else
               f"{_FLOATING_LAWS[law]} (--floating-control {law})")
    head = f"{name}: {description}, {control}\ndesign {arm.name}, {_gravity_text(arm)}\n{plane}\n{res.goal_text}"
    if arm.base is not None:
        fb = arm.base
        head += (f"\nfloating base {fb.name}: {fb.mass:.4g} kg, {fb.inertia:.4g} kg m^2 about the motor axis, CM at "
                 f"({fb.cm[0]:.4g}, {fb.cm[1]:.4g}) m; the goal judged in the inertial frame")
    labels = None if arm.base is None else _BASE_FRAME_LABELS
    _emit(args, s, head + "\n" + _fields(_simulate_rows(s, arm), labels))
    _warn(res.warnings)


def _reference(args: argparse.Namespace, arm: Arm) -> tuple[str, str, Any, float, str]:
    """Return the name, description, timed reference, plane b [rad] and why it, of what ``zrm simulate`` runs: a
    Fig. 5 case (``--method plane``) or the reaction null-space path between the points (``--method rns``, its
    start on the plane ``zrm plan`` chooses)."""
    if args.method == "plane":
        if args.path is not None:
            raise PlanningError("--path chooses the path of --method rns; with the plane method, --case chooses it")
        case = _case(args, arm)
        return case.name, case.description, case.trajectory, case.plane, f"plane: {case.plane_reason}"
    from ..motion import plan

    start, goal = _ends(args)
    m = plan(arm, start, goal, b=args.b, duration=args.duration, method="rns", path=args.path, timing=args.timing)
    return ("rns", f"the {m.path} path in the reaction null space from {start} to {goal} m", m.trajectory, m.b,
            f"start on the plane {m.reason}")


def _cmd_view(args: argparse.Namespace) -> None:
    """Serve the motion live until stopped; with --html, write its page and exit; with --no-block, build the scene on
    a server, stop it and exit. Each prints only what holds for its mode."""
    from ..errors import ViewerError
    from ..show.viewer import export_html, show
    from ..simulation import simulate
    from .spatial import run_view

    if run_view(args):  # --arm spatial: its planned line in 3-D, the base wrench drawn
        return
    if planar_or_urdf(args):
        cmd_view_urdf(args)
        return
    if args.html is not None and args.port is not None:
        raise ViewerError("--port is the live viewer's; with --html the page is written to a file and no server is "
                          "left to open: give one of them")
    _outputs(args, "html")
    arm = _arm(args)
    case = _case(args, arm)
    if args.base == "compliant":  # the base rocking on its springs; the moment drawn is the springs' on the base
        from ._common import _compliant_base
        from .compliant import compliant_view_pose

        t, q, moment, base_pose = compliant_view_pose(args, arm, case.trajectory)
        base_cm = _compliant_base(args).body.cm
    else:
        res = simulate(arm, case.trajectory)
        t, q, moment, base_pose = res.t, res.q, res.wrench[:, 5], res.base_pose
        base_cm = (0.0, 0.0) if arm.base is None else arm.base.cm
    title = f"{case.name}: {case.description}{_drawn(base_pose, args.base or 'floating')}"
    if args.html is not None:
        export_html(args.html, arm.robot, t, q, moment, title=title, base_pose=base_pose, base_cm=base_cm)
        print(f"zrm viewer: {case.name}: wrote {args.html}, a self-contained page of the motion; open it in a "
              "browser (no server is running)", flush=True)
        return
    server = show(arm.robot, t, q, moment, port=args.port, block=not args.no_block,
                  announce=not args.no_block, title=title, base_pose=base_pose, base_cm=base_cm)
    if server is not None:  # --no-block: the scene was built and sent; stop the server now
        server.close()
        print(f"zrm viewer: {case.name}: the scene was built on a loopback server, now stopped (--no-block): there "
              "is no page to open; drop --no-block to watch it live, or give --html FILE to write a page", flush=True)


def _drawn(base_pose: Any, kind: str = "floating") -> str:
    """Return what the viewer's title says of a floating or compliant base (its peak attitude, the exaggeration),
    or nothing."""
    if base_pose is None:
        return ""
    from ..show.viewer import base_exaggeration

    return (f"; {kind} base, peak attitude {float(abs(base_pose[:, 2]).max()):.3g} rad, drawn x"
            f"{base_exaggeration(base_pose):g}")


def add_simulate_command(command: Command) -> None:
    """``zrm simulate``: its subcommand, handler and options."""
    from ..cases import CONTROL_PERIOD
    from .spatial import add_simulate_options

    p = command("simulate", _cmd_simulate, "simulate a case of Fig. 5 on the closed-loop mechanism")
    _add_motion(p)
    _add_limits(p)
    _add_design(p, gravity=True)
    p.add_argument("--dt", type=_finite, default=CONTROL_PERIOD,
                   help=f"control period and step [s] (default {CONTROL_PERIOD:g})")
    p.add_argument("--tau-max", nargs=3, type=_finite, metavar=("T1", "T2", "T3"),
                   help="cap the motor torques [N m]; the run reports whether and by how much they saturated")
    _add_tolerance(p)
    p.add_argument("--compensation", choices=("none", "exact"), default="none",
                   help="the controller's friction model: none (default) or the arm's own friction, exactly")
    p.add_argument("--method", choices=("plane", "rns"), default="plane",
                   help="plane: the --case path (default); rns: the straight tip line in the reaction null space")
    p.add_argument("--path", choices=("cartesian",), help="the path of --method rns (default cartesian)")
    p.add_argument("--timing", choices=("quintic", "toppra"), default="quintic",
                   help="the timing of --method rns: quintic over --duration (default), or TOPPRA under the "
                   "quintic's peak torques")
    p.add_argument("--controller", choices=("computed-torque", "reaction-free"),
                   help="computed-torque, or reaction-free: its feedback changes no base momentum (fixed base only; "
                   "default: reaction-free with --method rns on a fixed base, computed-torque otherwise; on a floating "
                   "base computed torque runs, the law --floating-control chooses)")
    p.add_argument("--initial-offset", nargs=2, type=_finite, metavar=("DX", "DY"),
                   help="start the run with the tip this far from the reference's start [m]")
    p.add_argument("--reaction-budget", type=_finite, default=0.0, metavar="BETA",
                   help="with --controller reaction-free: the share, 0 to 1, of the base-loading feedback let "
                   "through (default 0)")
    _output(p, "--csv", "write the run per sample")
    _output(p, "--png", "write the case's Fig. 5 panel (on a floating base: the base's attitude over time)")
    _add_base(p)
    add_simulate_options(p)
    p.add_argument("--floating-control", choices=("floating", "continuous", "fixed"),
                   help="on a floating base (--base floating, or the parameter file's [base]; refused on a fixed "
                   "base): computed torque on the floating model at the control rate (default), the same at every "
                   "integration step (exact tracking), or the fixed-base law")
    add_urdf_options(p, "simulate it under computed torque")


def add_view_command(command: Command) -> None:
    """``zrm view``: its subcommand, handler and options."""
    p = command("view", _cmd_view, "show a case moving in a browser (meshcat on 127.0.0.1, until Ctrl-C), or write "
                "its page (--html)", json_flag=False)
    _add_motion(p)
    _add_limits(p)
    p.add_argument("--port", type=_Count(1, 65535, "the largest TCP port"), metavar="P",
                   help="HTTP port of the live viewer, 1 to 65535 (default: a free one); not with --html")
    _output(p, "--html", "write a self-contained HTML page of the animation there and exit, serving nothing (a "
            "server runs only while the page is made)")
    p.add_argument("--no-block", action="store_true", help="build the scene on a server, stop it and exit: a check "
                   "that the motion can be shown (for scripts); prints no URL, as none is left to open")
    _add_design(p, gravity=True)
    _add_base(p)
    from .spatial import add_view_options

    add_view_options(p)  # --arm spatial, before the options are tracked
    add_urdf_options(p, "show it moving")
