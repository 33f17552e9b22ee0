"""The manipulator's motion in meshcat: animation, static HTML, notebooks, a live viewer and comparisons.

:mod:`zrm_pin.show.scene` draws the arm (links through Pinocchio's MeshcatVisualizer, our overlay and
camera: x to the right, y up, the base-moment bar below the arm, a caption above it); this module turns
a motion into a ``meshcat.animation`` (every link, the end effector and the bar keyed in real time),
writes it as a self-contained page (:func:`export_html`, with a ``#t=<seconds>`` hook for stills),
embeds that page in a notebook (:func:`notebook_html`) or serves it live (:func:`show`). Several
motions play side by side, in step on one clock, on one comparison page
(:func:`export_comparison_html`). The server is :class:`~zrm_pin.show.server.LoopbackServer`, bound to
127.0.0.1 only, and none is left running.

Every motion is shown with its name (``title=``) and its peak base moment [N m], above the arm and,
on a page, as text in its top left corner. Every page, static or live, has a time bar across its bottom
(:data:`~zrm_pin.show._bridge.TIME_BAR`): play/pause, a slider over the motion and the time in seconds.

The moment bar's scale (``moment_scale=``, the moment at the bar's end tick [N m]) defaults to a round
number above the motion's own peak; give several motions one scale (:func:`shared_moment_scale`) so
that their bars compare: a near-zero moment then shows a near-zero bar next to a large one.

Every function takes a :class:`~zrm_pin.arm.Arm` or its :class:`~zrm_pin.model.robot.Robot`.

Typical use::

    from zrm_pin import Arm
    from zrm_pin.show import viewer

    arm = Arm.exact()
    viewer.export_html("motion.html", arm, times, qs, base_moment, title="cartesian")  # no server needed
    viewer.show(arm, times, qs, base_moment, title="cartesian")                        # live, until Ctrl-C
    scale = viewer.shared_moment_scale([moment_a, moment_b])
    viewer.export_comparison_html("both.html", arm, {"cartesian": (t_a, q_a, moment_a),
                                                     "reactionless": (t_b, q_b, moment_b)})

Units: times [s], angles [rad], lengths [m], moments [N m].
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import signal
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from html import escape
from pathlib import Path
from typing import Any

import meshcat
import meshcat.animation
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import positive, shown
from ..arm import Arm
from ..errors import ViewerError
from ..files import check_writable, write_atomic
from ..model.robot import Robot
from . import _inputs
from ._bridge import with_time_bar
from .scene import (
    AXIS_COLOUR,
    BAR_COLOUR,
    DEFAULT_Q,
    EE_COLOUR,
    FOV_DEG,
    PATH_COLOUR,
    ROOT,
    TRACK_COLOUR,
    Scene,
    draw_robot,
    draw_side_by_side,
    set_base_moment,
    set_configuration,
)
from .server import LoopbackServer

__all__ = [
    "AXIS_COLOUR",
    "BAR_COLOUR",
    "DEFAULT_Q",
    "EE_COLOUR",
    "FOV_DEG",
    "MAX_COMPARED",
    "MAX_EXAGGERATION",
    "MIN_MOMENT_SCALE",
    "PATH_COLOUR",
    "ROOT",
    "TRACK_COLOUR",
    "LoopbackServer",
    "SHOWN_ATTITUDE",
    "animation",
    "base_exaggeration",
    "comparison_animation",
    "draw_robot",
    "export_comparison_html",
    "export_html",
    "notebook_html",
    "set_base_moment",
    "set_configuration",
    "shared_moment_scale",
    "show",
]

#: Smallest scale of the moment bar [N m], so that round-off (a reactionless
#: motion gives |n_z| ~ 1e-12 N m) is not blown up to a full bar.
MIN_MOMENT_SCALE = 1e-3

#: Most frames an animation may have (at 30 fps: 55 min), over all the arms it moves.
MAX_FRAMES = 100_000

#: Most motions one comparison page shows side by side.
MAX_COMPARED = 6

#: Longest title or motion name [characters].
MAX_TITLE = 200

#: Largest sample time taken [s] (about 32 years: any real clock; keeps differences of times finite).
MAX_TIME = 1e9

#: A floating base's attitude is drawn magnified to at least this peak [rad] (about 3 degrees) ...
SHOWN_ATTITUDE = 0.05

#: ... by a power of ten at most this.
MAX_EXAGGERATION = 1e6

# -- motions -------------------------------------------------------------------


def _nice_scale(peak: float) -> float:
    """Return the smallest of 1, 2, 5 x 10^k at or above ``peak`` (at least MIN_MOMENT_SCALE) [N m]."""
    peak = max(float(peak), MIN_MOMENT_SCALE)
    k = np.floor(np.log10(peak))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10**k >= peak * (1 - 1e-12):
            return float(m * 10**k)
    return float(10 ** (k + 1))  # pragma: no cover


def _fps(fps: object) -> float:
    try:
        value = float(fps)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ViewerError(f"fps must be a number of frames per second (e.g. 30), got {shown(fps)}") from None
    if not (np.isfinite(value) and 1 <= value <= 240):
        raise ViewerError(f"fps {value:g} is out of range; give 1 to 240 frames per second")
    return value


def _title(title: object, what: str = "title") -> str:
    """Return a title or motion name as one line of text (at most MAX_TITLE characters)."""
    if not isinstance(title, str):
        raise ViewerError(f"{what} must be text, got a {type(title).__name__}")
    line = " ".join(title.split())
    if len(line) > MAX_TITLE:
        raise ViewerError(f"{what} has {len(line)} characters; give at most {MAX_TITLE}")
    return line


def _checked(times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike
             ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Check a motion; return its times from 0 [s], angles (N, 3) [rad] (unwrapped) and base moments (N,) [N m]."""
    t = _inputs.real_array(times, "times", "s", MAX_TIME).reshape(-1)
    n = _inputs.real_array(base_moment, "base_moment", "N m", _inputs.MAX_MOMENT).reshape(-1)
    q = _inputs.configurations(qs, "qs")
    if not (t.shape[0] == q.shape[0] == n.shape[0]):
        raise ViewerError(f"times ({t.shape[0]}), qs ({q.shape[0]}) and base_moment ({n.shape[0]}) "
                          "must have the same number of samples")
    if t.shape[0] > 1 and not np.all(np.diff(t) > 0):
        raise ViewerError("times must be strictly increasing (seconds)")
    return t - t[0], np.unwrap(q, axis=0), n


def _frame_times(duration: float, fps: float, arms: int = 1) -> NDArray[np.float64]:
    """Return frame times from 0 [s] at ``fps``; the last is ``duration`` exactly, even off the ``1 / fps`` grid."""
    count = np.floor(duration * fps + 1e-9) + 1  # a float: no overflow before the bound is checked
    if count * arms > MAX_FRAMES:
        raise ViewerError(f"the animation would have {count * arms:.3g} frames ({duration:.3g} s at {fps:g} fps"
                          f"{f', {arms} arms' if arms > 1 else ''}); give at most {MAX_FRAMES} frames: "
                          "lower fps or shorten the motion")
    count = int(count)
    tf = np.arange(count) / fps
    if count > 1 and tf[-1] < duration - 1e-9:  # keep the final pose exactly
        tf = np.append(tf, duration)
    return tf


def _resample(t: NDArray[np.float64], q: NDArray[np.float64], n: NDArray[np.float64], tf: NDArray[np.float64]
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Interpolate a checked motion linearly at the frame times ``tf`` [s]; after its end it holds its last pose."""
    qf = np.column_stack([np.interp(tf, t, q[:, j]) for j in range(3)])
    return qf, np.interp(tf, t, n)


def _trajectory(times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Check a motion and resample it at ``fps`` from its first time (real time).

    Returns:
        Frame times from 0 [s], angles (K, 3) [rad] (unwrapped) and base moments (K,) [N m]; the last
        frame is the last sample exactly, even off the ``1 / fps`` grid.
    """
    rate = _fps(fps)
    t, q, n = _checked(times, qs, base_moment)
    tf = _frame_times(float(t[-1]), rate)
    return (tf, *_resample(t, q, n, tf))


def _peak(base_moment: NDArray[np.float64]) -> float:
    """Return the largest |n_z| of the samples given [N m] (the number the page prints)."""
    return float(np.max(np.abs(base_moment)))


def _caption(name: str, peak: float) -> str:
    """Return the line drawn above an arm: its name and its peak base moment."""
    return f"{name}: peak |n_z| = {peak:.3g} N m" if name else f"peak base moment |n_z| = {peak:.3g} N m"


def shared_moment_scale(base_moments: Iterable[ArrayLike]) -> float:
    """Return one bar scale for several motions: the smallest 1, 2 or 5 x 10^k at or above their largest peak.

    Pass it as ``moment_scale=`` to every page (or the comparison page) so that their bars compare.

    Args:
        base_moments: The z base moments of each motion [N m], one array per motion.

    Returns:
        The moment at the bar's end tick [N m] (at least :data:`MIN_MOMENT_SCALE`).

    Raises:
        ViewerError: No motion, or moments that are not finite numbers.
    """
    peaks = []
    for m in base_moments:
        values = np.abs(_inputs.real_array(m, "base moments", "N m", _inputs.MAX_MOMENT)).reshape(-1)
        if not values.size:
            raise ViewerError("base moments must be non-empty arrays of numbers in N m")
        peaks.append(float(values.max()))
    if not peaks:
        raise ViewerError("give the base moments of at least one motion")
    return _nice_scale(max(peaks))


def _scale_of(moment_scale: float | None, peak: float) -> float:
    return _nice_scale(peak) if moment_scale is None else _inputs.moment_scale(moment_scale)


def _key(vis: meshcat.Visualizer, scenes: Sequence[Scene], tf: NDArray[np.float64],
         tracks: Sequence[tuple[NDArray[np.float64], NDArray[np.float64]]], fps: float, play: bool,
         poses: NDArray[np.float64] | None = None) -> meshcat.animation.Animation:
    """Draw each arm's tip path and first frame, then key every arm at the frame times ``tf`` on one clock.

    ``poses``: one arm's floating base pose (x, y, theta) at the frame times, (K, 3), as drawn (exaggerated), or
    None for a fixed base; the tip path is then drawn where the moving base puts it.
    """
    for scene, (q, n) in zip(scenes, tracks, strict=True):
        tips = np.array([scene.end_effector(qk) for qk in q]).T
        if poses is not None:
            c, sn = np.cos(poses[:, 2]), np.sin(poses[:, 2])
            tips = np.array([poses[:, 0] + c * tips[0] - sn * tips[1], poses[:, 1] + sn * tips[0] + c * tips[1],
                             tips[2]])
        scene.draw_path(tips)
        ee = scene.place(q[0])
        if poses is not None:
            scene.place_base(poses[0], tip=ee)
        scene.show_moment(n[0])
    anim = meshcat.animation.Animation(default_framerate=fps)
    for k, tk in enumerate(tf):
        # frame numbers at fps: the final pose, off the grid, keys its own time
        with anim.at_frame(vis, tk * fps if k == len(tf) - 1 else k) as frame:
            for scene, (q, n) in zip(scenes, tracks, strict=True):
                ee = scene.place(q[k], into=frame)
                scene.show_moment(n[k], into=frame)
                if poses is not None:
                    scene.place_base(poses[k], into=frame, tip=ee)
    if play:
        vis.set_animation(anim, play=True, repetitions=1)
    return anim


def base_exaggeration(base_pose: ArrayLike) -> float:
    """Return the factor a floating base's pose is drawn magnified by: the power of ten that makes its peak
    attitude at least :data:`SHOWN_ATTITUDE` rad (at most :data:`MAX_EXAGGERATION`), 1 if it already is or if the
    base does not turn (peak below 1e-9 rad: nothing to magnify).

    Raises:
        ViewerError: Not finite (N, 3) poses.
    """
    pose = _base_pose(base_pose)
    peak = float(np.abs(pose[:, 2]).max())
    if peak >= SHOWN_ATTITUDE or peak < 1e-9:
        return 1.0
    return float(min(10.0 ** math.ceil(math.log10(SHOWN_ATTITUDE / peak)), MAX_EXAGGERATION))


def _base_pose(base_pose: ArrayLike, n: int | None = None) -> NDArray[np.float64]:
    """Check floating base poses: finite (N, 3) [m, m, rad] (N = ``n`` if given)."""
    pose = np.asarray(_inputs.real_array(base_pose, "base_pose", "m, m, rad", 1e6), dtype=float)
    if pose.ndim != 2 or pose.shape[1] != 3 or len(pose) == 0 or (n is not None and len(pose) != n):
        raise ViewerError(f"base_pose must be (N, 3) poses (x, y, theta) [m, m, rad], one per sample"
                          f"{f' ({n})' if n is not None else ''}")
    return pose


def animation(vis: meshcat.Visualizer, robot: Arm | Robot, times: ArrayLike, qs: ArrayLike,
              base_moment: ArrayLike, fps: float = 30, *, play: bool = True, moment_scale: float | None = None,
              title: str = "", base_pose: ArrayLike | None = None, exaggeration: float | None = None,
              base_cm: ArrayLike = (0.0, 0.0)) -> meshcat.animation.Animation:
    """Draw the robot and build a real-time animation of a motion.

    Redraws the scene (a :class:`~zrm_pin.show.scene.Scene` framed on the whole motion, with the end
    effector's path as a magenta line and, above the arm, the title and the peak base moment of the
    samples given), then samples the motion at ``fps`` frames per second of real time (linear
    interpolation in time) and keys every link's pose (Pinocchio's ``MeshcatVisualizer.display``
    writing into the frame), the end effector and the base-moment bar.

    Args:
        vis: A meshcat visualizer (``LoopbackServer().visualizer()``).
        robot: A :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot`.
        times: Sample times, strictly increasing [s].
        qs: Absolute angles (N, 3) [rad].
        base_moment: z moment on the base at each sample (N,) [N m].
        fps: Frames per second of the animation.
        play: Also send it to ``vis`` (``vis.set_animation``), which plays it once
            in real time and holds the last frame.
        moment_scale: Moment at the bar's end tick [N m] (larger moments clip there); give several
            motions one scale (:func:`shared_moment_scale`) to compare their bars. Default the
            smallest 1/2/5 x 10^k at or above this motion's peak (at least :data:`MIN_MOMENT_SCALE`).
        title: The motion's name, drawn above the arm with its peak moment.
        base_pose: A floating base's pose ``(x, y, theta)`` at each sample (N, 3) [m, m, rad]
            (``SimulationResult.base_pose``): the base body (a grey square at ``base_cm`` [m]) and the arm on it
            are drawn there, the pose magnified by ``exaggeration`` (default :func:`base_exaggeration`), and the
            caption says by how much and the peak attitude. None: a fixed base.

    Returns:
        The ``meshcat.animation.Animation``.

    Raises:
        ViewerError: Inconsistent or non-finite inputs.
    """
    name = _title(title)
    tf, q, n = _trajectory(times, qs, base_moment, fps)
    t, _, moments = _checked(times, qs, base_moment)
    peak = _peak(moments)
    caption = _caption(name, peak)
    poses = None
    if base_pose is not None:
        pose = _base_pose(base_pose, len(t))
        factor = base_exaggeration(pose) if exaggeration is None else positive(exaggeration, "exaggeration", "-",
                                                                                 ViewerError)
        poses = factor * np.column_stack([np.interp(tf, t - t[0], pose[:, j]) for j in range(3)])
        caption += f"; base turns {float(np.abs(pose[:, 2]).max()):.3g} rad, drawn x{factor:g}"
    scene = Scene(vis, robot, q, _scale_of(moment_scale, peak), caption=caption)
    if poses is not None:
        scene.draw_spacecraft(base_cm)
    return _key(vis, [scene], tf, [(q, n)], _fps(fps), play, poses)


def _motions(motions: object) -> list[tuple[str, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]]:
    """Check a comparison's motions: name -> (times [s], qs [rad], base_moment [N m]), two to MAX_COMPARED."""
    if not isinstance(motions, Mapping):
        raise ViewerError("motions must map each motion's name to (times, qs, base_moment)")
    if not 2 <= len(motions) <= MAX_COMPARED:
        raise ViewerError(f"give 2 to {MAX_COMPARED} motions to compare, got {len(motions)}")
    checked = []
    for name, motion in motions.items():
        label = _title(name, "a motion's name")
        if not (isinstance(motion, Sequence) and len(motion) == 3):
            raise ViewerError(f"motion {shown(label)} must be (times, qs, base_moment) in s, rad, N m")
        checked.append((label, *_checked(*motion)))
    return checked


def comparison_animation(vis: meshcat.Visualizer, robot: Arm | Robot,
                         motions: Mapping[str, tuple[ArrayLike, ArrayLike, ArrayLike]], fps: float = 30, *,
                         play: bool = True, moment_scale: float | None = None) -> meshcat.animation.Animation:
    """Draw one arm per motion side by side and animate them in step, on one clock and one moment scale.

    The arms stand left to right in the order of ``motions`` (see
    :func:`~zrm_pin.show.scene.draw_side_by_side`), each with its tip path, its own moment bar and,
    above it, its name and peak base moment. Every arm is keyed at the same frame times, from 0 to
    the longest motion's duration (a shorter motion holds its last pose); each motion's clock
    starts at its first sample.

    Args:
        vis: A meshcat visualizer (``LoopbackServer().visualizer()``).
        robot: A :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot`.
        motions: Name -> (times [s], qs (N, 3) [rad], base_moment (N,) [N m]), two to :data:`MAX_COMPARED`.
        fps: Frames per second of the animation.
        play: Also send it to ``vis``, which plays it once.
        moment_scale: Moment at every bar's end tick [N m]; default :func:`shared_moment_scale` of the motions.

    Returns:
        The ``meshcat.animation.Animation``.

    Raises:
        ViewerError: Bad or inconsistent inputs.
    """
    rate = _fps(fps)
    checked = _motions(motions)
    peaks = [_peak(n) for _, _, _, n in checked]
    scale = _scale_of(moment_scale, max(peaks))
    tf = _frame_times(max(float(t[-1]) for _, t, _, _ in checked), rate, arms=len(checked))
    tracks = [_resample(t, q, n, tf) for _, t, q, n in checked]
    scenes = draw_side_by_side(vis, robot, [q for q, _ in tracks], scale,
                               [_caption(name, peak) for (name, *_), peak in zip(checked, peaks, strict=True)])
    return _key(vis, scenes, tf, tracks, rate, play)


# -- export -------------------------------------------------------------------

#: The line of meshcat's static page after which :func:`_add_time_hook` goes.
_VIEWER_LINE = 'var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));'

#: How meshcat's static page starts each scene command.
_COMMAND_START = 'fetch("data:application/octet-binary;base64,'

#: Script run after all scene commands: with ``#t=<seconds>`` in the URL, pause there.
_TIME_HOOK = """
(function () {
    var match = /(?:^#|&)t=([0-9.eE+-]+)/.exec(window.location.hash);
    if (!match) { return; }
    var t = parseFloat(match[1]), total = %d, done = 0;
    var handle = viewer.handle_command_bytearray.bind(viewer);
    viewer.handle_command_bytearray = function (bytes) {
        handle(bytes);
        done += 1;
        if (done === total) {
            var a = viewer.animator;
            a.reset(); a.pause(); a.seek(t); a.display_progress(t);
            document.title = document.title + " (t = " + t + " s)";
        }
    };
})();
"""

#: Style of the text box in a page's top left corner.
_HEADER_STYLE = ("position: fixed; top: 6px; left: 8px; z-index: 10; max-width: 62vw; padding: 4px 8px; "
                 "background: rgba(255, 255, 255, 0.88); color: #222; font: 13px/1.45 sans-serif; "
                 "pointer-events: none")


def _add_time_hook(page: str) -> str:
    """Let ``page.html#t=0.75`` open the motion paused at 0.75 s (no-op if meshcat's page changed)."""
    count = page.count(_COMMAND_START)
    if count == 0 or page.count(_VIEWER_LINE) != 1:
        return page
    return page.replace(_VIEWER_LINE, _VIEWER_LINE + _TIME_HOOK % count)


def _add_header(page: str, title: str, peaks: Sequence[tuple[str, float]], scale: float) -> str:
    """Give the page its title and, in its top left corner, the motions' names and peak moments as text.

    One motion: the title and its peak on one line; several: the title, then each motion's peak.
    Each peak is also a ``data-peak-moment`` attribute (full precision [N m]) of its ``zrm-motion`` span.
    """
    spans = [f'<span class="zrm-motion" data-name="{escape(name)}" data-peak-moment="{peak!r}">'
             f"{escape(name)} {peak:.3g} N m</span>" for name, peak in peaks]
    if len(peaks) == 1:
        first = (f'<b>{escape(title)}</b>: peak base moment |n_z| = <span class="zrm-motion" '
                 f'data-name="{escape(peaks[0][0])}" data-peak-moment="{peaks[0][1]!r}">{peaks[0][1]:.3g} N m</span>')
    else:
        first = f"<b>{escape(title)}</b><br>peak base moment |n_z|: " + ", ".join(spans)
    header = (f'<div id="zrm-header" style="{_HEADER_STYLE}">{first}<br>'
              f'<span data-moment-scale="{scale!r}">red bar: base moment, end tick \u00b1{scale:.3g} N m'
              "</span>; the time bar at the bottom plays, pauses and scrubs the motion</div>")
    page, titled = re.subn(r"<title>.*?</title>", lambda _: f"<title>{escape(title)}</title>", page, count=1)
    if not titled:
        header = f"<title>{escape(title)}</title>" + header
    page, placed = re.subn(r"<body[^>]*>", lambda m: m.group(0) + header, page, count=1)
    return with_time_bar(page if placed else header + page)


def _render(draw: Callable[[meshcat.Visualizer], Any]) -> str:
    """Draw into a fresh loopback server's scene and return meshcat's static page of it (no server left)."""
    with LoopbackServer() as server:
        vis = server.visualizer()
        draw(vis)
        return _add_time_hook(vis.static_html())


def _static_page(robot: Arm | Robot, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float,
                 title: str, moment_scale: float | None, base_pose: ArrayLike | None = None,
                 exaggeration: float | None = None, base_cm: ArrayLike = (0.0, 0.0)) -> str:
    robot = _inputs.robot_of(robot)  # fail on bad input before starting a server
    name = _title(title)
    _trajectory(times, qs, base_moment, fps)
    moments = _checked(times, qs, base_moment)[2]
    peak = _peak(moments)
    scale = _scale_of(moment_scale, peak)
    if base_pose is not None:
        _base_pose(base_pose, len(moments))
    page = _render(lambda vis: animation(vis, robot, times, qs, base_moment, fps, moment_scale=scale, title=name,
                                         base_pose=base_pose, exaggeration=exaggeration, base_cm=base_cm))
    return _add_header(page, name or "zrm motion", [(name or "motion", peak)], scale)


def export_html(path: str | os.PathLike[str], robot: Arm | Robot, times: ArrayLike, qs: ArrayLike,
                base_moment: ArrayLike, fps: float = 30, *, title: str = "",
                moment_scale: float | None = None, base_pose: ArrayLike | None = None,
                exaggeration: float | None = None, base_cm: ArrayLike = (0.0, 0.0)) -> Path:
    """Write a self-contained HTML page that plays the motion, with no server left running.

    The page (about 1 MB: meshcat's viewer and the scene) opens from a
    ``file://`` URL and plays the animation once on load; the time bar across
    its bottom (shown at once) plays, pauses and scrubs it and shows the time
    in seconds (meshcat's own controls, top right, do too). A loopback server
    runs only while the scene is drawn, and is stopped before the page is
    written. Its browser title is ``title``, and
    its top left corner says, as text, which motion it is, its peak base moment
    and the bar's scale. Opened as ``motion.html#t=0.75`` it shows the motion
    paused at 0.75 s instead (handy for screenshots). The file is written
    atomically: to a temporary file in the same folder, then renamed over ``path``.

    Args:
        path: Output file.
        robot: A :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot`.
        times: Sample times [s].
        qs: Absolute angles (N, 3) [rad].
        base_moment: z moment on the base (N,) [N m].
        fps: Frames per second of the animation.
        title: The motion's name (page title, caption above the arm).
        moment_scale: Moment at the bar's end tick [N m] (see :func:`animation`); pass one
            :func:`shared_moment_scale` to the pages of several motions so that their bars compare.
        base_pose, exaggeration, base_cm: A floating base's poses, drawn magnified (see :func:`animation`).

    Returns:
        The path written.

    Raises:
        ViewerError: The folder does not exist or cannot be written, or bad inputs.
    """
    out = check_writable(path)
    return write_atomic(out, _static_page(robot, times, qs, base_moment, fps, title, moment_scale, base_pose,
                                          exaggeration, base_cm))


def export_comparison_html(path: str | os.PathLike[str], robot: Arm | Robot,
                           motions: Mapping[str, tuple[ArrayLike, ArrayLike, ArrayLike]], fps: float = 30, *,
                           title: str = "", moment_scale: float | None = None) -> Path:
    """Write a self-contained page that plays two or more motions side by side, in step.

    One arm per motion, left to right in the order of ``motions``, each with its own moment bar and
    its name and peak moment above it, all bars on one scale, all arms on one clock (see
    :func:`comparison_animation`). The page's top left corner lists the motions and their peak
    moments as text; ``#t=<seconds>`` and the atomic write work as for :func:`export_html`.

    Args:
        path: Output file.
        robot: A :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot`.
        motions: Name -> (times [s], qs (N, 3) [rad], base_moment (N,) [N m]), two to :data:`MAX_COMPARED`.
        fps: Frames per second of the animation.
        title: Page title; default the names joined by "vs".
        moment_scale: Moment at every bar's end tick [N m]; default :func:`shared_moment_scale` of the motions.

    Returns:
        The path written.

    Raises:
        ViewerError: The folder does not exist or cannot be written, or bad inputs.
    """
    out = check_writable(path)
    robot = _inputs.robot_of(robot)
    rate = _fps(fps)
    checked = _motions(motions)
    peaks = [(name, _peak(n)) for name, _, _, n in checked]
    scale = _scale_of(moment_scale, max(p for _, p in peaks))
    heading = _title(title) or " vs ".join(name for name, _ in peaks)
    page = _render(lambda vis: comparison_animation(vis, robot, motions, rate, moment_scale=scale))
    return write_atomic(out, _add_header(page, heading, peaks, scale))


def notebook_html(robot: Arm | Robot, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float = 30,
                  height: int = 480, *, title: str = "", moment_scale: float | None = None) -> str:
    """Return HTML that shows the animation inline in Jupyter, with no server left running.

    The static page of :func:`export_html` goes into an ``<iframe srcdoc>``;
    display it with ``IPython.display.HTML(notebook_html(...))``.

    Args:
        robot: A :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot`.
        times: Sample times [s].
        qs: Absolute angles (N, 3) [rad].
        base_moment: z moment on the base (N,) [N m].
        fps: Frames per second of the animation.
        height: Height of the frame [px].
        title: The motion's name.
        moment_scale: Moment at the bar's end tick [N m] (see :func:`animation`).
    """
    if not (isinstance(height, int) and 50 <= height <= 5000):
        raise ViewerError(f"height must be an integer number of pixels in 50..5000, got {shown(height)}")
    page = _static_page(robot, times, qs, base_moment, fps, title, moment_scale)
    return (f'<div style="height: {height}px; width: 100%; overflow: hidden; resize: both">'
            f'<iframe srcdoc="{escape(page, quote=True)}" title="{escape(_title(title) or "zrm motion")}" '
            'style="width: 100%; height: 100%; border: none"></iframe></div>')


def show(robot: Arm | Robot, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, port: int | None = None,
         html: str | os.PathLike[str] | None = None, block: bool = True, fps: float = 30, *, title: str = "",
         moment_scale: float | None = None, base_pose: ArrayLike | None = None,
         exaggeration: float | None = None, base_cm: ArrayLike = (0.0, 0.0),
         announce: bool = True) -> LoopbackServer | None:
    """Serve the animated motion on 127.0.0.1 and print its URL.

    The live page shows the title and the peak base moment above the arm (meshcat's own page keeps
    its browser title) and the time bar (see :data:`~zrm_pin.show._bridge.TIME_BAR`); the page written to
    ``html`` carries them as text too. The line printed says what holds for the mode: blocking, open the
    URL and Ctrl-C to stop; not blocking, the URL serves until the server returned is closed.

    Args:
        robot: A :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot`.
        times: Sample times [s].
        qs: Absolute angles (N, 3) [rad].
        base_moment: z moment on the base (N,) [N m].
        port: HTTP port; None picks a free one (a busy port is a :class:`ViewerError`).
        html: If given, also write the static page there (see :func:`export_html`).
        block: Wait until Ctrl-C (or the server dies), then shut the server down.
        fps: Frames per second of the animation.
        title: The motion's name.
        moment_scale: Moment at the bar's end tick [N m] (see :func:`animation`).
        base_pose, exaggeration, base_cm: A floating base's poses, drawn magnified (see :func:`animation`).
        announce: Print the line with the URL.

    Returns:
        None if ``block``; else the running server, which the caller must close.

    Raises:
        ViewerError: Bad inputs, a busy port, or the server died while blocking.
    """
    robot = _inputs.robot_of(robot)
    name = _title(title)
    _trajectory(times, qs, base_moment, fps)
    peak = _peak(_checked(times, qs, base_moment)[2])
    scale = _scale_of(moment_scale, peak)
    if html is not None:
        check_writable(html)
    server = LoopbackServer(port)
    try:
        vis = server.visualizer()
        animation(vis, robot, times, qs, base_moment, fps, moment_scale=scale, title=name, base_pose=base_pose,
                  exaggeration=exaggeration, base_cm=base_cm)
        if html is not None:
            page = _add_time_hook(vis.static_html())
            write_atomic(html, _add_header(page, name or "zrm motion", [(name or "motion", peak)], scale))
        what = f"{name}: " if name else ""
        stop = "Ctrl-C to stop" if block else "it serves until the server returned is closed"
        if announce:
            print(f"zrm viewer: {what}open {server.web_url} (only from this machine); {stop}", flush=True)
        if not block:
            return server
        with _interrupt_is_stop() as stopped:
            while server.running:
                time.sleep(0.2)
        if not stopped:
            raise ViewerError(f"the meshcat server (pid {server.pid}) exited unexpectedly; run show() again")
    except BaseException:
        server.close()
        raise
    server.close()
    return None


class _Flag:
    """A truth value set inside a ``with`` block."""

    def __init__(self) -> None:
        self.value = False

    def __bool__(self) -> bool:
        return self.value


@contextlib.contextmanager
def _interrupt_is_stop() -> Iterator[_Flag]:
    """Turn Ctrl-C (and SIGTERM) into a clean end of the block; the flag says it happened.

    SIGTERM is taken over only while it has its default action: a caller that handles it (the ``zrm``
    command ends with its own status) keeps its handler.
    """
    stopped = _Flag()
    old = signal.getsignal(signal.SIGTERM)

    def on_term(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    if old is signal.SIG_DFL:
        with contextlib.suppress(ValueError):  # not the main thread: leave SIGTERM alone
            signal.signal(signal.SIGTERM, on_term)
    try:
        yield stopped
    except KeyboardInterrupt as exc:
        if type(exc) is not KeyboardInterrupt:  # a caller's own interrupt (the zrm command's): it reports it
            raise
        stopped.value = True
        print("zrm viewer: stopped", flush=True)
    finally:
        with contextlib.suppress(ValueError, TypeError):
            signal.signal(signal.SIGTERM, old)
