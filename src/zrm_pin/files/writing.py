"""Files written whole: what may be written, a command's outputs checked together, atomic writes and batches.

What may be written (:func:`check_writable`, the one decision):

* a new name in an existing folder, or an existing regular file (a symbolic link is followed to the
  file it names): written to a temporary file beside it, then renamed into place, so a failure never
  leaves a half-written file and the old content stays intact until the new one is complete;
* a character device (``/dev/null``, a terminal, ``/dev/full``): written in place, as a stream
  (a full device fails with "no space left on device");
* nothing else: folders, pipes (FIFOs), sockets and block devices are refused, and nothing but a
  regular file is ever renamed over.

A command checks all its outputs before it writes any (:func:`check_outputs`, which also refuses one
file given twice) and makes them all or nothing (:func:`output_batch`). Every write and every commit of a
batch holds interruptions until it is done or undone (:mod:`zrm_pin.files.interrupts`).
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
import tempfile
import threading
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputFileError
from ._common import _as_text, _check_folder, _remove_stale, _shown, _temp_prefix, _umask, os_reason
from .interrupts import check_interrupt, uninterrupted

_KINDS = {stat.S_IFDIR: "a directory", stat.S_IFIFO: "a pipe (FIFO)", stat.S_IFSOCK: "a socket",
          stat.S_IFBLK: "a block device (a disk)", stat.S_IFLNK: "a symbolic link"}


def _kind(mode: int) -> str:
    return _KINDS.get(stat.S_IFMT(mode), "not a regular file")


def _target(path: str | os.PathLike[str]) -> tuple[Path, str]:
    """Return where ``path`` is written and how: ``"new"``, ``"file"`` (replaced) or ``"device"`` (in place)."""
    text = _as_text(path, "output")
    given = Path(text)
    try:
        st: os.stat_result | None = os.stat(given)
    except FileNotFoundError:
        st = None
    except NotADirectoryError:
        raise InputFileError(text, f"{_shown(text)} goes through a file as if it were a folder: its folder does not "
                                   "exist; choose another path") from None
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            _check_folder(Path(os.path.realpath(given.parent)), text, given.name)  # names the long name, if it is
            raise InputFileError(text, f"the path {_shown(text)} is {len(os.fsencode(text))} bytes long, more than "
                                       "the system takes; choose a shorter path") from None
        raise InputFileError(text, f"cannot use {_shown(text)}: {os_reason(exc)}") from None
    if st is not None and stat.S_ISCHR(st.st_mode):
        return given, "device"
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise InputFileError(text, f"{_shown(text)} is a directory; give a file path")
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise InputFileError(text, f"{_shown(text)} is {_kind(st.st_mode)}, not a regular file; zrm only replaces "
                                   "regular files (or writes to a character device such as /dev/null): give a file "
                                   "path")
    real = Path(os.path.realpath(given))
    _check_folder(real.parent, text, real.name)
    if st is not None and not os.access(real, os.W_OK):
        raise InputFileError(text, f"{_shown(text)} is read-only; make it writable or choose another path")
    return real, "new" if st is None else "file"


def check_writable(path: str | os.PathLike[str]) -> Path:
    """Return ``path`` if zrm may write there (see the module notes), before any work is done.

    Raises:
        InputFileError: An empty path; the folder is missing, not a folder or not writable; the name
            is longer than the file system takes; the path is a folder, a pipe, a socket, a block
            device or a read-only file.
    """
    _target(path)
    return Path(_as_text(path, "output"))


def check_outputs(outputs: Mapping[str, str | os.PathLike[str] | None]) -> dict[str, Path]:
    """Check every output of a command before any is written; refuse one file given twice.

    Args:
        outputs: What the user calls each output (an option name such as ``"--csv"``) -> its path;
            None (not asked for) is skipped.

    Returns:
        The outputs asked for, as paths.

    Raises:
        InputFileError: An output cannot be written (see :func:`check_writable`), or two name the
            same file (after following symbolic links, or hard links of one file; a character
            device may take several).
    """
    seen: dict[object, str] = {}
    checked: dict[str, Path] = {}
    for name, path in outputs.items():
        if path is None:
            continue
        target, kind = _target(path)
        checked[name] = Path(path)
        if kind == "device":
            continue
        keys: list[object] = [target]
        with contextlib.suppress(OSError):  # an existing file: also its device and inode (a hard link is one file)
            st = os.stat(target)
            keys.append((st.st_dev, st.st_ino))
        for key in keys:
            if key in seen:
                raise InputFileError(str(path), f"{seen[key]} and {name} name the same file {_shown(path)}"
                                                f"{' (hard links of one file)' if isinstance(key, tuple) else ''}; "
                                                "give each output its own path")
        for key in keys:
            seen[key] = name
    return checked


# -- writing --------------------------------------------------------------------------------------------
def _write_temp(target: Path, raw: bytes, given: str) -> Path:
    """Write ``raw`` to a new temporary file beside ``target`` (flushed to disk); return its path."""
    try:
        fd, name = tempfile.mkstemp(dir=target.parent, prefix=_temp_prefix(target.name, target.parent), suffix=".tmp")
    except OSError as exc:
        raise InputFileError(given, f"cannot write in {_shown(target.parent)}: {os_reason(exc)}") from None
    tmp = Path(name)
    try:
        try:
            mode = stat.S_IMODE(os.stat(target).st_mode)
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        with os.fdopen(fd, "wb") as fh:
            fd = -1
            os.fchmod(fh.fileno(), mode)
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
    except BaseException as exc:
        if fd >= 0:
            os.close(fd)
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise InputFileError(given, f"cannot write {_shown(given)}: {os_reason(exc)}") from None
        raise
    return tmp


def _replace(tmp: Path, target: Path, given: str) -> None:
    """Rename ``tmp`` over ``target``, which must still be a regular file or absent."""
    try:
        with contextlib.suppress(FileNotFoundError):
            mode = os.lstat(target).st_mode
            if not stat.S_ISREG(mode):
                raise InputFileError(given, f"{_shown(given)} became {_kind(mode)} while it was written; nothing was "
                                            "replaced: give a file path")
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, InputFileError):
            raise
        raise InputFileError(given, f"cannot write {_shown(given)}: {os_reason(exc)}") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _write_device(device: Path, raw: bytes, given: str) -> None:
    """Write ``raw`` to a character device, in place (never creating or replacing a file)."""
    try:
        fd = os.open(device, os.O_WRONLY | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise InputFileError(given, f"cannot write {_shown(given)}: {os_reason(exc)}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISCHR(mode):
            raise InputFileError(given, f"{_shown(given)} is no longer a character device; nothing was written")
        view = memoryview(raw)
        while view:
            view = view[os.write(fd, view):]
    except OSError as exc:
        if isinstance(exc, InputFileError):
            raise
        raise InputFileError(given, f"cannot write {_shown(given)}: {os_reason(exc)}") from None
    finally:
        os.close(fd)


@dataclass
class _Batch:
    """The outputs of one :func:`output_batch`: temporary files to rename, bytes for devices."""

    files: dict[Path, tuple[Path, str]] = field(default_factory=dict)  # target -> (temporary file, given path)
    devices: list[tuple[Path, bytes, str]] = field(default_factory=list)

    def discard(self) -> None:
        with uninterrupted():
            for tmp, _ in self.files.values():
                tmp.unlink(missing_ok=True)
            self.files.clear()

    def commit(self) -> None:
        """Write the devices, then rename every file into place; a failed rename undoes the ones before it."""
        done: list[tuple[Path, bool, Path | None]] = []  # target, whether it existed, a link to its old content
        with uninterrupted():
            try:
                check_interrupt()
                for device, raw, given in self.devices:
                    _write_device(device, raw, given)
                for target, (tmp, given) in list(self.files.items()):
                    check_interrupt()  # a signal during the renames: the ones done are undone
                    existed, backup = target.exists(), _link_aside(target)
                    try:
                        _replace(tmp, target, given)
                    except BaseException:
                        if backup is not None:
                            backup.unlink(missing_ok=True)
                        raise
                    del self.files[target]
                    done.append((target, existed, backup))
            except BaseException:
                for target, existed, backup in reversed(done):
                    with contextlib.suppress(OSError):
                        if backup is not None:
                            os.replace(backup, target)  # the old content back
                        elif not existed:
                            target.unlink()
                raise
            finally:
                self.discard()
                for _, _, backup in done:
                    if backup is not None:
                        backup.unlink(missing_ok=True)


def _link_aside(target: Path) -> Path | None:
    """Return a hard link to ``target``'s current content under a temporary name (None: no file, or no links)."""
    prefix = _temp_prefix(target.name, target.parent)
    for _ in range(4):
        aside = target.parent / f"{prefix}{secrets.token_hex(4)}.old"
        try:
            os.link(target, aside)
            return aside
        except FileExistsError:
            continue
        except OSError:
            return None
    return None


class _Current(threading.local):
    batch: _Batch | None = None


_CURRENT = _Current()


@contextlib.contextmanager
def output_batch() -> Iterator[None]:
    """Make the :func:`write_atomic` calls inside the block all or nothing.

    Inside the block each write makes its temporary file (a device's bytes are kept) and returns;
    when the block ends without an error, the devices are written and the files renamed into
    place, with interruptions held; on an error or a signal nothing is written, and no temporary
    file is left (a signal during the renames undoes those done). One file written twice is
    refused. A block inside another joins the outer one.
    """
    if _CURRENT.batch is not None:
        yield
        return
    batch = _CURRENT.batch = _Batch()
    try:
        yield
        _CURRENT.batch = None
        check_interrupt()
        batch.commit()
    except BaseException:
        _CURRENT.batch = None
        batch.discard()
        raise
    finally:
        _CURRENT.batch = None


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> Path:
    """Write a file whole: a regular file through a temporary file and a rename, a device in place.

    The old content of the file stays intact until the new one is complete; on any failure or
    signal no temporary file is left, and once a signal has arrived (:func:`check_interrupt`) the
    file is not written: a signal before the rename leaves the old content, one during the rename
    lets it finish. Inside :func:`output_batch` the rename waits for the batch.

    Returns:
        ``path``.

    Raises:
        InputFileError: The path may not be written (see :func:`check_writable`), or writing failed
            (no space left on device, ...).
    """
    check_interrupt()
    given = _as_text(path, "output")
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    target, kind = _target(given)
    batch = _CURRENT.batch
    if kind == "device":
        if batch is not None:
            batch.devices.append((target, raw, given))
        else:
            _write_device(target, raw, given)
        return Path(given)
    with uninterrupted():
        if batch is not None and target in batch.files:
            raise InputFileError(given, f"{_shown(given)} is written twice by one command; give each output its own "
                                        "path")
        _remove_stale(target)
        tmp = _write_temp(target, raw, given)
        if batch is not None:
            batch.files[target] = (tmp, given)
        else:
            try:
                check_interrupt()
            except BaseException:
                tmp.unlink(missing_ok=True)
                raise
            _replace(tmp, target, given)
    return Path(given)
