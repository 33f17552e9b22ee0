"""``--arm spatial`` of ``zrm design``, ``zrm export``, ``zrm plan``, ``zrm simulate`` and ``zrm view``: the
two-module spatial arm designed, written for other tools (its URDF or a MuJoCo model), its straight tip lines
planned, run in closed loop and shown moving in 3-D.

:func:`add_arm_options` adds ``--arm`` and the spatial arm's own options to a command (:func:`add_simulate_options`
to ``zrm simulate`` and :func:`add_view_options` to ``zrm view``, whose ``--goal`` and ``--method`` they widen);
:func:`run_spatial` and :func:`run_view` run the spatial handler when ``--arm spatial`` is given (and refuse the
planar arm's options there, and the spatial options without it).
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable
from typing import TYPE_CHECKING

from ..errors import InputFileError, ParamsError
from ..files import output_batch, write_atomic
from ._common import PLAN_PLANAR_ONLY, PLAN_URDF_ONLY, _emit, _fields, _finite, _outputs, _print, _warn

if TYPE_CHECKING:
    from ..spatial.arm import SpatialArm

__all__ = ["ARMS", "VIEW_DIRECTION", "add_arm_options", "add_simulate_options", "add_view_options", "run_spatial",
           "run_view"]

#: The arms ``--arm`` chooses.
ARMS = ("planar", "spatial")

#: The spatial arm's options: destination -> flag.
_SPATIAL = {"axis": "--axis", "mount": "--mount", "module2_scale": "--module2-scale"}

#: The planar arm's options that ``--arm spatial`` refuses: destination -> (flag, its default).
_PLANAR = {"params": ("--params", None), "design": ("--design", "exact"), "payload": ("--payload", None),
           "payload_inertia": ("--payload-inertia", None), "payload_offset": ("--payload-offset", None),
           "rotor_inertia": ("--rotor-inertia", None), "gear_ratio": ("--gear-ratio", None),
           "coulomb": ("--coulomb", None), "viscous": ("--viscous", None), "objective": ("--objective", None),
           "counter_mass_links": ("--counter-mass-links", None), "mass_budget": ("--mass-budget", None),
           "links": ("--links", None), "configurations": ("--configurations", 1000)}


def add_arm_options(p: argparse.ArgumentParser) -> None:
    """Add ``--arm`` and the spatial arm's options (``--axis``, ``--mount``, ``--module2-scale``) to a command."""
    g = p.add_argument_group("the spatial arm (--arm spatial: module 2, a scaled copy of the paper's arm, on "
                             "module 1's link 9; each option left out takes the design search's best, which "
                             "`zrm design --arm spatial` prints)")
    g.add_argument("--arm", choices=ARMS, default="planar",
                   help="planar: the paper's arm (default); spatial: the two-module arm with tip lines in 3-D")
    g.add_argument("--axis", nargs=3, type=_finite, metavar=("UX", "UY", "UZ"),
                   help="module 2's motor axis in link 9's frame (x along link 9 from E towards S, z module 1's "
                   "axis), any length > 0, not along z")
    g.add_argument("--mount", type=_finite, metavar="S",
                   help="module 2's base point O2 on link 9 [m], from S towards E (W is at -l3, E at l9)")
    g.add_argument("--module2-scale", type=_finite, metavar="S",
                   help="module 2's scale: lengths x S, masses x S^3, inertias x S^5")


def add_simulate_options(p: argparse.ArgumentParser) -> None:
    """Add ``--arm`` and the spatial arm's options to ``zrm simulate`` (before its options are tracked): its
    ``--goal`` also takes X Y Z and its ``--method`` also min-norm, each refused for the planar arm."""
    add_arm_options(p)
    for action in p._actions:
        if "--goal" in action.option_strings:
            action.nargs, action.metavar = "+", "X"
            action.help = f"{action.help}; X Y Z [m] in the base frame with --arm spatial (required there)"
        if "--method" in action.option_strings:
            action.choices = (*(action.choices or ()), "min-norm")
            action.help = (f"{action.help}; with --arm spatial rns (the default) or min-norm, the straight tip line "
                           "of zrm plan --arm spatial")


def run_spatial(args: argparse.Namespace) -> bool:
    """Run the spatial arm's handler of ``args.command`` when ``--arm spatial``; return whether it ran.

    Raises:
        ParamsError: A spatial option without ``--arm spatial``, or a planar arm's option with it.
    """
    if getattr(args, "arm", "planar") != "spatial":
        given = [flag for dest, flag in _SPATIAL.items() if getattr(args, dest, None) is not None]
        if given:
            raise ParamsError(given[0].lstrip("-"), None, f"{' and '.join(given)} go(es) with --arm spatial; give "
                              "--arm spatial, or leave them out for the planar arm")
        if args.command == "simulate":
            _planar_simulate(args)
        return False
    if args.command == "plan":
        _cmd_plan(args)
        return True
    if args.command == "simulate":
        _cmd_simulate(args)
        return True
    planar = [flag for dest, (flag, default) in _PLANAR.items()
              if getattr(args, dest, default) not in (default, [])]
    if planar:
        raise ParamsError(planar[0].lstrip("-"), None, f"{' and '.join(planar)} belong(s) to the planar arm; "
                          "--arm spatial takes --axis, --mount and --module2-scale")
    {"design": _cmd_design, "export": _cmd_export, "urdf": _cmd_export}[args.command](args)
    return True


def _arm(args: argparse.Namespace) -> SpatialArm:
    from ..spatial.arm import spatial_arm
    from ..spatial.design import DEFAULT_AXIS, DEFAULT_MOUNT, DEFAULT_SCALE

    return spatial_arm(DEFAULT_AXIS if args.axis is None else args.axis,
                       DEFAULT_MOUNT if args.mount is None else args.mount,
                       DEFAULT_SCALE if args.module2_scale is None else args.module2_scale)


def _cmd_design(args: argparse.Namespace) -> None:
    """The spatial arm designed: module 2, module 1 re-balanced for it, the layers, the penalty, the home."""
    from ..spatial.arm import format_spatial
    from ..spatial.design_file import design_toml

    _outputs(args, "write_params")
    arm = _arm(args)
    summary = arm.summary()
    text = format_spatial(summary)
    if args.write_params:
        with output_batch():
            write_atomic(args.write_params, design_toml(arm))
        text += f"\nwrote the spatial design to {args.write_params}"
    _emit(args, summary, text)


def _cmd_export(args: argparse.Namespace) -> None:
    """The spatial arm for other tools: its URDF (18 links, six closures) or a MuJoCo model."""
    if args.out is None:
        raise InputFileError("--out", "zrm export needs --out FILE, where to write the model")
    _outputs(args, "out")
    arm = _arm(args)
    text = arm.mjcf(gravity=getattr(args, "gravity", "on") == "on") if args.format == "mjcf" else arm.urdf()
    with output_batch():
        write_atomic(args.out, text)
    _print(f"wrote the {args.format.upper()} model of the spatial arm (module 2 at scale {arm.design.scale:g}) "
           f"to {args.out}")


#: What ``zrm plan --arm spatial`` prints, beyond the common labels: key -> (label, unit).
_PLAN_FIELDS: dict[str, tuple[str, str]] = {
    "q_start": ("start motor angles", "rad"), "q_goal": ("goal motor angles", "rad"),
    "start_point": ("start point", "m"), "goal_point": ("goal point", "m"), "end_point": ("end point", "m"),
    "length": ("line length", "m"),
    "peak_base_force": ("peak base force from the motion", "N"),
    "peak_base_moment": ("peak base moment from the motion", "N m"),
    "peak_gravity_force": ("peak base force of the weight", "N"),
    "peak_gravity_moment": ("peak base moment of the weight", "N m"),
    "peak_total_base_force": ("peak base force, weight included", "N"),
    "peak_total_base_moment": ("peak base moment, weight included", "N m"),
    "tip_line_error": ("largest distance from the line", "m"), "goal_tip_error": ("distance from the goal", "m"),
    "max_cm_offset": ("largest CM distance from O", "m"), "min_sigma": ("least smallest singular value", ""),
    "min_limit_slack": ("least joint-limit slack", "rad"), "min_flat_margin": ("least parallelogram margin", "rad"),
    "peak_joint_rate": ("peak motor rate", "rad/s"), "reactionless_tolerance": ("reaction-free moment tolerance",
                                                                               "N m"),
    "force_tolerance": ("reaction-free force tolerance", "N"),
}


def _plan_refused(args: argparse.Namespace) -> None:
    """Refuse the options of ``zrm plan`` that the spatial arm does not take."""
    names = [*PLAN_PLANAR_ONLY, *(n for n in PLAN_URDF_ONLY if n != "q_from"), "urdf"]
    given = [n for n in names if getattr(args, n, None) is not None]
    if given:
        flag = "--" + given[0].replace("_", "-")
        raise ParamsError(given[0], None, f"{flag} is not for the spatial arm; zrm plan --arm spatial takes --from "
                          "Q1..Q6, --goal X Y Z, --method rns|min-norm, --duration, --gravity, --axis, --mount, "
                          "--module2-scale, --json, --csv")
    if args.timing == "toppra":
        raise ParamsError("timing", "toppra", "--timing toppra is not for the spatial arm, timed by a quintic of "
                          "--duration; leave --timing out")
    _line_checked(args)


def _line_checked(args: argparse.Namespace) -> None:
    """Refuse a line ``zrm plan`` and ``zrm simulate`` cannot take for the spatial arm: the planar method, a goal
    or a start of the wrong count."""
    if args.method == "plane":
        raise ParamsError("method", "plane", "--method plane is the planar arm's; the spatial arm takes rns or "
                          "min-norm")
    if args.goal is None:
        raise ParamsError("goal", None, f"zrm {args.command} --arm spatial needs --goal X Y Z [m], the line's end "
                          "in the base frame")
    if len(args.goal) != 3:
        raise ParamsError("goal", args.goal, f"--goal has {len(args.goal)} values; the spatial arm takes X Y Z [m] "
                          "in the base frame")
    if args.q_from is not None and len(args.q_from) != 6:
        raise ParamsError("from", args.q_from, f"--from has {len(args.q_from)} values; the spatial arm takes the "
                          "six motor angles Q1 Q2 Q3 P1 P2 P3 [rad]")


def _cmd_plan(args: argparse.Namespace) -> None:
    """The straight tip line of the spatial arm from the tip at ``--from`` (default home) to ``--goal``."""
    from ..spatial.plan import DEFAULT_DURATION, plan_spatial

    _plan_refused(args)
    _outputs(args, "csv")
    arm = _arm(args)
    m = plan_spatial(arm, args.goal, args.q_from, method=args.method or "rns",
                     duration=DEFAULT_DURATION if args.duration is None else args.duration,
                     gravity=args.gravity != "off")  # on by default: a fixed base
    if args.csv:
        with output_batch():
            write_atomic(args.csv, m.csv())
    s = m.summary()
    head = (f"{s['method']} straight tip line of the spatial arm, {s['length']:.4f} m in {s['duration']:g} s "
            f"(quintic, {s['samples']} samples; base wrench by the general layer on the URDF, gravity "
            f"{s['gravity']}): " + ("reaction-free" if s["reactionless"] else "NOT reaction-free"))
    _emit(args, s, head + "\n" + _fields(s, _PLAN_FIELDS)
          + (f"\nwrote t and the URDF's 18 joint angles to {args.csv}" if args.csv else ""))
    if not s["reactionless"] and s["method"] == "rns":
        _warn([f"the rns line's peak base moment {s['peak_base_moment']:.3e} N m or force "
               f"{s['peak_base_force']:.3e} N is above the tolerance"])


# -- zrm view --arm spatial: the planned line shown moving in 3-D, the base wrench drawn at O ----------------------

#: The direction of the line ``zrm view --arm spatial`` shows when no ``--goal`` is given (normalised; base frame),
#: from the tip at the start, as long as the home's reaction-free ball (:data:`~zrm_pin.spatial.home.RADIUS`).
VIEW_DIRECTION = (1.0, -1.0, 1.0)

#: The options of ``zrm view`` the spatial arm takes.
_VIEW_OPTIONS = frozenset({"--arm", "--axis", "--mount", "--module2-scale", "--from", "--goal", "--method",
                           "--duration", "--gravity", "--port", "--no-block", "--html", "--help"})


def add_view_options(p: argparse.ArgumentParser) -> None:
    """Add the spatial arm's options to ``zrm view``: ``--arm`` and the design's (:func:`add_arm_options`),
    ``--method``, and ``--goal`` taking X Y Z with ``--arm spatial`` (X Y for the planar arm)."""
    from ..spatial.home import RADIUS

    add_arm_options(p)
    p.add_argument("--method", choices=("rns", "min-norm"),
                   help="--arm spatial: rns, the reaction-free line (default), or min-norm, the same line without "
                   "the momentum rows; the line runs from the tip at --from Q1..Q6 (the six motor angles [rad], "
                   "default the design's home) to --goal X Y Z")
    for action in p._actions:
        if "--goal" in action.option_strings:
            action.nargs, action.metavar = "+", "X"
            action.help = (f"{action.help}; X Y Z [m] in the base frame with --arm spatial (default: "
                           f"{RADIUS:g} m from the tip at the start along {VIEW_DIRECTION})")


def run_view(args: argparse.Namespace) -> bool:
    """Run ``zrm view --arm spatial`` when asked; return whether it ran. Without it, refuse the spatial options
    and a planar goal of other than two values.

    Raises:
        ParamsError: A spatial option without ``--arm spatial``, or a planar ``--goal`` of other than X Y.
    """
    if getattr(args, "arm", "planar") == "spatial":
        _cmd_view(args)
        return True
    if args.method is not None:
        raise ParamsError("method", args.method, "--method goes with --arm spatial; the planar view's path is "
                          "--case, an arm from its URDF's --from and --to")
    if args.goal is not None and len(args.goal) != 2:
        raise ParamsError("goal", args.goal, f"--goal has {len(args.goal)} values; the planar arm takes X Y [m] "
                          "(X Y Z is for --arm spatial)")
    return run_spatial(args)


def _cmd_view(args: argparse.Namespace) -> None:
    """Plan the line (as ``zrm plan --arm spatial``), then show it moving: live on 127.0.0.1, or a page."""
    import numpy as np

    from ..errors import PlanningError, ViewerError
    from ..multibody.body import G0
    from ..multibody.rns import MOMENT_TOLERANCE
    from ..show.multibody_view import ARROW_LENGTH, arrow_scale, configurations, view_multibody, wrench_arrows
    from ..spatial.home import RADIUS
    from ..spatial.kinematics import tip
    from ..spatial.plan import DEFAULT_DURATION, plan_spatial

    given = getattr(args, "_given", ())
    refused = sorted(o for o in given if o not in _VIEW_OPTIONS)
    if refused:
        raise ParamsError(refused[0].lstrip("-"), None, f"{refused[0]} is not for the spatial arm; zrm view --arm "
                          "spatial takes --from Q1..Q6, --goal X Y Z, --method rns|min-norm, --duration, --gravity, "
                          "--axis, --mount, --module2-scale, --port, --no-block, --html")
    if args.html is not None and args.port is not None:
        raise ViewerError("--port is the live viewer's; with --html the page is written to a file and no server is "
                          "left to open: give one of them")
    _outputs(args, "html")
    arm = _arm(args)
    q0 = arm.home.q if args.q_from is None else np.asarray(args.q_from, dtype=float)
    direction = np.asarray(VIEW_DIRECTION) / np.linalg.norm(VIEW_DIRECTION)
    default = args.goal is None
    # A --from of the wrong count gets its one line from plan_spatial, before the goal is looked at.
    goal = args.goal if not default else (tip(arm.design, q0) + RADIUS * direction if q0.size == 6 else [])
    line = {"q_from": args.q_from, "duration": args.duration if "--duration" in given else DEFAULT_DURATION,
            "gravity": args.gravity != "off"}  # gravity on by default, as zrm plan --arm spatial: a fixed base
    method = args.method or "rns"
    plan = plan_spatial(arm, goal, method=method, **line)
    s = plan.summary()
    other = None
    if method == "rns":  # the moment arrow's scale: what the same line pushes without the momentum rows
        try:
            other = plan_spatial(arm, goal, method="min-norm", **line).summary()["peak_total_base_moment"]
        except PlanningError:
            other = None
    body = arm.multibody(plan.gravity)
    weight = body.mass * G0
    force_scale = arrow_scale(max(s["peak_total_base_force"], weight))
    moment_ref = max(s["peak_total_base_moment"], other or 0.0, MOMENT_TOLERANCE)
    moment_scale = arrow_scale(moment_ref)
    arrows = wrench_arrows(plan.wrench, force_scale, moment_scale)
    title = (f"spatial arm: {method} straight tip line, {s['length']:.4f} m in {s['duration']:g} s, gravity "
             f"{s['gravity']}")
    moment_why = (f"the min-norm line on the same path peaks at {other:.4g} N m" if other is not None else
                  f"the larger of this line's peak moment and {MOMENT_TOLERANCE:g} N m" if method == "rns" else
                  "this line's peak moment")
    lines = [f"from {_vec(s['start_point'])} to {_vec(s['goal_point'])} m"
             + (f" (no --goal: {RADIUS:g} m from the start's tip along {_vec(direction)})" if default else ""),
             f"peak base moment {s['peak_total_base_moment']:.3e} N m (from the motion {s['peak_base_moment']:.3e}), "
             f"peak base force {s['peak_total_base_force']:.4g} N (from the motion {s['peak_base_force']:.3e}): "
             + ("reaction-free" if s["reactionless"] else "NOT reaction-free"),
             f"drawn: the 18 links (the URDF's boxes), the tip's path (white) and at O the wrench the arm "
             f"puts on its base, the force arrow (magenta) {force_scale:g} N per m, the moment arrow (amber) "
             f"{moment_scale:g} N m per m",
             f"(scales: the larger of the arm's weight {weight:.4g} N and the peak force at most {ARROW_LENGTH:g} m; "
             f"{moment_why}, at most {ARROW_LENGTH:g} m)"]
    _print("zrm viewer: " + title + "\n" + "\n".join("  " + x for x in lines))
    server, how = view_multibody(body, plan.t, configurations(body, plan.joints), title=title, lines=lines,
                                 html=args.html, port=args.port, block=not args.no_block,
                                 announce=not args.no_block, arrows=arrows, path=plan.tip)
    if args.html is not None:
        _print(f"zrm viewer: wrote {args.html}, a self-contained page of the line drawn with {how}; open it in a "
               "browser (no server is running)")
    elif server is not None:  # --no-block: the scene was built and sent; stop the server now
        server.close()
        _print(f"zrm viewer: the scene was built on a loopback server with {how}, now stopped (--no-block): there "
               "is no page to open; drop --no-block to watch it live, or give --html FILE")


def _vec(v: Iterable[float]) -> str:
    return "(" + ", ".join(f"{float(x):.4f}" for x in v) + ")"


#: The options ``zrm simulate --arm spatial`` takes (any other given is refused).
_SIMULATE_OPTIONS = ("--arm", "--axis", "--mount", "--module2-scale", "--from", "--goal", "--method", "--duration",
                     "--gravity", "--base", "--base-mass", "--base-inertia", "--controller", "--dt", "--json", "--csv")

#: What ``zrm simulate --arm spatial`` prints beyond the plan's fields: key -> (label, unit).
_SIMULATE_FIELDS: dict[str, tuple[str, str]] = _PLAN_FIELDS | {
    "end_point": ("end point (simulated)", "m"),
    "dt": ("control period", "s"), "initial_offset": ("start offset from the plan", "rad"),
    "max_tracking_error": ("largest tracking error", "rad"), "final_tracking_error": ("final tracking error", "rad"),
    "peak_torque": ("peak motor torques", "N m"), "max_closure_gap": ("largest closure gap", "m"),
    "base_mass": ("spacecraft mass", "kg"), "base_inertia": ("spacecraft inertia about its CM at O", "kg m^2"),
    "base_attitude_peak": ("peak base attitude", "rad"), "base_attitude_final": ("final base attitude", "rad"),
    "base_rotation_final": ("final base rotation vector", "rad"),
    "base_position_final": ("final base displacement", "m"), "momentum_drift": ("momentum drift", ""),
    "linear_momentum_drift": ("linear momentum drift", "kg m/s"),
    "angular_momentum_drift": ("angular momentum drift", "kg m^2/s"),
    "peak_removed_moment": ("peak moment the law removed", "N m"),
    "peak_commanded_moment": ("peak moment of the commanded motion", "N m"),
    "plan_peak_base_moment": ("peak base moment of the plan", "N m"),
    "attitude_tolerance": ("reaction-free attitude tolerance", "rad"),
}

#: Summary keys the console head states instead of listing them.
_SIMULATE_STATED = frozenset({"method", "gravity", "timing", "duration", "samples", "base", "controller",
                              "reactionless"})


def _planar_simulate(args: argparse.Namespace) -> None:
    """Refuse on ``zrm simulate``'s planar arm what only ``--arm spatial`` takes: a goal X Y Z, min-norm."""
    if args.goal is not None and len(args.goal) != 2:
        raise ParamsError("goal", args.goal, f"--goal has {len(args.goal)} values; the planar arm takes X Y [m] "
                          "(X Y Z is for --arm spatial)")
    if args.method == "min-norm":
        raise ParamsError("method", "min-norm", "--method min-norm is for --arm spatial; the planar arm takes plane "
                          "or rns")


def _cmd_simulate(args: argparse.Namespace) -> None:
    """The straight tip line of the spatial arm planned (as ``zrm plan --arm spatial``) and run in closed loop."""
    from ..spatial.plan import DEFAULT_DURATION
    from ..spatial.simulate import simulate_spatial

    given = tuple(getattr(args, "_given", ()))
    refused = [o for o in given if o not in _SIMULATE_OPTIONS]
    if refused:
        raise ParamsError(refused[0].lstrip("-"), None, f"{refused[0]} is not for the spatial arm; zrm simulate "
                          "--arm spatial takes " + ", ".join(o for o in _SIMULATE_OPTIONS if o != "--arm"))
    if "--method" not in given:
        args.method = None
    _line_checked(args)
    if args.base == "compliant":
        raise ParamsError("base", "compliant", "--base compliant is the planar arm's; the spatial arm's base is "
                          "fixed or floating")
    if args.base_inertia is not None and len(args.base_inertia) != 3:
        raise ParamsError("base_inertia", args.base_inertia, f"--base-inertia takes three values IXX IYY IZZ "
                          f"[kg m^2] with --arm spatial ({len(args.base_inertia)} given)")
    _outputs(args, "csv")
    arm = _arm(args)
    base = args.base or "fixed"
    gravity = (args.gravity or ("off" if base == "floating" else "on")) == "on"
    run = simulate_spatial(arm, args.goal, args.q_from, method=args.method or "rns",
                           duration=args.duration if "--duration" in given else DEFAULT_DURATION, gravity=gravity,
                           base=base, base_mass=args.base_mass, base_inertia=args.base_inertia,
                           controller=args.controller, dt=args.dt)
    if args.csv:
        with output_batch():
            write_atomic(args.csv, run.csv())
    s = run.summary()
    where = (f"a floating spacecraft of {s['base_mass']:g} kg" if base == "floating" else "a fixed base") + \
        f", gravity {s['gravity']}"
    head = (f"{s['method']} straight tip line of the spatial arm in closed loop, {s['length']:.4f} m in "
            f"{s['duration']:g} s (quintic, {s['samples']} samples at dt = {s['dt']:g} s; {s['controller']} control "
            f"on {where}; the 18-link URDF through the general layer): "
            + ("reaction-free" if s["reactionless"] else "NOT reaction-free"))
    rows = {k: v for k, v in s.items() if v is not None and k not in _SIMULATE_STATED}
    _emit(args, s, head + "\n" + _fields(rows, _SIMULATE_FIELDS)
          + (f"\nwrote the run per sample to {args.csv}" if args.csv else ""))
    if not s["reactionless"] and s["method"] == "rns":
        what = (f"peak base attitude {s['base_attitude_peak']:.3e} rad" if base == "floating" else
                f"peak base moment {s['peak_base_moment']:.3e} N m or force {s['peak_base_force']:.3e} N")
        _warn([f"the rns line's closed-loop {what} is above the tolerance"])
