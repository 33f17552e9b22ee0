"""Signals: a write, a rename or a folder swap is finished (or undone) before an interruption.

A handler (the command line installs one for SIGINT, SIGTERM and SIGHUP) calls :func:`interrupt`; inside a
write, a rename or a folder swap the interruption waits until that step is done or undone, so a signal never
leaves a temporary file or folder behind. The first interruption is also recorded: :func:`check_interrupt`
raises it again, and every write, every commit of a batch and every folder swap calls it first, so an
interruption that some code caught and ignored on the way (a garbage-collector callback, a library's
``except``) still stops the command before it writes anything.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator


class _Hold(threading.local):
    """Per thread: how deep inside held steps it is, and the interruption waiting for their end."""

    depth = 0
    pending: BaseException | None = None


_HOLD = _Hold()


class _Arrived:
    """For the whole process: the first interruption since :func:`clear_interrupt` (None: none came)."""

    first: BaseException | None = None


def interrupt(exc: BaseException) -> None:
    """Record ``exc`` and raise it now, or, inside a write, rename or folder swap, as soon as that step is done.

    Signal handlers call this (see :func:`zrm_pin.cli.main`); the step under way then completes, or
    is undone, before ``exc`` is raised, and no temporary file or folder is left behind. The first
    ``exc`` is kept: :func:`check_interrupt` raises it again until :func:`clear_interrupt`.
    """
    if _Arrived.first is None:
        _Arrived.first = exc
    if _HOLD.depth:
        if _HOLD.pending is None:
            _HOLD.pending = exc
        return
    raise exc


def check_interrupt() -> None:
    """Raise the first interruption recorded by :func:`interrupt`, if one came.

    The one check point of interruptions: work that proceeds step by step (the batches of a Dask map, the
    sections of ``zrm reproduce``) calls it between steps, and every write and commit of an output calls it
    first, so that nothing is written once a signal has arrived, even one whose exception was caught and
    ignored where it was raised.
    """
    exc = _Arrived.first
    if exc is not None:
        raise exc.with_traceback(None)


def clear_interrupt() -> None:
    """Forget the interruption recorded by :func:`interrupt` (a new command starts)."""
    _Arrived.first = None


@contextlib.contextmanager
def uninterrupted() -> Iterator[None]:
    """Hold interruptions (see :func:`interrupt`) for the block, then raise the first that came: a step that must
    finish whole (a write, a rename, a folder swap, a local Dask cluster starting or shutting down) runs in it."""
    _HOLD.depth += 1
    try:
        yield
    finally:
        _HOLD.depth -= 1
        if _HOLD.depth == 0 and _HOLD.pending is not None:
            exc, _HOLD.pending = _HOLD.pending, None
            raise exc
