"""A meshcat viewer for the manipulator: loopback server, scene, animation, HTML export.

The mechanism moves in the x-y plane (joints about z); the scene looks down the
z axis at that plane, with x to the right and y up. Each link is drawn from its
URDF visual (a box) in the colour of its link set (:data:`zrm_pin.urdf.SET_COLOURS`);
the motor axis O is a dark post at the origin, the end effector E a magenta ball
(on link9 at ``x = -l9`` of its frame), and a horizontal bar below the arm shows
the z moment the manipulator exerts on its base [N m]: the red bar grows from
the middle tick to the right for a positive moment, to the left for a negative
one, and reaches an end tick at the scale printed on the label.

The server is :class:`zrm_pin.server.LoopbackServer`, bound to 127.0.0.1 only.

Typical use::

    from zrm_pin.dynamics import load_robot
    from zrm_pin import viewer

    robot = load_robot()
    viewer.export_html("motion.html", robot, times, qs, base_moment)   # no server needed to view
    viewer.show(robot, times, qs, base_moment)                         # live, until Ctrl-C

Units: times [s], angles [rad], lengths [m], moments [N m].
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
import time
from collections.abc import Iterator, Sequence
from html import escape
from pathlib import Path
from typing import Any

import meshcat
import meshcat.animation
import meshcat.geometry as mg
import meshcat.visualizer
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ..errors import ViewerError
from ..files import check_writable, write_atomic
from .server import LoopbackServer
from ..model.urdf import SET_COLOURS

__all__ = [
    "LoopbackServer",
    "animation",
    "draw_robot",
    "export_html",
    "notebook_html",
    "set_base_moment",
    "set_configuration",
    "show",
]

#: Root of the scene in the meshcat tree.
ROOT = "zrm"

#: Colours (RGB hex) of the markers and the moment indicator.
AXIS_COLOUR = 0x222222
EE_COLOUR = 0xD81B90
PATH_COLOUR = 0xD81B90
TRACK_COLOUR = 0xB0B0B0
BAR_COLOUR = 0xE53935

#: Smallest scale of the moment bar [N m], so that round-off (a reactionless
#: motion gives |n_z| ~ 1e-12 N m) is not blown up to a full bar.
MIN_MOMENT_SCALE = 1e-3

#: Vertical field of view of the camera [deg].
FOV_DEG = 40.0

#: The configuration drawn when none is given [rad] (no parallelogram flat).
DEFAULT_Q = (1.75, 2.95, 3.90)

# -- the scene ----------------------------------------------------------------


def _rgb_hex(rgba: Sequence[float]) -> int:
    r, g, b = (int(round(255 * max(0.0, min(1.0, float(c))))) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


class _Geometry:
    """The visual geometry of a robot, converted for meshcat once."""

    def __init__(self, robot: Any) -> None:
        self.model = robot.model
        self.data = robot.model.createData()
        try:
            self.gmodel = pin.buildGeomFromUrdfString(robot.model, robot.mechanism.xml, pin.GeometryType.VISUAL)
        except Exception as exc:  # pinocchio raises ValueError/RuntimeError on bad visuals
            raise ViewerError(f"cannot build the visual geometry from the URDF ({exc}); "
                              "give the robot's visuals as box, cylinder or sphere") from None
        self.gdata = pin.GeometryData(self.gmodel)
        self.items: list[tuple[str, Any, Any, NDArray[np.float64]]] = []  # path, geometry, material, intrinsic
        link_sets = robot.mechanism.link_sets
        for obj in self.gmodel.geometryObjects:
            link = robot.model.frames[obj.parentFrame].name
            group = link_sets.get(link)
            rgba = SET_COLOURS[group] if group in SET_COLOURS else tuple(obj.meshColor)
            shape, intrinsic = _shape(obj)
            material = mg.MeshLambertMaterial(color=_rgb_hex(rgba), reflectivity=0.3)
            self.items.append((f"{ROOT}/links/{obj.name}", shape, material, intrinsic))
        self.tree_q = robot.tree_q
        link, point = _end_effector(robot)
        self.ee_joint = robot.model.getJointId(robot.mechanism.parents[link][0])
        self.ee_point = np.asarray(point, dtype=float)

    def placements(self, q: ArrayLike) -> tuple[list[NDArray[np.float64]], NDArray[np.float64]]:
        """Return the 4x4 transform of every visual and the end-effector position for ``q``."""
        pin.forwardKinematics(self.model, self.data, self.tree_q(q))
        pin.updateGeometryPlacements(self.model, self.data, self.gmodel, self.gdata)
        mats = [self.gdata.oMg[i].homogeneous @ item[3] for i, item in enumerate(self.items)]
        ee = self.data.oMi[self.ee_joint].act(self.ee_point)
        return mats, np.asarray(ee, dtype=float)

    def extent(self, qs: NDArray[np.float64]) -> tuple[float, float, float, float]:
        """Return the x-y bounding box (xmin, xmax, ymin, ymax) of the links over ``qs`` [m]."""
        pts = [np.zeros(3)]
        for q in qs:
            mats, ee = self.placements(q)
            pts.append(ee)
            for (_, shape, _, _), m in zip(self.items, mats, strict=True):
                half = _half_extent(shape)
                for sx in (-1, 1):
                    for sy in (-1, 1):
                        pts.append(m[:3, :3] @ (half * np.array([sx, sy, 0.0])) + m[:3, 3])
        p = np.array(pts)
        return float(p[:, 0].min()), float(p[:, 0].max()), float(p[:, 1].min()), float(p[:, 1].max())


def _end_effector(robot: Any) -> tuple[str, tuple[float, float, float]]:
    """Return the end effector's link and its point in that link's frame [m].

    Uses the URDF's ``<zrm_end_effector>`` declaration when the mechanism has
    one; otherwise E is on link9 at ``x = -l9``, the far end of link9's visual,
    which spans ``[-l9, l3]`` on its x axis (see :mod:`zrm_pin.urdf`).
    """
    declared = getattr(robot.mechanism, "end_effector", None)
    if declared is not None:
        link, point = declared
        if link in robot.mechanism.parents:
            return link, tuple(point)
    for obj in pin.buildGeomFromUrdfString(robot.model, robot.mechanism.xml, pin.GeometryType.VISUAL).geometryObjects:
        if robot.model.frames[obj.parentFrame].name == "link9" and type(obj.geometry).__name__ == "Box":
            x = float(obj.placement.translation[0] - obj.geometry.halfSide[0])
            return "link9", (x, 0.0, 0.0)
    raise ViewerError("the URDF declares no end effector and has no box visual on link9; "
                      "add <zrm_end_effector link=... xyz=...>")


def _shape(obj: Any) -> tuple[Any, NDArray[np.float64]]:
    """Convert a Pinocchio geometry object to a meshcat geometry and its intrinsic transform."""
    g = obj.geometry
    kind = type(g).__name__
    if kind == "Box":
        return mg.Box((2 * np.asarray(g.halfSide)).tolist()), np.eye(4)
    if kind == "Cylinder":  # meshcat cylinders run along y, URDF ones along z
        rot = np.eye(4)
        rot[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]
        return mg.Cylinder(2 * float(g.halfLength), float(g.radius)), rot
    if kind == "Sphere":
        return mg.Sphere(float(g.radius)), np.eye(4)
    raise ViewerError(f"visual {obj.name!r} is a {kind}; the viewer draws boxes, cylinders and spheres only")


def _half_extent(shape: Any) -> NDArray[np.float64]:
    if isinstance(shape, mg.Box):
        return np.asarray(shape.lengths, dtype=float) / 2
    if isinstance(shape, mg.Cylinder):
        return np.array([shape.radiusTop, shape.radiusTop, shape.height / 2])
    return np.full(3, float(getattr(shape, "radius", 0.0)))


def _geometry(robot: Any) -> _Geometry:
    return _Geometry(robot)


def _translation(x: float, y: float, z: float = 0.0) -> NDArray[np.float64]:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _label_png(text: str, width: int = 1024, height: int = 64) -> bytes:
    """Render one line of dark text on white as a PNG."""
    from PIL import Image, ImageDraw, ImageFont

    img = Image.new("RGB", (width, height), (255, 255, 255))
    draw = ImageDraw.Draw(img)
    try:
        font = ImageFont.load_default(size=int(height * 0.6))
    except TypeError:  # Pillow < 10.1: a small bitmap font
        font = ImageFont.load_default()
    draw.text((8, height // 2), text, fill=(20, 20, 20), font=font, anchor="lm")
    out = io.BytesIO()
    img.save(out, format="PNG")
    return out.getvalue()


class _Layout:
    """Where the camera looks and where the moment indicator sits, for a set of configurations."""

    def __init__(self, box: tuple[float, float, float, float]) -> None:
        xmin, xmax, ymin, ymax = box
        w = max(xmax - xmin, 0.2)
        self.bar_half = 0.4 * w
        self.bar_x = (xmin + xmax) / 2
        self.bar_y = ymin - 0.08 * w - 0.03
        self.label_y = self.bar_y - 0.05
        self.label_w = 0.9 * w
        self.label_h = self.label_w / 16
        ymin_all = self.label_y - self.label_h
        self.cx = (xmin + xmax) / 2
        self.cy = (ymin_all + ymax) / 2
        half_h = (ymax - ymin_all) / 2
        half_w = w / 2
        # Perspective camera; allow a 4:3 window and a margin.
        self.distance = 1.2 * max(half_h, half_w / (4 / 3)) / np.tan(np.radians(FOV_DEG / 2)) + 0.05


def _set_camera(vis: meshcat.Visualizer, layout: _Layout) -> None:
    """Look down -z at the x-y plane, x to the right and y up (three.js is Y-up).

    meshcat 0.3.2's camera is ``/Cameras/default/rotated/<object>``; the
    ``rotated`` node turns meshcat's z-up frame into three.js's Y-up one, so the
    camera position is given in three.js axes: (x, y, z) there is meshcat's
    (x, -z, y). Its OrbitControls always aim at the world origin with three.js
    Y (meshcat z) as up, which is degenerate for a view straight down meshcat
    z; so the camera sits a little toward meshcat -y (a 1 degree tilt), which
    fixes the roll with meshcat y up on the screen. The scene root is shifted
    instead of the camera to centre the picture (see :func:`draw_robot`).
    """
    d = float(layout.distance)
    tilt = np.radians(1.0)
    vis["/Cameras/default"].set_transform(np.eye(4))
    cam = vis["/Cameras/default/rotated/<object>"]
    cam.set_property("position", [0.0, d * np.cos(tilt), d * np.sin(tilt)])
    cam.set_property("near", 0.01)
    cam.set_property("far", 100.0)
    cam.set_property("fov", FOV_DEG)


def draw_robot(vis: meshcat.Visualizer, robot: Any, q: ArrayLike | None = None, *,
               moment_scale: float = 1.0, frame: ArrayLike | None = None) -> None:
    """Draw the manipulator in the meshcat scene and aim the camera at its plane.

    Puts every link's URDF visual under ``/meshcat/zrm/links`` coloured by link
    set, the motor axis (a dark post at O), the end effector E (a magenta
    ball), and the base-moment indicator (a bar on a grey track below the arm
    with a label giving its scale). Hides meshcat's grid and axes, sets a light
    background and a camera looking down -z at the x-y plane. Then places the
    links at ``q``.

    Args:
        vis: A meshcat visualizer (e.g. ``LoopbackServer().visualizer()``).
        robot: A :class:`zrm_pin.dynamics.Robot`.
        q: Absolute angles [rad]; default :data:`DEFAULT_Q`.
        moment_scale: Moment shown by a full half-length bar [N m].
        frame: Configurations (M, 3) [rad] the camera must see whole; default ``[q]``.

    Raises:
        ViewerError: A bad configuration or scale, or a visual the viewer cannot draw.
    """
    q0 = _q(DEFAULT_Q if q is None else q, "q")
    qs = np.atleast_2d(_qs(frame, "frame")) if frame is not None else q0[None, :]
    scale = _scale(moment_scale)
    geo = _geometry(robot)
    layout = _Layout(geo.extent(qs))
    _draw(vis, geo, layout, scale)
    set_configuration(vis, robot, q0)


def _draw(vis: meshcat.Visualizer, geo: _Geometry, layout: _Layout, scale: float) -> None:
    vis[ROOT].delete()
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    vis["/Background"].set_property("visible", False)  # a white page
    # The camera's orbit target is the world origin: shift the drawing so the
    # middle of the framed motion sits there (the drawing's own O is the motor axis).
    vis[ROOT].set_transform(_translation(-layout.cx, -layout.cy, 0.0))
    for path, shape, material, _ in geo.items:
        vis[path].set_object(shape, material)
    axis = vis[f"{ROOT}/motor_axis"]
    axis.set_object(mg.Cylinder(0.12, 0.008), mg.MeshLambertMaterial(color=AXIS_COLOUR))
    rot = np.eye(4)
    rot[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]
    axis.set_transform(rot)
    vis[f"{ROOT}/end_effector"].set_object(mg.Sphere(0.02), mg.MeshLambertMaterial(color=EE_COLOUR))
    ind = vis[f"{ROOT}/base_moment"]
    ind.set_transform(_translation(layout.bar_x, layout.bar_y, 0.02))
    L = layout.bar_half
    ind["track"].set_object(mg.Box([2 * L, 0.006, 0.002]), mg.MeshBasicMaterial(color=TRACK_COLOUR))
    for i, x in enumerate((-L, 0.0, L)):
        ind[f"tick{i}"].set_object(mg.Box([0.004, 0.03, 0.002]), mg.MeshBasicMaterial(color=0x555555))
        ind[f"tick{i}"].set_transform(_translation(x, 0.0, 0.0))
    # The bar's group is scaled along x by moment / scale; its box spans [0, L],
    # so it grows from the zero tick: to the right for a positive moment.
    ind["bar/box"].set_object(mg.Box([L, 0.022, 0.004]), mg.MeshBasicMaterial(color=BAR_COLOUR))
    ind["bar/box"].set_transform(_translation(L / 2, 0.0, 0.002))
    text = f"base moment n_z: end tick = \u00b1{scale:.3g} N m"
    label = vis[f"{ROOT}/label"]
    texture = mg.ImageTexture(image=mg.PngImage(_label_png(text)))
    label.set_object(mg.Box([layout.label_w, layout.label_h, 0.001]), mg.MeshBasicMaterial(map=texture))
    label.set_transform(_translation(layout.bar_x, layout.label_y, 0.02))
    _set_camera(vis, layout)
    vis[f"{ROOT}/base_moment"].set_property("visible", True)
    _MOMENT_SCALES[id(vis.window)] = scale


#: Moment scale [N m] of the indicator drawn through each meshcat window.
_MOMENT_SCALES: dict[int, float] = {}


def _bar_scale(moment: float, scale: float) -> list[float]:
    """Return the x-y-z scale of the moment bar's group for ``moment`` [N m]."""
    s = float(np.clip(moment / scale, -1.0, 1.0))
    tiny = 1e-6  # a zero scale makes a singular matrix in three.js
    return [s if abs(s) >= tiny else tiny, 1.0, 1.0]


def set_base_moment(vis: meshcat.Visualizer, moment: float, scale: float | None = None) -> None:
    """Show the z moment on the base [N m] on the indicator drawn by :func:`draw_robot`.

    Args:
        vis: The visualizer the robot was drawn in.
        moment: The z moment the manipulator exerts on its base [N m].
        scale: Moment of a full half-length bar [N m]; default the one drawn.
    """
    if not np.isfinite(moment):
        raise ViewerError(f"base moment {moment!r} is not finite; give a number in N m")
    scale = _MOMENT_SCALES.get(id(vis.window), 1.0) if scale is None else _scale(scale)
    vis[f"{ROOT}/base_moment/bar"].set_property("scale", _bar_scale(float(moment), scale))


def set_configuration(vis: meshcat.Visualizer, robot: Any, q: ArrayLike, base_moment: float | None = None) -> None:
    """Place the links drawn by :func:`draw_robot` at the absolute angles ``q``.

    The tree joint angles ``robot.tree_q(q)`` go through Pinocchio's
    ``forwardKinematics`` and ``updateGeometryPlacements``; since they satisfy
    the loop closures, the three parallelograms close on screen.

    Args:
        vis: The visualizer the robot was drawn in.
        robot: The same robot.
        q: Absolute angles q1, q2, q3 [rad].
        base_moment: If given, also show this z base moment [N m].
    """
    geo = _geometry(robot)
    mats, ee = geo.placements(_q(q, "q"))
    for (path, _, _, _), m in zip(geo.items, mats, strict=True):
        vis[path].set_transform(m)
    vis[f"{ROOT}/end_effector"].set_transform(_translation(*ee))
    if base_moment is not None:
        set_base_moment(vis, base_moment)


# -- animation and export -----------------------------------------------------


def _q(q: ArrayLike, name: str) -> NDArray[np.float64]:
    try:
        arr = np.asarray(q, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ViewerError(f"{name} must be three angles q1, q2, q3 in rad, got {q!r}") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ViewerError(f"{name} must be three finite angles q1, q2, q3 in rad, got {np.asarray(q).tolist()!r}")
    return arr


def _qs(qs: ArrayLike, name: str) -> NDArray[np.float64]:
    try:
        arr = np.asarray(qs, dtype=float)
    except (TypeError, ValueError):
        raise ViewerError(f"{name} must be an (N, 3) array of angles in rad") from None
    if arr.ndim == 1 and arr.shape == (3,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 1:
        raise ViewerError(f"{name} must be an (N, 3) array of angles in rad, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ViewerError(f"{name} holds NaN or infinite angles; give finite angles in rad")
    return arr


def _scale(scale: float) -> float:
    try:
        s = float(scale)
    except (TypeError, ValueError):
        raise ViewerError(f"moment scale {scale!r} is not a number; give a positive moment in N m") from None
    if not (np.isfinite(s) and s > 0):
        raise ViewerError(f"moment scale {scale!r} must be a positive finite moment in N m")
    return s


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
    """Check a trajectory and resample it at ``fps`` from its first time (real time)."""
    try:
        fps = float(fps)
    except (TypeError, ValueError):
        raise ViewerError(f"fps {fps!r} is not a number; give frames per second, e.g. 30") from None
    if not (np.isfinite(fps) and 1 <= fps <= 240):
        raise ViewerError(f"fps {fps!r} is out of range; give 1 to 240 frames per second")
    t = np.asarray(times, dtype=float).reshape(-1)
    q = _qs(qs, "qs")
    n = np.asarray(base_moment, dtype=float).reshape(-1)
    if not (t.shape[0] == q.shape[0] == n.shape[0]):
        raise ViewerError(f"times ({t.shape[0]}), qs ({q.shape[0]}) and base_moment ({n.shape[0]}) "
                          "must have the same number of samples")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(n))):
        raise ViewerError("times or base_moment hold NaN or infinite values; give finite numbers")
    if t.shape[0] > 1 and not np.all(np.diff(t) > 0):
        raise ViewerError("times must be strictly increasing (seconds)")
    q = np.unwrap(q, axis=0)
    count = int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
    if count > 100_000:
        raise ViewerError(f"the animation would have {count} frames; lower fps or shorten the motion")
    tf = t[0] + np.arange(count) / fps
    qf = np.column_stack([np.interp(tf, t, q[:, j]) for j in range(3)])
    nf = np.interp(tf, t, n)
    if count > 1 and tf[-1] < t[-1] - 1e-9:  # keep the final pose exactly
        tf, qf, nf = np.append(tf, t[-1]), np.vstack([qf, q[-1]]), np.append(nf, n[-1])
    return tf - t[0], qf, nf


def animation(vis: meshcat.Visualizer, robot: Any, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike,
              fps: float = 30, *, play: bool = True, moment_scale: float | None = None
              ) -> meshcat.animation.Animation:
    """Draw the robot and build a real-time animation of a motion.

    Redraws the scene (:func:`draw_robot`, camera framed on the whole motion,
    the end effector's path as a magenta line), then samples the motion at
    ``fps`` frames per second of real time (linear interpolation in time) and
    keys every link's pose, the end effector and the base-moment bar.

    Args:
        vis: A meshcat visualizer.
        robot: A :class:`zrm_pin.dynamics.Robot`.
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
    scale = _nice_scale(np.abs(n).max()) if moment_scale is None else _scale(moment_scale)
    geo = _geometry(robot)
    layout = _Layout(geo.extent(q))
    _draw(vis, geo, layout, scale)
    ee_path = np.array([geo.placements(qk)[1] for qk in q]).T.astype(np.float32)
    if ee_path.shape[1] > 1:
        vis[f"{ROOT}/ee_path"].set_object(mg.Line(mg.PointsGeometry(ee_path), mg.LineBasicMaterial(color=PATH_COLOUR)))
    set_configuration(vis, robot, q[0], n[0])
    anim = meshcat.animation.Animation(default_framerate=fps)
    for k, (tk, qk, nk) in enumerate(zip(t, q, n, strict=True)):
        mats, ee = geo.placements(qk)
        with anim.at_frame(vis, tk * fps if k == len(t) - 1 else k) as frame:
            for (path, _, _, _), m in zip(geo.items, mats, strict=True):
                frame[path].set_transform(m)
            frame[f"{ROOT}/end_effector"].set_transform(_translation(*ee))
            frame[f"{ROOT}/base_moment/bar"].set_property("scale", "vector3", _bar_scale(float(nk), scale))
    if play:
        vis.set_animation(anim, play=True, repetitions=1)
    return anim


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


def _static_page(robot: Any, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float) -> str:
    _trajectory(times, qs, base_moment, fps)  # fail on bad input before starting a server
    with LoopbackServer() as server:
        vis = server.visualizer()
        animation(vis, robot, times, qs, base_moment, fps)
        return _add_time_hook(vis.static_html())


def export_html(path: str | os.PathLike[str], robot: Any, times: ArrayLike, qs: ArrayLike,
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
        robot: A :class:`zrm_pin.dynamics.Robot`.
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


def notebook_html(robot: Any, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float = 30,
                  height: int = 480) -> str:
    """Return HTML that shows the animation inline in Jupyter, with no server left running.

    The static page of :func:`export_html` goes into an ``<iframe srcdoc>``;
    display it with ``IPython.display.HTML(notebook_html(...))``.

    Args:
        robot: A :class:`zrm_pin.dynamics.Robot`.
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


def show(robot: Any, times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, port: int | None = None,
         html: str | os.PathLike[str] | None = None, block: bool = True, fps: float = 30) -> LoopbackServer | None:
    """Serve the animated motion on 127.0.0.1 and print its URL.

    Args:
        robot: A :class:`zrm_pin.dynamics.Robot`.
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
