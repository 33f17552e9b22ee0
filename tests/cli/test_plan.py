"""Tests of zrm_pin.cli.plan: zrm reach, zrm workspace and zrm plan."""

from __future__ import annotations

import json

import pytest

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
