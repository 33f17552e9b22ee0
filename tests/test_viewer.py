"""Tests of the meshcat viewer: loopback-only server, clean shutdown, real-browser pictures.

The browser tests run headless Chromium (Debian packages ``chromium`` and
``chromium-driver``) on the exported static page and on the live server, and
look at the pixels. Nothing here needs the network.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from zrm_pin import viewer
from zrm_pin.errors import InputFileError, ViewerError
from zrm_pin.model.robot import load_robot
from zrm_pin.model.urdf import SET_COLOURS

from .test_server import _alive, _children, _listener_pid

CHROMIUM = "/usr/bin/chromium"
Q_A = np.array([1.75, 2.95, 3.90])
Q_B = np.array([1.55, 3.30, 4.20])
DURATION = 1.5


@pytest.fixture(scope="module")
def robot():
    return load_robot()


@pytest.fixture(scope="module")
def motion():
    """A 1.5 s straight move in joint space from q_A to q_B and a smooth base moment."""
    t = np.linspace(0.0, DURATION, 61)
    s = t / DURATION
    qs = Q_A + np.outer(s, Q_B - Q_A)
    moment = 0.02 * np.sin(2 * np.pi * s)
    return t, qs, moment


# -- process and socket inspection through /proc -------------------------------



_SHOW = """
import numpy as np
from zrm_pin import viewer
from zrm_pin.model.robot import load_robot
t = np.linspace(0, 1.5, 16)
qs = np.array([1.75, 2.95, 3.90]) + np.outer(t / 1.5, [-0.20, 0.35, 0.30])
viewer.show(load_robot(), t, qs, 0.01 * np.sin(t))
print("returned", flush=True)
"""


def _start_show() -> tuple[subprocess.Popen, int, int]:
    proc = subprocess.Popen([sys.executable, "-c", _SHOW], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    line = ""
    deadline = time.monotonic() + 30
    while "http://127.0.0.1:" not in line:
        line = proc.stdout.readline()
        if not line and proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            raise AssertionError(f"show() printed no URL: {proc.stderr.read()}")
    port = int(line.split("http://127.0.0.1:", 1)[1].split("/", 1)[0])
    server = _listener_pid(port)
    assert server is not None and server != proc.pid
    return proc, port, server


def _wait_gone(pid: int, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not _alive(pid):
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
        if _alive(server):
            os.kill(server, signal.SIGKILL)


# -- export -------------------------------------------------------------------


def test_export_html_is_self_contained_and_atomic(robot, motion, tmp_path):
    """The exported page is one ~1 MB file loading nothing from outside, written without leftovers."""
    out = viewer.export_html(tmp_path / "motion.html", robot, *motion)
    text = out.read_text(encoding="utf-8")
    assert 0.5e6 < len(text) < 3e6
    assert "src=\"http" not in text and "src='http" not in text and "<link" not in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["motion.html"]
    with pytest.raises(InputFileError, match="does not exist; create it"):
        viewer.export_html(tmp_path / "missing" / "motion.html", robot, *motion)
    assert not _children()


def test_notebook_html_is_an_iframe_srcdoc(robot, motion):
    """notebook_html gives an iframe whose srcdoc is the escaped static page, with no server left."""
    html = viewer.notebook_html(robot, *motion, height=300)
    assert html.startswith('<div style="height: 300px') and '<iframe srcdoc="' in html
    assert "<script>" not in html and "&lt;script&gt;" in html
    assert not _children()


def test_bad_inputs_are_viewer_errors(robot, motion):
    """Inconsistent or non-finite inputs raise a one-line ViewerError before any server starts."""
    t, qs, m = motion
    for args in [(t[:-1], qs, m), (t, qs[:, :2], m), (t[::-1], qs, m), (t, qs * np.nan, m)]:
        with pytest.raises(ViewerError) as info:
            viewer.export_html("unused.html", robot, *args)
        assert "\n" not in str(info.value)
    assert not Path("unused.html").exists()


# -- real browser -------------------------------------------------------------


def _chromium() -> str:
    if not (os.path.exists(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        pytest.fail(f"{CHROMIUM} is missing; install it with: apt-get install chromium chromium-driver")
    return CHROMIUM


def _screenshot(url: str, out: Path, budget_ms: int = 1000) -> np.ndarray:
    """Render ``url`` in headless Chromium (800 x 600) and return the RGB pixels."""
    profile = tempfile.mkdtemp(prefix="chromium-", dir=out.parent)
    args = [_chromium(), "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--no-first-run", f"--user-data-dir={profile}", "--window-size=800,600",
            f"--virtual-time-budget={budget_ms}", f"--screenshot={out}", url]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        pytest.fail(f"chromium took over 60 s on {url}")
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    assert proc.returncode == 0 and out.exists(), err.decode(errors="replace")[-2000:]
    from PIL import Image

    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def _assert_mechanism_drawn(img: np.ndarray, what: str) -> None:
    assert img.shape == (600, 800, 3)
    drawn = (np.abs(img - 255).max(axis=2) > 40).mean()
    assert 0.02 < drawn < 0.5, f"{what}: {drawn:.1%} of the picture is drawn (blank or flooded)"
    for group, rgba in SET_COLOURS.items():
        near = (np.abs(img - np.array(rgba[:3]) * 255).max(axis=2) < 40).sum()
        assert near > 800, f"{what}: only {near} pixels of link set {group}'s colour"


def _changed(a: np.ndarray, b: np.ndarray) -> float:
    return float((np.abs(a - b).max(axis=2) > 40).mean())


def test_static_page_draws_and_animates(robot, motion, tmp_path):
    """The static page shows all three link sets, and the picture at the end time differs from the start."""
    page = viewer.export_html(tmp_path / "motion.html", robot, *motion)
    url = page.resolve().as_uri()
    start = _screenshot(url + "#t=0", tmp_path / "start.png")
    end = _screenshot(url + f"#t={DURATION}", tmp_path / "end.png")
    _assert_mechanism_drawn(start, "static page at t = 0")
    _assert_mechanism_drawn(end, f"static page at t = {DURATION}")
    assert _changed(start, end) > 0.01, "the arm did not move between t = 0 and the end"
    played = _screenshot(url, tmp_path / "played.png", budget_ms=5000)  # auto-play, no #t
    assert _changed(start, played) > 0.01, "the page did not play the animation"


def test_notebook_html_renders_inline(robot, motion, tmp_path):
    """The notebook HTML, put in a page of its own as Jupyter would, draws the mechanism with no server."""
    page = tmp_path / "notebook.html"
    page.write_text("<html><body>" + viewer.notebook_html(robot, *motion, height=560) + "</body></html>")
    assert not _children()
    img = _screenshot(page.resolve().as_uri(), tmp_path / "notebook.png", budget_ms=3000)
    _assert_mechanism_drawn(img, "notebook iframe")


def test_live_server_page_draws_the_mechanism(robot, motion, tmp_path):
    """The live page served on 127.0.0.1 shows all three link sets after the animation has played."""
    with viewer.LoopbackServer() as server:
        vis = server.visualizer()
        viewer.animation(vis, robot, *motion)
        img = _screenshot(server.web_url, tmp_path / "live.png", budget_ms=3000)
    _assert_mechanism_drawn(img, "live page")
