"""Any arm read from its URDF, moving in a browser: meshcat on 127.0.0.1, or a self-contained page.

:func:`view_multibody` draws a :class:`~zrm_pin.multibody.body.Multibody` with Pinocchio's ``MeshcatVisualizer``
and keys its motion (full configurations over time) into the scene: on a floating base the base body turns and
moves with the free-flyer, as simulated (drawn to scale, not magnified). The arm is drawn with the URDF's visual
meshes where they load (``package://`` paths resolve under the URDF's own folders and under example-robot-data's
share folder), else with simple shapes: a sphere at each joint and a rod from each joint to the next and to each
link's frame. The server is :class:`~zrm_pin.show.server.LoopbackServer` (127.0.0.1 only); none is left running
after a page is written, after a ``block=False`` caller closes it, or after Ctrl-C.

Beside the arm the scene can hold, in the world frame: vectors drawn as arrows from a point, one per sample of the
motion (:class:`Arrows`; :func:`wrench_arrows` makes the force and moment arrows of a base wrench at a stated scale
in N per m and N m per m, :func:`arrow_scale` a round scale), keyed frame by frame with the arm, and a path drawn
as a line (the tip's, say). :func:`configurations` turns joint samples named as in the URDF (a plan's CSV columns)
into the full configurations shown.

Units: times [s], configurations as Pinocchio's (``q[:7]`` the base pose, position [m] and quaternion).
"""

from __future__ import annotations

import math
import os
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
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

__all__ = ["ARROW_FLOOR", "ARROW_LENGTH", "FORCE_COLOUR", "MAX_FRAMES", "MESHES", "MOMENT_COLOUR", "OVERLAY",
           "PATH_COLOUR", "SHAPES", "SIMPLE", "Arrows", "animate_multibody", "arm_geometry", "arrow_scale",
           "configurations", "view_multibody", "wrench_arrows"]

#: What :func:`arm_geometry` says when the URDF's meshes drew the arm.
MESHES = "the URDF's meshes"

#: What it says when the URDF's own geometric shapes (boxes, cylinders, spheres; no mesh file) drew the arm.
SHAPES = "the URDF's own shapes"

#: The start of what it says when simple shapes did.
SIMPLE = "simple shapes"

#: The scene node the arm is drawn under.
_ROOT = "zrm_arm"

#: Colour of the simple shapes (RGBA).
_STICK_COLOUR = np.array([0.2, 0.45, 0.8, 1.0])

#: Largest number of animation frames.
MAX_FRAMES = 20_000

#: The scene node the arrows and the path are drawn under (in the world frame).
OVERLAY = "zrm_overlay"

#: Colours (RGB hex) of a base wrench's force (magenta) and moment (amber) arrows, and of a drawn path (white):
#: none of them a link set's (:data:`~zrm_pin.model.urdf_writer.SET_COLOURS`).
FORCE_COLOUR = 0xFF00FF
MOMENT_COLOUR = 0xFFC400
PATH_COLOUR = 0xFFFFFF

#: The length [m] :func:`arrow_scale` lets the largest value of a scale drawn at most.
ARROW_LENGTH = 0.2

#: The shortest arrow drawn [m]: a shorter one (a zero vector) is drawn this long (a scale of 0 is singular in
#: three.js).
ARROW_FLOOR = 1e-6

#: An arrow of unit length: its head's length and radius, and its shaft's radius [share of the length].
_HEAD, _HEAD_RADIUS, _SHAFT_RADIUS = 0.25, 0.1, 0.04


@dataclass(frozen=True)
class Arrows:
    """Vectors drawn as arrows from one point, one vector per sample of the motion, keyed with the arm.

    Attributes:
        name: The scene node's name, under :data:`OVERLAY`.
        origin: Where the arrows start, in the world frame [m] (3).
        vectors: The arrows, tail to head, in the world frame [m] (N, 3), one per sample (a vector scaled to a
            length: see :func:`wrench_arrows`).
        colour: RGB hex.
    """

    name: str
    origin: NDArray[np.float64]
    vectors: NDArray[np.float64]
    colour: int


def arrow_scale(peak: float, length: float = ARROW_LENGTH) -> float:
    """Return the round scale (1, 2 or 5 times a power of ten, units per m) at which ``peak`` is drawn at most
    ``length`` [m] long (and more than ``length`` / 2.5).

    Raises:
        ViewerError: ``peak`` or ``length`` not finite and > 0.
    """
    if not (math.isfinite(peak) and peak > 0 and math.isfinite(length) and length > 0):
        raise ViewerError(f"an arrow scale needs a peak and a length > 0; got {shown(peak)} and {shown(length)}")
    raw = peak / length
    power = 10.0 ** math.floor(math.log10(raw))
    return next(m * power for m in (1.0, 2.0, 5.0, 10.0) if m * power >= raw * (1 - 1e-12))


def wrench_arrows(wrench: ArrayLike, force_scale: float, moment_scale: float,
                  origin: ArrayLike = (0.0, 0.0, 0.0)) -> tuple[Arrows, Arrows]:
    """Return a wrench's force and moment as arrows from ``origin``: the force [N] drawn ``force_scale`` N per m,
    the moment [N m] ``moment_scale`` N m per m.

    Args:
        wrench: ``[fx, fy, fz, nx, ny, nz]`` per sample (N, 6) [N, N m], in the world frame.
        force_scale: Newtons per metre of arrow, > 0.
        moment_scale: Newton metres per metre of arrow, > 0.
        origin: The point the wrench is taken at, in the world frame [m].

    Raises:
        ViewerError: A wrench not (N, 6) and finite, or a scale not finite and > 0.
    """
    w = np.asarray(wrench, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != 6 or not np.all(np.isfinite(w)):
        raise ViewerError(f"a wrench per sample is (N, 6) finite values [N, N m]; got shape {w.shape}")
    for name, value in (("force", force_scale), ("moment", moment_scale)):
        if not (math.isfinite(value) and value > 0):
            raise ViewerError(f"the {name} arrows' scale must be finite and > 0; got {shown(value)}")
    at = np.asarray(origin, dtype=np.float64).reshape(3)
    return (Arrows("force", at, w[:, :3] / force_scale, FORCE_COLOUR),
            Arrows("moment", at, w[:, 3:] / moment_scale, MOMENT_COLOUR))


def configurations(body: Any, joints: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
    """Return the full configurations (N, nq) of joint samples named as in the URDF (every joint of the model
    but the root; the base held at the identity).

    Args:
        body: The arm (:class:`~zrm_pin.multibody.body.Multibody`).
        joints: Joint name -> its values per sample [rad or m], (N,) each.

    Raises:
        ViewerError: A joint missing or unknown, or samples of unequal count.
    """
    model = body.model
    names = [model.names[j] for j in range(2, model.njoints)]
    missing, unknown = sorted(set(names) - set(joints)), sorted(set(joints) - set(names))
    if missing or unknown:
        raise ViewerError(f"the joint samples must name the model's {len(names)} joints; "
                          + (f"missing {', '.join(missing[:3])}" if missing else f"unknown {', '.join(unknown[:3])}"))
    values = {n: np.asarray(joints[n], dtype=np.float64).reshape(-1) for n in names}
    n = {v.size for v in values.values()}
    if len(n) != 1:
        raise ViewerError(f"every joint needs as many samples; got counts {sorted(n)}")
    q = np.tile(pin.neutral(model), (n.pop(), 1))
    for name, v in values.items():
        j = model.joints[model.getJointId(name)]
        if j.nq == 2:  # continuous: (cos, sin)
            q[:, j.idx_q], q[:, j.idx_q + 1] = np.cos(v), np.sin(v)
        else:
            q[:, j.idx_q] = v
    return q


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
    """The arm's visual geometry and what draws it: the URDF's meshes (:data:`MESHES`) where they load, its own
    shapes (:data:`SHAPES`) when it has no mesh, else simple shapes (:data:`SIMPLE`, with the reason)."""
    try:
        geom = pin.buildGeomFromUrdfString(body.model, body.urdf.xml, pin.GeometryType.VISUAL,
                                           package_dirs=_package_dirs(body.urdf.path))
    except (ValueError, RuntimeError) as exc:
        reason = " ".join(str(exc).split())[:160]
        return _simple_geometry(body), f"{SIMPLE} (the URDF's meshes did not load: {reason})"
    if geom.ngeoms == 0:
        return _simple_geometry(body), f"{SIMPLE} (the URDF has no visual geometry)"
    import coal

    shapes = all(o.geometry.getObjectType() == coal.OBJECT_TYPE.OT_GEOM for o in geom.geometryObjects)
    return geom, SHAPES if shapes else MESHES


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


def _along_y(direction: NDArray[np.float64]) -> NDArray[np.float64]:
    """A rotation whose y axis points along ``direction`` (three.js cylinders are along y)."""
    y = direction / np.linalg.norm(direction)
    helper = np.array([0.0, 0.0, 1.0]) if abs(y[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    return np.column_stack((x, y, np.cross(x, y)))


class _Overlay:
    """The arrows and the path drawn beside the arm (see :class:`Arrows`), each arrow placed sample by sample."""

    def __init__(self, arrows: Sequence[Arrows], path: NDArray[np.float64] | None) -> None:
        self.arrows = list(arrows)
        self.path = path
        self._placed: list[tuple[NDArray[np.float64], list[NDArray[np.float64]]]] = []
        for a in self.arrows:
            lengths = np.linalg.norm(a.vectors, axis=1)
            turns: list[NDArray[np.float64]] = []
            last = np.eye(3)
            for v, length in zip(a.vectors, lengths, strict=True):
                last = _along_y(v) if length > 0 else last  # a zero vector keeps the direction before it
                turns.append(last)
            self._placed.append((np.maximum(lengths, ARROW_FLOOR), turns))

    def draw(self, vis: Any) -> None:
        """Draw the path and each arrow (a unit arrow, scaled to its length at each sample)."""
        import meshcat.geometry as mg

        vis[OVERLAY].delete()
        if self.path is not None:
            line = mg.Line(mg.PointsGeometry(self.path.T.astype(np.float32)), mg.LineBasicMaterial(color=PATH_COLOUR))
            vis[f"{OVERLAY}/path"].set_object(line)
        for a in self.arrows:
            node, material = vis[f"{OVERLAY}/{a.name}"], mg.MeshLambertMaterial(color=a.colour)
            node["shaft"].set_object(mg.Cylinder(1.0 - _HEAD, _SHAFT_RADIUS), material)
            node["shaft"].set_transform(_translation(0.0, (1.0 - _HEAD) / 2, 0.0))
            node["head"].set_object(mg.Cylinder(_HEAD, radiusTop=0.0, radiusBottom=_HEAD_RADIUS), material)
            node["head"].set_transform(_translation(0.0, 1.0 - _HEAD / 2, 0.0))
        self.place(vis, 0, live=True)

    def place(self, target: Any, i: int, live: bool = False) -> None:
        """Put each arrow at sample ``i``: live, or keyed into an animation frame."""
        for a, (lengths, turns) in zip(self.arrows, self._placed, strict=True):
            node = target[f"{OVERLAY}/{a.name}"]
            T = _translation(*a.origin)
            T[:3, :3] = turns[i]
            if live:  # three.js takes the scale from the matrix
                node.set_transform(T @ np.diag([lengths[i]] * 3 + [1.0]))
            else:  # an animation frame keys position and quaternion from the matrix, the scale apart
                node.set_transform(T)
                node.set_property("scale", "vector3", [float(lengths[i])] * 3)


def _translation(x: float, y: float, z: float) -> NDArray[np.float64]:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _animate(vis: Any, viz: Any, t: NDArray[np.float64], q: NDArray[np.float64], fps: float,
             overlay: _Overlay | None = None) -> Any:
    """Key the configurations ``q`` at times ``t`` into the scene's animation, ``fps`` frames per second (each
    frame shows the first sample at or after its time), with the overlay's arrows; play it once and return it."""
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
            if overlay is not None:
                overlay.place(frame, i)
    viz.viewer = vis
    vis.set_animation(anim, play=True, repetitions=1)
    return anim


def animate_multibody(vis: Any, body: Any, t: ArrayLike, q: ArrayLike, fps: float = 30.0,
                      arrows: Sequence[Arrows] = (), path: ArrayLike | None = None) -> tuple[Any, str]:
    """Draw the arm into the meshcat visualizer ``vis`` and key its motion; return the animation and what drew the
    arm (:data:`MESHES`, :data:`SHAPES`, or :data:`SIMPLE` and why).

    Each frame of the animation shows the first sample at or after its time: the arm's configuration and each
    arrow's vector of that sample.

    Args:
        vis: A meshcat visualizer (of a :class:`~zrm_pin.show.server.LoopbackServer`).
        body: The arm (:class:`~zrm_pin.multibody.body.Multibody`).
        t: Sample times [s], (N,), increasing.
        q: Full configurations, (N, nq) (``q[:7]`` the base pose: a floating base turns with it).
        fps: Frames per second of the animation, 1 to 240.
        arrows: Arrows drawn under :data:`OVERLAY`, one vector per sample each (:class:`Arrows`).
        path: Points (K, 3) in the world frame [m], K >= 2, drawn as a line (:data:`PATH_COLOUR`).

    Raises:
        ViewerError: Bad samples, arrows, path or frame rate, or more than :data:`MAX_FRAMES` frames.
    """
    ts, qs = _samples(body, t, q, fps)
    overlay = _overlay(arrows, path, len(ts))
    viz, how = _draw(vis, body, qs[0])
    _camera(vis, body, qs[0])
    if overlay is not None:
        overlay.draw(vis)
    return _animate(vis, viz, ts, qs, fps, overlay), how


def _overlay(arrows: Sequence[Arrows], path: ArrayLike | None, n: int) -> _Overlay | None:
    """Check the arrows (one vector per sample of ``n``) and the path; return their overlay, or None."""
    for a in arrows:
        if not isinstance(a, Arrows):
            raise ViewerError(f"arrows are Arrows (a name, an origin, vectors and a colour); got {shown(a)[:40]}")
        v, at = np.asarray(a.vectors), np.asarray(a.origin)
        if v.shape != (n, 3) or not np.all(np.isfinite(v)) or at.shape != (3,) or not np.all(np.isfinite(at)):
            raise ViewerError(f"each arrow needs a finite origin (3) and one finite vector (3) per sample of the "
                              f"{n}; got {a.name!r} with vectors of shape {v.shape}")
    if len({a.name for a in arrows}) != len(arrows) or any(not a.name or "/" in a.name or a.name == "path"
                                                          for a in arrows):
        raise ViewerError("each arrow needs its own name, not empty, without '/', other than 'path'")
    pts = None if path is None else np.asarray(path, dtype=np.float64)
    if pts is not None and (pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2 or not np.all(np.isfinite(pts))):
        raise ViewerError(f"a path is at least two finite points (K, 3) [m]; got shape {pts.shape}")
    return _Overlay(arrows, pts) if arrows or pts is not None else None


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
                   fps: float = 30.0, announce: bool = True, arrows: Sequence[Arrows] = (),
                   path: ArrayLike | None = None) -> tuple[LoopbackServer | None, str]:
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
        arrows, path: Arrows and a path drawn beside the arm (see :func:`animate_multibody`).

    Returns:
        The running server (live with ``block=False``; the caller closes it) or None, and what drew the arm
        (:data:`MESHES`, :data:`SHAPES`, or :data:`SIMPLE` and why).

    Raises:
        ViewerError: Bad samples, a busy port, an unwritable page, or the server died.
    """
    ts, _ = _samples(body, t, q, fps)
    _overlay(arrows, path, len(ts))
    if html is not None and port is not None:
        raise ViewerError("port is the live viewer's; a page is written to a file and no server is left: give one")
    out = None if html is None else check_writable(html)
    server = LoopbackServer(port)
    try:
        vis = server.visualizer()
        _, how = animate_multibody(vis, body, t, q, fps, arrows, path)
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
