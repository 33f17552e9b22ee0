"""Any arm read from its URDF, moving in a browser: meshcat on 127.0.0.1, or a self-contained page.

:func:`view_multibody` draws a :class:`~zrm_pin.multibody.body.Multibody` with Pinocchio's ``MeshcatVisualizer``
and keys its motion (full configurations over time) into the scene: on a floating base the base body turns and
moves with the free-flyer, as simulated (drawn to scale, not magnified). The arm is drawn with the URDF's visual
meshes where they load (``package://`` paths resolve under the URDF's own folders and under example-robot-data's
share folder), else with simple shapes: a sphere at each joint and a rod from each joint to the next and to each
link's frame. The server is :class:`~zrm_pin.show.server.LoopbackServer` (127.0.0.1 only); none is left running
after a page is written, after a ``block=False`` caller closes it, or after Ctrl-C.

Units: times [s], configurations as Pinocchio's (``q[:7]`` the base pose, position [m] and quaternion).
"""

from __future__ import annotations

import os
import time
import warnings
from html import escape
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import shown
from ..errors import ViewerError
from ..files import check_writable, write_atomic
from ..multibody.library import robots_folder
from ._bridge import with_time_bar
from .server import LoopbackServer

__all__ = ["MAX_FRAMES", "MESHES", "SIMPLE", "animate_multibody", "arm_geometry", "view_multibody"]

#: What :func:`arm_geometry` says when the URDF's meshes drew the arm.
MESHES = "the URDF's meshes"

#: The start of what it says when simple shapes did.
SIMPLE = "simple shapes"

#: The scene node the arm is drawn under.
_ROOT = "zrm_arm"

#: Colour of the simple shapes (RGBA).
_STICK_COLOUR = np.array([0.2, 0.45, 0.8, 1.0])

#: Largest number of animation frames.
MAX_FRAMES = 20_000


def _package_dirs(path: str) -> list[str]:
    """Where ``package://`` meshes are looked for: the URDF's folder and its parents, and example-robot-data's share
    folder when it is installed."""
    dirs: list[str] = []
    if path != "<string>":
        folder = Path(path).resolve().parent
        dirs += [str(p) for p in (folder, *list(folder.parents)[:4])]
    robots = robots_folder()
    return dirs + ([str(robots.parent.parent)] if robots is not None else [])


def _rod(direction: NDArray[np.float64]) -> pin.SE3:
    """A placement whose z axis points along ``direction``, centred on its middle (coal's cylinders are along z)."""
    length = float(np.linalg.norm(direction))
    z = direction / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return pin.SE3(np.column_stack((x, np.cross(z, x), z)), 0.5 * direction)


def _simple_geometry(body: Any) -> pin.GeometryModel:
    """Simple shapes for the arm: a sphere at each joint, a rod from each joint to its children and link frames."""
    import coal  # type: ignore[import-untyped]

    model = body.model
    span = [float(np.linalg.norm(model.jointPlacements[j].translation)) for j in range(2, model.njoints)]
    span += [float(np.linalg.norm(f.placement.translation)) for f in model.frames if f.type == pin.FrameType.BODY]
    radius = max(0.004, 0.06 * max(span, default=0.1))
    geom = pin.GeometryModel()

    def add(name: str, joint: int, shape: Any, placement: pin.SE3) -> None:
        obj = pin.GeometryObject(name, joint, placement, shape)
        obj.meshColor = _STICK_COLOUR
        geom.addGeometryObject(obj)

    for j in range(1, model.njoints):
        add(f"joint_{model.names[j]}", j, coal.Sphere(radius * (2.0 if j == 1 else 1.2)), pin.SE3.Identity())
        if j >= 2:
            d = model.jointPlacements[j].translation
            if np.linalg.norm(d) > 1e-9:
                add(f"rod_{model.names[j]}", int(model.parents[j]), coal.Cylinder(radius, float(np.linalg.norm(d))),
                    _rod(np.array(d)))
    for f in model.frames:
        d = f.placement.translation
        if f.type == pin.FrameType.BODY and f.parentJoint > 0 and np.linalg.norm(d) > 1e-9:
            add(f"link_{f.name}", int(f.parentJoint), coal.Cylinder(radius * 0.8, float(np.linalg.norm(d))),
                _rod(np.array(d)))
    return geom


def arm_geometry(body: Any) -> tuple[pin.GeometryModel, str]:
    """The arm's visual geometry and what draws it: the URDF's meshes (:data:`MESHES`) where they load, else
    simple shapes (:data:`SIMPLE`, with the reason)."""
    try:
        geom = pin.buildGeomFromUrdfString(body.model, body.urdf.xml, pin.GeometryType.VISUAL,
                                           package_dirs=_package_dirs(body.urdf.path))
    except (ValueError, RuntimeError) as exc:
        reason = " ".join(str(exc).split())[:160]
        return _simple_geometry(body), f"{SIMPLE} (the URDF's meshes did not load: {reason})"
    if geom.ngeoms == 0:
        return _simple_geometry(body), f"{SIMPLE} (the URDF has no visual geometry)"
    return geom, MESHES


def _draw(vis: Any, body: Any, q: NDArray[np.float64]) -> tuple[Any, str]:
    """Draw the arm into ``vis`` at ``q``; return Pinocchio's visualizer and what drew it."""
    from pinocchio.visualize import MeshcatVisualizer

    geom, how = arm_geometry(body)
    for attempt in range(2):
        viz = MeshcatVisualizer(body.model, None, geom)
        viz.initViewer(viewer=vis)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            viz.loadViewerModel(rootNodeName=_ROOT)
        skipped = [w for w in caught if issubclass(w.category, UserWarning)]
        if not skipped or attempt:
            break
        vis[_ROOT].delete()
        geom = _simple_geometry(body)
        how = f"{SIMPLE} (meshcat could not draw {len(skipped)} of the URDF's meshes)"
    viz.display(q)
    return viz, how


def _camera(vis: Any, body: Any, q: NDArray[np.float64]) -> None:
    """Look at the arm from its front, a little above, far enough to see it whole (three.js is Y-up)."""
    pin.framesForwardKinematics(body.model, body.data, q)
    reach = max((float(np.linalg.norm(f.translation)) for f in body.data.oMf), default=1.0)
    d = 2.5 * max(reach, 0.2)
    vis["/Cameras/default"].set_transform(np.eye(4))
    cam = vis["/Cameras/default/rotated/<object>"]
    cam.set_property("position", [d * 0.8, d * 0.6, d * 0.8])
    cam.set_property("near", 0.01)
    cam.set_property("far", 100.0)


def _animate(vis: Any, viz: Any, t: NDArray[np.float64], q: NDArray[np.float64], fps: float) -> Any:
    """Key the configurations ``q`` at times ``t`` into the scene's animation, ``fps`` frames per second; play it
    once and return it."""
    import meshcat.animation

    n = int(np.floor(float(t[-1] - t[0]) * fps)) + 1
    if n > MAX_FRAMES:
        raise ViewerError(f"the motion lasts {t[-1] - t[0]:g} s, {n} frames at {fps:g} fps, more than {MAX_FRAMES}; "
                          "show a shorter motion")
    anim = meshcat.animation.Animation(default_framerate=fps)
    times = np.r_[t[0] + np.arange(n) / fps, t[-1]] if t[0] + (n - 1) / fps < t[-1] else t[0] + np.arange(n) / fps
    for k, tk in enumerate(times):
        i = int(np.clip(np.searchsorted(t, tk), 0, len(t) - 1))
        with anim.at_frame(vis, (tk - t[0]) * fps if k == len(times) - 1 else k) as frame:
            viz.viewer = frame
            viz.display(q[i])
    viz.viewer = vis
    vis.set_animation(anim, play=True, repetitions=1)
    return anim


def animate_multibody(vis: Any, body: Any, t: ArrayLike, q: ArrayLike, fps: float = 30.0) -> tuple[Any, str]:
    """Draw the arm into the meshcat visualizer ``vis`` and key its motion; return the animation and what drew the
    arm (:data:`MESHES`, or :data:`SIMPLE` and why).

    Args:
        vis: A meshcat visualizer (of a :class:`~zrm_pin.show.server.LoopbackServer`).
        body: The arm (:class:`~zrm_pin.multibody.body.Multibody`).
        t: Sample times [s], (N,), increasing.
        q: Full configurations, (N, nq) (``q[:7]`` the base pose: a floating base turns with it).
        fps: Frames per second of the animation, 1 to 240.

    Raises:
        ViewerError: Bad samples or frame rate, or more than :data:`MAX_FRAMES` frames.
    """
    ts, qs = _samples(body, t, q, fps)
    viz, how = _draw(vis, body, qs[0])
    _camera(vis, body, qs[0])
    return _animate(vis, viz, ts, qs, fps), how


def _samples(body: Any, t: ArrayLike, q: ArrayLike, fps: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Check a motion's samples and frame rate; return them as arrays."""
    ts = np.asarray(t, dtype=np.float64).reshape(-1)
    qs = np.asarray(q, dtype=np.float64)
    if qs.ndim != 2 or qs.shape != (len(ts), body.model.nq) or len(ts) < 1 or not np.all(np.isfinite(qs)) \
            or not np.all(np.isfinite(ts)) or np.any(np.diff(ts) <= 0):
        raise ViewerError(f"the motion's samples must be increasing times and one configuration of "
                          f"{body.model.nq} values each; got times of shape {ts.shape} and q of shape {qs.shape}")
    if not (np.isfinite(fps) and 1 <= fps <= 240):
        raise ViewerError(f"fps = {shown(fps)} must be from 1 to 240 frames per second")
    return ts, qs


def _page(static_html: str, title: str, lines: list[str]) -> str:
    """The static page with its title and, in its top left corner, the title and figures as text."""
    style = ("position: fixed; top: 6px; left: 8px; z-index: 10; max-width: 62vw; padding: 4px 8px; "
             "background: rgba(255, 255, 255, 0.88); color: #222; font: 13px/1.45 sans-serif; pointer-events: none")
    header = (f'<div id="zrm-header" style="{style}"><b>{escape(title)}</b>'
              + "".join(f"<br>{escape(line)}" for line in lines) + "</div>")
    page = static_html.replace("<title>MeshCat</title>", f"<title>{escape(title)}</title>", 1)
    at = page.find("<body>")
    page = header + page if at < 0 else page[:at + 6] + header + page[at + 6:]
    return with_time_bar(page)


def view_multibody(body: Any, t: ArrayLike, q: ArrayLike, *, title: str = "", lines: list[str] | None = None,
                   html: str | os.PathLike[str] | None = None, port: int | None = None, block: bool = True,
                   fps: float = 30.0, announce: bool = True) -> tuple[LoopbackServer | None, str]:
    """Show the arm moving through the configurations ``q`` at times ``t``, live on 127.0.0.1 or as a page.

    Args:
        body: The arm (:class:`~zrm_pin.multibody.body.Multibody`).
        t: Sample times [s], (N,), increasing.
        q: Full configurations, (N, nq) (``q[:7]`` the base pose: a floating base turns with it).
        title: The motion's name (page title, the header's first line).
        lines: More lines of the header (figures of the motion).
        html: Write a self-contained page there and stop the server (no server is left).
        port: The live viewer's HTTP port (default: a free one); not with ``html``.
        block: Live only: serve until Ctrl-C, then stop the server (a plain Ctrl-C ends it quietly; the ``zrm``
            command's interruption goes on to its caller); else return the running server.
        fps: Frames per second of the animation.
        announce: Live only: print the line with the URL.

    Returns:
        The running server (live with ``block=False``; the caller closes it) or None, and what drew the arm
        (:data:`MESHES`, or :data:`SIMPLE` and why).

    Raises:
        ViewerError: Bad samples, a busy port, an unwritable page, or the server died.
    """
    _samples(body, t, q, fps)
    if html is not None and port is not None:
        raise ViewerError("port is the live viewer's; a page is written to a file and no server is left: give one")
    out = None if html is None else check_writable(html)
    server = LoopbackServer(port)
    try:
        vis = server.visualizer()
        _, how = animate_multibody(vis, body, t, q, fps)
        if out is not None:
            write_atomic(out, _page(vis.static_html(), title or "zrm arm", [*(lines or []), f"drawn with {how}"]))
            server.close()
            return None, how
        if announce:
            stop = "Ctrl-C to stop" if block else "it serves until the server returned is closed"
            print(f"zrm viewer: {title + ': ' if title else ''}open {server.web_url} (only from this machine); "
                  f"{stop}", flush=True)
        if not block:
            return server, how
        try:
            while server.running:
                time.sleep(0.2)
        except KeyboardInterrupt as exc:
            if type(exc) is not KeyboardInterrupt:  # a caller's own interruption (the zrm command's): it reports it
                raise
            server.close()
            print("zrm viewer: stopped", flush=True)
            return None, how
        raise ViewerError(f"the meshcat server (pid {server.pid}) exited unexpectedly; run the view again")
    except BaseException:
        server.close()
        raise
