"""The manipulator's links in meshcat, loaded and placed by Pinocchio's MeshcatVisualizer.

:class:`Links` is the part of the scene that Pinocchio does: ``pinocchio.visualize.MeshcatVisualizer``
builds the URDF's visual geometry (a box per link, a cylinder for the base), names each one
``<root>/visuals/<geometry>`` (``link1_0``, ..., ``base_link_0``), draws it from its coal shape in its
``meshColor`` (set here to the colour of the link's set, :data:`zrm_pin.model.urdf.SET_COLOURS`), and places
it with ``display(theta)``: ``forwardKinematics`` then ``updateGeometryPlacements``, and
``viewer[name].set_transform(T)`` for every visual. A ``meshcat.animation`` frame offers the same
``[name].set_transform``, so :meth:`Links.place` points ``display`` at the live scene or at a frame: live
poses and animation keys come from one path.

Only visuals that are a box, cylinder or sphere are taken, and they are checked in the URDF text before
Pinocchio reads it: a ``<mesh>`` would make it open a file named by the (untrusted) URDF.

MeshcatVisualizer is only ever given a visualizer (``initViewer(viewer=vis)``), so it never starts a server.
meshcat and ``pinocchio.visualize`` are imported when a :class:`Links` is made: :func:`link_segments` (the
figures' links) needs neither.

Units: angles [rad], lengths [m].
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from lxml import etree
from numpy.typing import ArrayLike, NDArray

from .._checks import shown
from ..errors import ViewerError
from ..model.robot import Robot
from ..model.urdf import SET_COLOURS
from . import _inputs

if TYPE_CHECKING:
    import meshcat
    import meshcat.animation

    from ..arm import Arm

__all__ = ["SHAPES", "Links", "link_segments"]

#: The URDF visual shapes drawn (and framed, with their half sizes).
SHAPES = ("box", "cylinder", "sphere")


def _check_visual_tags(xml: str) -> None:
    """Refuse any visual but a box, cylinder or sphere before Pinocchio reads the URDF (a mesh is a file read)."""
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
    for link in etree.fromstring(xml.encode("utf-8"), parser).iter("link"):
        for shape in link.iterfind("visual/geometry/*"):
            if shape.tag not in SHAPES:
                raise ViewerError(f"the visual of link {shown(link.get('name') or '(unnamed)')[:60]} is a "
                                  f"<{shown(str(shape.tag))[1:-1][:40]}>; "
                                  "the viewer draws box, cylinder and sphere visuals only")


def _reason(exc: Exception) -> str:
    """Return the one line of a Pinocchio/coal error that says what went wrong."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    said = [line.removeprefix("message:").strip() for line in lines if line.startswith("message:")]
    return (said or lines or [type(exc).__name__])[0]


def _half_extent(geometry: Any) -> NDArray[np.float64]:
    """Return the half sizes of a coal box, cylinder (along z) or sphere along its own axes [m]."""
    kind = type(geometry).__name__
    if kind == "Box":
        return np.asarray(geometry.halfSide, dtype=float)
    if kind == "Cylinder":
        return np.array([geometry.radius, geometry.radius, geometry.halfLength], dtype=float)
    if kind == "Sphere":
        return np.full(3, float(geometry.radius))
    raise ViewerError(f"a visual is a {kind}; the viewer draws boxes, cylinders and spheres only")


class Links:
    """The robot's links as Pinocchio's MeshcatVisualizer draws them, coloured by link set.

    Args:
        robot: The robot.

    Attributes:
        robot: The robot.
        visualizer: Pinocchio's ``MeshcatVisualizer`` (the robot's model, its own data, the visual model).

    Raises:
        ViewerError: A visual that is not a box, cylinder or sphere, or one Pinocchio cannot build.
    """

    def __init__(self, robot: Robot) -> None:
        from pinocchio.visualize import MeshcatVisualizer

        _check_visual_tags(robot.mechanism.xml)
        try:
            visuals = pin.buildGeomFromUrdfString(robot.model, robot.mechanism.xml, pin.GeometryType.VISUAL)
        except Exception as exc:  # pinocchio raises ValueError/RuntimeError on bad visuals
            raise ViewerError(f"cannot build the visual geometry from the URDF ({_reason(exc)}); "
                              "give the robot's visuals as box, cylinder or sphere") from None
        self._half = [_half_extent(obj.geometry) for obj in visuals.geometryObjects]
        for obj in visuals.geometryObjects:
            group = robot.mechanism.link_sets.get(robot.model.frames[obj.parentFrame].name)
            if group in SET_COLOURS:
                obj.meshColor = np.array(SET_COLOURS[group])
        self.robot = robot
        self.visualizer = MeshcatVisualizer(robot.model, None, visuals)
        link, point = robot.mechanism.end_effector
        self._ee_joint = robot.model.getJointId(robot.mechanism.parents[link][0])
        self._ee_point = np.array(point, dtype=float)
        self._vis: meshcat.Visualizer | None = None

    def end_effector(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Run the forward kinematics at the absolute angles ``q`` [rad]; return E in the base frame [m] (3 values)."""
        viz = self.visualizer
        pin.forwardKinematics(viz.model, viz.data, self.robot.tree_q(q))
        return self._ee()

    def _ee(self) -> NDArray[np.float64]:
        return np.asarray(self.visualizer.data.oMi[self._ee_joint].act(self._ee_point), dtype=float)

    def extent(self, qs: NDArray[np.float64]) -> tuple[float, float, float, float]:
        """Return the x-y bounding box (xmin, xmax, ymin, ymax) of O, the visuals and E over ``qs`` (K, 3) [m]."""
        viz = self.visualizer
        corners = np.array([[sx, sy, 0.0] for sx in (-1, 1) for sy in (-1, 1)])
        pts = [np.zeros((1, 3))]
        for q in qs:
            pts.append(self.end_effector(q)[None, :])
            pin.updateGeometryPlacements(viz.model, viz.data, viz.visual_model, viz.visual_data)
            for half, M in zip(self._half, viz.visual_data.oMg, strict=True):
                pts.append((corners * half) @ M.rotation.T + M.translation)
        p = np.vstack(pts)
        return float(p[:, 0].min()), float(p[:, 0].max()), float(p[:, 1].min()), float(p[:, 1].max())

    def load(self, vis: meshcat.Visualizer, root: str) -> None:
        """Draw the visuals under ``<root>/visuals`` of ``vis`` (``initViewer(viewer=vis)``, ``loadViewerModel``)."""
        self.visualizer.initViewer(viewer=_inputs.visualizer(vis))
        self.visualizer.loadViewerModel(rootNodeName=root)
        self._vis = vis

    def place(self, q: NDArray[np.float64],
              into: meshcat.Visualizer | meshcat.animation.AnimationFrameVisualizer) -> NDArray[np.float64]:
        """Place the visuals at the absolute angles ``q`` [rad] in ``into``; return E in the base frame [m].

        Args:
            q: Absolute angles q1, q2, q3 [rad] (checked by the caller).
            into: The visualizer :meth:`load` drew in, or a frame of an animation of it
                (``anim.at_frame(vis, k)``): ``display`` writes ``into[name].set_transform(T)``.
        """
        if self._vis is None:
            raise ViewerError("the links are not drawn; call Links.load(vis, root) first")
        viz = self.visualizer
        viz.viewer = into
        try:
            viz.display(self.robot.tree_q(q))
        finally:
            viz.viewer = self._vis
        return self._ee()


def _link_points(robot: Robot) -> dict[str, NDArray[np.float64]]:
    """Return, per link, the points the mechanism fixes on it in the link's frame [m]: its joint (the frame's
    origin), its children's joints, its loop-closure points and the end effector."""
    mech, model = robot.mechanism, robot.model
    points: dict[str, list[Any]] = {link: [np.zeros(3)] for link in mech.parents}
    for joint, parent in mech.parents.values():
        if parent in points:
            points[parent].append(model.jointPlacements[model.getJointId(joint)].translation)
    for closure in mech.closures:
        points[closure.link1].append(closure.point1)
        points[closure.link2].append(closure.point2)
    link, point = mech.end_effector
    points[link].append(point)
    return {link: np.array(p, dtype=float) for link, p in points.items()}


def link_segments(arm: Arm | Robot, q: ArrayLike) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Return each link's centre line at the absolute angles ``q`` [rad], placed by the robot's own forward kinematics.

    Pinocchio's ``forwardKinematics`` at ``robot.tree_q(q)`` (whose angles close the loops) places every link's
    frame; a link's line joins the two points furthest apart of those the mechanism fixes on it (its joint,
    its children's joints, its loop-closure points, the end effector), all on the link's axis.

    Args:
        arm: The :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`).
        q: Absolute angles q1, q2, q3 [rad].

    Returns:
        Link name (``link1`` ... ``link9``, in the order of ``robot.mechanism.parents``) -> (start, end), each
        (x, y) in the base frame [m].

    Raises:
        ViewerError: ``q`` is not three finite angles, or ``arm`` is not an Arm or a Robot.
    """
    angles = _inputs.configuration(q, "q")
    robot = _inputs.robot_of(arm)
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, robot.tree_q(angles))
    out = {}
    for link, pts in _link_points(robot).items():
        joint = model.getJointId(robot.mechanism.parents[link][0])
        world = np.array([data.oMi[joint].act(p) for p in pts])[:, :2]
        gaps = np.linalg.norm(world[:, None, :] - world[None, :, :], axis=-1)
        i, j = np.unravel_index(int(np.argmax(gaps)), gaps.shape)
        out[link] = (world[i], world[j])
    return out
