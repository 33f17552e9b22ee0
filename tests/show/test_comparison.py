"""Tests of the comparison page: several arms side by side in one scene, on one clock and one moment scale."""

from __future__ import annotations

import meshcat.path
import numpy as np
import pytest

from zrm_pin.errors import ViewerError
from zrm_pin.model.urdf import SET_COLOURS
from zrm_pin.show import viewer
from zrm_pin.show.links import Links
from zrm_pin.show.scene import ROOT, SIDE_BY_SIDE_GAP, Scene

from .support import (
    Q_A,
    Q_B,
    children,
    header_text,
    host_traces,
    matrix,
    near_colour,
    page_commands,
    page_ids,
    page_peaks,
    page_title,
    recording_visualizer,
    screenshot,
)

FPS = 30


def _motion(duration: float, amplitude: float, n: int = 61):
    t = np.linspace(0.0, duration, n) + 5.0  # a clock that does not start at 0
    s = (t - t[0]) / duration
    return t, Q_A + np.outer(s, Q_B - Q_A), amplitude * np.sin(2 * np.pi * s)


@pytest.fixture(scope="module")
def motions():
    """A long motion with a large moment and a shorter one with a quarter of it."""
    return {"long": _motion(1.5, 0.02), "short": _motion(1.0, 0.005, 41)}


def _clip(anim, i: int, *path: str):
    return anim.clips[meshcat.path.Path(("meshcat", ROOT, f"motion{i}", *path))].tracks


def test_both_arms_are_keyed_on_one_clock(robot, motions):
    """Each arm's end effector and bar are keyed at the same frames, 0 to the longest duration; the short one holds."""
    vis, window = recording_visualizer()
    anim = viewer.comparison_animation(vis, robot, motions, fps=FPS, play=False)
    longest = max(m[0][-1] - m[0][0] for m in motions.values())
    expected = list(range(int(np.floor(longest * FPS + 1e-9)) + 1))
    for i, (t, qs, _) in enumerate(motions.values()):
        ee = _clip(anim, i, "end_effector")["position"]
        assert ee.frames == expected
        times = np.array(ee.frames) / FPS
        held = times >= t[-1] - t[0]
        for value in np.array(ee.values)[held]:
            np.testing.assert_allclose(value[:2], robot.end_effector(qs[-1]), atol=1e-12)
        k = len(expected) // 3  # a frame inside both motions: the pose interpolated at its own time
        q_k = [np.interp(times[k], t - t[0], qs[:, j]) for j in range(3)]
        np.testing.assert_allclose(ee.values[k][:2], robot.end_effector(q_k), atol=1e-9)
        assert _clip(anim, i, "base_moment", "bar")["scale"].frames == expected
    assert "set_animation" not in {c["type"] for c in window.commands}


def test_one_scale_for_every_bar(robot, motions):
    """Every arm's bar is its moment over one scale (shared_moment_scale of all), so the short one's is a quarter."""
    vis, _ = recording_visualizer()
    anim = viewer.comparison_animation(vis, robot, motions, fps=FPS, play=False)
    scale = viewer.shared_moment_scale(m[2] for m in motions.values())
    peaks = []
    for i, (t, _, n) in enumerate(motions.values()):
        bar = _clip(anim, i, "base_moment", "bar")["scale"]
        times = np.array(bar.frames) / FPS
        values = np.array([v[0] for v in bar.values])
        np.testing.assert_allclose(values, np.interp(times, t - t[0], n) / scale, atol=2e-6)
        peaks.append(np.abs(values).max())
    assert peaks[1] / peaks[0] == pytest.approx(0.25, rel=0.02)


def test_arms_stand_side_by_side_without_overlap(robot, motions):
    """Arm 1's drawing is shifted right of arm 0's, a gap between their links, and the camera frames the pair."""
    vis, window = recording_visualizer()
    viewer.comparison_animation(vis, robot, motions, fps=FPS, play=False)
    shifts = [matrix(window.last("set_transform", f"/meshcat/{ROOT}/motion{i}"))[:3, 3] for i in range(2)]
    assert shifts[0] == pytest.approx([0, 0, 0]) and shifts[1][1:] == pytest.approx([0, 0])
    extents = [Links(robot).extent(m[1]) for m in motions.values()]
    assert extents[1][0] + shifts[1][0] >= extents[0][1] + 0.9 * SIDE_BY_SIDE_GAP  # frames: resampled poses
    centre = matrix(window.last("set_transform", f"/meshcat/{ROOT}"))[0, 3]
    assert extents[0][0] < -centre < extents[1][1] + shifts[1][0]
    assert Scene.drawn_in(vis) is None  # no single scene to move with set_configuration


def test_comparison_page_holds_both_tracks_and_names(robot, motions, tmp_path):
    """The page's own animation data key both arms at the same times, and its text gives each name and peak."""
    page = viewer.export_comparison_html(tmp_path / "both.html", robot, motions, fps=FPS)
    text = page.read_text(encoding="utf-8")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["both.html"] and not children()
    sent = [c for c in page_commands(text) if c.get("type") == "set_animation"]
    assert len(sent) == 1
    keys = {a["path"]: a["clip"]["tracks"] for a in sent[0]["animations"]}
    times = [[k["time"] for k in keys[f"/meshcat/{ROOT}/motion{i}/end_effector"][0]["keys"]] for i in range(2)]
    assert times[0] == times[1] and len(times[0]) > 1
    assert page_title(text) == "long vs short"
    peaks = dict(page_peaks(text))
    for name, (_, _, n) in motions.items():
        assert peaks[name] == pytest.approx(float(np.abs(n).max()), rel=1e-15)
        assert f"{name} {np.abs(n).max():.3g} N m" in header_text(text)


def test_two_comparison_pages_are_byte_identical_and_name_neither_host_nor_time(robot, motions, tmp_path):
    """Two comparison pages of the same motions give the same bytes, with no uuid1 id and no MAC address in them."""
    first = viewer.export_comparison_html(tmp_path / "one.html", robot, motions).read_bytes()
    second = viewer.export_comparison_html(tmp_path / "two.html", robot, motions).read_bytes()
    assert first == second
    page = first.decode("utf-8")
    ids = page_ids(page)
    assert len(ids) > 40 and host_traces(page) == []


@pytest.mark.parametrize("bad", [{}, {"one": _motion(1.0, 0.01)}, [("a", _motion(1.0, 0.01))] * 2,
                                 {"a": _motion(1.0, 0.01), "b": (1, 2)},
                                 {f"m{i}": _motion(1.0, 0.01) for i in range(viewer.MAX_COMPARED + 1)}])
def test_bad_comparisons_are_viewer_errors(robot, bad, tmp_path):
    """Fewer than two motions, too many, a list, or a motion that is not (times, qs, moment): one-line ViewerError."""
    before = children()
    with pytest.raises(ViewerError) as info:
        viewer.export_comparison_html(tmp_path / "x.html", robot, bad)
    assert "\n" not in str(info.value) and children() <= before
    assert not (tmp_path / "x.html").exists()


def test_comparison_page_draws_both_arms_and_bars_in_ratio(robot, motions, tmp_path):
    """In the browser both halves show all link sets, and the bars' lengths are in the ratio of the moments then."""
    page = viewer.export_comparison_html(tmp_path / "both.html", robot, motions, fps=FPS)
    at = 0.25
    img = screenshot(page.resolve().as_uri() + f"#t={at}", tmp_path / "both.png")
    ratio = np.divide(*[np.interp(at, t - t[0], n) for t, _, n in reversed(list(motions.values()))])
    half = img.shape[1] // 2
    for side in (img[:, :half], img[:, half:]):
        for rgba in SET_COLOURS.values():
            assert near_colour(side, rgba).sum() > 300
    bar = near_colour(img, (0xE5 / 255, 0x39 / 255, 0x35 / 255), tol=12)
    widths = [np.ptp(np.nonzero(bar[:, :half])[1]), np.ptp(np.nonzero(bar[:, half:])[1])]
    assert widths[1] / widths[0] == pytest.approx(ratio, abs=0.08)


def test_captions_of_arms_of_different_heights_sit_at_one_height(robot):
    """Side by side, an arm that reaches higher and one with a longer caption still get captions at one height:
    plates as many lines tall, their lower edges level, above the tallest arm."""
    t = np.linspace(0.0, 1.0, 21)
    s = t[:, None]
    low = Q_A + s * (Q_B - Q_A)
    high = Q_A + [0.6, 0.6, 0.6] + s * (Q_B - Q_A)  # the whole arm turned: its top is elsewhere
    tops = [Links(robot).extent(q)[3] for q in (low, high)]
    assert abs(tops[0] - tops[1]) > 0.05
    motions = {"a short name": (t, low, 0.01 * np.sin(3 * t)),
               "a much longer name for the second motion, so that its caption takes more lines than the first": (
                   t, high, 0.02 * np.sin(3 * t))}
    vis, window = recording_visualizer()
    viewer.comparison_animation(vis, robot, motions, play=False)
    plates = [window.last("set_object", f"/meshcat/{ROOT}/motion{i}/caption")["object"]["geometries"][0]
              for i in range(2)]
    centres = [matrix(window.last("set_transform", f"/meshcat/{ROOT}/motion{i}/caption"))[1, 3] for i in range(2)]
    shifts = [matrix(window.last("set_transform", f"/meshcat/{ROOT}/motion{i}"))[1, 3] for i in range(2)]
    assert plates[0]["height"] == pytest.approx(plates[1]["height"])
    bottoms = [c + dy - p["height"] / 2 for c, dy, p in zip(centres, shifts, plates, strict=True)]
    assert bottoms[0] == pytest.approx(bottoms[1], abs=1e-12)
    assert bottoms[0] > max(tops)
