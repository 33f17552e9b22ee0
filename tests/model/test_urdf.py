"""Tests of zrm_pin.model.urdf: the checking reader on the generated file, on untrusted input and on files that are
not the arm."""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st
from lxml import etree

from zrm_pin import TABLE_I, InputFileError, Params, ParamsError, UrdfError
from zrm_pin.model import urdf
from zrm_pin.model.parameters import MAX_MAGNITUDE, MIN_LENGTH_MASS
from zrm_pin.model.robot import REFERENCE_Q, load_robot
from zrm_pin.model.urdf import parse_mechanism, urdf_string

from ..conftest import PROPERTY
from ..hostile import GOOD_URDF, chain_urdf

ROOT = Path(__file__).resolve().parents[2]
XML = urdf_string(TABLE_I)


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


# --------------------------------------------------------------------------- files that are not this arm

#: Hostile URDFs of :mod:`tests.hostile` -> a word of the one-line reason they are refused with.
NOT_THE_MECHANISM = {
    "two_closures.urdf": "2 <zrm_loop_closure>", "one_closure.urdf": "1 <zrm_loop_closure>",
    "serial_arm.urdf": "4 links on 3 joints", "renamed_joint.urdf": "name it 'j5'",
    "renamed_links.urdf": "'forearm' is not one of", "no_inertial.urdf": "no <inertial>",
    "two_inertials.urdf": "2 <inertial>", "wrong_parent.urdf": "hangs it from 'link2'",
    "wrong_set.urdf": "moves it with set 1", "two_sets.urdf": "sets 1 and 2", "motor_off_axis.urdf": "base axis",
    "motor_turned.urdf": "base axis", "tip_on_link5.urdf": "on 'link5'", "two_tips.urdf": "2 <zrm_end_effector>",
    "closure_one_link.urdf": "joins 'link8' and 'link8'", "closure_twice.urdf": "once each",
    "closure_off_point.urdf": "open by 0.01 m", "joint_turned.urdf": "'R' (link4-link5) is open",
    "mass_beyond.urdf": "beyond 1e+06 kg", "inertia_zero.urdf": "izz", "long_name.urdf": "name it 'j7'",
    "chain_1mib.urdf": "no <zrm_loop_closure>",
}


@pytest.mark.parametrize("name", sorted(NOT_THE_MECHANISM))
def test_files_that_are_not_the_mechanism_are_refused_with_the_reason(name, dirs, capfd):
    """Each safe XML tree that is not the zero-reaction mechanism is refused on load: one line, nothing printed."""
    data, _, _ = dirs
    with pytest.raises(UrdfError) as info:
        load_robot(data / name)
    message = str(info.value)
    assert NOT_THE_MECHANISM[name] in message and "\n" not in message and len(message) < 400, message
    assert message.startswith(str(data / name))
    assert capfd.readouterr() == ("", "")


def test_a_closure_that_closes_at_one_configuration_only_is_refused(tmp_path):
    """A closure moved so that it closes at the reference configuration but nowhere else is refused."""
    robot = load_robot(TABLE_I)
    pin.forwardKinematics(robot.model, robot.data, robot.tree_q(REFERENCE_Q))
    j8, j9 = (robot.model.getJointId(j) for j in ("j8", "j9"))
    p8 = np.array([-TABLE_I.l[4], 0.05, 0.0])  # a point of link 8 off its axis
    p9 = robot.data.oMi[j9].actInv(robot.data.oMi[j8].act(p8))  # the point of link 9 over it at REFERENCE_Q
    text = XML.replace('link1="link8" xyz1="-0.46 0.0 0.0" link2="link9" xyz2="0.2 0.0 0.0"',
                       f'link1="link8" xyz1="{" ".join(repr(float(v)) for v in p8)}" link2="link9" '
                       f'xyz2="{" ".join(repr(float(v)) for v in p9)}"')
    assert text != XML
    mech = parse_mechanism(text)
    assert np.linalg.norm(robot.data.oMi[j9].act(np.array(mech.closures[2].point2))
                          - robot.data.oMi[j8].act(np.array(mech.closures[2].point1))) < 1e-15
    with pytest.raises(UrdfError, match="closure 'W'.*open by .* at q = \\[-0.1"):
        load_robot(_write(tmp_path, text))


def test_the_mechanism_declares_its_motors_and_structure():
    """The checked file names the motor joints j1..j3 and the parents, sets and closures of the mechanism."""
    mech = parse_mechanism(XML)
    assert mech.motors == ("j1", "j2", "j3")
    assert {c: p for c, (_, p) in mech.parents.items()} == {
        "link1": "base_link", "link2": "base_link", "link3": "base_link", "link4": "link2", "link5": "link1",
        "link6": "link3", "link7": "link1", "link8": "link7", "link9": "link5"}
    assert [(c.link1, c.link2) for c in mech.closures] == [("link4", "link5"), ("link6", "link7"), ("link8", "link9")]
    robot = load_robot(TABLE_I)
    assert [robot.model.joints[robot.model.getJointId(j)].idx_v for j in mech.motors] == robot.motor_indices.tolist()


# --------------------------------------------------------------------------- one set of bounds for writer and reader

#: Parameter values at the ends of the bounds both Params and the URDF reader take, per field.
_EDGES = {
    "l": (MIN_LENGTH_MASS, 0.3, MAX_MAGNITUDE), "m": (MIN_LENGTH_MASS, 1.0, MAX_MAGNITUDE),
    "I": (math.ulp(0.0), 1e-300, 0.02, MAX_MAGNITUDE), "lc": (-MAX_MAGNITUDE, 0.0, 0.1, MAX_MAGNITUDE),
}


@st.composite
def _edge_params(draw):
    """Parameter sets whose values sit at the ends of their bounds (shared lengths kept)."""
    vals = {f: [draw(st.sampled_from(_EDGES[f])) for _ in range(9)] for f in _EDGES}
    l = vals["l"]
    l[3] = l[5] = l[0]
    l[7] = l[4]
    l[6] = l[2]
    return Params(l=l, m=vals["m"], I=vals["I"], lc=vals["lc"], g=draw(st.sampled_from((0.0, 9.81, MAX_MAGNITUDE))))


@PROPERTY
@given(_edge_params())
def test_every_parameter_set_the_writer_takes_the_reader_takes(p):
    """A parameter set at the ends of its bounds is written, read back with the same numbers, and built as a robot."""
    mech = parse_mechanism(urdf_string(p))
    root = etree.fromstring(mech.xml.encode())
    masses = [float(root.find(f"link[@name='link{i + 1}']/inertial/mass").get("value")) for i in range(9)]
    izz = [float(root.find(f"link[@name='link{i + 1}']/inertial/inertia").get("izz")) for i in range(9)]
    assert masses == list(p.m) and izz == list(p.I)
    robot = load_robot(p)
    assert robot.mass == pytest.approx(sum(p.m), rel=1e-12)


@pytest.mark.parametrize(
    ("field", "value", "pattern"),
    [("m", MAX_MAGNITUDE, None), ("m", MIN_LENGTH_MASS, None), ("m", np.nextafter(MAX_MAGNITUDE, 2e6), "beyond"),
     ("m", np.nextafter(MIN_LENGTH_MASS, 0.0), "below"), ("m", 0.0, "positive"), ("I", math.ulp(0.0), None),
     ("I", 0.0, "positive"), ("I", MAX_MAGNITUDE, None), ("I", np.nextafter(MAX_MAGNITUDE, 2e6), "beyond"),
     ("lc", MAX_MAGNITUDE, None), ("lc", -np.nextafter(MAX_MAGNITUDE, 2e6), "beyond")],
)
def test_params_and_the_reader_refuse_the_same_values(field, value, pattern):
    """A mass, inertia or CM distance at or just past a bound is taken by both Params and the reader, or by neither."""
    i = {"m": 0, "I": 0, "lc": 3}[field]
    vals = list(getattr(TABLE_I, field))
    vals[i] = float(value)
    old = {"m": f'<mass value="{TABLE_I.m[0]!r}"/>', "I": f'izz="{TABLE_I.I[0]!r}"',
           "lc": f'<origin xyz="{TABLE_I.lc[3]!r} 0 0" rpy="0 0 0"/>'}[field]
    new = {"m": f'<mass value="{float(value)!r}"/>', "I": f'izz="{float(value)!r}"',
           "lc": f'<origin xyz="{float(value)!r} 0 0" rpy="0 0 0"/>'}[field]
    assert XML.count(old) == 1
    text = XML.replace(old, new)
    if pattern is None:
        dataclasses.replace(TABLE_I, **{field: vals})
        parse_mechanism(text)
    else:
        with pytest.raises(ParamsError, match=pattern):
            dataclasses.replace(TABLE_I, **{field: vals})
        with pytest.raises(UrdfError, match=pattern):
            parse_mechanism(text)


def test_a_million_kilogram_link_is_written_and_read():
    """The largest mass Params takes (1e6 kg) is written by the generator and loaded from the file it wrote."""
    p = dataclasses.replace(TABLE_I, m=(MAX_MAGNITUDE, *TABLE_I.m[1:]))
    path = Path(os.environ.get("TMPDIR", "/tmp")) / f"zrm-heavy-{os.getpid()}.urdf"
    try:
        path.write_text(urdf_string(p))
        robot = load_robot(path)
    finally:
        path.unlink(missing_ok=True)
    assert robot.mass == pytest.approx(sum(p.m), rel=1e-15)


# --------------------------------------------------------------------------- the tree check is linear


def _lines_run_in_urdf(call) -> int:
    """Return how many lines of zrm_pin/model/urdf.py run during ``call()`` (a deterministic measure of work)."""
    count = 0
    target = urdf.__file__

    def local(frame, event, arg):
        nonlocal count
        count += event == "line"
        return local

    def start(frame, event, arg):
        return local if frame.f_code.co_filename == target else None

    before = sys.gettrace()
    sys.settrace(start)
    try:
        call()
    finally:
        sys.settrace(before)
    return count


@pytest.mark.parametrize("leaf_first", [False, True])
def test_the_tree_check_does_linear_work(leaf_first):
    """Reading a chain twice as long runs at most about twice the reader's lines, whatever the joint order."""
    def work(n):
        text = chain_urdf(n, leaf_first)

        def read():
            with pytest.raises(UrdfError, match="no <zrm_loop_closure>"):
                parse_mechanism(text)
        return _lines_run_in_urdf(read)

    small, large = work(1000), work(2000)
    assert large <= 2.05 * small, (small, large)


def test_the_tree_walk_visits_each_link_once():
    """The root-and-cycle walk looks each link's parent up once, on a chain listed leaf-first (the worst order)."""
    class Counting(dict):
        lookups = 0

        def __getitem__(self, key):
            Counting.lookups += 1
            return super().__getitem__(key)

    n = 5000
    parent_of = Counting({f"c{i}": f"c{i - 1}" for i in range(1, n)})
    assert urdf._tree_root("<chain>", [f"c{i}" for i in range(n - 1, -1, -1)], parent_of) == "c0"
    assert Counting.lookups == n - 1
    ring = {"root": None, "x": "root", "a": "b", "b": "c", "c": "a"}
    with pytest.raises(UrdfError, match="around link 'a' form a cycle"):
        urdf._tree_root("<ring>", ring, {k: v for k, v in ring.items() if v})
    with pytest.raises(UrdfError, match="every link has a parent"):
        urdf._tree_root("<ring>", ["a", "b", "c"], {"a": "b", "b": "c", "c": "a"})


# --------------------------------------------------------------------------- what the file says beyond the tree

#: The joint element of the third transmission.
_J3 = '<joint name="j3">\n      <hardwareInterface>'


@pytest.mark.parametrize(("old", "new", "words"), [
    (_J3, _J3.replace("j3", "j5"), "'j5', which is passive"),
    (_J3, _J3.replace("j3", "j1"), "already has one"),
    ('<zrm_gravity direction="0 -1 0"/>', '<zrm_gravity direction="0 0 -1"/>', "along -y"),
    ('<zrm_gravity direction="0 -1 0"/>', '<zrm_gravity direction="0 -1 0"/><zrm_gravity direction="0 -1 0"/>',
     "2 <zrm_gravity>"),
    ('<drake:ball_constraint_body_A name="link8"/>', '<drake:ball_constraint_body_A name="link1"/>',
     "make the two agree"),
])
def test_the_reader_refuses_motors_gravity_and_closures_that_are_not_the_arms(old, new, words):
    """A transmission on a passive joint or twice on a motor, gravity off -y, a Drake closure elsewhere: refused."""
    assert XML.count(old) == 1
    with pytest.raises(UrdfError, match=words):
        parse_mechanism(XML.replace(old, new))
