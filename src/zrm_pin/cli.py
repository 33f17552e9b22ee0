"""The ``zrm`` command line.

Every subcommand prints a human-readable summary, or one JSON object with ``--json`` (always valid
JSON: a non-finite number, inf or nan, is written as ``null``). Errors a user can cause print one
line ``zrm: error: ...`` on stderr and exit with status 2, without a traceback.

Outputs: every output of a command is checked before any work (a folder that exists, a name the
file system takes, not a folder, pipe, socket or block device, no file given twice) and written all
or nothing, each through a temporary file and a rename (a character device such as ``/dev/null`` is
written in place); ``zrm reproduce`` builds its folder beside the target and swaps it in whole.

Signals: SIGINT (Ctrl-C), SIGTERM and SIGHUP end any command, also during start-up, with one line
``zrm: interrupted (SIGTERM)`` on stderr and status 128 + the signal number (130, 143, 129), and
leave no temporary file or folder: a write or a swap under way is finished or undone first. The
first signal is recorded (:func:`zrm_pin.files.interrupt`): where its exception is lost (raised in a
garbage-collector or weakref callback, caught by a library), the next check point (a batch of a
Dask map, a section of ``zrm reproduce``, any write, the output's commit) ends the command, so
nothing is written or printed once a signal has arrived.

This module imports only the standard library until :func:`main` has installed its signal
handlers; the command's modules (numpy, Pinocchio, ...) are imported after.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import signal
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from .errors import InputFileError, ParamsError, PlanningError, ZrmError
from .files import check_interrupt, check_outputs, clear_interrupt, interrupt, os_reason, output_batch, write_atomic

if TYPE_CHECKING:
    from .arm import Arm
    from .cases import Case
    from .limits import Limits
    from .model.parameters import Design, Params

#: The signals that end a command with one line and status 128 + their number.
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

#: Most ``--point`` options ``zrm workspace`` takes.
MAX_POINTS = 10_000

#: What argparse reads as a negative number, not an option: -1, -.5, -1e-3, -2.5E+4, -inf, -nan.
_NEGATIVE_NUMBER = re.compile(r"^-(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf|infinity|nan)$", re.IGNORECASE)


class Interrupted(KeyboardInterrupt):
    """A signal (SIGINT, SIGTERM or SIGHUP) ended the command.

    A :class:`KeyboardInterrupt`, so that code which cleans up on Ctrl-C cleans up on every signal.

    Attributes:
        signum: The signal's number.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


class _Signals:
    """The signal handlers of one run of :func:`main`; the first signal is kept even if caught on the way.

    While they are installed, an exception Python cannot raise (in a garbage-collector or weakref callback,
    see :data:`sys.unraisablehook`) is not printed when it is the interruption or comes after it: the command
    ends on the recorded signal with its one line.
    """

    def __init__(self) -> None:
        self.first: int | None = None
        self.closing = False
        self._old: dict[int, Any] = {}
        self._old_hook: Callable[[Any], object] | None = None

    def _handle(self, signum: int, frame: object) -> None:
        if self.closing:  # the command has ended and is saying so: nothing more to stop
            return
        if self.first is None:
            self.first = signum
        interrupt(Interrupted(signum))

    def _unraisable(self, unraisable: Any) -> None:
        if self.first is not None or isinstance(unraisable.exc_value, Interrupted):
            return  # the interruption, or what it broke on its way: the command ends on the recorded signal
        if self._old_hook is not None:
            self._old_hook(unraisable)

    def install(self) -> None:
        clear_interrupt()
        for sig in SIGNALS:
            with contextlib.suppress(ValueError, OSError):  # not the main thread: leave the handlers alone
                self._old[sig] = signal.signal(sig, self._handle)
        if self._old:
            self._old_hook, sys.unraisablehook = sys.unraisablehook, self._unraisable

    def restore(self, for_good: bool) -> None:
        """Put the old handlers back; ``for_good`` (the process is about to exit): ignore the signals (and keep
        quiet what an interruption leaves to the interpreter's exit)."""
        self.closing = True
        for sig, old in self._old.items():
            with contextlib.suppress(ValueError, OSError, TypeError):
                signal.signal(sig, signal.SIG_IGN if for_good else old)
        if self._old_hook is not None and not for_good:
            sys.unraisablehook, self._old_hook = self._old_hook, None
        clear_interrupt()


def _say(line: str) -> None:
    """Print one line on stderr (an unwritable stderr is ignored: there is nowhere left to say it)."""
    with contextlib.suppress(OSError, ValueError):
        print(" ".join(line.split()), file=sys.stderr, flush=True)


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush of a failed stdout cannot fail again."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def _print(text: str) -> None:
    """Print ``text`` on stdout and flush it (not once a signal has arrived); an unwritable stdout (a full disk) is
    a one-line error."""
    check_interrupt()
    try:
        print(text, flush=True)
    except BrokenPipeError:
        raise
    except OSError as exc:
        _silence_stdout()
        reason = os_reason(exc).split(";")[0]
        raise InputFileError("<stdout>", f"cannot write to standard output: {reason}; send the output elsewhere "
                                         "(or free some space)") from None


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit status 2, and that reads -1e-3 as a number."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # type: ignore[override]
        _say(f"zrm: error: {message} (see `{self.prog} --help`)")
        self.exit(2)


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text[:40]!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text[:40]!r} is not finite; give a finite number")
    return v


class _Count:
    """An argparse type: a whole number from ``lo`` to ``hi`` (``1000`` or ``1e3``); ``what`` says why ``hi``."""

    def __init__(self, lo: int, hi: int, what: str) -> None:
        self.lo, self.hi, self.what = lo, hi, what

    def __call__(self, text: str) -> int:
        t, lo, hi = text.strip(), self.lo, self.hi
        try:
            v = float(t)  # a huge integer reads as inf, which is more than hi
        except ValueError:
            v = math.nan
        if math.isnan(v) or (math.isfinite(v) and v != int(v)):
            raise argparse.ArgumentTypeError(f"{t[:40]!r} is not an integer; give a whole number from {lo} to {hi}")
        if v > hi:
            raise argparse.ArgumentTypeError(f"{t[:40]!r} is more than {hi} ({self.what}); give at most {hi}")
        if v < lo:
            raise argparse.ArgumentTypeError(f"{t[:40]!r} must be at least {lo}; give a whole number from {lo} to {hi}")
        return int(v)


def _path(text: str) -> str:
    if not text:
        raise argparse.ArgumentTypeError("an empty path was given; give a file name (or leave the option out)")
    return text


def _emit(args: argparse.Namespace, obj: dict[str, Any], text: str) -> None:
    from .files import json_text

    _print(json_text(obj) if getattr(args, "json", False) else text)


def _limits(args: argparse.Namespace) -> Limits:
    from .limits import DEFAULT_LIMITS, Limits

    a1, a2 = getattr(args, "alpha1", None), getattr(args, "alpha2", None)
    margin = getattr(args, "margin", None)
    if a1 is None and a2 is None and margin is None:
        return DEFAULT_LIMITS
    d = DEFAULT_LIMITS
    return Limits(alpha1=d.alpha1 if a1 is None else (a1[0], a1[1]),
                  alpha2=d.alpha2 if a2 is None else (a2[0], a2[1]), margin=d.margin if margin is None else margin)


def _arm(args: argparse.Namespace) -> Arm:
    """Return the arm a command works on (``--params`` wins over ``--design``), under its limits and gravity."""
    from .arm import Arm

    if getattr(args, "gravity", "on") is None:  # zrm simulate / view: off on a floating base, else on
        args.gravity = "off" if getattr(args, "base", None) == "floating" else "on"
    gravity = getattr(args, "gravity", "on") == "on"
    if getattr(args, "params", None) is not None:
        arm = Arm.from_file(args.params, _limits(args))
        arm = arm if gravity else arm.without_gravity()
    else:
        arm = Arm.design(getattr(args, "design", "exact"), gravity).with_limits(_limits(args))
    return _base(args, _hardware(args, arm))


def _base(args: argparse.Namespace, arm: Arm) -> Arm:
    """Return the arm on the base the options give.

    ``--base fixed``: fixed (a parameter file's ``[base]`` removed); ``--base floating``: the file's base, else
    the example spacecraft; neither: the file's base if it has one, else fixed. ``--base-mass``,
    ``--base-inertia`` and ``--base-cm`` override the floating base's values.
    """
    from .model.hardware import EXAMPLE_BASE, FloatingBase

    given = [f for f in ("base_mass", "base_inertia", "base_cm") if getattr(args, f, None) is not None]
    choice = getattr(args, "base", None)
    if choice == "fixed" or (choice is None and arm.base is None):
        if given:
            raise ParamsError("base", None, f"--{given[0].replace('_', '-')} describes a floating base; add "
                              "--base floating")
        return arm.with_base(None) if arm.base is not None else arm
    old = arm.base or EXAMPLE_BASE
    if not given:
        return arm.with_base(old)
    mass = old.mass if args.base_mass is None else args.base_mass
    inertia = old.inertia if args.base_inertia is None else args.base_inertia
    cm = old.cm if args.base_cm is None else (args.base_cm[0], args.base_cm[1])
    return arm.with_base(FloatingBase(mass, inertia, cm, "custom"))


def _hardware(args: argparse.Namespace, arm: Arm) -> Arm:
    """Return the arm with the payload, motors and friction the options give (each overrides the file's)."""
    from .model.hardware import Friction, Motors, Payload

    if getattr(args, "payload", None) is not None:
        # --payload 0 drops the file's payload; what the options give is then built as the API builds it, so
        # --payload 0 --payload-inertia I is Payload(0, I) (a massless body of inertia I), not none
        old = arm.payload if args.payload != 0 else None
        inertia = args.payload_inertia if args.payload_inertia is not None else (old.inertia if old else 0.0)
        offset = tuple(args.payload_offset) if args.payload_offset else (old.offset if old else (0.0, 0.0))
        arm = arm.with_payload(Payload(args.payload, inertia, offset))  # Payload(0, 0) is no payload (Arm)
    elif getattr(args, "payload_inertia", None) is not None or getattr(args, "payload_offset", None):
        raise ParamsError("payload", None, "--payload-inertia and --payload-offset describe a payload; give its "
                          "mass with --payload M [kg]")
    if getattr(args, "rotor_inertia", None) is not None or getattr(args, "gear_ratio", None) is not None:
        old_m = arm.motors or Motors()
        arm = arm.with_motors(Motors(args.rotor_inertia if args.rotor_inertia is not None else old_m.rotor_inertia,
                                     args.gear_ratio if args.gear_ratio is not None else old_m.gear_ratio))
    if getattr(args, "coulomb", None) is not None or getattr(args, "viscous", None) is not None:
        old_f = arm.friction or Friction()
        coulomb = args.coulomb if args.coulomb is not None else old_f.coulomb
        viscous = args.viscous if args.viscous is not None else old_f.viscous
        arm = arm.with_friction(Friction(tuple(coulomb) * (9 if len(coulomb) == 1 else 1),
                                         tuple(viscous) * (9 if len(viscous) == 1 else 1)))
    return arm


#: How the console shows a summary field: label and unit ("%" turns a fraction into percent).
_FIELDS: dict[str, tuple[str, str]] = {
    "b": ("plane b", "rad"),
    "q_start": ("start configuration", "rad"),
    "q_goal": ("goal configuration", "rad"),
    "tau_max": ("torque limits", "N m"),
    "duration": ("duration", "s"),
    "peak_base_moment": ("peak base moment", "N m"),
    "peak_dynamic_base_moment": ("peak dynamic base moment", "N m"),
    "peak_dynamic_base_force": ("peak dynamic base force", "N"),
    "static_base_force": ("static base force (weight)", "N"),
    "max_constraint_violation": ("largest closure gap", "m"),
    "max_tracking_error": ("largest tracking error", "rad"),
    "peak_torque": ("peak motor torques", "N m"),
    "start_point": ("tip at start", "m"),
    "end_point": ("tip at end", "m"),
    "torque_saturated": ("torques capped", ""),
    "torque_excess": ("largest torque wanted above the cap", "%"),
    "reactionless_tolerance": ("reactionless tolerance", "N m"),
    "reactionless_rounding_floor": ("rounding floor of the base moment", "N m"),
    "goal_point": ("goal tip", "m"),
    "goal_tip_error": ("final tip error", "m"),
    "goal_joint_error": ("final joint error", "rad"),
    "goal_reached": ("goal reached", ""),
    "goal_tip_tolerance": ("goal tip tolerance", "m"),
    "goal_joint_tolerance": ("goal joint tolerance", "rad"),
    "peak_momentum_moment": ("peak momentum-change moment", "N m"),
    "peak_gravity_moment": ("peak gravity moment", "N m"),
    "friction_smoothing": ("friction smoothing eps", "rad/s"),
    "max_tip_error": ("largest tip error", "m"),
    "peak_removed_moment": ("peak moment removed by the projection", "N m"),
    "final_removed_moment": ("final moment removed by the projection", "N m"),
    "peak_plane_offset": ("peak offset off the plane", "rad"),
    "final_plane_offset": ("final offset off the plane", "rad"),
    "base_attitude_peak": ("peak base attitude", "rad"),
    "base_attitude_final": ("final base attitude", "rad"),
    "base_translation_peak": ("peak base translation", "m"),
    "base_translation_final": ("final base translation", "m"),
    "momentum_drift": ("momentum drift / peak momentum", "%"),
    "linear_momentum_drift": ("linear momentum drift", "kg m/s"),
    "angular_momentum_drift": ("angular momentum drift", "kg m^2/s"),
    "peak_gross_momentum": ("peak momentum (linear, angular)", "kg m/s, kg m^2/s"),
    "inertial_end_point": ("inertial tip at end", "m"),
    "max_inertial_tip_error": ("largest inertial tip error", "m"),
    "planned_base_attitude_peak": ("planned peak base attitude", "rad"),
    "planned_base_attitude_final": ("planned final base attitude", "rad"),
    "base_frame_goal_point": ("goal tip in the base frame", "m"),
    "base_frame_goal_tip_error": ("final tip error in the base frame", "m"),
}

#: The labels of a floating-base run's tip fields, which say their frame (the goal is judged in the inertial one).
_BASE_FRAME_LABELS: dict[str, tuple[str, str]] = {
    "start_point": ("tip at start, base frame", "m"),
    "end_point": ("tip at end, base frame", "m"),
    "goal_point": ("goal tip, inertial frame", "m"),
    "max_tip_error": ("largest tip error, base frame", "m"),
}

#: Summary fields the console leaves to the stderr warnings (and to ``--json``).
_QUIET = frozenset({"reason", "reactionless_reasons"})


def _value(value: Any, unit: str) -> str:
    """Return a summary value as a person reads it: 4 significant digits, its unit, yes/no, percent."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        return f"{100 * value:.3g} %" if unit == "%" else f"{value:.4g} {unit}".rstrip()
    if isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) for v in value):
        return f"[{', '.join(f'{v:.4g}' for v in value)}] {unit}".rstrip()
    if isinstance(value, (list, tuple)):
        return "; ".join(str(v) for v in value) or "none"
    return "none" if value is None else str(value)


def _fields(summary: dict[str, Any], labels: dict[str, tuple[str, str]] | None = None) -> str:
    """Return a summary's fields one per line, labelled and with units (nested tables skipped); ``labels``
    overrides :data:`_FIELDS` for some keys."""
    lines = []
    for key, value in summary.items():
        if isinstance(value, dict) or key in _QUIET:
            continue
        label, unit = (labels or {}).get(key) or _FIELDS.get(key, (key.replace("_", " "), ""))
        lines.append(f"  {label:<36} {_value(value, unit)}")
    return "\n".join(lines)


def _warn(lines: Sequence[str]) -> None:
    """Print a result's warnings (not reactionless, goal missed) on stderr, one line each."""
    for line in lines:
        print(f"zrm: warning: {' '.join(line.split())}", file=sys.stderr)


def _add_tolerance(p: argparse.ArgumentParser) -> None:
    from .reaction import DEFAULT_TOLERANCE

    p.add_argument("--tolerance", type=_finite, default=DEFAULT_TOLERANCE, metavar="NM",
                   help=f"largest peak base moment called reactionless [N m] (default {DEFAULT_TOLERANCE:g})")


def _outputs(args: argparse.Namespace, *names: str) -> None:
    """Check every output of a command before any work: each can be written, and no file is named twice."""
    check_outputs({f"--{name.replace('_', '-')}": getattr(args, name, None) for name in names})


# -- commands ---------------------------------------------------------------
def _cmd_design(args: argparse.Namespace) -> None:
    """The design of Eq. (10); with a payload (``--payload`` or the file's), the loaded arm re-balanced."""
    from .arm import Arm
    from .model.design import solve_balance
    from .model.parameters import TABLE_I, save_params
    from .model.rebalance import format_rebalanced, rebalance
    from .report import design_summary, format_design

    _outputs(args, "write_params")
    given = None if args.params is None else _design_file(args.params)
    params = given.params if given is not None else TABLE_I
    motors, friction = (None, None) if given is None else (given.motors, given.friction)
    if given is not None and given.payload is not None:  # a loaded design: re-balance it as it is
        arm = Arm(params, payload=given.payload, motors=motors, friction=friction)
    else:  # a bare design: made exact first (Table I's rounding cannot be re-balanced)
        arm = Arm(solve_balance(params, near=params.lc), motors=motors, friction=friction)
    arm = _hardware(args, arm)
    if _design_objective(args, params, arm):
        return
    if arm.payload is not None:
        r = rebalance(arm)
        summary = r.summary(n=args.configurations)
        text = format_rebalanced(summary)
        if args.write_params:
            with output_batch():
                r.write_params(args.write_params)
            text += f"\nwrote the re-balanced design with its payload to {args.write_params}"
        _emit(args, summary, text)
        return
    summary = design_summary(params, n=args.configurations)
    text = format_design(summary)
    if args.write_params:
        with output_batch():
            save_params(arm.params, args.write_params, motors=arm.motors, friction=arm.friction)
        text += f"\nwrote the exact design (Eq. 10 to rounding) to {args.write_params}"
    _emit(args, summary, text)


def _design_file(path: str) -> Design:
    """Return the design of a parameter file for ``zrm design``: a file without ``lc`` gets Eq. (10)'s, with a
    warning saying so."""
    from .model.parameters import load_design

    try:
        return load_design(path)
    except ParamsError as exc:
        if exc.field != "lc" or exc.value is not None:
            raise
    design = load_design(path, design_lc=True)
    _warn([f"{path} gives no lc: designed from its m and l by Eq. (10) (the weighted minimum norm, w = m)"])
    return design


def _design_objective(args: argparse.Namespace, params: Params, arm: Arm) -> bool:
    """``zrm design --objective``: balance ``params`` by the objective, print it and the objectives compared, write
    the chosen design with ``--write-params``; return False (nothing done) without ``--objective``."""
    chosen = {"--counter-mass-links": args.counter_mass_links, "--mass-budget": args.mass_budget,
              "--links": args.links}
    if args.objective is None:
        given = [flag for flag, value in chosen.items() if value is not None]
        if given:
            raise ParamsError("objective", None, f"{' and '.join(given)} only go(es) with --objective; give "
                              "--objective min-norm, least-inertia or least-mass, or leave them out")
        return False
    if arm.payload is not None:
        raise ParamsError("objective", args.objective, "--objective designs the unloaded links; for a payload leave "
                          "--objective out (the loaded arm is re-balanced by counter-masses) or give --payload 0")
    from .model.parameters import Params, save_params
    from .report import design_summary, format_design

    summary = design_summary(params, n=args.configurations, objective=args.objective,
                             counter_mass_links=args.counter_mass_links or (), mass_budget=args.mass_budget,
                             links=args.links or "uniform")
    text = format_design(summary)
    if args.write_params:
        design = Params(**summary["objective"]["params"])
        with output_batch():
            save_params(design, args.write_params, motors=arm.motors, friction=arm.friction)
        text += f"\nwrote the {args.objective} design (Eq. 10 to rounding) to {args.write_params}"
    _emit(args, summary, text)
    return True


#: The formats ``zrm export`` writes.
EXPORT_FORMATS = ("mjcf", "urdf")


def _cmd_export(args: argparse.Namespace) -> None:
    """The arm for other tools: a MuJoCo model (closures, motors, rotors, payload, gravity) or its URDF."""
    if args.out is None:
        raise InputFileError("--out", "zrm export needs --out FILE, where to write the model")
    _outputs(args, "out")
    arm = _arm(args)
    if args.format == "mjcf":
        from .model.mjcf import mjcf_string

        text = mjcf_string(arm)
    else:
        from .model.urdf import urdf_string

        if arm.payload is not None or arm.friction is not None:
            what, drop = (("payload", "--payload 0") if arm.payload is not None else
                          ("friction", "--coulomb 0 --viscous 0"))
            raise ParamsError("format", "urdf", f"the URDF holds the links and the motors only, not the {what}; "
                              f"write the MuJoCo model instead (zrm export --format mjcf), or leave it out ({drop})")
        text = urdf_string(arm.params, motors=arm.motors)
    with output_batch():
        write_atomic(args.out, text)
    _print(f"wrote the {args.format.upper()} model of design {arm.name} to {args.out}")


def _cmd_crosscheck(args: argparse.Namespace) -> None:
    """MuJoCo against zrm_pin on the user's design: the Fig. 5 motions replayed, the models compared."""
    from .cases import case_plane
    from .crosscheck import crosscheck

    arm = _arm(args)
    start, goal = _ends(args)
    b = case_plane(arm, start, goal, args.b, paper=args.params is None)[0]
    result = crosscheck(arm, start=start, goal=goal, b=b, duration=args.duration,
                        configurations=args.configurations, seed=args.seed)
    _emit(args, result.summary(), result.text())
    _warn(result.warnings)


def _cmd_reach(args: argparse.Namespace) -> None:
    from .planning.reach import reach
    from .show.figures import plot_reach, save_png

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

    from .planning.workspace import workspace
    from .show.figures import plot_workspace, save_png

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
    from .motion import plan
    from .show.figures import plot_trajectory, save_png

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


def _ends(args: argparse.Namespace) -> tuple[tuple[float, float], tuple[float, float]]:
    """Return a motion's start and goal [m]: ``--start`` and ``--goal``, else the paper's A and B."""
    from .cases import POINT_A, POINT_B

    start = (args.start[0], args.start[1]) if args.start else POINT_A
    goal = (args.goal[0], args.goal[1]) if args.goal else POINT_B
    return start, goal


def _case(args: argparse.Namespace, arm: Arm) -> Case:
    """Return the motion ``zrm simulate``, ``zrm view`` and ``zrm robustness`` run: the paper's A to B unless told
    otherwise, on ``--b``, else on the plane :func:`zrm_pin.cases.case_plane` gives (the paper's b for its A and B
    on a built-in design while it joins them, else the plane ``zrm plan`` chooses), with the reason."""
    from dataclasses import replace

    from .cases import CONTROL_PERIOD, build_case, case_plane

    start, goal = _ends(args)
    b, reason = case_plane(arm, start, goal, args.b, paper=args.params is None)
    case = build_case(args.case, arm, start=start, goal=goal, b=b, duration=args.duration,
                      dt=getattr(args, "dt", CONTROL_PERIOD))
    return replace(case, plane_reason=reason)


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
    from .errors import SimulationError
    from .report import simulation_csv
    from .show.figures import plot_attitude, plot_cases, save_png
    from .simulation import simulate

    _outputs(args, "csv", "png")
    arm = _arm(args)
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
    from .motion import plan

    start, goal = _ends(args)
    m = plan(arm, start, goal, b=args.b, duration=args.duration, method="rns", path=args.path, timing=args.timing)
    return ("rns", f"the {m.path} path in the reaction null space from {start} to {goal} m", m.trajectory, m.b,
            f"start on the plane {m.reason}")


def _cmd_reproduce(args: argparse.Namespace) -> None:
    from .report import format_summary, reproduce

    summary = reproduce(args.out, progress=args.progress)
    _print(format_summary(summary))
    _print(f"report written to {args.out}/report.md")


def _cmd_view(args: argparse.Namespace) -> None:
    """Serve the motion live until stopped; with --html, write its page and exit; with --no-block, build the scene on
    a server, stop it and exit. Each prints only what holds for its mode."""
    from .errors import ViewerError
    from .show.viewer import export_html, show
    from .simulation import simulate

    if args.html is not None and args.port is not None:
        raise ViewerError("--port is the live viewer's; with --html the page is written to a file and no server is "
                          "left to open: give one of them")
    _outputs(args, "html")
    arm = _arm(args)
    case = _case(args, arm)
    res = simulate(arm, case.trajectory)
    title = f"{case.name}: {case.description}{_drawn(res.base_pose)}"
    base_cm = (0.0, 0.0) if arm.base is None else arm.base.cm
    if args.html is not None:
        export_html(args.html, arm.robot, res.t, res.q, res.wrench[:, 5], title=title, base_pose=res.base_pose,
                    base_cm=base_cm)
        print(f"zrm viewer: {case.name}: wrote {args.html}, a self-contained page of the motion; open it in a "
              "browser (no server is running)", flush=True)
        return
    server = show(arm.robot, res.t, res.q, res.wrench[:, 5], port=args.port, block=not args.no_block,
                  announce=not args.no_block, title=title, base_pose=res.base_pose, base_cm=base_cm)
    if server is not None:  # --no-block: the scene was built and sent; stop the server now
        server.close()
        print(f"zrm viewer: {case.name}: the scene was built on a loopback server, now stopped (--no-block): there "
              "is no page to open; drop --no-block to watch it live, or give --html FILE to write a page", flush=True)


def _drawn(base_pose: Any) -> str:
    """Return what the viewer's title says of a floating base (its peak attitude, the exaggeration), or nothing."""
    if base_pose is None:
        return ""
    from .show.viewer import base_exaggeration

    return (f"; floating base, peak attitude {float(abs(base_pose[:, 2]).max()):.3g} rad, drawn x"
            f"{base_exaggeration(base_pose):g}")


def _cmd_bench(args: argparse.Namespace) -> None:
    from .bench import format_table, run_benchmarks

    results = run_benchmarks(quick=args.quick)
    _emit(args, results, format_table(results))


def _cmd_robustness(args: argparse.Namespace) -> None:
    from .cluster import progress_bar
    from .robustness import robustness
    from .show.figures import plot_robustness, save_png

    _outputs(args, "png")
    arm = _arm(args)
    case = _case(args, arm)
    with progress_bar("zrm robustness", "run") as progress:
        result = robustness(arm, case.trajectory, sigma_lc=args.sigma_lc, sigma_m=args.sigma_m, sigma_I=args.sigma_I,
                            sigma_l=args.sigma_l, n=args.n, seed=args.seed, budget=args.budget, workers=args.workers,
                            progress=progress, motion=f"case {case.name} ({case.description}; {case.plane_reason})",
                            scheduler=args.scheduler)
    if args.png:
        with output_batch():
            save_png(plot_robustness(result), args.png)
    _emit(args, result.summary(), result.text())


def _cmd_sweep(args: argparse.Namespace) -> None:
    """A design sweep on Dask: the table, the fronts, the summary, the best designs, written all or nothing."""
    from .cluster import progress_bar
    from .files import atomic_folder
    from .sweep import load_space, sweep
    from .sweep.run import sweep_files

    space = load_space(args.space)
    with atomic_folder(args.out, sweep_files(), what="sweep") as build:  # the folder is checked before any work
        with progress_bar("zrm sweep", "design") as progress:
            result = sweep(space, args.n, seed=args.seed, workers=args.workers, scheduler=args.scheduler,
                           progress=progress)
        written = result.write_into(build, args.write_best)
        text = result.text()  # before the folder is swapped in: a summary that fails leaves no folder
    summary = result.summary() | {"out": args.out, "written": written}
    _emit(args, summary, text + f"\nwrote {', '.join(written)} to {args.out}")


def _add_scheduler(p: argparse.ArgumentParser, what: str) -> None:
    from .cluster import CONNECT_TIMEOUT

    p.add_argument("--scheduler", metavar="ADDRESS",
                   help=f"run {what} on an existing Dask cluster: its scheduler's address, tcp://HOST:PORT (from "
                   f"`dask scheduler`; one that does not answer within {CONNECT_TIMEOUT:g} s is an error); not with "
                   "--workers")


def _add_sweep(command: Callable[..., argparse.ArgumentParser]) -> None:
    """The ``zrm sweep`` command's options."""
    from .cluster import MAX_WORKERS, local_cores
    from .sweep.run import MAX_WRITE_BEST
    from .sweep.space import MAX_DESIGNS, MAX_SEED

    p = command("sweep", _cmd_sweep, "evaluate many designs of a space on Dask: the balance, its penalty, the "
                "reactionless workspace area, the TOPPRA time of a reference motion; the table, the Pareto fronts")
    p.add_argument("--space", type=_path, required=True, metavar="SPACE.toml",
                   help="the design space: [vary] name = [low, high] (m1..m9, I1..I9, l1 l2 l3 l5 l9, payload), "
                   "optional base = \"file.toml\", [motion], [limits], [balance], [workspace], [robustness]")
    p.add_argument("--n", type=_Count(1, MAX_DESIGNS, "designs"), required=True, metavar="N",
                   help=f"designs, 1 to {MAX_DESIGNS}: design 0 is the base design, the others Sobol points")
    _output(p, "--out", "the folder to write (designs.parquet, designs.csv, summary.json, pareto.png, "
            "design-<i>.toml), all or nothing; an older sweep there is replaced", metavar="DIR", required=True)
    p.add_argument("--workers", type=_Count(1, MAX_WORKERS, "processes"), default=None, metavar="K",
                   help=f"worker processes of a local Dask cluster, 1 to {MAX_WORKERS} (1: this process; default: "
                   f"the local cores, {local_cores()}); the table does not depend on it")
    _add_scheduler(p, "the designs")
    p.add_argument("--seed", type=_Count(0, MAX_SEED, "the largest seed"), default=0, metavar="S",
                   help=f"seed of the scrambled Sobol draws, 0 to {MAX_SEED} (default 0)")
    p.add_argument("--write-best", type=_Count(0, MAX_WRITE_BEST, "parameter files"), default=0, metavar="K",
                   help="write the best K designs (those no design beats on area, added inertia and duration "
                   "together, largest area first) as parameter files design-<i>.toml (default 0)")


def _add_limits(p: argparse.ArgumentParser) -> None:
    from .limits import DEFAULT_LIMITS

    d = DEFAULT_LIMITS
    p.add_argument("--alpha1", nargs=2, type=_finite, metavar=("LO", "HI"),
                   help=f"limits of alpha1 = q2 - q1 [rad] (default {d.alpha1[0]:.4g} {d.alpha1[1]:.4g})")
    p.add_argument("--alpha2", nargs=2, type=_finite, metavar=("LO", "HI"),
                   help=f"limits of alpha2 = q3 - q2 + pi [rad] (default {d.alpha2[0]:.4g} {d.alpha2[1]:.4g})")
    p.add_argument("--margin", type=_finite, metavar="M",
                   help=f"least distance of every parallelogram from flat [rad] (default {d.margin:g})")


def _add_design(p: argparse.ArgumentParser, gravity: bool = False) -> None:
    from .arm import DESIGNS

    p.add_argument("--design", choices=DESIGNS, default="exact",
                   help="exact: Table I made exact (default); table-i: Table I as printed")
    p.add_argument("--params", type=_path, metavar="FILE", help="TOML parameter file (overrides --design)")
    if gravity:
        p.add_argument("--gravity", choices=("on", "off"), default="on", help="gravity along -y, or none (space)")
    _add_hardware(p)


def _add_base(p: argparse.ArgumentParser) -> None:
    """The base of ``zrm simulate`` and ``zrm view``: fixed, or free-floating (gravity then off by default)."""
    from .model.hardware import EXAMPLE_BASE

    e = EXAMPLE_BASE
    g = p.add_argument_group("the base (an arm on a satellite)")
    g.add_argument("--base", choices=("fixed", "floating"),
                   help="fixed, or floating: free in the plane, gravity off (default: the parameter file's [base] "
                   "if it has one, else fixed)")
    g.add_argument("--base-mass", type=_finite, metavar="M",
                   help=f"floating base mass [kg] (default: the example spacecraft {e.name}'s {e.mass:g})")
    g.add_argument("--base-inertia", type=_finite, metavar="I",
                   help=f"its inertia about the motor axis [kg m^2] (default {e.inertia:g})")
    g.add_argument("--base-cm", nargs=2, type=_finite, metavar=("X", "Y"),
                   help=f"its CM from the motor axis in the base frame [m] (default {e.cm[0]:g} {e.cm[1]:g})")
    p.set_defaults(gravity=None)  # on for a fixed base, off for a floating one (see _arm)


def _add_objective(p: argparse.ArgumentParser) -> None:
    """``zrm design``'s design objectives (:func:`zrm_pin.model.design.balance`)."""
    from .model.design import BUDGET_FACTOR, LINKS, OBJECTIVES

    g = p.add_argument_group("design objectives (each says the optimisation it solves; penalty against uniform "
                             "links with mid-length CMs)")
    g.add_argument("--objective", choices=OBJECTIVES,
                   help="min-norm: the paper's weighted minimum norm (moved CMs: min sum m_i lc_i^2); least-inertia: "
                   "the least sum h_ii; least-mass: the least added mass (needs --counter-mass-links)")
    g.add_argument("--counter-mass-links", nargs="+", type=_Count(1, 9, "the arm has nine links"), metavar="LINK",
                   help="links 1..9 that may carry a counter-mass (a point mass within the link's length of its "
                   "reference point); without it the CMs move with the masses fixed (the paper)")
    g.add_argument("--mass-budget", type=_finite, metavar="KG",
                   help=f"most added mass for least-inertia with counter-masses [kg] (default {BUDGET_FACTOR:g} x "
                   "the least added mass)")
    g.add_argument("--links", choices=LINKS,
                   help="what counter-masses are added to: uniform bars with mid-length CMs (default) or the "
                   "given lc")


def _add_hardware(p: argparse.ArgumentParser) -> None:
    """The real arm's options: payload, motors, friction (each overrides the parameter file's table)."""
    g = p.add_argument_group("the real arm (each overrides the parameter file's [payload], [motors], [friction])")
    g.add_argument("--payload", type=_finite, metavar="M", help="payload mass at the end effector [kg]; 0 removes it")
    g.add_argument("--payload-inertia", type=_finite, metavar="I", help="payload inertia about its CM [kg m^2]")
    g.add_argument("--payload-offset", nargs=2, type=_finite, metavar=("X", "Y"),
                   help="payload CM from the end effector, in link 9's frame [m]")
    g.add_argument("--rotor-inertia", nargs=3, type=_finite, metavar=("J1", "J2", "J3"),
                   help="rotor inertia of each motor [kg m^2] (default 0: direct drive, the paper's)")
    g.add_argument("--gear-ratio", nargs=3, type=_finite, metavar=("N1", "N2", "N3"),
                   help="gear ratio of each motor, rotor turns per joint turn (default 1)")
    g.add_argument("--coulomb", nargs="+", type=_finite, metavar="C",
                   help="Coulomb friction at the nine joints j1..j9 [N m]: one value for all, or nine")
    g.add_argument("--viscous", nargs="+", type=_finite, metavar="V",
                   help="viscous friction at the nine joints j1..j9 [N m s/rad]: one value for all, or nine")


def _point(p: argparse.ArgumentParser, name: str, required: bool = True, default: str = "") -> None:
    p.add_argument(f"--{name}", nargs=2, type=_finite, metavar=("X", "Y"), required=required,
                   help=f"{name} point [m]{default}")


def _add_motion(p: argparse.ArgumentParser) -> None:
    """The motion of ``simulate`` and ``view``: a Fig. 5 case between two points on a plane."""
    from .cases import CASES, PAPER_B, POINT_A, POINT_B
    from .simulation import MIN_CONTROL_STEPS

    p.add_argument("--case", choices=CASES, default="reactionless", help="which path (default reactionless)")
    _point(p, "start", required=False, default=f" (default the paper's A, {POINT_A[0]:.2f} {POINT_A[1]:.2f})")
    _point(p, "goal", required=False, default=f" (default the paper's B, {POINT_B[0]:.2f} {POINT_B[1]:.2f})")
    p.add_argument("--b", type=_finite, help=f"pose constant of the reactionless plane [rad] (default: {PAPER_B:g} "
                   "for the paper's A and B on the built-in designs while it joins them on the arm, otherwise chosen "
                   "as zrm plan chooses it; said why)")
    p.add_argument("--duration", type=_finite, default=1.5, help=f"quintic travel time [s] (default 1.5; at least "
                   f"{MIN_CONTROL_STEPS} control periods)")


def _output(p: argparse.ArgumentParser, flag: str, help_text: str, metavar: str = "FILE", **kw: Any) -> None:
    p.add_argument(flag, type=_path, metavar=metavar, help=help_text, **kw)


def build_parser() -> argparse.ArgumentParser:
    """Return the ``zrm`` argument parser."""
    from . import __version__
    from .cases import CONTROL_PERIOD
    from .model.robot import MAX_BALANCE_CONFIGURATIONS

    parser = _Parser(prog="zrm", description="The zero-reaction manipulator (Papadopoulos and Abu-Abed). SI units.")
    parser.add_argument("--version", action="version", version=f"zrm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def command(name: str, func: Callable[[argparse.Namespace], None], help_text: str,
                json_flag: bool = True) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_func=func)
        if json_flag:
            p.add_argument("--json", action="store_true",
                           help="print one JSON object (valid JSON: inf and nan are written as null)")
        return p

    p = command("design", _cmd_design, "the balancing design (Eq. 10, Table I) and its check with Pinocchio")
    p.add_argument("--params", type=_path, metavar="FILE", help="TOML parameter file (default: Table I)")
    p.add_argument("--configurations", default=1000, metavar="N",
                   type=_Count(1, MAX_BALANCE_CONFIGURATIONS, "about a minute of checking"),
                   help=f"random configurations for the Pinocchio check, 1 to {MAX_BALANCE_CONFIGURATIONS} "
                   "(default 1000)")
    _add_objective(p)
    _add_hardware(p)
    _output(p, "--write-params", "write the exact design (the lc nearest the given ones solving Eq. 10), or with "
            "--objective the design it chose, as a parameter file", metavar="OUT")
    p = command("urdf", _cmd_export, "write the URDF of a design: the same command as `zrm export --format urdf` "
                "(its transmissions carry the file's gear ratios; a payload or friction is refused)", json_flag=False)
    p.set_defaults(format="urdf")
    _output(p, "--out", "where to write the URDF", metavar="PATH", required=True)
    _add_design(p, gravity=True)
    p = command("export", _cmd_export, "write the arm for other tools: a MuJoCo model (MJCF) with its closures, "
                "motors and gravity, or its URDF", json_flag=False)
    p.add_argument("--format", choices=EXPORT_FORMATS, default="mjcf",
                   help="mjcf: a MuJoCo model (default); urdf: the URDF with its transmissions")
    _output(p, "--out", "where to write the model (required)")
    _add_design(p, gravity=True)
    p = command("crosscheck", _cmd_crosscheck, "MuJoCo against zrm_pin: the Fig. 5 motions replayed open loop in "
                "the MuJoCo export, and the mass matrix, gravity and momentum compared")
    _point(p, "start", required=False, default=" (default the paper's A)")
    _point(p, "goal", required=False, default=" (default the paper's B)")
    p.add_argument("--b", type=_finite, help="pose constant of the plane [rad] (default: the paper's on the built-in "
                   "designs, otherwise chosen)")
    from .simulation import MIN_CONTROL_STEPS

    p.add_argument("--duration", type=_finite, default=1.5, help="quintic travel time [s] (default 1.5; at least "
                   f"{MIN_CONTROL_STEPS} control periods, {MIN_CONTROL_STEPS * CONTROL_PERIOD:g} s)")
    p.add_argument("--configurations", type=_Count(1, 100_000, "random configurations"), default=20, metavar="N",
                   help="random configurations the models are compared at, 1 to 100000 (default 20)")
    p.add_argument("--seed", type=_Count(0, 2**32 - 1, "the largest seed"), default=0, metavar="S",
                   help="seed of the random configurations (default 0)")
    _add_limits(p)
    _add_design(p, gravity=True)
    p = command("reach", _cmd_reach, "can the goal be reached from the start on a reactionless plane (Fig. 3)")
    _point(p, "start")
    _point(p, "goal")
    _add_limits(p)
    _add_design(p)
    _output(p, "--png", "write Fig. 3 (q1 against b) there")
    p = command("workspace", _cmd_workspace, "the reactionless workspace of a plane (Fig. 4)")
    p.add_argument("--b", type=_finite, required=True, help="pose constant [rad]")
    p.add_argument("--point", nargs=2, type=_finite, action="append", metavar=("X", "Y"),
                   help=f"a point to test [m] (repeatable, at most {MAX_POINTS} times)")
    _add_limits(p)
    _add_design(p)
    _output(p, "--png", "write Fig. 4 there")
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
    p.add_argument("--floating-control", choices=("floating", "continuous", "fixed"),
                   help="on a floating base (--base floating, or the parameter file's [base]; refused on a fixed "
                   "base): computed torque on the floating model at the control rate (default), the same at every "
                   "integration step (exact tracking), or the fixed-base law")
    p = command("reproduce", _cmd_reproduce, "reproduce the paper into a report folder (the main job)",
                json_flag=False)
    _output(p, "--out", "report folder (default zrm-report); built beside it and swapped in whole, replacing an "
            "older report there", metavar="DIR", default="zrm-report")
    bar = p.add_mutually_exclusive_group()
    bar.add_argument("--progress", action="store_const", const=True, default="auto",
                     help="draw the progress bar even when stderr is not a terminal (default: only on a terminal)")
    bar.add_argument("--no-progress", dest="progress", action="store_const", const=False, help="no progress bar")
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
    p = command("bench", _cmd_bench, "benchmarks, measured side by side in one run")
    from .bench import quick_text

    p.add_argument("--quick", action="store_true", help=quick_text())
    p = command("robustness", _cmd_robustness, "run a motion planned and controlled on the nominal arm on many "
                "perturbed arms: the peak base moment's distribution, the share within a budget, the sensitivities")
    from .reaction import DEFAULT_TOLERANCE
    from .robustness import DEFAULT_TOLERANCES, MAX_RUNS, MAX_SEED, MAX_WORKERS, local_cores

    tol = DEFAULT_TOLERANCES
    for name, what, default in (
            ("lc", "of each CM distance [m]", f"{tol.lc:g} m, a CM known to {1e3 * tol.lc:g} mm from CAD"),
            ("m", "of each mass, a fraction (0.01 = 1 %%)", f"{tol.m:g}, weighed to {100 * tol.m:g} %%"),
            ("I", "of each moment of inertia, a fraction", f"{tol.I:g}, computed to {100 * tol.I:g} %%"),
            ("l", "of each length [m] (the lengths a parallelogram shares move together)",
             f"{tol.l:g} m, bored to {1e3 * tol.l:g} mm")):
        p.add_argument(f"--sigma-{name}", dest=f"sigma_{name}", type=_finite, default=getattr(tol, name), metavar="S",
                       help=f"standard deviation of the normal errors {what} (default {default}; 0 leaves these "
                       "errors out; all four 0 is refused)")
    p.add_argument("--n", type=_Count(1, MAX_RUNS, "about 0.05 s of simulation each"), default=200, metavar="N",
                   help=f"perturbed arms, 1 to {MAX_RUNS} (default 200)")
    p.add_argument("--seed", type=_Count(0, MAX_SEED, "the largest seed"), default=0, metavar="S",
                   help=f"seed of the errors, 0 to {MAX_SEED} (default 0); the same seed gives the same result")
    p.add_argument("--budget", type=_finite, default=DEFAULT_TOLERANCE, metavar="NM",
                   help=f"the peak base moment an arm may put on its base [N m] (default {DEFAULT_TOLERANCE:g}, the "
                   "reactionless tolerance)")
    p.add_argument("--workers", type=_Count(1, MAX_WORKERS, "processes"), default=None, metavar="W",
                   help=f"processes running the arms, 1 to {MAX_WORKERS} (default: the local cores, {local_cores()}); "
                   "the result does not depend on it")
    _add_scheduler(p, "the arms")
    _add_motion(p)
    _add_limits(p)
    _add_design(p, gravity=True)
    _output(p, "--png", "write the histogram of the peak base moment and the sensitivity chart there")
    _add_sweep(command)
    return parser


def _interrupted(signals: _Signals, signum: int) -> int:
    signals.closing = True
    _say(f"zrm: interrupted ({signal.Signals(signum).name})")
    return 128 + signum


def _run(argv: Sequence[str] | None, signals: _Signals) -> int:
    import warnings

    args = build_parser().parse_args(argv)
    # Warnings (numpy overflow in an intermediate, say) are collected: an error is then its one line alone,
    # and a success prints each distinct warning once, on one line.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for noise in (DeprecationWarning, PendingDeprecationWarning, ResourceWarning):  # for developers, not users
            warnings.simplefilter("ignore", noise)
        try:
            args._func(args)
        except ZrmError as exc:
            if signals.first is not None:  # the interruption came first; the error is its consequence
                return _interrupted(signals, signals.first)
            signals.closing = True
            _say(f"zrm: error: {exc}")
            return 2
        except BrokenPipeError:  # output piped into a command that stopped reading: nothing more to say
            _silence_stdout()
            return 0
    if signals.first is not None:  # a signal some library caught on the way: the command was still interrupted
        return _interrupted(signals, signals.first)
    for text in dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught):
        _say(f"zrm: warning: {text}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status.

    Args:
        argv: The arguments after ``zrm``; None reads ``sys.argv`` (the installed command: the
            signals are then ignored from the end of the command to the process's exit).

    Returns:
        0 on success, 2 for an error a user can cause (one line on stderr), 128 + the signal's
        number when SIGINT, SIGTERM or SIGHUP ended the command (one line on stderr).
    """
    signals = _Signals()
    signals.install()
    try:
        return _run(argv, signals)
    except KeyboardInterrupt as exc:  # Interrupted, or Ctrl-C where no handler could be installed
        return _interrupted(signals, exc.signum if isinstance(exc, Interrupted) else signals.first or signal.SIGINT)
    finally:
        signals.restore(for_good=argv is None)
