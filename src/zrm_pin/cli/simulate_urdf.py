"""``zrm simulate --urdf`` and ``zrm view --urdf``: any arm read from its URDF, simulated or shown moving.

The options of an arm from a URDF (``--urdf``, ``--joints``, ``--from``, ``--to``, ``--profile``) sit beside the
planar arm's on the same subcommands; an option of one kind given with the other is refused in one line
(:func:`track_options` records which options the command line gave). Shared by both kinds: ``--duration``,
``--dt``, ``--base``, ``--base-mass``, ``--base-inertia`` (one value for the planar arm, three with ``--urdf``),
``--gravity``, ``--json`` and the outputs.

Only the standard library is imported here; the handlers import the rest when they run.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from ..errors import ParamsError
from ._common import _emit, _fields, _finite, _outputs, _path
from .reaction import URDF_LABELS, joint_names, urdf_body

#: The options only an arm from a URDF takes.
URDF_OPTIONS = ("--urdf", "--joints", "--from", "--to", "--profile")

#: The options both kinds of arm take.
SHARED_OPTIONS = ("--duration", "--dt", "--base", "--base-mass", "--base-inertia", "--gravity", "--json",
                  "--csv", "--html", "--port", "--no-block", "--help")

#: Console labels and units of the ``--urdf`` summary's own fields, beside the figures' (URDF_LABELS).
_LABELS: dict[str, tuple[str, str]] = URDF_LABELS | {
    "duration": ("duration", "s"),
    "dt": ("control period", "s"),
    "max_tracking_error": ("largest tracking error", "rad or m"),
    "final_tracking_error": ("final tracking error", "rad or m"),
    "peak_torque": ("peak joint efforts", "N m or N"),
    "max_closure_gap": ("largest closure gap", "m"),
}

#: Summary keys the console head states instead of listing them.
_STATED = frozenset({"base", "joints", "profile", "q_from", "q_to", "frames", "urdf"})


class _Given:
    """Wraps an argparse action so that the option, when the command line gives it, is recorded in ``_given``."""

    _classes: dict[type, type] = {}

    @classmethod
    def wrap(cls, action: argparse.Action) -> None:
        base = type(action)
        if base not in cls._classes:
            def _call(self: argparse.Action, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                         values: Any, option_string: str | None = None) -> None:
                name = next((o for o in self.option_strings if o.startswith("--")), self.dest)  # not an abbreviation
                namespace._given = (*getattr(namespace, "_given", ()), name)
                base.__call__(self, parser, namespace, values, option_string)

            cls._classes[base] = type(f"Given{base.__name__}", (base,), {"__call__": _call})
        action.__class__ = cls._classes[base]


def track_options(p: argparse.ArgumentParser) -> None:
    """Record every option the command line gives (``args._given``), to refuse one kind's options with the other."""
    p.set_defaults(_given=())
    for action in p._actions:
        if action.option_strings and not isinstance(action, argparse._HelpAction):
            _Given.wrap(action)


def add_urdf_options(p: argparse.ArgumentParser, what: str) -> None:
    """The options of an arm from a URDF on ``zrm simulate`` or ``zrm view`` (``what`` says what it does)."""
    from ..multibody.figures import frames_text
    from ..multibody.motion import DEFAULT_DURATION, PROFILES

    g = p.add_argument_group(f"any arm from its URDF (--urdf: {what}; the planar arm's options are refused "
                             "with it)", f"Frames (also in the JSON, frames). Fixed base: {frames_text('fixed')}. "
                             f"Floating base: {frames_text('floating')}.")
    g.add_argument("--urdf", type=_path, metavar="FILE", help="the arm's URDF (serial or closed-chain, 3-D); "
                   "package:// meshes resolve under example-robot-data's share folder")
    g.add_argument("--joints", type=joint_names, metavar="J1,J2,...", help="the moving joints, comma-separated "
                   "(default: the file's <transmission> joints, else every movable joint off a loop); every other "
                   "movable joint is locked at 0, the joints on a loop follow the closures")
    g.add_argument("--from", dest="q_from", nargs="+", type=_finite, metavar="Q",
                   help="the moving joints' start values [rad or m], one per joint")
    g.add_argument("--to", dest="q_to", nargs="+", type=_finite, metavar="Q",
                   help="their end values [rad or m]: the path is q0 + (q1 - q0) s(t / T)")
    g.add_argument("--profile", choices=PROFILES,
                   help="s: quintic (at rest at both ends, the default) or linear (constant rate)")
    for action in p._actions:  # the planar arm's one value, or the URDF base's three
        if "--duration" in action.option_strings:
            action.help = f"{action.help}; with --urdf the joint path's travel time T (default {DEFAULT_DURATION:g})"
        if "--base" in action.option_strings:
            action.help = f"{action.help}; with --urdf a free flyer in 3-D, gravity off by default"
        if "--base-mass" in action.option_strings:
            action.help = (f"{action.help}; with --urdf the base body's mass, its CM at the root link's origin "
                           "(default: the file's inertials)")
        if "--base-inertia" in action.option_strings:
            action.nargs = "+"
            action.metavar = "I"
            action.help = (f"{action.help}; with --urdf three values IXX IYY IZZ [kg m^2] about the root link's "
                           "origin, with --base-mass M, replacing the base body's inertial")
    track_options(p)


def _kind_check(args: argparse.Namespace) -> None:
    """Refuse an option of one kind of arm given with the other (one line), and the planar base inertia's count."""
    given = tuple(getattr(args, "_given", ()))
    if getattr(args, "urdf", None) is not None:
        planar = [o for o in given if o not in URDF_OPTIONS and o not in SHARED_OPTIONS]
        if planar:
            raise ParamsError("urdf", args.urdf, f"{planar[0]} is an option of the planar arm, not of an arm "
                              "from its URDF; drop it (with --urdf the motion is --from Q... --to Q..., with --joints "
                              "and --profile), or drop --urdf")
        return
    urdf = [o for o in given if o in URDF_OPTIONS]
    if urdf:
        raise ParamsError("urdf", None, f"{urdf[0]} is an option of an arm from its URDF; add --urdf FILE, or "
                          "drop it for the planar arm")
    inertia = getattr(args, "base_inertia", None)
    if inertia is not None:
        if len(inertia) != 1:
            raise ParamsError("base_inertia", inertia, f"--base-inertia takes one value I [kg m^2] for the planar "
                              f"arm ({len(inertia)} given); three IXX IYY IZZ are for --urdf")
        args.base_inertia = inertia[0]


def planar_or_urdf(args: argparse.Namespace) -> bool:
    """Check which kind of arm the command line asks for; return whether it is an arm from a URDF."""
    _kind_check(args)
    return getattr(args, "urdf", None) is not None


def _body(args: argparse.Namespace) -> Any:
    """The arm of ``--urdf`` (:func:`~zrm_pin.cli.reaction.urdf_body`), its base inertia three values."""
    if args.base_inertia is not None and len(args.base_inertia) != 3:
        raise ParamsError("base_inertia", args.base_inertia, f"--base-inertia takes three values IXX IYY IZZ "
                          f"[kg m^2] with --urdf ({len(args.base_inertia)} given)")
    return urdf_body(args)


def _ends(args: argparse.Namespace, body: Any) -> tuple[list[float], list[float]]:
    """The motion's start and end values [rad or m] (their count is the motion's check), refused when missing."""
    for flag, values in (("--from", args.q_from), ("--to", args.q_to)):
        if values is None:
            raise ParamsError(flag, None, f"{flag} is missing: with --urdf give --from Q... --to Q..., one value "
                              f"per moving joint ({body.nm}: {', '.join(body.joints)})")
    return list(args.q_from), list(args.q_to)


def _duration(args: argparse.Namespace) -> float:
    """The travel time [s]: ``--duration`` when given, else the URDF arm's default (the planar default differs)."""
    from ..multibody.simulate import DEFAULT_DURATION

    return float(args.duration) if "--duration" in getattr(args, "_given", ()) else DEFAULT_DURATION


def _rows(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if v is not None and k not in _STATED}


def _head(args: argparse.Namespace, body: Any, summary: dict[str, Any]) -> str:
    base = ("floating base: free, zero total momentum at the start, base body "
            f"{body.base_inertia.mass:.4g} kg" if body.base == "floating" else "fixed base: held at rest")
    gravity = "gravity on" if body.gravity_on else "gravity off"
    return (f"{args.urdf}: {summary['profile']} joint path of {', '.join(body.joints)} from "
            f"{_vector(summary['q_from'])} to {_vector(summary['q_to'])} in {summary['duration']:.4g} s, computed "
            f"torque on the moving joints\n{base}; {gravity}; arm mass {body.mass:.4g} kg"
            + (f"; {len(body.closures)} loop closures, passive joints {', '.join(body.passive)}" if body.closed else
               ""))


def _vector(values: Iterable[float]) -> str:
    return "[" + ", ".join(f"{v:.4g}" for v in values) + "]"


def cmd_simulate_urdf(args: argparse.Namespace) -> None:
    """``zrm simulate --urdf``: simulate the arm along the joint path and print its figures."""
    from ..files import write_atomic
    from ..multibody.simulate import simulate_motion

    _outputs(args, "csv")
    body = _body(args)
    q_from, q_to = _ends(args, body)
    run = simulate_motion(body, q_from, q_to, duration=_duration(args), profile=args.profile or "quintic",
                          dt=args.dt)
    if args.csv:
        write_atomic(args.csv, run.csv())
    summary: dict[str, Any] = {"urdf": str(args.urdf)} | run.summary()
    frames: dict[str, str] = summary["frames"]
    text = (_head(args, body, summary) + "\n" + _fields(_rows(summary), _LABELS) + "\nframes: "
            + "; ".join(f"{k}: {v}" for k, v in frames.items()))
    _emit(args, summary, text)


def cmd_view_urdf(args: argparse.Namespace) -> None:
    """``zrm view --urdf``: simulate the motion and show it (live on 127.0.0.1, or a page with --html)."""
    from ..errors import ViewerError
    from ..multibody.simulate import simulate_motion
    from ..show.multibody_view import view_multibody

    if args.html is not None and args.port is not None:
        raise ViewerError("--port is the live viewer's; with --html the page is written to a file and no server is "
                          "left to open: give one of them")
    _outputs(args, "html")
    body = _body(args)
    q_from, q_to = _ends(args, body)
    run = simulate_motion(body, q_from, q_to, duration=_duration(args), profile=args.profile or "quintic")
    s = run.summary()
    name = Path(str(args.urdf)).stem
    title = f"{name}: {s['profile']} joint path in {s['duration']:.4g} s, {body.base} base"
    figures = ([f"peak base moment {s['peak_base_moment']:.4g} N m, peak base force {s['peak_base_force']:.4g} N "
                "(at the base frame origin)"] if body.base == "fixed" else
               [f"base attitude: final {s['base_attitude_final']:.4g} rad, peak {s['base_attitude_peak']:.4g} rad "
                "(drawn to scale)"])
    server, how = view_multibody(body, run.t, run.q, title=title, lines=figures, html=args.html, port=args.port,
                                 block=not args.no_block, announce=not args.no_block)
    if args.html is not None:
        print(f"zrm viewer: {name}: wrote {args.html}, a self-contained page of the motion drawn with {how}; open it "
              "in a browser (no server is running)", flush=True)
    elif server is not None:  # --no-block: the scene was built and sent; stop the server now
        server.close()
        print(f"zrm viewer: {name}: the scene was built on a loopback server with {how}, now stopped (--no-block): "
              "there is no page to open; drop --no-block to watch it live, or give --html FILE", flush=True)
