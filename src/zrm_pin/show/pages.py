"""The manipulator's motion as a self-contained HTML page: one motion, a comparison, or a page in a notebook.

The motion is keyed by :mod:`zrm_pin.show.animate` into the scene of a loopback server
(:class:`~zrm_pin.show.server.LoopbackServer`, bound to 127.0.0.1 only, stopped before the page is written)
and written as meshcat's static page (:func:`export_html`), with a ``#t=<seconds>`` hook for stills; that
page can be embedded in a notebook (:func:`notebook_html`). Several motions play side by side, in step on
one clock, on one comparison page (:func:`export_comparison_html`).

Every page has its title and, as text in its top left corner, each motion's name and peak base moment
[N m] and the bar's scale, and a time bar across its bottom (:data:`~zrm_pin.show._bridge.TIME_BAR`):
play/pause, a slider over the motion and the time in seconds.

Typical use::

    from zrm_pin import Arm
    from zrm_pin.show import pages
    from zrm_pin.show.animate import shared_moment_scale

    arm = Arm.exact()
    pages.export_html("motion.html", arm, times, qs, base_moment, title="cartesian")  # no server left
    scale = shared_moment_scale([moment_a, moment_b])
    pages.export_comparison_html("both.html", arm, {"cartesian": (t_a, q_a, moment_a),
                                                    "reactionless": (t_b, q_b, moment_b)}, moment_scale=scale)

Units: times [s], angles [rad], lengths [m], moments [N m].
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Mapping, Sequence
from html import escape
from pathlib import Path
from typing import TYPE_CHECKING, Any

import meshcat
from numpy.typing import ArrayLike

from .._checks import shown
from ..errors import ViewerError
from ..files import check_writable, write_atomic
from . import _inputs
from ._bridge import with_time_bar
from .animate import animation, comparison_animation, comparison_heading, motion_heading
from .server import LoopbackServer

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.robot import Robot

__all__ = ["export_comparison_html", "export_html", "motion_page", "notebook_html"]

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


def motion_page(static_html: str, name: str, peak: float, scale: float) -> str:
    """Return the page of one motion from meshcat's static page of its scene: its ``#t=`` hook, header, time bar.

    Args:
        static_html: ``vis.static_html()`` of the scene the motion is keyed in.
        name: The motion's name ("" for none).
        peak: Its peak |n_z| [N m].
        scale: The bar's scale [N m].
    """
    return _add_header(_add_time_hook(static_html), name or "zrm motion", [(name or "motion", peak)], scale)


def _render(draw: Callable[[meshcat.Visualizer], Any]) -> str:
    """Draw into a fresh loopback server's scene and return meshcat's static page of it (no server left)."""
    with LoopbackServer() as server:
        vis = server.visualizer()
        draw(vis)
        return vis.static_html()


def _static_page(robot: Robot, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float,
                 title: str, moment_scale: float | None, base_pose: ArrayLike | None = None,
                 exaggeration: float | None = None, base_cm: ArrayLike = (0.0, 0.0)) -> tuple[str, str]:
    """Return the page of one motion of ``robot`` and the motion's name (checked before a server starts)."""
    name, peak, scale = motion_heading(times, qs, base_moment, fps, title, moment_scale, base_pose)
    page = _render(lambda vis: animation(vis, robot, times, qs, base_moment, fps, moment_scale=scale, title=name,
                                         base_pose=base_pose, exaggeration=exaggeration, base_cm=base_cm))
    return motion_page(page, name, peak, scale), name


def export_html(path: str | os.PathLike[str], arm: Arm | Robot, times: ArrayLike, qs: ArrayLike,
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
        arm: The :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`).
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
    robot = _inputs.robot_of(arm)  # fail on bad input before starting a server
    return write_atomic(out, _static_page(robot, times, qs, base_moment, fps, title, moment_scale, base_pose,
                                          exaggeration, base_cm)[0])


def export_comparison_html(path: str | os.PathLike[str], arm: Arm | Robot,
                           motions: Mapping[str, tuple[ArrayLike, ArrayLike, ArrayLike]], fps: float = 30, *,
                           title: str = "", moment_scale: float | None = None) -> Path:
    """Write a self-contained page that plays two or more motions side by side, in step.

    One arm per motion, left to right in the order of ``motions``, each with its own moment bar and
    its name and peak moment above it, all bars on one scale, all arms on one clock (see
    :func:`comparison_animation`). The page's top left corner lists the motions and their peak
    moments as text; ``#t=<seconds>`` and the atomic write work as for :func:`export_html`.

    Args:
        path: Output file.
        arm: The :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`).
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
    robot = _inputs.robot_of(arm)  # fail on bad input before starting a server
    heading, peaks, scale = comparison_heading(motions, fps, title, moment_scale)
    page = _render(lambda vis: comparison_animation(vis, robot, motions, fps, moment_scale=scale))
    return write_atomic(out, _add_header(_add_time_hook(page), heading, peaks, scale))


def notebook_html(arm: Arm | Robot, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float = 30,
                  height: int = 480, *, title: str = "", moment_scale: float | None = None) -> str:
    """Return HTML that shows the animation inline in Jupyter, with no server left running.

    The static page of :func:`export_html` goes into an ``<iframe srcdoc>``;
    display it with ``IPython.display.HTML(notebook_html(...))``.

    Args:
        arm: The :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`).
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
    page, name = _static_page(_inputs.robot_of(arm), times, qs, base_moment, fps, title, moment_scale)
    return (f'<div style="height: {height}px; width: 100%; overflow: hidden; resize: both">'
            f'<iframe srcdoc="{escape(page, quote=True)}" title="{escape(name or "zrm motion")}" '
            'style="width: 100%; height: 100%; border: none"></iframe></div>')
