"""Tests of zrm_pin.cli.reaction: zrm reaction on any arm's URDF, fixed and floating, and its refusals."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.reaction import reaction

from ._shared import assert_one_error_line, call

ROOT = Path(__file__).resolve().parents[2]
PLANAR = ROOT / "urdf" / "zrm.urdf"
PANDA = ",".join(f"panda_joint{i}" for i in range(1, 8))
PANDA_FROM = ["0", "-0.5", "0", "-2", "0", "1.5", "0.5"]
PANDA_TO = ["1", "0.3", "-0.8", "-1.2", "0.9", "2.5", "-0.7"]
PLANAR_LINE = ["--from", "0.3", "2.2", "4.0", "--to", "0.8", "2.6", "4.5"]


def test_planar_arm_gives_the_planar_layers_base_moment(capsys, tmp_path):
    """`zrm reaction --urdf urdf/zrm.urdf --joints j1,j2,j3` reports the planar layer's peak base moment and force
    (to 1e-9 relative), and its CSV holds the planar layer's base wrench at every sample."""
    from zrm_pin.model.robot import load_robot

    out_csv, png = tmp_path / "r.csv", tmp_path / "r.png"
    rc, out, err = call(["reaction", "--urdf", str(PLANAR), "--joints", "j1,j2,j3", *PLANAR_LINE, "--duration",
                         "1.5", "--samples", "61", "--json", "--csv", str(out_csv), "--png", str(png)], capsys)
    assert rc == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    s = json.loads(out)
    data = np.loadtxt(out_csv, delimiter=",", skiprows=1)
    header = out_csv.read_text().splitlines()[0].split(",")
    t, q = data[:, 0], data[:, 1:4]
    from zrm_pin.multibody.reaction import JointMotion

    motion = JointMotion(np.array([0.3, 2.2, 4.0]), np.array([0.8, 2.6, 4.5]), 1.5)
    qm, vm, am = motion.at(t)
    assert np.allclose(q, qm, rtol=1e-11, atol=1e-11)
    planar = load_robot(PLANAR).base_wrench(qm, vm, am)
    cols = [header.index(f"{c} [{u}]") for c, u in (("fx", "N"), ("fy", "N"), ("fz", "N"), ("nx", "N m"),
                                                     ("ny", "N m"), ("nz", "N m"))]
    assert np.abs(data[:, cols] - planar).max() <= 1e-9 * np.abs(planar).max()
    assert s["peak_base_moment"] == pytest.approx(np.linalg.norm(planar[:, 3:], axis=1).max(), rel=1e-9)
    assert s["peak_base_force"] == pytest.approx(np.linalg.norm(planar[:, :3], axis=1).max(), rel=1e-9)
    assert s["base"] == "fixed" and s["gravity"] == pytest.approx([0.0, -9.81, 0.0])


def test_floating_panda_reports_the_pose_and_writes_its_files(capsys, tmp_path):
    """On a 100 kg floating base the command prints the final rotation vector, attitude and position of the API's
    reaction, the frames, a small momentum drift, and writes the CSV and the PNG."""
    csv, png = tmp_path / "p.csv", tmp_path / "p.png"
    args = ["reaction", "--urdf", str(robot_urdf("panda")), "--joints", PANDA, "--from", *PANDA_FROM, "--to",
            *PANDA_TO, "--base", "floating", "--base-mass", "100", "--base-inertia", "10", "12", "8",
            "--duration", "1", "--profile", "linear"]
    rc, out, err = call([*args, "--json", "--csv", str(csv), "--png", str(png)], capsys)
    assert rc == 0, err
    s = json.loads(out)
    body = Multibody.from_urdf(robot_urdf("panda"), joints=PANDA.split(","), base="floating", base_mass=100.0,
                               base_inertia=(10.0, 12.0, 8.0), gravity=False)
    r = reaction(body, [float(v) for v in PANDA_FROM], [float(v) for v in PANDA_TO], duration=1.0,
                 profile="linear")
    assert s["base_rotation_final"] == pytest.approx(r.base_rotation[-1].tolist(), rel=1e-12, abs=1e-15)
    assert s["base_attitude_final"] == pytest.approx(float(np.linalg.norm(r.base_rotation[-1])), rel=1e-12)
    assert s["base_position_final"] == pytest.approx(r.base_position[-1].tolist(), rel=1e-12, abs=1e-15)
    assert s["base_attitude_final"] > 1e-3 and s["momentum_drift"] < 1e-12 and s["base_mass"] == 100.0
    assert "inertial frame" in s["frames"] and "log R" in s["frames"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    header = csv.read_text().splitlines()[0]
    assert "base_rx [rad]" in header and "base_qw [-]" in header
    rc, out, err = call(args, capsys)  # the console: labelled rows and the frames
    assert rc == 0 and "final base rotation vector log R(T)" in out and "frames: inertial frame" in out


def _broken_closure(tmp_path: Path) -> Path:
    text = PLANAR.read_text().replace('link2="link5" xyz2="0.18 0.0 0.0"', 'link2="link5" xyz2="5.18 0.0 0.0"')
    path = tmp_path / "open.urdf"
    path.write_text(text)
    return path


def _not_a_urdf(tmp_path: Path) -> Path:
    path = tmp_path / "notes.urdf"
    path.write_text("these are notes, not a robot\n")
    return path


def _planar(urdf: Path = PLANAR, joints: str = "j1,j2,j3", line: list[str] = PLANAR_LINE) -> list[str]:
    return ["reaction", "--urdf", str(urdf), "--joints", joints, *line]


def _panda(joints: str = PANDA, to: list[str] = PANDA_TO) -> list[str]:
    return ["reaction", "--urdf", str(robot_urdf("panda")), "--joints", joints, "--from", *PANDA_FROM[:len(to)],
            "--to", *to]


BAD = {
    "not a urdf": (lambda tmp: _planar(urdf=_not_a_urdf(tmp)), "is not well-formed XML"),
    "missing joint": (lambda tmp: _planar(joints="j1,j2,jx"), "joint 'jx' is not in the file"),
    "fixed joint": (lambda tmp: _panda(joints="panda_joint1,panda_joint8", to=PANDA_TO[:2]),
                    "joint 'panda_joint8' is fixed"),
    "no closure": (lambda tmp: _planar(urdf=_broken_closure(tmp)), "the closures do not close"),
    "wrong count": (lambda tmp: _planar(line=["--from", "0.3", "2.2", "--to", "0.8", "2.6", "4.5"]),
                    "has 2 values; give one per moving joint"),
    "zero base mass": (lambda tmp: [*_planar(), "--base", "floating", "--base-mass", "0"],
                       "base mass = 0 must be finite and > 0"),
    "negative base mass": (lambda tmp: [*_planar(), "--base", "floating", "--base-mass", "-5"],
                           "base mass = -5 must be finite and > 0"),
    "inertia without mass": (lambda tmp: [*_planar(), "--base", "floating", "--base-inertia", "1", "1", "1"],
                             "needs a base mass"),
    "base mass on a held base": (lambda tmp: [*_planar(), "--base-mass", "10"], "describes a floating base"),
    "floating in gravity": (lambda tmp: [*_planar(), "--base", "floating", "--base-mass", "10", "--gravity", "on"],
                            "free fall"),
    "outside the limits": (lambda tmp: _panda(to=[*PANDA_TO[:3], "0", *PANDA_TO[4:]]), "outside its URDF limits"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_is_one_line_and_writes_nothing(capsys, tmp_path, case):
    """Each bad request (not a URDF, a missing or fixed joint, a closure that does not close, a wrong value count, a
    base mass that is not positive or not floating, a floating base in gravity, values outside the URDF limits) is
    one error line, status 2, and neither output is written."""
    argv, words = BAD[case]
    csv, png = tmp_path / "out.csv", tmp_path / "out.png"
    rc, _, err = call([*argv(tmp_path), "--csv", str(csv), "--png", str(png)], capsys)
    assert words in assert_one_error_line(rc, err)
    assert not csv.exists() and not png.exists()


def test_outputs_are_checked_before_any_work(capsys, tmp_path):
    """An output in a missing folder, or one file named twice, is one error line and the other output is not
    written."""
    good = tmp_path / "r.csv"
    rc, _, err = call([*_planar(), "--csv", str(good), "--png", str(tmp_path / "missing" / "r.png")], capsys)
    assert "does not exist" in assert_one_error_line(rc, err)
    assert not good.exists()
    rc, _, err = call([*_planar(), "--csv", str(good), "--png", str(good)], capsys)
    assert_one_error_line(rc, err)
    assert not good.exists()
