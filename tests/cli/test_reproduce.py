"""Tests of zrm_pin.cli.reproduce: zrm reproduce's progress bar and errors."""

from __future__ import annotations

import os
import subprocess
import sys

from ._shared import assert_one_error_line, call


def _reproduce_failing_early(argv: list[str], monkeypatch, capsys) -> tuple[int, str]:
    import zrm_pin.report.design as report
    from zrm_pin.errors import PlanningError

    def fails(*args, **kwargs):
        raise PlanningError("the design check failed (a test's stand-in for any error)")
    monkeypatch.setattr(report, "design_summary", fails)
    rc, _, err = call(argv, capsys)
    return rc, err


def test_no_progress_bar_off_a_terminal(tmp_path, monkeypatch, capsys):
    """`zrm reproduce` with stderr not a terminal draws no bar: an error is the only line, and no folder is left."""
    rc, err = _reproduce_failing_early(["reproduce", "--out", str(tmp_path / "r")], monkeypatch, capsys)
    assert_one_error_line(rc, err)
    assert list(tmp_path.iterdir()) == []


def test_a_forced_progress_bar_keeps_the_error_on_its_own_line(tmp_path, monkeypatch, capsys):
    """With --progress off a terminal the bar is drawn, and the error still starts a line of its own."""
    rc, err = _reproduce_failing_early(["reproduce", "--progress", "--out", str(tmp_path / "r")], monkeypatch, capsys)
    assert rc == 2 and "zrm reproduce" in err
    last = err.rstrip("\n").split("\n")[-1]
    assert last.startswith("zrm: error: the design check failed") and "\r" not in last, repr(err)
    assert list(tmp_path.iterdir()) == []


_FAILING_REPRODUCE = r"""
import sys
import zrm_pin.report.design as report
from zrm_pin.errors import PlanningError

def fails(*args, **kwargs):
    raise PlanningError("the design check failed (a test's stand-in for any error)")

report.design_summary = fails
from zrm_pin.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_on_a_terminal_the_bar_is_drawn_and_cleared_before_the_error(tmp_path):
    """On a terminal the bar is drawn; an error then starts at the beginning of a line, with no bar text on it."""
    import fcntl
    import pty
    import re
    import struct
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))  # a terminal of 80 columns
    proc = subprocess.Popen([sys.executable, "-c", _FAILING_REPRODUCE, "reproduce", "--out", str(tmp_path / "r")],
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    proc.communicate(timeout=120)
    text = b"".join(chunks).decode(errors="replace")
    assert proc.returncode == 2 and "zrm reproduce" in text, text
    error = re.search(r"(?:^|[\r\n])(zrm: error: [^\r\n]*)", text)
    assert error and error.group(1).startswith("zrm: error: the design check failed"), repr(text)
    assert list(tmp_path.iterdir()) == []
