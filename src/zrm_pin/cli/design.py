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
    from ..rebalancing import format_rebalanced, rebalance
    from ..report import design_summary, format_design

    if spatial.run_spatial(args):
        return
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
    from ..model.parameter_file import load_design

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
    from ..model.parameter_file import save_params
    from ..model.parameters import Params
    from ..report import design_summary, format_design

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


def _add_objective(p: argparse.ArgumentParser) -> None:
    """``zrm design``'s design objectives (:func:`zrm_pin.model.design.balance`)."""
    from ..model.design import BUDGET_FACTOR, LINKS, OBJECTIVES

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
