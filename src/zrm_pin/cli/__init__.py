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

This package imports only the standard library until :func:`main` has installed its signal
handlers; the command's modules (numpy, Pinocchio, ...) are imported after.

Layout: :mod:`~zrm_pin.cli.entry` holds :func:`main`, the signal handling and :func:`build_parser`, which asks
each command module to add its subcommand; each command module owns its options, its handler and what it
prints: :mod:`~zrm_pin.cli.design` (design, urdf, export), :mod:`~zrm_pin.cli.plan` (reach, workspace, plan),
:mod:`~zrm_pin.cli.simulate` (simulate, view), :mod:`~zrm_pin.cli.studies` (crosscheck, robustness, sweep),
:mod:`~zrm_pin.cli.reproduce` (reproduce, bench); :mod:`~zrm_pin.cli._common` holds what they share (printing,
argument types, the options of the arm and of a motion).
"""

from .design import EXPORT_FORMATS
from .entry import SIGNALS, Interrupted, build_parser, main
from .plan import MAX_POINTS

__all__ = ["EXPORT_FORMATS", "MAX_POINTS", "SIGNALS", "Interrupted", "build_parser", "main"]
