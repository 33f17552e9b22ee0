"""What the commands of ``zrm`` share: printing, argument types, the options of the arm and of a motion.

Printing: :func:`_print` and :func:`_emit` write a command's result on stdout (one JSON object with ``--json``),
:func:`_say` and :func:`_warn` one line on stderr; :func:`_fields` shows a summary's fields with their labels and
units (:data:`_FIELDS`). Arguments: the types :func:`_finite`, :class:`_Count` and :func:`_path`; the option groups
of the design, the real arm (payload, motors, friction), the joint limits, the base, a motion's points and case, an
output file; and what they build: the arm (:func:`_arm`), its limits, base and hardware, the case a command runs.

Only the standard library is imported here; each helper imports the rest of zrm_pin when it runs.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from ..errors import InputFileError, ParamsError
from ..files import check_interrupt, check_outputs, os_reason

if TYPE_CHECKING:
    from ..arm import Arm
    from ..cases import Case
    from ..limits import Limits
    from ..model.compliant import CompliantBase

#: How a command module adds its subcommand: ``command(name, handler, help_text, json_flag=True)`` returns the
#: subcommand's parser (see :func:`zrm_pin.cli.entry.build_parser`).
Command = Callable[..., argparse.ArgumentParser]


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
    from ..files import json_text

    _print(json_text(obj) if getattr(args, "json", False) else text)


def _limits(args: argparse.Namespace) -> Limits:
    from ..limits import DEFAULT_LIMITS, Limits

    a1, a2 = getattr(args, "alpha1", None), getattr(args, "alpha2", None)
    margin = getattr(args, "margin", None)
    if a1 is None and a2 is None and margin is None:
        return DEFAULT_LIMITS
    d = DEFAULT_LIMITS
    return Limits(alpha1=d.alpha1 if a1 is None else (a1[0], a1[1]),
                  alpha2=d.alpha2 if a2 is None else (a2[0], a2[1]), margin=d.margin if margin is None else margin)


def _arm(args: argparse.Namespace) -> Arm:
    """Return the arm a command works on (``--params`` wins over ``--design``), under its limits and gravity."""
    from ..arm import Arm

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
    from ..model.hardware import EXAMPLE_BASE, FloatingBase

    given = [f for f in ("base_mass", "base_inertia", "base_cm") if getattr(args, f, None) is not None]
    choice = getattr(args, "base", None)
    springs = [f for f in ("base_stiffness", "base_damping", "settle", "shaper") if getattr(args, f, None) is not None]
    if springs and choice != "compliant":
        raise ParamsError("base", None, f"--{springs[0].replace('_', '-')} describes a compliant base; add "
                          "--base compliant")
    if choice == "compliant":  # the arm stays on a fixed base: the compliant one is built apart (_compliant_base)
        return arm.with_base(None) if arm.base is not None else arm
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


def _compliant_base(args: argparse.Namespace) -> CompliantBase:
    """Return the compliant base of ``--base compliant``: the example platform, its body's mass, inertia and CM
    overridden by ``--base-mass``, ``--base-inertia``, ``--base-cm``, its springs by ``--base-stiffness K [KX KY]``
    (one value: pinned on the motor axis; three: on translational springs too) and ``--base-damping C [CX CY]``."""
    from ..model.compliant import EXAMPLE_COMPLIANT, CompliantBase
    from ..model.hardware import FloatingBase

    e = EXAMPLE_COMPLIANT
    k, c = args.base_stiffness, args.base_damping
    for name, values in (("--base-stiffness", k), ("--base-damping", c)):
        if values is not None and len(values) not in (1, 3):
            raise ParamsError(name, values, f"{name} takes 1 value (rotational) or 3 (rotational, x, y), not "
                              f"{len(values)}")
    if c is not None and len(c) == 3 and (k is None or len(k) == 1):
        raise ParamsError("--base-damping", c, "--base-damping CX CY damp translational springs; give them with "
                          "--base-stiffness K KX KY, or give --base-damping C alone")
    body = e.body
    if any(getattr(args, f, None) is not None for f in ("base_mass", "base_inertia", "base_cm")):
        body = FloatingBase(body.mass if args.base_mass is None else args.base_mass,
                            body.inertia if args.base_inertia is None else args.base_inertia,
                            body.cm if args.base_cm is None else (args.base_cm[0], args.base_cm[1]), "custom")
    custom = any(x is not None for x in (k, c)) or body is not e.body
    return CompliantBase(body, e.stiffness if k is None else k[0], e.damping if c is None else c[0],
                         None if k is None or len(k) == 1 else (k[1], k[2]),
                         (0.0, 0.0) if c is None or len(c) == 1 else (c[1], c[2]), "custom" if custom else e.name)


def _hardware(args: argparse.Namespace, arm: Arm) -> Arm:
    """Return the arm with the payload, motors and friction the options give (each overrides the file's)."""
    from ..model.hardware import Friction, Motors, Payload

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


#: Options of ``zrm plan`` only the planar arm takes (refused with ``--urdf`` or ``--arm spatial``), and their
#: defaults there.
PLAN_PLANAR_ONLY = {"start": None, "b": None, "path": None, "tau_max": None, "vel_max": None, "alpha1": None,
                "alpha2": None, "margin": None, "design": None, "params": None, "payload": None,
                "payload_inertia": None, "payload_offset": None, "rotor_inertia": None, "gear_ratio": None,
                "coulomb": None, "viscous": None, "tolerance": None, "png": None}

#: Options only an arm from a URDF takes (refused without ``--urdf``).
PLAN_URDF_ONLY = ("joints", "q_from", "frame", "offset", "base", "base_mass", "base_inertia")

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
    from ..reaction import DEFAULT_TOLERANCE

    p.add_argument("--tolerance", type=_finite, default=DEFAULT_TOLERANCE, metavar="NM",
                   help=f"largest peak base moment called reactionless [N m] (default {DEFAULT_TOLERANCE:g})")


def _outputs(args: argparse.Namespace, *names: str) -> None:
    """Check every output of a command before any work: each can be written, and no file is named twice."""
    check_outputs({f"--{name.replace('_', '-')}": getattr(args, name, None) for name in names})


def _ends(args: argparse.Namespace) -> tuple[tuple[float, float], tuple[float, float]]:
    """Return a motion's start and goal [m]: ``--start`` and ``--goal``, else the paper's A and B."""
    from ..cases import POINT_A, POINT_B

    start = (args.start[0], args.start[1]) if args.start else POINT_A
    goal = (args.goal[0], args.goal[1]) if args.goal else POINT_B
    return start, goal


def _case(args: argparse.Namespace, arm: Arm) -> Case:
    """Return the motion ``zrm simulate``, ``zrm view`` and ``zrm robustness`` run: the paper's A to B unless told
    otherwise, on ``--b``, else on the plane :func:`zrm_pin.cases.case_plane` gives (the paper's b for its A and B
    on a built-in design while it joins them, else the plane ``zrm plan`` chooses), with the reason."""
    from dataclasses import replace

    from ..cases import CONTROL_PERIOD, build_case, case_plane

    start, goal = _ends(args)
    b, reason = case_plane(arm, start, goal, args.b, paper=args.params is None)
    case = build_case(args.case, arm, start=start, goal=goal, b=b, duration=args.duration,
                      dt=getattr(args, "dt", CONTROL_PERIOD))
    return replace(case, plane_reason=reason)


def _add_limits(p: argparse.ArgumentParser) -> None:
    from ..limits import DEFAULT_LIMITS

    d = DEFAULT_LIMITS
    p.add_argument("--alpha1", nargs=2, type=_finite, metavar=("LO", "HI"),
                   help=f"limits of alpha1 = q2 - q1 [rad] (default {d.alpha1[0]:.4g} {d.alpha1[1]:.4g})")
    p.add_argument("--alpha2", nargs=2, type=_finite, metavar=("LO", "HI"),
                   help=f"limits of alpha2 = q3 - q2 + pi [rad] (default {d.alpha2[0]:.4g} {d.alpha2[1]:.4g})")
    p.add_argument("--margin", type=_finite, metavar="M",
                   help=f"least distance of every parallelogram from flat [rad] (default {d.margin:g})")


def _add_design(p: argparse.ArgumentParser, gravity: bool = False) -> None:
    from ..arm import DESIGNS

    p.add_argument("--design", choices=DESIGNS, default="exact",
                   help="exact: Table I made exact (default); table-i: Table I as printed")
    p.add_argument("--params", type=_path, metavar="FILE", help="TOML parameter file (overrides --design)")
    if gravity:
        p.add_argument("--gravity", choices=("on", "off"), default="on", help="gravity along -y, or none (space)")
    _add_hardware(p)


def _add_base(p: argparse.ArgumentParser) -> None:
    """The base of ``zrm simulate`` and ``zrm view``: fixed, or free-floating (gravity then off by default)."""
    from ..model.hardware import EXAMPLE_BASE

    e = EXAMPLE_BASE
    g = p.add_argument_group("the base (an arm on a satellite)")
    g.add_argument("--base", choices=("fixed", "floating", "compliant"),
                   help="fixed, floating: free in the plane, gravity off, or compliant: on springs and dampers to "
                   "the ground, gravity on (default: the parameter file's [base] if it has one, else fixed)")
    g.add_argument("--base-mass", type=_finite, metavar="M",
                   help=f"floating base mass [kg] (default: the example spacecraft {e.name}'s {e.mass:g})")
    g.add_argument("--base-inertia", type=_finite, metavar="I",
                   help=f"its inertia about the motor axis [kg m^2] (default {e.inertia:g})")
    g.add_argument("--base-cm", nargs=2, type=_finite, metavar=("X", "Y"),
                   help=f"its CM from the motor axis in the base frame [m] (default {e.cm[0]:g} {e.cm[1]:g})")
    _add_compliant(p)
    p.set_defaults(gravity=None)  # on for a fixed base, off for a floating one (see _arm)


def _add_compliant(p: argparse.ArgumentParser) -> None:
    """The compliant base's springs, dampers, settle time and shaper (``--base compliant``)."""
    from ..model.compliant import EXAMPLE_COMPLIANT

    e = EXAMPLE_COMPLIANT
    g = p.add_argument_group("the compliant base (--base compliant: a truck, a rover; the body as --base-mass, "
                             f"--base-inertia, --base-cm, default the example platform's {e.body.mass:g} kg, "
                             f"{e.body.inertia:g} kg m^2)")
    g.add_argument("--base-stiffness", nargs="+", type=_finite, metavar="K",
                   help=f"K [N m/rad] about the motor axis, the base pinned to the ground there (default "
                   f"{e.stiffness:g}); or K KX KY [N m/rad, N/m, N/m]: on translational springs at the axis too")
    g.add_argument("--base-damping", nargs="+", type=_finite, metavar="C",
                   help=f"C [N m s/rad] (default {e.damping:g}), or C CX CY [N m s/rad, N s/m, N s/m] with three "
                   "stiffnesses; an overdamped base is allowed (it is said)")
    g.add_argument("--settle", type=_finite, metavar="S",
                   help="time simulated after the motion ends [s], > 0 (default 3 periods of the base's slowest mode)")
    g.add_argument("--shaper", choices=("zv", "zvd"),
                   help="shape the motion's reference for the base's slowest mode (its frequency and damping from "
                   "the model at the start, the servo holding the joints), and compare with the unshaped motion")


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
    from ..cases import CASES, PAPER_B, POINT_A, POINT_B
    from ..simulation import MIN_CONTROL_STEPS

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
