"""Files in and out: bounded reads of untrusted input, atomic writes of output, JSON and CSV.

Every output of zrm_pin is written to a temporary file in the target folder
and renamed into place, so a failure never leaves a half-written file.
"""

from __future__ import annotations

import io
import json
import os
import stat
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputFileError


def read_bounded(path: str | os.PathLike[str], limit: int) -> bytes:
    """Read a regular file of at most ``limit`` bytes.

    Raises:
        InputFileError: Missing, a directory or another non-regular file, unreadable, empty or too large.
    """
    p = Path(path)
    if p.is_dir():
        raise InputFileError(str(p), f"{p} is a directory; give a file path")
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below as not a regular file
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise InputFileError(str(p), f"{p} does not exist; check the path") from None
    except OSError as exc:
        raise InputFileError(str(p), f"cannot read {p}: {exc.strerror}; check its permissions") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise InputFileError(str(p), f"{p} is not a regular file (a pipe, socket or device); give a file path")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        with os.fdopen(fd, "rb") as fh:
            fd = -1
            data = fh.read(limit + 1)
    except OSError as exc:
        if isinstance(exc, InputFileError):
            raise
        raise InputFileError(str(p), f"cannot read {p}: {exc.strerror}; check its permissions") from None
    finally:
        if fd >= 0:
            os.close(fd)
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


def _plain(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    return x


def json_text(obj: Any) -> str:
    """Return ``obj`` (dicts, lists, numbers, numpy arrays and scalars) as indented JSON."""
    return json.dumps(_plain(obj), indent=2)


def csv_text(header: Sequence[str], columns: Sequence[ArrayLike]) -> str:
    """Return columns (each (N,) or (N, k)) as CSV text under a header line, 12 significant digits."""
    data = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    if data.shape[1] != len(header):
        raise ValueError(f"{len(header)} names for {data.shape[1]} columns")
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", header=",".join(header), comments="", fmt="%.12g")
    return buf.getvalue()
