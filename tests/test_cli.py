"""Tests of the zrm command line: outputs, exit codes and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from zrm_pin import TABLE_I
from zrm_pin.cli import main
from zrm_pin.urdf import urdf_string


def run(*args: str) -> subprocess.CompletedProcess:
    """Run ``python -m zrm_pin`` as a user would."""
    return subprocess.run([sys.executable, "-m", "zrm_pin", *args], capture_output=True, text=True, timeout=300)


def test_design_json_has_the_documented_keys():
    """`zrm design --json` prints the designs and the check with the keys the docs name."""
    out = run("design", "--json", "--configurations", "50")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert set(s["table_i"]) >= {"lambda", "h_diagonal", "residual"}
    assert set(s["exact"]) >= {"lc", "residual", "max_change", "lambda"}
    assert s["check"]["configurations"] == 50
    assert s["check"]["max_off_diagonal"] < 1e-12 and s["check"]["max_cm_offset"] < 1e-12
    assert s["table_i"]["residual"] > 1e-5 > s["exact"]["residual"]
    assert s["table_i"]["lambda"][0] == 1.0


def test_design_text_prints_the_table(capsys):
    """`zrm design` prints Table I's layout with the exact design beside it."""
    assert main(["design", "--configurations", "20"]) == 0
    text = capsys.readouterr().out
    assert "lc exact" in text and "-0.2214" in text and "Pinocchio check" in text


def test_urdf_command_writes_the_generator_output(tmp_path):
    """`zrm urdf --out` writes the same file as the generator, and nothing else."""
    params = tmp_path / "p.toml"
    params.write_text("g = 0.0\n")
    out = tmp_path / "x.urdf"
    assert main(["urdf", "--params", str(params), "--out", str(out)]) == 0
    assert out.read_text() == urdf_string(TABLE_I)
    assert sorted(f.name for f in tmp_path.iterdir()) == ["p.toml", "x.urdf"]


@pytest.mark.parametrize(
    "args",
    [["design", "--params", "/nonexistent/p.toml"], ["design", "--bogus"], ["urdf", "--out", "/nonexistent/dir/x.urdf"],
     ["nosuchcommand"], ["design", "--configurations", "many"]],
)
def test_errors_are_one_line_and_exit_2(args):
    """Bad input exits with status 2 and one line on stderr, no traceback."""
    out = run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("zrm: error:"), out.stderr
    assert "Traceback" not in out.stderr


def test_negative_mass_file_exit_2(tmp_path):
    """A parameter file with a negative mass gives one line naming m3."""
    p = tmp_path / "bad.toml"
    p.write_text("m = [1, 1, -1, 1, 1, 1, 1, 1, 1]\n")
    out = run("design", "--params", str(p))
    assert out.returncode == 2 and "m3" in out.stderr and len(out.stderr.strip().splitlines()) == 1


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
    assert rows[0].startswith("t,q1,q2,q3") and len(rows) == s["samples"] + 1


def test_plan_without_b_says_which_and_why():
    """Without --b, `zrm plan` picks a feasible plane and says which and why."""
    out = run("plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9")
    assert out.returncode == 0, out.stderr
    assert "middle of the widest common interval" in out.stdout


def test_simulate_json_keys(tmp_path):
    """`zrm simulate --json` has the documented keys; the reactionless case puts no moment on the base."""
    out = run("simulate", "--case", "reactionless", "--json", "--csv", str(tmp_path / "r.csv"))
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert set(s) >= {"peak_base_moment", "peak_dynamic_base_force", "max_constraint_violation",
                      "max_tracking_error", "peak_torque", "duration"}
    assert s["peak_base_moment"] < 1e-9 and s["duration"] == 1.5
    assert (tmp_path / "r.csv").exists()


def test_simulate_with_a_torque_cap_reports_the_saturation():
    """`zrm simulate --tau-max` below the path's needs keeps the torques at the cap and reports the excess."""
    out = run("simulate", "--case", "joint", "--tau-max", "0.3", "0.1", "0.2", "--json")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert s["torque_saturated"] and s["torque_excess"] > 0
    assert all(pk <= cap + 1e-12 for pk, cap in zip(s["peak_torque"], (0.3, 0.1, 0.2), strict=True))


@pytest.mark.parametrize(
    ("args", "pattern"),
    [(["reach", "--start", "5", "5", "--goal", "0.55", "0.9"], "unreachable"),
     (["plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--b", "9"], "would work"),
     (["plan", "--start", "0.5", "nan", "--goal", "0.55", "0.9"], "not finite"),
     (["simulate", "--tau-max", "0.3", "0", "0.2"], "positive torques"),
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
