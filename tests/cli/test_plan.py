"""Tests of zrm_pin.cli.plan: zrm reach, zrm workspace and zrm plan."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from ..hostile import listing
from ._shared import AB, assert_one_error_line, call, run


def test_plan_at_huge_torques_says_it_judged_by_the_rounding_floor(capsys):
    """`plan --duration 1e-5` on the exact design: reactionless to rounding, said, and no coupling warning."""
    rc, out, err = call(["plan", *AB, "--duration", "1e-5"], capsys)
    assert rc == 0, err
    assert "reactionless to rounding" in out and "rounding floor of the base moment" in out
    assert "not reactionless" not in err and "decoupled" not in err
    rc, out, err = call(["plan", *AB, "--duration", "1e-5", "--design", "table-i"], capsys)
    assert rc == 0 and "not reactionless" in err and "not decoupled" not in out and "decoupled arm" in err


def test_toppra_limits_hold_the_friction_and_any_size(capsys):
    """`plan --timing toppra`: friction slows the motion and its peak torques (friction in) reach the limits; a
    friction that takes a whole limit is the error's reason; limits of 1e6 N m time the motion too."""
    base = ["plan", *AB, "--timing", "toppra", "--json"]
    runs = {}
    for name, extra in (("bare", []), ("coulomb", ["--coulomb", "0.05"]), ("viscous", ["--viscous", "0.5"])):
        rc, out, err = call([*base, "--tau-max", "1", "1", "1", *extra], capsys)
        assert rc == 0, err
        runs[name] = json.loads(out)
    for name in ("coulomb", "viscous"):
        assert runs[name]["duration"] > runs["bare"]["duration"]
        assert 0.98 <= max(runs[name]["peak_torque"]) <= 1.005
    rc, _, err = call([*base, "--tau-max", "1", "1", "1", "--coulomb", "0.9"], capsys)
    assert "Coulomb friction and gravity alone" in assert_one_error_line(rc, err)
    rc, out, err = call([*base, "--tau-max", "1e6", "1e6", "1e6"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert 0.98e6 <= max(s["peak_torque"]) <= 1.005e6 and s["reactionless"] is True


def test_reach_json_reproduces_the_paper_plane():
    """`zrm reach --json` gives the documented keys, and b = 2.4 lies in the overlap for A and B."""
    out = run("reach", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--json")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert set(s) >= {"b_start", "b_goal", "overlap", "q1_start", "reachable"}
    assert s["reachable"] and any(lo <= 2.4 <= hi for lo, hi in s["overlap"])


def test_workspace_json_contains_one_bool_per_point(tmp_path):
    """`zrm workspace --json` gives the area and one membership per --point, and writes the PNG."""
    png = tmp_path / "ws.png"
    out = run("workspace", "--b", "2.4", "--point", "0.5", "0.5", "--point", "2", "2", "--json", "--png", str(png))
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert s["contains"] == [True, False] and 0.1 < s["area"] < 2.0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_toppra_json_and_csv(tmp_path):
    """`zrm plan --timing toppra` keeps its torque limits, stays reactionless, and writes one CSV row per sample."""
    csv = tmp_path / "m.csv"
    out = run("plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--b", "2.4", "--timing", "toppra",
              "--tau-max", "0.5", "0.3", "0.4", "--json", "--csv", str(csv))
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert s["b"] == 2.4 and len(s["q_start"]) == 3 and len(s["q_goal"]) == 3
    assert all(pk <= lim * 1.005 for pk, lim in zip(s["peak_torque"], (0.5, 0.3, 0.4), strict=True))
    assert s["peak_base_moment"] < 1e-10
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("t [s],q1 [rad],q2 [rad],q3 [rad]") and len(rows) == s["samples"] + 1


def test_plan_without_b_says_which_and_why():
    """Without --b, `zrm plan` picks a feasible plane and says which and why."""
    out = run("plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9")
    assert out.returncode == 0, out.stderr
    assert "middle of the widest interval" in out.stdout and "on which a motion joins the points" in out.stdout


@pytest.mark.parametrize(
    ("args", "pattern"),
    [(["reach", "--start", "5", "5", "--goal", "0.55", "0.9"], "unreachable"),
     (["plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--b", "9"], "would work"),
     (["plan", "--start", "0.5", "nan", "--goal", "0.55", "0.9"], "not finite"),
     (["simulate", "--tau-max", "0.3", "0", "0.2"], "tau_max"),
     (["plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--alpha1", "2", "1"], "lo >= hi"),
     (["plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--design", "table-i", "--timing", "toppra",
       "--tau-max", "1e-5", "1", "1"], "motor 1"),
     (["workspace", "--b", "inf"], "not finite"),
     (["simulate", "--case", "nope"], "invalid choice")],
)
def test_planning_errors_exit_2_with_one_line(args, pattern):
    """Unreachable points, planes off range, bad limits and infeasible torques give one line and status 2."""
    out = run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and pattern in lines[0], out.stderr


def test_no_partial_output_on_error(tmp_path):
    """A failing plan writes neither its CSV nor its PNG."""
    out = run("plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--b", "9", "--csv", str(tmp_path / "x.csv"),
              "--png", str(tmp_path / "x.png"))
    assert out.returncode == 2
    assert list(tmp_path.iterdir()) == []


def test_unbalanced_plan_warns_on_stderr_and_says_so_in_json():
    """A plan on Table I as printed is called not reactionless, with its reasons, on stderr and in the JSON."""
    out = run("plan", *AB, "--design", "table-i", "--json")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert s["reactionless"] is False and s["peak_base_moment"] > s["reactionless_tolerance"]
    assert any(r["cause"] == "gravity" for r in s["reactionless_reasons"])
    assert "zrm: warning: not reactionless" in out.stderr
    loose = json.loads(run("plan", *AB, "--design", "table-i", "--json", "--tolerance", "1e-2").stdout)
    assert loose["reactionless"] is True


def test_plan_rns_is_reaction_free_where_the_plane_is_not():
    """Table I as printed, gravity off: the plane method's motion loads the base and says to use rns; `--method
    rns` (the straight tip line in the reaction null space) puts at most 1e-9 N m on it, also timed by TOPPRA."""
    base = ["plan", *AB, "--design", "table-i", "--gravity", "off", "--json"]
    plane = run(*base)
    assert json.loads(plane.stdout)["peak_base_moment"] > 1e-6 and "--method rns" in plane.stderr
    for timing in ("quintic", "toppra"):
        s = json.loads(run(*base, "--method", "rns", "--timing", timing).stdout)
        assert (s["method"], s["path"]) == ("rns", "cartesian")
        assert s["peak_base_moment"] <= 1e-9 and s["reactionless"] is True


# --------------------------------------------------------------------------- an arm from its URDF (--urdf)

ROOT = Path(__file__).resolve().parents[2]
PANDA = ["--urdf", "panda", "--joints", ",".join(f"panda_joint{i}" for i in range(1, 8)),
         "--from", "0", "-0.5", "0", "-2", "0", "1.5", "0.8", "--frame", "panda_hand_tcp"]
SPACECRAFT = ["--base", "floating", "--base-mass", "100", "--base-inertia", "10", "10", "10"]


def _panda_goal(step=(0.1, 0.0, 0.0)) -> list[str]:
    """The goal a step from where the Panda's TCP is at PANDA's --from [m]."""
    import numpy as np

    from zrm_pin.multibody import Multibody, robot_urdf

    body = Multibody.from_urdf(robot_urdf("panda"), joints=[f"panda_joint{i}" for i in range(1, 8)])
    x = body.frame_position(body.configuration([0, -0.5, 0, -2, 0, 1.5, 0.8]), "panda_hand_tcp") + np.array(step)
    return ["--goal", *(repr(float(v)) for v in x)]


def test_plan_urdf_keeps_a_floating_panda_still_and_writes_its_samples(tmp_path, capsys):
    """`zrm plan --urdf panda ... --base floating`: the RNS line keeps the 100 kg base within 1e-9 rad and the tip
    within 1e-6 m of the line, the CSV has one row per sample; `--method min-norm` turns the base far more and
    says so on stderr."""
    csv = tmp_path / "line.csv"
    rc, out, err = call(["plan", *PANDA, *_panda_goal(), *SPACECRAFT, "--json", "--csv", str(csv)], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert s["base"] == "floating" and s["gravity"] == "off" and s["timing"] == "toppra"
    assert s["base_attitude_peak"] <= 1e-9 and s["reactionless"] is True and "inertial frame" in s["frames"]
    assert s["tip_line_error"] <= 1e-6 and s["goal_tip_error"] <= 1e-6
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("t [s],s [-],q_panda_joint1 [rad]") and "base_rx [rad]" in rows[0]
    assert len(rows) == s["samples"] + 1
    rc, out, err = call(["plan", *PANDA, *_panda_goal(), *SPACECRAFT, "--method", "min-norm", "--json"], capsys)
    assert rc == 0, err
    mn = json.loads(out)
    assert mn["base_attitude_peak"] > 1e6 * max(s["base_attitude_peak"], 1e-12) and mn["reactionless"] is False
    assert "zrm: warning: not reaction-free" in err


def test_plan_urdf_on_a_fixed_base_prints_the_moments_with_units(capsys):
    """On a held base (gravity on, the default) the console shows the motion's moment, the weight's apart, and a
    quintic in --duration seconds."""
    rc, out, err = call(["plan", *PANDA, *_panda_goal(), "--duration", "2"], capsys)
    assert rc == 0, err
    assert out.startswith("reaction-free: the motion puts a moment of at most")
    assert "peak base moment from the motion" in out and "N m" in out and "peak moment of the weight" in out
    assert re.search(r"duration\s+2 s", out) and "quintic" in out


def test_plan_urdf_the_planar_arm_matches_the_planar_rns_plan(capsys):
    """`--urdf urdf/zrm.urdf --joints j1,j2,j3 --frame link9 --offset -0.3 0 0` from the planar RNS plan's start:
    the same goal configuration (1e-8 rad) and the same peak base moment of the weight (1e-9 relative) as
    `zrm plan --method rns` on Table I."""
    rc, out, err = call(["plan", *AB, "--method", "rns", "--design", "table-i", "--json"], capsys)
    assert rc == 0, err
    planar = json.loads(out)
    rc, out, err = call(["plan", "--urdf", str(ROOT / "urdf" / "zrm.urdf"), "--joints", "j1,j2,j3",
                         "--from", *(repr(q) for q in planar["q_start"]), "--goal", "0.55", "0.9", "0",
                         "--frame", "link9", "--offset", "-0.3", "0", "0", "--duration", str(planar["duration"]),
                         "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert (s["rank"], s["rows"]) == (3, 6)
    assert max(abs(a - b) for a, b in zip(s["q_goal"], planar["q_goal"], strict=True)) <= 1e-8
    assert abs(s["peak_gravity_moment"] - planar["peak_gravity_moment"]) <= 1e-9 * planar["peak_gravity_moment"]


URDF_BAD = [
    ("not-a-urdf", ["--urdf", "{d}/not_xml.urdf", "--joints", "j1", "--from", "0", "--goal", "1", "0", "0",
                    "--frame", "a"], "not well-formed XML"),
    ("missing-joint", ["--urdf", "panda", "--joints", "panda_joint1,nope", "--from", "0", "0", "--goal", "1", "0",
                       "0", "--frame", "panda_hand"], "'nope' is not in the file"),
    ("fixed-joint", ["--urdf", "panda", "--joints", "panda_joint8", "--from", "0", "--goal", "1", "0", "0",
                     "--frame", "panda_hand"], "'panda_joint8' is fixed"),
    ("open-closure", ["--urdf", "{d}/open_loop.urdf", "--joints", "j1,j2,j3", "--from", "0", "2", "4",
                      "--goal", "1", "0", "0", "--frame", "link9"], "do not close"),
    ("from-count", [*PANDA[:4], "--from", "0", "0", *PANDA[-2:], "--goal", "1", "0", "0"],
     "the start (--from) has 2 values"),
    ("goal-count", [*PANDA, "--goal", "1", "0"], "--goal has 2 values"),
    ("zero-base-mass", [*PANDA, "--goal", "1", "0", "0", "--base", "floating", "--base-mass", "0"], "base mass"),
    ("negative-inertia", [*PANDA, "--goal", "1", "0", "0", *SPACECRAFT[:4], "--base-inertia", "1", "-1", "1"],
     "base inertia"),
    ("base-mass-on-a-held-base", [*PANDA, "--goal", "1", "0", "0", "--base-mass", "10"], "describes a floating base"),
    ("floating-with-gravity", [*PANDA, "--goal", "1", "0", "0", *SPACECRAFT, "--gravity", "on"], "in free fall"),
    ("planar-option", [*PANDA, "--goal", "1", "0", "0", "--tau-max", "1", "1", "1"], "--tau-max is for the planar"),
    ("plane-method", [*PANDA, "--goal", "1", "0", "0", "--method", "plane"], "--method plane"),
    ("no-frame", [*PANDA[:-2], "--goal", "1", "0", "0"], "--urdf needs --frame"),
    ("toppra-and-duration", [*PANDA, "--goal", "1", "0", "0", "--timing", "toppra", "--duration", "1"],
     "--duration"),
    ("urdf-option-without-urdf", [*AB, "--joints", "j1"], "--joints is for an arm read from a URDF"),
    ("min-norm-planar", [*AB, "--method", "min-norm"], "--method min-norm"),
    ("planar-goal-count", ["--start", "0.5", "0.5", "--goal", "0.55", "0.9", "0"], "--goal has 3 values"),
    ("planar-without-start", ["--goal", "0.55", "0.9"], "--start"),
]


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in URDF_BAD], ids=[c[0] for c in URDF_BAD])
def test_plan_urdf_bad_input_is_one_line_and_writes_nothing(argv, needle, dirs, capsys):
    """Each bad `zrm plan` command line (a file that is no URDF, a missing or fixed joint, a closure that does not
    close, wrong value counts, a base without mass, options of the other kind) exits 2 with one line naming it
    and writes no file."""
    data, out, cwd = dirs
    argv = [a.replace("{d}", str(data)) for a in argv]
    rc, _, err = call(["plan", *argv, "--csv", str(out / "m.csv")], capsys)
    assert needle in assert_one_error_line(rc, err)
    assert listing(out, cwd) == []


def test_plan_urdf_refuses_a_rank_loss_naming_where(dirs, capsys):
    """A line into a rank loss of the tip and momentum rows: one line naming the path fraction, nothing written."""
    _, out, cwd = dirs
    rc, _, err = call(["plan", *PANDA, *_panda_goal((0.1, 0.1, -0.1)), "--csv", str(out / "m.csv")], capsys)
    line = assert_one_error_line(rc, err)
    assert "rank loss" in line and re.search(r"at s = 0\.\d{4} \(tip point", line)
    assert listing(out, cwd) == []


def test_the_readme_example_of_plan_urdf_does_what_it_says(capsys):
    """The README's `zrm plan --urdf panda` example starts where it says the TCP is (0.3861, 0, 0.5489) m, moves it
    0.1 m along x, and keeps the 100 kg base still."""
    import shlex

    from ..test_examples import readme_blocks, readme_section

    text = readme_section("Any arm from its URDF: reaction-free tip lines")
    assert "x = 0.3861 m, z = 0.5489 m" in text
    (block,) = [b for _, _, b in readme_blocks(text) if b.startswith("zrm plan --urdf")]
    argv = shlex.split(block.replace("\\\n", " "))[1:]
    rc, out, err = call([*argv, "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert max(abs(a - b) for a, b in zip(s["start_point"], (0.3861, 0.0, 0.5489), strict=True)) <= 5e-5
    assert abs(s["goal_point"][0] - s["start_point"][0] - 0.1) <= 5e-5 and s["base_attitude_peak"] <= 1e-9


def test_plan_urdf_a_quintic_that_breaks_a_limit_says_so(capsys):
    """A quintic too fast for the Panda's URDF limits is planned, its share of the limits above 100 % in the JSON
    and a warning naming the limit on stderr; TOPPRA on the same line keeps them."""
    rc, out, err = call(["plan", *PANDA, *_panda_goal(), "--duration", "0.05", "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert s["velocity_limit_use"] > 1.0 and "a URDF velocity limit" in err
    rc, out, err = call(["plan", *PANDA, *_panda_goal(), "--json"], capsys)
    t = json.loads(out)
    assert t["velocity_limit_use"] <= 1.0 and t["effort_limit_use"] <= 1.0 and "limit" not in err
