"""Real arms' URDFs from the ``example-robot-data`` package (the Panda, the UR arms, Kinova, iiwa and more).

``example-robot-data`` (PyPI) ships its robots' URDFs, with inertials, under its install prefix; this module
finds them through the package's installed file list, so no path is typed in. Install it with
``pip install example-robot-data`` (it is a test dependency of zrm_pin).
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

from ..errors import InputFileError

__all__ = ["ARMS", "robot_urdf"]

#: Short names of a few arms and their URDFs inside example-robot-data's ``robots`` folder.
ARMS = {
    "panda": "panda_description/urdf/panda.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur5_gripper": "ur_description/urdf/ur5_gripper.urdf",
}


def robot_urdf(name: str) -> Path:
    """The path of an example-robot-data URDF: a short name of :data:`ARMS` or a path inside ``robots/``.

    Raises:
        InputFileError: The package is not installed, or has no such file.
    """
    relative = ARMS.get(name, name)
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise InputFileError(relative, "example-robot-data is not installed; pip install example-robot-data") \
            from None
    for f in dist.files or ():
        if str(f).endswith("robots/" + relative):
            return Path(str(dist.locate_file(f)))
    raise InputFileError(relative, f"example-robot-data has no robots/{relative}; give one of "
                         f"{', '.join(sorted(ARMS))} or a path inside its robots folder")
