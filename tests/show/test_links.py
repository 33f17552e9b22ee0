"""Tests of zrm_pin.show.links: Pinocchio's MeshcatVisualizer draws and places the links, live and in animations."""

from __future__ import annotations

import meshcat.animation
import meshcat.path
import numpy as np
import pinocchio as pin
import pytest

from zrm_pin import Arm
from zrm_pin.errors import ViewerError
from zrm_pin.model.robot import load_robot
from zrm_pin.model.urdf import SET_COLOURS
from zrm_pin.planning.kinematics import forward_kinematics
from zrm_pin.show.links import Links, link_segments

from .support import children, matrix, recording_visualizer, visual_placements

Q = np.array([1.75, 2.95, 3.90])
LINKS = [f"link{i}" for i in range(1, 10)]
VISUALS = [f"{n}_0" for n in ["base_link", *LINKS]]


def _hex(rgba) -> int:
    r, g, b = (int(c * 255) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


def test_links_are_drawn_by_meshcat_visualizer_in_their_set_colours(robot):
    """Each URDF visual is one object under <root>/visuals: a link box in its set's colour, the base cylinder grey."""
    vis, window = recording_visualizer()
    Links(robot).load(vis, "zrm")
    drawn = {c["path"]: c["object"] for c in window.commands if c["type"] == "set_object"}
    assert set(drawn) == {f"/meshcat/zrm/visuals/{n}" for n in VISUALS}
    for link in LINKS:
        obj = drawn[f"/meshcat/zrm/visuals/{link}_0"]
        assert obj["geometries"][0]["type"] == "BoxGeometry"
        assert obj["materials"][0]["color"] == _hex(SET_COLOURS[robot.mechanism.link_sets[link]])
    base = drawn["/meshcat/zrm/visuals/base_link_0"]
    assert base["geometries"][0]["type"] == "CylinderGeometry" and base["materials"][0]["color"] == _hex((0.2,) * 3)


def test_link_set_colours_win_over_the_urdf_materials(robot, tmp_path):
    """A URDF whose set-1 material is another colour still shows set 1 in its set colour."""
    rgba = " ".join(repr(float(c)) for c in SET_COLOURS[1])
    path = tmp_path / "grey.urdf"
    path.write_text(robot.mechanism.xml.replace(f'<color rgba="{rgba}"/>', '<color rgba="0.5 0.5 0.5 1"/>'))
    assert path.read_text() != robot.mechanism.xml
    vis, window = recording_visualizer()
    Links(load_robot(path)).load(vis, "zrm")
    obj = window.last("set_object", "/meshcat/zrm/visuals/link1_0")["object"]
    assert obj["materials"][0]["color"] == _hex(SET_COLOURS[1])


def test_placements_are_pinocchios_and_place_returns_the_end_effector(robot):
    """place(q) puts every visual at Pinocchio's placement for q and returns E = robot.end_effector(q)."""
    vis, window = recording_visualizer()
    links = Links(robot)
    links.load(vis, "zrm")
    q = Q + [0.3, -0.2, 0.1]
    ee = links.place(q, vis)
    for name, expected in visual_placements(robot, q).items():
        np.testing.assert_allclose(matrix(window.last("set_transform", f"/meshcat/zrm/visuals/{name}")), expected,
                                   atol=1e-12)
    np.testing.assert_allclose(ee[:2], robot.end_effector(q), atol=1e-12)
    np.testing.assert_allclose(links.end_effector(q)[:2], robot.end_effector(q), atol=1e-12)


def test_placing_into_an_animation_frame_keys_the_live_poses(robot):
    """place into a meshcat animation frame keys, at that frame, the same poses it sends live."""
    vis, window = recording_visualizer()
    links = Links(robot)
    links.load(vis, "zrm")
    anim = meshcat.animation.Animation()
    with anim.at_frame(vis, 7) as frame:
        keyed = links.place(Q, frame)
    sent = len(window.commands)
    live = links.place(Q, vis)
    assert len(window.commands) == sent + len(VISUALS)  # the frame sent nothing; live sends one per visual
    np.testing.assert_array_equal(keyed, live)
    for name in VISUALS:
        tracks = anim.clips[meshcat.path.Path(("meshcat", "zrm", "visuals", name))].tracks
        pose = matrix(window.last("set_transform", f"/meshcat/zrm/visuals/{name}"))
        assert tracks["position"].frames == [7]
        np.testing.assert_allclose(tracks["position"].values[0], pose[:3, 3], atol=1e-12)


def test_extent_is_the_box_of_the_visual_corners_e_and_o(robot):
    """extent() is the tight x-y box around O, E and every visual's corners over the configurations."""
    links = Links(robot)
    qs = np.array([Q, Q + [0.5, -0.3, 0.2]])
    visuals = pin.buildGeomFromUrdfString(robot.model, robot.mechanism.xml, pin.GeometryType.VISUAL)
    half = {o.name: getattr(o.geometry, "halfSide", np.array([0.03, 0.03, 0.04])) for o in visuals.geometryObjects}
    pts = [np.zeros(2)] + [robot.end_effector(q) for q in qs]
    for q in qs:
        for name, m in visual_placements(robot, q).items():
            pts += [(m @ [sx * half[name][0], sy * half[name][1], 0.0, 1.0])[:2] for sx in (-1, 1) for sy in (-1, 1)]
    p = np.array(pts)
    expected = (p[:, 0].min(), p[:, 0].max(), p[:, 1].min(), p[:, 1].max())
    np.testing.assert_allclose(links.extent(qs), expected, atol=1e-12)


def test_no_visualizer_is_an_error_and_starts_no_server(robot):
    """load(None) (which would make MeshcatVisualizer start a server) and place before load are ViewerErrors."""
    before = children()
    links = Links(robot)
    with pytest.raises(ViewerError, match=r"use LoopbackServer\(\)\.visualizer\(\)"):
        links.load(None, "zrm")
    with pytest.raises(ViewerError, match=r"call Links\.load\(vis, root\) first"):
        links.place(Q, recording_visualizer()[0])
    assert children() <= before


@pytest.mark.parametrize("shape", ['<mesh filename="/dev/zero"/>', '<capsule radius="0.03" length="0.08"/>'])
def test_a_visual_the_viewer_cannot_draw_is_refused_before_pinocchio_reads_it(robot, tmp_path, shape):
    """A mesh or capsule visual is a one-line ViewerError naming the link, raised before any mesh file is opened."""
    path = tmp_path / "odd.urdf"
    path.write_text(robot.mechanism.xml.replace('<cylinder radius="0.03" length="0.08"/>', shape))
    with pytest.raises(ViewerError, match=r"visual of link 'base_link' is a <(mesh|capsule)>; .*box, cylinder") as info:
        Links(load_robot(path))
    assert "\n" not in str(info.value)


def test_an_odd_link_name_stays_on_one_line():
    """A link name with a line break (or none at all) in a refused visual still gives a one-line message."""
    from zrm_pin.show.links import _check_visual_tags

    for link in ('<link name="a&#10;b">', "<link>"):
        xml = f'<robot>{link}<visual><geometry><mesh filename="x"/></geometry></visual></link></robot>'
        with pytest.raises(ViewerError, match=r"is a <mesh>; the viewer draws box, cylinder and sphere") as info:
            _check_visual_tags(xml)
        assert "\n" not in str(info.value) and "None" not in str(info.value)


def test_link_segments_follow_their_set_angle_and_close_the_parallelograms(robot):
    """At random configurations each of the nine segments runs along its set's absolute angle q_i, link 9 ends at
    the tip of Eq. (16), and the links a closure joins share an end (the parallelograms close)."""
    arm = Arm.exact()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = np.array([1.69, 3.72, 2.18]) + rng.uniform(-0.3, 0.3, 3)
        segments = link_segments(arm.robot, q)
        assert list(segments) == [f"link{i}" for i in range(1, 10)]
        for name, (a, b) in segments.items():
            angle = q[arm.robot.mechanism.link_sets[name] - 1]
            d = (b - a) / np.linalg.norm(b - a)
            assert abs(d[0] * np.sin(angle) - d[1] * np.cos(angle)) < 1e-12, name  # parallel to (cos q, sin q)
        tip = forward_kinematics(arm, q)
        assert min(np.linalg.norm(p - tip) for p in segments["link9"]) < 1e-12
        for one, other in (("link4", "link5"), ("link6", "link7"), ("link7", "link8"), ("link8", "link9")):
            gaps = [np.linalg.norm(p - r) for p in segments[one] for r in segments[other]]
            assert min(gaps) < 1e-12, (one, other)
    with pytest.raises(ViewerError):
        link_segments(arm.robot, [1.0, np.nan, 2.0])


def test_link_segments_of_an_arm_are_those_of_its_robot():
    """link_segments takes an Arm as well as its Robot and gives the same segments on random configurations; a value
    that is neither is a one-line ViewerError naming both."""
    arm = Arm.exact()
    rng = np.random.default_rng(8)
    for q in rng.uniform(0.0, 2 * np.pi, (5, 3)):
        by_arm, by_robot = link_segments(arm, q), link_segments(arm.robot, q)
        assert list(by_arm) == list(by_robot)
        for name, (a, b) in by_arm.items():
            assert np.array_equal(a, by_robot[name][0]) and np.array_equal(b, by_robot[name][1])
    with pytest.raises(ViewerError, match=r"^robot is a str, not a Robot or an Arm; ") as info:
        link_segments("arm", [1.0, 2.0, 3.0])
    assert "\n" not in str(info.value)
