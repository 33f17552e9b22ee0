"""Folders built whole: a folder (the report, a sweep's results) built beside its target and swapped in whole.

:func:`atomic_folder` builds in a hidden temporary folder beside the target and renames it into place when the
build is complete; an older build there stays intact until then. The swap holds interruptions until it is
done or undone (:mod:`zrm_pin.files.interrupts`).
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import stat
import tempfile
from collections.abc import Collection, Iterator
from pathlib import Path

from ..errors import InputFileError
from ._common import _as_text, _check_folder, _remove_stale, _shown, _temp_prefix, _umask, os_reason
from .interrupts import check_interrupt, uninterrupted


def _folder_target(path: str | os.PathLike[str], replaceable: Collection[str], what: str) -> Path:
    """Return the real folder a build is swapped into, after checking it may be (see :func:`atomic_folder`)."""
    text = _as_text(path, what)
    real = Path(os.path.realpath(text))
    if real.parent == real:
        raise InputFileError(text, f"{_shown(text)} is the root folder; give a folder for the {what}")
    _check_folder(real.parent, text, real.name)
    try:
        st = os.stat(real)
    except FileNotFoundError:
        return real
    except OSError as exc:
        raise InputFileError(text, f"cannot use {_shown(text)}: {os_reason(exc)}") from None
    if not stat.S_ISDIR(st.st_mode):
        raise InputFileError(text, f"{_shown(text)} exists and is not a folder; give a folder for the {what}")
    cwd = Path.cwd().resolve()
    if cwd == real or real in cwd.parents:
        raise InputFileError(text, f"{_shown(text)} holds the current folder, which a new {what} would replace; run "
                                   "zrm from elsewhere or give another folder")
    _check_replaceable(real, replaceable, text, what)
    return real


def _check_replaceable(folder: Path, replaceable: Collection[str], given: str, what: str) -> None:
    """Refuse a folder that holds anything but files named in ``replaceable`` (an older build)."""
    with os.scandir(folder) as entries:
        foreign = sorted(e.name for e in entries if e.name not in replaceable or not e.is_file(follow_symlinks=False))
    if foreign:
        more = f" and {len(foreign) - 1} more" if len(foreign) > 1 else ""
        raise InputFileError(given, f"{_shown(given)} holds {foreign[0]!r}{more}, which is not part of a {what}; "
                                    f"move it away or give a new or empty folder")


def _swap_in(build: Path, target: Path, replaceable: Collection[str], given: str, what: str) -> None:
    """Rename ``build`` to ``target``; an older build there is moved aside first and removed after."""
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except FileNotFoundError:
        mode = 0o777 & ~_umask()
    os.chmod(build, mode)
    prefix = _temp_prefix(target.name, target.parent)
    asides: list[Path] = []
    moved: Path | None = None
    try:
        for _ in range(8):  # other runs may swap their build in at the same time
            try:
                os.rename(build, target)  # onto a new name or an empty folder
                break
            except OSError as exc:
                if exc.errno not in (errno.EEXIST, errno.ENOTEMPTY):
                    raise
            try:
                _check_replaceable(target, replaceable, given, what)
            except FileNotFoundError:
                continue
            aside = Path(tempfile.mkdtemp(dir=target.parent, prefix=prefix, suffix=".old"))
            asides.append(aside)
            try:
                os.rename(target, aside)
                moved = aside
            except FileNotFoundError:
                continue
        else:
            raise InputFileError(given, f"{_shown(given)} kept changing while the {what} was swapped in (other runs "
                                        "writing it?); run again")
    except OSError as exc:
        if moved is not None and not target.exists():
            with contextlib.suppress(OSError):
                os.rename(moved, target)  # put the old one back
                asides.remove(moved)
        if isinstance(exc, InputFileError):
            raise
        raise InputFileError(given, f"cannot put the {what} in place at {_shown(given)}: {os_reason(exc)}") from None
    finally:
        for aside in asides:
            shutil.rmtree(aside, ignore_errors=True)


@contextlib.contextmanager
def atomic_folder(path: str | os.PathLike[str], replaceable: Collection[str], what: str = "report") -> Iterator[Path]:
    """Build a folder in a temporary folder beside ``path``, then swap it in whole.

    ``path`` may be a new name, an empty folder, or a folder that holds only files named in
    ``replaceable`` (an older build): that one stays intact until the new build is complete, then is
    replaced. Anything else is refused before the build starts. The temporary folder is hidden,
    named ``.<name>.<pid>.<host>.<random>.part``; on an error or a signal it is removed, and it is
    not swapped in once a signal has arrived (:func:`check_interrupt`). A killed process leaves it;
    the next build beside the same target removes it (see :func:`_remove_stale`). Two builds into
    the same folder at once both succeed, and the folder is one of them, whole.

    Args:
        path: The folder to build.
        replaceable: The file names a build writes.
        what: What the folder is, for messages.

    Yields:
        The temporary folder to write the files into.

    Raises:
        InputFileError: ``path`` may not be replaced, its parent is missing or not writable, or the
            swap failed.
    """
    check_interrupt()
    target = _folder_target(path, replaceable, what)
    given = _as_text(path, what)
    with uninterrupted():
        _remove_stale(target)
        try:
            build = Path(tempfile.mkdtemp(dir=target.parent, prefix=_temp_prefix(target.name, target.parent),
                                          suffix=".part"))
        except OSError as exc:
            raise InputFileError(given, f"cannot write in {_shown(target.parent)}: {os_reason(exc)}") from None
    try:
        yield build
        with uninterrupted():
            check_interrupt()
            _swap_in(build, target, replaceable, given, what)
    except BaseException:
        with uninterrupted():
            shutil.rmtree(build, ignore_errors=True)
        raise
