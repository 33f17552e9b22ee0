"""Tests of zrm_pin.show.viewer: animation, static page, notebook HTML and the live viewer, with real-browser pictures.

The browser tests run headless Chromium (Debian packages ``chromium`` and
``chromium-driver``) on the exported static page and on the live server, and
look at the pixels. Nothing here needs the network.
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
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.errors import InputFileError, ViewerError
from zrm_pin.model.urdf import SET_COLOURS
from zrm_pin.show import viewer
from zrm_pin.show.scene import ROOT, Scene

from .support import (
    Q_A,
    Q_B,
    alive,
    changed,
    children,
    dump_dom,
    header_text,
    host_traces,
    listener_pid,
    matrix,
    near_colour,
    page_ids,
    page_peaks,
    page_title,
    recording_visualizer,
    screenshot,
)

DURATION = 1.5


@pytest.fixture(scope="module")
def motion():
    """A 1.5 s straight move in joint space from q_A to q_B and a smooth base moment."""
    t = np.linspace(0.0, DURATION, 61)
    s = t / DURATION
    qs = Q_A + np.outer(s, Q_B - Q_A)
    moment = 0.02 * np.sin(2 * np.pi * s)
    return t, qs, moment


# -- animation (no server: a recording window) ---------------------------------


def _track(anim, *path: str):
    import meshcat.path

    return anim.clips[meshcat.path.Path(("meshcat", ROOT, *path))].tracks


def test_animation_keys_every_link_each_frame_in_real_time(robot, motion):
    """At 30 fps a 1.5 s motion has 46 frames keying every link, E and the bar; the last is the last sample exactly."""
    vis, window = recording_visualizer()
    anim = viewer.animation(vis, robot, *motion, fps=30, play=False)
    names = [f"visuals/link{i}_0" for i in range(1, 10)] + ["visuals/base_link_0", "end_effector"]
    for name in names:
        position = _track(anim, *name.split("/"))["position"]
        assert position.frames == list(range(46)), name
    ee = _track(anim, "end_effector")["position"].values
    np.testing.assert_allclose(ee[0][:2], robot.end_effector(Q_A), atol=1e-12)
    np.testing.assert_allclose(ee[-1][:2], robot.end_effector(Q_B), atol=1e-12)
    bar = _track(anim, "base_moment", "bar")["scale"]
    assert len(bar.frames) == 46 and max(abs(v[0]) for v in bar.values) == pytest.approx(1.0, abs=5e-3)
    assert "set_animation" not in {c["type"] for c in window.commands}


def test_animation_off_the_frame_grid_ends_on_the_last_sample(robot):
    """A 1.0 s motion at 7 fps gets a last key at 7.0 (t = 1 s), not only at frame 6 (t = 6/7 s)."""
    vis, _ = recording_visualizer()
    t = np.array([0.0, 0.4, 1.0])
    qs = np.array([Q_A, (Q_A + Q_B) / 2, Q_B])
    anim = viewer.animation(vis, robot, t, qs, np.zeros(3), fps=7, play=False)
    position = _track(anim, "end_effector")["position"]
    assert position.frames == [0, 1, 2, 3, 4, 5, 6, pytest.approx(7.0)]
    np.testing.assert_allclose(position.values[-1][:2], robot.end_effector(Q_B), atol=1e-12)


def test_animation_plays_once_and_draws_the_tip_path(robot, motion):
    """With play=True the animation is sent once; the scene shows E's path and starts at the first pose."""
    vis, window = recording_visualizer()
    viewer.animation(vis, robot, *motion)
    sent = [c for c in window.commands if c["type"] == "set_animation"]
    assert len(sent) == 1 and sent[0]["options"] == {"play": True, "repetitions": 1}
    path = window.last("set_object", f"/meshcat/{ROOT}/ee_path")["object"]
    assert path["object"]["type"] == "Line"
    ee = matrix(window.last("set_transform", f"/meshcat/{ROOT}/end_effector"))[:2, 3]
    np.testing.assert_allclose(ee, robot.end_effector(Q_A), atol=1e-12)


@pytest.mark.parametrize(("peak", "scale"), [(0.02, 0.02), (0.021, 0.05), (0.3, 0.5), (7.0, 10.0), (1e-12, 1e-3)])
def test_default_moment_scale_is_a_round_number_at_or_above_the_peak(robot, motion, peak, scale):
    """The bar's scale is the smallest 1, 2 or 5 x 10^k at or above the peak moment, and at least MIN_MOMENT_SCALE."""
    t, qs, moment = motion
    vis, _ = recording_visualizer()
    viewer.animation(vis, robot, t, qs, moment / 0.02 * peak, play=False)
    drawn = Scene.drawn_in(vis)
    assert drawn is not None and drawn.scale == pytest.approx(scale, rel=1e-12)
    assert viewer.MIN_MOMENT_SCALE == 1e-3


def test_animation_takes_an_arm(motion):
    """An Arm animates like its robot."""
    arm = Arm.exact()
    vis, _ = recording_visualizer()
    anim = viewer.animation(vis, arm, *motion, play=False)
    ee = _track(anim, "end_effector")["position"].values[-1]
    np.testing.assert_allclose(ee[:2], arm.robot.end_effector(Q_B), atol=1e-12)


@pytest.mark.parametrize("fps", [0, 0.5, 241, np.nan, "x"])
def test_bad_fps_is_a_viewer_error(robot, motion, fps):
    """An fps that is not a number in 1..240 is a one-line ViewerError naming the range."""
    vis, window = recording_visualizer()
    with pytest.raises(ViewerError, match="fps") as info:
        viewer.animation(vis, robot, *motion, fps=fps)
    assert "\n" not in str(info.value) and window.commands == []


# -- titles and one moment scale -------------------------------------------------


def _bar_values(anim) -> tuple[np.ndarray, np.ndarray]:
    """Return the bar's keyed times [s] (at the animation's fps) and x scales."""
    track = _track(anim, "base_moment", "bar")["scale"]
    return np.array(track.frames, dtype=float) / anim.default_framerate, np.array([v[0] for v in track.values])


def test_one_scale_gives_bars_in_the_ratio_of_the_moments(robot, motion):
    """With one moment_scale, every frame's bar is the interpolated moment over that scale, so bars compare."""
    t, qs, moment = motion
    small = 0.01 * moment + 0.0002 * np.cos(3 * t)  # another shape, about 100 times smaller
    scale = 0.05
    bars = {}
    for name, n in (("large", moment), ("small", small)):
        vis, _ = recording_visualizer()
        times, bar = _bar_values(viewer.animation(vis, robot, t, qs, n, play=False, moment_scale=scale))
        np.testing.assert_allclose(bar, np.interp(times, t, n) / scale, rtol=1e-9, atol=2e-6)  # 0 is drawn 1e-6
        bars[name] = bar
    ratio = np.abs(small).max() / np.abs(moment).max()
    assert np.abs(bars["small"]).max() / np.abs(bars["large"]).max() == pytest.approx(ratio, rel=0.05)
    vis, _ = recording_visualizer()  # on its own scale the small moment would fill its bar
    _, alone = _bar_values(viewer.animation(vis, robot, t, qs, small, play=False))
    assert np.abs(alone).max() > 0.2 > np.abs(bars["small"]).max()


def test_shared_moment_scale_is_the_round_number_above_the_largest_peak():
    """shared_moment_scale is the smallest m x 10^k (m in 1, 2, 5) at or above the largest |moment| of all motions."""
    rng = np.random.default_rng(3)
    candidates = np.array([m * 10.0**k for k in range(-4, 4) for m in (1, 2, 5)])
    for _ in range(50):
        moments = [rng.normal(size=20) * 10.0 ** rng.uniform(-2.5, 1.5) for _ in range(rng.integers(1, 5))]
        peak = max(np.abs(m).max() for m in moments)
        expected = max(candidates[candidates >= peak * (1 - 1e-12)].min(), viewer.MIN_MOMENT_SCALE)
        assert viewer.shared_moment_scale(moments) == pytest.approx(expected, rel=1e-12)
    for bad in ([], [[np.nan]], [[]], ["x"]):
        with pytest.raises(ViewerError):
            viewer.shared_moment_scale(bad)


def test_page_names_the_motion_and_its_peak_moment(robot, motion, tmp_path):
    """The page's title and top-left text give the motion's name and its peak |moment| computed from the input."""
    t, qs, moment = motion
    title = 'case <1> & "the cartesian line"'
    page = viewer.export_html(tmp_path / "m.html", robot, t, qs, moment, title=title, moment_scale=0.05)
    text = page.read_text(encoding="utf-8")
    peak = float(np.max(np.abs(moment)))
    assert page_title(text) == title
    assert page_peaks(text) == [(title, pytest.approx(peak, rel=1e-15))]
    header = header_text(text)
    assert header.startswith(title) and f"{peak:.3g} N m" in header and "\u00b10.05 N m" in header
    assert "<1>" not in text  # escaped, not markup


def test_the_caption_above_the_arm_is_drawn(robot, motion):
    """The animation draws a caption plate above every link of the motion (the name and peak live there too)."""
    vis, window = recording_visualizer()
    viewer.animation(vis, robot, *motion, title="demo", play=False)
    caption = window.last("set_object", f"/meshcat/{ROOT}/caption")["object"]
    assert caption["images"][0]["url"].startswith("data:image/png;base64,")
    y = matrix(window.last("set_transform", f"/meshcat/{ROOT}/caption"))[1, 3]
    drawn = Scene.drawn_in(vis)
    assert drawn is not None and drawn.caption.startswith("demo: peak |n_z| = ")
    tops = [robot.end_effector(q)[1] for q in motion[1]]
    assert y > max(tops)


@pytest.mark.parametrize("title", [3, None, "x" * 201])
def test_bad_title_is_a_viewer_error(robot, motion, title):
    """A title that is not text, or longer than MAX_TITLE characters, is a one-line ViewerError."""
    vis, window = recording_visualizer()
    with pytest.raises(ViewerError, match="title") as info:
        viewer.animation(vis, robot, *motion, title=title)
    assert "\n" not in str(info.value) and window.commands == []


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


# -- export -------------------------------------------------------------------


def test_the_time_bar_shows_at_once_with_the_time_in_seconds(robot, motion, tmp_path):
    """Opened at #t=0.75, the page's time bar, a child of the page's body (not inside meshcat's closed controls),
    shows t = 0.75 s of the motion's duration, and its slider, enabled, spans 0 .. the duration."""
    out = viewer.export_html(tmp_path / "motion.html", robot, *motion)
    dom = dump_dom(out.resolve().as_uri() + "#t=0.75", tmp_path)
    clock = re.search(r'<span id="zrm-clock"[^>]*data-time="([^"]+)"[^>]*>([^<]*)</span>', dom)
    assert clock, "no time readout"
    assert float(clock[1]) == pytest.approx(0.75) and clock[2] == f"t = 0.75 s of {DURATION:.2f} s"
    slider = re.search(r'<input id="zrm-time"[^>]*>', dom)
    assert slider and 'max="1.5"' in slider[0] and "disabled" not in slider[0]
    assert dom.count('id="zrm-time-bar"') == 1
    assert _ancestors(dom, "zrm-time-bar") == ["html", "body"]


class _Ancestors(HTMLParser):
    """Record the open elements around the element of one id."""

    VOID = {"br", "img", "input", "meta", "link", "hr", "source", "wbr", "area", "base", "col", "embed", "track"}

    def __init__(self, wanted: str) -> None:
        super().__init__()
        self.wanted, self.stack, self.found = wanted, [], None

    def handle_starttag(self, tag, attrs):
        if dict(attrs).get("id") == self.wanted and self.found is None:
            self.found = list(self.stack)
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if tag in self.stack:
            while self.stack.pop() != tag:
                pass


def _ancestors(page: str, element_id: str) -> list[str] | None:
    parser = _Ancestors(element_id)
    parser.feed(page)
    return parser.found


def test_export_html_is_self_contained_and_atomic(robot, motion, tmp_path):
    """The exported page is one ~1 MB file loading nothing from outside, written without leftovers."""
    out = viewer.export_html(tmp_path / "motion.html", robot, *motion)
    text = out.read_text(encoding="utf-8")
    assert 0.5e6 < len(text) < 3e6
    assert "src=\"http" not in text and "src='http" not in text and "<link" not in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["motion.html"]
    assert text.count("window.location.hash") == 1  # the #t= hook, once
    with pytest.raises(InputFileError, match="does not exist; create it"):
        viewer.export_html(tmp_path / "missing" / "motion.html", robot, *motion)
    assert not children()


def test_two_exports_are_byte_identical_and_name_neither_host_nor_time(robot, motion, tmp_path):
    """Two exports of one motion (two servers) give the same bytes, ids of what is drawn: no uuid1, no MAC address."""
    first = viewer.export_html(tmp_path / "one.html", robot, *motion, title="demo").read_bytes()
    second = viewer.export_html(tmp_path / "two.html", robot, *motion, title="demo").read_bytes()
    assert first == second
    page = first.decode("utf-8")
    assert len(page_ids(page)) > 20  # the links, markers, texts and their materials
    assert host_traces(page) == []


def test_notebook_html_is_an_iframe_srcdoc(robot, motion):
    """notebook_html gives an iframe whose srcdoc is the escaped static page, with no server left."""
    html = viewer.notebook_html(robot, *motion, height=300)
    assert html.startswith('<div style="height: 300px') and '<iframe srcdoc="' in html
    assert "<script>" not in html and "&lt;script&gt;" in html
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


def _assert_mechanism_drawn(img: np.ndarray, what: str) -> None:
    assert img.shape == (600, 800, 3)
    drawn = (np.abs(img - 255).max(axis=2) > 40).mean()
    assert 0.02 < drawn < 0.5, f"{what}: {drawn:.1%} of the picture is drawn (blank or flooded)"
    for group, rgba in SET_COLOURS.items():
        near = near_colour(img, rgba).sum()
        assert near > 800, f"{what}: only {near} pixels of link set {group}'s colour"


def test_static_page_draws_and_animates(robot, motion, tmp_path):
    """The static page shows all three link sets, and the picture at the end time differs from the start."""
    page = viewer.export_html(tmp_path / "motion.html", robot, *motion)
    url = page.resolve().as_uri()
    start = screenshot(url + "#t=0", tmp_path / "start.png")
    end = screenshot(url + f"#t={DURATION}", tmp_path / "end.png")
    _assert_mechanism_drawn(start, "static page at t = 0")
    _assert_mechanism_drawn(end, f"static page at t = {DURATION}")
    assert changed(start, end) > 0.01, "the arm did not move between t = 0 and the end"
    played = screenshot(url, tmp_path / "played.png", budget_ms=5000)  # auto-play, no #t
    assert changed(start, played) > 0.01, "the page did not play the animation"


def test_picture_is_the_plane_seen_from_above_with_the_bar_below(robot, motion, tmp_path):
    """In the picture x grows to the right and y up (E's path goes up and right), and the red bar is below the arm."""
    page = viewer.export_html(tmp_path / "motion.html", robot, *motion)
    url = page.resolve().as_uri()
    # at t = 0.4 s the moment is near its positive peak: a full bar to the right of the middle tick
    img = screenshot(url + "#t=0.4", tmp_path / "peak.png")
    arm = near_colour(img, SET_COLOURS[2]) | near_colour(img, SET_COLOURS[3])  # set 1's orange is near the red
    bar = near_colour(img, (0xE5 / 255, 0x39 / 255, 0x35 / 255), tol=12)
    assert bar.sum() > 500
    rows, cols = np.nonzero(bar)
    arm_rows, arm_cols = np.nonzero(arm)
    assert rows.min() > arm_rows.max(), "the moment bar is not below the arm"
    band = slice(rows.min(), rows.max() + 1)  # the bar's rows: the grey track shows left of it only
    track_cols = np.nonzero(near_colour(img[band], (0xB0 / 255,) * 3, tol=12))[1]
    assert np.mean(track_cols < cols.min()) > 0.9, "a positive moment's bar does not grow right"
    assert abs(cols.min() - (track_cols.min() + cols.max()) / 2) < 6, "the bar does not start at the middle tick"
    ee_colour = (0xD8 / 255, 0x1B / 255, 0x90 / 255)
    start = np.argwhere(near_colour(screenshot(url + "#t=0", tmp_path / "a.png"), ee_colour, 30)).mean(axis=0)
    end = np.argwhere(near_colour(screenshot(url + f"#t={DURATION}", tmp_path / "b.png"), ee_colour, 30)).mean(axis=0)
    x0, y0 = robot.end_effector(Q_A)
    x1, y1 = robot.end_effector(Q_B)
    assert np.sign(end[1] - start[1]) == np.sign(x1 - x0), "x does not grow to the right"
    assert np.sign(start[0] - end[0]) == np.sign(y1 - y0), "y does not grow upwards"


def test_notebook_html_renders_inline(robot, motion, tmp_path):
    """The notebook HTML, put in a page of its own as Jupyter would, draws the mechanism with no server."""
    page = tmp_path / "notebook.html"
    page.write_text("<html><body>" + viewer.notebook_html(robot, *motion, height=560) + "</body></html>")
    assert not children()
    img = screenshot(page.resolve().as_uri(), tmp_path / "notebook.png", budget_ms=3000)
    _assert_mechanism_drawn(img, "notebook iframe")


def test_live_server_page_draws_the_mechanism(robot, motion, tmp_path):
    """The live page served on 127.0.0.1 shows all three link sets after the animation has played."""
    with viewer.LoopbackServer() as server:
        vis = server.visualizer()
        viewer.animation(vis, robot, *motion)
        img = screenshot(server.web_url, tmp_path / "live.png", budget_ms=3000)
    _assert_mechanism_drawn(img, "live page")
