"""Tests of the zrm command line: outputs, exit codes and one-line errors."""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from zrm_pin import TABLE_I, Arm, save_params
from zrm_pin.cli import main
from zrm_pin.model.urdf import urdf_string

from .hostile import listing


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


def _table_i_file(path: Path, tables: str = "", g: float = 9.81) -> Path:
    """Write Table I at gravity g [m/s^2] as a parameter file, with TOML tables appended; return its path."""
    save_params(dataclasses.replace(TABLE_I, g=g), path)
    path.write_text(path.read_text() + tables)
    return path


def test_design_text_prints_the_table(capsys):
    """`zrm design` prints Table I's layout with the exact design beside it."""
    assert main(["design", "--configurations", "20"]) == 0
    text = capsys.readouterr().out
    assert "lc exact" in text and "-0.2214" in text and "Pinocchio check" in text


def test_urdf_command_writes_the_generator_output(tmp_path):
    """`zrm urdf --out` writes the same file as the generator, and nothing else."""
    params = tmp_path / "p.toml"
    save_params(TABLE_I, params)
    out = tmp_path / "x.urdf"
    assert main(["urdf", "--params", str(params), "--out", str(out)]) == 0
    assert out.read_text() == urdf_string(TABLE_I)
    assert sorted(f.name for f in tmp_path.iterdir()) == ["p.toml", "x.urdf"]


def test_urdf_command_is_the_urdf_export(tmp_path, capsys):
    """`zrm urdf` writes what `zrm export --format urdf` writes (the file's gear ratios too) and refuses the same."""
    geared = tmp_path / "geared.toml"
    _table_i_file(geared, "[motors]\nrotor_inertia = 1e-5\ngear_ratio = [50, 40, 30]\n")
    a, b = tmp_path / "a.urdf", tmp_path / "b.urdf"
    assert main(["urdf", "--params", str(geared), "--out", str(a)]) == 0
    assert main(["export", "--format", "urdf", "--params", str(geared), "--out", str(b)]) == 0
    assert a.read_text() == b.read_text()
    assert [f"<mechanicalReduction>{n}" in a.read_text() for n in ("50", "40", "30")] == [True] * 3
    capsys.readouterr()
    for table in ("[payload]\nmass = 0.3\n", "[friction]\ncoulomb = 0.1\n"):
        loaded = tmp_path / "loaded.toml"
        _table_i_file(loaded, table)
        rc, _, err = _call(["urdf", "--params", str(loaded), "--out", str(tmp_path / "c.urdf")], capsys)
        assert "not the payload" in err or "not the friction" in err, err
        assert "zrm export --format mjcf" in _assert_one_error_line(rc, err)
        assert not (tmp_path / "c.urdf").exists()


def test_a_massless_payload_with_inertia_is_the_apis(tmp_path, capsys):
    """`--payload 0 --payload-inertia I` plans on Payload(0, I), as the API does; `--payload 0` alone drops a file's."""
    from zrm_pin import Arm, Payload, plan

    rc, out, err = _call(["plan", *AB, "--payload", "0", "--payload-inertia", "0.1", "--json"], capsys)
    assert rc == 0, err
    api = plan(Arm.exact().with_payload(Payload(0.0, 0.1)), (0.5, 0.5), (0.55, 0.9)).summary()
    bare = plan(Arm.exact(), (0.5, 0.5), (0.55, 0.9)).summary()
    s = json.loads(out)
    assert [s[k] for k in ("b", "q_start", "peak_torque")] == [api[k] for k in ("b", "q_start", "peak_torque")]
    assert s["peak_torque"] != bare["peak_torque"] and s["q_start"] != bare["q_start"]  # the inertia is there
    loaded = tmp_path / "loaded.toml"
    _table_i_file(loaded, "[payload]\nmass = 0.3\ninertia = 0.01\n")
    rc, out, err = _call(["plan", *AB, "--params", str(loaded), "--payload", "0", "--json"], capsys)
    assert rc == 0, err
    unloaded = plan(Arm.from_file(loaded).with_payload(None), (0.5, 0.5), (0.55, 0.9)).summary()
    assert json.loads(out)["peak_torque"] == unloaded["peak_torque"]


def test_plan_at_huge_torques_says_it_judged_by_the_rounding_floor(capsys):
    """`plan --duration 1e-5` on the exact design: reactionless to rounding, said, and no coupling warning."""
    rc, out, err = _call(["plan", *AB, "--duration", "1e-5"], capsys)
    assert rc == 0, err
    assert "reactionless to rounding" in out and "rounding floor of the base moment" in out
    assert "not reactionless" not in err and "decoupled" not in err
    rc, out, err = _call(["plan", *AB, "--duration", "1e-5", "--design", "table-i"], capsys)
    assert rc == 0 and "not reactionless" in err and "not decoupled" not in out and "decoupled arm" in err


def test_toppra_limits_hold_the_friction_and_any_size(capsys):
    """`plan --timing toppra`: friction slows the motion and its peak torques (friction in) reach the limits; a
    friction that takes a whole limit is the error's reason; limits of 1e6 N m time the motion too."""
    base = ["plan", *AB, "--timing", "toppra", "--json"]
    runs = {}
    for name, extra in (("bare", []), ("coulomb", ["--coulomb", "0.05"]), ("viscous", ["--viscous", "0.5"])):
        rc, out, err = _call([*base, "--tau-max", "1", "1", "1", *extra], capsys)
        assert rc == 0, err
        runs[name] = json.loads(out)
    for name in ("coulomb", "viscous"):
        assert runs[name]["duration"] > runs["bare"]["duration"]
        assert 0.98 <= max(runs[name]["peak_torque"]) <= 1.005
    rc, _, err = _call([*base, "--tau-max", "1", "1", "1", "--coulomb", "0.9"], capsys)
    assert "Coulomb friction and gravity alone" in _assert_one_error_line(rc, err)
    rc, out, err = _call([*base, "--tau-max", "1e6", "1e6", "1e6"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert 0.98e6 <= max(s["peak_torque"]) <= 1.005e6 and s["reactionless"] is True


def test_design_check_states_gravity_at_the_files_g(tmp_path, capsys):
    """`zrm design`'s gravity torques are those of the file's g (Pinocchio at that g agrees); g = 0 says why zero."""
    import dataclasses

    import numpy as np

    from zrm_pin.model.parameters import save_params
    from zrm_pin.model.robot import load_robot

    for g in (0.0, 3.7):
        path = tmp_path / f"g{g}.toml"
        save_params(dataclasses.replace(TABLE_I, g=g), path)
        rc, out, err = _call(["design", "--params", str(path), "--configurations", "30", "--json"], capsys)
        assert rc == 0, err
        check = json.loads(out)["table_i"]["check"]
        robot = load_robot(dataclasses.replace(TABLE_I, g=g))
        qs = np.random.default_rng(0).uniform(-np.pi, np.pi, size=(30, 3))  # check_balance's draws (seed 0)
        direct = max(float(np.abs(robot.gravity(q)).max()) for q in qs)
        assert check["g"] == g and check["max_gravity_torque_at_g"] == pytest.approx(direct, rel=1e-9, abs=1e-300)
        rc, out, err = _call(["design", "--params", str(path), "--configurations", "30"], capsys)
        assert rc == 0, err
        lines = out.splitlines()
        given = lines[next(i for i, line in enumerate(lines) if "max |h_ij|" in line) + 1]
        assert given.startswith("given ") and float(given.split()[3]) == pytest.approx(direct, rel=1e-3, abs=1e-300)
        assert f"N m at g = {g:g} m/s^2" in out
        assert ("zero by construction" in out) == (g == 0)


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
    assert rows[0].startswith("t [s],q1 [rad],q2 [rad],q3 [rad]") and len(rows) == s["samples"] + 1


def test_plan_without_b_says_which_and_why():
    """Without --b, `zrm plan` picks a feasible plane and says which and why."""
    out = run("plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9")
    assert out.returncode == 0, out.stderr
    assert "middle of the widest interval" in out.stdout and "on which a motion joins the points" in out.stdout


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


def test_version_prints_the_installed_version():
    """`zrm --version` prints the version pip installed."""
    from zrm_pin import __version__

    out = run("--version")
    assert out.returncode == 0 and out.stdout.strip() == f"zrm {__version__}"


def test_margin_option_reaches_the_limits():
    """`--margin` sets the parallelogram margin the command reports and works with (reach, workspace)."""
    out = run("reach", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--margin", "0.2", "--json")
    assert out.returncode == 0, out.stderr
    assert "margin 0.2 rad" in json.loads(out.stdout)["limits"]
    wide, narrow = (json.loads(run("workspace", "--b", "2.4", "--margin", m, "--json").stdout)["area"]
                    for m in ("0.05", "0.3"))
    assert wide > narrow


def test_design_designs_the_lc_a_file_leaves_out(tmp_path, capsys):
    """`zrm design --params F --write-params OUT` on a file without lc warns that it designs lc by Eq. (10) and
    writes a design that meets it, with the file's l, m, I and g; other commands refuse that file naming lc and
    the command."""
    from zrm_pin import load_params
    from zrm_pin.model.design import unmet_conditions

    given = tmp_path / "no_lc.toml"
    given.write_text("".join(f"{k} = {list(getattr(TABLE_I, k))}\n" for k in ("l", "m", "I")) + "g = 1.62\n")
    out_file = tmp_path / "designed.toml"
    assert main(["design", "--params", str(given), "--configurations", "5", "--write-params", str(out_file)]) == 0
    err = capsys.readouterr().err
    assert "gives no lc: designed from its m and l by Eq. (10)" in err and err.count("\n") == 1, err
    p = load_params(out_file)
    assert (p.l, p.m, p.I, p.g) == (TABLE_I.l, TABLE_I.m, TABLE_I.I, 1.62) and unmet_conditions(p) == []
    assert main(["urdf", "--params", str(given), "--out", str(tmp_path / "x.urdf")]) == 2
    err = capsys.readouterr().err
    assert "has no lc" in err and f"zrm design --params {given} --write-params OUT" in err, err
    assert not (tmp_path / "x.urdf").exists()


def test_design_write_params_writes_the_exact_design(tmp_path):
    """`zrm design --write-params` writes a parameter file that meets Eq. (10) and that the other commands take."""
    from zrm_pin import load_params
    from zrm_pin.model.design import balance_residual

    out_file = tmp_path / "exact.toml"
    out = run("design", "--configurations", "20", "--write-params", str(out_file))
    assert out.returncode == 0, out.stderr
    params = load_params(out_file)
    assert abs(balance_residual(params)).max() < 1e-12
    assert abs(balance_residual(TABLE_I)).max() > 1e-5
    plan = run("plan", *AB, "--params", str(out_file), "--json")
    assert plan.returncode == 0, plan.stderr
    assert json.loads(plan.stdout)["reactionless"] is True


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


def test_console_output_has_units_and_no_python_reprs():
    """`zrm plan` and `zrm simulate` print labelled values with units, never numpy reprs or 17-digit floats."""
    import re

    for args in (["plan", *AB], ["simulate", "--case", "cartesian", "--tau-max", "0.3", "0.1", "0.2"]):
        out = run(*args)
        assert out.returncode == 0, out.stderr
        assert "N m" in out.stdout and " rad" in out.stdout
        assert not re.search(r"np\.|array\(|\d\.\d{9,}|\{'", out.stdout + out.stderr), out.stdout


def test_simulate_takes_any_points_and_a_parameter_file(tmp_path):
    """`zrm simulate --params FILE --start --goal` runs a user's own design between the user's points."""
    exact = tmp_path / "exact.toml"
    assert run("design", "--configurations", "5", "--write-params", str(exact)).returncode == 0
    out = run("simulate", "--params", str(exact), "--start", "0.45", "0.55", "--goal", "0.6", "0.8", "--json")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert s["reactionless"] is True and s["goal_reached"] is True
    assert abs(s["goal_point"][0] - 0.6) < 1e-6 and abs(s["goal_point"][1] - 0.8) < 1e-6


def test_saturated_run_says_it_missed_the_goal():
    """A run capped below the motion's needs says on stderr that it missed the goal, with the tip error."""
    out = run("simulate", "--case", "reactionless", "--tau-max", "0.2", "0.06", "0.13", "--json")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert s["goal_reached"] is False and s["goal_tip_error"] > 1e-3
    assert "goal" in out.stderr and "missed" in out.stderr


def test_simulate_chooses_the_plane_a_payload_needs_and_says_why(capsys):
    """With a 0.5 kg payload the paper's b misses B: `zrm simulate` between A and B runs on the plane zrm plan
    chooses (choose_plane on the same arm), says why in the text and gives b and the reason in the JSON."""
    from zrm_pin import Arm
    from zrm_pin.cases import PAPER_B
    from zrm_pin.model.hardware import Payload
    from zrm_pin.planning.reach import choose_plane

    argv = ["simulate", "--case", "reactionless", *AB, "--payload", "0.5"]
    rc, out, err = _call([*argv, "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    b, why = choose_plane(Arm.exact().with_payload(Payload(0.5, 0.0, (0.0, 0.0))), (0.5, 0.5), (0.55, 0.9))
    assert s["b"] == b != PAPER_B and why in s["plane_reason"] and s["goal_reached"] is True
    rc, out, _ = _call(argv, capsys)
    assert rc == 0 and f"plane: the paper's b = {PAPER_B:g} rad does not join A and B on this arm" in out
    rc, out, _ = _call(["simulate", "--json"], capsys)
    assert rc == 0 and json.loads(out)["b"] == PAPER_B


def test_simulate_console_prints_the_rows_that_apply(capsys):
    """Without a cap, friction or reaction-free law the console has no "none" row and no cap rows, while the JSON
    keeps those keys as null; with --tau-max the cap rows are printed."""
    rc, out, err = _call(["simulate", "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    for key in ("torque_excess", "friction_smoothing", "peak_removed_moment", "final_plane_offset"):
        assert key in s and s[key] is None, key
    rc, out, _ = _call(["simulate"], capsys)
    assert rc == 0 and "none" not in out and "cap" not in out
    rows = [line for line in out.splitlines() if line.startswith("  ")]
    assert 0 < len(rows) <= 16
    rc, out, _ = _call(["simulate", "--tau-max", "1", "1", "1"], capsys)
    assert rc == 0 and "torques capped" in out and "largest torque wanted above the cap" in out


def test_simulate_prints_the_gravity_the_arm_has(tmp_path, capsys):
    """A parameter file with g = 0 simulates without gravity, and the run says so (the default --gravity on
    notwithstanding); the built-in design says its g."""
    from zrm_pin import Arm

    params = tmp_path / "space.toml"
    _table_i_file(params, g=0.0)
    rc, out, err = _call(["simulate", "--params", str(params), "--case", "reactionless"], capsys)
    assert rc == 0, err
    assert "gravity off (g = 0)" in out and "gravity on" not in out and "weight" not in out
    rc, out, _ = _call(["simulate", "--params", str(params), "--json"], capsys)
    assert json.loads(out)["static_base_force"] == 0.0
    rc, out, _ = _call(["simulate"], capsys)
    assert f"gravity {Arm.exact().gravity:.4g} m/s^2 along -y" in out


def test_durations_below_ten_control_periods_are_refused(capsys):
    """`zrm simulate` and `zrm robustness` refuse a travel time below 10 control periods in one line naming the
    bound; --dt moves the bound."""
    from zrm_pin.simulation import MIN_CONTROL_STEPS

    for argv, dt in ((["simulate", "--duration", "1e-9", "--json"], 1e-3),
                     (["simulate", "--duration", "0.015", "--dt", "2e-3"], 2e-3),
                     (["robustness", "--n", "2", "--duration", "1e-6"], 1e-3)):
        rc, out, err = _call(argv, capsys)
        line = _assert_one_error_line(rc, err)
        assert f"at least {MIN_CONTROL_STEPS * dt:.4g} s" in line and out == ""


def test_robustness_defaults_are_tolerances_stated_in_help(capsys):
    """`zrm robustness` with no sigma runs the default tolerances --help states with units, so its arms differ;
    all four sigmas 0 is one error line."""
    from zrm_pin.robustness import DEFAULT_TOLERANCES

    tol = DEFAULT_TOLERANCES
    rc, out, _ = _call(["robustness", "--help"], capsys)
    text = " ".join(out.split())
    assert rc == 0
    for value in (f"default {tol.lc:g} m", f"default {tol.m:g}", f"default {tol.I:g}", f"default {tol.l:g} m"):
        assert value in text, value
    rc, out, err = _call(["robustness", "--n", "3", "--workers", "1", "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert s["sigma"] == tol.as_dict()
    assert s["peak_base_moment"]["min"] < s["peak_base_moment"]["max"]
    rc, out, err = _call(["robustness", "--n", "2", "--sigma-lc", "0", "--sigma-m", "0", "--sigma-I", "0",
                          "--sigma-l", "0"], capsys)
    assert "every standard deviation is 0" in _assert_one_error_line(rc, err)


# --------------------------------------------------------------------------- hardening: bad command lines

AB = ["--start", "0.5", "0.5", "--goal", "0.55", "0.9"]


def _fill(args: list[str], data: Path, out: Path) -> list[str]:
    return [a.replace("{d}", str(data)).replace("{o}", str(out)) for a in args]


def _call(argv: list[str], capsys) -> tuple[int, str, str]:
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse errors
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


def _assert_one_error_line(rc: int, err: str) -> str:
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("zrm: error:"), err
    assert "Traceback" not in err
    return lines[0]


TOPPRA = ["--timing", "toppra"]
#: Bad command lines: (id, argv, a word the error line must contain). {d} is the data folder, {o} the output one.
CLI_CASES = [
    # non-finite numbers, in every numeric option
    ("start-nan", ["plan", "--start", "nan", "0.5", "--goal", "0.55", "0.9", "--csv", "{o}/m.csv"], "not finite"),
    ("goal-inf", ["plan", "--start", "0.5", "0.5", "--goal", "0.55", "inf", "--png", "{o}/m.png"], "not finite"),
    ("b=-inf", ["plan", *AB, "--b=-inf", "--csv", "{o}/m.csv"], "not finite"),
    ("b -inf token", ["plan", *AB, "--b", "-inf"], "--b"),
    ("b-nan", ["plan", *AB, "--b", "nan"], "not finite"),
    ("duration-nan", ["plan", *AB, "--duration", "nan"], "not finite"),
    ("duration-inf", ["plan", *AB, "--duration", "inf"], "not finite"),
    ("tau-max-inf", ["plan", *AB, *TOPPRA, "--tau-max", "1", "inf", "1"], "not finite"),
    ("tau-max-nan", ["plan", *AB, *TOPPRA, "--tau-max", "nan", "1", "1"], "not finite"),
    ("vel-max-nan", ["plan", *AB, *TOPPRA, "--vel-max", "1", "1", "nan"], "not finite"),
    ("alpha1-nan", ["plan", *AB, "--alpha1", "nan", "2"], "not finite"),
    ("alpha2-inf", ["reach", *AB, "--alpha2", "0.2", "inf"], "not finite"),
    ("reach-start-inf", ["reach", "--start", "inf", "0", "--goal", "0.55", "0.9"], "not finite"),
    ("workspace-b-nan", ["workspace", "--b", "nan", "--png", "{o}/w.png"], "not finite"),
    ("workspace-b-inf", ["workspace", "--b", "inf"], "not finite"),
    ("point-nan", ["workspace", "--b", "2.4", "--point", "nan", "0.5"], "not finite"),
    ("point-minus-inf", ["workspace", "--b", "2.4", "--point=0.5", "-inf"], "--point"),
    ("dt-inf", ["simulate", "--dt", "inf", "--csv", "{o}/s.csv"], "not finite"),
    ("dt-nan", ["simulate", "--dt", "nan"], "not finite"),
    ("port-nan", ["view", "--port", "nan", "--no-block"], "--port"),
    ("configurations-nan", ["design", "--configurations", "nan"], "--configurations"),
    # numbers out of range
    ("duration-zero", ["plan", *AB, "--duration", "0", "--csv", "{o}/m.csv"], "duration"),
    ("duration-negative", ["plan", *AB, "--duration", "-1"], "duration"),
    ("duration-huge", ["plan", *AB, "--duration", "1e300", "--csv", "{o}/m.csv"], "duration"),
    ("duration-tiny-overflow", ["plan", *AB, "--duration", "1e-300", "--csv", "{o}/m.csv"], "overflow"),
    ("tau-max-zero", ["plan", *AB, *TOPPRA, "--tau-max", "0", "1", "1"], "tau_max"),
    ("tau-max-negative", ["plan", *AB, *TOPPRA, "--tau-max", "-1", "1", "1"], "tau_max"),
    ("vel-max-zero", ["plan", *AB, *TOPPRA, "--vel-max", "0", "1", "1"], "vel_max"),
    ("vel-max-tiny", ["plan", *AB, *TOPPRA, "--vel-max", "1e-300", "1", "1", "--csv", "{o}/m.csv"], "velocity"),
    ("tau-max-without-toppra", ["plan", *AB, "--tau-max", "1", "1", "1"], "toppra"),
    ("dt-zero", ["simulate", "--dt", "0", "--png", "{o}/s.png"], "dt"),
    ("dt-too-large", ["simulate", "--dt", "1"], "dt"),
    ("dt-tiny", ["simulate", "--dt", "1e-300", "--csv", "{o}/s.csv"], "dt"),
    ("configurations-zero", ["design", "--configurations", "0"], "at least 1"),
    ("configurations-negative", ["design", "--configurations", "-5"], "--configurations"),
    ("configurations-word", ["design", "--configurations", "many"], "--configurations"),
    ("port-out-of-range", ["view", "--port", "70000", "--no-block", "--html", "{o}/v.html"], "port"),
    ("port-negative", ["view", "--port", "-1", "--no-block"], "port"),
    # points out of reach
    ("unreachable-point", ["reach", "--start", "5", "5", "--goal", "0.55", "0.9", "--png", "{o}/r.png"],
     "unreachable"),
    ("point-on-axis", ["plan", "--start", "0", "0", "--goal", "0.55", "0.9"], "base axis"),
    ("point-far-far-away", ["plan", "--start", "1e308", "1e308", "--goal", "0.55", "0.9"], "beyond"),
    ("point-1e200", ["reach", "--start", "1e200", "1e200", "--goal", "0.55", "0.9"], "beyond"),
    ("goal-unreachable-plan", ["plan", "--start", "0.5", "0.5", "--goal", "3", "0", "--csv", "{o}/m.csv"],
     "unreachable"),
    # planes no point is on
    ("plane-off-range", ["plan", *AB, "--b", "9", "--csv", "{o}/m.csv", "--png", "{o}/m.png"], "would work"),
    ("plane-huge", ["plan", *AB, "--b", "1e300"], "beyond"),
    ("workspace-huge-b", ["workspace", "--b", "1e7", "--png", "{o}/w.png"], "beyond"),
    ("workspace-huge-plane", ["workspace", "--b", "1e300"], "beyond"),
    # limits that leave nothing, or are malformed
    ("limits-leave-nothing", ["reach", *AB, "--alpha1", "3.1", "3.14", "--png", "{o}/r.png"], "no admissible"),
    ("limits-leave-nothing-plan", ["plan", *AB, "--alpha2", "3.1", "3.14"], "no admissible"),
    ("limits-reversed", ["plan", *AB, "--alpha1", "2", "1"], "lo >= hi"),
    ("limits-outside-2pi", ["reach", *AB, "--alpha2", "0", "7"], "outside"),
    ("limits-negative", ["workspace", "--b", "2.4", "--alpha1", "-1", "1"], "outside"),
    # timing that cannot be met
    ("toppra-infeasible", ["plan", *AB, "--design", "table-i", *TOPPRA, "--tau-max", "1e-5", "1", "1",
                           "--csv", "{o}/m.csv", "--png", "{o}/m.png"], "motor 1"),
    ("toppra-no-motion", ["plan", "--start", "0.5", "0.5", "--goal", "0.5", "0.5", *TOPPRA], "does not move"),
    ("toppra-friction-takes-the-limit", ["plan", *AB, *TOPPRA, "--tau-max", "1", "1", "1", "--coulomb", "0.9",
                                         "--csv", "{o}/m.csv"], "Coulomb friction"),
    ("simulate-cap-zero", ["simulate", "--tau-max", "1", "0", "1", "--csv", "{o}/s.csv"], "tau_max"),
    # parameter files
    ("negative-mass", ["design", "--params", "{d}/neg_mass.toml"], "m3"),
    ("broken-shared-length", ["plan", *AB, "--params", "{d}/shared.toml", "--csv", "{o}/m.csv"], "l4"),
    ("not-toml", ["design", "--params", "{d}/not_toml.toml"], "not valid TOML"),
    ("unknown-key", ["design", "--params", "{d}/unknown.toml"], "unknown key"),
    ("empty-file", ["design", "--params", "{d}/empty.toml"], "empty"),
    ("blank-file", ["urdf", "--params", "{d}/blank.toml", "--out", "{o}/x.urdf"], "empty"),
    ("binary-file", ["design", "--params", "{d}/binary.toml"], "not valid TOML"),
    ("string-value", ["design", "--params", "{d}/string.toml"], "not a number"),
    ("short-list", ["design", "--params", "{d}/short.toml"], "nine"),
    ("nan-in-file", ["design", "--params", "{d}/nan_g.toml"], "not finite"),
    ("inf-in-file", ["simulate", "--params", "{d}/inf_g.toml", "--csv", "{o}/s.csv"], "not finite"),
    ("negative-gravity", ["design", "--params", "{d}/neg_g.toml"], "negative"),
    ("zero-inertia", ["design", "--params", "{d}/zero_inertia.toml"], "I1"),
    ("bool-value", ["design", "--params", "{d}/bool.toml"], "not a number"),
    ("huge-value", ["design", "--params", "{d}/huge.toml"], "lc1"),
    ("tiny-length", ["design", "--params", "{d}/tiny.toml"], "l1"),
    ("huge-mass", ["design", "--params", "{d}/big_mass.toml"], "m1"),
    ("too-large-file", ["design", "--params", "{d}/too_large.toml"], "larger than"),
    ("missing-file", ["design", "--params", "{d}/nowhere.toml"], "does not exist"),
    ("dangling-link", ["reach", *AB, "--params", "{d}/dangling.toml"], "does not exist"),
    ("unreadable-path-through-a-file", ["design", "--params", "{d}/good.toml/x"], "cannot read"),
    ("fifo-as-file", ["design", "--params", "{d}/fifo.toml"], "not a regular file"),
    ("directory-as-file", ["workspace", "--b", "2.4", "--params", "{d}/folder.toml"], "directory"),
    # outputs in a missing folder, for every command with an output option, and outputs that are folders
    ("urdf-out-missing-dir", ["urdf", "--out", "{o}/missing/x.urdf"], "does not exist"),
    ("urdf-out-is-dir", ["urdf", "--out", "{o}"], "directory"),
    ("reach-png-missing-dir", ["reach", *AB, "--png", "{o}/missing/r.png"], "does not exist"),
    ("workspace-png-missing-dir", ["workspace", "--b", "2.4", "--png", "{o}/missing/w.png"], "does not exist"),
    ("plan-csv-missing-dir", ["plan", *AB, "--csv", "{o}/missing/m.csv", "--png", "{o}/m.png"], "does not exist"),
    ("plan-png-missing-dir", ["plan", *AB, "--csv", "{o}/m.csv", "--png", "{o}/missing/m.png"], "does not exist"),
    ("simulate-csv-missing-dir", ["simulate", "--csv", "{o}/missing/s.csv"], "does not exist"),
    ("simulate-png-missing-dir", ["simulate", "--csv", "{o}/s.csv", "--png", "{o}/missing/s.png"],
     "does not exist"),
    ("view-html-missing-dir", ["view", "--no-block", "--html", "{o}/missing/v.html"], "does not exist"),
    ("reproduce-out-missing-dir", ["reproduce", "--no-progress", "--out", "{o}/missing/report"], "does not exist"),
    ("reproduce-out-is-a-file", ["reproduce", "--no-progress", "--out", "{d}/good.toml"], "not a folder"),
    ("output-through-a-file", ["urdf", "--out", "{d}/good.toml/x.urdf"], "does not exist"),
    # the command line itself
    ("unknown-command", ["nosuchcommand"], "invalid choice"),
    ("unknown-option", ["design", "--bogus"], "unrecognized"),
    ("invalid-case", ["simulate", "--case", "nope"], "invalid choice"),
    ("invalid-design", ["plan", *AB, "--design", "nope"], "invalid choice"),
    ("invalid-timing", ["plan", *AB, "--timing", "fast"], "invalid choice"),
    ("missing-goal", ["plan", "--start", "0.5", "0.5"], "--goal"),
    ("one-coordinate", ["reach", "--start", "0.5", "--goal", "0.55", "0.9"], "--start"),
    ("word-for-number", ["workspace", "--b", "two"], "not a number"),
    ("no-command", [], "required"),
    ("view-html-and-port", ["view", "--html", "{o}/v.html", "--port", "8123"], "--port"),
]


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES])
def test_bad_command_line_is_one_error_line_and_no_file(argv, needle, dirs, capsys):
    """Each bad command line exits 2 with one `zrm: error:` line naming the problem and writes no file anywhere."""
    data, out, cwd = dirs
    before = listing(data)
    rc, _, err = _call(_fill(argv, data, out), capsys)
    line = _assert_one_error_line(rc, err)
    assert needle in line, line
    assert listing(out, cwd) == [], "partial output left behind"
    assert listing(data) == before, "temporary files left behind"


#: End-to-end cases (a fresh interpreter each): the one-line, no-traceback promise as a user sees it.
E2E_CASES = [
    ("nan", ["plan", "--start", "0.5", "nan", "--goal", "0.55", "0.9", "--csv", "{o}/m.csv"], "not finite"),
    ("negative-mass", ["design", "--params", "{d}/neg_mass.toml"], "m3"),
    ("fifo", ["plan", *AB, "--params", "{d}/fifo.toml", "--png", "{o}/m.png"], "not a regular file"),
    ("toppra-infeasible", ["plan", *AB, "--design", "table-i", *TOPPRA, "--tau-max", "1e-5", "1", "1", "--csv",
                           "{o}/m.csv"], "motor 1"),
    ("plane-huge-overflow", ["plan", *AB, "--b", "1e300"], "beyond"),
    ("missing-dir", ["simulate", "--csv", "{o}/missing/s.csv"], "does not exist"),
]


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in E2E_CASES], ids=[c[0] for c in E2E_CASES])
def test_bad_input_end_to_end_has_no_traceback(argv, needle, dirs):
    """Through `python -m zrm_pin`, bad input gives status 2, one error line, no traceback, no file."""
    data, out, cwd = dirs
    res = run(*_fill(argv, data, out))
    line = _assert_one_error_line(res.returncode, res.stderr)
    assert needle in line and res.stdout == ""
    assert listing(out, cwd) == []


def test_busy_port_is_one_error_line():
    """`zrm view --port` on a port another program listens on exits 2 with one line and prints nothing else."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        port = sock.getsockname()[1]
        res = run("view", "--port", str(port), "--no-block")
    line = _assert_one_error_line(res.returncode, res.stderr)
    assert "busy" in line and str(port) in line
    assert res.stdout == ""


def _processes_marked(mark: str) -> list[int]:
    """Return the live processes whose environment holds ``ZRM_TEST_MARK=<mark>``."""
    found = []
    for entry in os.listdir("/proc"):
        try:
            environ = Path(f"/proc/{entry}/environ").read_bytes() if entry.isdigit() else b""
            state = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()[0] if environ else "Z"
        except OSError:
            continue
        if f"ZRM_TEST_MARK={mark}".encode() in environ.split(b"\0") and state != "Z":
            found.append(int(entry))
    return found


def _view(*args: str) -> tuple[subprocess.CompletedProcess, list[int]]:
    """Run `zrm view ARGS` with a mark in its environment; return its result and the marked processes left."""
    mark = f"{os.getpid()}-{time.monotonic_ns()}"
    env = dict(os.environ, ZRM_TEST_MARK=mark)
    res = subprocess.run([sys.executable, "-m", "zrm_pin", "view", *args], capture_output=True, text=True,
                         timeout=300, env=env)
    return res, _processes_marked(mark)


def test_view_html_writes_the_page_and_exits_with_no_server_left(tmp_path):
    """`zrm view --html F` writes the self-contained page, exits 0 with no process of its own left running, and
    prints where the page is, with no URL and no Ctrl-C (nothing serves it)."""
    page = tmp_path / "v.html"
    res, left = _view("--html", str(page))
    assert res.returncode == 0, res.stderr
    assert left == []
    assert page.stat().st_size > 0.5e6 and "zrm-time-bar" in page.read_text(encoding="utf-8")
    assert str(page) in res.stdout and "no server" in res.stdout
    assert "http://" not in res.stdout and "Ctrl-C" not in res.stdout


def test_view_no_block_prints_no_url_it_has_stopped(tmp_path):
    """`zrm view --no-block` exits 0 with no server left and prints no URL or Ctrl-C: it says the server stopped."""
    res, left = _view("--no-block")
    assert res.returncode == 0, res.stderr
    assert left == []
    assert "http://" not in res.stdout and "Ctrl-C" not in res.stdout
    assert "stopped" in res.stdout and "--no-block" in res.stdout


def test_warnings_do_not_break_the_one_line_error(capsys):
    """A numpy overflow inside the work (b = 1e300) leaves only the error line on stderr."""
    rc, _, err = _call(["plan", *AB, "--b", "1e300"], capsys)
    _assert_one_error_line(rc, err)
    assert "RuntimeWarning" not in err




# --------------------------------------------------------------------------- hardening: numbers, counts, paths

def _subparsers():
    """Each command's parser, by name."""
    from zrm_pin.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, sub.choices


#: The least each command needs besides the option under test.
_REQUIRED = {"reach": AB, "plan": AB, "workspace": ["--b", "1"], "urdf": ["--out", "x.urdf"],
             "sweep": ["--space", "space.toml", "--out", "sweep-out", "--n", "1"]}


def _options(match):
    """(command, action) of every option whose value type ``match`` accepts."""
    _, commands = _subparsers()
    return [(name, a) for name, p in commands.items() for a in p._actions if a.option_strings and match(a.type)]


@pytest.mark.parametrize("text", ["-1e-3", "-1E+2", "-.5e-1", "-2.5", "-7"])
def test_every_numeric_option_reads_negative_scientific_numbers(text):
    """Every float option takes a negative number in any notation as its value, not as an option."""
    from zrm_pin.cli._common import _finite

    parser, _ = _subparsers()
    options = _options(lambda t: t is _finite)
    assert len(options) >= 20  # every --b, --start, --tau-max, --alpha1, ... of every command
    for command, action in options:
        n = action.nargs if isinstance(action.nargs, int) else 1
        args = parser.parse_args([command, *_REQUIRED.get(command, []), action.option_strings[0], *[text] * n])
        expected = float(text) if action.nargs is None else [float(text)] * n
        if isinstance(action, argparse._AppendAction):
            expected = [expected]
        assert getattr(args, action.dest) == expected, (command, action.option_strings)


def test_negative_scientific_numbers_reach_the_command(capsys):
    """`--b -1e-3` and `--start -1e-1 0.5` are read as numbers: the error is about the plane, not the option."""
    rc, _, err = _call(["plan", "--start", "0.5", "0.5", "--goal", "0.55", "0.9", "--b", "-1e-3"], capsys)
    assert "b = -0.001 rad" in _assert_one_error_line(rc, err)
    rc, _, err = _call(["plan", "--start", "-1e-1", "0.5", "--goal", "0.55", "0.9"], capsys)
    assert "(-0.1, 0.5) m" in _assert_one_error_line(rc, err)


def test_every_count_states_its_upper_bound(capsys):
    """Every integer option refuses one more than its bound, and 1e14, with one line that states the bound."""
    from zrm_pin.cli._common import _Count

    parser, _ = _subparsers()
    options = _options(lambda t: isinstance(t, _Count))
    assert {a.option_strings[0] for _, a in options} >= {"--configurations", "--port"}
    for command, action in options:
        option, hi = action.option_strings[0], action.type.hi
        for text in (str(hi), f"{hi:.{len(str(hi)) - 1}e}"):
            value = getattr(parser.parse_args([command, *_REQUIRED.get(command, []), option, text]), action.dest)
            assert (value if action.nargs is None else value[0]) == hi  # a list option takes one value here
        for text in (str(hi + 1), "1e14", "9" * 5000):
            rc, _, err = _call([command, *_REQUIRED.get(command, []), option, text], capsys)
            line = _assert_one_error_line(rc, err)
            assert option in line and f"at most {hi}" in line, line
    rc, _, err = _call(["workspace", "--b", "2.4", *["--point", "0.5", "0.5"] * 10_001], capsys)
    assert "at most 10000 points" in _assert_one_error_line(rc, err)


def test_empty_paths_are_errors(capsys, dirs):
    """An empty path for any file option (`--params ""`, `--csv ""`, ...) is one error line, not Table I or nothing."""
    from zrm_pin.cli._common import _path

    options = _options(lambda t: t is _path)
    assert {a.option_strings[0] for _, a in options} >= {"--params", "--csv", "--png", "--out", "--html",
                                                         "--write-params"}
    for command, action in options:
        option = action.option_strings[0]
        rc, _, err = _call([command, *_REQUIRED.get(command, []), option, ""], capsys)
        line = _assert_one_error_line(rc, err)
        assert option in line and "empty path" in line


def test_json_is_valid_even_when_a_value_overflows(capsys):
    """A denormal --tau-max overflows torque_excess; --json then still prints strict JSON, with null for it."""

    def refuse(constant):
        raise AssertionError(f"{constant} in --json output")

    rc, out, _ = _call(["simulate", "--case", "joint", "--tau-max", "5e-324", "1", "1", "--json"], capsys)
    assert rc == 0
    s = json.loads(out, parse_constant=refuse)
    assert s["torque_excess"] is None and s["torque_saturated"] is True


@pytest.mark.parametrize("args", [["design", "--configurations", "5"], ["design", "--configurations", "5", "--json"]])
def test_stdout_on_a_full_device_is_one_error_line(args):
    """`zrm design > /dev/full` exits 2 with one line saying no space is left (no 'Exception ignored')."""
    with open("/dev/full", "w") as full:
        res = subprocess.run([sys.executable, "-m", "zrm_pin", *args], stdout=full, stderr=subprocess.PIPE,
                             text=True, timeout=120)
    line = _assert_one_error_line(res.returncode, res.stderr)
    assert "standard output" in line and "no space left" in line


# --------------------------------------------------------------------------- hardening: several outputs

def _bad_second_output(out: Path, kind: str) -> str:
    target = out / "x.png"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "folder":
        target.mkdir()
    elif kind == "socket":
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(target))
        s.close()
    elif kind == "missing-folder":
        target = out / "missing" / "x.png"
    elif kind == "long-name":
        target = out / ("x" * 256)
    return str(target)


@pytest.mark.parametrize("kind", ["fifo", "folder", "socket", "missing-folder", "long-name"])
def test_a_bad_later_output_leaves_no_earlier_one(kind, dirs, capsys):
    """`--csv ok.csv --png <bad>` writes neither: every output is checked before any is written."""
    _, out, _ = dirs
    bad = _bad_second_output(out, kind)
    before = listing(out)
    for command in (["plan", *AB], ["simulate", "--case", "reactionless"]):
        rc, _, err = _call([*command, "--csv", str(out / "ok.csv"), "--png", bad], capsys)
        _assert_one_error_line(rc, err)
        assert listing(out) == before


def test_a_failure_while_writing_the_second_output_leaves_none(dirs, capsys, monkeypatch):
    """When the PNG fails after the CSV was made (a full disk, say), neither file is left, nor a temporary one."""
    import zrm_pin.show.figures as figures
    from zrm_pin.errors import InputFileError

    _, out, _ = dirs

    def full(fig, path, *a, **k):
        raise InputFileError(str(path), f"cannot write {path}: no space left on device; free some space")
    monkeypatch.setattr(figures, "save_png", full)
    rc, _, err = _call(["plan", *AB, "--csv", str(out / "m.csv"), "--png", str(out / "m.png")], capsys)
    assert "no space left" in _assert_one_error_line(rc, err)
    assert listing(out) == []


@pytest.mark.parametrize("second", ["{o}/m", "{o}/./m", "{o}/sub/../m", "{o}/link"])
def test_the_same_path_twice_is_refused(second, dirs, capsys):
    """`--csv out --png out` (also through '.', '..' or a link) is refused before any work; nothing is written."""
    _, out, _ = dirs
    (out / "sub").mkdir()
    (out / "link").symlink_to(out / "m")
    before = listing(out)
    rc, _, err = _call(["plan", *AB, "--csv", str(out / "m"), "--png", second.replace("{o}", str(out))], capsys)
    line = _assert_one_error_line(rc, err)
    assert "--csv and --png" in line and "same file" in line
    assert listing(out) == before


def _char_device(folder: Path, minor: int) -> Path:
    """A private /dev/null (3) or /dev/full (7) node when root (a bug then replaces only it), else the real one."""
    import stat

    if os.geteuid() != 0:
        return Path("/dev/null" if minor == 3 else "/dev/full")
    node = folder / f"dev{minor}"
    os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    return node


def test_outputs_to_character_devices(tmp_path, capsys):
    """`--csv /dev/null` writes into the device and leaves it a device; `/dev/full` is one 'no space left' line."""
    import stat

    null, full = _char_device(tmp_path, 3), _char_device(tmp_path, 7)
    rc, _, err = _call(["plan", *AB, "--csv", str(null), "--png", str(null)], capsys)
    assert rc == 0, err
    assert stat.S_ISCHR(os.stat(null).st_mode)
    rc, _, err = _call(["urdf", "--out", str(full)], capsys)
    assert "no space left on device" in _assert_one_error_line(rc, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == (["dev3", "dev7"] if null.parent == tmp_path else [])


def test_long_file_names(tmp_path, capsys):
    """A 250-byte (and a 255-byte) output name works; 256 bytes is one error line naming the limit."""
    for size in (250, 255):
        rc, _, err = _call(["urdf", "--out", str(tmp_path / ("u" * size))], capsys)
        assert rc == 0, err
    rc, _, err = _call(["plan", *AB, "--csv", str(tmp_path / ("c" * 256))], capsys)
    assert "at most 255" in _assert_one_error_line(rc, err)
    assert sorted(len(p.name) for p in tmp_path.iterdir()) == [250, 255]


# --------------------------------------------------------------------------- hardening: signals

#: Runs the CLI in a child that sends itself a signal when the named function (``module.function`` or
#: ``module.Class.method``) is first called; a signal named ``gc:SIGTERM`` is sent from inside a garbage-collector
#: callback, where Python prints the handler's exception as "Exception ignored" and goes on.
_SIGNAL_AT = r"""
import gc, importlib, os, signal, sys
where, how, *argv = sys.argv[1:]
path = where.split(".")
for k in range(len(path) - 1, 0, -1):
    try:
        owner = importlib.import_module(".".join(path[:k]))
        break
    except ImportError:
        continue
for part in path[k:-1]:
    owner = getattr(owner, part)
name = path[-1]
real = getattr(owner, name)
in_gc, _, signame = how.rpartition(":")

def send():
    os.kill(os.getpid(), getattr(signal, signame))

def from_gc(phase, info):
    gc.callbacks.remove(from_gc)
    send()

def hooked(*args, **kwargs):
    setattr(owner, name, real)
    if in_gc:
        gc.callbacks.append(from_gc)
        gc.collect()
    else:
        send()
    return real(*args, **kwargs)

setattr(owner, name, hooked)
from zrm_pin.cli import main
sys.exit(main(argv))
"""

_SIGNALS = ["SIGINT", "SIGTERM", "SIGHUP"]


def _run_child(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", script, *args], capture_output=True, text=True, timeout=300)


def _assert_interrupted(res: subprocess.CompletedProcess, signame: str) -> None:
    """Status 128 + signum, the one line alone on stderr (``gc:`` in front of the name is how it was sent)."""
    import signal

    signame = signame.rpartition(":")[2]
    assert res.returncode == 128 + getattr(signal, signame), res.stderr
    assert res.stderr == f"zrm: interrupted ({signame})\n", res.stderr


@pytest.mark.parametrize("signame", _SIGNALS)
@pytest.mark.parametrize("where", ["tempfile.mkstemp", "os.fsync", "os.replace"])
def test_a_signal_at_any_step_of_a_write_leaves_a_whole_file_or_none(tmp_path, where, signame):
    """A signal while a file is written: one line, 128 + signum, no temporary file; a rename under way is finished."""
    out = tmp_path / "x.urdf"
    res = _run_child(_SIGNAL_AT, where, signame, "urdf", "--out", str(out))
    _assert_interrupted(res, signame)
    assert [p.name for p in tmp_path.iterdir()] == (["x.urdf"] if where == "os.replace" else [])
    if out.exists():
        assert out.read_text() == urdf_string(Arm.exact().params)  # as zrm export --format urdf: the exact design


@pytest.mark.parametrize("signame", [*_SIGNALS, "gc:SIGTERM"])
def test_a_signal_between_two_outputs_leaves_neither(tmp_path, signame):
    """A signal while the PNG is drawn, after the CSV was made, leaves neither output and no temporary file; so
    does one whose exception is lost in a garbage-collector callback (the command still stops before writing)."""
    res = _run_child(_SIGNAL_AT, "zrm_pin.show.figures.plot_trajectory", signame, "plan", *AB,
                     "--csv", str(tmp_path / "m.csv"), "--png", str(tmp_path / "m.png"))
    _assert_interrupted(res, signame)
    assert list(tmp_path.iterdir()) == [] and res.stdout == ""


@pytest.mark.parametrize(("argv", "where"), [
    (["reproduce", "--out", "{out}"], "zrm_pin.report.design_summary"),
    (["sweep", "--space", "{space}", "--n", "6", "--workers", "1", "--out", "{out}"],
     "zrm_pin.sweep.run.evaluate_item"),
], ids=["reproduce", "sweep"])
def test_a_signal_lost_in_a_gc_callback_still_stops_the_work_and_writes_nothing(tmp_path, argv, where):
    """SIGTERM from a garbage-collector callback (where the handler's exception is printed as ignored and lost)
    during the first section of `zrm reproduce` or the first design of a sweep stops the command at its next
    step (a section, a batch): the one line, 143, nothing printed on stdout, no folder and no temporary one."""
    space = tmp_path / "in" / "space.toml"
    space.parent.mkdir()
    space.write_text("[vary]\nm9 = [0.2, 0.3]\n[workspace]\nmesh = 0.08\n")
    out = tmp_path / "out"
    res = _run_child(_SIGNAL_AT, where, "gc:SIGTERM", *(a.format(out=out, space=space) for a in argv))
    _assert_interrupted(res, "SIGTERM")
    assert res.stdout == "" and sorted(p.name for p in tmp_path.iterdir()) == ["in"]


_SWALLOWED = r"""
import os, signal, sys, time
import zrm_pin.model.urdf as urdf
real = urdf.urdf_string

def swallowing(*args, **kwargs):
    try:  # a library that catches Ctrl-C and carries on
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5)
    except KeyboardInterrupt:
        pass
    return real(*args, **kwargs)

urdf.urdf_string = swallowing
from zrm_pin.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_swallowed_ctrl_c_still_ends_non_zero(tmp_path):
    """A Ctrl-C that some library catches still makes the command end with status 130 and the one line, and
    nothing is written after it."""
    res = _run_child(_SWALLOWED, "urdf", "--out", str(tmp_path / "x.urdf"))
    _assert_interrupted(res, "SIGINT")
    assert list(tmp_path.iterdir()) == [] and res.stdout == ""


#: Runs the CLI in a child that sends itself a signal when Pinocchio's part of zrm_pin starts to be imported.
_DURING_IMPORT = r"""
import os, signal, sys
signame, *argv = sys.argv[1:]

class Trip:
    def find_spec(self, name, path=None, target=None):
        if name == "zrm_pin.arm":
            sys.meta_path.remove(self)
            os.kill(os.getpid(), getattr(signal, signame))
        return None

sys.meta_path.insert(0, Trip())
from zrm_pin.cli import main
sys.exit(main(argv))
"""


def _lazy_package() -> bool:
    res = _run_child("import sys, zrm_pin.cli; print('zrm_pin.arm' in sys.modules)")
    return res.stdout.strip() == "False"


@pytest.mark.parametrize("signame", _SIGNALS)
def test_a_signal_during_start_up_is_one_line(signame):
    """A signal while the command's modules are imported ends it with the one line and 128 + signum, no traceback."""
    if not _lazy_package():
        pytest.skip("zrm_pin/__init__.py imports the whole package before the CLI runs (needs a lazy __init__)")
    res = _run_child(_DURING_IMPORT, signame, "design", "--configurations", "5")
    _assert_interrupted(res, signame)


def _reproduce_failing_early(argv: list[str], monkeypatch, capsys) -> tuple[int, str]:
    import zrm_pin.report as report
    from zrm_pin.errors import PlanningError

    def fails(*args, **kwargs):
        raise PlanningError("the design check failed (a test's stand-in for any error)")
    monkeypatch.setattr(report, "design_summary", fails)
    rc, _, err = _call(argv, capsys)
    return rc, err


def test_no_progress_bar_off_a_terminal(tmp_path, monkeypatch, capsys):
    """`zrm reproduce` with stderr not a terminal draws no bar: an error is the only line, and no folder is left."""
    rc, err = _reproduce_failing_early(["reproduce", "--out", str(tmp_path / "r")], monkeypatch, capsys)
    _assert_one_error_line(rc, err)
    assert list(tmp_path.iterdir()) == []


def test_a_forced_progress_bar_keeps_the_error_on_its_own_line(tmp_path, monkeypatch, capsys):
    """With --progress off a terminal the bar is drawn, and the error still starts a line of its own."""
    rc, err = _reproduce_failing_early(["reproduce", "--progress", "--out", str(tmp_path / "r")], monkeypatch, capsys)
    assert rc == 2 and "zrm reproduce" in err
    last = err.rstrip("\n").split("\n")[-1]
    assert last.startswith("zrm: error: the design check failed") and "\r" not in last, repr(err)
    assert list(tmp_path.iterdir()) == []


_FAILING_REPRODUCE = r"""
import sys
import zrm_pin.report as report
from zrm_pin.errors import PlanningError

def fails(*args, **kwargs):
    raise PlanningError("the design check failed (a test's stand-in for any error)")

report.design_summary = fails
from zrm_pin.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_on_a_terminal_the_bar_is_drawn_and_cleared_before_the_error(tmp_path):
    """On a terminal the bar is drawn; an error then starts at the beginning of a line, with no bar text on it."""
    import fcntl
    import pty
    import re
    import struct
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))  # a terminal of 80 columns
    proc = subprocess.Popen([sys.executable, "-c", _FAILING_REPRODUCE, "reproduce", "--out", str(tmp_path / "r")],
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    proc.communicate(timeout=120)
    text = b"".join(chunks).decode(errors="replace")
    assert proc.returncode == 2 and "zrm reproduce" in text, text
    error = re.search(r"(?:^|[\r\n])(zrm: error: [^\r\n]*)", text)
    assert error and error.group(1).startswith("zrm: error: the design check failed"), repr(text)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("sig", "name"), [(2, "SIGINT"), (15, "SIGTERM")])
def test_blocking_view_ends_on_a_signal_with_one_line_and_its_status(sig, name):
    """`zrm view` serving until stopped ends on SIGINT or SIGTERM with one line and status 128 + signal."""
    import signal as signals

    proc = subprocess.Popen([sys.executable, "-m", "zrm_pin", "view"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        line = proc.stdout.readline()  # the URL line: the server is up and the command blocks
        assert "open http://127.0.0.1:" in line, line
        time.sleep(0.3)
        proc.send_signal(signals.Signals(sig))
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 128 + sig
    assert err.strip().splitlines() == [f"zrm: interrupted ({name})"]


def test_robustness_json_is_the_same_on_one_and_two_workers_and_writes_its_figure(tmp_path, capsys):
    """`zrm robustness --json` run twice with one seed, on two workers then one, prints the same JSON with the
    documented keys (p50 <= p95 <= max, the linear p95 near the simulated one), and --png writes a PNG."""
    png = tmp_path / "robustness.png"
    outs = []
    for workers, extra in (("2", ["--png", str(png)]), ("1", [])):
        rc, out, err = _call(["robustness", "--sigma-lc", "1e-3", "--n", "3", "--seed", "0", "--json", "--workers",
                              workers, *extra], capsys)
        assert rc == 0 and err == "", err  # off a terminal: no progress bar
        outs.append(out)
    assert outs[0] == outs[1]
    s = json.loads(outs[0])
    assert {"n", "seed", "peak_base_moment", "within_budget", "linear_p95", "sensitivity"} <= set(s)
    assert s["n"] == 3 and s["seed"] == 0 and s["sigma"]["lc"] == 1e-3
    p = s["peak_base_moment"]
    assert p["p50"] <= p["p95"] <= p["max"]
    assert abs(s["linear_p95"] / p["p95"] - 1) < 0.2
    assert len(s["sensitivity"]) == 32 and s["within_budget"] == 0.0  # 1 mm puts far more than 1e-6 N m on the base
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(("args", "needle"), [
    (["--sigma-lc", "-1e-3"], "sigma_lc"), (["--sigma-m", "nan"], "--sigma-m"), (["--sigma-I", "0.5"], "sigma_I"),
    (["--sigma-l", "inf"], "--sigma-l"), (["--budget", "-0.1"], "budget"), (["--n", "0"], "--n"),
    (["--seed", "-1"], "--seed"), (["--seed", "1.5"], "--seed"), (["--workers", "0"], "--workers"),
    (["--png", "/nonexistent/dir/r.png"], "/nonexistent"),
])
def test_robustness_bad_input_is_one_error_line(args, needle, capsys):
    """Bad tolerances, budgets, counts, seeds, workers and outputs of `zrm robustness` are one error line, before
    any run."""
    rc, out, err = _call(["robustness", "--n", "2", *args], capsys)
    assert needle in _assert_one_error_line(rc, err)
    assert out == ""


def test_robustness_help_lists_its_options(capsys):
    """`zrm robustness --help` prints every tolerance, count and output option and exits 0."""
    rc, out, err = _call(["robustness", "--help"], capsys)
    assert rc == 0, err
    for option in ("--sigma-lc", "--sigma-m", "--sigma-I", "--sigma-l", "--n", "--seed", "--budget", "--workers",
                   "--png", "--json"):
        assert option in out, option


# --------------------------------------------------------------------------- the real arm


def test_payload_rebalanced_by_design_write_params_is_reactionless_again(tmp_path):
    """A 0.5 kg payload breaks the reactionless motion; the file `zrm design --payload 0.5 --write-params` writes
    restores it (at most 1e-9 N m simulated), and the same file with `--payload 0` is again not reactionless."""
    loaded = json.loads(run("plan", *AB, "--payload", "0.5", "--json").stdout)
    assert loaded["reactionless"] is False and loaded["peak_base_moment"] > 1e-3
    rb = tmp_path / "rb.toml"
    out = run("design", "--payload", "0.5", "--write-params", str(rb), "--configurations", "20", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["penalty"]["added_mass"] > 0
    assert "[payload]" in rb.read_text()
    sim = ["simulate", "--params", str(rb), *AB, "--case", "reactionless", "--json"]
    s = json.loads(run(*sim).stdout)
    assert s["peak_base_moment"] <= 1e-9 and s["reactionless"] is True
    bare = run(*sim, "--payload", "0")
    assert bare.returncode == 0, bare.stderr
    assert json.loads(bare.stdout)["reactionless"] is False and "not reactionless" in bare.stderr


def test_motors_options_give_a_reactionless_plane_from_the_momentum():
    """With rotor inertia 1e-4 kg m^2 and gear ratio 50 on every motor, the motor-aware plane's run stays at
    most 1e-9 N m."""
    out = run("simulate", "--rotor-inertia", "1e-4", "1e-4", "1e-4", "--gear-ratio", "50", "50", "50", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["peak_base_moment"] <= 1e-9


def test_friction_options_reach_the_plant_and_the_compensation():
    """Joint friction puts a moment on the base through the tracking error; exact compensation cuts it."""
    fr = ["simulate", "--coulomb", "0.005", "--viscous", "0.01", "--json"]
    raw = json.loads(run(*fr).stdout)["peak_base_moment"]
    fixed = json.loads(run(*fr, "--compensation", "exact").stdout)["peak_base_moment"]
    assert raw > 1e-4 and fixed < raw / 10


@pytest.mark.parametrize(("args", "needle"), [
    (["--payload", "-1"], "payload.mass"), (["--payload", "nan"], "not finite"),
    (["--gear-ratio", "0", "1", "1"], "gear_ratio"), (["--rotor-inertia", "-1e-4", "0", "0"], "rotor_inertia"),
    (["--coulomb", "1", "2"], "9 values"), (["--viscous=-0.1"], "viscous"),
    (["--payload-offset", "0", "1"], "--payload M"),
])
def test_bad_real_arm_options_are_one_line_errors(args, needle):
    """Negative or non-finite payloads, rotor inertias, gear ratios and friction coefficients: one line, status 2."""
    out = run("plan", *AB, *args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("zrm: error:") and needle in lines[0], out.stderr


# --------------------------------------------------------------------------- reaction null space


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


def test_simulate_rns_and_reaction_free_feedback():
    """`zrm simulate --method rns` on Table I as printed and with an unbalanced payload (gravity off, quintic and
    TOPPRA, reaction-free feedback by default) stays at most 1e-8 N m in closed loop; with a
    5 mm initial offset, reaction-free feedback converges with at most 1e-8 N m where computed torque loads the
    base; an offset out of reach is one error line."""
    for design in (["--design", "table-i"], ["--payload", "0.5"]):
        for timing in ("quintic", "toppra"):
            s = json.loads(run("simulate", *design, "--gravity", "off", "--method", "rns", "--timing", timing,
                               "--json").stdout)
            assert s["peak_base_moment"] <= 1e-8 and s["control"] == "reaction-free"
    off = ["simulate", "--gravity", "off", "--initial-offset", "0.005", "0", "--json"]
    free = json.loads(run(*off, "--controller", "reaction-free").stdout)
    plain = json.loads(run(*off).stdout)
    assert free["goal_tip_error"] <= 1e-5 and free["peak_base_moment"] <= 1e-8
    assert plain["peak_base_moment"] > 1e-3
    out = run("simulate", "--initial-offset", "5", "0")
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1 and "initial offset" in out.stderr
