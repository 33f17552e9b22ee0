"""``zrm reaction``: the reaction of a joint motion of any arm read from its URDF, on a fixed or a floating base.

The arm's options (:func:`add_urdf_options`): ``--urdf FILE``, ``--joints J1,J2,...`` (the moving joints; the
others movable off a loop are locked at 0, those on a loop follow the closures), ``--base fixed|floating``,
``--base-mass M --base-inertia IXX IYY IZZ`` (the base body's inertial replaced, floating only), ``--gravity
on|off`` (default on for a fixed base, off for a floating one). :func:`urdf_body` builds the
:class:`~zrm_pin.multibody.Multibody` from them, for ``zrm reaction``, ``zrm simulate --urdf``, ``zrm view --urdf``
and ``zrm plan --urdf`` alike; :func:`joint_names` reads ``--joints`` for each.
"""

from __future__ import annotations

import argparse
import os
from typing import TYPE_CHECKING

from ..errors import ParamsError
from ..files import output_batch, write_atomic
from ._common import Command, _Count, _emit, _fields, _finite, _output, _outputs, _path

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..multibody import Multibody
    from ..multibody.reaction import Reaction


#: How the console shows the figures of an arm from its URDF (label, unit), for ``zrm reaction``, ``zrm simulate
#: --urdf`` and ``zrm plan --urdf`` alike (:mod:`zrm_pin.multibody.figures`), beside
#: :data:`~zrm_pin.cli._common._FIELDS`.
URDF_LABELS: dict[str, tuple[str, str]] = {
    "peak_base_force": ("peak base force", "N"),
    "peak_base_moment": ("peak base moment", "N m"),
    "peak_momentum_force": ("peak force from the motion", "N"),
    "peak_momentum_moment": ("peak moment from the motion", "N m"),
    "peak_gravity_force": ("peak force of the weight", "N"),
    "peak_gravity_moment": ("peak moment of the weight", "N m"),
    "base_rotation_final": ("final base rotation vector log R(T)", "rad"),
    "base_attitude_final": ("final base attitude |log R(T)|", "rad"),
    "base_attitude_peak": ("peak base attitude", "rad"),
    "base_position_final": ("final base displacement", "m"),
    "momentum_drift": ("momentum drift / bodies' momenta", "%"),
    "linear_momentum_drift": ("linear momentum drift", "kg m/s"),
    "angular_momentum_drift": ("angular momentum drift", "kg m^2/s"),
    "cm_drift": ("system CM drift", "m"),
    "base_mass": ("base mass", "kg"),
}

#: How the console shows the reaction's own fields.
_LABELS: dict[str, tuple[str, str]] = URDF_LABELS | {
    "base": ("base", ""),
    "q_from": ("from", "rad or m"),
    "q_to": ("to", "rad or m"),
    "profile": ("time profile", ""),
    "samples": ("samples", ""),
    "gravity": ("gravity, base frame", "m/s^2"),
}


def joint_names(text: str) -> list[str]:
    """``--joints J1,J2,...`` as a list of names (an argparse type: an empty name is refused in one line)."""
    names = [n.strip() for n in text.split(",")]
    if not text.strip() or any(not n for n in names):
        raise argparse.ArgumentTypeError(f"{text[:60]!r} is not a list of joint names; give them comma-separated, "
                                         "e.g. --joints j1,j2,j3")
    return names


def add_urdf_options(p: argparse.ArgumentParser, required: bool = True) -> None:
    """The options of an arm read from a URDF: the file, its moving joints, its base and gravity."""
    g = p.add_argument_group("the arm, from its URDF")
    g.add_argument("--urdf", type=_path, metavar="FILE", required=required,
                   help="the arm's URDF (serial or closed-chain; closures as <zrm_loop_closure> or "
                   "<drake:ball_constraint>)")
    g.add_argument("--joints", type=joint_names, metavar="J1,J2,...",
                   help="the moving joints, comma-separated (default: the file's <transmission> joints, else every "
                   "movable joint off a loop); every other movable joint off a loop is locked at 0, those on a loop "
                   "follow the closures")
    g.add_argument("--base", choices=("fixed", "floating"), default="fixed",
                   help="fixed: the root link held at rest (default); floating: free, zero momentum at the start, no "
                   "external wrench, gravity off")
    g.add_argument("--base-mass", type=_finite, metavar="M",
                   help="floating base: the base body's mass [kg], its CM at the root link's origin, replacing the "
                   "inertial of the root link and the links fixed to it")
    g.add_argument("--base-inertia", nargs=3, type=_finite, metavar=("IXX", "IYY", "IZZ"),
                   help="floating base: its diagonal inertia about the root link's origin, root link axes [kg m^2] "
                   "(needs --base-mass)")
    g.add_argument("--gravity", choices=("on", "off"),
                   help="gravity along the file's <zrm_gravity>, else -z of the root link, 9.81 m/s^2 (default: on "
                   "for a fixed base, off for a floating one; a floating base in gravity is refused)")


def urdf_body(args: argparse.Namespace, path: str | os.PathLike[str] | None = None) -> Multibody:
    """The arm the options give (see :func:`add_urdf_options`): the URDF ``path`` (default ``--urdf``), its
    ``--joints``, on ``--base`` (default fixed) with gravity by ``--gravity`` (default on for a fixed base, off for
    a floating one)."""
    from ..multibody import Multibody

    base = getattr(args, "base", None) or "fixed"
    given = [f for f in ("base_mass", "base_inertia") if getattr(args, f, None) is not None]
    if base == "fixed" and given:
        raise ParamsError(given[0], getattr(args, given[0]), f"--{given[0].replace('_', '-')} describes a floating "
                          "base (a held base's inertial puts nothing on it); add --base floating")
    gravity = (base == "fixed") if args.gravity is None else args.gravity == "on"
    return Multibody.from_urdf(args.urdf if path is None else path, joints=args.joints, base=base,
                               base_mass=args.base_mass, base_inertia=args.base_inertia, gravity=gravity)


def _head(args: argparse.Namespace, body: Multibody, r: Reaction) -> str:
    what = (f"{len(body.joints)} moving joints ({', '.join(body.joints)})" +
            (f", {len(body.passive)} passive on {len(body.closures)} closures" if body.passive else "") +
            (f", {len(body.locked)} locked at 0" if body.locked else ""))
    base = ("held base" if r.base == "fixed" else
            f"free-floating base of {r.base_mass:.4g} kg (zero momentum at the start, no external wrench)")
    g = float((r.gravity @ r.gravity) ** 0.5)
    gravity = f"gravity {g:.4g} m/s^2" if g else "gravity off"
    return (f"{args.urdf}: {what}; {base}, {gravity}\n"
            f"the joint line from --from to --to, {r.motion.profile} profile over {r.motion.duration:.4g} s")


def _cmd_reaction(args: argparse.Namespace) -> None:
    from ..multibody.reaction import reaction
    from ..show.figures import save_png

    _outputs(args, "csv", "png")
    body = urdf_body(args)
    r = reaction(body, args.q_from, args.q_to, duration=args.duration, profile=args.profile, samples=args.samples)
    with output_batch():  # both or neither
        if args.csv:
            write_atomic(args.csv, r.csv())
        if args.png:
            save_png(_figure(r, os.path.basename(str(args.urdf))), args.png)
    s = r.summary()
    rows = {k: v for k, v in s.items() if k not in ("frames", "duration", "profile", "base", "gravity", "joints")}
    _emit(args, s, _head(args, body, r) + "\n" + _fields(rows, _LABELS) + f"\nframes: {s['frames']}")


def _figure(r: Reaction, name: str) -> Figure:
    """The reaction over time: the base wrench (force, moment; total and parts) or the base pose (rotation vector,
    attitude, position)."""
    import numpy as np
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.0, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    if r.wrench is not None and r.momentum_wrench is not None and r.gravity_wrench is not None:
        for ax, cols, unit, what in ((top, slice(0, 3), "N", "force"), (bottom, slice(3, 6), "N m", "moment")):
            for tag, w, style in (("total", r.wrench, "-"), ("momentum part", r.momentum_wrench, "--"),
                                  ("gravity part", r.gravity_wrench, ":")):
                norm = np.linalg.norm(w[:, cols], axis=1)
                ax.plot(r.t, norm, style, label=f"|{what}|, {tag} (peak {norm.max():.4g} {unit})")
            ax.set_ylabel(f"base {what} [{unit}]")
        fig.suptitle(f"{name}: the wrench the motion puts on the held base (base frame)")
    elif r.base_rotation is not None and r.base_position is not None:
        for k, axis in enumerate("xyz"):
            top.plot(r.t, r.base_rotation[:, k], label=f"log R, {axis}")
            bottom.plot(r.t, r.base_position[:, k], label=f"position, {axis}")
        attitude = np.linalg.norm(r.base_rotation, axis=1)
        top.plot(r.t, attitude, "k--", label=f"attitude |log R| (peak {attitude.max():.4g} rad)")
        top.set_ylabel("base rotation [rad]")
        bottom.set_ylabel("base position [m]")
        fig.suptitle(f"{name}: the free base's pose in the inertial frame (the base frame at t = 0)")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    bottom.set_xlabel("t [s]")
    return fig


def add_reaction_command(command: Command) -> None:
    """``zrm reaction``: its subcommand, handler and options."""
    from .._checks import MAX_SAMPLES
    from ..multibody.reaction import DEFAULT_DURATION, DEFAULT_SAMPLES, FRAMES, PROFILES

    what = "the reaction of a joint motion of any arm from its URDF: the wrench on a fixed base, or the pose of a " \
        "floating one"
    p = command("reaction", _cmd_reaction, what)
    p.description = f"{what}. Fixed: {FRAMES['fixed']}. Floating: {FRAMES['floating']}. SI units."
    add_urdf_options(p)
    p.add_argument("--from", dest="q_from", nargs="+", type=_finite, required=True, metavar="Q",
                   help="the moving joints' start values, in --joints order [rad or m]")
    p.add_argument("--to", dest="q_to", nargs="+", type=_finite, required=True, metavar="Q",
                   help="their end values [rad or m]")
    p.add_argument("--duration", type=_finite, default=DEFAULT_DURATION,
                   help=f"travel time T [s] (default {DEFAULT_DURATION:g})")
    p.add_argument("--profile", choices=PROFILES, default=PROFILES[0],
                   help="s(t/T) of the joint line q0 + (q1 - q0) s: quintic rest to rest (default), or linear "
                   "(constant rates)")
    p.add_argument("--samples", type=_Count(2, MAX_SAMPLES, "the most samples of a curve"), default=DEFAULT_SAMPLES,
                   help=f"samples in time, both ends included (default {DEFAULT_SAMPLES})")
    _output(p, "--csv", "write t, the joints' values and rates, and the base wrench (total, momentum part, gravity "
            "part) or the base pose (position, rotation vector, quaternion x y z w) per sample")
    _output(p, "--png", "write a plot of the base wrench or the base pose over time")
