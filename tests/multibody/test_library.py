"""Tests of zrm_pin.multibody.library: example-robot-data's robots folder and its arms' URDFs."""

from __future__ import annotations

import pytest

from zrm_pin.errors import InputFileError
from zrm_pin.multibody.library import ARMS, robot_urdf, robots_folder


def test_each_short_name_is_a_urdf_in_the_robots_folder():
    """Each short name of ARMS names a URDF file inside the installed robots folder, the same file as its path
    there; the folder's grandparent holds the package named in the meshes' package:// paths."""
    folder = robots_folder()
    assert folder is not None and folder.name == "robots"
    assert (folder.parent.parent / "example-robot-data" / "robots").is_dir()
    for name, relative in ARMS.items():
        path = robot_urdf(name)
        assert path.is_file() and path == folder / relative == robot_urdf(relative)
        assert "<robot" in path.read_text()


def test_a_missing_robot_is_refused_naming_the_choices():
    """A name that is neither a short name nor a file inside the robots folder is one line naming the choices."""
    with pytest.raises(InputFileError, match="has no robots/nowhere.urdf; give one of panda, ur5, ur5_gripper"):
        robot_urdf("nowhere.urdf")
