"""Tests of zrm_pin.show.animate: a motion keyed in real time, its caption, fps, titles and one moment scale.

The animations are recorded by a window that keeps meshcat's commands (no server).
"""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.errors import ViewerError
from zrm_pin.show import animate
from zrm_pin.show.scene import ROOT, Scene

from .support import (
    Q_A,
    Q_B,
    matrix,
    recording_visualizer,
)

# -- animation (no server: a recording window) ---------------------------------


def _track(anim, *path: str):
    import meshcat.path

    return anim.clips[meshcat.path.Path(("meshcat", ROOT, *path))].tracks


def test_animation_keys_every_link_each_frame_in_real_time(robot, motion):
    """At 30 fps a 1.5 s motion has 46 frames keying every link, E and the bar; the last is the last sample exactly."""
    vis, window = recording_visualizer()
    anim = animate.animation(vis, robot, *motion, fps=30, play=False)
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
    anim = animate.animation(vis, robot, t, qs, np.zeros(3), fps=7, play=False)
    position = _track(anim, "end_effector")["position"]
    assert position.frames == [0, 1, 2, 3, 4, 5, 6, pytest.approx(7.0)]
    np.testing.assert_allclose(position.values[-1][:2], robot.end_effector(Q_B), atol=1e-12)


def test_animation_plays_once_and_draws_the_tip_path(robot, motion):
    """With play=True the animation is sent once; the scene shows E's path and starts at the first pose."""
    vis, window = recording_visualizer()
    animate.animation(vis, robot, *motion)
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
    animate.animation(vis, robot, t, qs, moment / 0.02 * peak, play=False)
    drawn = Scene.drawn_in(vis)
    assert drawn is not None and drawn.scale == pytest.approx(scale, rel=1e-12)
    assert animate.MIN_MOMENT_SCALE == 1e-3


def test_animation_takes_an_arm(motion):
    """An Arm animates like its robot."""
    arm = Arm.exact()
    vis, _ = recording_visualizer()
    anim = animate.animation(vis, arm, *motion, play=False)
    ee = _track(anim, "end_effector")["position"].values[-1]
    np.testing.assert_allclose(ee[:2], arm.robot.end_effector(Q_B), atol=1e-12)


@pytest.mark.parametrize("fps", [0, 0.5, 241, np.nan, "x"])
def test_bad_fps_is_a_viewer_error(robot, motion, fps):
    """An fps that is not a number in 1..240 is a one-line ViewerError naming the range."""
    vis, window = recording_visualizer()
    with pytest.raises(ViewerError, match="fps") as info:
        animate.animation(vis, robot, *motion, fps=fps)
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
        times, bar = _bar_values(animate.animation(vis, robot, t, qs, n, play=False, moment_scale=scale))
        np.testing.assert_allclose(bar, np.interp(times, t, n) / scale, rtol=1e-9, atol=2e-6)  # 0 is drawn 1e-6
        bars[name] = bar
    ratio = np.abs(small).max() / np.abs(moment).max()
    assert np.abs(bars["small"]).max() / np.abs(bars["large"]).max() == pytest.approx(ratio, rel=0.05)
    vis, _ = recording_visualizer()  # on its own scale the small moment would fill its bar
    _, alone = _bar_values(animate.animation(vis, robot, t, qs, small, play=False))
    assert np.abs(alone).max() > 0.2 > np.abs(bars["small"]).max()


def test_shared_moment_scale_is_the_round_number_above_the_largest_peak():
    """shared_moment_scale is the smallest m x 10^k (m in 1, 2, 5) at or above the largest |moment| of all motions."""
    rng = np.random.default_rng(3)
    candidates = np.array([m * 10.0**k for k in range(-4, 4) for m in (1, 2, 5)])
    for _ in range(50):
        moments = [rng.normal(size=20) * 10.0 ** rng.uniform(-2.5, 1.5) for _ in range(rng.integers(1, 5))]
        peak = max(np.abs(m).max() for m in moments)
        expected = max(candidates[candidates >= peak * (1 - 1e-12)].min(), animate.MIN_MOMENT_SCALE)
        assert animate.shared_moment_scale(moments) == pytest.approx(expected, rel=1e-12)
    for bad in ([], [[np.nan]], [[]], ["x"]):
        with pytest.raises(ViewerError):
            animate.shared_moment_scale(bad)


def test_the_caption_above_the_arm_is_drawn(robot, motion):
    """The animation draws a caption plate above every link of the motion (the name and peak live there too)."""
    vis, window = recording_visualizer()
    animate.animation(vis, robot, *motion, title="demo", play=False)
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
        animate.animation(vis, robot, *motion, title=title)
    assert "\n" not in str(info.value) and window.commands == []


def test_the_frame_bound_is_kept_at_its_edge():
    """A motion of exactly MAX_FRAMES frames is taken, one frame more is refused, for one arm and for two."""
    fps = 30.0
    last = (animate.MAX_FRAMES - 1) / fps  # frames 0 .. MAX_FRAMES - 1
    assert len(animate._frame_times(last, fps)) == animate.MAX_FRAMES
    with pytest.raises(ViewerError, match=rf"at most {animate.MAX_FRAMES} frames"):
        animate._frame_times(last + 1 / fps, fps)
    half = (animate.MAX_FRAMES // 2 - 1) / fps
    assert len(animate._frame_times(half, fps, arms=2)) * 2 == animate.MAX_FRAMES
    with pytest.raises(ViewerError, match=r"2 arms"):
        animate._frame_times(half + 1 / fps, fps, arms=2)
