"""Tests of zrm_pin.show.viewer: the live viewer (its server, Ctrl-C, the page it writes) and the one-line
errors of every name it gives, with a real-browser picture of the live page.

The browser test runs headless Chromium (Debian packages ``chromium`` and ``chromium-driver``) on the live
server and looks at the pixels. Nothing here needs the network.
"""

from __future__ import annotations

import io
import os
import re
import signal
import subprocess
import sys
import time
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np
import pytest

from zrm_pin.errors import ViewerError
from zrm_pin.show import viewer

from .support import (
    alive,
    assert_mechanism_drawn,
    children,
    header_text,
    listener_pid,
    recording_visualizer,
    screenshot,
)

# -- process and socket inspection through /proc -------------------------------

_SHOW = """
import numpy as np
from zrm_pin.show import viewer
from zrm_pin.model.robot import load_robot
t = np.linspace(0, 1.5, 16)
qs = np.array([1.75, 2.95, 3.90]) + np.outer(t / 1.5, [-0.20, 0.35, 0.30])
viewer.show(load_robot(), t, qs, 0.01 * np.sin(t))
print("returned", flush=True)
"""


def _sigint_as_in_a_terminal() -> None:
    """Give the child the default SIGINT, as a terminal's Ctrl-C finds it (a shell's background job, such as a CI
    runner's, starts with SIGINT ignored, and a child inherits that)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start_show() -> tuple[subprocess.Popen, int, int]:
    proc = subprocess.Popen([sys.executable, "-c", _SHOW], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True, preexec_fn=_sigint_as_in_a_terminal)
    line = ""
    deadline = time.monotonic() + 30
    while "http://127.0.0.1:" not in line:
        line = proc.stdout.readline()
        if not line and proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            raise AssertionError(f"show() printed no URL: {proc.stderr.read()}")
    port = int(line.split("http://127.0.0.1:", 1)[1].split("/", 1)[0])
    server = listener_pid(port)
    assert server is not None and server != proc.pid
    return proc, port, server


def _wait_gone(pid: int, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not alive(pid):
            return True
        time.sleep(0.05)
    return False


def test_show_stops_cleanly_on_ctrl_c():
    """show(block=True) returns on Ctrl-C (SIGINT) and its server process is gone."""
    proc, _, server = _start_show()
    try:
        os.kill(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=20)
        assert proc.returncode == 0 and "returned" in out
        assert _wait_gone(server)
    finally:
        if proc.poll() is None:
            proc.kill()


def test_server_exits_when_its_owner_is_killed():
    """If the owning process is killed outright (SIGKILL), the server notices and exits by itself."""
    proc, _, server = _start_show()
    try:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        assert _wait_gone(server)
    finally:
        if alive(server):
            os.kill(server, signal.SIGKILL)


def test_show_without_blocking_returns_the_running_server(robot, motion, tmp_path):
    """show(block=False) prints the loopback URL and that it serves until closed (no Ctrl-C: nothing waits for one),
    writes the page if asked, and hands back a server to close; announce=False prints nothing."""
    out = io.StringIO()
    with redirect_stdout(out):
        server = viewer.show(robot, *motion, html=tmp_path / "live.html", block=False, title="demo move")
    try:
        assert isinstance(server, viewer.LoopbackServer) and server.running
        assert f"demo move: open {server.web_url} (only from this machine)" in out.getvalue()
        assert "until the server returned is closed" in out.getvalue() and "Ctrl-C" not in out.getvalue()
        assert server.web_url.startswith("http://127.0.0.1:")
        assert (tmp_path / "live.html").stat().st_size > 0.5e6
        assert header_text((tmp_path / "live.html").read_text(encoding="utf-8")).startswith("demo move")
    finally:
        server.close()
    assert not children()
    quiet = io.StringIO()
    with redirect_stdout(quiet):
        viewer.show(robot, *motion, block=False, announce=False).close()
    assert quiet.getvalue() == ""
    assert not children()


def test_bad_inputs_are_viewer_errors(robot, motion):
    """Inconsistent or non-finite inputs raise a one-line ViewerError before any server starts."""
    t, qs, m = motion
    before = children()
    for args in [(t[:-1], qs, m), (t, qs[:, :2], m), (t[::-1], qs, m), (t, qs * np.nan, m)]:
        with pytest.raises(ViewerError) as info:
            viewer.export_html("unused.html", robot, *args)
        assert "\n" not in str(info.value)
    for call in [lambda: viewer.export_html("unused.html", "robot", t, qs, m),
                 lambda: viewer.notebook_html(robot, t, qs, m, height=10),
                 lambda: viewer.show(None, t, qs, m, block=False),
                 lambda: viewer.show(robot, t, qs, m, port=70000, block=False)]:
        with pytest.raises(ViewerError) as info:
            call()
        assert "\n" not in str(info.value)
    assert children() <= before
    assert not Path("unused.html").exists()


def _one_plain_line(message: str) -> bool:
    """Whether an error message is one line with no Python repr of None, numpy scalars or arrays."""
    return "\n" not in message and not any(r in message for r in ("None", "np.", "array(", "dtype", "port="))


def test_hostile_sizes_and_types_are_one_line_errors_stating_the_bound(robot, motion):
    """Overflowing times, too many frames, complex or boolean samples: a ViewerError stating the bound, no repr."""
    t, qs, m = motion
    vis, window = recording_visualizer()
    cases = [((np.array([-1e308, 1e308]), qs[:2], m[:2]),
              re.escape(f"times holds a value beyond {viewer.MAX_TIME:g} s")),
             ((np.array([0.0, 1e8]), qs[:2], m[:2]), rf"give at most {viewer.MAX_FRAMES} frames"),
             ((t, qs, m + 1e-3j), r"base_moment must be real numbers in N m"),
             ((t, qs + 0j, m), r"qs must be real numbers in rad"),
             ((t > 0.5, qs, m), r"times must be real numbers in s"),
             ((t, qs, np.full_like(m, 1e300)), r"base_moment holds a value beyond 1e\+09 N m")]
    for args, needle in cases:
        with pytest.raises(ViewerError, match=needle) as info:
            viewer.animation(vis, robot, *args)
        assert _one_plain_line(str(info.value)), str(info.value)
    assert window.commands == []
    for call in [lambda: viewer.notebook_html(robot, t, qs, m, height=None),
                 lambda: viewer.shared_moment_scale([[1e300]]), lambda: viewer.shared_moment_scale([[1j]]),
                 lambda: viewer.export_comparison_html("unused.html", robot, {"a": motion, "b\nc": (1, 2)}),
                 lambda: viewer.animation(vis, robot, *motion, fps=None)]:
        with pytest.raises(ViewerError) as info:
            call()
        assert _one_plain_line(str(info.value)), str(info.value)
    assert not children() and not Path("unused.html").exists()


# -- real browser -------------------------------------------------------------


def test_live_server_page_draws_the_mechanism(robot, motion, tmp_path):
    """The live page served on 127.0.0.1 shows all three link sets after the animation has played."""
    with viewer.LoopbackServer() as server:
        vis = server.visualizer()
        viewer.animation(vis, robot, *motion)
        img = screenshot(server.web_url, tmp_path / "live.png", budget_ms=3000)
    assert_mechanism_drawn(img, "live page")
