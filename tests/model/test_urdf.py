"""Tests of zrm_pin.urdf: the generated file, standard parsers, and untrusted input."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from zrm_pin import TABLE_I, InputFileError, UrdfError
from zrm_pin.model.robot import load_robot
from zrm_pin.model.urdf import default_urdf_path, parse_mechanism, urdf_string

from ..hostile import GOOD_URDF

ROOT = Path(__file__).resolve().parents[2]
XML = urdf_string(TABLE_I)


def test_checked_in_urdf_is_what_the_generator_writes():
    """urdf/zrm.urdf and the packaged copy equal the generator's output for Table I today."""
    assert (ROOT / "urdf" / "zrm.urdf").read_text() == XML
    assert default_urdf_path().read_text() == XML


def test_standard_parsers_load_the_file_unmodified():
    """Pinocchio and yourdfpy load the file as is: nine revolute joints about z, every link with a visual."""
    model = pin.buildModelFromUrdf(str(ROOT / "urdf" / "zrm.urdf"))
    assert model.nq == 9 and model.njoints == 10
    robot = yourdfpy.URDF.load(str(ROOT / "urdf" / "zrm.urdf"), load_meshes=False, build_scene_graph=False)
    assert len(robot.robot.joints) == 9
    assert all(j.type == "revolute" and np.allclose(j.axis, [0, 0, 1]) for j in robot.robot.joints)
    assert all(link.visuals for link in robot.robot.links)


def test_inertias_sit_at_the_notes_cms():
    """Each link's inertial origin is at its CM of the mechanism notes (sign per link)."""
    model = pin.buildModelFromXML(XML)
    sign = (1, 1, 1, 1, -1, 1, 1, -1, -1)
    for i in range(9):
        inertia = model.inertias[model.getJointId(f"j{i + 1}")]
        assert inertia.mass == TABLE_I.m[i]
        assert inertia.lever[0] == pytest.approx(sign[i] * TABLE_I.lc[i])
        assert inertia.inertia[2, 2] == pytest.approx(TABLE_I.I[i])


def test_three_closures_are_declared():
    """The file declares the link sets and the closures R, U, W that standard parsers ignore."""
    mech = parse_mechanism(XML)
    assert [c.name for c in mech.closures] == ["R", "U", "W"]
    assert sorted(mech.link_sets.values()) == [1, 1, 1, 2, 2, 2, 3, 3, 3]


def _write(tmp_path, text):
    p = tmp_path / "bad.urdf"
    p.write_text(text)
    return p


def test_not_a_tree_is_rejected_naming_the_joint(tmp_path):
    """A link with two parents is refused with the joint named (Pinocchio would accept it)."""
    bad = XML.replace("</robot>", '<joint name="j10" type="revolute"><parent link="link4"/><child link="link5"/>'
                      '<axis xyz="0 0 1"/></joint></robot>')
    with pytest.raises(UrdfError, match="link 'link5' has two parent joints .*'j10'") as info:
        load_robot(_write(tmp_path, bad))
    assert info.value.item == "j10"


def test_open_closure_is_rejected_naming_it(tmp_path):
    """A declared closure whose points do not meet is refused with its name."""
    bad = XML.replace('link2="link9" xyz2="0.2 0.0 0.0"', 'link2="link9" xyz2="0.25 0.0 0.0"')
    assert bad != XML
    with pytest.raises(UrdfError, match="closure 'W'.*open by 0.05"):
        load_robot(_write(tmp_path, bad))


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot name="r">&x;</robot>',
         "DOCTYPE"),
        ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;&a;"><!ENTITY c "&b;&b;&b;">]>'
         '<robot name="r">&c;</robot>', "DOCTYPE"),
        ("<robot", "not well-formed"),
        ("<sdf/>", "not <robot>"),
        ('<robot name="r"><link name="a"/><link name="a"/></robot>', "defined twice"),
        ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="prismatic"><parent link="a"/>'
         '<child link="b"/></joint></robot>', "revolute"),
        ('<robot name="r"><link name="a"/><joint name="j" type="revolute"><parent link="a"/>'
         '<child link="zz"/></joint></robot>', "not defined"),
        ('<robot name="r"><link name="a"/><link name="b"/></robot>', "2 trees"),
        (XML.replace('<zrm_loop_closure name="R"', '<x name="R"').replace('<zrm_loop_closure name="U"', '<x name="U"')
         .replace('<zrm_loop_closure name="W"', '<x name="W"'), "no <zrm_loop_closure>"),
        (XML.replace('links="link1 link4 link6"', 'links="link1 link6"'), "no <zrm_link_set>"),
    ],
)
def test_untrusted_files_are_refused_clearly(tmp_path, text, pattern):
    """Entities, bombs, malformed XML and non-mechanism files give one clear UrdfError."""
    with pytest.raises(UrdfError, match=pattern):
        load_robot(_write(tmp_path, text))


def test_missing_empty_and_directory_paths(tmp_path):
    """A missing file, an empty file and a directory are input-file errors."""
    with pytest.raises(InputFileError, match="does not exist"):
        load_robot(tmp_path / "nope.urdf")
    with pytest.raises(InputFileError, match="empty"):
        load_robot(_write(tmp_path, ""))
    with pytest.raises(InputFileError, match="directory"):
        load_robot(tmp_path)


def test_joint_out_of_the_plane_is_refused(tmp_path):
    """A joint placed above the plane or tilted out of it is refused, naming the joint."""
    for bad in ('<origin xyz="0.5 0 0.1" rpy="0 0 0"/>', '<origin xyz="0.5 0 0" rpy="0.2 0 0"/>'):
        text = XML.replace('<origin xyz="0.5 0 0" rpy="0 0 0"/>', bad, 1)
        assert text != XML
        with pytest.raises(UrdfError, match="out of the plane"):
            load_robot(_write(tmp_path, text))


def test_utf16_urdf_is_read():
    """A valid URDF saved as UTF-16 loads into the same model as the UTF-8 one."""
    text = GOOD_URDF.replace('version="1.0"?>', 'version="1.0" encoding="UTF-16"?>')
    path = Path(os.environ.get("TMPDIR", "/tmp")) / f"zrm-utf16-{os.getpid()}.urdf"
    try:
        path.write_bytes(text.encode("utf-16"))
        robot = load_robot(path)
    finally:
        path.unlink(missing_ok=True)
    q = np.array([1.7, 3.0, 4.0])
    np.testing.assert_allclose(robot.mass_matrix(q), load_robot(TABLE_I).mass_matrix(q), atol=1e-14)
