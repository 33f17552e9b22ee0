"""``zrm reproduce`` and ``zrm bench``: the paper reproduced into a report folder, and the benchmarks measured
side by side."""

from __future__ import annotations

import argparse

from ._common import Command, _emit, _output, _print


def _cmd_reproduce(args: argparse.Namespace) -> None:
    from ..report import format_summary, reproduce

    summary = reproduce(args.out, progress=args.progress)
    _print(format_summary(summary))
    _print(f"report written to {args.out}/report.md")


def _cmd_bench(args: argparse.Namespace) -> None:
    from ..bench import format_table, run_benchmarks

    results = run_benchmarks(quick=args.quick)
    _emit(args, results, format_table(results))


def add_reproduce_command(command: Command) -> None:
    """``zrm reproduce``: its subcommand, handler and options."""
    p = command("reproduce", _cmd_reproduce, "reproduce the paper into a report folder (the main job)",
                json_flag=False)
    _output(p, "--out", "report folder (default zrm-report); built beside it and swapped in whole, replacing an "
            "older report there", metavar="DIR", default="zrm-report")
    bar = p.add_mutually_exclusive_group()
    bar.add_argument("--progress", action="store_const", const=True, default="auto",
                     help="draw the progress bar even when stderr is not a terminal (default: only on a terminal)")
    bar.add_argument("--no-progress", dest="progress", action="store_const", const=False, help="no progress bar")


def add_bench_command(command: Command) -> None:
    """``zrm bench``: its subcommand, handler and options."""
    p = command("bench", _cmd_bench, "benchmarks, measured side by side in one run")
    from ..bench import quick_text

    p.add_argument("--quick", action="store_true", help=quick_text())
