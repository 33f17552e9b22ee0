"""``zrm simulate --urdf``: any arm from its URDF simulated from the command line, its JSON and CSV, and its
one-line refusals."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from zrm_pin.cli.entry import build_parser
from zrm_pin.cli.simulate_urdf import planar_or_urdf
from zrm_pin.multibody import robot_urdf

from ._shared import assert_one_error_line, call

ROOT = Path(__file__).resolve().parents[2]
ZRM = ["--urdf", str(ROOT / "urdf" / "zrm.urdf"), "--joints", "j1,j2,j3"]
ZRM_MOTION = ["--from", "0", "2.0943951023931953", "4.1887902047863905", "--to", "0.3", "2.3", "4.0"]
PANDA = ["--urdf", str(robot_urdf("panda")), "--joints", ",".join(f"panda_joint{k}" for k in range(1, 8))]
PANDA_MOTION = ["--from", "0", "-0.5", "0", "-2", "0", "1.5", "0.8", "--to", "0.8", "-0.1", "-0.5", "-1.4", "0.7",
                "1.1", "1.3"]


def test_fixed_base_json_and_csv_agree(tmp_path, capsys):
    """On the planar arm's closed chain the JSON's peak base force and moment are the largest norms of the CSV's
    wrench columns, the closures stay shut, and the frames are stated."""
    out = tmp_path / "run.csv"
    rc, text, err = call(["simulate", *ZRM, *ZRM_MOTION, "--duration", "1", "--json", "--csv", str(out)], capsys)
    assert rc == 0, err
    s = json.loads(text)
    assert s["base"] == "fixed" and s["joints"] == ["j1", "j2", "j3"]
    head = out.read_text().splitlines()[0].split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    force = data[:, [head.index(f"{c} [N]") for c in ("fx", "fy", "fz")]]
    moment = data[:, [head.index(f"{c} [N m]") for c in ("nx", "ny", "nz")]]
    assert s["peak_base_force"] == pytest.approx(np.linalg.norm(force, axis=1).max(), rel=1e-9)
    assert s["peak_base_moment"] == pytest.approx(np.linalg.norm(moment, axis=1).max(), rel=1e-9)
    assert s["max_closure_gap"] <= 1e-9
    assert "base frame" in s["frames"]["base_wrench"]
    assert s["base_attitude_final"] is None


def test_floating_base_json_reports_the_attitude(capsys):
    """The Panda on a 100 kg base: the final attitude is the norm of the final rotation vector, at most its peak,
    and the momentum drift is at rounding level."""
    rc, text, err = call(["simulate", *PANDA, *PANDA_MOTION, "--base", "floating", "--base-mass", "100",
                          "--base-inertia", "10", "12", "8", "--duration", "1", "--json"], capsys)
    assert rc == 0, err
    s = json.loads(text)
    assert s["base_attitude_final"] == pytest.approx(np.linalg.norm(s["base_rotation_final"]), rel=1e-12)
    assert 0 < s["base_attitude_final"] <= s["base_attitude_peak"]
    assert s["momentum_drift"] <= 1e-9
    assert "initial base frame" in s["frames"]["base_rotation_final"]
    assert s["peak_base_moment"] is None


def _bad_closure(tmp_path: Path) -> Path:
    text = (ROOT / "urdf" / "zrm.urdf").read_text().replace('xyz1="0.5 0.0 0.0" link2="link5"',
                                                            'xyz1="0.9 0.0 0.0" link2="link5"')
    path = tmp_path / "open.urdf"
    path.write_text(text)
    return path


@pytest.mark.parametrize(("argv", "words"), [
    (["--urdf", "NOTURDF", "--from", "0", "--to", "1"], "is not well-formed XML"),
    ([*ZRM[:2], "--joints", "j1,nope", *ZRM_MOTION], "joint 'nope' is not in the file"),
    ([*PANDA[:2], "--joints", "panda_joint8", "--from", "0", "--to", "1"], "joint 'panda_joint8' is fixed"),
    ([*ZRM, "--from", "0", "2", "--to", "0", "2", "4"], "the start (--from) has 2 values; give one per moving joint"),
    ([*PANDA, *PANDA_MOTION[:4], "0.5", *PANDA_MOTION[5:]], "joint 'panda_joint4' = 0.5 is outside its URDF limits"),
    ([*ZRM, *ZRM_MOTION, "--base", "floating", "--base-mass", "0"], "base mass = 0 must be finite and > 0"),
    ([*ZRM, *ZRM_MOTION, "--base", "floating", "--base-mass", "-5"], "base mass = -5 must be finite and > 0"),
    ([*ZRM, *ZRM_MOTION, "--case", "cartesian"], "--case is an option of the planar arm"),
    (["--joints", "j1"], "--joints is an option of an arm from its URDF"),
    ([*ZRM, *ZRM_MOTION, "--base", "floating", "--base-mass", "10", "--gravity", "on"],
     "a floating base in gravity is in free fall"),
    ([*ZRM, *ZRM_MOTION, "--profile", "cubic"], "invalid choice: 'cubic'"),
    (["CLOSURE", "--joints", "j1,j2,j3", *ZRM_MOTION], "the closures do not close"),
])
def test_bad_input_is_one_line_and_writes_nothing(argv, words, tmp_path, capsys):
    """A URDF that is not one, a missing or fixed joint, wrong value counts, a joint outside its limits, a base of
    zero or negative mass, one kind's option with the other, gravity on a free base, an unknown profile or a closure
    that does not close: one line, exit 2, no CSV written."""
    (tmp_path / "NOTURDF").write_text("not a robot")
    argv = [str(tmp_path / "NOTURDF") if a == "NOTURDF" else a for a in argv]
    if argv[0] == "CLOSURE":
        argv = ["--urdf", str(_bad_closure(tmp_path)), *argv[1:]]
    out = tmp_path / "out.csv"
    rc, _, err = call(["simulate", *argv, "--csv", str(out)], capsys)
    assert words in assert_one_error_line(rc, err)
    assert not out.exists()


def test_planar_base_inertia_stays_one_value():
    """Without --urdf, --base-inertia is the planar arm's one value [kg m^2], and three values are refused."""
    from zrm_pin.errors import ParamsError

    args = build_parser().parse_args(["simulate", "--base", "floating", "--base-inertia", "30"])
    assert planar_or_urdf(args) is False and args.base_inertia == 30.0
    args = build_parser().parse_args(["simulate", "--base", "floating", "--base-inertia", "1", "2", "3"])
    with pytest.raises(ParamsError, match="one value I"):
        planar_or_urdf(args)


def test_view_html_writes_the_page_of_the_closed_chain(tmp_path, capsys):
    """zrm view --urdf --html writes a page whose title names the motion and says it was drawn with the URDF's
    own shapes, and prints that no server is running."""
    out = tmp_path / "zrm.html"
    rc, text, err = call(["view", *ZRM, *ZRM_MOTION, "--duration", "1", "--html", str(out)], capsys)
    assert rc == 0, err
    page = out.read_text()
    assert "<title>zrm: quintic joint path in 1 s, fixed base</title>" in page
    assert "drawn with the URDF" in page
    assert "no server is running" in text


def test_view_refuses_bad_input_in_one_line(tmp_path, capsys):
    """zrm view --urdf: a planar option, a port with a page, and a missing --to: one line, exit 2, no page."""
    out = tmp_path / "v.html"
    for argv in ([*ZRM, *ZRM_MOTION, "--case", "cartesian"], [*ZRM, *ZRM_MOTION, "--port", "8000"],
                 [*ZRM, "--from", "0", "2", "4"]):
        rc, _, err = call(["view", *argv, "--html", str(out)], capsys)
        assert_one_error_line(rc, err)
        assert not out.exists()


def test_an_abbreviated_shared_option_is_taken_with_urdf(capsys):
    """An option abbreviated as argparse allows (--dur for --duration) counts as the option itself."""
    rc, text, err = call(["simulate", *ZRM, *ZRM_MOTION, "--dur", "0.5", "--json"], capsys)
    assert rc == 0, err
    assert json.loads(text)["duration"] == 0.5


def test_blocking_urdf_view_ends_on_a_signal_with_one_line_and_its_status():
    """`zrm view --urdf` serving until stopped prints its loopback URL and ends on SIGTERM with one line and status
    128 + 15."""
    import signal
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "zrm_pin", "view", *ZRM, *ZRM_MOTION, "--duration", "0.5"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()  # the URL line: the server is up and the command blocks
        assert "open http://127.0.0.1:" in line, line
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 128 + signal.SIGTERM
    assert err.strip().splitlines() == ["zrm: interrupted (SIGTERM)"]
