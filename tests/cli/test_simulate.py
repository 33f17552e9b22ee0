"""Tests of zrm_pin.cli.simulate: zrm simulate and zrm view."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ._shared import AB, assert_one_error_line, call, run, table_i_file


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
    rc, out, err = call([*argv, "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    b, why = choose_plane(Arm.exact().with_payload(Payload(0.5, 0.0, (0.0, 0.0))), (0.5, 0.5), (0.55, 0.9))
    assert s["b"] == b != PAPER_B and why in s["plane_reason"] and s["goal_reached"] is True
    rc, out, _ = call(argv, capsys)
    assert rc == 0 and f"plane: the paper's b = {PAPER_B:g} rad does not join A and B on this arm" in out
    rc, out, _ = call(["simulate", "--json"], capsys)
    assert rc == 0 and json.loads(out)["b"] == PAPER_B


def test_simulate_console_prints_the_rows_that_apply(capsys):
    """Without a cap, friction or reaction-free law the console has no "none" row and no cap rows, while the JSON
    keeps those keys as null; with --tau-max the cap rows are printed."""
    rc, out, err = call(["simulate", "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    for key in ("torque_excess", "friction_smoothing", "peak_removed_moment", "final_plane_offset"):
        assert key in s and s[key] is None, key
    rc, out, _ = call(["simulate"], capsys)
    assert rc == 0 and "none" not in out and "cap" not in out
    rows = [line for line in out.splitlines() if line.startswith("  ")]
    assert 0 < len(rows) <= 16
    rc, out, _ = call(["simulate", "--tau-max", "1", "1", "1"], capsys)
    assert rc == 0 and "torques capped" in out and "largest torque wanted above the cap" in out


def test_simulate_prints_the_gravity_the_arm_has(tmp_path, capsys):
    """A parameter file with g = 0 simulates without gravity, and the run says so (the default --gravity on
    notwithstanding); the built-in design says its g."""
    from zrm_pin import Arm

    params = tmp_path / "space.toml"
    table_i_file(params, g=0.0)
    rc, out, err = call(["simulate", "--params", str(params), "--case", "reactionless"], capsys)
    assert rc == 0, err
    assert "gravity off (g = 0)" in out and "gravity on" not in out and "weight" not in out
    rc, out, _ = call(["simulate", "--params", str(params), "--json"], capsys)
    assert json.loads(out)["static_base_force"] == 0.0
    rc, out, _ = call(["simulate"], capsys)
    assert f"gravity {Arm.exact().gravity:.4g} m/s^2 along -y" in out


def test_durations_below_ten_control_periods_are_refused(capsys):
    """`zrm simulate` and `zrm robustness` refuse a travel time below 10 control periods in one line naming the
    bound; --dt moves the bound."""
    from zrm_pin.simulation import MIN_CONTROL_STEPS

    for argv, dt in ((["simulate", "--duration", "1e-9", "--json"], 1e-3),
                     (["simulate", "--duration", "0.015", "--dt", "2e-3"], 2e-3),
                     (["robustness", "--n", "2", "--duration", "1e-6"], 1e-3)):
        rc, out, err = call(argv, capsys)
        line = assert_one_error_line(rc, err)
        assert f"at least {MIN_CONTROL_STEPS * dt:.4g} s" in line and out == ""


def test_busy_port_is_one_error_line():
    """`zrm view --port` on a port another program listens on exits 2 with one line and prints nothing else."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        port = sock.getsockname()[1]
        res = run("view", "--port", str(port), "--no-block")
    line = assert_one_error_line(res.returncode, res.stderr)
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
