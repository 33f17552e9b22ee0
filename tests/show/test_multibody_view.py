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
from zrm_pin.show.multibody_view import MESHES, SIMPLE, animate_multibody, arm_geometry, view_multibody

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
