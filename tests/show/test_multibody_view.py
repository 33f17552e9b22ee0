"""Any arm from its URDF in the viewer: its meshes or simple shapes, the floating base keyed where it was
simulated, and a written page that leaves no server."""

from __future__ import annotations

from pathlib import Path

import meshcat
import numpy as np
import pinocchio as pin
import pytest

from zrm_pin.errors import ViewerError
from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.simulate import simulate_motion
from zrm_pin.show.multibody_view import MESHES, SHAPES, SIMPLE, animate_multibody, arm_geometry, view_multibody

from .support import children, header_text, page_commands, page_title, recording_visualizer

PANDA = [f"panda_joint{k}" for k in range(1, 8)]
Q0 = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8])
Q1 = Q0 + np.array([0.8, 0.4, -0.5, 0.6, 0.7, -0.4, 0.5])


@pytest.fixture(scope="module")
def floating_run():
    """The Panda on a 100 kg base, gravity off, simulated from Q0 to Q1 in 0.5 s."""
    body = Multibody.from_urdf(robot_urdf("panda"), joints=PANDA, base="floating", base_mass=100.0,
                               base_inertia=(10.0, 12.0, 8.0), gravity=False)
    return simulate_motion(body, Q0, Q1, duration=0.5)


def _meshless(body: Multibody) -> Multibody:
    return Multibody.from_string(body.urdf.xml.replace("package://example-robot-data", "package://nowhere"),
                                 joints=PANDA)


def test_the_pandas_meshes_load_and_a_missing_mesh_falls_back_to_shapes(floating_run):
    """The Panda's package:// meshes resolve under example-robot-data; with them moved away the arm is drawn with
    simple shapes and the reason names the missing mesh."""
    geom, how = arm_geometry(floating_run.body)
    assert how == MESHES and geom.ngeoms > 0 and all(o.meshPath.endswith(".dae") for o in geom.geometryObjects)
    geom, how = arm_geometry(_meshless(floating_run.body))
    assert how.startswith(SIMPLE) and "package://nowhere" in how and geom.ngeoms > 0


def test_simple_shapes_put_a_sphere_on_each_joint_and_rods_between_them(floating_run):
    """Each joint's sphere is at the joint's origin, and each rod's middle halfway between a joint and its parent."""
    body = _meshless(floating_run.body)
    geom, _ = arm_geometry(body)
    model, data = body.model, body.model.createData()
    gdata = geom.createData()
    q = body.configuration(Q1)
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, geom, gdata)
    for j in range(1, model.njoints):
        sphere = geom.getGeometryId(f"joint_{model.names[j]}")
        np.testing.assert_allclose(gdata.oMg[sphere].translation, data.oMi[j].translation, atol=1e-12)
        if geom.existGeometryName(f"rod_{model.names[j]}"):
            rod = geom.getGeometryId(f"rod_{model.names[j]}")
            middle = 0.5 * (data.oMi[j].translation + data.oMi[model.parents[j]].translation)
            np.testing.assert_allclose(gdata.oMg[rod].translation, middle, atol=1e-12)


def test_the_floating_base_is_keyed_where_it_was_simulated(floating_run):
    """The base body's last keyed transform is its simulated final pose (the base turns as simulated, to scale)."""
    run = floating_run
    vis, _ = recording_visualizer()
    anim, how = animate_multibody(vis, run.body, run.t, run.q, fps=20)
    assert how == MESHES
    track = anim.clips[meshcat.path.Path(("meshcat", "zrm_arm", "visuals", "panda_link0_0"))].tracks
    x, y, z, w = track["quaternion"].values[-1]
    base = pin.XYZQUATToSE3(run.q[-1][:7])
    geom, _ = arm_geometry(run.body)
    placed = base * geom.geometryObjects[geom.getGeometryId("panda_link0_0")].placement
    np.testing.assert_allclose(pin.Quaternion(w, x, y, z).toRotationMatrix(), placed.rotation, atol=1e-9)
    np.testing.assert_allclose(track["position"].values[-1], placed.translation, atol=1e-9)
    assert np.linalg.norm(pin.log3(base.rotation)) > 1e-3


def test_the_page_is_written_with_its_title_and_no_server_is_left(floating_run, tmp_path):
    """view_multibody(html=...) writes a page titled as asked that replays the scene, says what drew the arm, and
    leaves no child process behind."""
    before = children()
    out = tmp_path / "arm.html"
    server, how = view_multibody(floating_run.body, floating_run.t, floating_run.q, title="panda on a spacecraft",
                                 lines=["a line of figures"], html=out)
    assert server is None and how == MESHES
    page = out.read_text()
    assert page_title(page) == "panda on a spacecraft"
    assert header_text(page) == f"panda on a spacecraft a line of figures drawn with {MESHES}"
    assert any(c.get("type") == "set_animation" for c in page_commands(page))
    assert children() <= before


def test_bad_samples_are_refused(floating_run, tmp_path):
    """Configurations of the wrong size, times that do not increase, and a port with a page are refused."""
    run = floating_run
    with pytest.raises(ViewerError, match=f"one configuration of {run.body.model.nq} values"):
        view_multibody(run.body, run.t, run.q[:, :5], html=tmp_path / "a.html")
    with pytest.raises(ViewerError, match="increasing times"):
        view_multibody(run.body, run.t[::-1], run.q, html=tmp_path / "a.html")
    with pytest.raises(ViewerError, match="port is the live viewer's"):
        view_multibody(run.body, run.t, run.q, html=tmp_path / "a.html", port=8000)
    assert not Path(tmp_path / "a.html").exists()


# -- arrows and a path beside the arm -------------------------------------------------------------------------


def test_arrow_scale_is_round_and_keeps_the_peak_within_the_length():
    """The scale is 1, 2 or 5 times a power of ten per metre, and draws the peak at most the length long and more
    than 1/2.5 of it, for peaks over twenty decades."""
    from zrm_pin.show.multibody_view import ARROW_LENGTH, arrow_scale

    rng = np.random.default_rng(3)
    for peak in [*10.0 ** rng.uniform(-12, 8, 200), 0.2, 1.0, 197.7578]:
        scale = arrow_scale(peak)
        mantissa = scale / 10.0 ** np.floor(np.log10(scale) + 1e-12)
        assert min(abs(mantissa - m) for m in (1.0, 2.0, 5.0)) < 1e-9
        assert ARROW_LENGTH / 2.5 < peak / scale <= ARROW_LENGTH * (1 + 1e-12)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ViewerError, match="peak and a length > 0"):
            arrow_scale(bad)


@pytest.fixture(scope="module")
def fixed_panda():
    """The Panda on a fixed base, gravity off."""
    return Multibody.from_urdf(robot_urdf("panda"), joints=PANDA, gravity=False)


def _decoded(ext) -> np.ndarray:
    return np.frombuffer(ext.data, dtype=np.float32).reshape(-1, 3)


def test_arrows_are_keyed_frame_by_frame_as_their_vectors(fixed_panda):
    """With a frame on every sample, each arrow's keyed scale is its vector's length (a zero vector drawn at the
    floor length), its keyed y axis the vector's direction (a zero vector keeps the one before), its position the
    origin; the path is drawn through its points."""
    from zrm_pin.show.multibody_view import ARROW_FLOOR, OVERLAY, Arrows

    body, fps, n = fixed_panda, 20.0, 13
    t = np.arange(n) / fps
    q = np.array([body.configuration(Q0 + s * (Q1 - Q0)) for s in np.linspace(0, 1, n)])
    rng = np.random.default_rng(5)
    v = rng.normal(size=(n, 3)) * 0.1
    v[4] = 0.0
    origin = np.array([0.1, -0.2, 0.3])
    path = rng.normal(size=(7, 3))
    vis, window = recording_visualizer()
    anim, _ = animate_multibody(vis, body, t, q, fps=fps, arrows=[Arrows("a", origin, v, 0x00FF00)], path=path)
    tracks = anim.clips[meshcat.path.Path(("meshcat", OVERLAY, "a"))].tracks
    frames = np.asarray(tracks["scale"].frames, dtype=float)
    assert len(frames) == n and np.allclose(frames, np.arange(n), atol=1e-9)
    lengths = np.linalg.norm(v, axis=1)
    for k in range(n):
        np.testing.assert_allclose(tracks["scale"].values[k], [max(lengths[k], ARROW_FLOOR)] * 3, rtol=1e-12)
        x, y, z, w = tracks["quaternion"].values[k]
        axis = pin.Quaternion(w, x, y, z).toRotationMatrix()[:, 1]
        seen = k - 1 if k == 4 else k
        np.testing.assert_allclose(axis, v[seen] / lengths[seen], atol=1e-9)
        np.testing.assert_allclose(tracks["position"].values[k], origin, atol=1e-12)
    line = window.last("set_object", f"/meshcat/{OVERLAY}/path")
    np.testing.assert_allclose(_decoded(line["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]),
                               path, rtol=1e-6)


def test_wrench_arrows_and_joint_samples_refuse_bad_input(fixed_panda):
    """A wrench not (N, 6), a scale of zero, arrows of another sample count, a path of one point, and joint samples
    that miss a joint are each refused with the reason."""
    from zrm_pin.show.multibody_view import configurations, wrench_arrows

    body = fixed_panda
    t = np.arange(3) / 30.0
    q = np.array([body.configuration(Q0)] * 3)
    with pytest.raises(ViewerError, match=r"\(N, 6\)"):
        wrench_arrows(np.zeros((3, 5)), 1.0, 1.0)
    with pytest.raises(ViewerError, match="moment arrows' scale"):
        wrench_arrows(np.zeros((3, 6)), 1.0, 0.0)
    with pytest.raises(ViewerError, match="one finite vector"):
        animate_multibody(recording_visualizer()[0], body, t, q, arrows=wrench_arrows(np.zeros((4, 6)), 1.0, 1.0))
    with pytest.raises(ViewerError, match="at least two finite points"):
        animate_multibody(recording_visualizer()[0], body, t, q, path=np.zeros((1, 3)))
    with pytest.raises(ViewerError, match="missing panda_joint7"):
        configurations(body, {name: np.zeros(3) for name in PANDA[:6]})


def test_named_joint_samples_make_the_general_layers_configurations(fixed_panda):
    """Joint samples named as in the URDF give the configurations the general layer makes of the same moving
    joint values."""
    from zrm_pin.show.multibody_view import configurations

    body = fixed_panda
    qm = np.array([Q0 + s * (Q1 - Q0) for s in np.linspace(0, 1, 5)])
    full = configurations(body, {name: qm[:, k] for k, name in enumerate(PANDA)})
    np.testing.assert_allclose(full, [body.configuration(row) for row in qm], atol=1e-12)


def test_a_urdf_of_boxes_is_said_drawn_with_its_own_shapes():
    """The planar arm's URDF names boxes and cylinders, no mesh: every visual it loads is a primitive shape, and
    the viewer says it drew the URDF's own shapes."""
    import coal

    body = Multibody.from_urdf(Path(__file__).parents[2] / "urdf" / "zrm.urdf", joints=["j1", "j2", "j3"])
    geom, how = arm_geometry(body)
    assert how == SHAPES and geom.ngeoms >= 9
    assert all(isinstance(o.geometry, (coal.Box, coal.Cylinder, coal.Sphere)) for o in geom.geometryObjects)
