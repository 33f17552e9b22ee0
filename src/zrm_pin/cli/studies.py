"""``zrm crosscheck``, ``zrm robustness`` and ``zrm sweep``: the studies of a design: MuJoCo against zrm_pin,
a motion run on many perturbed arms, and many designs of a space evaluated on Dask."""

from __future__ import annotations

import argparse

from ..files import output_batch
from ._common import (
    Command,
    _add_design,
    _add_limits,
    _add_motion,
    _arm,
    _case,
    _Count,
    _emit,
    _ends,
    _finite,
    _output,
    _outputs,
    _path,
    _point,
    _warn,
)


def _cmd_crosscheck(args: argparse.Namespace) -> None:
    """MuJoCo against zrm_pin on the user's design: the Fig. 5 motions replayed, the models compared."""
    from ..cases import case_plane
    from ..crosscheck import crosscheck

    arm = _arm(args)
    start, goal = _ends(args)
    b = case_plane(arm, start, goal, args.b, paper=args.params is None)[0]
    result = crosscheck(arm, start=start, goal=goal, b=b, duration=args.duration,
                        configurations=args.configurations, seed=args.seed)
    _emit(args, result.summary(), result.text())
    _warn(result.warnings)


def _cmd_robustness(args: argparse.Namespace) -> None:
    """The Monte Carlo of perturbed arms at the given tolerances, or with --budget the tolerances that keep its
    p95 within the budget, each checked by a Monte Carlo."""
    from ..progress import progress_bar
    from ..reaction import DEFAULT_TOLERANCE
    from ..robustness import robustness
    from ..robustness_budget import allocate
    from ..show.figures import plot_robustness, save_png

    _outputs(args, "png")
    arm = _arm(args)
    case = _case(args, arm)
    sigmas = {f"sigma_{k}": getattr(args, f"sigma_{k}") for k in ("lc", "m", "I", "l")}
    common = {"n": args.n, "seed": args.seed, "workers": args.workers, "scheduler": args.scheduler,
              "motion": f"case {case.name} ({case.description}; {case.plane_reason})"}
    with progress_bar("zrm robustness", "run") as progress:
        if args.budget is None:
            result = robustness(arm, case.trajectory, **sigmas, **common, budget=DEFAULT_TOLERANCE,
                                precision=args.precision, progress=progress)
        else:
            allocation = allocate(arm, case.trajectory, **sigmas, **common, budget=args.budget, progress=progress)
            result = allocation.ratio.check
    if args.png:
        with output_batch():
            save_png(plot_robustness(result), args.png)
    if args.budget is None:
        _emit(args, result.summary(), result.text())
    else:
        _emit(args, allocation.summary(), allocation.text())


def _cmd_sweep(args: argparse.Namespace) -> None:
    """A design sweep on Dask: the table, the fronts, the summary, the best designs, written all or nothing."""
    from ..files import atomic_folder
    from ..progress import progress_bar
    from ..sweep import load_space, sweep
    from ..sweep.result import sweep_files

    space = load_space(args.space)
    with atomic_folder(args.out, sweep_files(), what="sweep") as build:  # the folder is checked before any work
        with progress_bar("zrm sweep", "design") as progress:
            result = sweep(space, args.n, seed=args.seed, workers=args.workers, scheduler=args.scheduler,
                           progress=progress, areas=args.areas)
        written = result.write_into(build, args.write_best)
        text = result.text()  # before the folder is swapped in: a summary that fails leaves no folder
    summary = result.summary() | {"out": args.out, "written": written}
    _emit(args, summary, text + f"\nwrote {', '.join(written)} to {args.out}")


def _add_scheduler(p: argparse.ArgumentParser, what: str) -> None:
    from ..cluster import CONNECT_TIMEOUT

    p.add_argument("--scheduler", metavar="ADDRESS",
                   help=f"run {what} on an existing Dask cluster: its scheduler's address, tcp://HOST:PORT (from "
                   f"`dask scheduler`; one that does not answer within {CONNECT_TIMEOUT:g} s is an error); not with "
                   "--workers")


def add_sweep_command(command: Command) -> None:
    """``zrm sweep``: its subcommand, handler and options."""
    from ..cluster import MAX_WORKERS, local_cores
    from ..sweep.result import MAX_WRITE_BEST
    from ..sweep.run import AREAS
    from ..sweep.space import MAX_DESIGNS, MAX_SEED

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
    p.add_argument("--areas", choices=AREAS, default=AREAS[0],
                   help="front (default): converge the workspace area of the designs that can reach a front or "
                   "decide design 0's place, the others bounded by the raster (the same fronts and front "
                   "designs); all: converge every design's area")
    p.add_argument("--write-best", type=_Count(0, MAX_WRITE_BEST, "parameter files"), default=0, metavar="K",
                   help="write the best K designs (those no design beats on area, added inertia and duration "
                   "together, largest area first) as parameter files design-<i>.toml (default 0)")


def add_crosscheck_command(command: Command) -> None:
    """``zrm crosscheck``: its subcommand, handler and options."""
    from ..cases import CONTROL_PERIOD

    p = command("crosscheck", _cmd_crosscheck, "MuJoCo against zrm_pin: the Fig. 5 motions replayed open loop in "
                "the MuJoCo export, and the mass matrix, gravity and momentum compared")
    _point(p, "start", required=False, default=" (default the paper's A)")
    _point(p, "goal", required=False, default=" (default the paper's B)")
    p.add_argument("--b", type=_finite, help="pose constant of the plane [rad] (default: the paper's on the built-in "
                   "designs, otherwise chosen)")
    from ..simulation import MIN_CONTROL_STEPS

    p.add_argument("--duration", type=_finite, default=1.5, help="quintic travel time [s] (default 1.5; at least "
                   f"{MIN_CONTROL_STEPS} control periods, {MIN_CONTROL_STEPS * CONTROL_PERIOD:g} s)")
    p.add_argument("--configurations", type=_Count(1, 100_000, "random configurations"), default=20, metavar="N",
                   help="random configurations the models are compared at, 1 to 100000 (default 20)")
    p.add_argument("--seed", type=_Count(0, 2**32 - 1, "the largest seed"), default=0, metavar="S",
                   help="seed of the random configurations (default 0)")
    _add_limits(p)
    _add_design(p, gravity=True)


def add_robustness_command(command: Command) -> None:
    """``zrm robustness``: its subcommand, handler and options."""
    p = command("robustness", _cmd_robustness, "run a motion planned and controlled on the nominal arm on many "
                "perturbed arms: the peak base moment's distribution with its intervals, the sensitivities; with "
                "--budget, the tolerances that keep its p95 within a budget")
    from ..reaction import DEFAULT_TOLERANCE
    from ..robustness import DEFAULT_TOLERANCES, MAX_RUNS, MAX_SEED, MAX_WORKERS, local_cores
    from ..robustness_stats import DEFAULT_PRECISION

    tol = DEFAULT_TOLERANCES
    for name, what, default in (
            ("lc", "of each CM distance [m]", f"{tol.lc:g} m, a CM known to {1e3 * tol.lc:g} mm from CAD"),
            ("m", "of each mass [-], a fraction (0.01 = 1 %%)", f"{tol.m:g}, weighed to {100 * tol.m:g} %%"),
            ("I", "of each moment of inertia [-], a fraction (0.01 = 1 %%)", f"{tol.I:g}, computed to "
             f"{100 * tol.I:g} %%"),
            ("l", "of each length [m] (the lengths a parallelogram shares move together)",
             f"{tol.l:g} m, bored to {1e3 * tol.l:g} mm")):
        p.add_argument(f"--sigma-{name}", dest=f"sigma_{name}", type=_finite, default=getattr(tol, name), metavar="S",
                       help=f"standard deviation of the normal errors {what} (default {default}; 0 leaves these "
                       "errors out; all four 0 is refused); with --budget, the ratios kept and the groups allocated")
    p.add_argument("--n", type=_Count(1, MAX_RUNS, "about 0.05 s of simulation each"), default=200, metavar="N",
                   help=f"perturbed arms, 1 to {MAX_RUNS} (default 200; with --budget, of each of its three Monte "
                   "Carlo runs)")
    p.add_argument("--seed", type=_Count(0, MAX_SEED, "the largest seed"), default=0, metavar="S",
                   help=f"seed of the errors, 0 to {MAX_SEED} (default 0); the same seed gives the same result")
    p.add_argument("--budget", type=_finite, default=None, metavar="NM",
                   help="allocate tolerances: the largest that keep the predicted p95 peak base moment within NM [N m] "
                   "(> 0), the given sigmas scaled together and, apart, equal variance shares per group, each checked "
                   "by a Monte Carlo (its p95 and 95 %% interval against the budget); without it, the share of arms "
                   f"within the reactionless tolerance, {DEFAULT_TOLERANCE:g} N m, is reported")
    p.add_argument("--precision", type=_finite, default=DEFAULT_PRECISION, metavar="P",
                   help="the relative half-width [-] of the p95's 95 %% interval to size the arms for: the output says "
                   f"how many arms it needs (not with --budget; default {DEFAULT_PRECISION:g}, i.e. "
                   f"{100 * DEFAULT_PRECISION:g} %%)")
    p.add_argument("--workers", type=_Count(1, MAX_WORKERS, "processes"), default=None, metavar="W",
                   help=f"processes running the arms, 1 to {MAX_WORKERS} (default: the local cores, {local_cores()}); "
                   "the result does not depend on it")
    _add_scheduler(p, "the arms")
    _add_motion(p)
    _add_limits(p)
    _add_design(p, gravity=True)
    _output(p, "--png", "write the histogram of the peak base moment and the sensitivity chart there (with --budget: "
            "of the check of the scaled sigmas)")
