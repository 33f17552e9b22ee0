"""The camera of a meshcat scene and the stage it looks at: a white page, the drawing centred, seen whole from above.

The mechanism moves in the x-y plane; the camera looks down the z axis at that plane, with x to the right and y up.
:func:`clear` removes a drawing and meshcat's grid, axes and background; :func:`aim` shifts the drawing so that a
box of it is centred and moves the camera back until all of it is seen. MeshcatVisualizer's camera helpers call
methods meshcat 0.3.2 lacks, so the camera properties are set on the scene tree (see :func:`_set_camera`).
:func:`translation` is the transform of a shift, by which the drawing (and each part of it) is placed.

Units: lengths [m], angles [deg].
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    import meshcat

__all__ = ["FOV_DEG", "aim", "clear", "translation"]

#: Vertical field of view of the camera [deg].
FOV_DEG = 40.0


def translation(x: float, y: float, z: float = 0.0) -> NDArray[np.float64]:
    """Return the 4 x 4 homogeneous transform of a shift by (x, y, z) [m]."""
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def clear(vis: meshcat.Visualizer, root: str) -> None:
    """Remove the drawing under ``root`` and meshcat's grid, axes and background (a white page)."""
    vis[root].delete()
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    vis["/Background"].set_property("visible", False)


def aim(vis: meshcat.Visualizer, root: str, box: tuple[float, float, float, float]) -> None:
    """Centre the drawing under ``root`` on ``box`` (x-y [m]) and move the camera back until all of it is seen.

    The camera's orbit target is the world origin: the drawing is shifted so that the middle of
    ``box`` sits there (the drawing's own O is the motor axis).
    """
    xmin, xmax, ymin, ymax = box
    vis[root].set_transform(translation(-(xmin + xmax) / 2, -(ymin + ymax) / 2, 0.0))
    half_h, half_w = (ymax - ymin) / 2, max(xmax - xmin, 0.2) / 2
    # Perspective camera; allow a 4:3 window and a margin.
    _set_camera(vis, 1.2 * max(half_h, half_w / (4 / 3)) / np.tan(np.radians(FOV_DEG / 2)) + 0.05)


def _set_camera(vis: meshcat.Visualizer, distance: float) -> None:
    """Look down -z at the x-y plane from ``distance`` [m], x to the right and y up (three.js is Y-up).

    meshcat 0.3.2's camera is ``/Cameras/default/rotated/<object>``; the
    ``rotated`` node turns meshcat's z-up frame into three.js's Y-up one, so the
    camera position is given in three.js axes: (x, y, z) there is meshcat's
    (x, -z, y). Its OrbitControls always aim at the world origin with three.js
    Y (meshcat z) as up, which is degenerate for a view straight down meshcat
    z; so the camera sits a little toward meshcat -y (a 1 degree tilt), which
    fixes the roll with meshcat y up on the screen. The scene root is shifted
    instead of the camera to centre the picture (see :func:`aim`).
    """
    d = float(distance)
    tilt = np.radians(1.0)
    vis["/Cameras/default"].set_transform(np.eye(4))
    cam = vis["/Cameras/default/rotated/<object>"]
    cam.set_property("position", [0.0, d * np.cos(tilt), d * np.sin(tilt)])
    cam.set_property("near", 0.01)
    cam.set_property("far", 100.0)
    cam.set_property("fov", FOV_DEG)
