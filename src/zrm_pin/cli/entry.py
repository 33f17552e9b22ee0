"""The entry of ``zrm``: :func:`main`, the signal handling, and the parser the command modules add themselves to.

:func:`main` installs the handlers of SIGINT, SIGTERM and SIGHUP before anything else runs, parses the arguments
(:func:`build_parser`) and runs the command: an error a user can cause is one line ``zrm: error: ...`` and status 2,
a signal one line ``zrm: interrupted (SIGTERM)`` and status 128 + its number, the warnings one line each.

This module imports only the standard library (and the stdlib-only zrm_pin.errors, zrm_pin.files and the command
modules, whose handlers import the rest when they run).
"""

from __future__ import annotations

import argparse
import contextlib
import re
import signal
import sys
from collections.abc import Callable, Sequence
from typing import Any

from ..errors import ZrmError
from ..files import clear_interrupt, interrupt
from . import design, plan, reaction, reproduce, simulate, studies
from ._common import _say, _silence_stdout

#: The signals that end a command with one line and status 128 + their number.
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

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


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit status 2, and that reads -1e-3 as a number."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # type: ignore[override]
        _say(f"zrm: error: {message} (see `{self.prog} --help`)")
        self.exit(2)


#: The subcommands, in the order ``zrm --help`` lists them; each adds its parser, options and handler.
_COMMANDS = (design.add_design_command, design.add_urdf_command, design.add_export_command,
             studies.add_crosscheck_command, plan.add_reach_command, plan.add_workspace_command,
             plan.add_plan_command, simulate.add_simulate_command, reproduce.add_reproduce_command,
             simulate.add_view_command, reproduce.add_bench_command, studies.add_robustness_command,
             studies.add_sweep_command, reaction.add_reaction_command)


def build_parser() -> argparse.ArgumentParser:
    """Return the ``zrm`` argument parser."""
    from .. import __version__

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

    for add in _COMMANDS:
        add(command)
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
