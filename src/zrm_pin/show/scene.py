"""The manipulator in a meshcat scene: its links (Pinocchio's MeshcatVisualizer), an overlay and a camera.

The mechanism moves in the x-y plane (joints about z); the camera looks down the z axis at that plane,
with x to the right and y up.

* The links are Pinocchio's (:mod:`zrm_pin.show.links`): ``pinocchio.visualize.MeshcatVisualizer`` draws
  the URDF's visuals under ``/meshcat/zrm/visuals/<geometry>`` in their link set's colour
  (:data:`zrm_pin.model.urdf.SET_COLOURS`) and places them, live or in an animation frame.
* The overlay is ours: the motor axis O (a dark post), the end effector E (a magenta ball at
  ``robot.mechanism.end_effector``), the tip path (a magenta line), and below the arm the z moment the
  manipulator exerts on its base [N m]: a red bar grows from the middle tick to the right for a
  positive moment, to the left for a negative one, and reaches an end tick at the scale on its label;
  above the arm, an optional caption (the motion's name and its peak moment, say), wrapped between words into at
  most :data:`CAPTION_LINES` lines of one font size.
* Several arms can stand side by side in one scene (:func:`draw_side_by_side`), each under its own
  path ``/meshcat/zrm/motion<i>``, shifted along x, with its own bar and caption on one moment scale.
* The camera is ours too: MeshcatVisualizer's camera helpers call methods meshcat 0.3.2 lacks, so the
  camera properties are set on the scene tree (see :mod:`zrm_pin.show.camera`).

Where the bar, its label and the caption sit is :class:`~zrm_pin.show.layout.Layout`'s; how the caption wraps and
how text becomes a plate's PNG is :mod:`zrm_pin.show.captions`'; this module draws them and moves the arm.

MeshcatVisualizer is always given our visualizer (``initViewer(viewer=vis)``); it never starts a server.
The public functions take an :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`) and unwrap it
once (:func:`zrm_pin.show._inputs.robot_of`); a :class:`Scene`, and all below it, takes the Robot.

Units: angles [rad], lengths [m], moments [N m].
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import meshcat
import meshcat.animation
import meshcat.geometry as mg
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import shown
from ..errors import ViewerError
from . import _inputs
from .camera import FOV_DEG, aim, clear, translation
from .captions import CAPTION_LINES, caption_lines, label_png
from .layout import Layout
from .links import Links

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.robot import Robot

__all__ = [
    "AXIS_COLOUR",
    "BAR_COLOUR",
    "DEFAULT_Q",
    "EE_COLOUR",
    "FOV_DEG",
    "PATH_COLOUR",
    "ROOT",
    "TRACK_COLOUR",
    "CAPTION_LINES",
    "Scene",
    "caption_lines",
    "draw_robot",
    "draw_side_by_side",
    "set_base_moment",
    "set_configuration",
]

#: Root of the scene in the meshcat tree (the links are under ``ROOT/visuals``).
ROOT = "zrm"

#: Colours (RGB hex) of the markers and the moment indicator.
AXIS_COLOUR = 0x222222
EE_COLOUR = 0xD81B90
PATH_COLOUR = 0xD81B90
TRACK_COLOUR = 0xB0B0B0
BAR_COLOUR = 0xE53935

#: The configuration drawn when none is given [rad] (no parallelogram flat).
DEFAULT_Q = (1.75, 2.95, 3.90)

#: Gap between two arms drawn side by side [m].
SIDE_BY_SIDE_GAP = 0.1

#: Attribute of a meshcat window that holds the :class:`Scene` drawn through it.
_SCENE_ATTR = "_zrm_scene"


def _bar_scale(value: float, scale: float) -> list[float]:
    """Return the x-y-z scale of the moment bar's group for a moment ``value`` [N m]."""
    s = float(np.clip(value / scale, -1.0, 1.0))
    tiny = 1e-6  # a zero scale makes a singular matrix in three.js
    return [s if abs(s) >= tiny else tiny, 1.0, 1.0]


class Scene:
    """The manipulator drawn in one meshcat visualizer: links, overlay and camera.

    Building a scene draws it, framed on ``frame``. Under the default ``root`` (:data:`ROOT`) it is
    the only arm: it replaces whatever was drawn, aims the camera, and the visualizer's window
    remembers it (:meth:`drawn_in`) for :func:`set_configuration` and :func:`set_base_moment`.
    Under a path inside :data:`ROOT` (``"zrm/motion1"``) it is one arm of several: it draws there
    only and leaves the camera to :func:`draw_side_by_side`.

    Args:
        vis: A meshcat visualizer of our server (``LoopbackServer().visualizer()``).
        robot: The robot drawn (:func:`draw_robot` and :func:`draw_side_by_side` take an Arm and give its robot).
        frame: Configurations (M, 3) [rad] the camera must see whole.
        scale: Moment shown by a full half-length bar [N m].
        caption: The text drawn above the arm (e.g. the motion's name and peak moment), wrapped by
            :func:`caption_lines` to its plate's width; none if empty.
        root: The meshcat path the arm is drawn under.

    Attributes:
        vis: The visualizer.
        robot: The robot drawn.
        scale: The moment of a full half-length bar [N m].
        caption: The text above the arm.
        caption_lines: The lines it is drawn in (:func:`caption_lines`).
        root: The meshcat path of the drawing.
        links: The :class:`~zrm_pin.show.links.Links` (Pinocchio's MeshcatVisualizer of the links).

    Raises:
        ViewerError: ``vis`` is not a meshcat visualizer, bad configurations, scale or root, or a
            visual the viewer cannot draw.
    """

    def __init__(self, vis: meshcat.Visualizer, robot: Robot, frame: ArrayLike, scale: float,
                 caption: str = "", root: str = ROOT) -> None:
        self.vis = _inputs.visualizer(vis)
        if not (isinstance(root, str) and (root == ROOT or root.startswith(ROOT + "/") and len(root) > len(ROOT) + 1)):
            raise ViewerError(f"root {shown(root)[:42]} is not a meshcat path inside {ROOT}; "
                              f"give {ROOT} or e.g. {ROOT}/motion0")
        self.robot = robot
        self.scale = _inputs.moment_scale(scale)
        self.caption = str(caption)
        self.root = root
        qs = _inputs.configurations(frame, "frame")
        self.links = Links(self.robot)
        self._layout = Layout(self.links.extent(qs), alone=root == ROOT)
        self.caption_lines = caption_lines(self.caption, self._layout.caption_chars)
        self._layout.set_caption(len(self.caption_lines), self._layout.caption_bottom)
        if root == ROOT:
            clear(vis, ROOT)
        else:
            vis[root].delete()
        self._draw()
        if root == ROOT:
            aim(vis, ROOT, self.box)
            setattr(vis.window, _SCENE_ATTR, self)

    @staticmethod
    def drawn_in(vis: meshcat.Visualizer) -> Scene | None:
        """Return the scene last drawn alone through ``vis``'s window, or None."""
        scene = getattr(getattr(vis, "window", None), _SCENE_ATTR, None)
        return scene if isinstance(scene, Scene) else None

    @property
    def box(self) -> tuple[float, float, float, float]:
        """The x-y box (xmin, xmax, ymin, ymax) of the arm over its frame, the bar and the text, in its frame [m]."""
        return self._layout.box

    def end_effector(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the end effector E at the absolute angles ``q`` [rad] in the base frame [m] (3 values)."""
        return self.links.end_effector(_inputs.configuration(q, "q"))

    # -- drawing ---------------------------------------------------------------
    def _draw(self) -> None:
        vis, root = self.vis, self.root
        self.links.load(vis, root)
        axis = vis[f"{root}/motor_axis"]
        axis.set_object(mg.Cylinder(0.12, 0.008), mg.MeshLambertMaterial(color=AXIS_COLOUR))
        rot = np.eye(4)
        rot[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]  # meshcat cylinders run along y: turn it along z
        axis.set_transform(rot)
        vis[f"{root}/end_effector"].set_object(mg.Sphere(0.02), mg.MeshLambertMaterial(color=EE_COLOUR))
        self._draw_indicator()
        if self.caption_lines:
            layout = self._layout
            self._draw_text("caption", self.caption_lines, layout.caption_y, layout.caption_w, layout.caption_h,
                            True, rows=layout.rows)

    def _draw_text(self, name: str, lines: Sequence[str], y: float, width: float, height: float, centre: bool,
                   rows: int | None = None) -> None:
        """Draw lines of text (``rows`` tall) on a white plate ``width`` x ``height`` [m] centred at (bar x, ``y``)
        [m]."""
        pixels = (1024, max(16, int(round(1024 * height / width))))
        texture = mg.ImageTexture(image=mg.PngImage(label_png(lines, *pixels, centre=centre, rows=rows)))
        plate = self.vis[f"{self.root}/{name}"]
        plate.set_object(mg.Box([width, height, 0.001]), mg.MeshBasicMaterial(map=texture))
        plate.set_transform(translation(self._layout.bar_x, y, 0.02))

    def _rewrap_caption(self, line: float) -> None:
        """Wrap the caption again for lines ``line`` [m] tall (arms side by side share one line height)."""
        self._layout.set_line(line)
        self.caption_lines = caption_lines(self.caption, self._layout.caption_chars)

    def _align_caption(self, rows: int, bottom: float) -> None:
        """Redraw the caption ``rows`` lines tall, its lower edge at ``bottom`` [m] (arms side by side align theirs)."""
        layout = self._layout
        if self.caption_lines:
            layout.set_caption(rows, bottom)
            self._draw_text("caption", self.caption_lines, layout.caption_y, layout.caption_w, layout.caption_h,
                            True, rows=rows)

    def _draw_indicator(self) -> None:
        """Draw the base-moment bar on its track with three ticks, and its label, below the arm."""
        layout = self._layout
        ind = self.vis[f"{self.root}/base_moment"]
        ind.set_transform(translation(layout.bar_x, layout.bar_y, 0.02))
        L = layout.bar_half
        ind["track"].set_object(mg.Box([2 * L, 0.006, 0.002]), mg.MeshBasicMaterial(color=TRACK_COLOUR))
        for i, x in enumerate((-L, 0.0, L)):
            ind[f"tick{i}"].set_object(mg.Box([0.004, 0.03, 0.002]), mg.MeshBasicMaterial(color=0x555555))
            ind[f"tick{i}"].set_transform(translation(x, 0.0, 0.0))
        # The bar's group is scaled along x by moment / scale; its box spans [0, L],
        # so it grows from the zero tick: to the right for a positive moment.
        ind["bar/box"].set_object(mg.Box([L, 0.022, 0.004]), mg.MeshBasicMaterial(color=BAR_COLOUR))
        ind["bar/box"].set_transform(translation(L / 2, 0.0, 0.002))
        self._draw_text("label", [f"base moment n_z: end tick = \u00b1{self.scale:.3g} N m"], layout.label_y,
                        layout.label_w, layout.label_h, False)
        ind.set_property("visible", True)

    def draw_path(self, points: ArrayLike) -> None:
        """Draw the end effector's path, points (3, K) in the base frame [m], as a magenta line (K >= 2)."""
        pts = np.asarray(points, dtype=np.float32)
        if pts.ndim == 2 and pts.shape[0] == 3 and pts.shape[1] > 1:
            self.vis[f"{self.root}/ee_path"].set_object(mg.Line(mg.PointsGeometry(pts),
                                                                mg.LineBasicMaterial(color=PATH_COLOUR)))

    def _shift(self, dx: float) -> None:
        """Move this arm's whole drawing by ``dx`` along x [m] (an arm of several, see :func:`draw_side_by_side`)."""
        self.vis[self.root].set_transform(translation(dx, 0.0, 0.0))

    # -- moving ----------------------------------------------------------------
    def place(self, q: ArrayLike, into: meshcat.animation.AnimationFrameVisualizer | None = None
              ) -> NDArray[np.float64]:
        """Place the links and the end effector at the absolute angles ``q`` [rad].

        The tree joint angles ``robot.tree_q(q)`` satisfy the loop closures, so the three
        parallelograms close on screen.

        Args:
            q: Absolute angles q1, q2, q3 [rad].
            into: Where to write: None for the live scene, or a ``meshcat.animation`` frame
                (``anim.at_frame(vis, k)``) to key the poses there.

        Returns:
            The end effector E in the base frame [m] (3 values).
        """
        target = self.vis if into is None else into
        ee = self.links.place(_inputs.configuration(q, "q"), target)
        target[f"{self.root}/end_effector"].set_transform(translation(*ee))
        return ee

    #: The parts that ride on a floating base: the links, the motor axis and the spacecraft's body (the tip too).
    _ON_BASE = ("visuals", "motor_axis", "spacecraft")

    def draw_spacecraft(self, cm: ArrayLike = (0.0, 0.0), size: float = 0.3) -> None:
        """Draw a floating base's body: a translucent grey square ``size`` [m] wide centred on its CM (x, y) [m] in
        the base frame, behind the links; it moves with :meth:`place_base`."""
        c = np.asarray(cm, dtype=float).reshape(2)
        body = self.vis[f"{self.root}/spacecraft"]
        body["body"].set_object(mg.Box([size, size, 0.002]),
                                mg.MeshLambertMaterial(color=0x9E9E9E, opacity=0.5, transparent=True))
        body["body"].set_transform(translation(float(c[0]), float(c[1]), -0.03))

    def place_base(self, pose: ArrayLike, into: meshcat.animation.AnimationFrameVisualizer | None = None,
                   tip: ArrayLike | None = None) -> None:
        """Put the base frame (and the arm, the motor axis and the spacecraft body on it) at the base pose
        ``(x, y, theta)`` [m, m, rad] in the scene's frame, live or in an animation frame; with ``tip`` (the end
        effector in the base frame, what :meth:`place` returns [m]) the tip's marker too."""
        x, y, th = (float(v) for v in np.asarray(pose, dtype=float).reshape(3))
        T = translation(x, y)
        T[:2, :2] = [[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]]
        target = self.vis if into is None else into
        for part in self._ON_BASE:
            target[f"{self.root}/{part}"].set_transform(T)
        if tip is not None:
            target[f"{self.root}/end_effector"].set_transform(T @ translation(*np.asarray(tip, dtype=float)[:3]))

    def show_moment(self, value: float, into: meshcat.animation.AnimationFrameVisualizer | None = None) -> None:
        """Show the z moment on the base [N m] on the bar (clipped at the end ticks).

        Args:
            value: The z moment the manipulator exerts on its base [N m].
            into: None for the live scene, or a ``meshcat.animation`` frame to key it there.
        """
        scale = _bar_scale(_inputs.moment(value), self.scale)
        if into is None:
            self.vis[f"{self.root}/base_moment/bar"].set_property("scale", scale)
        else:  # an animation frame's set_property takes the three.js type too
            into[f"{self.root}/base_moment/bar"].set_property("scale", "vector3", scale)


def draw_side_by_side(vis: meshcat.Visualizer, arm: Arm | Robot, frames: Sequence[ArrayLike],
                      moment_scale: float, captions: Sequence[str]) -> list[Scene]:
    """Draw one arm per frame side by side, left to right, each with its own bar and caption, one scale.

    Arm ``i`` is drawn under ``/meshcat/zrm/motion<i>`` (see :class:`Scene`), shifted along x so that
    the arms and their text do not overlap (a :data:`SIDE_BY_SIDE_GAP` between them); the camera
    frames them all. The captions are aligned: lines of one height (the smallest arm's), plates as many
    lines tall (the longest caption's), their lower edges at one height, above the tallest arm. The window
    then remembers no single scene (:func:`set_configuration` asks for :func:`draw_robot`): move the arms
    through the returned scenes.

    Args:
        vis: A meshcat visualizer (``LoopbackServer().visualizer()``).
        arm: The :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`), drawn once per frame.
        frames: Per arm, the configurations (M, 3) [rad] it must be seen whole over.
        moment_scale: Moment of a full half-length bar [N m], the same for every arm.
        captions: Per arm, the line drawn above it.

    Returns:
        The scenes, left to right.

    Raises:
        ViewerError: Bad inputs (as for :class:`Scene`), or not as many captions as frames.
    """
    _inputs.visualizer(vis)
    if isinstance(captions, str) or len(captions) != len(frames) or not len(frames):
        raise ViewerError(f"give one caption per arm ({len(frames)} arms); got "
                          f"{'one string' if isinstance(captions, str) else len(captions)}")
    _inputs.moment_scale(moment_scale)
    clear(vis, ROOT)
    robot = _inputs.robot_of(arm)
    scenes = [Scene(vis, robot, frame, moment_scale, caption=str(caption), root=f"{ROOT}/motion{i}")
              for i, (frame, caption) in enumerate(zip(frames, captions, strict=True))]
    line = min(scene._layout.caption_line_h for scene in scenes)
    for scene in scenes:
        scene._rewrap_caption(line)
    rows = max(len(scene.caption_lines) for scene in scenes)
    bottom = max(scene._layout.caption_bottom for scene in scenes)
    for scene in scenes:
        scene._align_caption(rows, bottom)
    left = scenes[0].box[0]
    right, ymin, ymax = left - SIDE_BY_SIDE_GAP, np.inf, -np.inf
    for scene in scenes:
        x0, x1, y0, y1 = scene.box
        dx = right + SIDE_BY_SIDE_GAP - x0  # 0 for the first arm
        scene._shift(dx)
        right, ymin, ymax = x1 + dx, min(ymin, y0), max(ymax, y1)
    aim(vis, ROOT, (left, right, float(ymin), float(ymax)))
    setattr(vis.window, _SCENE_ATTR, None)
    return scenes


def draw_robot(vis: meshcat.Visualizer, arm: Arm | Robot, q: ArrayLike | None = None, *,
               moment_scale: float = 1.0, frame: ArrayLike | None = None, caption: str = "") -> Scene:
    """Draw the manipulator in the meshcat scene and aim the camera at its plane.

    Puts every link's URDF visual under ``/meshcat/zrm/visuals`` coloured by link set (through
    Pinocchio's MeshcatVisualizer), the motor axis (a dark post at O), the end effector E (a magenta
    ball), and the base-moment indicator (a bar on a grey track below the arm with a label giving its
    scale). Hides meshcat's grid and axes, sets a white background and a camera looking down -z at the
    x-y plane. Then places the links at ``q``.

    Args:
        vis: A meshcat visualizer (``LoopbackServer().visualizer()``).
        arm: The :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`).
        q: Absolute angles [rad]; default :data:`DEFAULT_Q`.
        moment_scale: Moment shown by a full half-length bar [N m].
        frame: Configurations (M, 3) [rad] the camera must see whole; default ``[q]``.
        caption: The text drawn above the arm (wrapped, see :func:`caption_lines`); none if empty.

    Returns:
        The :class:`Scene` drawn.

    Raises:
        ViewerError: A bad configuration or scale, or a visual the viewer cannot draw.
    """
    q0 = _inputs.configuration(DEFAULT_Q if q is None else q, "q")
    scene = Scene(vis, _inputs.robot_of(arm), q0 if frame is None else frame, moment_scale, caption=caption)
    scene.place(q0)
    return scene


def _scene_of(vis: meshcat.Visualizer, robot: Robot | None = None) -> Scene:
    """Return the scene drawn in ``vis`` (of ``robot``, if given), or raise the error naming the fix."""
    scene = Scene.drawn_in(vis)
    if scene is None or (robot is not None and scene.robot is not robot):
        raise ViewerError("this robot is not drawn in that visualizer; call draw_robot(vis, robot) first")
    return scene


def set_configuration(vis: meshcat.Visualizer, arm: Arm | Robot, q: ArrayLike,
                      base_moment: float | None = None) -> None:
    """Place the links drawn by :func:`draw_robot` at the absolute angles ``q`` (see :meth:`Scene.place`).

    Args:
        vis: The visualizer the robot was drawn in.
        arm: The same arm (or its robot).
        q: Absolute angles q1, q2, q3 [rad].
        base_moment: If given, also show this z base moment [N m].

    Raises:
        ViewerError: The robot is not drawn in ``vis``, or bad angles or moment.
    """
    scene = _scene_of(vis, _inputs.robot_of(arm))
    scene.place(q)
    if base_moment is not None:
        scene.show_moment(base_moment)


def set_base_moment(vis: meshcat.Visualizer, moment: float, scale: float | None = None) -> None:
    """Show the z moment on the base [N m] on the indicator drawn by :func:`draw_robot`.

    Args:
        vis: The visualizer the robot was drawn in.
        moment: The z moment the manipulator exerts on its base [N m].
        scale: Moment of a full half-length bar [N m]; default the one drawn on the label.

    Raises:
        ViewerError: Nothing is drawn in ``vis``, or a non-finite moment or bad scale.
    """
    scene = _scene_of(vis)
    value = _inputs.moment(moment)
    full = scene.scale if scale is None else _inputs.moment_scale(scale)
    vis[f"{scene.root}/base_moment/bar"].set_property("scale", _bar_scale(value, full))
