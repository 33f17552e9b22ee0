"""Tests of zrm_pin.multibody.urdf: reading any arm's URDF safely, its closures, gravity, assembly and actuators."""

from __future__ import annotations

from pathlib import Path

import pytest

from zrm_pin.errors import InputFileError, UrdfError
from zrm_pin.multibody import parse_urdf, read_urdf, robot_urdf
from zrm_pin.multibody.urdf import MAX_URDF_BYTES

ROOT = Path(__file__).resolve().parents[2]
PLANAR = ROOT / "urdf" / "zrm.urdf"

TWO_LINKS = """<robot name="two">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  {extra}
</robot>"""

DRAKE = """<drake:ball_constraint xmlns:drake="http://drake.mit.edu">
    <drake:ball_constraint_body_A name="a"/><drake:ball_constraint_p_AP value="1 0 0"/>
    <drake:ball_constraint_body_B name="b"/><drake:ball_constraint_p_BQ value="0 1 0"/>
  </drake:ball_constraint>"""


def _two(extra: str = "") -> str:
    return TWO_LINKS.format(extra=extra)


def test_planar_file_reads_three_closures_spelled_both_ways_once():
    """``urdf/zrm.urdf`` declares each of its three closures twice (zrm and Drake spellings): they are read once
    each, with the file's gravity (-y), its three actuated joints and its nine-joint assembly."""
    f = read_urdf(PLANAR)
    assert [c.name for c in f.closures] == ["R", "U", "W"]
    assert f.gravity_direction == (0.0, -1.0, 0.0)
    assert f.actuated == ("j1", "j2", "j3")
    assert [name for name, _ in f.assembly] == [f"j{i}" for i in range(1, 10)]
    assert f.links[0] == "base_link" and len(f.links) == 10 and len(f.joint_names) == 9


def test_drake_closures_alone_are_read_numbered():
    """A file with only Drake's ball constraint gives one closure ``ball1`` with its two links and points [m]; a
    zrm closure joining the same points (either way round) is not read twice, another one is."""
    f = parse_urdf(_two(DRAKE))
    assert len(f.closures) == 1
    c = f.closures[0]
    assert (c.name, c.link1, c.point1, c.link2, c.point2) == ("ball1", "a", (1.0, 0.0, 0.0), "b", (0.0, 1.0, 0.0))
    same = '<zrm_loop_closure name="S" link1="b" xyz1="0 1 0" link2="a" xyz2="1 0 0"/>'
    other = '<zrm_loop_closure name="T" link1="b" xyz1="0 1 0.5" link2="a" xyz2="1 0 0"/>'
    assert [c.name for c in parse_urdf(_two(same + DRAKE)).closures] == ["S"]
    assert [c.name for c in parse_urdf(_two(other + DRAKE)).closures] == ["T", "ball1"]


def test_defaults_and_gravity_direction():
    """Without annotations gravity is along -z and there are no closures, actuators or assembly; a given gravity
    direction is made a unit vector."""
    f = parse_urdf(_two())
    assert f.gravity_direction == (0.0, 0.0, -1.0)
    assert f.closures == () and f.actuated == () and f.assembly == ()
    g = parse_urdf(_two('<zrm_gravity direction="0 3 -4"/>')).gravity_direction
    assert g == pytest.approx((0.0, 0.6, -0.8), abs=1e-15)


def test_example_robot_data_urdfs_are_read():
    """The Panda's and the UR5's URDFs from example-robot-data are read (links and joints listed, no closures)."""
    for name, link in (("panda", "panda_link0"), ("ur5", "base_link")):
        f = read_urdf(robot_urdf(name))
        assert link in f.links and f.closures == ()


@pytest.mark.parametrize("text, words", [
    ("not xml at all", "is not well-formed XML"),
    ("<sdf version='1.6'/>", "root element is <sdf>, not <robot>"),
    ("<robot name='x'/>", "has no <link>"),
    ('<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY e SYSTEM "file:///etc/passwd">]><robot>&e;</robot>',
     "declares a DOCTYPE or entities"),
    (_two('<zrm_loop_closure name="R" link1="a" xyz1="0 0 0" link2="nowhere" xyz2="0 0 0"/>'),
     "names link 'nowhere', which the file does not have"),
    (_two('<zrm_loop_closure name="R" link1="a" xyz1="0 0" link2="b" xyz2="0 0 0"/>'),
     "give three finite numbers [m]"),
    (_two('<zrm_loop_closure name="R" link1="a" xyz1="0 0 nan" link2="b" xyz2="0 0 0"/>'),
     "give three finite numbers [m]"),
    (_two(DRAKE.replace('<drake:ball_constraint_p_BQ value="0 1 0"/>', "")), "has no <drake:ball_constraint_p_BQ>"),
    (_two('<zrm_gravity direction="0 0 0"/>'), "<zrm_gravity direction> is zero"),
    (_two('<zrm_assembly joints="j" values="1 2"/>'), "as many finite values"),
    (_two('<zrm_assembly joints="j" values="x"/>'), "as many finite values"),
])
def test_bad_files_are_refused_in_one_line(text, words):
    """Text that is not a URDF, entities, a closure naming a missing link or with bad points, a Drake closure
    missing a part, a zero gravity direction or a bad assembly: one ``UrdfError`` line naming it."""
    with pytest.raises(UrdfError) as info:
        parse_urdf(text, "arm.urdf")
    message = str(info.value)
    assert words in message and "\n" not in message and message.startswith("arm.urdf")


def test_files_too_large_or_missing_are_refused(tmp_path):
    """A file beyond the size bound, and a file that is not there, are refused in one line naming the file."""
    big = tmp_path / "big.urdf"
    big.write_bytes(b"<robot>" + b" " * MAX_URDF_BYTES + b"</robot>")
    with pytest.raises(InputFileError) as info:
        read_urdf(big)
    assert "big.urdf" in str(info.value) and "\n" not in str(info.value)
    with pytest.raises(InputFileError) as info:
        read_urdf(tmp_path / "gone.urdf")
    assert "gone.urdf" in str(info.value)
