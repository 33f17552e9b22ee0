"""The ``zrm`` command line.

Every subcommand prints a human-readable summary, or one JSON object with
``--json``. Errors a user can cause print one line ``zrm: error: ...`` on
stderr and exit with status 2, without a traceback; output files are written
through a temporary file and a rename, so none is left half-written.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .errors import ZrmError
from .files import write_atomic
from .parameters import TABLE_I, Params, load_params


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"zrm: error: {message} (see `{self.prog} --help`)\n")


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite; give a finite number")
    return v


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    return x


def _emit(args: argparse.Namespace, obj: dict[str, Any], text: str) -> None:
    print(json.dumps(_jsonable(obj), indent=2) if getattr(args, "json", False) else text)


def _params(args: argparse.Namespace) -> Params:
    return load_params(args.params) if getattr(args, "params", None) else TABLE_I


# -- design -----------------------------------------------------------------
def _cmd_design(args: argparse.Namespace) -> None:
    from .report import design_summary, format_design

    summary = design_summary(_params(args), n=args.configurations)
    _emit(args, summary, format_design(summary))


def _cmd_urdf(args: argparse.Namespace) -> None:
    from .urdf import urdf_string

    write_atomic(args.out, urdf_string(_params(args)))
    print(f"wrote {args.out}")


_COMMANDS: dict[str, tuple[str, Callable[[argparse.Namespace], None]]] = {
    "design": ("the balancing design (Eq. 10, Table I) and its check with Pinocchio", _cmd_design),
    "urdf": ("write the URDF of a parameter set", _cmd_urdf),
}


def build_parser() -> argparse.ArgumentParser:
    """Return the ``zrm`` argument parser."""
    parser = _Parser(prog="zrm", description="The zero-reaction manipulator (Papadopoulos and Abu-Abed).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, (help_text, _) in _COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_func=_COMMANDS[name][1])
        if name in ("design", "urdf"):
            p.add_argument("--params", metavar="FILE", help="TOML parameter file (default: Table I)")
        if name == "design":
            p.add_argument("--configurations", type=int, default=1000, metavar="N",
                           help="random configurations for the Pinocchio check (default 1000)")
            p.add_argument("--json", action="store_true", help="print one JSON object")
        if name == "urdf":
            p.add_argument("--out", required=True, metavar="PATH", help="where to write the URDF")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    args = build_parser().parse_args(argv)
    try:
        args._func(args)
    except ZrmError as exc:
        print(f"zrm: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("zrm: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into a command that stopped reading
        sys.stderr.close()
        return 0
    return 0
