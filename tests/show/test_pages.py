"""Tests of zrm_pin.show.pages: the static page and the notebook HTML, with real-browser pictures.

The browser tests run headless Chromium (Debian packages ``chromium`` and
``chromium-driver``) on the exported static page and look at the pixels. Nothing here needs the network.
"""

from __future__ import annotations

import re
from html.parser import HTMLParser

import numpy as np
import pytest

from zrm_pin.errors import InputFileError
from zrm_pin.model.urdf import SET_COLOURS
from zrm_pin.show import pages

from .support import (
    DURATION,
    Q_A,
    Q_B,
    assert_mechanism_drawn,
    changed,
    children,
    dump_dom,
    header_text,
    host_traces,
    near_colour,
    page_ids,
    page_peaks,
    page_title,
    screenshot,
)


def test_page_names_the_motion_and_its_peak_moment(robot, motion, tmp_path):
    """The page's title and top-left text give the motion's name and its peak |moment| computed from the input."""
    t, qs, moment = motion
    title = 'case <1> & "the cartesian line"'
    page = pages.export_html(tmp_path / "m.html", robot, t, qs, moment, title=title, moment_scale=0.05)
    text = page.read_text(encoding="utf-8")
    peak = float(np.max(np.abs(moment)))
    assert page_title(text) == title
    assert page_peaks(text) == [(title, pytest.approx(peak, rel=1e-15))]
    header = header_text(text)
    assert header.startswith(title) and f"{peak:.3g} N m" in header and "\u00b10.05 N m" in header
    assert "<1>" not in text  # escaped, not markup


# -- export -------------------------------------------------------------------


def test_the_time_bar_shows_at_once_with_the_time_in_seconds(robot, motion, tmp_path):
    """Opened at #t=0.75, the page's time bar, a child of the page's body (not inside meshcat's closed controls),
    shows t = 0.75 s of the motion's duration, and its slider, enabled, spans 0 .. the duration."""
    out = pages.export_html(tmp_path / "motion.html", robot, *motion)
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
    out = pages.export_html(tmp_path / "motion.html", robot, *motion)
    text = out.read_text(encoding="utf-8")
    assert 0.5e6 < len(text) < 3e6
    assert "src=\"http" not in text and "src='http" not in text and "<link" not in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["motion.html"]
    assert text.count("window.location.hash") == 1  # the #t= hook, once
    with pytest.raises(InputFileError, match="does not exist; create it"):
        pages.export_html(tmp_path / "missing" / "motion.html", robot, *motion)
    assert not children()


def test_two_exports_are_byte_identical_and_name_neither_host_nor_time(robot, motion, tmp_path):
    """Two exports of one motion (two servers) give the same bytes, ids of what is drawn: no uuid1, no MAC address."""
    first = pages.export_html(tmp_path / "one.html", robot, *motion, title="demo").read_bytes()
    second = pages.export_html(tmp_path / "two.html", robot, *motion, title="demo").read_bytes()
    assert first == second
    page = first.decode("utf-8")
    assert len(page_ids(page)) > 20  # the links, markers, texts and their materials
    assert host_traces(page) == []


def test_notebook_html_is_an_iframe_srcdoc(robot, motion):
    """notebook_html gives an iframe whose srcdoc is the escaped static page, with no server left."""
    html = pages.notebook_html(robot, *motion, height=300)
    assert html.startswith('<div style="height: 300px') and '<iframe srcdoc="' in html
    assert "<script>" not in html and "&lt;script&gt;" in html
    assert not children()


# -- real browser -------------------------------------------------------------


def test_static_page_draws_and_animates(robot, motion, tmp_path):
    """The static page shows all three link sets, and the picture at the end time differs from the start."""
    page = pages.export_html(tmp_path / "motion.html", robot, *motion)
    url = page.resolve().as_uri()
    start = screenshot(url + "#t=0", tmp_path / "start.png")
    end = screenshot(url + f"#t={DURATION}", tmp_path / "end.png")
    assert_mechanism_drawn(start, "static page at t = 0")
    assert_mechanism_drawn(end, f"static page at t = {DURATION}")
    assert changed(start, end) > 0.01, "the arm did not move between t = 0 and the end"
    played = screenshot(url, tmp_path / "played.png", budget_ms=5000)  # auto-play, no #t
    assert changed(start, played) > 0.01, "the page did not play the animation"


def test_picture_is_the_plane_seen_from_above_with_the_bar_below(robot, motion, tmp_path):
    """In the picture x grows to the right and y up (E's path goes up and right), and the red bar is below the arm."""
    page = pages.export_html(tmp_path / "motion.html", robot, *motion)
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
    page.write_text("<html><body>" + pages.notebook_html(robot, *motion, height=560) + "</body></html>")
    assert not children()
    img = screenshot(page.resolve().as_uri(), tmp_path / "notebook.png", budget_ms=3000)
    assert_mechanism_drawn(img, "notebook iframe")
