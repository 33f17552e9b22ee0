"""Tests of zrm_pin.cli.spatial: zrm design, zrm export, zrm plan, zrm simulate and zrm view with --arm spatial."""

from __future__ import annotations

import json

import mujoco
import pytest

from zrm_pin.cli import main
from zrm_pin.multibody import Multibody

from ._shared import assert_one_error_line, call


def test_design_json_has_home_and_its_tip(capsys):
    """`zrm design --arm spatial --json` prints the six home angles, the tip there and the penalty."""
    rc, out, err = call(["design", "--arm", "spatial", "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert len(s["home"]) == 6 and len(s["home_tip"]) == 3
    assert s["reach"]["ok"] and s["check"]["max_cm_offset"] < 1e-12
    assert s["penalty"]["added_mass"] > 0 and s["design"]["scale"] == 0.4


def test_design_writes_the_spatial_design(tmp_path, capsys):
    """`--write-params` writes the design as TOML, and the text says so."""
    out = tmp_path / "spatial.toml"
    rc, text, err = call(["design", "--arm", "spatial", "--module2-scale", "0.5", "--write-params", str(out)], capsys)
    assert rc == 0, err
    assert "[module2]" in out.read_text() and "scale = 0.5" in out.read_text()
    assert f"wrote the spatial design to {out}" in text and "penalty" in text


def test_export_writes_both_models(tmp_path, capsys):
    """`zrm export --arm spatial` writes a URDF the general layer reads and an MJCF MuJoCo compiles."""
    urdf, mjcf = tmp_path / "s.urdf", tmp_path / "s.xml"
    assert main(["export", "--arm", "spatial", "--format", "urdf", "--out", str(urdf)]) == 0
    assert main(["export", "--arm", "spatial", "--format", "mjcf", "--gravity", "off", "--out", str(mjcf)]) == 0
    body = Multibody.from_urdf(urdf)
    assert len(body.joints) == 6 and len(body.passive) == 12
    m = mujoco.MjModel.from_xml_path(str(mjcf))
    assert (m.neq, m.nu) == (6, 6) and m.opt.gravity[2] == 0.0
    capsys.readouterr()


@pytest.mark.parametrize(("argv", "words"), [
    (["design", "--arm", "spatial", "--axis", "0", "0", "0"], "zero length"),
    (["design", "--arm", "spatial", "--axis", "0", "0", "2"], "along module 1's axis"),
    (["design", "--arm", "spatial", "--mount", "0.5"], "off link 9"),
    (["design", "--arm", "spatial", "--module2-scale", "3"], "outside"),
    (["design", "--arm", "spatial", "--axis", "1", "0"], "expected 3 arguments"),
    (["design", "--arm", "spatial", "--mount", "0.1", "0.2"], "unrecognized arguments"),
    (["design", "--arm", "spatial", "--payload", "1"], "belong(s) to the planar arm"),
    (["design", "--mount", "0.1"], "go(es) with --arm spatial"),
    (["design", "--arm", "spatial", "--configurations", "20"], "belong(s) to the planar arm"),
    (["export", "--axis", "1", "0", "0", "--out", "x.xml"], "go(es) with --arm spatial"),
    (["export", "--arm", "spatial", "--design", "table-i", "--out", "x.xml"], "belong(s) to the planar arm"),
    (["export", "--arm", "spatial"], "needs --out"),
    (["plan", "--arm", "spatial", "--goal", "0.1", "0.2"], "--goal has 2 values"),
    (["plan", "--arm", "spatial", "--goal", "0.5", "0.5", "0.5"], "joint limit or parallelogram margin at s = "),
    (["plan", "--arm", "spatial", "--goal", "0.1", "0", "0", "--from", "0", "1"], "--from has 2 values"),
    (["plan", "--arm", "spatial", "--goal", "0.1", "0", "0", "--start", "0.1", "0.2"], "not for the spatial arm"),
    (["plan", "--arm", "spatial", "--goal", "0.1", "0", "0", "--urdf", "panda"], "not for the spatial arm"),
    (["plan", "--arm", "spatial", "--goal", "0.1", "0", "0", "--method", "plane"], "planar arm's"),
    (["plan", "--arm", "spatial", "--goal", "0.1", "0", "0", "--timing", "toppra"], "quintic of --duration"),
    (["plan", "--arm", "spatial", "--goal", "0.1", "0", "0", "--duration", "0"], "--duration"),
    (["plan", "--goal", "0.1", "0", "--start", "0.5", "0.5", "--module2-scale", "0.3"], "go(es) with --arm spatial"),
])
def test_bad_input_is_one_line_and_status_2(argv, words, capsys):
    """An axis of zero length or along z, a mount off the link, a bad scale, wrong counts, options of the other
    arm: one line naming the problem, status 2."""
    rc, _, err = call(argv, capsys)
    assert words in assert_one_error_line(rc, err)


@pytest.fixture(scope="module")
def home_tip() -> list[float]:
    """The default spatial arm's tip at home [m]."""
    from zrm_pin.spatial.arm import spatial_arm

    return spatial_arm().home.tip.tolist()


def _goal(home_tip: list[float]) -> list[str]:
    return ["--goal", *(str(x + dx) for x, dx in zip(home_tip, (0.03, -0.04, 0.05), strict=True))]


def test_plan_json_rns_against_min_norm(home_tip, capsys):
    """`zrm plan --arm spatial --json` starts at home's tip; rns pushes nothing into the base (1e-9), min-norm on
    the same line a moment orders of magnitude larger and no force; both end on the goal."""
    out = {}
    for method in ("rns", "min-norm"):
        rc, text, err = call(["plan", "--arm", "spatial", *_goal(home_tip), "--method", method, "--gravity", "off",
                              "--json"], capsys)
        assert rc == 0, err
        out[method] = json.loads(text)
    rns, mn = out["rns"], out["min-norm"]
    assert max(abs(a - b) for a, b in zip(rns["start_point"], home_tip, strict=True)) <= 1e-12
    assert rns["peak_base_force"] <= 1e-9 and rns["peak_base_moment"] <= 1e-9 and rns["reactionless"]
    assert mn["peak_base_moment"] > 1e6 * rns["peak_base_moment"] and mn["peak_base_force"] <= 1e-9
    for s in (rns, mn):
        assert s["tip_line_error"] <= 1e-6 and s["goal_tip_error"] <= 1e-9


def test_plan_csv_columns_are_the_exported_urdf_joints(home_tip, tmp_path, capsys):
    """`--csv` writes t and one column per joint of the exported URDF (all 18, passive included, named as the
    general layer reads them), from the start angles to the goal's."""
    import numpy as np

    csv, urdf = tmp_path / "line.csv", tmp_path / "s.urdf"
    rc, text, err = call(["plan", "--arm", "spatial", *_goal(home_tip), "--duration", "1", "--csv", str(csv)],
                         capsys)
    assert rc == 0, err
    assert f"wrote t and the URDF's 18 joint angles to {csv}" in text
    assert main(["export", "--arm", "spatial", "--format", "urdf", "--out", str(urdf)]) == 0
    body = Multibody.from_urdf(urdf)
    header = csv.read_text().splitlines()[0].split(",")
    assert header[0] == "t" and sorted(header[1:]) == sorted(body.joints + body.passive)
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert table[0, 0] == 0.0 and table[-1, 0] == 1.0 and table.shape[1] == 19
    capsys.readouterr()


# -- zrm view --arm spatial ----------------------------------------------------------------------------------


_VIEW_GOAL = (0.02, 0.05, -0.04)


@pytest.fixture(scope="module")
def viewed(home_tip):
    """`zrm view --arm spatial --method min-norm --no-block` on a line from home (gravity on), with what the
    loopback server held just before the command closed it (its listening addresses and its scene's commands) and
    what it printed."""
    import contextlib
    import io

    from tests.show.support import group_pids, listening, page_commands
    from zrm_pin.show.server import LoopbackServer

    goal = [x + dx for x, dx in zip(home_tip, _VIEW_GOAL, strict=True)]
    seen: dict = {}
    close = LoopbackServer.close

    def recording_close(self):
        if self.running and "commands" not in seen:
            seen["listening"] = listening(group_pids(self.pid))
            seen["commands"] = page_commands(self.visualizer().static_html())
        close(self)

    mp = pytest.MonkeyPatch()
    mp.setattr(LoopbackServer, "close", recording_close)
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            rc = main(["view", "--arm", "spatial", "--goal", *map(str, goal), "--method", "min-norm", "--duration",
                       "1", "--no-block"])
    finally:
        mp.undo()
    seen["text"] = out.getvalue()
    return rc, goal, seen


def test_view_no_block_serves_the_18_links_and_the_arrows_on_loopback(viewed):
    """`zrm view --arm spatial --no-block` exits 0 having built, on a server listening on 127.0.0.1 only, a scene
    of the 18 links' boxes, the tip's path and the force and moment arrows, with an animation of them."""
    from zrm_pin.spatial.urdf import link_names

    rc, _, seen = viewed
    assert rc == 0
    assert seen["listening"] and {host for host, _ in seen["listening"]} == {"127.0.0.1"}
    objects = {c["path"] for c in seen["commands"] if c["type"] == "set_object"}
    assert {f"/meshcat/zrm_arm/visuals/{name}_0" for name in link_names()} <= objects
    assert {"/meshcat/zrm_overlay/path", "/meshcat/zrm_overlay/force/shaft", "/meshcat/zrm_overlay/force/head",
            "/meshcat/zrm_overlay/moment/shaft", "/meshcat/zrm_overlay/moment/head"} <= objects
    assert any(c["type"] == "set_animation" for c in seen["commands"])
    assert "stopped (--no-block)" in seen["text"] and "http://" not in seen["text"]


def _clips(seen: dict) -> dict:
    animation = next(c for c in seen["commands"] if c["type"] == "set_animation")
    return {a["path"]: {t["name"]: t for t in a["clip"]["tracks"]} for a in animation["animations"]}


def _frames(track: dict, fps: float, t) -> tuple[list, list]:
    """The keyed values and, per key, the sample it shows: the first sample at or after the frame's time."""
    import numpy as np

    keys = track["keys"]
    return [k["value"] for k in keys], [int(np.searchsorted(t, k["time"] / fps - 1e-12)) for k in keys]


def test_view_arrows_are_the_plans_wrench_at_the_printed_scales(viewed):
    """Each frame's force and moment arrows are the base wrench of the same plan (planned here apart) over the
    scales the command printed, in N per m and N m per m: length and direction."""
    import re

    import numpy as np

    from zrm_pin.show.multibody_view import ARROW_FLOOR
    from zrm_pin.spatial.arm import spatial_arm
    from zrm_pin.spatial.plan import plan_spatial

    rc, goal, seen = viewed
    text = seen["text"]
    force_scale = float(re.search(r"force arrow \(magenta\) (\S+) N per m", text).group(1))
    moment_scale = float(re.search(r"moment arrow \(amber\) (\S+) N m per m", text).group(1))
    plan = plan_spatial(spatial_arm(), goal, method="min-norm", duration=1.0, gravity=True)
    clips = _clips(seen)
    for name, part, scale in (("force", slice(0, 3), force_scale), ("moment", slice(3, 6), moment_scale)):
        tracks = clips[f"/meshcat/zrm_overlay/{name}"]
        scales, samples = _frames(tracks[".scale"], 30.0, plan.t)
        turns, _ = _frames(tracks[".quaternion"], 30.0, plan.t)
        assert len(scales) == 31 and samples[-1] == len(plan.t) - 1
        for value, turn, i in zip(scales, turns, samples, strict=True):
            vector = plan.wrench[i, part] / scale
            length = float(np.linalg.norm(vector))
            np.testing.assert_allclose(value, [max(length, ARROW_FLOOR)] * 3, rtol=1e-9, atol=1e-12)
            if length > 1e-3:
                x, y, z, w = turn
                axis = np.array([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)])
                np.testing.assert_allclose(axis, vector / length, atol=1e-9)
    weight = np.linalg.norm(plan.wrench[:, :3], axis=1).max()
    moment = np.linalg.norm(plan.wrench[:, 3:], axis=1).max()
    assert 0.08 < weight / force_scale <= 0.2 and 0.08 < moment / moment_scale <= 0.2  # their peaks drawn long


def test_view_animates_the_plans_joint_samples(viewed):
    """Each frame places module 2's last link where Pinocchio puts it at the plan's 18 joint angles of the frame's
    sample (the joint samples set by name here, apart from the viewer)."""
    import numpy as np
    import pinocchio as pin

    from zrm_pin.spatial.arm import spatial_arm
    from zrm_pin.spatial.plan import plan_spatial

    _, goal, seen = viewed
    arm = spatial_arm()
    plan = plan_spatial(arm, goal, method="min-norm", duration=1.0, gravity=True)
    body = arm.multibody(True)
    model, data = body.model, body.model.createData()
    geom = pin.buildGeomFromUrdfString(model, body.urdf.xml, pin.GeometryType.VISUAL)
    gdata = geom.createData()
    gid = geom.getGeometryId("m2_link9_0")
    tracks = _clips(seen)["/meshcat/zrm_arm/visuals/m2_link9_0"]
    positions, samples = _frames(tracks[".position"], 30.0, plan.t)
    for position, i in zip(positions, samples, strict=True):
        q = pin.neutral(model)
        for name, values in plan.joints.items():
            q[model.joints[model.getJointId(name)].idx_q] = values[i]
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, geom, gdata)
        np.testing.assert_allclose(position, gdata.oMg[gid].translation, atol=1e-9)
    assert len(set(samples)) == len(samples)  # the link moves through distinct samples


def test_view_html_writes_the_page_with_the_scales(home_tip, tmp_path, capsys):
    """`zrm view --arm spatial --html F` with no --goal writes a page whose header says the default line, the peak
    base moment and the arrows' scales, and prints that no server is running."""
    from tests.show.support import header_text

    out = tmp_path / "spatial.html"
    rc, text, err = call(["view", "--arm", "spatial", "--gravity", "off", "--html", str(out)], capsys)
    assert rc == 0, err
    header = header_text(out.read_text())
    assert "no --goal: 0.1 m from the start's tip along (0.5774, -0.5774, 0.5774)" in header
    assert "peak base moment" in header and "N per m" in header and "N m per m" in header
    assert "min-norm line on the same path peaks at" in header
    assert "no server is running" in text and "http://" not in text


@pytest.mark.parametrize(("argv", "words"), [
    (["view", "--arm", "spatial", "--goal", "0.5", "0.5", "0.5"], "joint limit or parallelogram margin at s = "),
    (["view", "--arm", "spatial", "--goal", "0.1", "0.2"], "--goal has 2 values"),
    (["view", "--arm", "spatial", "--from", "0", "1"], "--from has 2 values"),
    (["view", "--arm", "spatial", "--case", "cartesian"], "--case is not for the spatial arm"),
    (["view", "--arm", "spatial", "--urdf", "panda"], "--urdf is not for the spatial arm"),
    (["view", "--arm", "spatial", "--duration", "0"], "--duration"),
    (["view", "--arm", "spatial", "--port", "8000", "--html", "x.html"], "--port is the live viewer's"),
    (["view", "--arm", "spatial", "--axis", "0", "0", "0"], "zero length"),
    (["view", "--goal", "0.5", "0.5", "0.5"], "the planar arm takes X Y"),
    (["view", "--method", "rns"], "--method goes with --arm spatial"),
    (["view", "--mount", "0.1"], "go(es) with --arm spatial"),
])
def test_view_bad_input_is_one_line_and_status_2(argv, words, capsys):
    """A goal the line cannot reach, wrong counts, options of the other arms, a port with a page, a zero axis, and
    the spatial options without --arm spatial: one line naming the problem, status 2, nothing served."""
    rc, _, err = call([*argv, "--no-block"] if "--html" not in argv else argv, capsys)
    assert words in assert_one_error_line(rc, err)


#: A short closed-loop run: 0.5 s at dt = 2e-3 s (251 samples).
_SHORT = ["--duration", "0.5", "--dt", "2e-3"]


def test_simulate_json_has_the_plan_keys_and_the_closed_loop(home_tip, capsys):
    """`zrm simulate --arm spatial --json` prints every key `zrm plan --arm spatial` prints, measured in closed loop
    (rns, held base, gravity off: no force or moment above 1e-8), and the closed loop's own."""
    rc, text, err = call(["simulate", "--arm", "spatial", *_goal(home_tip), *_SHORT, "--gravity", "off", "--json"],
                         capsys)
    assert rc == 0, err
    sim = json.loads(text)
    rc, text, err = call(["plan", "--arm", "spatial", *_goal(home_tip), "--duration", "0.5", "--gravity", "off",
                          "--json"], capsys)
    assert rc == 0, err
    plan = json.loads(text)
    assert set(plan) <= set(sim)
    assert sim["start_point"] == plan["start_point"] and sim["goal_point"] == plan["goal_point"]
    assert sim["method"] == "rns" and sim["controller"] == "reaction-free" and sim["samples"] == 251
    assert sim["peak_base_force"] <= 1e-8 and sim["peak_base_moment"] <= 1e-8 and sim["reactionless"]
    assert sim["max_tracking_error"] < 1e-3 and sim["max_closure_gap"] <= 1e-12
    assert sim["peak_removed_moment"] is not None and sim["base_attitude_peak"] is None


def test_simulate_on_a_spacecraft_writes_its_run(home_tip, tmp_path, capsys):
    """`--base floating --base-mass --base-inertia` runs the line on that spacecraft (gravity off by default): the
    attitude stays below 1e-8 rad; the text says what ran, and `--csv` writes one row per sample."""
    csv = tmp_path / "run.csv"
    rc, text, err = call(["simulate", "--arm", "spatial", *_goal(home_tip), *_SHORT, "--base", "floating",
                          "--base-mass", "200", "--base-inertia", "10", "20", "30", "--csv", str(csv)], capsys)
    assert rc == 0, err
    assert "on a floating spacecraft of 200 kg, gravity off" in text and ": reaction-free" in text
    assert f"wrote the run per sample to {csv}" in text
    lines = csv.read_text().splitlines()
    assert len(lines) == 252 and "base_rz [rad]" in lines[0] and "tip_z [m]" in lines[0]
    rc, text, err = call(["simulate", "--arm", "spatial", *_goal(home_tip), *_SHORT, "--base", "floating",
                          "--base-mass", "200", "--base-inertia", "10", "20", "30", "--json"], capsys)
    s = json.loads(text)
    assert s["base_mass"] == 200 and s["base_inertia"] == [10, 20, 30] and s["base_attitude_peak"] <= 1e-8


@pytest.mark.parametrize(("argv", "words"), [
    (["--goal", "0.1", "0.2"], "--goal has 2 values"),
    ([], "needs --goal X Y Z"),
    (["--goal", "0.1", "0", "0", "--from", "0", "1"], "--from has 2 values"),
    (["--goal", "0.1", "0", "0", "--method", "plane"], "planar arm's"),
    (["--goal", "0.1", "0", "0", "--case", "joint"], "--case is not for the spatial arm"),
    (["--goal", "0.1", "0", "0", "--png", "x.png"], "--png is not for the spatial arm"),
    (["--goal", "0.1", "0", "0", "--urdf", "x.urdf"], "--urdf is not for the spatial arm"),
    (["--goal", "0.1", "0", "0", "--base", "compliant"], "the planar arm's"),
    (["--goal", "0.1", "0", "0", "--base", "floating", "--base-inertia", "3"], "takes three values"),
    (["--goal", "0.1", "0", "0", "--base-mass", "100"], "the floating spacecraft's"),
    (["--goal", "0.1", "0", "0", "--base", "floating", "--gravity", "on"], "free fall"),
    (["--goal", "0.1", "0", "0", "--method", "min-norm", "--controller", "reaction-free"], "would remove its motion"),
    (["--goal", "0.1", "0", "0", "--duration", "0.5", "--dt", "3e-3"], "not a whole number of control periods"),
    (["--goal", "0.5", "0.5", "0.5"], "joint limit or parallelogram margin at s = "),
])
def test_simulate_bad_input_is_one_line_and_status_2(argv, words, capsys):
    """Wrong counts, a missing goal, the planar arm's options and base, spacecraft options on a held base, gravity
    on a floating one, the reaction-free law on min-norm, a duration off the control grid, a goal out of reach:
    one line naming the problem, status 2."""
    rc, _, err = call(["simulate", "--arm", "spatial", *argv], capsys)
    assert words in assert_one_error_line(rc, err)


@pytest.mark.parametrize(("argv", "words"), [
    (["--goal", "0.1", "0.2", "0.3"], "--goal has 3 values; the planar arm takes X Y"),
    (["--method", "min-norm"], "--method min-norm is for --arm spatial"),
    (["--axis", "1", "0", "0"], "go(es) with --arm spatial"),
])
def test_planar_simulate_refuses_the_spatial_line(argv, words, capsys):
    """Without --arm spatial, zrm simulate refuses a goal X Y Z, min-norm and the spatial options in one line."""
    rc, _, err = call(["simulate", *argv], capsys)
    assert words in assert_one_error_line(rc, err)
