"""The manipulator's motion in meshcat: animation, static HTML, notebooks and a live viewer.

:mod:`zrm_pin.show.scene` draws the arm (links through Pinocchio's MeshcatVisualizer, our overlay and
camera: x to the right, y up, the base-moment bar below the arm); this module turns a motion into a
``meshcat.animation`` (every link, the end effector and the bar keyed in real time), writes it as a
self-contained page (:func:`export_html`, with a ``#t=<seconds>`` hook for stills), embeds that page
in a notebook (:func:`notebook_html`) or serves it live (:func:`show`). The server is
:class:`~zrm_pin.show.server.LoopbackServer`, bound to 127.0.0.1 only, and none is left running.

Every function takes a :class:`~zrm_pin.arm.Arm` or its :class:`~zrm_pin.model.robot.Robot`.

Typical use::

    from zrm_pin import Arm
    from zrm_pin.show import viewer

    arm = Arm.exact()
    viewer.export_html("motion.html", arm, times, qs, base_moment)   # no server needed to view
    viewer.show(arm, times, qs, base_moment)                         # live, until Ctrl-C

Units: times [s], angles [rad], lengths [m], moments [N m].
"""

from __future__ import annotations

import contextlib
import os
import signal
import time
from collections.abc import Iterator
from html import escape
from pathlib import Path
from typing import Any

import meshcat
import meshcat.animation
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..arm import Arm
from ..errors import ViewerError
from ..files import check_writable, write_atomic
from ..model.robot import Robot
from . import _inputs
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
    "MIN_MOMENT_SCALE",
    "PATH_COLOUR",
    "ROOT",
    "TRACK_COLOUR",
    "LoopbackServer",
    "animation",
    "draw_robot",
    "export_html",
    "notebook_html",
    "set_base_moment",
    "set_configuration",
    "show",
]

#: Smallest scale of the moment bar [N m], so that round-off (a reactionless
#: motion gives |n_z| ~ 1e-12 N m) is not blown up to a full bar.
MIN_MOMENT_SCALE = 1e-3

#: Most frames an animation may have (at 30 fps: 55 min).
MAX_FRAMES = 100_000

# -- animation ----------------------------------------------------------------


def _nice_scale(peak: float) -> float:
    """Return the smallest of 1, 2, 5 x 10^k at or above ``peak`` (at least MIN_MOMENT_SCALE) [N m]."""
    peak = max(float(peak), MIN_MOMENT_SCALE)
    k = np.floor(np.log10(peak))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10**k >= peak * (1 - 1e-12):
            return float(m * 10**k)
    return float(10 ** (k + 1))  # pragma: no cover


def _trajectory(times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Check a trajectory and resample it at ``fps`` from its first time (real time).

    Returns:
        Frame times from 0 [s], angles (K, 3) [rad] (unwrapped) and base moments (K,) [N m]; the last
        frame is the last sample exactly, even off the ``1 / fps`` grid.
    """
    try:
        fps = float(fps)
    except (TypeError, ValueError):
        raise ViewerError(f"fps {fps!r} is not a number; give frames per second, e.g. 30") from None
    if not (np.isfinite(fps) and 1 <= fps <= 240):
        raise ViewerError(f"fps {fps!r} is out of range; give 1 to 240 frames per second")
    try:
        t = np.asarray(times, dtype=float).reshape(-1)
        n = np.asarray(base_moment, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ViewerError("times and base_moment must be arrays of numbers (s, N m)") from None
    q = _inputs.configurations(qs, "qs")
    if not (t.shape[0] == q.shape[0] == n.shape[0]):
        raise ViewerError(f"times ({t.shape[0]}), qs ({q.shape[0]}) and base_moment ({n.shape[0]}) "
                          "must have the same number of samples")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(n))):
        raise ViewerError("times or base_moment hold NaN or infinite values; give finite numbers")
    if t.shape[0] > 1 and not np.all(np.diff(t) > 0):
        raise ViewerError("times must be strictly increasing (seconds)")
    q = np.unwrap(q, axis=0)
    count = int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
    if count > MAX_FRAMES:
        raise ViewerError(f"the animation would have {count} frames; lower fps or shorten the motion")
    tf = t[0] + np.arange(count) / fps
    qf = np.column_stack([np.interp(tf, t, q[:, j]) for j in range(3)])
    nf = np.interp(tf, t, n)
    if count > 1 and tf[-1] < t[-1] - 1e-9:  # keep the final pose exactly
        tf, qf, nf = np.append(tf, t[-1]), np.vstack([qf, q[-1]]), np.append(nf, n[-1])
    return tf - t[0], qf, nf


def animation(vis: meshcat.Visualizer, robot: Arm | Robot, times: ArrayLike, qs: ArrayLike,
              base_moment: ArrayLike, fps: float = 30, *, play: bool = True, moment_scale: float | None = None
              ) -> meshcat.animation.Animation:
    """Draw the robot and build a real-time animation of a motion.

    Redraws the scene (a :class:`~zrm_pin.show.scene.Scene` framed on the whole motion, with the end
    effector's path as a magenta line), then samples the motion at ``fps`` frames per second of real
    time (linear interpolation in time) and keys every link's pose (Pinocchio's
    ``MeshcatVisualizer.display`` writing into the frame), the end effector and the base-moment bar.

    Args:
        vis: A meshcat visualizer (``LoopbackServer().visualizer()``).
        robot: A :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot`.
        times: Sample times, strictly increasing [s].
        qs: Absolute angles (N, 3) [rad].
        base_moment: z moment on the base at each sample (N,) [N m].
        fps: Frames per second of the animation.
        play: Also send it to ``vis`` (``vis.set_animation``), which plays it once
            in real time and holds the last frame.
        moment_scale: Moment of a full bar [N m]; default the smallest 1/2/5 x 10^k
            at or above the peak (at least :data:`MIN_MOMENT_SCALE`).

    Returns:
        The ``meshcat.animation.Animation``.

    Raises:
        ViewerError: Inconsistent or non-finite inputs.
    """
    t, q, n = _trajectory(times, qs, base_moment, fps)
    scale = _nice_scale(np.abs(n).max()) if moment_scale is None else _inputs.moment_scale(moment_scale)
    scene = Scene(vis, robot, q, scale)
    scene.draw_path(np.array([scene.end_effector(qk) for qk in q]).T)
    scene.place(q[0])
    scene.show_moment(n[0])
    anim = meshcat.animation.Animation(default_framerate=fps)
    for k, (tk, qk, nk) in enumerate(zip(t, q, n, strict=True)):
        # frame numbers at fps: the final pose, off the grid, keys its own time
        with anim.at_frame(vis, tk * fps if k == len(t) - 1 else k) as frame:
            scene.place(qk, into=frame)
            scene.show_moment(nk, into=frame)
    if play:
        vis.set_animation(anim, play=True, repetitions=1)
    return anim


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
            document.title = "MeshCat zrm t=" + t;
        }
    };
})();
"""


def _add_time_hook(page: str) -> str:
    """Let ``page.html#t=0.75`` open the motion paused at 0.75 s (no-op if meshcat's page changed)."""
    count = page.count(_COMMAND_START)
    if count == 0 or page.count(_VIEWER_LINE) != 1:
        return page
    return page.replace(_VIEWER_LINE, _VIEWER_LINE + _TIME_HOOK % count)


def _static_page(robot: Arm | Robot, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float) -> str:
    robot = _inputs.robot_of(robot)  # fail on bad input before starting a server
    _trajectory(times, qs, base_moment, fps)
    with LoopbackServer() as server:
        vis = server.visualizer()
        animation(vis, robot, times, qs, base_moment, fps)
        return _add_time_hook(vis.static_html())


def export_html(path: str | os.PathLike[str], robot: Arm | Robot, times: ArrayLike, qs: ArrayLike,
                base_moment: ArrayLike, fps: float = 30) -> Path:
    """Write a self-contained HTML page that plays the motion, with no server needed.

    The page (about 1 MB: meshcat's viewer and the scene) opens from a
    ``file://`` URL and plays the animation once on load; meshcat's controls
    (top right) replay, pause and scrub it. Opened as ``motion.html#t=0.75``
    it shows the motion paused at 0.75 s instead (handy for screenshots). The
    file is written atomically: to a temporary file in the same folder, then
    renamed over ``path``.

    Args:
        path: Output file.
        robot: A :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot`.
        times: Sample times [s].
        qs: Absolute angles (N, 3) [rad].
        base_moment: z moment on the base (N,) [N m].
        fps: Frames per second of the animation.

    Returns:
        The path written.

    Raises:
        ViewerError: The folder does not exist or cannot be written, or bad inputs.
    """
    out = check_writable(path)
    return write_atomic(out, _static_page(robot, times, qs, base_moment, fps))


def notebook_html(robot: Arm | Robot, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float = 30,
                  height: int = 480) -> str:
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
    """
    if not (isinstance(height, int) and 50 <= height <= 5000):
        raise ViewerError(f"height {height!r} must be an integer number of pixels in 50..5000")
    page = _static_page(robot, times, qs, base_moment, fps)
    return (f'<div style="height: {height}px; width: 100%; overflow: hidden; resize: both">'
            f'<iframe srcdoc="{escape(page, quote=True)}" style="width: 100%; height: 100%; border: none">'
            "</iframe></div>")


def show(robot: Arm | Robot, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, port: int | None = None,
         html: str | os.PathLike[str] | None = None, block: bool = True, fps: float = 30) -> LoopbackServer | None:
    """Serve the animated motion on 127.0.0.1 and print its URL.

    Args:
        robot: A :class:`~zrm_pin.arm.Arm` or a :class:`~zrm_pin.model.robot.Robot`.
        times: Sample times [s].
        qs: Absolute angles (N, 3) [rad].
        base_moment: z moment on the base (N,) [N m].
        port: HTTP port; None picks a free one (a busy port is a :class:`ViewerError`).
        html: If given, also write the static page there (see :func:`export_html`).
        block: Wait until Ctrl-C (or the server dies), then shut the server down.
        fps: Frames per second of the animation.

    Returns:
        None if ``block``; else the running server, which the caller must close.

    Raises:
        ViewerError: Bad inputs, a busy port, or the server died while blocking.
    """
    robot = _inputs.robot_of(robot)
    _trajectory(times, qs, base_moment, fps)
    if html is not None:
        check_writable(html)
    server = LoopbackServer(port)
    try:
        vis = server.visualizer()
        animation(vis, robot, times, qs, base_moment, fps)
        if html is not None:
            write_atomic(html, _add_time_hook(vis.static_html()))
        print(f"zrm viewer: open {server.web_url} (only from this machine); Ctrl-C to stop", flush=True)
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
    """Turn Ctrl-C (and SIGTERM) into a clean end of the block; the flag says it happened."""
    stopped = _Flag()
    old = signal.getsignal(signal.SIGTERM)

    def on_term(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    with contextlib.suppress(ValueError):  # not the main thread: leave SIGTERM alone
        signal.signal(signal.SIGTERM, on_term)
    try:
        yield stopped
    except KeyboardInterrupt:
        stopped.value = True
        print("zrm viewer: stopped", flush=True)
    finally:
        with contextlib.suppress(ValueError, TypeError):
            signal.signal(signal.SIGTERM, old)
