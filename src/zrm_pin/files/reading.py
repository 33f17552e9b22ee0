"""Reading untrusted input: a regular file of bounded size, read whole, every refusal one line."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import InputFileError
from ._common import _REASONS, _as_text, _shown, os_reason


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
