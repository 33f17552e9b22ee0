"""Tests of zrm_pin.model.urdf_writer: the generated file, what standard parsers and tools see in it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from lxml import etree

from zrm_pin import TABLE_I
from zrm_pin.model import urdf_writer
from zrm_pin.model.hardware import Motors
from zrm_pin.model.robot import load_robot
from zrm_pin.model.urdf import default_urdf_path, parse_mechanism
from zrm_pin.model.urdf_writer import urdf_string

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


def _write(tmp_path, text):
    p = tmp_path / "bad.urdf"
    p.write_text(text)
    return p


_GEARED = Motors(rotor_inertia=(1e-4, 2e-4, 3e-4), gear_ratio=(50.0, 30.0, 20.0))


def _drake(tag: str) -> str:
    return f"{{{urdf_writer.DRAKE_NAMESPACE}}}{tag}"


@pytest.mark.parametrize("motors", [None, _GEARED])
def test_transmissions_declare_the_three_motors_and_their_gears(motors, tmp_path):
    """One SimpleTransmission with an effort interface on each of j1, j2, j3 and none elsewhere; reduction = N."""
    root = etree.fromstring(urdf_string(TABLE_I, motors=motors).encode())
    ts = root.findall("transmission")
    assert [t.find("joint").get("name") for t in ts] == ["j1", "j2", "j3"]
    gears = (1.0, 1.0, 1.0) if motors is None else motors.gear_ratio
    for t, n in zip(ts, gears, strict=True):
        assert t.findtext("type") == "transmission_interface/SimpleTransmission"
        assert t.find("joint").findtext("hardwareInterface") == "hardware_interface/EffortJointInterface"
        assert float(t.find("actuator").findtext("mechanicalReduction")) == n
    rotors = [t.find(f"actuator/{_drake('rotor_inertia')}") for t in ts]
    if motors is None:
        assert rotors == [None] * 3
    else:
        assert [float(r.get("value")) for r in rotors] == list(motors.rotor_inertia)
    load_robot(_write(tmp_path, urdf_string(TABLE_I, motors=motors)))  # the reader takes them


def test_urdf_parser_py_sees_the_motors():
    """urdf_parser_py (ROS's reader, a test dependency) reads three transmissions on the motor joints."""
    import urdf_parser_py.urdf as upp
    robot = upp.URDF.from_xml_string(urdf_string(TABLE_I, motors=_GEARED).encode())
    assert [[j.name for j in t.joints] for t in robot.transmissions] == [["j1"], ["j2"], ["j3"]]
    assert [t.actuators[0].mechanicalReduction for t in robot.transmissions] == list(_GEARED.gear_ratio)


def test_the_file_states_gravity_and_the_closures_where_a_reader_sees_them():
    """The top comment names the closures, the motors and gravity along -y; Drake's ball constraints are them."""
    comment = XML.split("<robot", 1)[0]
    assert "closed chain" in comment and "gravity is along -y" in comment and "j1, j2, j3" in comment
    for c in parse_mechanism(XML).closures:
        assert f"{c.name}: the point ({c.point1[0]!r}, 0, 0) of {c.link1}" in comment
    root = etree.fromstring(XML.encode())
    assert root.find("zrm_gravity").get("direction") == "0 -1 0"
    balls = [(b.find(_drake("ball_constraint_body_A")).get("name"),
              tuple(float(v) for v in b.find(_drake("ball_constraint_p_AP")).get("value").split()),
              b.find(_drake("ball_constraint_body_B")).get("name"),
              tuple(float(v) for v in b.find(_drake("ball_constraint_p_BQ")).get("value").split()))
             for b in root.findall(_drake("ball_constraint"))]
    assert balls == [(c.link1, c.point1, c.link2, c.point2) for c in parse_mechanism(XML).closures]


def test_standard_tools_still_load_the_file_as_before():
    """Pinocchio, yourdfpy, MuJoCo and check_urdf (when installed) load urdf/zrm.urdf unedited: the nine-joint tree."""
    import shutil
    import subprocess

    import mujoco

    path = ROOT / "urdf" / "zrm.urdf"
    assert pin.buildModelFromUrdf(str(path)).nq == 9
    assert len(yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=False).robot.joints) == 9
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.njnt == 9 and np.allclose(model.jnt_axis, [0, 0, 1])
    tool = shutil.which("check_urdf")
    if tool is not None:
        out = subprocess.run([tool, str(path)], capture_output=True, text=True, timeout=60)
        assert out.returncode == 0 and "Successfully Parsed" in out.stdout, out.stderr
