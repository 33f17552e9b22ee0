"""The manipulator's motion live in a browser: served by meshcat on 127.0.0.1 until Ctrl-C.

:func:`show` keys the motion into a loopback server's scene (:mod:`zrm_pin.show.animate`) and prints its
URL; the server is :class:`~zrm_pin.show.server.LoopbackServer`, bound to 127.0.0.1 only, and none is left
running. The live page shows the motion's name and peak base moment [N m] above the arm and a time bar
across its bottom (:data:`~zrm_pin.show._bridge.TIME_BAR`): play/pause, a slider over the motion and the
time in seconds; it can also be written as a static page (``html=``, see :mod:`zrm_pin.show.pages`).

This module also gives the viewer's other names, from their homes: the animations of
:mod:`zrm_pin.show.animate` (:func:`animation`, :func:`comparison_animation`, :func:`shared_moment_scale`,
:func:`base_exaggeration`), the pages of :mod:`zrm_pin.show.pages` (:func:`export_html`,
:func:`export_comparison_html`, :func:`notebook_html`) and the scene's drawing of
:mod:`zrm_pin.show.scene`.

The public functions take an :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`) and unwrap it
once (:func:`zrm_pin.show._inputs.robot_of`); what they call takes the Robot.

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
import os
import signal
import time
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

from numpy.typing import ArrayLike

from ..errors import ViewerError
from ..files import check_writable, write_atomic
from . import _inputs
from .animate import (
    MAX_COMPARED,
    MAX_EXAGGERATION,
    MAX_FRAMES,
    MAX_TIME,
    MAX_TITLE,
    MIN_MOMENT_SCALE,
    SHOWN_ATTITUDE,
    animation,
    base_exaggeration,
    comparison_animation,
    motion_heading,
    shared_moment_scale,
)
from .pages import export_comparison_html, export_html, motion_page, notebook_html
from .scene import (
    AXIS_COLOUR,
    BAR_COLOUR,
    DEFAULT_Q,
    EE_COLOUR,
    FOV_DEG,
    PATH_COLOUR,
    ROOT,
    TRACK_COLOUR,
    draw_robot,
    set_base_moment,
    set_configuration,
)
from .server import LoopbackServer

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.robot import Robot

__all__ = [
    "AXIS_COLOUR",
    "BAR_COLOUR",
    "DEFAULT_Q",
    "EE_COLOUR",
    "FOV_DEG",
    "MAX_COMPARED",
    "MAX_EXAGGERATION",
    "MAX_FRAMES",
    "MAX_TIME",
    "MAX_TITLE",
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


def show(arm: Arm | Robot, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, port: int | None = None,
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
        arm: The :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`).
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
    robot = _inputs.robot_of(arm)  # fail on bad input before starting a server
    name, peak, scale = motion_heading(times, qs, base_moment, fps, title, moment_scale)
    if html is not None:
        check_writable(html)
    server = LoopbackServer(port)
    try:
        vis = server.visualizer()
        animation(vis, robot, times, qs, base_moment, fps, moment_scale=scale, title=name, base_pose=base_pose,
                  exaggeration=exaggeration, base_cm=base_cm)
        if html is not None:
            write_atomic(html, motion_page(vis.static_html(), name, peak, scale))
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
