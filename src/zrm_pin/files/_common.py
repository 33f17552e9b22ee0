"""What the file modules share: paths and operating-system errors in messages, a path's and a folder's checks,
and the temporary names beside a target, with the leftovers of ended runs.

A temporary name keeps at most the first bytes of the target's name, so that a name the file system takes (up
to 255 bytes) always has a temporary name it takes too. Temporary names carry the process id and a tag of the
host (``.<name>.<pid>.<host>.<random>.part``): a run that a SIGKILL ended leaves its temporary files and
folders, and a later write beside the same target removes those of a process of this host that no longer runs
(and nothing else, :func:`_remove_stale`).
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import stat
from pathlib import Path

from ..errors import InputFileError

#: Longest file name [bytes] assumed when the file system does not say (Linux, macOS, Windows: 255).
NAME_MAX = 255

#: Bytes a temporary name adds to the part of the target's name it keeps:
#: "." + "." + the pid (at most 10 digits) + "." + the host tag (6) + "." + 8 random + ".part".
_TEMP_EXTRA = 33

#: Characters of the host tag in a temporary name.
_HOST_TAG = 6

#: Longest path shown whole in a message [characters]; a longer one is shown by its ends.
_SHOWN_PATH = 120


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

# -- temporary names ------------------------------------------------------------------------------------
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
