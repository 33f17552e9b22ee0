"""Real arms' URDFs from the ``example-robot-data`` package (the Panda, the UR arms, Kinova, iiwa and more).

``example-robot-data`` (PyPI) ships its robots' URDFs, with inertials, under its install prefix; this module
finds them through the package's installed file list, so no path is typed in. Install it with
``pip install example-robot-data`` (it is a test dependency of zrm_pin).
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

from ..errors import InputFileError

__all__ = ["ARMS", "robot_urdf", "robots_folder"]

#: Short names of a few arms and their URDFs inside example-robot-data's ``robots`` folder.
ARMS = {
    "panda": "panda_description/urdf/panda.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur5_gripper": "ur_description/urdf/ur5_gripper.urdf",
}


def robots_folder() -> Path | None:
    """example-robot-data's ``robots`` folder (found through the package's installed file list), or None when the
    package is not installed. Its meshes' ``package://example-robot-data/...`` resolve under its grandparent."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in dist.files or ():
        if "example-robot-data/robots/" in str(f):
            return next(p for p in Path(str(dist.locate_file(f))).parents if p.name == "robots")
    return None


def robot_urdf(name: str) -> Path:
    """The path of an example-robot-data URDF: a short name of :data:`ARMS` or a path inside ``robots/``.

    Raises:
        InputFileError: The package is not installed, or has no such file.
    """
    relative = ARMS.get(name, name)
    folder = robots_folder()
    if folder is None:
        raise InputFileError(relative, "example-robot-data is not installed; pip install example-robot-data")
    if (folder / relative).is_file():
        return folder / relative
    raise InputFileError(relative, f"example-robot-data has no robots/{relative}; give one of "
                         f"{', '.join(sorted(ARMS))} or a path inside its robots folder")
