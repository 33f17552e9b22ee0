"""``zrm design``, ``zrm urdf`` and ``zrm export``: the balancing design of Eq. (10), and the arm written for other
tools (a MuJoCo model or its URDF)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ..errors import InputFileError, ParamsError
from ..files import output_batch, write_atomic
from . import spatial
from ._common import (
    Command,
    _add_design,
    _add_hardware,
    _arm,
    _Count,
    _emit,
    _finite,
    _hardware,
    _output,
    _outputs,
    _path,
    _print,
    _warn,
)

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.parameter_file import Design
    from ..model.parameters import Params


def _cmd_design(args: argparse.Namespace) -> None:
    """The design of Eq. (10); with a payload (``--payload`` or the file's), the loaded arm re-balanced."""
    from ..arm import Arm
    from ..model.design import solve_balance
    from ..model.parameter_file import save_params
    from ..model.parameters import TABLE_I
    from ..report import design_summary, format_design

    if spatial.run_spatial(args):
        return
    _outputs(args, "write_params")
    given, no_lc = (None, False) if args.params is None else _design_file(args.params)
    params = given.params if given is not None else TABLE_I
    motors, friction = (None, None) if given is None else (given.motors, given.friction)
    payload = None if given is None else given.payload
    if payload is not None or no_lc:  # a loaded design (re-balanced as it is) or one designed from scratch
        arm = Arm(params, payload=payload, motors=motors, friction=friction)
    else:  # a bare design: made exact first (Table I's rounding cannot be re-balanced)
        arm = Arm(solve_balance(params, near=params.lc), motors=motors, friction=friction)
    arm = _hardware(args, arm)
    if arm.payload is not None:
        _design_payload(args, arm, given, no_lc)
        return
    _free_options_need_payload(args)
    if _design_objective(args, params, arm, no_lc):
        return
    summary = design_summary(params, n=args.configurations)
    text = format_design(summary)
    if no_lc:
        summary["lc_solved"] = LC_SOLVED["min-norm"]
        _warn([f"{args.params} gives no lc: {summary['lc_solved']}"])
    if args.write_params:
        with output_batch():
            save_params(arm.params, args.write_params, motors=arm.motors, friction=arm.friction)
        text += f"\nwrote the exact design (Eq. 10 to rounding) to {args.write_params}"
    _emit(args, summary, text)


#: How ``zrm design`` solves the ``lc`` of a file that gives none, by objective (moved CMs: no mass added).
LC_SOLVED = {
    "min-norm": "designed from its m and l by Eq. (10): lc solved by the weighted minimum norm, min sum m_i lc_i^2 "
    "(moved CMs, no mass added)",
    "least-inertia": "designed from its m and l by Eq. (10): lc solved for the least sum h_ii with the masses fixed, "
    "min sum m_i lc_i^2 (moved CMs, no mass added)",
    "least-mass": "designed from its m and l by Eq. (10): lc solved with no mass added (moved CMs, the least added "
    "mass there is); of those designs, min sum m_i lc_i^2",
    "uniform": "designed from its m and l as uniform bars (each CM at mid-length: lc not solved), the counter-masses "
    "placed on them to meet Eq. (10)",
}


def _design_file(path: str) -> tuple[Design, bool]:
    """Return the design of a parameter file for ``zrm design`` and whether the file leaves ``lc`` out (its ``lc``
    then Eq. (10)'s weighted minimum norm until the objective designs it)."""
    from ..model.parameter_file import load_design

    try:
        return load_design(path), False
    except ParamsError as exc:
        if exc.field != "lc" or exc.value is not None:
            raise
    return load_design(path, design_lc=True), True


def _free_options_need_payload(args: argparse.Namespace) -> None:
    """Refuse ``--counter-mass-at`` and ``--counter-mass-reach`` without a payload (they place its counter-masses)."""
    given = [flag for flag, value in (("--counter-mass-at", args.counter_mass_at),
                                      ("--counter-mass-reach", args.counter_mass_reach)) if value]
    if given:
        raise ParamsError("payload", None, f"{' and '.join(given)} place the counter-masses of a payload; give "
                          "--payload M [kg] (or a file with [payload]), or leave them out")


def _design_payload(args: argparse.Namespace, arm: Arm, given: Design | None, no_lc: bool) -> None:
    """``zrm design`` with a payload: the loaded arm re-balanced (counter-masses placed freely by the objective by
    default, at the places named with ``--counter-mass-at``, or CMs designed from scratch for a file without lc),
    printed with what to build; written with ``--write-params`` (counter-masses as ``[[counter_mass]]``)."""
    from ..arm import Arm
    from ..model.design import uniform_links
    from ..rebalancing import format_rebalanced, rebalance

    if args.links is not None:
        raise ParamsError("links", args.links, "--links chooses the links of an unloaded design; with a payload "
                          "the counter-masses go on the links as given: leave --links out")
    objective = args.objective or "least-mass"
    free = args.counter_mass_links or args.counter_mass_reach or args.mass_budget is not None
    lc_solved = None
    if args.counter_mass_at:
        if args.objective is not None or free:
            raise ParamsError("counter_mass_at", args.counter_mass_at, "--counter-mass-at names fixed places (their "
                              "masses solved); --objective, --counter-mass-links, --counter-mass-reach and "
                              "--mass-budget place counter-masses freely: give one or the other")
        if no_lc:
            raise ParamsError("lc", None, f"{args.params} gives no lc: counter-masses at fixed places need the links "
                              "as built; give lc, or leave --counter-mass-at out (lc is then designed)")
        _check_points(arm, args.counter_mass_at)
        r = rebalance(arm, counter_masses=args.counter_mass_at)
    elif no_lc and not free:
        r = rebalance(arm, movable=range(1, 10), scratch=True)
        lc_solved = LC_SOLVED[objective]
    else:
        if no_lc:
            arm = Arm(uniform_links(arm.params), arm.limits, payload=arm.payload, motors=arm.motors,
                      friction=arm.friction)
            lc_solved = LC_SOLVED["uniform"]
        links = list(args.counter_mass_links) if args.counter_mass_links else None
        r = rebalance(arm, objective=objective, counter_mass_links=links,
                      reach=_reach(args, arm, links), mass_budget=args.mass_budget)
    if lc_solved is not None:
        _warn([f"{args.params} gives no lc: {lc_solved}"])
    summary = r.summary(n=args.configurations) | {"lc_solved": lc_solved}
    text = format_rebalanced(summary)
    if args.write_params:
        own = given.links if given is not None and given.counter_masses else None
        with output_batch():
            r.write_params(args.write_params, links=own, earlier=() if given is None else given.counter_masses)
        kept = "" if r.method == "moved CMs" else " (the links as given, the counter-masses as [[counter_mass]])"
        text += f"\nwrote the re-balanced design with its payload to {args.write_params}{kept}"
    _emit(args, summary, text)


def _check_points(arm: Arm, points: list[tuple[int, float]]) -> None:
    """Refuse a named place beyond its link's reach ``|s| <= l``."""
    from ..model.design import within_reach

    for link, s in points:
        within_reach(arm.params, link, s, s)


def _reach(args: argparse.Namespace, arm: Arm, links: list[int] | None) -> list[tuple[float, float]] | None:
    """Return the reach of each allowed link (the user's ``--counter-mass-reach``, else ``(-l, l)``), or None."""
    from ..counter_masses import DEFAULT_LINKS
    from ..model.design import counter_mass_reach

    if not args.counter_mass_reach:
        return None
    allowed = sorted(set(links or DEFAULT_LINKS))  # the order place_counter_masses takes the reach in
    reach = dict(enumerate(counter_mass_reach(arm.params), start=1))
    for link, lo, hi in args.counter_mass_reach:
        if link not in allowed:
            raise ParamsError("counter_mass_reach", link, f"--counter-mass-reach bounds link {link}, which may not "
                              f"carry a counter-mass (allowed: {', '.join(map(str, allowed))}); add it to "
                              "--counter-mass-links or leave its bounds out")
        reach[link] = (lo, hi)
    return [reach[j] for j in allowed]


def _design_objective(args: argparse.Namespace, params: Params, arm: Arm, no_lc: bool) -> bool:
    """``zrm design --objective``: balance ``params`` by the objective, print it and the objectives compared, write
    the chosen design with ``--write-params`` (counter-masses as ``[[counter_mass]]`` entries beside the links they
    are added to); return False (nothing done) without ``--objective``."""
    chosen = {"--counter-mass-links": args.counter_mass_links, "--mass-budget": args.mass_budget,
              "--links": args.links}
    if args.objective is None:
        given = [flag for flag, value in chosen.items() if value is not None]
        if given:
            raise ParamsError("objective", None, f"{' and '.join(given)} only go(es) with --objective; give "
                              "--objective min-norm, least-inertia or least-mass, or leave them out")
        return False
    from ..model.design import uniform_links
    from ..model.hardware import CounterMassBody
    from ..model.parameter_file import save_params
    from ..model.parameters import Params
    from ..report import design_summary, format_design

    if no_lc and args.links == "given":
        raise ParamsError("links", "given", f"{args.params} gives no lc, so there are no given links to add "
                          "counter-masses to; leave --links out (uniform bars) or give lc")
    summary = design_summary(params, n=args.configurations, objective=args.objective,
                             counter_mass_links=args.counter_mass_links or (), mass_budget=args.mass_budget,
                             links=args.links or "uniform")
    o = summary["objective"]
    if no_lc:
        summary["lc_solved"] = LC_SOLVED["uniform" if o["counter_masses"] else args.objective]
        _warn([f"{args.params} gives no lc: {summary['lc_solved']}"])
    text = format_design(summary)
    if args.write_params:
        bodies = [CounterMassBody(c["link"], c["mass"], c["position"]) for c in o["counter_masses"]]
        design = Params(**o["params"]) if not bodies else uniform_links(params) if o["links"] == "uniform" else params
        with output_batch():
            save_params(design, args.write_params, motors=arm.motors, friction=arm.friction, counter_masses=bodies)
        text += f"\nwrote the {args.objective} design (Eq. 10 to rounding) to {args.write_params}"
    _emit(args, summary, text)
    return True


#: The formats ``zrm export`` writes.
EXPORT_FORMATS = ("mjcf", "urdf")


def _cmd_export(args: argparse.Namespace) -> None:
    """The arm for other tools: a MuJoCo model (closures, motors, rotors, payload, gravity) or its URDF."""
    if spatial.run_spatial(args):
        return
    if args.out is None:
        raise InputFileError("--out", "zrm export needs --out FILE, where to write the model")
    _outputs(args, "out")
    arm = _arm(args)
    if args.format == "mjcf":
        from ..mjcf import mjcf_string

        text = mjcf_string(arm)
    else:
        from ..model.urdf import urdf_string

        if arm.payload is not None or arm.friction is not None:
            what, drop = (("payload", "--payload 0") if arm.payload is not None else
                          ("friction", "--coulomb 0 --viscous 0"))
            raise ParamsError("format", "urdf", f"the URDF holds the links and the motors only, not the {what}; "
                              f"write the MuJoCo model instead (zrm export --format mjcf), or leave it out ({drop})")
        text = urdf_string(arm.params, motors=arm.motors)
    with output_batch():
        write_atomic(args.out, text)
    _print(f"wrote the {args.format.upper()} model of design {arm.name} to {args.out}")


def _link_numbers(text: str, count: int, form: str) -> tuple[int, list[float]]:
    """Return ``LINK`` and the ``count`` numbers [m] of an option value ``LINK:X[:Y]``, or refuse it naming the form."""
    parts = text.split(":")
    if len(parts) != count + 1:
        raise argparse.ArgumentTypeError(f"{text[:40]!r} is not {form}; give a link number and {count} position(s) "
                                         f"[m] separated by ':'")
    link = _Count(1, 9, "the arm has nine links")(parts[0])
    return link, [_finite(v) for v in parts[1:]]


def _link_reach(text: str) -> tuple[int, float, float]:
    """An argparse type: ``LINK:LO:HI``, a link and the interval [m] its counter-mass may sit in."""
    link, (lo, hi) = _link_numbers(text, 2, "LINK:LO:HI")
    return link, lo, hi


def _link_point(text: str) -> tuple[int, float]:
    """An argparse type: ``LINK:POS``, a link and a place on it [m]."""
    link, (s,) = _link_numbers(text, 1, "LINK:POS")
    return link, s


def _add_objective(p: argparse.ArgumentParser) -> None:
    """``zrm design``'s design objectives (:func:`zrm_pin.model.design.balance`)."""
    from ..model.design import BUDGET_FACTOR, LINKS, OBJECTIVES

    g = p.add_argument_group("design objectives (each says the optimisation it solves; penalty against uniform "
                             "links with mid-length CMs)")
    g.add_argument("--objective", choices=OBJECTIVES,
                   help="min-norm: the paper's weighted minimum norm (moved CMs: min sum m_i lc_i^2); least-inertia: "
                   "the least sum h_ii; least-mass: the least added mass (an exact linear programme; needs "
                   "--counter-mass-links without a payload). With a payload the counter-masses are placed freely "
                   "(position and mass chosen) by it; default least-mass")
    g.add_argument("--counter-mass-links", nargs="+", type=_Count(1, 9, "the arm has nine links"), metavar="LINK",
                   help="links 1..9 that may carry a counter-mass (a point mass within the link's length of its "
                   "joint, behind it too); without it the CMs move with the masses fixed (the paper), or with a "
                   "payload links 1 2 3 5 9")
    g.add_argument("--counter-mass-reach", nargs="+", type=_link_reach, metavar="LINK:LO:HI",
                   help="with a payload: where on a link its counter-mass may sit, from LO to HI [m] measured like "
                   "the link's lc (within -l..l; default the whole -l..l)")
    g.add_argument("--counter-mass-at", nargs="+", type=_link_point, metavar="LINK:POS",
                   help="with a payload: fixed places for the counter-masses, a position [m] on each link measured "
                   "like its lc; only their masses are solved (instead of placing them freely)")
    g.add_argument("--mass-budget", type=_finite, metavar="KG",
                   help=f"most added mass for least-inertia with counter-masses [kg] (default {BUDGET_FACTOR:g} x "
                   "the least added mass)")
    g.add_argument("--links", choices=LINKS,
                   help="what counter-masses are added to: uniform bars with mid-length CMs (default) or the "
                   "given lc")


def add_design_command(command: Command) -> None:
    """``zrm design``: its subcommand, handler and options."""
    from ..model.robot import MAX_BALANCE_CONFIGURATIONS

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
    spatial.add_arm_options(p)


def add_urdf_command(command: Command) -> None:
    """``zrm urdf``: its subcommand, handler and options."""
    p = command("urdf", _cmd_export, "write the URDF of a design: the same command as `zrm export --format urdf` "
                "(its transmissions carry the file's gear ratios; a payload or friction is refused)", json_flag=False)
    p.set_defaults(format="urdf")
    _output(p, "--out", "where to write the URDF", metavar="PATH", required=True)
    _add_design(p, gravity=True)


def add_export_command(command: Command) -> None:
    """``zrm export``: its subcommand, handler and options."""
    p = command("export", _cmd_export, "write the arm for other tools: a MuJoCo model (MJCF) with its closures, "
                "motors and gravity, or its URDF", json_flag=False)
    p.add_argument("--format", choices=EXPORT_FORMATS, default="mjcf",
                   help="mjcf: a MuJoCo model (default); urdf: the URDF with its transmissions")
    _output(p, "--out", "where to write the model (required)")
    _add_design(p, gravity=True)
    spatial.add_arm_options(p)
