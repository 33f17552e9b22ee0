"""Hardening: bad input on purpose, property tests on random cases, long runs and faults.

Part 1 feeds the CLI (mostly in-process through :func:`zrm_pin.cli.main`, a
few end to end through ``python -m zrm_pin``) and the Python API many kinds of
bad input: each must exit with status 2 (or raise a :class:`ZrmError`) with
one line that starts with ``zrm: error:``, no traceback, and no file left in
the output folder. Part 2 checks IK, reachability, workspace membership and
TOPPRA's torque limits on random cases with hypothesis (deterministic).
Part 3 runs a 60 s simulation and a torque-capped one.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import socket
import subprocess
import sys
from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from zrm_pin.kinematics import (
    DEFAULT_LIMITS,
    Limits,
    angles_from_relative,
    forward_kinematics,
    plane_normal,
    pose_constant,
)
from zrm_pin.selfmotion import ik_on_plane

from zrm_pin import TABLE_I
from zrm_pin.cli import main
from zrm_pin.errors import ZrmError
from zrm_pin.model.design import solve_balance
from zrm_pin.model.parameters import Params, load_params
from zrm_pin.model.robot import check_balance, load_robot
from zrm_pin.model.urdf import read_mechanism, urdf_string
from zrm_pin.motion import plan
from zrm_pin.planning import LinePath, reach, workspace
from zrm_pin.simulation import simulate
from zrm_pin.timing import peak_torques, quintic, time_optimal

from .test_simulation import _Coast

EXACT = solve_balance(TABLE_I, near=TABLE_I.lc)
A, B = (0.50, 0.50), (0.55, 0.90)
AB = ["--start", "0.5", "0.5", "--goal", "0.55", "0.9"]


def run(*args: str) -> subprocess.CompletedProcess:
    """Run ``python -m zrm_pin`` as a user would."""
    return subprocess.run([sys.executable, "-m", "zrm_pin", *args], capture_output=True, text=True, timeout=300)


# --------------------------------------------------------------------------- bad input: files to feed

_GOOD_URDF = urdf_string(TABLE_I)
_J5 = re.search(r'<joint name="j5".*?</joint>', _GOOD_URDF, re.S).group(0)
_BOMB = ('<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa">'
         + "".join(f'<!ENTITY {chr(98 + i)} "' + f"&{chr(97 + i)};" * 10 + '">' for i in range(8))
         + ']><robot name="&i;"/>')
_XXE = _GOOD_URDF.replace('<?xml version="1.0"?>',
                          '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/passwd">]>', 1
                          ).replace('<robot name="zrm"', '<robot name="&x;"', 1)

#: Input files written into the data folder: name -> bytes (FIFO, folder and links are made separately).
FILES: dict[str, bytes] = {
    "neg_mass.toml": b"m = [1, 1, -1, 1, 1, 1, 1, 1, 1]\n",
    "shared.toml": b"l = [0.5, 0.18, 0.2, 0.51, 0.46, 0.5, 0.2, 0.46, 0.3]\n",
    "not_toml.toml": b"this is = not toml [\n",
    "unknown.toml": b"foo = 1\n",
    "empty.toml": b"",
    "blank.toml": b"   \n\n",
    "binary.toml": b"\xff\xfe\x00\x01",
    "string.toml": b'g = "9.81"\n',
    "short.toml": b"m = [1, 1, 1]\n",
    "nan_g.toml": b"g = nan\n",
    "inf_g.toml": b"g = inf\n",
    "neg_g.toml": b"g = -1\n",
    "zero_inertia.toml": b"I = [0, 1, 1, 1, 1, 1, 1, 1, 1]\n",
    "bool.toml": b"g = true\n",
    "huge.toml": b"lc = [1e300, 0, 0, 0, 0, 0, 0, 0, 0]\n",
    "tiny.toml": b"l = [1e-300, 0.18, 0.2, 1e-300, 0.46, 1e-300, 0.2, 0.46, 0.3]\n",
    "big_mass.toml": b"m = [1e300, 1.45, 2.0, 1.5, 0.7, 1.5, 1.15, 0.5, 0.25]\n",
    "too_large.toml": b"#" * 70_000 + b"\n",
    "good.toml": b"g = 0.0\n",
    # URDFs (Python API: no CLI option takes a URDF)
    "two_parents.urdf": _GOOD_URDF.replace("</robot>", _J5.replace('name="j5"', 'name="jx"') + "</robot>").encode(),
    "cycle.urdf": b'<robot name="x"><link name="b"/><link name="a"/><link name="c"/>'
                  b'<joint name="j1" type="revolute"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/></joint>'
                  b'<joint name="j2" type="revolute"><parent link="c"/><child link="a"/><axis xyz="0 0 1"/></joint>'
                  b"</robot>",
    "xxe.urdf": _XXE.encode(),
    "bomb.urdf": _BOMB.encode(),
    "bomb16.urdf": _BOMB.replace('version="1.0"?>', 'version="1.0" encoding="UTF-16"?>').encode("utf-16"),
    "xxe16.urdf": _XXE.replace('version="1.0"?>', 'version="1.0" encoding="UTF-16"?>').encode("utf-16"),
    "empty.urdf": b"",
    "not_xml.urdf": b"hello, robot",
    "wrong_root.urdf": b"<foo/>",
    "no_closures.urdf": b'<robot name="x"><link name="a"/></robot>',
    "nan_mass.urdf": re.sub(r'<mass value="[^"]*"', '<mass value="nan"', _GOOD_URDF, count=1).encode(),
    "neg_mass.urdf": re.sub(r'<mass value="[^"]*"', '<mass value="-1"', _GOOD_URDF, count=1).encode(),
    "bad_origin.urdf": re.sub(r'<origin xyz="[^"]*"', '<origin xyz="a b c"', _GOOD_URDF, count=1).encode(),
    "prismatic.urdf": _GOOD_URDF.replace('type="revolute"', 'type="prismatic"', 1).encode(),
    "base_in_set.urdf": _GOOD_URDF.replace('links="link1 ', 'links="base_link link1 ', 1).encode(),
    "open_loop.urdf": re.sub(r'(<zrm_loop_closure name="R"[^>]*xyz2=")[^"]*"', r'\g<1>0.25 0.0 0.0"',
                             _GOOD_URDF).encode(),
    "too_large.urdf": b"<robot>" + b" " * (1 << 20) + b"</robot>",
}


@pytest.fixture
def dirs(tmp_path, monkeypatch):
    """A data folder with the bad files, an empty output folder and an empty working folder."""
    data, out, cwd = tmp_path / "data", tmp_path / "out", tmp_path / "cwd"
    for d in (data, out, cwd):
        d.mkdir()
    for name, raw in FILES.items():
        (data / name).write_bytes(raw)
    (data / "folder.toml").mkdir()
    os.mkfifo(data / "fifo.toml")
    os.mkfifo(data / "fifo.urdf")
    (data / "dangling.toml").symlink_to(data / "nowhere.toml")
    monkeypatch.chdir(cwd)
    return data, out, cwd


def _listing(*folders: Path) -> list[str]:
    return sorted(str(p) for d in folders for p in d.rglob("*"))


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
    ("workspace-empty-plane", ["workspace", "--b", "100", "--png", "{o}/w.png"], "empty"),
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
    ("toppra-limits-never-bind", ["plan", *AB, *TOPPRA, "--tau-max", "1e9", "1e9", "1e9", "--csv", "{o}/m.csv"],
     "no limit binds"),
    ("simulate-cap-zero", ["simulate", "--tau-max", "1", "0", "1", "--csv", "{o}/s.csv"], "positive torques"),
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
]


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES])
def test_bad_command_line_is_one_error_line_and_no_file(argv, needle, dirs, capsys):
    """Each bad command line exits 2 with one `zrm: error:` line naming the problem and writes no file anywhere."""
    data, out, cwd = dirs
    before = _listing(data)
    rc, _, err = _call(_fill(argv, data, out), capsys)
    line = _assert_one_error_line(rc, err)
    assert needle in line, line
    assert _listing(out, cwd) == [], "partial output left behind"
    assert _listing(data) == before, "temporary files left behind"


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
    assert _listing(out, cwd) == []


def test_busy_port_is_one_error_line():
    """`zrm view --port` on a port another program listens on exits 2 with one line and writes no HTML."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        port = sock.getsockname()[1]
        out = Path(os.environ.get("TMPDIR", "/tmp"))
        html = out / f"zrm-busy-{os.getpid()}.html"
        res = run("view", "--port", str(port), "--no-block", "--html", str(html))
    line = _assert_one_error_line(res.returncode, res.stderr)
    assert "busy" in line and str(port) in line
    assert not html.exists()
    assert not list(out.glob(f".{html.name}.*"))


def test_warnings_do_not_break_the_one_line_error(capsys):
    """A numpy overflow inside the work (b = 1e300) leaves only the error line on stderr."""
    rc, _, err = _call(["plan", *AB, "--b", "1e300"], capsys)
    _assert_one_error_line(rc, err)
    assert "RuntimeWarning" not in err


# --------------------------------------------------------------------------- bad input: the Python API

def _api_cases(d: Path) -> dict[str, tuple]:
    """Return id -> (thunk, a word of its message); each thunk must raise a ZrmError."""
    robot = _robot()
    line = LinePath([1.75, 2.95, 3.90], [1.6, 3.3, 3.95])
    return {
        "ik-nan-point": (lambda: ik_on_plane(EXACT, (math.nan, 0.5), 2.4), "not finite"),
        "ik-inf-b": (lambda: ik_on_plane(EXACT, A, math.inf), "not finite"),
        "ik-plane-off": (lambda: ik_on_plane(EXACT, A, 1.0), "would work"),
        "ik-unreachable": (lambda: ik_on_plane(EXACT, (2.0, 0.0), 2.4), "unreachable"),
        "ik-bad-shape": (lambda: ik_on_plane(EXACT, (0.1, 0.2, 0.3), 2.4), "shape"),
        "reach-nan": (lambda: reach(EXACT, A, (0.5, math.nan)), "not finite"),
        "workspace-nan": (lambda: workspace(EXACT, math.nan), "not finite"),
        "workspace-resolution": (lambda: workspace(EXACT, 2.4, resolution=0.0), "resolution"),
        "limits-empty": (lambda: Limits(alpha1=(3.1, 3.14)), "no admissible"),
        "limits-margin": (lambda: Limits(margin=2.0), "margin"),
        "limits-not-pair": (lambda: Limits(alpha1=(1.0,)), "pair"),
        "plan-duration-nan": (lambda: plan(robot, EXACT, A, B, duration=math.nan), "duration"),
        "plan-duration-huge": (lambda: plan(robot, EXACT, A, B, duration=1e9), "duration"),
        "plan-timing": (lambda: plan(robot, EXACT, A, B, timing="fast"), "timing"),
        "quintic-duration": (lambda: quintic(line, -1.0), "duration"),
        "toppra-negative-limit": (lambda: time_optimal(line, [-1, 1, 1], robot.inverse_dynamics), "tau_max"),
        "toppra-nan-limit": (lambda: time_optimal(line, [math.nan, 1, 1], robot.inverse_dynamics), "tau_max"),
        "toppra-infeasible": (lambda: time_optimal(line, [1e-5, 1, 1], load_robot(TABLE_I).inverse_dynamics),
                              "motor 1"),
        "toppra-limits-never-bind": (lambda: time_optimal(line, [1e9, 1e9, 1e9], robot.inverse_dynamics),
                                     "no limit binds"),
        "simulate-backend": (lambda: simulate(robot, quintic(line, 1.0), backend="gpu"), "backend"),
        "simulate-dt-nan": (lambda: simulate(robot, quintic(line, 1.0), dt=math.nan), "dt"),
        "simulate-cap": (lambda: simulate(robot, quintic(line, 1.0), tau_max=(1.0, 0.0, 1.0)), "tau_max"),
        "params-negative-mass": (lambda: dataclasses.replace(TABLE_I, m=(1, 1, -1, 1, 1, 1, 1, 1, 1)), "m3"),
        "params-shared-length": (lambda: dataclasses.replace(TABLE_I, l=(0.5, 0.18, 0.2, 0.5, 0.46, 0.6, 0.2,
                                                                          0.46, 0.3)), "l6"),
        "params-nan": (lambda: Params(TABLE_I.l, TABLE_I.m, TABLE_I.I, (math.nan,) * 9), "not finite"),
        "params-not-a-list": (lambda: Params(1.0, TABLE_I.m, TABLE_I.I, TABLE_I.lc), "list of nine"),
        "balance-weights": (lambda: solve_balance(TABLE_I, weights=[-1] * 9), "weights"),
        "check-balance-zero": (lambda: check_balance(robot, 0), "n = 0"),
        "load-params-fifo": (lambda: load_params(d / "fifo.toml"), "not a regular file"),
        "load-params-dir": (lambda: load_params(d / "folder.toml"), "directory"),
        "load-params-unknown": (lambda: load_params(d / "unknown.toml"), "unknown key"),
        "urdf-not-a-tree": (lambda: load_robot(d / "two_parents.urdf"), "tree"),
        "urdf-cycle": (lambda: load_robot(d / "cycle.urdf"), "cycle"),
        "urdf-external-entity": (lambda: load_robot(d / "xxe.urdf"), "entities"),
        "urdf-entity-bomb": (lambda: load_robot(d / "bomb.urdf"), "entities"),
        "urdf-entity-bomb-utf16": (lambda: load_robot(d / "bomb16.urdf"), ""),
        "urdf-external-entity-utf16": (lambda: load_robot(d / "xxe16.urdf"), ""),
        "urdf-empty": (lambda: load_robot(d / "empty.urdf"), "empty"),
        "urdf-not-xml": (lambda: load_robot(d / "not_xml.urdf"), "not well-formed"),
        "urdf-wrong-root": (lambda: load_robot(d / "wrong_root.urdf"), "<robot>"),
        "urdf-no-closures": (lambda: load_robot(d / "no_closures.urdf"), "closure"),
        "urdf-nan-mass": (lambda: load_robot(d / "nan_mass.urdf"), "mass"),
        "urdf-negative-mass": (lambda: load_robot(d / "neg_mass.urdf"), "mass"),
        "urdf-bad-origin": (lambda: load_robot(d / "bad_origin.urdf"), "origin"),
        "urdf-prismatic": (lambda: load_robot(d / "prismatic.urdf"), "revolute"),
        "urdf-base-in-link-set": (lambda: load_robot(d / "base_in_set.urdf"), "base link"),
        "urdf-open-loop": (lambda: load_robot(d / "open_loop.urdf"), "open by"),
        "urdf-too-large": (lambda: read_mechanism(d / "too_large.urdf"), "larger than"),
        "urdf-fifo": (lambda: load_robot(d / "fifo.urdf"), "not a regular file"),
        "urdf-directory": (lambda: load_robot(d / "folder.toml"), "directory"),
        "urdf-missing": (lambda: load_robot(d / "nowhere.urdf"), "does not exist"),
    }


#: The ids of :func:`_api_cases`, listed here so that collecting the tests builds nothing.
API_IDS = [
    "ik-nan-point", "ik-inf-b", "ik-plane-off", "ik-unreachable", "ik-bad-shape", "reach-nan", "workspace-nan",
    "workspace-resolution", "limits-empty", "limits-margin", "limits-not-pair", "plan-duration-nan",
    "plan-duration-huge", "plan-timing", "quintic-duration", "toppra-negative-limit", "toppra-nan-limit",
    "toppra-infeasible", "toppra-limits-never-bind", "simulate-backend", "simulate-dt-nan", "simulate-cap",
    "params-negative-mass", "params-shared-length",
    "params-nan", "params-not-a-list", "balance-weights", "check-balance-zero", "load-params-fifo",
    "load-params-dir", "load-params-unknown", "urdf-not-a-tree", "urdf-cycle", "urdf-external-entity",
    "urdf-entity-bomb", "urdf-entity-bomb-utf16", "urdf-external-entity-utf16", "urdf-empty", "urdf-not-xml",
    "urdf-wrong-root", "urdf-no-closures", "urdf-nan-mass", "urdf-negative-mass", "urdf-bad-origin",
    "urdf-prismatic", "urdf-base-in-link-set", "urdf-open-loop", "urdf-too-large", "urdf-fifo", "urdf-directory",
    "urdf-missing",
]


@pytest.mark.parametrize("case", API_IDS)
def test_bad_api_input_raises_one_line_zrm_error(case, dirs, capfd):
    """Each bad API call raises a ZrmError whose message is one line naming the problem, with nothing printed."""
    data, _, _ = dirs
    cases = _api_cases(data)
    assert set(cases) == set(API_IDS)
    thunk, needle = cases[case]
    with pytest.raises(ZrmError) as info:
        thunk()
    message = str(info.value)
    assert "\n" not in message and needle in message, message
    out, err = capfd.readouterr()  # nothing from C++ parsers either (urdfdom prints its complaints)
    assert out == "" and err == "", err


def test_utf16_urdf_is_read():
    """A valid URDF saved as UTF-16 loads into the same model as the UTF-8 one."""
    text = _GOOD_URDF.replace('version="1.0"?>', 'version="1.0" encoding="UTF-16"?>')
    path = Path(os.environ.get("TMPDIR", "/tmp")) / f"zrm-utf16-{os.getpid()}.urdf"
    try:
        path.write_bytes(text.encode("utf-16"))
        robot = load_robot(path)
    finally:
        path.unlink(missing_ok=True)
    q = np.array([1.7, 3.0, 4.0])
    np.testing.assert_allclose(robot.mass_matrix(q), load_robot(TABLE_I).mass_matrix(q), atol=1e-14)


# --------------------------------------------------------------------------- property tests

PROPERTY = settings(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow,
                                                                             HealthCheck.filter_too_much])
LAM = plane_normal(EXACT)
ALPHA = st.floats(DEFAULT_LIMITS.alpha1[0], DEFAULT_LIMITS.alpha1[1], allow_nan=False)
Q1 = st.floats(-math.pi, math.pi, allow_nan=False, exclude_min=True)


@cache
def _robot():
    return load_robot(EXACT)


def _config(q1: float, a1: float, a2: float, slack: float = 1e-3) -> np.ndarray:
    q = angles_from_relative(q1, a1, a2)
    assume(float(DEFAULT_LIMITS.slack_relative(a1, a2)) > slack)
    return q


def _on_plane(b: float, a1: float, a2: float) -> np.ndarray:
    """The configuration with relative angles (a1, a2) on the plane b (q1 solved from Eq. 18)."""
    q1 = (b - LAM[1] * a1 - LAM[2] * (a1 + a2 - math.pi)) / LAM.sum()
    return angles_from_relative(q1, a1, a2)


@pytest.mark.parametrize("q1", [math.pi, 3.140625])
def test_ik_next_to_the_q1_wrap(q1):
    """IK finds a configuration with q1 at or just below pi on its own plane (a piece ends at the wrap there)."""
    q = angles_from_relative(q1, 1.0, 2.0)
    sols = ik_on_plane(EXACT, forward_kinematics(EXACT, q), float(pose_constant(EXACT, q)))
    assert min(np.abs(s.q - q).max() for s in sols) < 1e-9


def test_reach_whose_overlap_edge_is_next_to_the_q1_wrap():
    """reach() answers for two points whose common b range ends next to q1 = pi."""
    ps = forward_kinematics(EXACT, angles_from_relative(1.0, 1.0, 1.0))
    pg = forward_kinematics(EXACT, angles_from_relative(0.875, 1.0, 0.9375))
    assert reach(EXACT, ps, pg).reachable


@settings(PROPERTY, max_examples=450)
@given(q1=Q1, a1=ALPHA, a2=ALPHA)
def test_ik_recovers_random_configurations(q1, a1, a2):
    """IK on a random configuration's own plane returns it (1e-9), and every solution hits point and plane (1e-10)."""
    q = _config(q1, a1, a2)
    pt, b = forward_kinematics(EXACT, q), float(pose_constant(EXACT, q))
    sols = ik_on_plane(EXACT, pt, b)
    assert min(np.abs(s.q - q).max() for s in sols) < 1e-9
    for s in sols:
        assert np.abs(forward_kinematics(EXACT, s.q) - pt).max() < 1e-10
        assert abs(float(pose_constant(EXACT, s.q)) - b) < 1e-10
        assert DEFAULT_LIMITS.slack_relative(s.alpha1, s.alpha2) > -1e-9


@settings(PROPERTY, max_examples=250)
@given(q1s=Q1, a1s=ALPHA, a2s=ALPHA, q1g=Q1, a1g=ALPHA, a2g=ALPHA)
def test_reach_agrees_with_ik_at_both_ends(q1s, a1s, a2s, q1g, a1g, a2g):
    """reach() says a plane is common exactly where IK finds both ends on it; its b ranges hold each point's own b."""
    qs, qg = _config(q1s, a1s, a2s, 0.01), _config(q1g, a1g, a2g, 0.01)
    ps, pg = forward_kinematics(EXACT, qs), forward_kinematics(EXACT, qg)
    r = reach(EXACT, ps, pg)
    for own, ranges in ((float(pose_constant(EXACT, qs)), r.b_start), (float(pose_constant(EXACT, qg)), r.b_goal)):
        assert any(lo - 1e-9 <= own <= hi + 1e-9 for lo, hi in ranges)
    assert r.reachable == bool(r.overlap)
    for lo, hi in r.overlap:
        b = 0.5 * (lo + hi)
        for pt in (ps, pg):
            sols = ik_on_plane(EXACT, pt, b)
            assert all(np.abs(forward_kinematics(EXACT, s.q) - pt).max() < 1e-10 for s in sols)
    # a plane outside the start's ranges (below the lowest, 0.05 rad off) has no IK solution at the start
    b_out = r.b_start[0][0] - 0.05
    with pytest.raises(ZrmError, match="would work"):
        ik_on_plane(EXACT, ps, b_out)
    if not r.reachable:  # then no plane of the start's (sampled) holds the goal
        for lo, hi in r.b_start:
            with pytest.raises(ZrmError):
                ik_on_plane(EXACT, pg, 0.5 * (lo + hi))


PLANES = (2.0, 2.4, 2.8)


@cache
def _workspace(b: float):
    return workspace(EXACT, b)


@settings(PROPERTY, max_examples=250)
@given(k=st.sampled_from(PLANES), a1=ALPHA, a2=ALPHA, x=st.floats(-1.4, 1.4), y=st.floats(-1.4, 1.4),
       which=st.booleans())
def test_workspace_contains_agrees_with_ik(k, a1, a2, x, y, which):
    """Workspace membership agrees with IK on the plane, for poses on it and random points away from its boundary."""
    ws = _workspace(k)
    if which:  # a pose on the plane, 0.03 rad inside the limits: its point is in the workspace
        q = _on_plane(k, a1, a2)
        assume(-math.pi < q[0] <= math.pi)
        assume(float(DEFAULT_LIMITS.slack_relative(a1, a2)) > 0.03)
        pt = forward_kinematics(EXACT, q)
        assert bool(ws.contains(pt))
        sols = ik_on_plane(EXACT, pt, k)
        assert min(np.abs(s.q - q).max() for s in sols) < 1e-9
        return
    # a random point: IK there and on a ring 2 cells around it must agree before the raster is asked
    ring = [(x + dx, y + dy) for dx in (-0.01, 0.0, 0.01) for dy in (-0.01, 0.0, 0.01)]

    def has_ik(p):
        try:
            return bool(ik_on_plane(EXACT, p, k))
        except ZrmError:
            return False

    first = has_ik((x, y))
    assume(all(has_ik(p) == first for p in ring))
    assert bool(ws.contains(np.array([x, y]))) == first


@settings(PROPERTY, max_examples=50)
@given(q1=Q1, a1=ALPHA, a2=ALPHA, a1g=ALPHA, a2g=ALPHA,
       tau=st.tuples(*[st.floats(0.05, 3.0)] * 3))
def test_toppra_keeps_torque_limits_on_random_lines(q1, a1, a2, a1g, a2g, tau):
    """TOPPRA on a random admissible joint line of a plane keeps each motor within 0.5 % of its limit (10^4 samples)."""
    qs = _config(q1, a1, a2, 0.01)
    qg = _on_plane(float(pose_constant(EXACT, qs)), a1g, a2g)
    assume(np.abs(qg - qs).max() > 0.05)
    s = np.linspace(0.0, 1.0, 401)[:, None]
    assume(bool(np.all(DEFAULT_LIMITS.admits(qs + s * (qg - qs)))))
    robot = _robot()
    traj = time_optimal(LinePath(qs, qg), tau, robot.inverse_dynamics)
    assert math.isfinite(traj.duration) and traj.duration > 0
    peaks = peak_torques(traj, robot.inverse_dynamics, n=10_001)
    assert np.all(peaks <= 1.005 * np.asarray(tau)), (peaks, tau)
    assert max(peaks / np.asarray(tau)) > 0.9  # time-optimal: some motor works near its limit
    q, qd, _ = traj.sample(np.array([0.0, traj.duration]))
    np.testing.assert_allclose(q, [qs, qg], atol=1e-12)
    np.testing.assert_allclose(qd, 0.0, atol=1e-9)


# --------------------------------------------------------------------------- long runs and faults

Q_A = np.array([1.75, 2.95, 3.90])


def test_sixty_second_passive_run_keeps_closures_and_energy():
    """A 60 s passive run of the exact design under gravity keeps the loops closed (< 1e-9 m) and energy (< 1e-7)."""
    robot = _robot()
    res = simulate(robot, _Coast(Q_A, [1.0, 1.004, 0.997], 60.0), dt=2e-3, control=False)
    assert res.t[-1] == pytest.approx(60.0)
    model, data = robot.model, robot.model.createData()
    energy = np.array([pin.computeKineticEnergy(model, data, robot.tree_q(q), robot.tree_q(qd))
                       + pin.computePotentialEnergy(model, data, robot.tree_q(q))
                       for q, qd in zip(res.q, res.qd, strict=True)])
    closure = float(res.closure_violation.max())
    drift = float(np.abs(energy - energy[0]).max() / abs(energy[0]))
    print(f"\n60 s passive run: worst closure violation {closure:.3e} m, relative energy drift {drift:.3e} "
          f"(energy {energy[0]:.6f} J)")
    assert closure < 1e-9
    assert drift < 1e-7
    assert np.all(np.isfinite(res.q)) and np.abs(res.qd[-1] - res.qd[0]).max() < 1e-3  # still coasting


def test_sixty_second_controlled_run_holds_and_stays_closed():
    """A 60 s computed-torque run (the paper's motion, then holding) keeps closures < 1e-9 m and ends on the goal."""
    robot = _robot()
    traj = quintic(LinePath(Q_A, _on_plane(float(pose_constant(EXACT, Q_A)), 1.25, 1.0)), 1.5)
    res = simulate(robot, traj, t_end=60.0, dt=2e-3)
    s = res.summary()
    print(f"\n60 s controlled run: worst closure violation {s['max_constraint_violation']:.3e} m, "
          f"tracking error {s['max_tracking_error']:.3e} rad, peak base moment {s['peak_base_moment']:.3e} N m")
    assert s["duration"] == pytest.approx(60.0)
    assert s["max_constraint_violation"] < 1e-9
    assert s["max_tracking_error"] < 1e-4
    assert s["peak_base_moment"] < 1e-9
    np.testing.assert_allclose(res.q[-1], traj.sample(np.array([traj.duration]))[0][0], atol=1e-9)


@pytest.mark.parametrize("fraction", [0.3, 0.8])
def test_capped_torque_reports_saturation_and_excess(fraction):
    """Motors capped below what the path needs clip the torque, and the summary says saturated and by how much."""
    robot = _robot()
    traj = quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 1.5)
    free = simulate(robot, traj).summary()
    cap = tuple(fraction * np.asarray(free["peak_torque"]))
    capped = simulate(robot, traj, tau_max=cap)
    s = capped.summary()
    print(f"\ncap at {fraction:.0%} of the need: torque_saturated {s['torque_saturated']}, "
          f"torque_excess {s['torque_excess']:.3f}, tracking error {s['max_tracking_error']:.3e} rad")
    assert s["torque_saturated"] is True
    expected = float(np.max(np.abs(capped.tau_wanted) / np.asarray(cap))) - 1.0
    assert s["torque_excess"] == pytest.approx(expected, rel=1e-12)
    assert s["torque_excess"] >= 1.0 / fraction - 1.0 - 1e-9  # at least what the free run needs over the cap
    assert np.all(np.abs(capped.tau) <= np.asarray(cap) * (1 + 1e-12))
    assert s["max_tracking_error"] > free["max_tracking_error"]


def test_cap_above_the_need_reports_no_saturation():
    """A cap above every torque the path needs changes nothing and reports no saturation."""
    robot = _robot()
    traj = quintic(LinePath(Q_A, [1.55, 3.30, 4.20]), 1.5)
    free = simulate(robot, traj)
    capped = simulate(robot, traj, tau_max=tuple(2.0 * np.abs(free.tau).max(axis=0)))
    s = capped.summary()
    assert s["torque_saturated"] is False and s["torque_excess"] == 0.0
    np.testing.assert_array_equal(capped.tau, free.tau)
