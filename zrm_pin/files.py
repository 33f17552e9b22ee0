"""Files in and out: bounded reads of untrusted input, atomic writes of output.

Every output of zrm_pin is written to a temporary file in the target folder
and renamed into place, so a failure never leaves a half-written file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import InputFileError


def read_bounded(path: str | os.PathLike[str], limit: int) -> bytes:
    """Read a regular file of at most ``limit`` bytes.

    Raises:
        InputFileError: Missing, a directory, unreadable, empty or too large.
    """
    p = Path(path)
    if p.is_dir():
        raise InputFileError(str(p), f"{p} is a directory; give a file path")
    try:
        with open(p, "rb") as fh:
            data = fh.read(limit + 1)
    except FileNotFoundError:
        raise InputFileError(str(p), f"{p} does not exist; check the path") from None
    except OSError as exc:
        raise InputFileError(str(p), f"cannot read {p}: {exc.strerror}; check its permissions") from None
    if len(data) > limit:
        raise InputFileError(str(p), f"{p} is larger than {limit} bytes; this is not a zrm_pin file")
    if not data.strip():
        raise InputFileError(str(p), f"{p} is empty; give a non-empty file")
    return data


def check_writable(path: str | os.PathLike[str]) -> Path:
    """Return ``path`` if a file can be written there: its folder exists and it is not a folder.

    Raises:
        InputFileError: The folder is missing, or the path is a folder.
    """
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise InputFileError(str(p), f"folder {folder} of {p} does not exist; create it or choose another path")
    if p.is_dir():
        raise InputFileError(str(p), f"{p} is a directory; give a file path")
    return p


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> Path:
    """Write a file through a temporary file and a rename (no partial output).

    Raises:
        InputFileError: The folder is missing or not writable, or the path is a folder.
    """
    p = check_writable(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    try:
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except OSError as exc:
        raise InputFileError(str(p), f"cannot write in {p.parent}: {exc.strerror}; choose another path") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
        os.chmod(tmp, 0o644)
        os.replace(tmp, p)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise InputFileError(str(p), f"cannot write {p}: {exc.strerror}; choose another path") from None
        raise
    return p
