"""Files in and out: bounded reads of untrusted input, atomic writes of output, JSON and CSV.

What may be written (:func:`check_writable`, the one decision):

* a new name in an existing folder, or an existing regular file (a symbolic link is followed to the
  file it names): written to a temporary file beside it, then renamed into place, so a failure never
  leaves a half-written file and the old content stays intact until the new one is complete;
* a character device (``/dev/null``, a terminal, ``/dev/full``): written in place, as a stream
  (a full device fails with "no space left on device");
* nothing else: folders, pipes (FIFOs), sockets and block devices are refused, and nothing but a
  regular file is ever renamed over.

A command checks all its outputs before it writes any (:func:`check_outputs`, which also refuses one
file given twice) and makes them all or nothing (:func:`output_batch`); the report is a folder built
beside its target and swapped in whole (:func:`atomic_folder`). A temporary name keeps at most the
first bytes of the target's name, so that a name the file system takes (up to 255 bytes) always has a
temporary name it takes too.

Signals: a handler (the command line installs one for SIGINT, SIGTERM and SIGHUP) calls
:func:`interrupt`; inside a write, a rename or a folder swap the interruption waits until that step is
done or undone, so a signal never leaves a temporary file or folder behind. The first interruption is
also recorded: :func:`check_interrupt` raises it again, and every write, every commit of a batch and
every folder swap calls it first, so an interruption that some code caught and ignored on the way (a
garbage-collector callback, a library's ``except``) still stops the command before it writes anything.

Temporary names carry the process id and a tag of the host (``.<name>.<pid>.<host>.<random>.part``):
a run that a SIGKILL ended leaves its temporary files and folders, and a later write beside the same
target removes those of a process of this host that no longer runs (and nothing else).

JSON (:func:`json_text`) is always valid JSON: a non-finite number (inf, -inf, nan) is written as
``null``.
"""

from __future__ import annotations

import contextlib
import errno
import io
import json
import math
import os
import re
import secrets
import shutil
import stat
import tempfile
import threading
from collections.abc import Collection, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .errors import InputFileError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

#: Longest file name [bytes] assumed when the file system does not say (Linux, macOS, Windows: 255).
NAME_MAX = 255

#: Bytes a temporary name adds to the part of the target's name it keeps:
#: "." + "." + the pid (at most 10 digits) + "." + the host tag (6) + "." + 8 random + ".part".
_TEMP_EXTRA = 33

#: Characters of the host tag in a temporary name.
_HOST_TAG = 6

#: Longest path shown whole in a message [characters]; a longer one is shown by its ends.
_SHOWN_PATH = 120


# -- signals: a write, a rename or a swap is finished (or undone) before an interruption ----------------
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


# -- messages -----------------------------------------------------------------------------------------
def _shown(path: str | os.PathLike[str]) -> str:
    """Return a path for a message: whole, or its two ends when it is very long."""
    text = os.fspath(path)
    return text if len(text) <= _SHOWN_PATH else f"{text[:50]}...{text[-60:]}"


#: The end of a message for an operating-system error: what happened and the fix.
_REASONS = {
    errno.ENOSPC: "no space left on device; free some space or choose another path",
    errno.EDQUOT: "disk quota exceeded; free some space or choose another path",
    errno.EACCES: "permission denied; choose a path you can write",
    errno.EPERM: "operation not permitted; choose a path you can write",
    errno.EROFS: "read-only file system; choose another path",
    errno.ENAMETOOLONG: "the name is too long; choose a shorter name",
    errno.ELOOP: "too many levels of symbolic links; give a path without a link loop",
    errno.EIO: "input/output error (a failing disk?); choose another path",
}


def os_reason(exc: OSError) -> str:
    """Return an operating-system error as the end of a one-line message: what happened and the fix."""
    if exc.errno in _REASONS:
        return _REASONS[exc.errno]
    text = (exc.strerror or type(exc).__name__).strip()
    return f"{text[:1].lower()}{text[1:]}; choose another path"


def _name_max(folder: Path) -> int:
    """Return the longest file name [bytes] the file system of ``folder`` takes."""
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return NAME_MAX


def _as_text(path: str | os.PathLike[str], what: str) -> str:
    """Return a path as text, refusing an empty one and one with a NUL byte."""
    try:
        text = os.fspath(path)
    except TypeError:
        raise InputFileError(str(path), f"{what} {path!s:.60} is not a path; give a file name") from None
    if not isinstance(text, str):
        text = os.fsdecode(text)
    if not text:
        raise InputFileError("", f"an empty path was given for the {what}; give a file name")
    if "\0" in text:
        raise InputFileError(text, f"the {what} path {_shown(text)!r} holds a NUL byte; give a plain file name")
    return text


def _check_folder(folder: Path, given: str, name: str) -> None:
    """Check that ``folder`` exists, is a folder one can write in, and takes the file name ``name``."""
    try:
        st = os.stat(folder)
    except FileNotFoundError:
        raise InputFileError(given, f"folder {_shown(folder)} of {_shown(given)} does not exist; create it or "
                                    "choose another path") from None
    except NotADirectoryError:
        raise InputFileError(given, f"{_shown(given)} goes through a file as if it were a folder: its folder "
                                    "does not exist; choose another path") from None
    except OSError as exc:
        raise InputFileError(given, f"cannot use the folder of {_shown(given)}: {os_reason(exc)}") from None
    if not stat.S_ISDIR(st.st_mode):
        raise InputFileError(given, f"{_shown(folder)} is not a folder, so {_shown(given)} cannot be written there; "
                                    "choose another path")
    size, limit = len(os.fsencode(name)), _name_max(folder)
    if size > limit:
        raise InputFileError(given, f"the file name of {_shown(given)} is {size} bytes long and the file system takes "
                                    f"at most {limit}; choose a shorter name")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputFileError(given, f"cannot write in folder {_shown(folder)}: permission denied; choose a folder "
                                    "you can write in")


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
def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _temp_stem(name: str, folder: Path) -> str:
    """Return ``.<the start of name>.``, short enough that a temporary name fits the file system."""
    keep = max(_name_max(folder) - _TEMP_EXTRA, 0)
    return "." + os.fsencode(name)[:keep].decode("utf-8", "ignore") + "."


def _host_tag() -> str:
    """Return the tag of this host in temporary names (the start of a hash of its name)."""
    import hashlib
    import socket

    return hashlib.sha256(socket.gethostname().encode("utf-8", "surrogateescape")).hexdigest()[:_HOST_TAG]


def _temp_prefix(name: str, folder: Path) -> str:
    """Return ``.<the start of name>.<pid>.<host tag>.``: the start of this process's temporary names."""
    return f"{_temp_stem(name, folder)}{os.getpid()}.{_host_tag()}."


#: What follows the stem in a temporary name: the pid, the host tag, 8 random characters, the kind.
_TEMP_TAIL = re.compile(rf"(\d{{1,10}})\.([0-9a-f]{{{_HOST_TAG}}})\.[a-z0-9_]{{8}}\.(part|old|tmp)")


def _gone(pid: int) -> bool:
    """Return True when no process ``pid`` runs on this host (one of another user counts as running)."""
    if pid == os.getpid() or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except OSError:
        return False
    return False


def _remove_stale(target: Path) -> None:
    """Remove the temporary files and folders that ended runs left beside ``target``.

    Only entries this module names for ``target`` (:func:`_temp_prefix`), of this host, owned by this
    user, whose process no longer runs, and of the kind the name says (a ``.part`` folder, a ``.tmp``
    file, a ``.old`` file or folder); anything else is left alone.
    """
    stem, host, uid = _temp_stem(target.name, target.parent), _host_tag(), os.geteuid()
    try:
        entries = list(os.scandir(target.parent))
    except OSError:
        return
    for entry in entries:
        match = _TEMP_TAIL.fullmatch(entry.name, len(stem)) if entry.name.startswith(stem) else None
        if match is None or match.group(2) != host or not _gone(int(match.group(1))):
            continue
        try:
            st = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        kind, folder, regular = match.group(3), stat.S_ISDIR(st.st_mode), stat.S_ISREG(st.st_mode)
        if st.st_uid != uid or not (folder if kind == "part" else regular if kind == "tmp" else folder or regular):
            continue
        with contextlib.suppress(OSError):
            if folder:
                shutil.rmtree(entry.path)
            else:
                os.unlink(entry.path)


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


# -- folders --------------------------------------------------------------------------------------------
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


# -- reading --------------------------------------------------------------------------------------------
def read_bounded(path: str | os.PathLike[str], limit: int) -> bytes:
    """Read a regular file of at most ``limit`` bytes.

    Raises:
        InputFileError: An empty path; missing, a directory or another non-regular file, unreadable,
            empty or too large.
    """
    text = _as_text(path, "input")
    p = Path(text)
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below as not a regular file
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise InputFileError(text, f"{_shown(p)} does not exist; check the path") from None
    except IsADirectoryError:
        raise InputFileError(text, f"{_shown(p)} is a directory; give a file path") from None
    except OSError as exc:
        fix = os_reason(exc) if exc.errno in _REASONS else f"{(exc.strerror or 'error').lower()}; check its permissions"
        raise InputFileError(text, f"cannot read {_shown(p)}: {fix}") from None
    try:
        mode = os.fstat(fd).st_mode
        if stat.S_ISDIR(mode):
            raise InputFileError(text, f"{_shown(p)} is a directory; give a file path")
        if not stat.S_ISREG(mode):
            raise InputFileError(text, f"{_shown(p)} is not a regular file (a pipe, socket or device); give a file "
                                       "path")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        with os.fdopen(fd, "rb") as fh:
            fd = -1
            data = fh.read(limit + 1)
    except OSError as exc:
        if isinstance(exc, InputFileError):
            raise
        raise InputFileError(text, f"cannot read {_shown(p)}: {(exc.strerror or 'error').lower()}; check the "
                                   "file") from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(data) > limit:
        raise InputFileError(text, f"{_shown(p)} is larger than {limit} bytes; this is not a zrm_pin file")
    if not data.strip():
        raise InputFileError(text, f"{_shown(p)} is empty; give a non-empty file")
    return data


# -- text formats ---------------------------------------------------------------------------------------
def _plain(x: Any) -> Any:
    import numpy as np

    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.integer, np.bool_)):
        return x.item()
    if isinstance(x, (float, np.floating)) and not isinstance(x, bool):
        v = float(x)
        return v if math.isfinite(v) else None
    return x


def json_text(obj: Any) -> str:
    """Return ``obj`` (dicts, lists, numbers, numpy arrays and scalars) as indented JSON.

    Always valid JSON: inf, -inf and nan are written as ``null`` (JSON has no such numbers).
    """
    return json.dumps(_plain(obj), indent=2, allow_nan=False)


def csv_text(header: Sequence[str], columns: Sequence[ArrayLike]) -> str:
    """Return columns (each (N,) or (N, k)) as CSV text under a header line, 12 significant digits."""
    import numpy as np

    data = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    if data.shape[1] != len(header):
        raise ValueError(f"{len(header)} names for {data.shape[1]} columns")
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", header=",".join(header), comments="", fmt="%.12g")
    return buf.getvalue()
